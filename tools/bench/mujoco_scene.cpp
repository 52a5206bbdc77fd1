// The MuJoCo baseline scene: MJCF from the engine's body models, and the engine's closed loop around mj_step.
#include "tools/bench/mujoco_scene.h"
#include "assembly/gravity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <Eigen/Geometry>
#include <fmt/core.h>
#include <mujoco/mujoco.h>

#include "assembly/allocation.h"
#include "engine/body_runtime.h"

namespace ftasim::bench {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kGravity = assembly::kGravity_m_s2;
constexpr double kGroundHalfExtent_m = 500.0;  // ftasim's GroundDef default

}  // namespace

std::string mujoco_xml(const scenario::Scenario& scene, const std::vector<engine::BodyModel>& bodies,
                       MujocoGround ground) {
  const double dt = 1.0 / scene.sim.physics_rate_hz;
  std::string x;
  x += "<mujoco model=\"ftasim-bench\">\n";
  // Mass and inertia come from <inertial> alone: the geoms are colliders only.
  x += "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  x += fmt::format("  <option timestep=\"{}\" integrator=\"Euler\" gravity=\"0 0 {}\"/>\n", dt, -kGravity);
  x += "  <worldbody>\n";
  if (ground == MujocoGround::Plane)  // infinite for collisions; the size only draws it
    x += fmt::format("    <geom name=\"ground\" type=\"plane\" size=\"{0} {0} 1\"/>\n", kGroundHalfExtent_m);
  else
    x += fmt::format("    <geom name=\"ground\" type=\"box\" size=\"{0} {0} 0.5\" pos=\"0 0 -0.5\"/>\n", kGroundHalfExtent_m);
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const engine::BodyModel& m = bodies[b];
    const engine::BodyState s = engine::initial_state(m, scene.initial[b]);
    const Eigen::Matrix3d& I = m.mass_G.inertia_kgm2;
    x += fmt::format("    <body name=\"body{}\" pos=\"{} {} {}\" quat=\"{} {} {} {}\">\n", b, s.com_W.x(), s.com_W.y(),
                     s.com_W.z(), s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z());
    x += "      <freejoint/>\n";
    x += fmt::format("      <inertial pos=\"0 0 0\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>\n", m.mass_kg(),
                     I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    for (const Eigen::Vector3d& c : m.module_centres_B)
      x += fmt::format("      <geom type=\"sphere\" size=\"{}\" pos=\"{} {} {}\"/>\n", m.module_circumradius_m, c.x(),
                       c.y(), c.z());
    x += "    </body>\n";
  }
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

struct MujocoScene::Impl {
  scenario::Scenario scene;
  double dt_s = 0;
  std::int64_t control_every = 1, total_steps = 0, steps = 0;
  std::vector<engine::BodyDesign> bodies;
  std::vector<engine::BodyFlight> flights;
  std::vector<engine::BodyWork> works;
  std::vector<engine::BodyState> states;  // read once per step, as the engine's sense stage
  std::vector<int> qpos_adr, dof_adr, mj_body;
  engine::RotorBank bank;
  engine::RotorState rotors;
  std::string xml;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  bool done = false;
  std::string status = "ok";
  double max_tilt_deg = 0;
  Clock::duration physics{};

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  engine::BodyState state(std::size_t b) const {
    const mjtNum* q = d->qpos + qpos_adr[b];
    const mjtNum* v = d->qvel + dof_adr[b];
    engine::BodyState s;
    s.com_W = Eigen::Vector3d(q[0], q[1], q[2]);  // the body frame's origin is the com
    s.q_WB = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
    s.velocity_W = Eigen::Vector3d(v[0], v[1], v[2]);
    s.omega_W = s.q_WB * Eigen::Vector3d(v[3], v[4], v[5]);  // MuJoCo's free joint: angular velocity in the body frame
    return s;
  }

  void sense() {
    for (std::size_t b = 0; b < bodies.size(); ++b) states[b] = state(b);
  }

  Eigen::Vector3d position_W(std::size_t b, const engine::BodyState& s) const {
    return engine::body_position_W(bodies[b], s);
  }

  // Free joint dofs: force along the world axes, torque about the body axes, both at the com.
  void apply(std::size_t b, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_B) {
    mjtNum* f = d->qfrc_applied + dof_adr[b];
    for (int i = 0; i < 3; ++i) {
      f[i] = force_W[i];
      f[3 + i] = torque_B[i];
    }
  }

  double time_s() const { return static_cast<double>(steps) * dt_s; }

  // The engine's own per-body steps (engine/body_runtime.h), so that both loops pay the same for
  // the same guidance, controller and rotor model; only the physics step differs.
  void guide() {
    for (std::size_t bi = 0; bi < bodies.size(); ++bi) engine::guide_body(bodies[bi], flights[bi], time_s());
  }

  void control() {
    for (std::size_t bi = 0; bi < bodies.size(); ++bi)
      engine::control_body(bodies[bi], flights[bi], works[bi], states[bi], bank, rotors);
  }

  // As engine::Simulation::apply_loads for a collapsed body: every rotor and module drag summed.
  void apply_loads() {
    for (std::size_t bi = 0; bi < bodies.size(); ++bi) {
      const engine::BodyState& s = states[bi];
      const engine::Wrench w = engine::body_loads_B(bodies[bi], s, scene.module.drag, bank, rotors, dt_s);
      apply(bi, s.q_WB * w.force_B, w.torque_B);
    }
  }

  void stop(const std::string& why) {
    if (done) return;  // the first reason stands, as in the engine
    status = why;
    done = true;
  }

  // engine::Simulation::monitor: finite state, ground contact, tilt.
  void monitor() {
    for (std::size_t bi = 0; bi < bodies.size() && status == "ok"; ++bi) {
      const engine::BodyState& s = states[bi];
      if (!s.com_W.allFinite() || !s.velocity_W.allFinite() || s.com_W.norm() > 1e4) return stop("diverged");
      const double tilt = engine::tilt_deg(s.q_WB);
      max_tilt_deg = std::max(max_tilt_deg, tilt);
      if (tilt > 90.0) return stop("lost_control");
    }
    for (int c = 0; c < d->ncon && status == "ok"; ++c) {
      const mjContact& con = d->contact[c];
      if (m->geom_bodyid[con.geom1] == 0 || m->geom_bodyid[con.geom2] == 0) stop("crashed");
    }
  }
};

MujocoScene::MujocoScene(const scenario::Scenario& scene, MujocoGround ground) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.scene = scene;
  if (!scene.sim.rotor_commands.empty())
    throw std::invalid_argument("the MuJoCo baseline flies closed loop only (the scene has rotor_commands)");
  s.dt_s = 1.0 / scene.sim.physics_rate_hz;
  s.control_every = std::llround(scene.sim.physics_rate_hz / scene.sim.control_rate_hz);
  s.total_steps = std::llround(scene.sim.duration_s * scene.sim.physics_rate_hz);
  const double control_dt = s.dt_s * static_cast<double>(s.control_every);
  std::vector<engine::BodyModel> models;
  for (const auto& init : s.scene.initial) models.push_back(engine::compile_body(s.scene, init));
  s.xml = mujoco_xml(s.scene, models, ground);

  // Compile from memory through MuJoCo's virtual file system (mjVFS holds 2 MB of names: heap).
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "ftasim_bench.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(s.xml.size())) != 0)
    throw std::runtime_error("MuJoCo: could not make the scene file in its virtual file system");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], s.xml.data(), s.xml.size());
  char error[1000] = "";
  s.m = mj_loadXML(name, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!s.m) throw std::runtime_error(fmt::format("MuJoCo could not compile the scene: {}", error));
  s.d = mj_makeData(s.m);

  for (std::size_t bi = 0; bi < models.size(); ++bi) {
    const int body_id = mj_name2id(s.m, mjOBJ_BODY, fmt::format("body{}", bi).c_str());
    const int joint = s.m->body_jntadr[body_id];
    s.mj_body.push_back(body_id);
    s.qpos_adr.push_back(s.m->jnt_qposadr[joint]);
    s.dof_adr.push_back(s.m->jnt_dofadr[joint]);
    // MJCF has no initial velocity for a free joint: set it in the data.
    const engine::BodyState init = engine::initial_state(models[bi], s.scene.initial[bi]);
    mjtNum* v = s.d->qvel + s.dof_adr.back();
    const Eigen::Vector3d omega_B = init.q_WB.inverse() * init.omega_W;
    for (int i = 0; i < 3; ++i) {
      v[i] = init.velocity_W[i];
      v[3 + i] = omega_B[i];
    }

    s.bodies.push_back(engine::make_body_design(s.scene, s.scene.initial[bi], std::move(models[bi]),
                                                static_cast<int>(bi), s.bank, control_dt));
    s.works.push_back(engine::make_body_work(s.bodies.back()));
  }
  // As the engine starts: rotors already at the speeds of the first control step.
  s.flights.resize(s.bodies.size());
  s.rotors = s.bank.initial_state();
  s.states.resize(s.bodies.size());
  s.sense();
  s.guide();
  s.control();
  s.rotors.hold_commands();
}

MujocoScene::~MujocoScene() = default;

void MujocoScene::step() {
  Impl& s = *impl_;
  if (s.done) return;
  if (s.steps % s.control_every == 0) {
    s.guide();
    s.control();
  }
  s.apply_loads();
  const auto start = Clock::now();
  mj_step(s.m, s.d);
  s.physics += Clock::now() - start;
  ++s.steps;
  if (s.steps >= s.total_steps) s.stop("ok");
  s.sense();
  s.monitor();
}

bool MujocoScene::finished() const { return impl_->done; }
std::int64_t MujocoScene::steps() const { return impl_->steps; }
double MujocoScene::time_s() const { return impl_->time_s(); }
int MujocoScene::body_count() const { return static_cast<int>(impl_->bodies.size()); }
const engine::BodyModel& MujocoScene::body_model(int b) const { return impl_->bodies[b].model; }
engine::BodyState MujocoScene::body_state(int b) const { return impl_->states[static_cast<std::size_t>(b)]; }
Eigen::Vector3d MujocoScene::body_position_W(int b) const {
  return impl_->position_W(static_cast<std::size_t>(b), body_state(b));
}
const std::string& MujocoScene::status() const { return impl_->status; }
const engine::RotorBank& MujocoScene::rotors() const { return impl_->bank; }
const engine::RotorState& MujocoScene::rotor_state() const { return impl_->rotors; }
const std::string& MujocoScene::xml() const { return impl_->xml; }
int MujocoScene::geom_count() const { return impl_->m->ngeom; }
double MujocoScene::physics_s() const { return std::chrono::duration<double>(impl_->physics).count(); }

double MujocoScene::position_error_m() const {
  double worst = 0.0;
  for (int b = 0; b < body_count(); ++b)
    worst = std::max(worst, (body_position_W(b) - impl_->flights[static_cast<std::size_t>(b)].setpoint.position_W).norm());
  return worst;
}

MujocoMass MujocoScene::mass(int b) const {
  const mjModel* m = impl_->m;
  const int id = impl_->mj_body[b];
  MujocoMass out;
  out.mass_kg = m->body_mass[id];
  out.com_B = Eigen::Vector3d(m->body_ipos[3 * id], m->body_ipos[3 * id + 1], m->body_ipos[3 * id + 2]);
  const mjtNum* q = m->body_iquat + 4 * id;
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  const Eigen::Vector3d moments(m->body_inertia[3 * id], m->body_inertia[3 * id + 1], m->body_inertia[3 * id + 2]);
  out.inertia_B_kgm2 = R * moments.asDiagonal() * R.transpose();
  return out;
}

BodyAcceleration MujocoScene::acceleration_under(int b, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  Impl& s = *impl_;
  mju_zero(s.d->qfrc_applied, s.m->nv);
  const engine::BodyState state = s.state(static_cast<std::size_t>(b));
  s.apply(static_cast<std::size_t>(b), force_W, state.q_WB.inverse() * torque_W);
  mj_forward(s.m, s.d);  // computes qacc; qpos and qvel stay as they were
  const mjtNum* a = s.d->qacc + s.dof_adr[b];
  BodyAcceleration out;
  out.linear_W = Eigen::Vector3d(a[0], a[1], a[2]);
  out.angular_W = state.q_WB * Eigen::Vector3d(a[3], a[4], a[5]);
  mju_zero(s.d->qfrc_applied, s.m->nv);
  return out;
}

FlightTiming time_mujoco(const scenario::Scenario& scene, MujocoGround ground, double* physics_s) {
  const auto built = Clock::now();
  MujocoScene sim(scene, ground);
  const auto start = Clock::now();
  while (!sim.finished()) sim.step();
  const auto end = Clock::now();
  FlightTiming t;
  t.bodies = sim.body_count();
  for (int b = 0; b < sim.body_count(); ++b) t.modules += static_cast<int>(sim.body_model(b).modules.size());
  t.rotors = sim.rotors().size();
  t.steps = sim.steps();
  t.sim_s = sim.time_s();
  t.build_s = std::chrono::duration<double>(start - built).count();
  t.wall_s = std::chrono::duration<double>(end - start).count();
  t.status = sim.status();
  t.position_error_m = sim.position_error_m();
  if (physics_s) *physics_s = sim.physics_s();
  return t;
}

}  // namespace ftasim::bench
