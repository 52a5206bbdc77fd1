// End-to-end tests of `ftasim render`: PNG, sequence and MP4 outputs of a real run, and one clear error for every bad input.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/tools/cli/run_ftasim.h"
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
  };
  for (const auto& [args, says] : cases) {
    const Result r = run_ftasim(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  EXPECT_TRUE(folder_is_empty(d));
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
