// Tests of assembly/allocation: effectiveness columns by hand, hover, priorities and an exhaustive exact solver.
#include "assembly/allocation.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "assembly/rotor_set.h"

// Counts heap allocations so that the test can check allocate() makes none. Replacing the global
// operator new applies to the whole test executable; it only counts and forwards to malloc.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
// GCC sees malloc/free behind new/delete and warns of a mismatch that here is the whole point.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace ftasim::assembly {
namespace {

constexpr double kG_m_s2 = 9.80665;

struct Assembly {
  ModuleSpec spec;
  AssemblyMass mass;
  std::vector<Rotor> rotors;
  Effectiveness b;
};

Assembly make_assembly(int level, ModuleSpec spec = {}) {
  Assembly a;
  a.spec = spec;
  a.mass = assembly_mass(spec, level);
  a.rotors = assembly_rotors(spec, level);
  a.b = effectiveness_matrix(a.rotors, a.mass.total.com_m, spec.rotor.k_thrust_N_per_rad2s2,
                             spec.rotor.k_drag_Nm_per_rad2s2);
  return a;
}

double f_max(const ModuleSpec& spec) { return spec.rotor.speed_max_rad_s * spec.rotor.speed_max_rad_s; }
double f_min(const ModuleSpec& spec) { return spec.rotor.speed_min_rad_s * spec.rotor.speed_min_rad_s; }

std::vector<double> filled(Eigen::Index n, double value) { return std::vector<double>(static_cast<std::size_t>(n), value); }

Eigen::Map<const Eigen::VectorXd> as_vector(const std::vector<double>& v) {
  return {v.data(), static_cast<Eigen::Index>(v.size())};
}

// The four priority levels of an allocation, in physical units.
struct Levels {
  double roll_pitch_Nm, thrust_N, yaw_Nm, distance;
};

Levels levels_of(const Effectiveness& b, const Eigen::VectorXd& f, const Eigen::Vector4d& wrench,
                 const std::vector<double>& preferred) {
  const Eigen::Vector4d r = wrench - b * f;
  return {r.segment<2>(1).norm(), std::abs(r(0)), std::abs(r(3)), (f - as_vector(preferred)).squaredNorm()};
}

TEST(AllocEffectiveness, TwoColumnsOfOneTetracopterByHand) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(0, spec);
  // Geometry from PHYSICS.md 1/1a alone: submodule circumradius r_a = 0.5 sqrt(3/2) a, the bottom
  // submodule centres at r_a p_k with p_k.z = -1/3, so the lower rotor plane is at z = -r_a / 3;
  // lower rotors mu out at azimuths 0, 120, 240 deg, the top rotor on the axis h above the plane.
  const double r_a = 0.5 * std::sqrt(1.5) * 0.24455;
  const double mu = 0.1304, h = 0.1688, z_low = -r_a / 3.0;
  const double kt = 1.716e-6, kd = 0.014 * 1.716e-6;
  const Eigen::Vector3d com = a.mass.total.com_m;
  struct Hand {
    int column;
    Eigen::Vector3d pos;
    double eta;
    int spin;
  };
  const double az2 = 2.0 * M_PI / 3.0;
  for (const Hand& hand : {Hand{1, Eigen::Vector3d(mu * std::cos(az2), mu * std::sin(az2), z_low), 0.38, -1},
                           Hand{3, Eigen::Vector3d(0, 0, z_low + h), 0.56, -1}}) {
    const double t = hand.eta * kt;  // thrust per unit F along +z
    const double dx = hand.pos.x() - com.x(), dy = hand.pos.y() - com.y();
    // (d x t e_z) = (dy t, -dx t, 0); reaction torque -s k_D e_z.
    const Eigen::Vector4d expected(t, dy * t, -dx * t, -hand.spin * kd);
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(a.b(i, hand.column), expected(i), 1e-12 * std::abs(expected(i)) + 1e-20)
          << "column " << hand.column << " row " << i;
  }
}

TEST(AllocHover, LoneTetracopterSpinsAllFourAtTheClosedFormSpeed) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(0, spec);
  const double weight_N = a.mass.total.mass_kg * kG_m_s2;
  // Equal speeds balance: the three lower rotors are 120 deg apart with equal efficiency and the
  // top one is on the axis (the com is on it too), and the spins +1 -1 +1 -1 cancel the drag torque.
  const double w0 = std::sqrt(weight_N / (1.716e-6 * (0.38 + 0.38 + 0.38 + 0.56)));
  Allocator alloc(a.b);
  const auto lower = filled(4, 0.0), upper = filled(4, f_max(spec)), preferred = filled(4, 0.0);
  std::vector<double> f(4);
  const AllocationResult r = alloc.allocate(Eigen::Vector4d(weight_N, 0, 0, 0), lower, upper, preferred, f);
  EXPECT_FALSE(r.saturated);
  EXPECT_TRUE(r.converged);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(std::sqrt(f[j]), w0, 1e-9 * w0) << "rotor " << j;
  EXPECT_NEAR(r.achieved(0), weight_N, 1e-12 * weight_N);
}

// Unbounded case closed form: F = p + W^-1 B^T (B W^-1 B^T)^-1 (v - B p), W = 1.
Eigen::VectorXd min_norm(const Effectiveness& b, const Eigen::Vector4d& v, const Eigen::VectorXd& p) {
  const Eigen::Matrix4d g = b * b.transpose();
  return p + b.transpose() * g.ldlt().solve(v - b * p);
}

TEST(AllocHover, AssembliesMeetTheWrenchWithTheMinimumNormCorrection) {
  for (int level : {1, 2}) {
    const ModuleSpec spec;
    const Assembly a = make_assembly(level, spec);
    const Eigen::Index n = a.b.cols();
    const double weight_N = a.mass.total.mass_kg * kG_m_s2;
    const double arm_m = 0.5 * 0.24455 * (2 << level);  // about the assembly's size: scale of moment errors
    Allocator alloc(a.b);
    std::mt19937_64 rng(7 + level);
    std::uniform_real_distribution<double> u(0.2, 0.5);
    std::vector<double> preferred(static_cast<std::size_t>(n));
    for (auto& p : preferred) p = u(rng) * f_max(spec);
    const auto lower = filled(n, f_min(spec)), upper = filled(n, f_max(spec));
    for (const Eigen::Vector4d& v : {Eigen::Vector4d(weight_N, 0, 0, 0), Eigen::Vector4d(1.1 * weight_N, 0.3, -0.2, 0.1)}) {
      std::vector<double> f(static_cast<std::size_t>(n));
      const AllocationResult r = alloc.allocate(v, lower, upper, preferred, f);
      EXPECT_FALSE(r.saturated);
      EXPECT_EQ(r.iterations, 1);  // one min-norm correction, no bound reached
      const Eigen::Vector4d achieved = a.b * as_vector(f);
      EXPECT_NEAR(achieved(0), v(0), 1e-9 * weight_N);
      for (int i = 1; i < 4; ++i) EXPECT_NEAR(achieved(i), v(i), 1e-9 * weight_N * arm_m) << "row " << i;
      EXPECT_LT((r.achieved - achieved).norm(), 1e-12 * weight_N);
      const Eigen::VectorXd expected = min_norm(a.b, v, as_vector(preferred));
      EXPECT_LT((as_vector(f) - expected).cwiseAbs().maxCoeff(), 1e-9 * f_max(spec)) << "level " << level;
    }
  }
}

// With bounds active but the wrench achievable, optimality is F = clamp(p + B^T lambda) for one
// lambda (KKT of min |F - p|^2 s.t. B F = v, box). Recover lambda from the interior rotors and check.
TEST(AllocHover, AchievableWithActiveBoundsSatisfiesTheKktConditions) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(2, spec);
  const Eigen::Index n = a.b.cols();
  const double fm = f_max(spec);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Allocator alloc(a.b);
  int cases_with_clamps = 0;
  for (int c = 0; c < 20; ++c) {
    std::vector<double> lower(n), upper(n), preferred(n), f(n);
    Eigen::VectorXd inside(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      lower[j] = (0.05 + 0.2 * u(rng)) * fm;
      upper[j] = lower[j] + (0.1 + 0.4 * u(rng)) * fm;
      inside(j) = lower[j] + u(rng) * (upper[j] - lower[j]);
      preferred[j] = u(rng) * fm;
    }
    const Eigen::Vector4d v = a.b * inside;
    const AllocationResult r = alloc.allocate(v, lower, upper, preferred, f);
    ASSERT_FALSE(r.saturated);
    const Eigen::Map<const Eigen::VectorXd> fv(f.data(), n);
    const Eigen::Vector4d achieved = a.b * fv;
    EXPECT_LT((achieved - v).cwiseAbs().maxCoeff(), 1e-9 * v.cwiseAbs().maxCoeff());
    std::vector<Eigen::Index> interior;
    int clamped = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      ASSERT_GE(f[j], lower[j]);
      ASSERT_LE(f[j], upper[j]);
      if (f[j] > lower[j] && f[j] < upper[j]) interior.push_back(j); else ++clamped;
    }
    cases_with_clamps += clamped > 0;
    Eigen::MatrixXd bi(interior.size(), 4);
    Eigen::VectorXd di(interior.size());
    for (std::size_t k = 0; k < interior.size(); ++k) {
      bi.row(static_cast<Eigen::Index>(k)) = a.b.col(interior[k]).transpose();
      di(static_cast<Eigen::Index>(k)) = f[interior[k]] - preferred[interior[k]];
    }
    const Eigen::Vector4d lambda = bi.colPivHouseholderQr().solve(di);
    EXPECT_LT((bi * lambda - di).cwiseAbs().maxCoeff(), 1e-7 * fm) << "case " << c;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double z = preferred[j] + a.b.col(j).dot(lambda);
      if (f[j] == lower[j]) {
        EXPECT_LE(z, lower[j] + 1e-7 * fm) << "case " << c << " rotor " << j;
      }
      if (f[j] == upper[j]) {
        EXPECT_GE(z, upper[j] - 1e-7 * fm) << "case " << c << " rotor " << j;
      }
    }
  }
  EXPECT_GT(cases_with_clamps, 10);  // the cases do exercise active bounds
}

// ---- Exhaustive exact solver for small rotor sets ----

// Lexicographic least squares on the free rotors (no bounds), by a null-space chain in F space:
// each level is solved in the null space of the levels before it, then the distance to p.
Eigen::VectorXd lexicographic_free(const Effectiveness& b, const Eigen::Vector4d& target,
                                   const std::vector<int>& free, const Eigen::VectorXd& p) {
  const int m = static_cast<int>(free.size());
  Eigen::MatrixXd bs(4, m);
  for (int k = 0; k < m; ++k) bs.col(k) = b.col(free[k]);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  Eigen::MatrixXd basis = Eigen::MatrixXd::Identity(m, m);
  const std::vector<std::vector<int>> level_rows = {{1, 2}, {0}, {3}};
  for (const auto& rows : level_rows) {
    if (basis.cols() == 0) break;
    Eigen::MatrixXd rows_b(rows.size(), m);
    Eigen::VectorXd rhs(rows.size());
    double row_norm = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      rows_b.row(static_cast<Eigen::Index>(i)) = bs.row(rows[i]);
      rhs(static_cast<Eigen::Index>(i)) = target(rows[i]);
      row_norm = std::max(row_norm, b.row(rows[i]).norm());
    }
    const Eigen::MatrixXd a = rows_b * basis;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    int rank = 0;
    for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i) rank += svd.singularValues()(i) > 1e-9 * row_norm;
    const Eigen::VectorXd res = rhs - rows_b * x;
    Eigen::VectorXd z = Eigen::VectorXd::Zero(basis.cols());
    for (int i = 0; i < rank; ++i)
      z += svd.matrixV().col(i) * (svd.matrixU().col(i).dot(res) / svd.singularValues()(i));
    x += basis * z;
    basis = (basis * svd.matrixV().rightCols(basis.cols() - rank)).eval();
  }
  Eigen::VectorXd ps(m);
  for (int k = 0; k < m; ++k) ps(k) = p(free[k]);
  if (basis.cols() > 0) x += basis * (basis.transpose() * (ps - x));  // orthonormal basis: projection
  return x;
}

struct Exhaustive {
  Eigen::VectorXd f;
  Levels levels;
};

// Every pattern of (at lower, at upper, free) per rotor; the lexicographic optimum is the free
// solution of the pattern of its own interior rotors, so it is among the feasible candidates.
Exhaustive exhaustive(const Effectiveness& b, const Eigen::Vector4d& v, const std::vector<double>& lower,
                      const std::vector<double>& upper, const std::vector<double>& preferred,
                      const Eigen::Vector4d& tol) {
  const int n = static_cast<int>(b.cols());
  int patterns = 1;
  for (int j = 0; j < n; ++j) patterns *= 3;
  const Eigen::VectorXd p = as_vector(preferred);
  Exhaustive best{Eigen::VectorXd(), {INFINITY, INFINITY, INFINITY, INFINITY}};
  for (int code = 0; code < patterns; ++code) {
    Eigen::VectorXd f(n);
    std::vector<int> free;
    bool skip = false;
    for (int j = 0, c = code; j < n; ++j, c /= 3) {
      const int s = c % 3;
      if (lower[j] == upper[j] && s != 0) skip = true;
      if (s == 0) {
        f(j) = lower[j];
      } else if (s == 1) {
        f(j) = upper[j];
      } else {
        free.push_back(j);
      }
    }
    if (skip) continue;
    Eigen::Vector4d target = v;
    for (int j = 0; j < n; ++j)
      if (std::find(free.begin(), free.end(), j) == free.end()) target -= b.col(j) * f(j);
    const Eigen::VectorXd x = lexicographic_free(b, target, free, p);
    bool feasible = true;
    for (std::size_t k = 0; k < free.size(); ++k) {
      const int j = free[k];
      const double slack = 1e-10 * (upper[j] - lower[j]);
      if (x(k) < lower[j] - slack || x(k) > upper[j] + slack) feasible = false;
      f(j) = std::clamp(x(static_cast<Eigen::Index>(k)), lower[j], upper[j]);
    }
    if (!feasible) continue;
    const Levels l = levels_of(b, f, v, preferred);
    const double lv[4] = {l.roll_pitch_Nm, l.thrust_N, l.yaw_Nm, l.distance};
    const double bv[4] = {best.levels.roll_pitch_Nm, best.levels.thrust_N, best.levels.yaw_Nm, best.levels.distance};
    for (int k = 0; k < 4; ++k) {
      if (lv[k] < bv[k] - tol(k)) {
        best = {f, l};
        break;
      }
      if (lv[k] > bv[k] + tol(k)) break;
    }
  }
  return best;
}

// A random rotor set: positions in a 0.3 m disc, axes +z, random spins and efficiencies.
Effectiveness random_rotor_set(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Rotor> rotors(static_cast<std::size_t>(n));
  for (auto& r : rotors) {
    r.pos_m = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng));
    r.axis = Eigen::Vector3d::UnitZ();
    r.spin = u(rng) > 0 ? 1 : -1;
    r.efficiency = 0.5 + 0.2 * u(rng);
  }
  return effectiveness_matrix(rotors, Eigen::Vector3d(0.02 * u(rng), 0.02 * u(rng), 0.0), 1.716e-6, 0.014 * 1.716e-6);
}

TEST(AllocSaturation, MatchesTheExhaustiveExactSolverOnSmallSets) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double fm = f_max(ModuleSpec{});
  int saturated_at[3] = {0, 0, 0}, exact = 0;
  for (const auto& [n, cases] : {std::pair{4, 250}, std::pair{6, 120}}) {
    for (int c = 0; c < cases; ++c) {
      const Effectiveness b = random_rotor_set(n, rng);
      std::vector<double> lower(n), upper(n), preferred(n), f(n);
      Eigen::VectorXd g(n);
      for (int j = 0; j < n; ++j) {
        lower[j] = 0.3 * u(rng) * fm;
        upper[j] = lower[j] + (0.05 + 0.5 * u(rng)) * fm;
        if (u(rng) < 0.08) lower[j] = upper[j] = 0.0;  // a failed rotor
        preferred[j] = u(rng) * fm;
        g(j) = (-0.3 + 1.6 * u(rng)) * fm;
      }
      // Case kinds: random (mostly beyond roll/pitch reach), within reach, and within reach with
      // the thrust or the yaw torque pushed out, so that each priority level is the one that gives.
      const int kind = c % 4;
      if (kind != 0)
        for (int j = 0; j < n; ++j) g(j) = lower[j] + u(rng) * (upper[j] - lower[j]);
      Eigen::Vector4d v = b * g;
      if (kind == 2) v(0) *= 1.0 + u(rng);
      if (kind == 3) v(3) += (u(rng) - 0.5) * b.row(3).cwiseAbs().sum() * fm;
      // Tolerances: 1e-9 of each level's largest possible magnitude, 1e-9 of the distance scale.
      const auto row_scale = [&](int i) { return b.row(i).cwiseAbs().sum() * fm + std::abs(v(i)); };
      const Eigen::Vector4d tol = 1e-9 * Eigen::Vector4d(std::max(row_scale(1), row_scale(2)), row_scale(0),
                                                         row_scale(3), n * fm * fm);
      const Exhaustive e = exhaustive(b, v, lower, upper, preferred, tol);
      const bool e_saturated = e.levels.roll_pitch_Nm > tol(0) || e.levels.thrust_N > tol(1) || e.levels.yaw_Nm > tol(2);
      saturated_at[0] += e.levels.roll_pitch_Nm > tol(0);
      saturated_at[1] += e.levels.roll_pitch_Nm <= tol(0) && e.levels.thrust_N > tol(1);
      saturated_at[2] += e.levels.roll_pitch_Nm <= tol(0) && e.levels.thrust_N <= tol(1) && e.levels.yaw_Nm > tol(2);
      exact += !e_saturated;
      // Both paths: the plain active set, and the Newton predictor first whenever a bound is hit.
      for (const int predictor_min_violations : {1 << 30, 1}) {
        AllocatorOptions options;
        options.predictor_min_violations = predictor_min_violations;
        Allocator alloc(b, options);
        const AllocationResult r = alloc.allocate(v, lower, upper, preferred, f);
        ASSERT_TRUE(r.converged);
        const Eigen::VectorXd fa = as_vector(f);
        for (int j = 0; j < n; ++j) {
          ASSERT_GE(f[j], lower[j]);
          ASSERT_LE(f[j], upper[j]);
        }
        const Levels la = levels_of(b, fa, v, preferred);
        const std::string where = "n " + std::to_string(n) + " case " + std::to_string(c) +
                                  (predictor_min_violations == 1 ? " with predictor" : "");
        EXPECT_NEAR(la.roll_pitch_Nm, e.levels.roll_pitch_Nm, tol(0)) << where;
        EXPECT_NEAR(la.thrust_N, e.levels.thrust_N, tol(1)) << where;
        EXPECT_NEAR(la.yaw_Nm, e.levels.yaw_Nm, tol(2)) << where;
        EXPECT_NEAR(la.distance, e.levels.distance, tol(3)) << where;
        EXPECT_LT((fa - e.f).cwiseAbs().maxCoeff(), 1e-6 * fm) << where;  // the optimum is unique
        EXPECT_EQ(r.saturated, e_saturated) << where;
      }
    }
  }
  // Both regimes are exercised, and the saturated one at every level.
  for (const int count : saturated_at) EXPECT_GT(count, 30);
  EXPECT_GT(exact, 30);
}

// On assemblies too large to enumerate, the two routes to the optimum (the plain active set alone,
// and the Newton predictor first) must agree: the optimum is unique. Random bounds, a few failed
// rotors, wrenches from mild to deep saturation. A consistency check, not an independent one: the
// exhaustive test above is that.
TEST(AllocSaturation, PlainActiveSetAndPredictorAgreeOnAssemblies) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(2, spec);
  const Eigen::Index n = a.b.cols();
  const double fm = f_max(spec);
  AllocatorOptions plain_options, predictor_options;
  plain_options.predictor_min_violations = 1 << 30;
  plain_options.max_iterations = 100000;
  predictor_options.predictor_min_violations = 1;
  Allocator plain(a.b, plain_options), predictor(a.b, predictor_options);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int saturated = 0;
  for (int c = 0; c < 40; ++c) {
    std::vector<double> lower(n), upper(n), preferred(n), f1(n), f2(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      lower[j] = 0.2 * u(rng) * fm;
      upper[j] = lower[j] + (0.2 + 0.6 * u(rng)) * fm;
      preferred[j] = u(rng) * fm;
    }
    for (int k = 0; k < 3; ++k) {
      const auto j = static_cast<std::size_t>(u(rng) * n);
      lower[j] = upper[j] = 0.0;
    }
    Eigen::Vector4d reach = Eigen::Vector4d::Zero();
    for (Eigen::Index j = 0; j < n; ++j) reach += a.b.col(j).cwiseAbs() * 0.5 * (upper[j] - lower[j]);
    const Eigen::Vector4d v(2 * reach(0) * (0.3 + 0.9 * u(rng)), reach(1) * (u(rng) - 0.5), reach(2) * (u(rng) - 0.5),
                            reach(3) * (u(rng) - 0.5));
    const AllocationResult r1 = plain.allocate(v, lower, upper, preferred, f1);
    const AllocationResult r2 = predictor.allocate(v, lower, upper, preferred, f2);
    ASSERT_TRUE(r1.converged && r2.converged) << "case " << c;
    EXPECT_EQ(r1.saturated, r2.saturated) << "case " << c;
    EXPECT_LT((as_vector(f1) - as_vector(f2)).cwiseAbs().maxCoeff(), 1e-9 * fm) << "case " << c;
    for (Eigen::Index j = 0; j < n; ++j) {
      ASSERT_GE(f2[j], lower[j]);
      ASSERT_LE(f2[j], upper[j]);
    }
    saturated += r1.saturated;
  }
  EXPECT_GT(saturated, 10);
  EXPECT_LT(saturated, 35);
}

// A slowly turning wrench from hover into saturation and back: warm starts give the cold answer
// with fewer iterations, and the same call sequence gives the same bits.
TEST(AllocWarmStart, FollowsTheColdAnswerWithFewerIterations) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(2, spec);
  const Eigen::Index n = a.b.cols();
  const auto lower = filled(n, f_min(spec)), upper = filled(n, f_max(spec)), preferred = filled(n, 0.4 * f_max(spec));
  Eigen::Vector4d reach = Eigen::Vector4d::Zero();
  for (Eigen::Index j = 0; j < n; ++j) reach += a.b.col(j).cwiseAbs() * 0.5 * (upper[j] - lower[j]);
  AllocatorOptions warm_options;
  warm_options.warm_start = true;
  Allocator cold(a.b), warm(a.b, warm_options), warm_again(a.b, warm_options);
  std::vector<double> fc(n), fw(n), fw2(n);
  long cold_iterations = 0, warm_iterations = 0;
  int saturated = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.03 * k;
    const Eigen::Vector4d v(2 * reach(0) * (0.55 + 0.5 * std::sin(0.5 * t)), 0.4 * reach(1) * std::cos(t),
                            0.4 * reach(2) * std::sin(t), 0.3 * reach(3) * std::sin(2 * t));
    const AllocationResult rc = cold.allocate(v, lower, upper, preferred, fc);
    const long before = g_allocations.load();
    const AllocationResult rw = warm.allocate(v, lower, upper, preferred, fw);
    EXPECT_EQ(g_allocations.load(), before) << "warm allocate() used the heap";
    warm_again.allocate(v, lower, upper, preferred, fw2);
    ASSERT_TRUE(rc.converged && rw.converged) << "step " << k;
    EXPECT_LT((as_vector(fc) - as_vector(fw)).cwiseAbs().maxCoeff(), 1e-9 * f_max(spec)) << "step " << k;
    EXPECT_EQ(std::memcmp(fw.data(), fw2.data(), sizeof(double) * n), 0) << "step " << k;
    cold_iterations += rc.iterations;
    warm_iterations += rw.iterations;
    saturated += rc.saturated;
  }
  EXPECT_GT(saturated, 30);
  EXPECT_LT(saturated, 170);
  EXPECT_LT(warm_iterations, cold_iterations);
}

// Thrust-to-roll conflict: at full thrust every rotor is at its upper bound, so any roll torque
// costs thrust. Then thrust against yaw: near full thrust a yaw torque needs the CW rotors slower.
TEST(AllocPriority, RollBeforeThrustBeforeYaw) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(1, spec);
  const Eigen::Index n = a.b.cols();
  const auto lower = filled(n, f_min(spec)), upper = filled(n, f_max(spec));
  const Eigen::VectorXd up = as_vector(upper);
  const double thrust_max_N = a.b.row(0).dot(up);
  // Largest roll torque: every rotor with a positive Mx entry at upper, the rest at lower.
  double roll_max_Nm = 0;
  for (Eigen::Index j = 0; j < n; ++j) roll_max_Nm += a.b(1, j) * (a.b(1, j) > 0 ? upper[j] : lower[j]);
  Allocator alloc(a.b);
  const auto preferred = filled(n, 0.5 * f_max(spec));
  std::vector<double> f(n);

  const Eigen::Vector4d roll_and_full_thrust(thrust_max_N, 0.3 * roll_max_Nm, 0, 0);
  AllocationResult r = alloc.allocate(roll_and_full_thrust, lower, upper, preferred, f);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.achieved(1), roll_and_full_thrust(1), 1e-9 * roll_max_Nm);
  EXPECT_NEAR(r.achieved(2), 0.0, 1e-9 * roll_max_Nm);
  EXPECT_LT(r.achieved(0), thrust_max_N - 0.01 * thrust_max_N);  // thrust given up, and not a little

  // Yaw demand at 98 % thrust: the thrust is kept, the yaw torque given up (part of it).
  double yaw_max_Nm = 0;
  for (Eigen::Index j = 0; j < n; ++j) yaw_max_Nm += a.b(3, j) * (a.b(3, j) > 0 ? upper[j] : lower[j]);
  const Eigen::Vector4d yaw_and_thrust(0.98 * thrust_max_N, 0, 0, 0.5 * yaw_max_Nm);
  r = alloc.allocate(yaw_and_thrust, lower, upper, preferred, f);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.achieved(0), yaw_and_thrust(0), 1e-9 * thrust_max_N);
  EXPECT_NEAR(r.achieved(1), 0.0, 1e-9 * roll_max_Nm);
  EXPECT_NEAR(r.achieved(2), 0.0, 1e-9 * roll_max_Nm);
  EXPECT_LT(r.achieved(3), 0.9 * yaw_and_thrust(3));
  EXPECT_GT(r.achieved(3), 0.0);  // as much yaw as the thrust leaves, not none

  // Both torques achievable alone at hover thrust: nothing is given up.
  const Eigen::Vector4d moderate(0.5 * thrust_max_N, 0.2 * roll_max_Nm, 0, 0.2 * yaw_max_Nm);
  r = alloc.allocate(moderate, lower, upper, preferred, f);
  EXPECT_FALSE(r.saturated);
  EXPECT_LT((r.achieved - moderate).cwiseAbs().maxCoeff(), 1e-9 * thrust_max_N);
}

TEST(AllocFault, FailedRotorIsExactlyOffAndTheOneAssemblyStillHovers) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(1, spec);
  const Eigen::Index n = a.b.cols();
  ASSERT_EQ(n, 16);
  const double weight_N = a.mass.total.mass_kg * kG_m_s2;
  auto lower = filled(n, f_min(spec)), upper = filled(n, f_max(spec));
  const int failed = 5;
  lower[failed] = upper[failed] = 0.0;
  const auto preferred = filled(n, 0.0);
  std::vector<double> f(n);
  Allocator alloc(a.b);
  const AllocationResult r = alloc.allocate(Eigen::Vector4d(weight_N, 0, 0, 0), lower, upper, preferred, f);
  EXPECT_EQ(f[failed], 0.0);
  EXPECT_FALSE(r.saturated);
  EXPECT_NEAR(r.achieved(0), weight_N, 1e-9 * weight_N);
  EXPECT_LT(r.achieved.tail<3>().cwiseAbs().maxCoeff(), 1e-9 * weight_N);
  for (Eigen::Index j = 0; j < n; ++j) {
    EXPECT_GE(f[j], lower[j]);
    EXPECT_LE(f[j], upper[j]);
  }
  EXPECT_TRUE(can_hover(a.b, weight_N, lower, upper));
}

// A lone Tetracopter with rotor k failed has 3 unknowns for 4 equalities: (T, Mx, My) alone fix
// the three remaining F uniquely, so hover needs that solution to be in [0, w_max^2] and to give
// zero yaw as well. Computed: a failed lower rotor leaves two lower rotors 120 deg apart that must
// both be 0 to cancel roll and pitch, so the top rotor carries all the weight (F = mg / (0.56 k_T),
// within w_max) and its drag torque is unbalanced; a failed top rotor leaves three equal lower
// rotors whose spins (+1 -1 +1) do not cancel. Either way the yaw equation fails.
TEST(AllocFault, LoneTetracopterCannotHoverWithAnyRotorFailed) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(0, spec);
  const double weight_N = a.mass.total.mass_kg * kG_m_s2;
  const auto upper_all = filled(4, f_max(spec));
  EXPECT_TRUE(can_hover(a.b, weight_N, filled(4, 0.0), upper_all));
  for (int k = 0; k < 4; ++k) {
    Eigen::Matrix3d m;
    std::vector<int> left;
    for (int j = 0; j < 4; ++j)
      if (j != k) left.push_back(j);
    for (int c = 0; c < 3; ++c) m.col(c) = a.b.block<3, 1>(0, left[c]);
    const Eigen::Vector3d f3 = m.fullPivLu().solve(Eigen::Vector3d(weight_N, 0, 0));
    double yaw_Nm = 0;
    for (int c = 0; c < 3; ++c) yaw_Nm += a.b(3, left[c]) * f3(c);
    bool within = true;
    for (int c = 0; c < 3; ++c) within = within && f3(c) >= -1e-6 && f3(c) <= f_max(spec);
    EXPECT_TRUE(within) << "rotor " << k + 1 << " failed: the (T, Mx, My) solution is within bounds";
    EXPECT_GT(std::abs(yaw_Nm), 0.01) << "rotor " << k + 1 << " failed: its yaw torque is not zero";
    if (k < 3) {  // the two remaining lower rotors are off, the top one carries the weight
      EXPECT_NEAR(f3(0), 0.0, 1e-6 * f_max(spec));
      EXPECT_NEAR(f3(1), 0.0, 1e-6 * f_max(spec));
      EXPECT_NEAR(f3(2), weight_N / (0.56 * 1.716e-6), 1e-9 * f_max(spec));
    }
    auto lower = filled(4, 0.0), upper = upper_all;
    lower[k] = upper[k] = 0.0;
    EXPECT_FALSE(can_hover(a.b, weight_N, lower, upper)) << "rotor " << k + 1;
  }
}

TEST(AllocFault, NoNanWhenEveryRotorFailedOrAnAxisHasNoAuthority) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(1, spec);
  const Eigen::Index n = a.b.cols();
  const double weight_N = a.mass.total.mass_kg * kG_m_s2;
  {
    const auto zero = filled(n, 0.0), preferred = filled(n, 1e6);
    std::vector<double> f(n, -1.0);
    Allocator alloc(a.b);
    const AllocationResult r = alloc.allocate(Eigen::Vector4d(weight_N, 0.1, 0, 0), zero, zero, preferred, f);
    for (double x : f) EXPECT_EQ(x, 0.0);
    EXPECT_TRUE(r.saturated);
    EXPECT_TRUE(r.achieved.allFinite());
    EXPECT_EQ(r.achieved, Eigen::Vector4d::Zero());
    EXPECT_FALSE(can_hover(a.b, weight_N, zero, zero));
  }
  {
    // No drag torque: the yaw row is zero, a rank-3 set. Yaw is given up, the rest met.
    ModuleSpec no_drag;
    no_drag.rotor.k_drag_Nm_per_rad2s2 = 0.0;
    const Assembly z = make_assembly(1, no_drag);
    const auto lower = filled(n, 0.0), upper = filled(n, f_max(spec)), preferred = filled(n, 0.0);
    std::vector<double> f(n);
    Allocator alloc(z.b);
    const Eigen::Vector4d v(weight_N, 0.2, -0.1, 0.05);
    const AllocationResult r = alloc.allocate(v, lower, upper, preferred, f);
    for (double x : f) EXPECT_TRUE(std::isfinite(x));
    EXPECT_TRUE(r.saturated);
    EXPECT_LT((r.achieved - v).head<3>().cwiseAbs().maxCoeff(), 1e-9 * weight_N);
    EXPECT_EQ(r.achieved(3), 0.0);
    EXPECT_TRUE(can_hover(z.b, weight_N, lower, upper));  // zero yaw is asked and zero is what it has
  }
}

// A call that needs the predictor (large saturated set) and one that does not, each twice on two
// allocators: outputs bit-identical, and allocate() makes no heap allocation.
TEST(AllocDeterminism, RepeatedCallsAreBitIdenticalAndAllocationFree) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(3, spec);
  const Eigen::Index n = a.b.cols();
  const double weight_N = a.mass.total.mass_kg * kG_m_s2;
  const auto lower = filled(n, f_min(spec)), upper = filled(n, f_max(spec));
  std::vector<double> preferred(n);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& p : preferred) p = u(rng) * f_max(spec);
  const double thrust_max_N = a.b.row(0).dot(as_vector(upper));
  Allocator first(a.b), second(a.b);
  for (const Eigen::Vector4d& v : {Eigen::Vector4d(weight_N, 1.0, -2.0, 0.5),
                                   Eigen::Vector4d(0.97 * thrust_max_N, 40.0, 25.0, 20.0)}) {
    std::vector<double> f1(n), f2(n), f3(n);
    const long before = g_allocations.load();
    const AllocationResult r1 = first.allocate(v, lower, upper, preferred, f1);
    const AllocationResult r2 = first.allocate(v, lower, upper, preferred, f2);
    const AllocationResult r3 = second.allocate(v, lower, upper, preferred, f3);
    EXPECT_EQ(g_allocations.load(), before) << "allocate() used the heap";
    EXPECT_EQ(std::memcmp(f1.data(), f2.data(), sizeof(double) * n), 0);
    EXPECT_EQ(std::memcmp(f1.data(), f3.data(), sizeof(double) * n), 0);
    EXPECT_EQ(std::memcmp(r1.achieved.data(), r3.achieved.data(), sizeof(double) * 4), 0);
    EXPECT_EQ(r1.iterations, r2.iterations);
    EXPECT_EQ(r1.saturated, r3.saturated);
  }
}

// One const allocator, a workspace per caller (the engine's bodies on several threads): each
// workspace gives the one-off answer bit for bit, a cold-started call does not depend on what
// another call left in its workspace, and a warm-started one carries its warm start in it.
TEST(AllocDeterminism, AWorkspacePerCallerGivesTheOneOffAnswer) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(2, spec);
  const Eigen::Index n = a.b.cols();
  const auto lower = filled(n, f_min(spec)), upper = filled(n, f_max(spec)), preferred = filled(n, 0.4 * f_max(spec));
  const double thrust_max_N = a.b.row(0).dot(as_vector(upper));
  const Eigen::Vector4d hover(a.mass.total.mass_kg * kG_m_s2, 0.1, -0.2, 0.05), hard(0.97 * thrust_max_N, 30.0, 20.0, 10.0);
  Allocator one_off(a.b);
  const Allocator shared(a.b);
  AllocatorWorkspace used = shared.workspace(), fresh = shared.workspace();
  std::vector<double> f_one_off(n), f_used(n), f_fresh(n);
  shared.allocate(hard, lower, upper, preferred, f_used, used);  // leaves a saturated active set in `used`
  EXPECT_TRUE(used.has_previous);
  one_off.allocate(hover, lower, upper, preferred, f_one_off);
  shared.allocate(hover, lower, upper, preferred, f_used, used);
  shared.allocate(hover, lower, upper, preferred, f_fresh, fresh);
  EXPECT_EQ(std::memcmp(f_one_off.data(), f_used.data(), sizeof(double) * n), 0);
  EXPECT_EQ(std::memcmp(f_one_off.data(), f_fresh.data(), sizeof(double) * n), 0);
  // Warm-started, the workspace is what the next call starts from: a copy of it answers as it does.
  AllocatorOptions warm_options;
  warm_options.warm_start = true;
  const Allocator warm(a.b, warm_options);
  AllocatorWorkspace w = warm.workspace();
  warm.allocate(hard, lower, upper, preferred, f_used, w);
  AllocatorWorkspace copy = w;
  std::vector<double> f_copy(n);
  const AllocationResult r = warm.allocate(hard, lower, upper, preferred, f_used, w);
  const AllocationResult rc = warm.allocate(hard, lower, upper, preferred, f_copy, copy);
  EXPECT_EQ(r.iterations, rc.iterations);
  EXPECT_EQ(std::memcmp(f_used.data(), f_copy.data(), sizeof(double) * n), 0);
}

// `out` may alias `preferred` (the last command fed back as the next preference).
TEST(AllocDeterminism, OutMayAliasPreferred) {
  const ModuleSpec spec;
  const Assembly a = make_assembly(1, spec);
  const Eigen::Index n = a.b.cols();
  const auto lower = filled(n, f_min(spec)), upper = filled(n, f_max(spec));
  const Eigen::Vector4d v(a.mass.total.mass_kg * kG_m_s2, 0.5, 0.2, -0.1);
  Allocator alloc(a.b);
  const std::vector<double> preferred(n, 3e6);
  std::vector<double> separate(n), inplace = preferred;
  alloc.allocate(v, lower, upper, preferred, separate);
  alloc.allocate(v, lower, upper, inplace, inplace);
  EXPECT_EQ(separate, inplace);
}

}  // namespace
}  // namespace ftasim::assembly
