// Test helper: writes small replays with chosen module poses and rotor flags, for the renderer's tests.
#pragma once

#include <filesystem>
#include <functional>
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

}  // namespace ftasim::render::testing
