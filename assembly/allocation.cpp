// Control allocation: effectiveness matrix, and an exact lexicographic active-set allocator with a Newton predictor.
#include "assembly/allocation.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>
#ifdef FTASIM_ALLOC_DEBUG
#include <cstdio>
#include <iostream>
#endif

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
// Long steps (flip_batch) only while this few rotors are free: each prefix checks all of them.
constexpr Eigen::Index kBatchMaxFree = 8;
// Predictor: residual penalties 1/eps per row (scaled rows, unit-diagonal Gram), so each
// priority level weighs 1e4 times the next and the distance to `preferred` least.
const Eigen::Vector4d kPredictorEps(1e-8, 1e-12, 1e-12, 1e-4);
constexpr int kLineSearchSteps = 12;
#ifdef FTASIM_ALLOC_TUNE
int env_int(const char* name, int def) { const char* v = std::getenv(name); return v ? std::atoi(v) : def; }
double env_double(const char* name, double def) { const char* v = std::getenv(name); return v ? std::atof(v) : def; }
const int kPredictorStages = env_int("STAGES", 5);
const double kPredictorStageFactor = env_double("FACTOR", 100.0);
const int kPredictorNewtonPerStage = env_int("NEWTON", 6);
const int kPredictorLastStage = env_int("LAST", 0);
const double kEpsScale = env_double("EPSSCALE", 1.0);
const double kRhoUp = env_double("RHOUP", 0.0);
const double kRhoMin = env_double("RHOMIN", 1e-6);
const double kTau0 = env_double("TAU0", 0.0);
const double kTauFactor = env_double("TAUF", 10.0);
const int kTauStages = env_int("TSTAGES", 0);
#else
constexpr int kPredictorStages = 5;
constexpr double kPredictorStageFactor = 100.0;
constexpr int kPredictorNewtonPerStage = 6;
constexpr int kPredictorLastStage = 0;
constexpr double kEpsScale = 1.0;
constexpr double kRhoUp = 0.0;
constexpr double kRhoMin = 1e-6;
constexpr double kTau0 = 0.0;
constexpr double kTauFactor = 10.0;
constexpr int kTauStages = 0;
#endif

}  // namespace

// One free-set subproblem, solved without bounds: F*_S = p_S + W^-1 B_S^T lambda with B_S F*_S
// the lexicographically closest point to `target` that the free rotors can reach.
struct Allocator::Subproblem {
  Eigen::Vector4d lambda = Eigen::Vector4d::Zero();
  Eigen::Vector4d residual = Eigen::Vector4d::Zero();  // target - reached, scaled rows
  Eigen::Matrix4d projector = Eigen::Matrix4d::Identity();  // H: target -> reached (linear)
  Eigen::Matrix4d gram_pinv = Eigen::Matrix4d::Zero();      // G^+ (rank-deficient case only)
  bool full_rank = true;
};

struct Allocator::Call {
  Eigen::Vector4d target;  // D * wrench
  std::span<const double> lower, upper, preferred;
  Eigen::Index fixed_count = 0;    // lower == upper
  Eigen::Index clamped_count = 0;  // held on a bound by the active set
  int iterations = 0;
  bool predictor_left = true;
  bool out_of_iterations = false;
};

Allocator::Allocator(Effectiveness b, AllocatorOptions options)
    : b_(std::move(b)),
      max_iterations_(options.max_iterations),
      predictor_min_violations_(options.predictor_min_violations) {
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
  gram_all_.setZero();
  for (Eigen::Index j = 0; j < n; ++j) gram_all_.noalias() += weight_inv_(j) * scaled_.col(j) * scaled_.col(j).transpose();

  f_.setZero(n);
  trial_.setZero(n);
  status_.assign(static_cast<std::size_t>(n), kFree);
  trial_status_.assign(static_cast<std::size_t>(n), kFree);
  free_list_.assign(static_cast<std::size_t>(n), 0);
  candidates_.reserve(static_cast<std::size_t>(n));
}

void Allocator::start(Call& call) {
  const Eigen::Index n = rotor_count();
  call.fixed_count = 0;
  call.clamped_count = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const double lo = call.lower[i], hi = call.upper[i];
    assert(lo <= hi);
    if (lo == hi) {
      f_(j) = lo;
      status_[i] = kFixed;
      ++call.fixed_count;
    } else {
      f_(j) = std::clamp(call.preferred[i], lo, hi);
      status_[i] = kFree;  // free even when clamp() put it on a bound: the first step decides
    }
  }
}

// Gram matrix of the free rotors and the target left for them when they sit at `preferred`.
void Allocator::subproblem_sums(const Call& call, Eigen::Matrix4d& gram, Eigen::Vector4d& target) const {
  const Eigen::Index n = rotor_count();
  // Summing the smaller set is cheaper; subtracting from the all-rotor Gram loses ~1e-16 absolute,
  // far below kRankTol.
  const bool sum_free = 2 * (call.fixed_count + call.clamped_count) > n;
  gram = sum_free ? Eigen::Matrix4d::Zero() : gram_all_;
  Eigen::Vector4d reached = Eigen::Vector4d::Zero();
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const auto col = scaled_.col(j);
    if (status_[i] == kFree) {
      reached.noalias() += call.preferred[i] * col;
      if (sum_free) gram.noalias() += weight_inv_(j) * col * col.transpose();
    } else {
      reached.noalias() += f_(j) * col;
      if (!sum_free) gram.noalias() -= weight_inv_(j) * col * col.transpose();
    }
  }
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
    free_dirs -= k * free_dirs;  // (P E P)^+ E P = projector onto range(P E P), since P E P = (E P)^T (E P)
  }
  const Eigen::Vector4d reached = h * target;
#ifdef FTASIM_ALLOC_DEBUG
  {
    Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", ",\n", "[", "]", "[", "]");
    std::cerr << "G=np.array(" << gram.format(fmt) << ")\nc=np.array(" << target.transpose().format(fmt) << ")\nH=np.array(" << h.format(fmt) << ")\n";
  }
#endif
  s.lambda = gram_pinv * reached;
  s.residual = target - reached;
  s.projector = h;
  s.gram_pinv = gram_pinv;
  return s;
}

// Which clamped rotor to free: one whose move off its bound (free rotors re-optimised) improves
// the lexicographic objective at first order. Column part u = (I - H) b_j is what the free rotors
// cannot compensate; level k changes by -2 eps sigma (E_k r).(E_k u) + eps^2 |E_k u|^2. With
// `collect`, every candidate at an unmet level also goes to candidates_, for flip_batch().
Eigen::Index Allocator::release_candidate(const Call& call, const Subproblem& sub, bool collect) {
  Eigen::Index best = -1;
  int best_level = 4;
  double best_rate = 0;
  candidates_.clear();
  const Eigen::Index n = rotor_count();
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const std::int8_t st = status_[i];
    if (st != kLower && st != kUpper) continue;
    const double sigma = st == kLower ? 1.0 : -1.0;  // the inward direction
    const Eigen::Vector4d col = scaled_.col(j);
    int level_hit = 3;  // 3: only the distance to `preferred` changes
    double rate = 0;
    if (!sub.full_rank) {
      const Eigen::Vector4d u = col - sub.projector * col;
      const double col_norm = col.norm();
      bool blocked = false;
      for (int k = 0; k < 3 && level_hit == 3 && !blocked; ++k) {
        const Eigen::Vector4d uk = level_part(u, kLevels[k]);
        const double uk_norm = uk.norm();
        if (uk_norm <= kUncompensatedTol * col_norm) continue;
        const Eigen::Vector4d rk = level_part(sub.residual, kLevels[k]);
        const double a = sigma * rk.dot(uk);
        if (a > kDescentTol * rk.norm() * uk_norm) {
          level_hit = k;
          rate = a / uk_norm;
        } else {
          blocked = true;  // this level would get worse (at first or second order)
        }
      }
      if (blocked) continue;
      if (collect && level_hit < 3) candidates_.push_back({level_hit, rate, j});
    }
    if (level_hit == 3) {
      const double pull = weight_(j) * (f_(j) - call.preferred[i]);
      const double push = col.dot(sub.lambda);
      const double g = sigma * (pull - push);  // d/d eps of sum W (F - p)^2, halved
      if (!(g < -kDescentTol * (std::abs(pull) + std::abs(push)))) continue;
      rate = -g * std::sqrt(weight_inv_(j));
    }
    if (level_hit < best_level || (level_hit == best_level && rate > best_rate)) {
      best = j;
      best_level = level_hit;
      best_rate = rate;
    }
  }
  return best;
}

// Long step at an unmet level with few free rotors (the bang-bang regime, where the exact phase
// would otherwise move one rotor per iteration): flip clamped candidates to their other bound in
// order of rate, as many as keep the free rotors' re-optimised values within bounds, and keep
// the prefix that leaves the smallest residual at that level. Each flip changes the level by
// -Delta u exactly (H is linear and the free set unchanged), so the result is the subproblem
// optimum of the new clamp pattern and strictly better. Returns how many it flipped.
Eigen::Index Allocator::flip_batch(const Call& call, const Subproblem& sub) {
  if (candidates_.size() < 2) return 0;
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
    if (a.level != b.level) return a.level < b.level;
    if (a.rate != b.rate) return a.rate > b.rate;
    return a.rotor < b.rotor;
  });
  const Level& level = kLevels[static_cast<std::size_t>(candidates_.front().level)];
  const Eigen::Matrix4d reach = sub.gram_pinv * sub.projector;  // lambda = G^+ H target
  const Eigen::Matrix4d uncompensated = Eigen::Matrix4d::Identity() - sub.projector;
  Eigen::Vector4d shift = Eigen::Vector4d::Zero();  // sum of b_j Delta_j over the flips so far
  Eigen::Vector4d residual = level_part(sub.residual, level);
  double best_objective = residual.squaredNorm();
  std::size_t best_count = 0;
  for (std::size_t m = 0; m < candidates_.size(); ++m) {
    const Candidate& c = candidates_[m];
    if (c.level != candidates_.front().level) break;
    const auto i = static_cast<std::size_t>(c.rotor);
    const double delta = status_[i] == kLower ? call.upper[i] - call.lower[i] : call.lower[i] - call.upper[i];
    if (!std::isfinite(delta)) break;
    const Eigen::Vector4d col = scaled_.col(c.rotor);
    shift.noalias() += delta * col;
    residual.noalias() -= delta * level_part(uncompensated * col, level);
    bool free_ok = true;
    const Eigen::Vector4d dlambda = reach * shift;
    for (Eigen::Index k = 0; k < free_count_ && free_ok; ++k) {
      const Eigen::Index q = free_list_[static_cast<std::size_t>(k)];
      const auto qi = static_cast<std::size_t>(q);
      const double fq = f_(q) - weight_inv_(q) * scaled_.col(q).dot(dlambda);
      const double slack = kBoundTol * (call.upper[qi] - call.lower[qi]);
      free_ok = fq >= call.lower[qi] - slack && fq <= call.upper[qi] + slack;
    }
    if (!free_ok) break;
    const double objective = residual.squaredNorm();
    if (objective < best_objective) {
      best_objective = objective;
      best_count = m + 1;
    }
  }
  if (best_count < 2) return 0;  // a single flip is what the plain release does, and safer
  shift.setZero();
  for (std::size_t m = 0; m < best_count; ++m) {
    const auto j = candidates_[m].rotor;
    const auto i = static_cast<std::size_t>(j);
    const bool to_upper = status_[i] == kLower;
    shift.noalias() += (to_upper ? call.upper[i] - call.lower[i] : call.lower[i] - call.upper[i]) * scaled_.col(j);
    f_(j) = to_upper ? call.upper[i] : call.lower[i];
    status_[i] = to_upper ? kUpper : kLower;
  }
  const Eigen::Vector4d dlambda = reach * shift;
  for (Eigen::Index k = 0; k < free_count_; ++k) {
    const Eigen::Index q = free_list_[static_cast<std::size_t>(k)];
    const auto qi = static_cast<std::size_t>(q);
    f_(q) = std::clamp(f_(q) - weight_inv_(q) * scaled_.col(q).dot(dlambda), call.lower[qi], call.upper[qi]);
  }
  return static_cast<Eigen::Index>(best_count);
}

// Primal active set on the exact lexicographic objective: every iterate lies within the bounds,
// the objective never increases, each iteration is one or two passes and a 4x4 solve.
bool Allocator::exact_phase(Call& call) {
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

    // Ratio test along the segment from f_ to the subproblem optimum.
    double alpha = 1.0;
    Eigen::Index block = -1;
    std::int8_t block_status = kFree;
    int violators = 0;
    free_count_ = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const auto i = static_cast<std::size_t>(j);
      if (status_[i] != kFree) continue;
      free_list_[static_cast<std::size_t>(free_count_++)] = j;
      const double lo = call.lower[i], hi = call.upper[i];
      double t = call.preferred[i] + weight_inv_(j) * scaled_.col(j).dot(sub.lambda);
      const double slack = kBoundTol * (hi - lo);
      if (t > hi) {
        if (t - hi <= slack) {
          t = hi;
        } else {
          ++violators;
          const double a = (hi - f_(j)) / (t - f_(j));
          if (a < alpha) alpha = a, block = j, block_status = kUpper;
        }
      } else if (t < lo) {
        if (lo - t <= slack) {
          t = lo;
        } else {
          ++violators;
          const double a = (lo - f_(j)) / (t - f_(j));
          if (a < alpha) alpha = a, block = j, block_status = kLower;
        }
      }
      trial_(j) = t;
    }

#ifdef FTASIM_ALLOC_DEBUG
    std::fprintf(stderr, "exact it %d: full_rank %d block %ld alpha %.3g violators %d clamped %ld  r %.6g %.6g %.6g %.6g\n", call.iterations, sub.full_rank, (long)block, alpha, violators, (long)call.clamped_count,
                 sub.residual(0), sub.residual(1), sub.residual(2), sub.residual(3));
#endif
    if (block >= 0) {
      // Many rotors outside their bounds: let the predictor guess the whole active set at once.
      if (call.predictor_left && violators >= predictor_min_violations_) {
        call.predictor_left = false;
        predict(call, sub.lambda, n - call.fixed_count - call.clamped_count - violators);
        continue;
      }
      for (Eigen::Index j = 0; j < n; ++j) {
        const auto i = static_cast<std::size_t>(j);
        if (status_[i] != kFree) continue;
        f_(j) = std::clamp(f_(j) + alpha * (trial_(j) - f_(j)), call.lower[i], call.upper[i]);
      }
      const auto bi = static_cast<std::size_t>(block);
      f_(block) = block_status == kUpper ? call.upper[bi] : call.lower[bi];
      status_[bi] = block_status;
      ++call.clamped_count;
      continue;
    }

    for (Eigen::Index j = 0; j < n; ++j)
      if (status_[static_cast<std::size_t>(j)] == kFree) f_(j) = trial_(j);
    if (call.clamped_count == 0) return true;
    const Eigen::Index release = release_candidate(call, sub, !sub.full_rank && free_count_ <= kBatchMaxFree);
    if (release < 0) return true;
    {
      const Eigen::Index flipped = flip_batch(call, sub);
#ifdef FTASIM_ALLOC_DEBUG
      std::fprintf(stderr, "  release %ld candidates %zu flipped %ld free %ld level %d\n", (long)release, candidates_.size(), (long)flipped,
                   (long)free_count_, candidates_.empty() ? -1 : candidates_.front().level);
#endif
      if (flipped > 0) continue;
    }
    status_[static_cast<std::size_t>(release)] = kFree;
    --call.clamped_count;
  }
}

// One pass of the predictor's dual: F(lambda) = clamp(p + W^-1 B^T lambda) into trial_ and
// trial_status_, the Gram of its free rotors and the dual gradient target - B F - eps lambda.
Allocator::DualCounts Allocator::evaluate_dual(const Call& call, const Eigen::Vector4d& eps, double tau_rel,
                                               const Eigen::Vector4d& lambda, bool sum_free,
                                               Eigen::Matrix4d& gram, Eigen::Vector4d& gradient) {
  const Eigen::Index n = rotor_count();
  gram = sum_free ? Eigen::Matrix4d::Zero() : gram_all_;
  Eigen::Vector4d reached = Eigen::Vector4d::Zero();
  DualCounts counts;
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const auto col = scaled_.col(j);
    std::int8_t st;
    double f;
    double w;  // dF/dz: 1 free, 0 clamped, in between inside a smoothing window
    if (status_[i] == kFixed) {
      st = kFixed;
      f = call.lower[i];
      w = 0;
    } else {
      const double z = call.preferred[i] + weight_inv_(j) * col.dot(lambda);
      const double lo = call.lower[i], hi = call.upper[i];
      const double tau = tau_rel * (hi - lo);
      if (tau > 0 && std::isfinite(tau) && z + tau > lo && z - tau < hi) {
        // Mean of clamp over [z - tau, z + tau]: the clamp smoothed over a window.
        const double a = z - tau, b = z + tau;
        const double in_lo = std::max(a, lo), in_hi = std::min(b, hi);
        double sum = 0.5 * (in_hi * in_hi - in_lo * in_lo);
        if (a < lo) sum += lo * (lo - a);
        if (b > hi) sum += hi * (b - hi);
        f = sum / (2 * tau);
        w = (in_hi - in_lo) / (2 * tau);
        st = kFree;  // within reach of the window: the exact phase starts it free
      } else {
        st = z <= lo ? kLower : (z >= hi ? kUpper : kFree);
        f = std::clamp(z, lo, hi);
        w = st == kFree ? 1.0 : 0.0;
      }
    }
    counts.changed += st != status_[i];
    counts.free += w > 0;
    trial_status_[i] = st;
    trial_(j) = f;
    reached.noalias() += f * col;
    if (sum_free) {
      if (w > 0) gram.noalias() += (w * weight_inv_(j)) * col * col.transpose();
    } else if (w < 1) {
      gram.noalias() -= ((1 - w) * weight_inv_(j)) * col * col.transpose();
    }
  }
  gradient = call.target - reached - eps.cwiseProduct(lambda);
  return counts;
}

// Predictor: semismooth Newton on the dual of the weighted problem
//   min 1/2 sum W (F - p)^2 + 1/2 sum_i r_i^2 / eps_i  over the box,
// whose levels are 1e4 apart. It changes any number of clamps per iteration, so it finds the
// active set in a handful of passes; the exact phase then corrects the few rotors it misjudged.
// Deep in saturation the dual is nearly piecewise linear (curvature eps only), where one Newton
// step from a mild solution would cross thousands of kinks; so eps comes down in stages from
// 1e8 times its final value, each stage warm-started from the last. The line search uses the
// dual's directional derivative only (function values carry 1/eps and lose the small terms).
void Allocator::predict(Call& call, const Eigen::Vector4d& lambda0, Eigen::Index expected_free) {
  const Eigen::Index n = rotor_count();
  // Sum the Gram over whichever set the last pass found smaller.
  bool sum_free = 2 * expected_free < n;
  Eigen::Vector4d lambda = lambda0;
  Eigen::Matrix4d gram;
  Eigen::Vector4d gradient;
  const int total_stages = kPredictorStages + kTauStages;
  for (int stage_i = 0; stage_i < total_stages; ++stage_i) {
    const int stage = std::max(kPredictorLastStage, kPredictorStages - 1 - stage_i);
    const int tau_stage = stage_i - (kPredictorStages - 1);  // >= 0 once eps reached its last stage
    const double tau_rel = (kTauStages > 0 && tau_stage < kTauStages) ? kTau0 * std::pow(kTauFactor, -std::max(0, tau_stage)) : 0.0;
    const Eigen::Vector4d eps = kEpsScale * kPredictorEps * std::pow(kPredictorStageFactor, stage);
    sum_free = 2 * evaluate_dual(call, eps, tau_rel, lambda, sum_free, gram, gradient).free < n;
    std::swap(f_, trial_);
    std::swap(status_, trial_status_);
    double rho = 0.0;
    for (int newton = 0; newton < kPredictorNewtonPerStage && call.iterations < max_iterations_; ++newton) {
      ++call.iterations;
      const Eigen::Vector4d step =
          (Eigen::Matrix4d(eps.asDiagonal()) + (1.0 - rho) * gram + rho * gram_all_).llt().solve(gradient);
      const double slope = step.dot(gradient);
      if (!(slope > 0)) break;
      // h(a) = d(lambda + a step): h' is non-increasing and piecewise linear, so regula falsi
      // (Illinois) on h' from the bracket [0, 1] lands near the ray's maximum.
      DualCounts counts;
      Eigen::Matrix4d trial_gram;
      Eigen::Vector4d trial_gradient;
      double alpha = 1.0;
      counts = evaluate_dual(call, eps, tau_rel, lambda + step, sum_free, trial_gram, trial_gradient);
      double slope_at = step.dot(trial_gradient);
      bool accepted = slope_at >= -1e-10 * slope;
      double lo = 0.0, hi = 1.0, h_lo = slope, h_hi = slope_at;
      int side = 0;
      for (int k = 0; !accepted && k < kLineSearchSteps; ++k) {
        alpha = lo - h_lo * (hi - lo) / (h_hi - h_lo);
        if (!(alpha > lo && alpha < hi)) alpha = 0.5 * (lo + hi);
        counts = evaluate_dual(call, eps, tau_rel, lambda + alpha * step, sum_free, trial_gram, trial_gradient);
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
        counts = evaluate_dual(call, eps, tau_rel, lambda + alpha * step, sum_free, trial_gram, trial_gradient);
        accepted = true;
      }
#ifdef FTASIM_ALLOC_DEBUG
      std::fprintf(stderr, "  stage %d newton %d alpha %g changed %ld free %ld\n", stage, newton, alpha,
                   (long)counts.changed, (long)counts.free);
#endif
      if (!accepted) break;
      if (kRhoUp > 0) {
        if (alpha < 0.25) rho = std::min(1.0, std::max(kRhoMin, rho * kRhoUp));
        else if (alpha == 1.0 && slope_at > 0.5 * slope) rho /= kRhoUp;
      }
      lambda += alpha * step;
      gram = trial_gram;
      gradient = trial_gradient;
      std::swap(f_, trial_);
      std::swap(status_, trial_status_);
      sum_free = 2 * counts.free < n;
      if (alpha == 1.0 && counts.changed == 0) break;  // same piece of the piecewise quadratic: its optimum
    }
  }
#ifdef FTASIM_ALLOC_DEBUG
  {
    Eigen::Vector4d reached = scaled_ * f_;
    std::fprintf(stderr, "predictor: iters %d  resid %g %g %g %g  lambda %g %g %g %g\n", call.iterations,
                 (call.target - reached)(0), (call.target - reached)(1), (call.target - reached)(2), (call.target - reached)(3),
                 lambda(0), lambda(1), lambda(2), lambda(3));
  }
#endif
  // f_ and status_ hold the last accepted point.
  call.clamped_count = 0;
  for (const std::int8_t st : status_) call.clamped_count += st == kLower || st == kUpper;
}

AllocationResult Allocator::allocate(const Eigen::Vector4d& wrench, std::span<const double> lower,
                                     std::span<const double> upper, std::span<const double> preferred,
                                     std::span<double> out) {
  const Eigen::Index n = rotor_count();
  assert(static_cast<Eigen::Index>(lower.size()) == n && static_cast<Eigen::Index>(upper.size()) == n);
  assert(static_cast<Eigen::Index>(preferred.size()) == n && static_cast<Eigen::Index>(out.size()) == n);
  Call call;
  call.target = row_scale_.cwiseProduct(wrench);
  call.lower = lower;
  call.upper = upper;
  call.preferred = preferred;
  start(call);
  AllocationResult result;
  result.converged = exact_phase(call);
  result.iterations = call.iterations;

  Eigen::Vector4d achieved = Eigen::Vector4d::Zero();
  Eigen::Vector4d magnitude = Eigen::Vector4d::Zero();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double f = f_(j);
    achieved.noalias() += f * b_.col(j);
    magnitude.noalias() += std::abs(f) * b_.col(j).cwiseAbs();
    out[static_cast<std::size_t>(j)] = f;
  }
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
