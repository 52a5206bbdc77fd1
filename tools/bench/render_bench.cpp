// `ftasim bench render`: frames per second of the offscreen renderer on one replay, drawing only (no image output).
#include "tools/bench/render_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/printable_text.h"
#include "engine/replay_file.h"
#include "tools/render/camera_rig.h"
#include "tools/render/egl_context.h"
#include "tools/render/renderer.h"
#include "tools/render/replay_scene.h"
#include "tools/render/replay_values.h"

namespace ftasim::bench {
namespace {

struct RenderBenchFlags {
  std::string replay;
  int frames = 60;
  int width = 1280, height = 720;
  std::string anti_aliasing = "fxaa";
  std::string camera = "fixed";
  bool json = false;
};

using Clock = std::chrono::steady_clock;
double ms(Clock::duration d) { return 1e3 * std::chrono::duration<double>(d).count(); }

int run(const RenderBenchFlags& o) {
  std::unique_ptr<engine::ReplayReader> replay;
  try {
    replay = std::make_unique<engine::ReplayReader>(o.replay);
  } catch (const engine::ReplayError& e) {
    std::cerr << "ftasim: " << e.what() << '\n';
    return cli::kExitBadInput;
  }
  if (replay->frame_count() == 0 || o.frames < 1 || o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192) {
    std::cerr << "ftasim: bench render: needs a replay with frames, --frames >= 1 and sizes of 16 to 8192 pixels\n";
    return cli::kExitBadInput;
  }
  if (const auto problem = render::header_problem(replay->header())) {  // as `render` refuses it
    std::cerr << "ftasim: " << engine::printable(o.replay + ": " + *problem) << '\n';
    return cli::kExitBadInput;
  }
  render::AntiAliasing aa{};
  render::CameraMode camera{};
  try {
    aa = render::anti_aliasing_of(o.anti_aliasing);
    camera = render::camera_mode_of(o.camera);
  } catch (const std::invalid_argument& e) {
    std::cerr << "ftasim: " << e.what() << '\n';
    return cli::kExitBadInput;
  }
  render::EglContext context;
  render::Renderer renderer({o.width, o.height, aa});
  const double t0 = replay->frame_time_s(0), t1 = replay->duration_s();
  const render::CameraRig rig(*replay, camera, t0, t1, o.width, o.height);
  render::ReplayScene builder(*replay, rig, {}, o.width, o.height);
  render::Scene scene;
  std::vector<std::uint8_t> rgb;
  // One frame first: shader compilation and buffer growth are not what a frame costs.
  builder.build(t1, scene);
  renderer.draw(scene, rgb);
  Clock::duration build{}, draw{};
  std::size_t instances = 0;
  for (int k = 0; k < o.frames; ++k) {
    const double t = o.frames == 1 ? t1 : t0 + (t1 - t0) * k / (o.frames - 1);
    const auto a = Clock::now();
    builder.build(t, scene);
    const auto b = Clock::now();
    renderer.draw(scene, rgb);
    draw += Clock::now() - b;
    build += b - a;
    instances = std::max(instances, scene.tubes.size() + scene.disks.size() + scene.spheres.size());
  }
  const double per_frame = (ms(build) + ms(draw)) / o.frames;
  const char* threads = std::getenv("LP_NUM_THREADS");
  if (o.json) {
    nlohmann::json j = {{"replay", o.replay}, {"modules", replay->header().modules}, {"frames", o.frames},
                        {"width", o.width}, {"height", o.height}, {"anti_aliasing", o.anti_aliasing},
                        {"renderer", context.renderer()}, {"lp_num_threads", threads ? threads : "unset"},
                        {"scene_ms", ms(build) / o.frames}, {"draw_ms", ms(draw) / o.frames},
                        {"frames_per_second", 1e3 / per_frame}, {"instances", instances}};
    std::cout << j.dump(2) << '\n';
    return cli::kExitOk;
  }
  fmt::print("replay        {} ({} modules)\n", o.replay, replay->header().modules);
  fmt::print("renderer      {} (LP_NUM_THREADS={})\n", context.description(), threads ? threads : "unset");
  fmt::print("image         {}x{}, {} anti-aliasing, camera {}\n", o.width, o.height, o.anti_aliasing, o.camera);
  fmt::print("instances     {} (tubes, disks, spheres) at most\n", instances);
  fmt::print("per frame     scene {:.2f} ms, draw and read back {:.2f} ms over {} frames\n", ms(build) / o.frames,
             ms(draw) / o.frames, o.frames);
  fmt::print("frames/s      {:.1f}\n", 1e3 / per_frame);
  return cli::kExitOk;
}

}  // namespace

void add_render_bench(CLI::App& bench, cli::Action& action) {
  auto o = std::make_shared<RenderBenchFlags>();
  CLI::App* r = bench.add_subcommand("render", "frames per second of the offscreen renderer on a replay (no image output)");
  r->add_option("replay", o->replay, "the replay file (.ftr)")->required();
  r->add_option("--frames", o->frames, "frames to draw, spread evenly over the replay")->capture_default_str();
  r->add_option("--width", o->width, "image width [px]")->capture_default_str();
  r->add_option("--height", o->height, "image height [px]")->capture_default_str();
  r->add_option("--aa", o->anti_aliasing, "fxaa, msaa or none")->capture_default_str();
  r->add_option("--camera", o->camera, "fixed, orbit, follow or top")->capture_default_str();
  r->add_flag("--json", o->json, "print one JSON object instead of a table");
  r->callback([o, &action] { action = [o] { return run(*o); }; });
}

}  // namespace ftasim::bench
