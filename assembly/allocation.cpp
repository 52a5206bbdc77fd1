// Control allocation: effectiveness matrix, and an exact lexicographic active-set allocator with a Newton predictor.
#include "assembly/allocation.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace ftasim::assembly {

Effectiveness effectiveness_matrix(std::span<const Rotor> rotors, const Eigen::Vector3d& com_m,
                                   double k_thrust_N_per_rad2s2, double k_drag_Nm_per_rad2s2) {
  Effectiveness b(4, static_cast<Eigen::Index>(rotors.size()));
  for (std::size_t j = 0; j < rotors.size(); ++j) {
    const Rotor& r = rotors[j];
    const Eigen::Vector3d force_N = r.efficiency * k_thrust_N_per_rad2s2 * r.axis;
    const Eigen::Vector3d torque_Nm =
        (r.pos_m - com_m).cross(force_N) - r.spin * k_drag_Nm_per_rad2s2 * r.axis;
    const auto col = static_cast<Eigen::Index>(j);
    b(0, col) = force_N.z();
    b.block<3, 1>(1, col) = torque_Nm;
  }
  return b;
}

namespace {

// Wrench rows: 0 thrust, 1 roll (Mx), 2 pitch (My), 3 yaw (Mz). Priority levels, first to last.
struct Level {
  int first_row;
  int rows;  // consecutive rows from first_row
};
constexpr std::array<Level, 3> kLevels = {{{1, 2}, {0, 1}, {3, 1}}};

Eigen::Vector4d level_part(const Eigen::Vector4d& x, const Level& level) {
  Eigen::Vector4d out = Eigen::Vector4d::Zero();
  out.segment(level.first_row, level.rows) = x.segment(level.first_row, level.rows);
  return out;
}

// Gram pivots or eigenvalues below this, relative to its largest diagonal entry, count as zero:
// far above rounding (1e-16), far below any real control authority.
constexpr double kRankTol = 1e-11;
// cos^2 of the angle between a level's rows and the free rotors' reachable wrenches below which
// that level cannot be moved at all.
constexpr double kSubspaceTol = 1e-10;
// A candidate that overshoots a bound by this fraction of the box width is taken as on it.
constexpr double kBoundTol = 1e-12;
// Release test: a column part below this fraction of the column counts as compensated by the
// free rotors; a directional derivative below this fraction of its Cauchy-Schwarz bound as zero.
constexpr double kUncompensatedTol = 1e-9;
constexpr double kDescentTol = 1e-9;
// Saturated: some row misses its target by more than this fraction of the sum of the magnitudes
// of that row's contributions.
constexpr double kSaturatedTol = 1e-9;
// Predictor: residual penalties 1/eps per row (scaled rows, unit-diagonal Gram), so each
// priority level weighs 1e4 times the next and the distance to `preferred` least.
const Eigen::Vector4d kPredictorEps(1e-8, 1e-12, 1e-12, 1e-4);
constexpr int kPredictorStages = 4;            // continuation: eps_final * 100^4 ... 100^0
constexpr double kPredictorStageFactor = 100.0;
constexpr int kDirectNewton = 4;               // steps at eps_final before falling back to stages
constexpr int kStageNewton = 6;                // per intermediate stage
constexpr int kFinalNewton = 8;
constexpr int kLineSearchSteps = 12;

// Sum of w c c^T over columns c, upper triangle only: ten multiply-adds per column, inlined
// (Eigen's 4x4 outer product goes through a generic product call per column).
struct SymSum {
  double s00 = 0, s01 = 0, s02 = 0, s03 = 0, s11 = 0, s12 = 0, s13 = 0, s22 = 0, s23 = 0, s33 = 0;
  void add(const double* c, double w) {
    const double w0 = w * c[0], w1 = w * c[1], w2 = w * c[2], w3 = w * c[3];
    s00 += w0 * c[0], s01 += w0 * c[1], s02 += w0 * c[2], s03 += w0 * c[3];
    s11 += w1 * c[1], s12 += w1 * c[2], s13 += w1 * c[3];
    s22 += w2 * c[2], s23 += w2 * c[3];
    s33 += w3 * c[3];
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m;
    m << s00, s01, s02, s03, s01, s11, s12, s13, s02, s12, s22, s23, s03, s13, s23, s33;
    return m;
  }
};

}  // namespace

// One free-set subproblem, solved without bounds: F*_S = p_S + W^-1 B_S^T lambda with B_S F*_S
// the lexicographically closest point to `target` that the free rotors can reach.
struct Allocator::Subproblem {
  Eigen::Vector4d lambda = Eigen::Vector4d::Zero();
  Eigen::Vector4d residual = Eigen::Vector4d::Zero();  // target - reached, scaled rows
  Eigen::Matrix4d projector = Eigen::Matrix4d::Identity();  // H: target -> reached (linear)
  bool full_rank = true;
};

struct Allocator::Call {
  Eigen::Vector4d target;  // D * wrench
  std::span<const double> lower, upper, preferred;
  Eigen::Index fixed_count = 0;    // lower == upper
  Eigen::Index clamped_count = 0;  // held on a bound by the active set
  Eigen::Index last_released = -1;
  Eigen::Index tabu_count = 0;     // entries of the workspace's tabu_list in use
  AllocatorWorkspace* work = nullptr;
  int iterations = 0;
  bool predictor_left = true;
  bool out_of_iterations = false;
};

Allocator::Allocator(Effectiveness b, AllocatorOptions options)
    : b_(std::move(b)),
      max_iterations_(options.max_iterations),
      predictor_min_violations_(options.predictor_min_violations),
      warm_start_(options.warm_start) {
  const Eigen::Index n = b_.cols();
  assert(options.roll_weight > 0 && options.pitch_weight > 0);
  assert(options.rotor_weights.empty() || static_cast<Eigen::Index>(options.rotor_weights.size()) == n);
  weight_ = Eigen::VectorXd::Ones(n);
  if (!options.rotor_weights.empty()) {
    for (Eigen::Index j = 0; j < n; ++j) {
      assert(options.rotor_weights[static_cast<std::size_t>(j)] > 0);
      weight_(j) = options.rotor_weights[static_cast<std::size_t>(j)];
    }
  }
  weight_inv_ = weight_.cwiseInverse();

  // Roll and pitch share one scale, so the first level's norm stays the one the options define;
  // thrust and yaw are single-row levels, where a scale changes the numbers but not the answer.
  const Eigen::Vector4d priority_weight(1.0, options.roll_weight, options.pitch_weight, 1.0);
  Eigen::Vector4d norm2 = Eigen::Vector4d::Zero();
  for (Eigen::Index j = 0; j < n; ++j) norm2 += (priority_weight.cwiseProduct(b_.col(j))).cwiseAbs2() * weight_inv_(j);
  const auto inv_sqrt_or_one = [](double x) { return x > 0 ? 1.0 / std::sqrt(x) : 1.0; };
  const double rp = inv_sqrt_or_one(std::max(norm2(1), norm2(2)));
  row_scale_ = Eigen::Vector4d(inv_sqrt_or_one(norm2(0)), options.roll_weight * rp, options.pitch_weight * rp,
                               inv_sqrt_or_one(norm2(3)));
  scaled_ = row_scale_.asDiagonal() * b_;
  SymSum all;
  for (Eigen::Index j = 0; j < n; ++j) all.add(scaled_.data() + 4 * j, weight_inv_(j));
  gram_all_ = all.matrix();
  own_ = workspace();
}

AllocatorWorkspace Allocator::workspace() const {
  const Eigen::Index n = b_.cols();
  AllocatorWorkspace w;
  w.f.setZero(n);
  w.trial.setZero(n);
  w.status.assign(static_cast<std::size_t>(n), kFree);
  w.trial_status.assign(static_cast<std::size_t>(n), kFree);
  w.tabu.assign(static_cast<std::size_t>(n), 0);
  w.tabu_list.assign(static_cast<std::size_t>(n), 0);
  return w;
}

void Allocator::start(Call& call) const {
  AllocatorWorkspace& w = *call.work;
  const Eigen::Index n = rotor_count();
  const bool warm = warm_start_ && w.has_previous;
  call.fixed_count = 0;
  call.clamped_count = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const double lo = call.lower[i], hi = call.upper[i];
    assert(lo <= hi);
    const std::int8_t previous = w.status[i];
    if (lo == hi) {
      w.f(j) = lo;
      w.status[i] = kFixed;
      ++call.fixed_count;
    } else if (warm && (previous == kLower || previous == kUpper)) {
      w.f(j) = previous == kLower ? lo : hi;  // the last call's clamp, on this call's bound
      ++call.clamped_count;
    } else {
      // Free even when clamp() puts it on a bound: the first step decides.
      w.f(j) = std::clamp(warm && previous == kFree ? w.f(j) : call.preferred[i], lo, hi);
      w.status[i] = kFree;
    }
  }
}

// Gram matrix of the free rotors and the target left for them when they sit at `preferred`.
void Allocator::subproblem_sums(const Call& call, Eigen::Matrix4d& gram, Eigen::Vector4d& target) const {
  AllocatorWorkspace& w = *call.work;
  const Eigen::Index n = rotor_count();
  // Summing the smaller set is cheaper; subtracting from the all-rotor Gram loses ~1e-16 absolute,
  // far below kRankTol.
  const bool sum_free = 2 * (call.fixed_count + call.clamped_count) > n;
  SymSum sum;
  // B times (F of clamped rotors, p of free ones), even and odd rotors in separate sums: one
  // running sum is bound by the add latency (see PartialSums in engine/partial_sums.h).
  Eigen::Vector4d reached_even = Eigen::Vector4d::Zero(), reached_odd = Eigen::Vector4d::Zero();
  const double* b = scaled_.data();
  const auto term = [&](Eigen::Index j, Eigen::Vector4d& reached) {
    const auto i = static_cast<std::size_t>(j);
    const bool free = w.status[i] == kFree;
    const double f = free ? call.preferred[i] : w.f(j);
    reached.noalias() += f * Eigen::Map<const Eigen::Vector4d>(b + 4 * j);
    if (free == sum_free) sum.add(b + 4 * j, weight_inv_(j));
  };
  Eigen::Index j = 0;
  for (; j + 1 < n; j += 2) {
    term(j, reached_even);
    term(j + 1, reached_odd);
  }
  if (j < n) term(j, reached_even);
  const Eigen::Vector4d reached = reached_even + reached_odd;
  gram = sum_free ? sum.matrix() : Eigen::Matrix4d(gram_all_ - sum.matrix());
  target = call.target - reached;
}

Allocator::Subproblem Allocator::solve_subproblem(const Eigen::Matrix4d& gram, const Eigen::Vector4d& target,
                                                  Eigen::Index free_rotors) const {
  Subproblem s;
  const double scale = gram.diagonal().maxCoeff();
  if (!(scale > 0)) {  // no free rotor moves any row
    s.residual = target;
    s.projector.setZero();
    s.full_rank = false;
    return s;
  }
  // Common case: the free rotors span all four rows, every row is met and H = I. Fewer than four
  // free rotors cannot; otherwise the pivots of a diagonally pivoted LDL^T reveal the rank (a plain
  // Cholesky can leave a rounding-size eigenvalue as a 1e-12 last pivot after a small one).
  if (free_rotors >= 4) {
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(gram);
    const Eigen::Vector4d d = ldlt.vectorD();
    if (ldlt.info() == Eigen::Success && d.minCoeff() > kRankTol * d.maxCoeff()) {
      s.lambda = ldlt.solve(target);
      return s;
    }
  }
  // Rank deficient: y ranges over range(G) only. Project the target level by level: each level
  // is met as closely as the directions left by the levels before it allow.
  s.full_rank = false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(gram);
  const Eigen::Vector4d& values = eig.eigenvalues();
  const double cut = kRankTol * std::max(values(3), scale);
  Eigen::Matrix4d gram_pinv = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d free_dirs = Eigen::Matrix4d::Zero();  // projector onto the directions still free
  for (int i = 0; i < 4; ++i) {
    if (values(i) > cut) {
      const Eigen::Vector4d v = eig.eigenvectors().col(i);
      gram_pinv.noalias() += (v / values(i)) * v.transpose();
      free_dirs.noalias() += v * v.transpose();
    }
  }
  // With P the free-direction projector and E the level's row selector, the level's best step
  // from y is K (target - y), K = (P E P)^+ E; afterwards P loses the directions that step used.
  Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
  for (const Level& level : kLevels) {
    Eigen::Matrix4d k = Eigen::Matrix4d::Zero();
    if (level.rows == 1) {
      const int r = level.first_row;
      const double pii = free_dirs(r, r);
      if (pii > kSubspaceTol) k.col(r) = free_dirs.col(r) / pii;
    } else {
      const int r = level.first_row;
      const Eigen::Matrix<double, 4, 2> m = free_dirs.middleCols<2>(r);
      const Eigen::Matrix2d sub = free_dirs.block<2, 2>(r, r);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig2;
      eig2.computeDirect(sub);
      Eigen::Matrix2d sub_pinv = Eigen::Matrix2d::Zero();
      for (int i = 0; i < 2; ++i) {
        if (eig2.eigenvalues()(i) > kSubspaceTol) {
          const Eigen::Vector2d v = eig2.eigenvectors().col(i);
          sub_pinv.noalias() += (v / eig2.eigenvalues()(i)) * v.transpose();
        }
      }
      k.middleCols<2>(r) = m * sub_pinv;
    }
    h = (Eigen::Matrix4d::Identity() - k) * h + k;
    // (P E P)^+ E P is the projector onto range(P E P), since P E P = (E P)^T (E P). What is left
    // moves none of this level's rows: zero them exactly (so that later, possibly ill-conditioned
    // levels cannot leak into this one), and snap the cancelled difference back to a projector
    // (eigenvalues 0 or 1), or a rounding residue would pass for a free direction.
    free_dirs -= k * free_dirs;
    free_dirs.middleRows(level.first_row, level.rows).setZero();
    free_dirs.middleCols(level.first_row, level.rows).setZero();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> left(free_dirs);
    free_dirs.setZero();
    for (int i = 0; i < 4; ++i) {
      if (left.eigenvalues()(i) > 0.5) {
        const Eigen::Vector4d v = left.eigenvectors().col(i);
        free_dirs.noalias() += v * v.transpose();
      }
    }
  }
  const Eigen::Vector4d reached = h * target;
  s.lambda = gram_pinv * reached;
  s.residual = target - reached;
  s.projector = h;
  return s;
}

// Which clamped rotor to free: one whose move off its bound (free rotors re-optimised) improves
// the lexicographic objective at first order. Column part u = (I - H) b_j is what the free rotors
// cannot compensate; level k changes by -2 eps sigma (E_k r).(E_k u) + eps^2 |E_k u|^2.
Eigen::Index Allocator::release_candidate(const Call& call, const Subproblem& sub, int& candidates) const {
  AllocatorWorkspace& w = *call.work;
  candidates = 0;
  Eigen::Index best = -1;
  int best_level = 4;
  double best_rate = 0;
  const Eigen::Index n = rotor_count();
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const std::int8_t st = w.status[i];
    if ((st != kLower && st != kUpper) || w.tabu[i]) continue;
    const double sigma = st == kLower ? 1.0 : -1.0;  // the inward direction
    const Eigen::Vector4d col = scaled_.col(j);
    int level_hit = 3;  // 3: only the distance to `preferred` changes
    double rate = 0;
    if (!sub.full_rank) {
      const Eigen::Vector4d u = col - sub.projector * col;
      const double col_norm = col.norm();
      bool blocked = false;
      const double u_norm = u.norm();
      for (int k = 0; k < 3 && level_hit == 3 && !blocked; ++k) {
        const Eigen::Vector4d uk = level_part(u, kLevels[k]);
        const double uk_norm = uk.norm();
        // Negligible against the column, or so small a part of the new direction that the
        // subproblem (kSubspaceTol on cos^2) would not see this level in it.
        if (uk_norm <= kUncompensatedTol * col_norm || uk_norm * uk_norm <= 100 * kSubspaceTol * u_norm * u_norm) continue;
        const Eigen::Vector4d rk = level_part(sub.residual, kLevels[k]);
        const double a = sigma * rk.dot(uk);
        if (a > kDescentTol * rk.norm() * uk_norm) {
          // Improvement per unit (weighted) move of F_j: a rotor that helps this level only
          // through a sliver of its column would make the free rotors move enormously for it.
          level_hit = k;
          rate = a * std::sqrt(weight_inv_(j));
        } else {
          blocked = true;  // this level would get worse (at first or second order)
        }
      }
      if (blocked) continue;
    }
    if (level_hit == 3) {
      const double pull = weight_(j) * (w.f(j) - call.preferred[i]);
      const double push = col.dot(sub.lambda);
      const double g = sigma * (pull - push);  // d/d eps of sum W (F - p)^2, halved
      if (!(g < -kDescentTol * (std::abs(pull) + std::abs(push)))) continue;
      rate = -g * std::sqrt(weight_inv_(j));
    }
    ++candidates;
    if (level_hit < best_level || (level_hit == best_level && rate > best_rate)) {
      best = j;
      best_level = level_hit;
      best_rate = rate;
    }
  }
  return best;
}

void Allocator::clear_tabu(Call& call) const {
  AllocatorWorkspace& w = *call.work;
  for (Eigen::Index k = 0; k < call.tabu_count; ++k) w.tabu[static_cast<std::size_t>(w.tabu_list[static_cast<std::size_t>(k)])] = 0;
  call.tabu_count = 0;
}

// Primal active set on the exact lexicographic objective: every iterate lies within the bounds,
// the objective never increases; an iteration is two or three passes over the rotors and a 4x4
// solve. It adds or drops one clamp per iteration, so it hands over to the predictor when many
// would change.
bool Allocator::exact_phase(Call& call) const {
  AllocatorWorkspace& w = *call.work;
  const Eigen::Index n = rotor_count();
  for (;;) {
    if (call.iterations >= max_iterations_) {
      call.out_of_iterations = true;
      return false;
    }
    ++call.iterations;
    Eigen::Matrix4d gram;
    Eigen::Vector4d target;
    subproblem_sums(call, gram, target);
    const Subproblem sub = solve_subproblem(gram, target, n - call.fixed_count - call.clamped_count);

    // Ratio test along the segment from w.f to the subproblem optimum.
    double alpha = 1.0;
    Eigen::Index block = -1;
    std::int8_t block_status = kFree;
    int violators = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const auto i = static_cast<std::size_t>(j);
      if (w.status[i] != kFree) {
        w.trial(j) = w.f(j);  // so that accepting the step below is a swap, not a copy
        continue;
      }
      const double lo = call.lower[i], hi = call.upper[i];
      double t = call.preferred[i] + weight_inv_(j) * scaled_.col(j).dot(sub.lambda);
      const double slack = kBoundTol * (hi - lo);
      if (t > hi) {
        if (t - hi <= slack) {
          t = hi;
        } else {
          ++violators;
          const double a = (hi - w.f(j)) / (t - w.f(j));
          if (a < alpha) alpha = a, block = j, block_status = kUpper;
        }
      } else if (t < lo) {
        if (lo - t <= slack) {
          t = lo;
        } else {
          ++violators;
          const double a = (lo - w.f(j)) / (t - w.f(j));
          if (a < alpha) alpha = a, block = j, block_status = kLower;
        }
      }
      w.trial(j) = t;
    }

    // A release that the very next step undoes at once (rounding in a near-degenerate subproblem)
    // would repeat forever: bar that rotor until some other release makes progress.
    if (call.last_released >= 0) {
      if (block == call.last_released && alpha == 0.0) {
        w.tabu[static_cast<std::size_t>(block)] = 1;
        w.tabu_list[static_cast<std::size_t>(call.tabu_count++)] = block;
      } else if (alpha > 0.0) {
        clear_tabu(call);
      }
    }
    call.last_released = -1;
    if (block >= 0) {
      // Many rotors outside their bounds: let the predictor guess the whole active set at once.
      if (call.predictor_left && violators >= predictor_min_violations_) {
        call.predictor_left = false;
        predict(call, sub.lambda, n - call.fixed_count - call.clamped_count - violators);
        continue;
      }
      for (Eigen::Index j = 0; j < n; ++j) {
        const auto i = static_cast<std::size_t>(j);
        if (w.status[i] != kFree) continue;
        w.f(j) = std::clamp(w.f(j) + alpha * (w.trial(j) - w.f(j)), call.lower[i], call.upper[i]);
      }
      const auto bi = static_cast<std::size_t>(block);
      w.f(block) = block_status == kUpper ? call.upper[bi] : call.lower[bi];
      w.status[bi] = block_status;
      ++call.clamped_count;
      continue;
    }

    w.f.swap(w.trial);  // free rotors take their trial values, the others keep theirs
    if (call.clamped_count == 0) return true;
    int candidates = 0;
    const Eigen::Index release = release_candidate(call, sub, candidates);
    if (release < 0) return true;
    // Many rotors want off their bounds (a warm start from a stale active set): predictor again.
    if (call.predictor_left && candidates >= predictor_min_violations_) {
      call.predictor_left = false;
      predict(call, sub.lambda, n - call.fixed_count - call.clamped_count);
      continue;
    }
    w.status[static_cast<std::size_t>(release)] = kFree;
    --call.clamped_count;
    call.last_released = release;
  }
}

// One pass of the predictor's dual: F(lambda) = clamp(p + W^-1 B^T lambda) into w.trial and
// w.trial_status, the Gram of its free rotors and the dual gradient target - B F - eps lambda.
Allocator::DualCounts Allocator::evaluate_dual(const Call& call, const Eigen::Vector4d& eps,
                                               const Eigen::Vector4d& lambda, bool sum_free,
                                               Eigen::Matrix4d& gram, Eigen::Vector4d& gradient) const {
  AllocatorWorkspace& w = *call.work;
  const Eigen::Index n = rotor_count();
  SymSum sum;
  double r0 = 0, r1 = 0, r2 = 0, r3 = 0;
  DualCounts counts;
  const double l0 = lambda(0), l1 = lambda(1), l2 = lambda(2), l3 = lambda(3);
  const double* col = scaled_.data();
  for (Eigen::Index j = 0; j < n; ++j, col += 4) {
    const auto i = static_cast<std::size_t>(j);
    std::int8_t st;
    double f;
    if (w.status[i] == kFixed) {
      st = kFixed;
      f = call.lower[i];
    } else {
      const double z = call.preferred[i] + weight_inv_(j) * (col[0] * l0 + col[1] * l1 + col[2] * l2 + col[3] * l3);
      const double lo = call.lower[i], hi = call.upper[i];
      st = z <= lo ? kLower : (z >= hi ? kUpper : kFree);
      f = st == kLower ? lo : (st == kUpper ? hi : z);
    }
    counts.changed += st != w.status[i];
    counts.free += st == kFree;
    w.trial_status[i] = st;
    w.trial(j) = f;
    r0 += f * col[0], r1 += f * col[1], r2 += f * col[2], r3 += f * col[3];
    if ((st == kFree) == sum_free) sum.add(col, weight_inv_(j));
  }
  gram = sum_free ? sum.matrix() : Eigen::Matrix4d(gram_all_ - sum.matrix());
  const Eigen::Vector4d reached(r0, r1, r2, r3);
  gradient = call.target - reached - eps.cwiseProduct(lambda);
  return counts;
}

// Predictor: semismooth Newton on the dual of the weighted problem
//   min 1/2 sum W (F - p)^2 + 1/2 sum_i r_i^2 / eps_i  over the box,
// whose levels are 1e4 apart. It changes any number of clamps per iteration, so it finds the
// active set in a handful of passes; the exact phase then corrects the few rotors it misjudged.
// Deep in saturation the dual is nearly piecewise linear (curvature eps only), where one Newton
// step from a mild solution would cross thousands of kinks; if a direct attempt does not settle
// quickly, eps comes down in stages from 1e8 times its final value instead, each stage
// warm-started from the last. The line search uses the dual's directional derivative only
// (function values carry 1/eps and lose the small terms).
bool Allocator::newton_stage(Call& call, const Eigen::Vector4d& eps, int max_steps, bool& sum_free,
                             Eigen::Vector4d& lambda, Eigen::Matrix4d& gram, Eigen::Vector4d& gradient) const {
  AllocatorWorkspace& w = *call.work;
  const Eigen::Index n = rotor_count();
  for (int newton = 0; newton < max_steps && call.iterations < max_iterations_; ++newton) {
    ++call.iterations;
    const Eigen::Vector4d step = (Eigen::Matrix4d(eps.asDiagonal()) + gram).llt().solve(gradient);
    const double slope = step.dot(gradient);
    if (!(slope > 0)) return true;  // at the optimum (to rounding)
    // h(a) = d(lambda + a step): h' is non-increasing and piecewise linear, so regula falsi
    // (Illinois) on h' from the bracket [0, 1] lands near the ray's maximum.
    Eigen::Matrix4d trial_gram;
    Eigen::Vector4d trial_gradient;
    double alpha = 1.0;
    DualCounts counts = evaluate_dual(call, eps, lambda + step, sum_free, trial_gram, trial_gradient);
    double slope_at = step.dot(trial_gradient);
    bool accepted = slope_at >= -1e-10 * slope;
    double lo = 0.0, hi = 1.0, h_lo = slope, h_hi = slope_at;
    int side = 0;
    for (int k = 0; !accepted && k < kLineSearchSteps; ++k) {
      alpha = lo - h_lo * (hi - lo) / (h_hi - h_lo);
      if (!(alpha > lo && alpha < hi)) alpha = 0.5 * (lo + hi);
      counts = evaluate_dual(call, eps, lambda + alpha * step, sum_free, trial_gram, trial_gradient);
      slope_at = step.dot(trial_gradient);
      if (std::abs(slope_at) <= 0.1 * slope) {
        accepted = true;
      } else if (slope_at > 0) {
        lo = alpha, h_lo = slope_at;
        if (side == 1) h_hi *= 0.5;
        side = 1;
      } else {
        hi = alpha, h_hi = slope_at;
        if (side == -1) h_lo *= 0.5;
        side = -1;
      }
    }
    if (!accepted && lo > 0) {  // the last ascending point: the dual rose all the way there
      alpha = lo;
      counts = evaluate_dual(call, eps, lambda + alpha * step, sum_free, trial_gram, trial_gradient);
      accepted = true;
    }
    if (!accepted) return false;
    lambda += alpha * step;
    gram = trial_gram;
    gradient = trial_gradient;
    std::swap(w.f, w.trial);
    std::swap(w.status, w.trial_status);
    sum_free = 2 * counts.free < n;
    if (alpha == 1.0 && counts.changed == 0) return true;  // same piece of the piecewise quadratic: its optimum
  }
  return false;
}

void Allocator::predict(Call& call, const Eigen::Vector4d& lambda0, Eigen::Index expected_free) const {
  AllocatorWorkspace& w = *call.work;
  const Eigen::Index n = rotor_count();
  bool sum_free = 2 * expected_free < n;  // sum the Gram over whichever set is smaller
  Eigen::Vector4d lambda = lambda0;
  Eigen::Matrix4d gram;
  Eigen::Vector4d gradient;
  const Eigen::Vector4d eps_final = kPredictorEps;
  sum_free = 2 * evaluate_dual(call, eps_final, lambda, sum_free, gram, gradient).free < n;
  std::swap(w.f, w.trial);
  std::swap(w.status, w.trial_status);
  if (!newton_stage(call, eps_final, kDirectNewton, sum_free, lambda, gram, gradient)) {
    lambda = lambda0;
    Eigen::Vector4d eps = eps_final * std::pow(kPredictorStageFactor, kPredictorStages);
    sum_free = 2 * evaluate_dual(call, eps, lambda, sum_free, gram, gradient).free < n;
    std::swap(w.f, w.trial);
    std::swap(w.status, w.trial_status);
    for (int stage = kPredictorStages - 1; stage >= 0; --stage) {
      // F(lambda) and the Gram do not depend on eps: only the gradient's eps term changes.
      const Eigen::Vector4d next = eps_final * std::pow(kPredictorStageFactor, stage);
      gradient += (eps - next).cwiseProduct(lambda);
      eps = next;
      newton_stage(call, eps, stage == 0 ? kFinalNewton : kStageNewton, sum_free, lambda, gram, gradient);
    }
  }
  // w.f and w.status hold the last accepted point.
  call.clamped_count = 0;
  for (const std::int8_t st : w.status) call.clamped_count += st == kLower || st == kUpper;
}

AllocationResult Allocator::allocate(const Eigen::Vector4d& wrench, std::span<const double> lower,
                                     std::span<const double> upper, std::span<const double> preferred,
                                     std::span<double> out) {
  return allocate(wrench, lower, upper, preferred, out, own_);
}

AllocationResult Allocator::allocate(const Eigen::Vector4d& wrench, std::span<const double> lower,
                                     std::span<const double> upper, std::span<const double> preferred,
                                     std::span<double> out, AllocatorWorkspace& w) const {
  const Eigen::Index n = rotor_count();
  assert(static_cast<Eigen::Index>(lower.size()) == n && static_cast<Eigen::Index>(upper.size()) == n);
  assert(static_cast<Eigen::Index>(preferred.size()) == n && static_cast<Eigen::Index>(out.size()) == n);
  assert(static_cast<Eigen::Index>(w.status.size()) == n);
  Call call;
  call.work = &w;
  call.target = row_scale_.cwiseProduct(wrench);
  call.lower = lower;
  call.upper = upper;
  call.preferred = preferred;
  start(call);
  AllocationResult result;
  result.converged = exact_phase(call);
  clear_tabu(call);
  w.has_previous = true;
  result.iterations = call.iterations;

  // Even and odd rotors summed apart (add latency, as in subproblem_sums).
  Eigen::Vector4d achieved_even = Eigen::Vector4d::Zero(), achieved_odd = Eigen::Vector4d::Zero();
  Eigen::Vector4d magnitude_even = Eigen::Vector4d::Zero(), magnitude_odd = Eigen::Vector4d::Zero();
  const auto term = [&](Eigen::Index j, Eigen::Vector4d& achieved, Eigen::Vector4d& magnitude) {
    const double f = w.f(j);
    achieved.noalias() += f * b_.col(j);
    magnitude.noalias() += std::abs(f) * b_.col(j).cwiseAbs();
    out[static_cast<std::size_t>(j)] = f;
  };
  Eigen::Index j = 0;
  for (; j + 1 < n; j += 2) {
    term(j, achieved_even, magnitude_even);
    term(j + 1, achieved_odd, magnitude_odd);
  }
  if (j < n) term(j, achieved_even, magnitude_even);
  const Eigen::Vector4d achieved = achieved_even + achieved_odd;
  const Eigen::Vector4d magnitude = magnitude_even + magnitude_odd;
  result.achieved = achieved;
  result.saturated = ((wrench - achieved).cwiseAbs().array() > kSaturatedTol * (magnitude + wrench.cwiseAbs()).array()).any();
  return result;
}

bool can_hover(const Effectiveness& b, double weight_N, std::span<const double> lower,
               std::span<const double> upper) {
  Allocator allocator(b);
  std::vector<double> preferred(lower.size()), out(lower.size());
  for (std::size_t j = 0; j < lower.size(); ++j) {
    const bool finite = std::isfinite(lower[j]) && std::isfinite(upper[j]);
    preferred[j] = finite ? 0.5 * (lower[j] + upper[j]) : std::clamp(0.0, lower[j], upper[j]);
  }
  const AllocationResult r = allocator.allocate(Eigen::Vector4d(weight_N, 0, 0, 0), lower, upper, preferred, out);
  return !r.saturated;
}

}  // namespace ftasim::assembly
