// The latch loads of a record step: each eligible body's motion over the step, its rotor and drag loads, one truss solve with its kept factor.
#include "engine/latch_loads.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "assembly/fractal.h"
#include "assembly/gravity.h"
#include "engine/drag.h"

namespace ftasim::engine {

struct LatchLoads::Body {
  std::unique_ptr<assembly::BodyTruss> truss;
  std::vector<int> port_index;                 // per BodyTruss port: its index in the target's ports
  std::vector<Eigen::Vector3d> rotor_force, rotor_couple, module_force, module_couple;
  assembly::BodyTrussResult result;
};

LatchLoads::LatchLoads(const scenario::Scenario& scenario) : scenario_(scenario) {}

void LatchLoads::resume(const LatchLoadTotals& totals, std::int64_t at_step) {
  totals_ = totals;
  recounted_step_ = at_step;
}

namespace {
// The largest so far, NaN once a value is not a number (a diverging body's loads are not
// dropped without a word).
void keep_largest(double& largest, double x) {
  if (std::isnan(x) || x > largest) largest = x;
}
}  // namespace
LatchLoads::~LatchLoads() = default;

LatchLoads::Body* LatchLoads::body_for(const Simulation& sim, int b) {
  const BodyDesign& d = sim.body(b);
  auto& slot = bodies_[d.id.value];
  if (slot) return slot.get();
  slot = std::make_unique<Body>();
  const BodyModel& m = d.model;
  // The group's modules by their ids within it, their payloads, their masses about the group's
  // centre (the truss's origin), as the body's rigid model has them.
  std::vector<assembly::ModuleId> local;
  for (const assembly::ModuleId id : m.modules) local.push_back(assembly::ModuleId{id.value - m.first_module});
  std::vector<assembly::VertexMass> payloads;
  for (const scenario::Payload& p : scenario_.payloads) {
    const std::int64_t l = std::int64_t{p.module} - m.first_module;
    if (l >= 0 && l < static_cast<std::int64_t>(local.size()))
      payloads.push_back({assembly::ModuleId{static_cast<std::int32_t>(l)}, p.vertex - 1, p.mass_kg});
  }
  std::vector<assembly::MassProperties> masses = m.module_mass_B;
  for (assembly::MassProperties& x : masses) x.com_m += m.mass_G.com_m;
  const bool latch = assembly::latch_on(scenario_.module.latch, scenario_.assembly.level);
  slot->truss = std::make_unique<assembly::BodyTruss>(scenario_.module, m.level, local, latch, payloads, masses);
  // Its ports in the target assembly's numbering.
  const std::vector<assembly::Port> target = assembly::assembly_ports(scenario_.assembly.level);
  std::map<std::pair<int, int>, int> index_of;
  for (std::size_t i = 0; i < target.size(); ++i) index_of.emplace(std::pair{target[i].module_a.value, target[i].module_b.value}, static_cast<int>(i));
  const std::size_t n = m.modules.size();
  slot->rotor_force.assign(4 * n, Eigen::Vector3d::Zero());
  slot->rotor_couple.assign(4 * n, Eigen::Vector3d::Zero());
  slot->module_force.assign(n, Eigen::Vector3d::Zero());
  slot->module_couple.assign(n, Eigen::Vector3d::Zero());
  for (const assembly::Port& p : slot->truss->ports()) {
    const auto it = index_of.find({p.module_a.value + m.first_module, p.module_b.value + m.first_module});
    if (it == index_of.end()) throw std::logic_error("a body's port is not among the target assembly's");
    slot->port_index.push_back(it->second);
  }
  return slot.get();
}

void LatchLoads::compute(const Simulation& sim) {
  rows_.clear();
  member_forces_N_.assign(24 * static_cast<std::size_t>(sim.module_count()), std::numeric_limits<float>::quiet_NaN());
  const State& state = sim.state();
  const PhysicsWorld& world = sim.world();
  const double dt_s = sim.dt_s();
  // Bodies near another body (Bullet keeps a contact point between them, and may push them
  // apart within a step): forces the loads do not hold.
  std::vector<std::uint8_t> excluded(static_cast<std::size_t>(sim.body_count()), 0);
  if (!world.near_pairs().empty()) {
    std::vector<int> body_at_world(static_cast<std::size_t>(world.bodies_added()), -1);
    for (int b = 0; b < sim.body_count(); ++b) body_at_world[static_cast<std::size_t>(sim.body(b).world_index)] = b;
    for (const std::uint64_t key : world.near_pairs())
      for (const auto w : {key >> 32, key & 0xffffffffu}) {
        const int b = body_at_world[static_cast<std::size_t>(w)];
        if (b >= 0) excluded[static_cast<std::size_t>(b)] = 1;
      }
  }
  const bool count = sim.steps() != recounted_step_;
  const Eigen::Vector3d wind_W(scenario_.wind.velocity_m_s[0], scenario_.wind.velocity_m_s[1], scenario_.wind.velocity_m_s[2]);
  for (int b = 0; b < sim.body_count(); ++b) {
    const BodyDesign& d = sim.body(b);
    const BodyModel& m = d.model;
    if (m.level < 1 || m.modules.size() != static_cast<std::size_t>(assembly::modules_in_level(m.level))) continue;
    if (sim.flight(b).phase != BodyPhase::Flying || excluded[static_cast<std::size_t>(b)]) continue;
    const Simulation::StepStart* start = sim.step_start(b);
    if (!start || start->pulled) continue;
    const GroundContact ground = world.ground_contact(d.world_index);
    const ObstacleContact obstacle = world.obstacle_contact(d.world_index);
    if (ground.touching || ground.pushed || obstacle.pushed || obstacle.distance_m <= 0.0) continue;
    const BodyState* before = &start->motion;
    Body* body = body_for(sim, b);
    const BodyState& after = state.motion[static_cast<std::size_t>(b)];

    // The motion: Bullet steps the base (the com collapsed, module 0's link in the links
    // representation) by its acceleration over dt with the angular velocity it began with.
    const Eigen::Matrix3d R0 = before->q_WB.toRotationMatrix(), R1 = after.q_WB.toRotationMatrix();
    const Eigen::Vector3d base_B = world.has_links(d.world_index) ? m.module_mass_B[0].com_m : Eigen::Vector3d::Zero();
    const Eigen::Vector3d& w = before->omega_W;
    const Eigen::Vector3d base_accel = (after.velocity_W + after.omega_W.cross(R1 * base_B) - before->velocity_W - w.cross(R0 * base_B)) / dt_s;
    const Eigen::Vector3d alpha = (after.omega_W - w) / dt_s;
    const Eigen::Vector3d to_com = -(R0 * base_B);
    assembly::BodyMotion motion;
    motion.com_m = m.mass_G.com_m;
    motion.gravity_m_s2 = R0.transpose() * Eigen::Vector3d(0.0, 0.0, -assembly::kGravity_m_s2);
    motion.accel_m_s2 = R0.transpose() * (base_accel + alpha.cross(to_com) + w.cross(w.cross(to_com)));
    motion.alpha_rad_s2 = R0.transpose() * alpha;
    motion.omega_rad_s = R0.transpose() * w;

    // The loads of the step: the rotors at the speeds it flew, drag at the air speeds it began with.
    const Eigen::Vector3d velocity_B = R0.transpose() * (before->velocity_W - wind_W);  // through the air, as the step's drag
    for (std::size_t j = 0; j < d.rotor_count(); ++j)
      sim.rotors().rotor_load(sim.rotor_state(), d.rotor_begin + j, motion.omega_rad_s, body->rotor_force[j], body->rotor_couple[j]);
    for (std::size_t i = 0; i < m.modules.size(); ++i) {
      const Wrench drag = body_drag(std::span(&m.module_centres_B[i], 1), scenario_.module.drag, velocity_B, motion.omega_rad_s);
      body->module_force[i] = drag.force_B;
      body->module_couple[i] = drag.torque_B - m.module_centres_B[i].cross(drag.force_B);
    }
    body->truss->solve(motion, {body->rotor_force, body->rotor_couple, body->module_force, body->module_couple}, body->result);
    if (count) ++totals_.solves;
    keep_largest(totals_.max_residual_N, body->result.residual_N);
    const auto& ports = body->result.ports;
    for (std::size_t p = 0; p < ports.size(); ++p) {
      LatchLoadRow row;
      row.body = d.id;
      row.port = body->port_index[p];
      row.module_a = ports[p].port.module_a.value + m.first_module;
      row.module_b = ports[p].port.module_b.value + m.first_module;
      row.force_W = R0 * ports[p].force_N;
      row.axial_max_N = ports[p].axial_max_N;
      keep_largest(totals_.max_latch_N, row.force_W.norm());
      rows_.push_back(row);
    }
    const std::vector<double>& axial = body->result.axial_force_N;
    for (std::size_t i = 0; i < m.modules.size(); ++i)
      for (std::size_t k = 0; k < 24; ++k) {
        const double f = axial[24 * i + k];
        member_forces_N_[24 * static_cast<std::size_t>(m.modules[i].value) + k] = static_cast<float>(f);
        keep_largest(totals_.max_member_N, std::abs(f));
      }
  }
  // The trusses of bodies merged away go; a body that lands, or touches something for a while,
  // keeps its own for when it flies free again.
  std::vector<std::uint64_t> ids;
  for (int b = 0; b < sim.body_count(); ++b) ids.push_back(sim.body(b).id.value);
  std::sort(ids.begin(), ids.end());
  for (auto it = bodies_.begin(); it != bodies_.end();)
    it = std::binary_search(ids.begin(), ids.end(), it->first) ? std::next(it) : bodies_.erase(it);
}

}  // namespace ftasim::engine
