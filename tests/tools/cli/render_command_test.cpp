// End-to-end tests of `ftasim render`: PNG, sequence and MP4 outputs of a real run (a diverged one too), and one clear error for every bad input.
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/tools/cli/run_ftasim.h"
#include "tests/tools/render/test_replay.h"
#include "tools/render/png_file.h"

namespace {

namespace fs = std::filesystem;
using namespace ftasim::testing;

// scenarios/hover_tetracopter.yaml cut to 2 s, run once for the suite.
const fs::path& flight() {
  static const fs::path dir = [] {
    const fs::path d = scratch("render_flight");
    std::string yaml = slurp(fs::path(FTASIM_SOURCE_DIR) / "scenarios" / "hover_tetracopter.yaml");
    const std::size_t at = yaml.find("duration_s: 10");
    EXPECT_NE(at, std::string::npos);
    yaml.replace(at, 14, "duration_s: 2");
    std::ofstream(d / "short.yaml") << yaml;
    const Result r = run_ftasim("run '" + (d / "short.yaml").string() + "' --out '" + d.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  return dir;
}
std::string replay() { return (flight() / "replay.ftr").string(); }

bool folder_is_empty(const fs::path& d) { return fs::is_empty(d); }

// Everything under d, relative, sorted.
std::vector<std::string> tree_of(const fs::path& d) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(d)) names.push_back(fs::relative(e.path(), d).string());
  std::sort(names.begin(), names.end());
  return names;
}

// ffprobe's count of decoded frames and the width, as "width,frames".
std::string probe_frames(const fs::path& video) {
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width "
                          "-of csv=p=0 '" + video.string() + "'";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  char buf[256] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, pipe);
  ::pclose(pipe);
  std::string out(buf, n);
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

// A picture, not a blank: more than a handful of distinct colours.
bool is_a_picture(const ftasim::render::Image& img) {
  std::vector<std::uint32_t> colours;
  for (std::size_t i = 0; i + 2 < img.rgb.size() && colours.size() < 64; i += 3 * 97) {
    const std::uint32_t c = (std::uint32_t(img.rgb[i]) << 16) | (std::uint32_t(img.rgb[i + 1]) << 8) | img.rgb[i + 2];
    if (std::find(colours.begin(), colours.end(), c) == colours.end()) colours.push_back(c);
  }
  return colours.size() >= 8;
}

TEST(RenderCommand, OnePngOfTheLastFrameAndTheSameBytesTwice) {
  const fs::path d = scratch("render_png");
  const Result a = run_ftasim("render '" + replay() + "' --out '" + (d / "a.png").string() + "' --width 320 --height 180");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const Result b = run_ftasim("render '" + replay() + "' --out '" + (d / "b.png").string() + "' --width 320 --height 180");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const ftasim::render::Image img = ftasim::render::read_png((d / "a.png").string());
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 180);
  EXPECT_EQ(slurp(d / "a.png"), slurp(d / "b.png"));
  // A different instant is a different picture (the overlay's clock at least).
  const Result c =
      run_ftasim("render '" + replay() + "' --out '" + (d / "c.png").string() + "' --width 320 --height 180 --time 0.5");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(slurp(d / "a.png"), slurp(d / "c.png"));
}

TEST(RenderCommand, AnyRasteriserThreadCountGivesTheSameBytes) {
  const fs::path d = scratch("render_threads");
  for (const char* n : {"1", "2", "3"}) {
    const Result r = run_ftasim("render '" + replay() + "' --out '" + (d / (std::string(n) + ".png")).string() +
                                    "' --width 320 --height 180 --time 1 --legend",
                                std::string("LP_NUM_THREADS=") + n);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(slurp(d / "1.png"), slurp(d / "2.png"));
  EXPECT_EQ(slurp(d / "1.png"), slurp(d / "3.png"));
}

TEST(RenderCommand, ASequenceHoldsOneNumberedPngPerFrame) {
  const fs::path d = scratch("render_seq");
  const Result r = run_ftasim("render '" + replay() + "' --out '" + (d / "frames").string() +
                              "/' --from 0.5 --to 1.0 --fps 10 --width 160 --height 90 --camera orbit");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int n = 0;
  for (const auto& e : fs::directory_iterator(d / "frames")) n += e.path().extension() == ".png";
  EXPECT_EQ(n, 6);  // 0.5, 0.6, ... 1.0
  EXPECT_TRUE(fs::exists(d / "frames" / "frame_000005.png"));
  EXPECT_NE(slurp(d / "frames" / "frame_000000.png"), slurp(d / "frames" / "frame_000005.png"));
}

TEST(RenderCommand, AnMp4ThroughFfmpeg) {
  const fs::path d = scratch("render_mp4");
  const fs::path out = d / "flight.mp4";
  const Result r =
      run_ftasim("render '" + replay() + "' --out '" + out.string() + "' --fps 20 --width 320 --height 180 --camera follow");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  // ffprobe (from ffmpeg) counts what was encoded: 2 s at 20 fps, both ends included.
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width "
                          "-of csv=p=0 '" + out.string() + "'";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  char buf[256] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, pipe);
  ::pclose(pipe);
  EXPECT_EQ(std::string(buf, n), "320,41\n");
}

TEST(RenderCommand, BadReplaysAreOneLineAndExitTwoAndWriteNothing) {
  const fs::path d = scratch("render_bad");
  const std::string out = (d / "x.png").string();
  // Missing.
  Result r = run_ftasim("render '" + (d / "none.ftr").string() + "' --out '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.ftr"), std::string::npos) << r.err;
  // Foreign: a scenario file is not a replay.
  r = run_ftasim("render scenarios/default.yaml --out '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("default.yaml: not an ftasim replay"), std::string::npos) << r.err;
  // Truncated: the run's replay cut in half.
  const std::string bytes = slurp(replay());
  const fs::path cut = d / "cut.ftr";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  r = run_ftasim("render '" + cut.string() + "' --out '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.ftr: truncated"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  fs::remove(cut);
  EXPECT_TRUE(folder_is_empty(d));
}

TEST(RenderCommand, AnEventPicksTheInstantOfAPoster) {
  // The flight's end event is at 2 s: end:last-0.5 is the frame --time 1.5 draws.
  const fs::path d = scratch("render_at_event");
  const std::string in = "render '" + replay() + "' ";
  const Result by_event = run_ftasim(in + "--out '" + (d / "event.png").string() + "' --at-event end:last-0.5");
  ASSERT_EQ(by_event.exit_code, 0) << by_event.err;
  const Result by_time = run_ftasim(in + "--out '" + (d / "time.png").string() + "' --time 1.5");
  ASSERT_EQ(by_time.exit_code, 0) << by_time.err;
  EXPECT_EQ(slurp(d / "event.png"), slurp(d / "time.png"));
  const Result other = run_ftasim(in + "--out '" + (d / "start.png").string() + "' --at-event start:first");
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_NE(slurp(d / "start.png"), slurp(d / "time.png"));
}

TEST(RenderCommand, BadFlagsAndPathsAreOneLineAndExitTwoAndWriteNothing) {
  const fs::path d = scratch("render_flags");
  const std::string in = "render '" + replay() + "' ";
  const std::string out = "'" + (d / "x.png").string() + "'";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {in + "--out " + out + " --width 0", "--width 0"},
      {in + "--out " + out + " --height 100000", "--height 100000"},
      {in + "--out " + out + " --time 99", "--time 99"},
      {in + "--out " + out + " --camera sideways", "--camera"},
      {in + "--out " + out + " --aa smooth", "--aa"},
      {in + "--out '" + (d / "v.mp4").string() + "' --width 321", "odd"},
      {in + "--out '" + (d / "v.mp4").string() + "' --from 1.5 --to 0.5", "--from 1.5 --to 0.5"},
      {in + "--out '" + (d / "x.gif").string() + "'", "x.gif"},
      {in + "--out '" + (d / "no" / "such" / "x.png").string() + "'", "x.png"},
      {in + "--out " + out + " --from 0.5", "--from/--to"},
      {in + "--out " + out + " --at-event merge:last", "--at-event merge:last: the replay has no merge event (it has: start"},
      {in + "--out " + out + " --at-event start", "--at-event start: expected TYPE:first, TYPE:last or TYPE:N"},
      {in + "--out " + out + " --at-event start:2", "--at-event start:2: the replay has 1 start events, not 2"},
      {in + "--out " + out + " --at-event start:first --time 1", "--at-event and --time: give one instant"},
      {in + "--out " + out + " --at-event end:last+5", "--at-event end:last+5 (at 7 s): the replay runs from"},
      {in + "--out '" + (d / "v.mp4").string() + "' --at-event end:last", "--at-event: only for a single .png"},
  };
  for (const auto& [args, says] : cases) {
    const Result r = run_ftasim(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  EXPECT_TRUE(folder_is_empty(d));
}

// A Tetracopter sent to a waypoint at 1e308 m: the run ends "diverged" (exit 0) with NaN in its
// last frames. Its replay renders to PNG (the last frame: nothing finite to draw) and to MP4.
// The waypoint at 1e308 m that once made a diverged run with NaN in its replay is refused at load
// now (positions are limited to 5 km); the NaN replays are written directly in the scene and
// renderer tests. The most extreme flight a scenario can still ask for: 1000 m/s into the air,
// tumbled by its drag until the run ends out of control.
TEST(RenderCommand, ARunThatEndsOutOfControlRendersToPngAndMp4) {
  const fs::path d = scratch("render_diverged");
  std::ofstream(d / "diverge.yaml") << "format: ftasim/1\n"
                                       "assembly: {level: 0}\n"
                                       "initial:\n"
                                       "  - level: 0\n"
                                       "    first_module: 0\n"
                                       "    position_m: [0, 0, 1]\n"
                                       "    velocity_m_s: [1000, 0, 0]\n"
                                       "sim: {duration_s: 2}\n";
  const fs::path run = d / "run";
  const Result r = run_ftasim("run '" + (d / "diverge.yaml").string() + "' --out '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_NE(slurp(run / "summary.json").find("\"lost_control\""), std::string::npos) << slurp(run / "summary.json");
  const std::string replay_path = (run / "replay.ftr").string();
  const fs::path out = d / "out";
  fs::create_directories(out);
  for (const std::string& args : {std::string("--out '") + (out / "last.png").string() + "' --width 320 --height 180",
                                  std::string("--out '") + (out / "last_legend.png").string() +
                                      "' --width 320 --height 180 --legend --camera follow",
                                  std::string("--out '") + (out / "flight.mp4").string() + "' --width 320 --height 180",
                                  std::string("--out '") + (out / "frames").string() +
                                      "/' --width 160 --height 90 --fps 10 --camera orbit"}) {
    const Result rr = run_ftasim("render '" + replay_path + "' " + args);
    EXPECT_EQ(rr.exit_code, 0) << args << "\n" << rr.err;
    EXPECT_EQ(rr.err, "") << args;
  }
  EXPECT_EQ(tree_of(out).size(), 4u + 1u) << ::testing::PrintToString(tree_of(out));  // no temporaries
  for (const char* png : {"last.png", "last_legend.png", "frames/frame_000000.png"}) {
    const ftasim::render::Image img = ftasim::render::read_png((out / png).string());
    EXPECT_TRUE(is_a_picture(img)) << png;
  }
  EXPECT_EQ(probe_frames(out / "flight.mp4").substr(0, 4), "320,");
}

// Two modules side by side, module 0 with its members from -23 N to +23 N, module 1 free (NaN).
std::string forces_replay(const std::string& name) {
  namespace rt = ftasim::render::testing;
  return rt::write_replay_with_forces(name, rt::test_header(2), rt::level_modules({{0, 0, 1}, {0.6, 0, 1}}, 1400), [](int) {
    std::vector<float> f(48, std::numeric_limits<float>::quiet_NaN());
    for (int k = 0; k < 24; ++k) f[static_cast<std::size_t>(k)] = 2.0f * static_cast<float>(k) - 23.0f;
    return f;
  });
}

TEST(RenderCommand, TheForcesLayerColoursTheMembersOfAReplayThatHasThem) {
  const fs::path d = scratch("render_forces");
  const std::string path = forces_replay("cli_forces");
  const std::string in = "render '" + path + "' --width 320 --height 180 --aa none ";
  const Result plain = run_ftasim(in + "--out '" + (d / "plain.png").string() + "'");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const Result forces = run_ftasim(in + "--out '" + (d / "forces.png").string() + "' --layer forces");
  ASSERT_EQ(forces.exit_code, 0) << forces.err;
  EXPECT_EQ(forces.err, "");
  // Comma-separated or repeated, the same layer; a scale of its own changes the colours.
  const Result listed = run_ftasim(in + "--out '" + (d / "listed.png").string() + "' --layer forces,forces --layer forces");
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const Result scaled = run_ftasim(in + "--out '" + (d / "scaled.png").string() + "' --layer forces --force-scale-N 200");
  ASSERT_EQ(scaled.exit_code, 0) << scaled.err;
  EXPECT_NE(slurp(d / "forces.png"), slurp(d / "plain.png"));
  EXPECT_EQ(slurp(d / "listed.png"), slurp(d / "forces.png"));
  EXPECT_NE(slurp(d / "scaled.png"), slurp(d / "forces.png"));
  // The same bytes twice.
  const Result again = run_ftasim(in + "--out '" + (d / "again.png").string() + "' --layer forces");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(slurp(d / "again.png"), slurp(d / "forces.png"));
  fs::remove(path);
}

TEST(RenderCommand, TheForcesLayerWithoutForcesOrWithABadScaleIsOneLineAndExitTwo) {
  const fs::path d = scratch("render_forces_bad");
  const std::string path = forces_replay("cli_forces_bad");
  const std::string out = "--out '" + (d / "x.png").string() + "' ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"render '" + replay() + "' " + out + "--layer forces",
       replay() + ": --layer forces: the replay holds no member forces (its header has no member_forces: true"},
      {"render '" + path + "' " + out + "--layer stress", "--layer stress: expected forces"},
      {"render '" + path + "' " + out + "--layer forces,stress", "--layer stress: expected forces"},
      {"render '" + path + "' " + out + "--force-scale-N 10", "--force-scale-N: only with --layer forces"},
      {"render '" + path + "' " + out + "--layer forces --force-scale-N 0", "--force-scale-N 0: expected a positive force in newtons"},
      {"render '" + path + "' " + out + "--layer forces --force-scale-N -5", "--force-scale-N -5: expected a positive"},
      {"render '" + path + "' " + out + "--layer forces --force-scale-N nan", "--force-scale-N nan: expected a positive"},
      {"render '" + path + "' " + out + "--layer forces --force-scale-N inf", "--force-scale-N inf: expected a positive"},
  };
  for (const auto& [args, says] : cases) {
    const Result r = run_ftasim(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
  }
  EXPECT_TRUE(folder_is_empty(d));
  fs::remove(path);
}

TEST(RenderCommand, AReplayWhoseModulesCannotBeFramedIsOneLineAndExitTwo) {
  const fs::path d = scratch("render_huge_module");
  auto header = ftasim::render::testing::test_header(1);
  header.module_edge_m = 1e300;  // finite: a replay may hold it
  const std::string path =
      ftasim::render::testing::write_replay("huge_module_cli", header, ftasim::render::testing::level_modules({{0, 0, 1}}, 1400));
  const Result r = run_ftasim("render '" + path + "' --out '" + (d / "x.png").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(path + ": module_edge_m 1e+300 cannot be drawn"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_TRUE(folder_is_empty(d));
  // `bench render` draws the same scenes: the same refusal.
  const Result bench = run_ftasim("bench render '" + path + "' --frames 1");
  EXPECT_EQ(bench.exit_code, 2) << bench.err;
  EXPECT_NE(bench.err.find(path + ": module_edge_m 1e+300 cannot be drawn"), std::string::npos) << bench.err;
  EXPECT_EQ(lines(bench.err), 1) << bench.err;
  fs::remove(path);
}

TEST(RenderCommand, NonFiniteAndOutOfRangeNumbersAreOneLineAndExitTwo) {
  const fs::path d = scratch("render_numbers");
  const std::string in = "render '" + replay() + "' ";
  const std::string png = "--out '" + (d / "x.png").string() + "' ";
  const std::string mp4 = "--out '" + (d / "v.mp4").string() + "' ";
  const std::string seq = "--out '" + (d / "frames").string() + "/' ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {png + "--time nan", "--time nan: expected a time in seconds"},
      {png + "--time inf", "--time inf"},
      {png + "--time -inf", "--time -inf"},
      {seq + "--from nan", "--from nan"},
      {seq + "--to nan", "--to nan"},
      {mp4 + "--to inf", "--to inf"},
      {mp4 + "--from -inf --to 1", "--from -inf"},
      {mp4 + "--fps 1e-9", "--fps 1e-09: expected 0.1 to 240 frames per second"},
      {mp4 + "--fps 0.09", "--fps 0.09"},
      {seq + "--fps 0", "--fps 0"},
      {seq + "--fps -30", "--fps -30"},
      {mp4 + "--fps 240.5", "--fps 240.5"},
      {mp4 + "--fps nan", "--fps nan"},
      {mp4 + "--fps inf", "--fps inf"},
      {png + "--width -5", "--width -5"},
      {png + "--width 15", "--width 15"},
      {png + "--height 8193", "--height 8193"},
      {png + "--width 99999999999", "--width"},  // past int: CLI11's own message, exit 2
      {png + "--width 1e3", "--width"},
      {png + "--width abc", "--width"},
      {png + "--height ''", "--height"},
      {png + "--camera ''", "--camera"},
      {png + "--aa ''", "--aa"},
      {png + "--egl gpu", "--egl"},
  };
  for (const auto& [args, says] : cases) {
    const Result r = run_ftasim(in + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
  }
  EXPECT_TRUE(folder_is_empty(d));
}

TEST(RenderCommand, TooManyFramesForOneRenderIsOneLineAndExitTwo) {
  // Two frames 1e7 s apart: 2.4e9 frames at 240 fps, far past the limit (and past a long's
  // range at 1e300 s: the count is checked before it is converted).
  const fs::path d = scratch("render_too_long");
  const auto header = ftasim::render::testing::test_header(1);
  const auto frame = ftasim::render::testing::level_modules({{0, 0, 1}}, 1400);
  const fs::path path = d / "long.ftr";
  {
    ftasim::engine::ReplayWriter w(path.string(), header);
    w.write_frame(0.0, frame.pose, frame.body, frame.rotor_speed_rad_s, frame.flags);
    w.write_frame(1e300, frame.pose, frame.body, frame.rotor_speed_rad_s, frame.flags);
    w.finish("ok");
  }
  for (const char* fps : {"240", "0.1"}) {
    const Result r = run_ftasim("render '" + path.string() + "' --out '" + (d / "v.mp4").string() + "' --fps " + fps);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("at most 1000000 in one render"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
  EXPECT_EQ(tree_of(d), std::vector<std::string>{"long.ftr"});
}

TEST(RenderCommand, TheFrameRateRangesEndsBothEncode) {
  const fs::path d = scratch("render_fps_ends");
  Result r = run_ftasim("render '" + replay() + "' --out '" + (d / "fast.mp4").string() +
                        "' --fps 240 --from 1 --to 1.5 --width 64 --height 48 --aa none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(probe_frames(d / "fast.mp4"), "64,121");
  r = run_ftasim("render '" + replay() + "' --out '" + (d / "slow.mp4").string() +
                 "' --fps 0.1 --width 64 --height 48 --aa none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(probe_frames(d / "slow.mp4"), "64,1");
  r = run_ftasim("render '" + replay() + "' --out '" + (d / "slow").string() + "/' --fps 0.5 --width 64 --height 48");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(tree_of(d / "slow"), (std::vector<std::string>{"frame_000000.png", "frame_000001.png"}));
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"fast.mp4", "slow", "slow.mp4", "slow/frame_000000.png",
                                                   "slow/frame_000001.png"}));
}

// 8192 x 8192, the documented maximum, renders on llvmpipe (its overlay text of 182 px once
// overflowed the font texture's GL_MAX_TEXTURE_SIZE: OpenGL error 0x501).
TEST(RenderCommand, TheLargestDocumentedSizeRenders) {
  const fs::path d = scratch("render_8192");
  const Result r = run_ftasim("render '" + replay() + "' --out '" + (d / "big.png").string() +
                              "' --width 8192 --height 8192 --aa none --legend");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ftasim::render::Image img = ftasim::render::read_png((d / "big.png").string());
  EXPECT_EQ(img.width, 8192);
  EXPECT_EQ(img.height, 8192);
  EXPECT_TRUE(is_a_picture(img));
  EXPECT_EQ(tree_of(d), std::vector<std::string>{"big.png"});
  fs::remove_all(d);
}

TEST(RenderCommand, OutputsThatCannotBeWrittenAreOneLineAndExitTwo) {
  const fs::path d = scratch("render_outs");
  std::ofstream(d / "somefile") << "a file";
  ASSERT_EQ(::mkfifo((d / "fifo.png").c_str(), 0644), 0);
  const std::string in = "render '" + replay() + "' --out ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"'" + (d / "somefile").string() + "/'", "somefile/: exists and is not a folder"},
      {"'" + (d / "somefile" / "x.png").string() + "'", "is not a folder"},
      {"'" + (d / "somefile" / "v.mp4").string() + "'", "is not a folder"},
      {"''", "--out: no output path given"},
      {"/dev/null", "/dev/null: is a character device, not a file or folder"},
      {"/dev/null/", "/dev/null/: exists and is not a folder"},
      {"/dev/null/x.png", "/dev/null/x.png: /dev/null is not a folder"},
      {"/dev/null/frames/", "/dev/null/frames/"},
      {"'" + (d / "fifo.png").string() + "'", "fifo.png: is a FIFO"},
      // A name with a newline and an escape stays one line, escaped.
      {"$'" + (d / "a\\nb\\x1b[31m.gif").string() + "'", "a\\nb\\x1b[31m.gif: unknown output kind"},
  };
  for (const auto& [out, says] : cases) {
    const Result r = run_ftasim(in + out);
    EXPECT_EQ(r.exit_code, 2) << out << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << out << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << out << "\n" << r.err;
  }
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"fifo.png", "somefile"}));
}

// A read-only folder: root writes through permission bits, so the folder is a read-only bind
// mount where this machine allows one, and in any case a mode 555 folder that ftasim meets as
// the user nobody (setpriv); both are refused before anything is drawn, with one line.
TEST(RenderCommand, AReadOnlyFolderIsOneLineAndExitTwo) {
  const fs::path d = scratch("render_readonly");
  fs::create_directories(d / "base");
  fs::create_directories(d / "mount");
  std::vector<std::pair<fs::path, std::string>> folders;  // the folder, and the command prefix to run as
  const bool mounted = ::geteuid() == 0 && std::system(("mount --bind -o ro '" + (d / "base").string() + "' '" +
                                                        (d / "mount").string() + "' 2>/dev/null").c_str()) == 0;
  if (mounted) folders.push_back({d / "mount", ""});
  fs::create_directories(d / "r555");
  fs::permissions(d / "r555", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                  fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  folders.push_back({d / "r555", ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups" : ""});
  for (const auto& [folder, as] : folders) {
    for (const std::string name : {"x.png", "frames/", "v.mp4"}) {
      const std::string out = (folder / name).string();
      const Result r = run_ftasim("render '" + replay() + "' --out '" + out + "'", as);
      EXPECT_EQ(r.exit_code, 2) << out << "\n" << r.err;
      EXPECT_NE(r.err.find(out + ": cannot write in folder"), std::string::npos) << r.err;
      EXPECT_EQ(lines(r.err), 1) << r.err;
    }
    EXPECT_TRUE(folder_is_empty(folder));
  }
  if (mounted) {
    EXPECT_EQ(std::system(("umount '" + (d / "mount").string() + "'").c_str()), 0);
  }
  EXPECT_TRUE(folder_is_empty(d / "base"));
  fs::permissions(d / "r555", fs::perms::owner_all);
  fs::remove_all(d);
}

// What a killed render left (a temporary nobody owns) goes at the next render of the same
// target; a temporary a live process owns, and those of other targets, stay.
TEST(RenderCommand, StaleTemporariesOfTheTargetAreRemovedAndOwnedOnesKept) {
  const fs::path d = scratch("render_stale");
  std::ofstream(d / "x.png.tmp.4000001") << "left by a killed render";
  std::ofstream(d / "v.mp4.tmp.4000002") << "left by a killed render";
  fs::create_directories(d / "frames.tmp.4000003");
  std::ofstream(d / "frames.tmp.4000003" / "frame_000000.png") << "left by a killed render";
  std::ofstream(d / "other.png.tmp.4000004") << "another target's";
  std::ofstream(d / "x.png.tmp.4000005") << "owned by a live process";
  const int held = ::open((d / "x.png.tmp.4000005").c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
  for (const std::string out : {"x.png", "v.mp4", "frames/"}) {
    const Result r = run_ftasim("render '" + replay() + "' --out '" + (d / out).string() +
                                "' --width 64 --height 48 --from 1 --to 1.2 --fps 10" +
                                (out == "x.png" ? " --time 1" : ""));
    if (out == "x.png") {
      // --from/--to mean nothing to one PNG: refused, and nothing removed by a refused render.
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_TRUE(fs::exists(d / "x.png.tmp.4000001"));
      const Result again = run_ftasim("render '" + replay() + "' --out '" + (d / out).string() +
                                      "' --width 64 --height 48 --time 1");
      EXPECT_EQ(again.exit_code, 0) << again.err;
    } else {
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
  }
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"frames", "frames/frame_000000.png", "frames/frame_000001.png",
                                                  "frames/frame_000002.png", "other.png.tmp.4000004", "v.mp4", "x.png",
                                                  "x.png.tmp.4000005"}));
  ::close(held);
}

TEST(RenderCommand, NoEglDisplayIsSaidPlainlyAndWritesNothing) {
  const fs::path d = scratch("render_noegl");
  // GLVND with no vendor library: no EGL platform at all, as on a machine without Mesa's EGL.
  const Result r = run_ftasim("render '" + replay() + "' --out '" + (d / "x.png").string() + "'",
                              "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json");
  EXPECT_EQ(r.exit_code, 1);  // the machine, not the input
  EXPECT_NE(r.err.find("no EGL display"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("libegl-mesa0"), std::string::npos) << r.err;  // and what to install
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(folder_is_empty(d));
}

}  // namespace
