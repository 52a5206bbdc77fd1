// Test helper: writes small replays with chosen module poses, rotor flags and member forces (and one of NaN, infinite and huge values), for the renderer's tests.
#pragma once

#include <algorithm>
#include <array>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include "assembly/module_geometry.h"
#include "assembly/module_spec.h"
#include "engine/replay_file.h"

namespace ftasim::render::testing {

// One frame's content: pose per module (x y z, qw qx qy qz), body per module, flags per rotor.
struct TestFrame {
  std::vector<double> pose;
  std::vector<std::uint16_t> body;
  std::vector<double> rotor_speed_rad_s;
  std::vector<std::uint8_t> flags;
};

// The header of a replay of `modules` default Tetracopters (geometry from assembly/, as the recorder writes it).
inline engine::ReplayHeader test_header(int modules) {
  const assembly::ModuleSpec spec{};
  const assembly::ModuleGeometry g = assembly::module_geometry(spec);
  engine::ReplayHeader h;
  h.scenario = "render_test";
  h.modules = modules;
  h.record_rate_hz = 50.0;
  h.duration_s = 1.0;
  h.module_edge_m = g.module_edge_m;
  h.submodule_edge_m = g.submodule_edge_m;
  h.rotor_radius_m = spec.rotor.radius_m;
  for (int k = 0; k < 4; ++k) {
    for (int c = 0; c < 3; ++c) {
      h.rotor_hub_m[k][c] = g.rotors[k].pos_B[c];
      h.rotor_axis[k][c] = g.rotors[k].axis_B[c];
    }
    h.rotor_spin[k] = g.rotors[k].spin;
  }
  h.rotor_speed_max_rad_s = spec.rotor.speed_max_rad_s;
  return h;
}

// Modules at the given centroids, level attitude, each its own body, rotors at half speed.
inline TestFrame level_modules(const std::vector<Eigen::Vector3d>& centroids, double speed_rad_s) {
  TestFrame f;
  for (std::size_t m = 0; m < centroids.size(); ++m) {
    f.pose.insert(f.pose.end(), {centroids[m].x(), centroids[m].y(), centroids[m].z(), 1.0, 0.0, 0.0, 0.0});
    f.body.push_back(static_cast<std::uint16_t>(m));
    for (int k = 0; k < 4; ++k) {
      f.rotor_speed_rad_s.push_back(speed_rad_s);
      f.flags.push_back(0);
    }
  }
  return f;
}

// Writes the given frames 0.02 s apart, in order, and returns the path.
inline std::string write_replay_frames(const std::string& name, const engine::ReplayHeader& header,
                                       const std::vector<TestFrame>& frames) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("ftasim_render_" + name + "_" + std::to_string(::getpid()) + ".ftr");
  engine::ReplayWriter w(p.string(), header);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const TestFrame& f = frames[i];
    w.write_frame(0.02 * static_cast<double>(i), f.pose, f.body, f.rotor_speed_rad_s, f.flags);
  }
  w.finish("ok");
  return p.string();
}

// Writes `frames` frames 0.02 s apart, every one equal to `frame`, and returns the path.
inline std::string write_replay(const std::string& name, const engine::ReplayHeader& header, const TestFrame& frame,
                                int frames = 3) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("ftasim_render_" + name + "_" + std::to_string(::getpid()) + ".ftr");
  engine::ReplayWriter w(p.string(), header);
  for (int i = 0; i < frames; ++i) w.write_frame(0.02 * i, frame.pose, frame.body, frame.rotor_speed_rad_s, frame.flags);
  w.finish("ok");
  return p.string();
}

// Writes `frames` frames 0.02 s apart, every one equal to `frame`, each followed by its member
// forces forces_N(i) (24 per module, module-major), with the header's member_forces set; returns the path.
inline std::string write_replay_with_forces(const std::string& name, engine::ReplayHeader header, const TestFrame& frame,
                                            const std::function<std::vector<float>(int)>& forces_N, int frames = 3) {
  header.member_forces = true;
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("ftasim_render_" + name + "_" + std::to_string(::getpid()) + ".ftr");
  engine::ReplayWriter w(p.string(), header);
  for (int i = 0; i < frames; ++i) {
    w.write_frame(0.02 * i, frame.pose, frame.body, frame.rotor_speed_rad_s, frame.flags);
    w.write_member_forces(forces_N(i));
  }
  w.finish("ok");
  return p.string();
}

// Eight modules: 30 frames of a calm hover, then 10 in which six of them hold NaN, infinite or
// huge positions, a zero or NaN quaternion, and module 0's rotors NaN, +-infinite and 1e38
// rad/s. A capture between bodies 0 and 1 and a fault on module 1 happen in the bad frames.
inline std::string bad_values_replay() {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto header = test_header(8);
  header.payloads.push_back({"on a lost module", 0.5, 1, 4});
  header.payloads.push_back({"heavier than anything", 1e300, 5, 4});
  std::vector<Eigen::Vector3d> at;
  for (int m = 0; m < 8; ++m) at.push_back({0.6 * m, 0.0, 1.0});
  const TestFrame calm = level_modules(at, 1400.0);
  TestFrame bad = calm;
  const auto pose = [&](int m, std::array<double, 7> p) { std::copy(p.begin(), p.end(), bad.pose.begin() + 7 * m); };
  pose(1, {kNaN, 0, 1, 1, 0, 0, 0});
  pose(2, {kInf, -kInf, 1, 1, 0, 0, 0});
  pose(3, {1e38, 0, -1e38, 1, 0, 0, 0});
  pose(4, {2.4, 0, 1, 0, 0, 0, 0});        // zero quaternion
  pose(5, {3.0, 0, 1, 1e38, 0, 0, 1e38});  // a huge but usable quaternion: drawn
  pose(6, {3.6, 0, 1, kNaN, 0, 0, 0});
  pose(7, {0, 2e5, 1, 1, 0, 0, 0});       // finite, beyond the drawable range
  bad.rotor_speed_rad_s[0] = kNaN;
  bad.rotor_speed_rad_s[1] = kInf;
  bad.rotor_speed_rad_s[2] = -kInf;
  bad.rotor_speed_rad_s[3] = 1e38;
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("ftasim_render_bad_values_" + std::to_string(::getpid()) + ".ftr");
  engine::ReplayWriter w(p.string(), header);
  for (int i = 0; i < 40; ++i) {
    const TestFrame& f = i < 30 ? calm : bad;
    if (i == 32) {
      w.write_event(0.02 * i, {{"type", "capture"}, {"bodies", {0, 1}}});
      w.write_event(0.02 * i, {{"type", "fault"}, {"module", 1}});
    }
    w.write_frame(0.02 * i, f.pose, f.body, f.rotor_speed_rad_s, f.flags);
  }
  w.finish("diverged");
  return p.string();
}

}  // namespace ftasim::render::testing
