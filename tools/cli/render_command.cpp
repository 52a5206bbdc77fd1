// `ftasim render REPLAY --out PATH`: a replay drawn offscreen through EGL into one PNG, a numbered PNG sequence or an MP4.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <regex>
#include <string>
#include <variant>
#include <tuple>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>

#include "engine/printable_text.h"
#include "engine/replay_file.h"
#include "tools/cli/commands.h"
#include "tools/cli/interrupt.h"
#include "tools/render/camera_rig.h"
#include "tools/render/egl_context.h"
#include "tools/render/frame_sink.h"
#include "tools/render/renderer.h"
#include "tools/render/replay_scene.h"
#include "tools/render/replay_values.h"

namespace ftasim::cli {
namespace {

// The ranges docs/rendering.md gives: every value inside renders (8192 x 8192 included, on
// llvmpipe and on NVIDIA's EGL), every value outside is one line and exit 2.
constexpr int kMinSide_px = 16, kMaxSide_px = 8192;
constexpr double kMinFps = 0.1, kMaxFps = 240.0;  // ffmpeg's H.264 and MP4 take all of these
constexpr long kMaxFrames = 1'000'000;             // frame_000000 .. frame_999999

struct RenderFlags {
  std::string replay;
  std::string out;
  double time_s = 0.0;  // one frame: default the last
  double from_s = 0.0, to_s = 0.0;
  bool time_given = false, from_given = false, to_given = false;  // NaN is a value given, not a default
  int width = 1280, height = 720;
  double fps = 30.0;
  std::string camera = "fixed";
  std::string anti_aliasing = "fxaa";
  std::string egl = "auto";
  bool legend = false;
  bool profile = false;
  std::string at_event;  // TYPE:first|last|N[+S|-S]: the instant of an event of the run
  std::vector<std::string> layers;  // --layer, repeatable or comma-separated: forces
  double force_scale_N = 0.0;       // --force-scale-N: the force ramp's ends
  bool force_scale_given = false;
};

// The layers --layer may add to the picture.
constexpr const char* kLayers[] = {"forces"};

// One line: file names and flag values are escaped (a newline or a terminal escape in a name
// stays inside the line).
int bad(const std::string& message) {
  std::cerr << "ftasim: " << engine::printable(message) << '\n';
  return kExitBadInput;
}

std::string flag_value(double v) { return fmt::format("{}", v); }  // nan, inf, 1e-09: as given

// --at-event TYPE:WHICH[+S|-S]: the time of the first, the last or the N-th (from 1) event of
// that type in the replay, moved by S seconds; or why not, in words after the flag.
std::variant<double, std::string> event_time_s(const std::string& spec, const std::vector<engine::ReplayEvent>& events) {
  static const std::regex form(R"(([a-z_]+):(first|last|[1-9][0-9]{0,8})(([+-])([0-9]+(\.[0-9]+)?))?)");
  std::smatch m;
  if (!std::regex_match(spec, m, form))
    return std::string("expected TYPE:first, TYPE:last or TYPE:N (N = 1, 2, ...), then optionally +S or -S seconds "
                       "(e.g. capture:last or merge:2-0.5)");
  const std::string type = m[1], which = m[2];
  std::vector<double> times;
  for (const engine::ReplayEvent& e : events)
    if (e.type == type) times.push_back(e.t_s);
  if (times.empty()) {
    std::vector<std::string> types;
    for (const engine::ReplayEvent& e : events)
      if (std::find(types.begin(), types.end(), e.type) == types.end()) types.push_back(e.type);
    return fmt::format("the replay has no {} event (it has: {})", type, fmt::join(types, ", "));
  }
  std::size_t k = 0;
  if (which == "last") {
    k = times.size() - 1;
  } else if (which != "first") {
    const std::size_t n = std::stoul(which);
    if (n > times.size()) return fmt::format("the replay has {} {} events, not {}", times.size(), type, n);
    k = n - 1;
  }
  double t = times[k];
  if (m[3].matched) t += (m[4] == "-" ? -1.0 : 1.0) * std::stod(m[5]);
  return t;
}

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

int render(const RenderFlags& o) {
  // From here SIGINT, SIGTERM and SIGHUP only ask for a stop, acted on between frames: the
  // temporaries are removed by their owners' destructors and main() exits 128 + the signal.
  catch_interrupts();
  // Everything that can be wrong with the input is found before the first frame is drawn.
  std::unique_ptr<engine::ReplayReader> replay;
  try {
    replay = std::make_unique<engine::ReplayReader>(o.replay);
  } catch (const engine::ReplayError& e) {
    return bad(e.what());
  }
  if (replay->frame_count() == 0) return bad(o.replay + ": the replay holds no frames");
  if (const auto problem = render::header_problem(replay->header())) return bad(o.replay + ": " + *problem);
  bool forces_layer = false;
  for (const std::string& layer : o.layers) {
    if (std::find(std::begin(kLayers), std::end(kLayers), layer) == std::end(kLayers))
      return bad(fmt::format("--layer {}: expected {} (a layer to add; repeat the flag or separate them with commas)",
                             layer, fmt::join(kLayers, ", ")));
    forces_layer = forces_layer || layer == "forces";
  }
  if (forces_layer && !replay->has_member_forces())
    return bad(o.replay +
               ": --layer forces: the replay holds no member forces (its header has no member_forces: true; a run "
               "records them with outputs.latch_loads: true)");
  if (o.force_scale_given && !forces_layer) return bad("--force-scale-N: only with --layer forces");
  if (o.force_scale_given && !(std::isfinite(o.force_scale_N) && o.force_scale_N > 0.0))
    return bad(fmt::format("--force-scale-N {}: expected a positive force in newtons", flag_value(o.force_scale_N)));
  if (o.width < kMinSide_px || o.width > kMaxSide_px || o.height < kMinSide_px || o.height > kMaxSide_px) {
    return bad(fmt::format("--width {} --height {}: each must be {} to {} pixels", o.width, o.height, kMinSide_px,
                           kMaxSide_px));
  }
  if (!(o.fps >= kMinFps && o.fps <= kMaxFps))
    return bad(fmt::format("--fps {}: expected {} to {} frames per second", flag_value(o.fps), kMinFps, kMaxFps));
  for (const auto& [given, value, flag] : {std::tuple{o.time_given, o.time_s, "--time"},
                                           std::tuple{o.from_given, o.from_s, "--from"},
                                           std::tuple{o.to_given, o.to_s, "--to"}}) {
    if (given && !std::isfinite(value)) return bad(fmt::format("{} {}: expected a time in seconds", flag, flag_value(value)));
  }
  render::CameraMode camera{};
  render::AntiAliasing aa{};
  try {
    camera = render::camera_mode_of(o.camera);
    aa = render::anti_aliasing_of(o.anti_aliasing);
  } catch (const std::invalid_argument& e) {
    return bad(e.what());
  }
  render::EglPlatform platform{};
  if (o.egl == "auto") platform = render::EglPlatform::Auto;
  else if (o.egl == "device") platform = render::EglPlatform::Device;
  else if (o.egl == "surfaceless") platform = render::EglPlatform::Surfaceless;
  else return bad("--egl: expected auto, device or surfaceless, got '" + o.egl + "'");

  const double t0 = replay->frame_time_s(0), t1 = replay->duration_s();
  render::SinkKind kind{};
  try {
    kind = render::sink_kind_of(o.out);
  } catch (const render::RenderOutputError& e) {
    return bad(e.what());
  }
  const bool single = kind == render::SinkKind::Png;
  if (single && (o.from_given || o.to_given)) {
    return bad("--from/--to: a single PNG is one instant; give --time, or an --out of DIR/ or .mp4 for a range");
  }
  if (!single && o.time_given) return bad("--time: only for a single .png output; use --from/--to for a range");
  double time = o.time_given ? o.time_s : t1;
  if (!o.at_event.empty()) {
    if (!single) return bad("--at-event: only for a single .png output");
    if (o.time_given) return bad("--at-event and --time: give one instant, not both");
    const auto at = event_time_s(o.at_event, replay->events());
    if (const auto* why = std::get_if<std::string>(&at)) return bad(fmt::format("--at-event {}: {}", o.at_event, *why));
    time = std::get<double>(at);
  }
  const double from = o.from_given ? o.from_s : t0, to = o.to_given ? o.to_s : t1;
  auto outside = [&](double t) { return t < t0 - 1e-9 || t > t1 + 1e-9; };
  if (single && outside(time))
    return bad(fmt::format("{} {}: the replay runs from {} s to {} s", o.at_event.empty() ? "--time" : "--at-event",
                           o.at_event.empty() ? flag_value(time) : fmt::format("{} (at {} s)", o.at_event, time), t0, t1));
  if (!single && (outside(from) || outside(to) || from > to)) {
    return bad(fmt::format("--from {} --to {}: expected {} <= from <= to <= {} (the replay's times)", from, to, t0, t1));
  }
  // Frames at from, from + 1/fps, ... up to to (the k-th at from + k / fps: no drift); counted
  // in floating point first, so that a replay of 1e300 s cannot overflow the count.
  const double span_frames = single ? 0.0 : std::floor((to - from) * o.fps + 1e-9);
  if (!(span_frames < static_cast<double>(kMaxFrames))) {
    return bad(fmt::format("--from {} --to {} --fps {}: {:g} frames; at most {} in one render", from, to,
                           flag_value(o.fps), span_frames + 1.0, kMaxFrames));
  }
  const long frames = static_cast<long>(span_frames) + 1;

  stop_if_interrupted();  // nothing written yet
  std::unique_ptr<render::FrameSink> sink;
  try {
    sink = render::open_sink(o.out, o.width, o.height, o.fps, [] { stop_if_interrupted(); });
  } catch (const render::RenderOutputError& e) {
    return bad(e.what());
  }

  // Offscreen drawing: an environment without EGL is not bad input (exit 1, with what to install).
  const auto start = Clock::now();
  render::EglContext context(platform);
  // A size within the documented range that this GL cannot draw is refused like any bad size.
  if (const auto problem = render::image_size_problem(o.width, o.height, render::gl_limits()))
    return bad(fmt::format("--width {} --height {}: {}", o.width, o.height, *problem));
  render::Renderer renderer({o.width, o.height, aa});
  const render::CameraRig rig(*replay, camera, single ? time : from, single ? time : to, o.width, o.height);
  render::SceneOptions scene_options;
  scene_options.legend = o.legend;
  scene_options.member_forces = forces_layer;
  scene_options.force_scale_N = o.force_scale_given ? o.force_scale_N : 0.0;
  render::ReplayScene builder(*replay, rig, scene_options, o.width, o.height);
  render::Scene scene;
  render::Image image{o.width, o.height, {}};
  const auto ready = Clock::now();

  Clock::duration build{}, draw{}, write{};
  for (long k = 0; k < frames; ++k) {
    stop_if_interrupted();  // between frames: at most one frame's time after a Ctrl-C
    const double t = single ? time : from + static_cast<double>(k) / o.fps;
    const auto a = Clock::now();
    builder.build(t, scene);
    const auto b = Clock::now();
    renderer.draw(scene, image.rgb);
    const auto c = Clock::now();
    sink->write(image);
    write += Clock::now() - c;
    build += b - a;
    draw += c - b;
  }
  const auto c = Clock::now();
  stop_if_interrupted();
  sink->complete();  // ffmpeg's last frames: stops early on an interrupt (the stop check above)
  stop_if_interrupted();
  {
    // The rename is quick: a signal now waits until it is done, so the output is whole or absent.
    const InterruptsHeld held;
    sink->finish();
  }
  write += Clock::now() - c;
  const double total = seconds(Clock::now() - start);
  if (o.profile) {
    const char* threads = std::getenv("LP_NUM_THREADS");
    fmt::print(stderr,
               "render: {} frame{} {}x{}, {} anti-aliasing, {} (LP_NUM_THREADS={})\n"
               "render: set-up {:.1f} ms; per frame: scene {:.2f} ms, draw and read back {:.2f} ms, output {:.2f} ms\n"
               "render: {:.1f} frames per second drawn, {:.1f} with the output; {:.2f} s in all\n",
               frames, frames == 1 ? "" : "s", o.width, o.height, o.anti_aliasing, context.description(),
               threads ? threads : "unset", 1e3 * seconds(ready - start), 1e3 * seconds(build) / frames,
               1e3 * seconds(draw) / frames, 1e3 * seconds(write) / frames, frames / seconds(build + draw),
               frames / seconds(build + draw + write), total);
  }
  std::cout << fmt::format("{}: {} frame{} of {} ({}x{})\n", engine::printable(o.out), frames, frames == 1 ? "" : "s",
                           engine::printable(o.replay), o.width, o.height);
  return kExitOk;
}

}  // namespace

void add_render_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand(
      "render", "draw a replay offscreen (EGL: Mesa's llvmpipe, or a GPU's EGL) into a PNG, a PNG sequence or an MP4");
  cmd->add_option("replay", o->replay, "the replay file (.ftr) a run wrote")->required();
  cmd->add_option("--out", o->out, "frame.png (one frame), DIR/ (frame_000000.png ...) or video.mp4 (needs ffmpeg)")
      ->required();
  CLI::Option* time = cmd->add_option("--time", o->time_s, "the instant of a single .png [s]; default the last frame");
  CLI::Option* from =
      cmd->add_option("--from", o->from_s, "first instant of a sequence or video [s]; default the first frame");
  CLI::Option* to = cmd->add_option("--to", o->to_s, "last instant of a sequence or video [s]; default the last frame");
  cmd->add_option("--width", o->width, "image width [px], 16 to 8192")->capture_default_str();
  cmd->add_option("--height", o->height, "image height [px], 16 to 8192")->capture_default_str();
  cmd->add_option("--fps", o->fps, "frames per second of replay time for a sequence or video, 0.1 to 240")
      ->capture_default_str();
  cmd->add_option("--camera", o->camera, "fixed, orbit, follow or top; all framed to hold the whole flight")
      ->capture_default_str();
  cmd->add_option("--aa", o->anti_aliasing, "anti-aliasing: fxaa (a post-process), msaa (4 samples) or none")
      ->capture_default_str();
  cmd->add_option("--egl", o->egl, "EGL platform: auto (a GPU first, then Mesa), device or surfaceless")
      ->capture_default_str();
  cmd->add_option("--at-event", o->at_event,
                  "the instant of a single .png from the run's events: TYPE:first, TYPE:last or TYPE:N, optionally +S or -S "
                  "seconds (e.g. capture:last)");
  cmd->add_option("--layer", o->layers,
                  "a layer to add to the picture, repeatable or comma-separated: forces (each member coloured by its "
                  "axial force, blue compression to red tension, where the replay has it)")
      ->expected(1)  // one value a flag (the replay after it stays the replay), comma-separated ones split
      ->allow_extra_args(false)
      ->delimiter(',')
      ->take_all();
  CLI::Option* force_scale = cmd->add_option(
      "--force-scale-N", o->force_scale_N,
      "with --layer forces: the force [N] at the ramp's ends; default the largest |force| of the whole replay");
  cmd->add_flag("--legend", o->legend, "draw a key to the colours");
  cmd->add_flag("--profile", o->profile, "print where the time went, and frames per second, to stderr");
  cmd->callback([o, &action, time, from, to, force_scale] {
    o->force_scale_given = force_scale->count() > 0;
    o->time_given = time->count() > 0;
    o->from_given = from->count() > 0;
    o->to_given = to->count() > 0;
    action = [o] { return render(*o); };
  });
}

}  // namespace ftasim::cli
