// Tests of engine/initial_contacts: bodies under the ground, bodies inside each other (Bullet against an independent separating-axis depth), bodies in their slots.
#include "engine/initial_contacts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>
#include <fmt/core.h>
#include <gtest/gtest.h>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"
#include "engine/body_model.h"
#include "engine/body_runtime.h"

namespace ftasim::engine {
namespace {

using Tetrahedron = std::array<Eigen::Vector3d, 4>;

const double kModuleR = assembly::module_geometry(assembly::ModuleSpec{}).module_circumradius_m;  // 0.2995 m

scenario::InitialBody body_at(int first_module, std::array<double, 3> position_m, std::array<double, 3> rpy_deg = {},
                              int level = 0) {
  scenario::InitialBody b;
  b.level = level;
  b.first_module = first_module;
  b.position_m = position_m;
  b.rpy_deg = rpy_deg;
  return b;
}

scenario::Scenario scenario_of(int level, std::vector<scenario::InitialBody> bodies) {
  scenario::Scenario s;
  s.assembly.level = level;
  s.initial = std::move(bodies);
  return s;
}

// Every module's tetrahedron of every body, as its world vertices (the colliders without margin).
std::vector<std::vector<Tetrahedron>> tetrahedra_of(const scenario::Scenario& s) {
  std::vector<std::vector<Tetrahedron>> out;
  for (const auto& init : s.initial) {
    const BodyModel m = compile_body(s, init);
    const BodyState st = initial_state(m, init);
    const Eigen::Matrix3d R = st.q_WB.toRotationMatrix();
    std::vector<Tetrahedron> body;
    for (const auto& c : m.module_centres_B) {
      Tetrahedron t;
      for (int k = 0; k < 4; ++k) t[k] = st.com_W + R * (c + m.module_circumradius_m * assembly::vertex_directions()[k]);
      body.push_back(t);
    }
    out.push_back(body);
  }
  return out;
}

// The penetration depth of two tetrahedra by the separating-axis theorem: for convex polytopes
// the least overlap over the face normals of both and the cross products of their edges is the
// depth (negative when some axis separates them: then a lower bound on their distance).
double sat_depth(const Tetrahedron& a, const Tetrahedron& b) {
  std::vector<Eigen::Vector3d> axes;
  const auto faces = [&](const Tetrahedron& t) {
    for (int skip = 0; skip < 4; ++skip) {
      std::array<Eigen::Vector3d, 3> f;
      int k = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[static_cast<std::size_t>(k++)] = t[static_cast<std::size_t>(i)];
      axes.push_back((f[1] - f[0]).cross(f[2] - f[0]).normalized());
    }
  };
  faces(a);
  faces(b);
  const auto edges = [](const Tetrahedron& t) {
    std::vector<Eigen::Vector3d> e;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) e.push_back(t[static_cast<std::size_t>(j)] - t[static_cast<std::size_t>(i)]);
    return e;
  };
  for (const auto& ea : edges(a))
    for (const auto& eb : edges(b)) {
      const Eigen::Vector3d n = ea.cross(eb);
      if (n.norm() > 1e-9 * ea.norm() * eb.norm()) axes.push_back(n.normalized());
    }
  double depth = std::numeric_limits<double>::infinity();
  for (const auto& n : axes) {
    double a_lo = 1e300, a_hi = -1e300, b_lo = 1e300, b_hi = -1e300;
    for (const auto& v : a) a_lo = std::min(a_lo, n.dot(v)), a_hi = std::max(a_hi, n.dot(v));
    for (const auto& v : b) b_lo = std::min(b_lo, n.dot(v)), b_hi = std::max(b_hi, n.dot(v));
    depth = std::min(depth, std::min(a_hi - b_lo, b_hi - a_lo));
  }
  return depth;
}

// The deepest SAT depth between two bodies' tetrahedra.
double sat_depth(const std::vector<Tetrahedron>& a, const std::vector<Tetrahedron>& b) {
  double depth = -std::numeric_limits<double>::infinity();
  for (const auto& ta : a)
    for (const auto& tb : b) depth = std::max(depth, sat_depth(ta, tb));
  return depth;
}

// ---- the ground ----

TEST(InitialContacts, ABodyUnderTheGroundIsFoundWhereverItIs) {
  // Level 0 at the origin: the base corners are a third of the circumradius below the centre.
  const auto at_origin = initial_overlaps(scenario_of(0, {body_at(0, {0, 0, 0})}));
  ASSERT_EQ(at_origin.size(), 1u);
  EXPECT_EQ(at_origin[0].body, 0);
  EXPECT_EQ(at_origin[0].other, kGround);
  EXPECT_NEAR(at_origin[0].depth_m, kModuleR / 3.0, 1e-12);
  EXPECT_NEAR(at_origin[0].lowest_z_m, -kModuleR / 3.0, 1e-12);
  // Wholly below the ground's 1 m slab, where Bullet's ground box would not even touch it.
  const auto deep = initial_overlaps(scenario_of(0, {body_at(0, {0, 0, -5})}));
  ASSERT_EQ(deep.size(), 1u);
  EXPECT_NEAR(deep[0].depth_m, 5.0 + kModuleR / 3.0, 1e-12);
  // Upside down, the apex is lowest: a full circumradius below the centre.
  const auto flipped = initial_overlaps(scenario_of(0, {body_at(0, {0, 0, 0.2}, {180, 0, 0})}));
  ASSERT_EQ(flipped.size(), 1u);
  EXPECT_NEAR(flipped[0].depth_m, kModuleR - 0.2, 1e-12);
}

TEST(InitialContacts, TouchingTheGroundIsFineAMillimetreInIsTheLimit) {
  const double rest = kModuleR / 3.0;  // centre height at which the base corners touch z = 0
  EXPECT_TRUE(initial_overlaps(scenario_of(0, {body_at(0, {0, 0, rest})})).empty());
  EXPECT_TRUE(initial_overlaps(scenario_of(0, {body_at(0, {0, 0, rest - 0.0009})})).empty());
  const auto in = initial_overlaps(scenario_of(0, {body_at(0, {0, 0, rest - 0.0011})}));
  ASSERT_EQ(in.size(), 1u);
  EXPECT_NEAR(in[0].depth_m, 0.0011, 1e-12);
}

TEST(InitialContacts, TheLowestPointComesFromTheFractal) {
  const assembly::ModuleSpec spec;
  for (int level = 0; level <= 4; ++level) {
    SCOPED_TRACE(level);
    // Upright, the lowest points are the big tetrahedron's base corners: 2^level R / 3 down.
    EXPECT_NEAR(lowest_point_below_centre_m(spec, level, {0, 0, 0}), -std::ldexp(kModuleR, level) / 3.0, 1e-12);
    // The same body, from its compiled colliders, touches the ground exactly there.
    const double rest = -lowest_point_below_centre_m(spec, level, {0, 0, 0});
    const auto s = scenario_of(level, {body_at(0, {0, 0, rest}, {}, level)});
    EXPECT_NEAR(initial_overlaps(s, -1.0).at(0).lowest_z_m, 0.0, 1e-12);
  }
  // Turned, the fractal's vertices turn with it: pitched 90 degrees, an edge-on view.
  const double pitched = lowest_point_below_centre_m(spec, 1, {0, 90, 0});
  const auto s = scenario_of(1, {body_at(0, {0, 0, 0}, {0, 90, 0}, 1)});
  EXPECT_NEAR(initial_overlaps(s, -1.0).at(0).lowest_z_m, pitched, 1e-12);
}

// ---- bodies in each other ----

TEST(InitialContacts, BulletAgreesWithTheSeparatingAxisDepth) {
  // Two Tetracopters at random attitudes, their centres 0.1 to 0.6 m apart: Bullet's deepest
  // penetration (margins taken off) against the separating-axis depth of the tetrahedra.
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> angle(-180.0, 180.0), unit(-1.0, 1.0), gap(0.1, 0.6);
  int penetrating = 0, apart = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Vector3d dir(unit(rng), unit(rng), unit(rng));
    if (dir.norm() < 1e-3) continue;
    dir = dir.normalized() * gap(rng);
    const auto s = scenario_of(1, {body_at(0, {0, 0, 5}, {angle(rng), angle(rng) / 2, angle(rng)}),
                                   body_at(1, {dir.x(), dir.y(), 5 + dir.z()}, {angle(rng), angle(rng) / 2, angle(rng)}),
                                   body_at(2, {50, 0, 5}), body_at(3, {-50, 0, 5})});
    const auto t = tetrahedra_of(s);
    const double sat = sat_depth(t[0], t[1]);
    const auto found = initial_overlaps(s, -1.0);  // every pair Bullet reports, however apart
    const auto pair = std::find_if(found.begin(), found.end(), [](const InitialOverlap& o) { return o.other == 0; });
    SCOPED_TRACE(fmt::format("trial {}: separating-axis depth {}", trial, sat));
    if (sat > 1e-4) {
      ++penetrating;
      ASSERT_NE(pair, found.end());
      EXPECT_NEAR(pair->depth_m, sat, 1e-6);
    } else if (sat < -0.03) {
      ++apart;  // beyond Bullet's contact threshold: no contact, and never an overlap
      EXPECT_TRUE(pair == found.end() || pair->depth_m < 0);
    }
    // The decision the loader takes agrees either way (away from the 1 mm line itself).
    if (std::abs(sat - kInitialOverlapTolerance_m) > 1e-5) {
      const auto judged = initial_overlaps(s);
      const bool bullet_says = std::any_of(judged.begin(), judged.end(), [](const InitialOverlap& o) { return o.other == 0; });
      EXPECT_EQ(bullet_says, sat > kInitialOverlapTolerance_m);
    }
  }
  EXPECT_GT(penetrating, 50);
  EXPECT_GT(apart, 20);
}

TEST(InitialContacts, AssembliesInsideEachOtherAgreeToo) {
  // A 1-assembly and a module of a level-2 target, turned and pushed into each other: the
  // compound's deepest module pair, Bullet against the separating axes.
  // The module goes into the assembly's module 0 (at R p_1 from its centre), from 20 cm to 5 cm off.
  const Eigen::Vector3d module0 = Eigen::Vector3d(0, 0, 5) + kModuleR * assembly::vertex_directions()[0];
  for (const auto representation : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    for (const double off : {0.2, 0.12, 0.05}) {
      const Eigen::Vector3d at = module0 + Eigen::Vector3d(off, 0.3 * off, -0.2 * off);
      auto s = scenario_of(2, {body_at(0, {0, 0, 5}, {0, 0, 0}, 1), body_at(4, {at.x(), at.y(), at.z()}, {-15, 5, 70}),
                               body_at(5, {10, 0, 5}), body_at(6, {-10, 0, 5}), body_at(7, {0, 10, 5}),
                               body_at(8, {0, -10, 5}, {}, 1), body_at(12, {10, 10, 5}, {}, 1)});
      s.assembly.representation = representation;
      const auto t = tetrahedra_of(s);
      const double sat = sat_depth(t[0], t[1]);
      ASSERT_GT(sat, 1e-3) << off;
      const auto found = initial_overlaps(s);
      ASSERT_EQ(found.size(), 1u) << off;
      EXPECT_EQ(found[0].body, 1);
      EXPECT_EQ(found[0].other, 0);
      EXPECT_NEAR(found[0].depth_m, sat, 1e-6) << off;
    }
  }
}

TEST(InitialContacts, BodiesInTheirSlotsShareAPortVertexAndAreFine) {
  // A 1-assembly as four Tetracopters in their exact slots: each pair meets at one vertex.
  const assembly::ModuleGeometry g = assembly::module_geometry(assembly::ModuleSpec{});
  std::vector<scenario::InitialBody> modules;
  for (int m = 0; m < 4; ++m) {
    const Eigen::Vector3d c = Eigen::Vector3d(0, 0, 2) + assembly::module_centre_lattice(assembly::ModuleId{m}, 1)
                                                             .position(g.submodule_circumradius_m);
    modules.push_back(body_at(m, {c.x(), c.y(), c.z()}));
  }
  const auto s = scenario_of(1, modules);
  const auto all = initial_overlaps(s, -1.0);  // at 2 m up, the six touching pairs alone
  ASSERT_EQ(all.size(), 6u);
  for (const auto& o : all) {
    EXPECT_NE(o.other, kGround);
    // Bullet meets vertex to vertex in the colliders' margins: 0 to within 0.02 mm.
    EXPECT_NEAR(o.depth_m, 0.0, 2e-5) << o.body << " and " << o.other;
  }
  EXPECT_TRUE(initial_overlaps(s).empty());
  // A 2-assembly as four 1-assemblies in their slots, in both representations.
  for (const auto representation : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    std::vector<scenario::InitialBody> groups;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d c = Eigen::Vector3d(0, 0, 3);
      c += 2.0 * assembly::vertex_directions()[static_cast<std::size_t>(k)] * g.module_circumradius_m;
      groups.push_back(body_at(4 * k, {c.x(), c.y(), c.z()}, {}, 1));
    }
    auto s2 = scenario_of(2, groups);
    s2.assembly.representation = representation;
    EXPECT_TRUE(initial_overlaps(s2).empty());
    // Pushed 3 cm towards the first, the second one is inside it (the tips overlap: the depth,
    // the least move that parts them, is less than the push).
    const Eigen::Vector3d towards = (assembly::vertex_directions()[0] - assembly::vertex_directions()[1]).normalized();
    for (int k = 0; k < 3; ++k) s2.initial[1].position_m[static_cast<std::size_t>(k)] += 0.03 * towards[k];
    const auto found = initial_overlaps(s2);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].body, 1);
    EXPECT_EQ(found[0].other, 0);
    EXPECT_NEAR(found[0].depth_m, sat_depth(tetrahedra_of(s2)[0], tetrahedra_of(s2)[1]), 1e-6);
  }
}

TEST(InitialContacts, OverlapsComeInBodyOrderTheGroundFirst) {
  // Body 2 is under the ground and inside body 0; body 3 inside body 1.
  const auto s = scenario_of(1, {body_at(0, {0, 0, 0.15}), body_at(1, {5, 0, 1}), body_at(2, {0.1, 0, 0.05}),
                                 body_at(3, {5.05, 0, 1})});
  const auto found = initial_overlaps(s);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].body, 2);
  EXPECT_EQ(found[0].other, kGround);
  EXPECT_NEAR(found[0].depth_m, kModuleR / 3.0 - 0.05, 1e-12);
  EXPECT_EQ(found[1].body, 2);
  EXPECT_EQ(found[1].other, 0);
  EXPECT_EQ(found[2].body, 3);
  EXPECT_EQ(found[2].other, 1);
}

}  // namespace
}  // namespace ftasim::engine
