// The minimum fatal failure set: subset search with symmetry, the facet-normal pass, and the bounds beyond it.
#include "assembly/fatal_failures.h"

#include <algorithm>
#include <array>
#include <functional>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "assembly/control_margin.h"
#include "assembly/zonotope_normals.h"

namespace ftasim::assembly {

std::vector<std::vector<int>> hover_symmetries(const HoverProblem& p) {
  const Eigen::Index n = p.rotor_count();
  const double scale = p.per_thrust.cwiseAbs().maxCoeff();
  const double tol = 1e-9 * scale;
  std::vector<std::vector<int>> out;
  std::vector<int> identity(static_cast<std::size_t>(n));
  std::iota(identity.begin(), identity.end(), 0);
  out.push_back(identity);
  constexpr double kPi = 3.14159265358979323846;
  for (int reflect = 0; reflect < 2; ++reflect)
    for (int k = 0; k < 12; ++k)
      for (const double yaw_sign : {1.0, -1.0}) {
        if (reflect == 0 && k == 0 && yaw_sign > 0) continue;  // the identity, already first
        const double a = k * kPi / 6.0, c = std::cos(a), s = std::sin(a);
        Eigen::Matrix2d R;
        if (reflect) R << c, s, s, -c; else R << c, -s, s, c;
        std::vector<int> sigma(static_cast<std::size_t>(n), -1);
        std::vector<char> taken(static_cast<std::size_t>(n), 0);
        bool ok = true;
        for (Eigen::Index j = 0; j < n && ok; ++j) {
          Eigen::Vector4d image;
          image << p.per_thrust(0, j), R * p.per_thrust.block<2, 1>(1, j), yaw_sign * p.per_thrust(3, j);
          ok = false;
          for (Eigen::Index i = 0; i < n; ++i) {
            if (taken[static_cast<std::size_t>(i)]) continue;
            if ((p.per_thrust.col(i) - image).cwiseAbs().maxCoeff() > tol) continue;
            if (std::abs(p.max_thrust_N[static_cast<std::size_t>(i)] - p.max_thrust_N[static_cast<std::size_t>(j)]) >
                1e-9 * p.max_thrust_N[static_cast<std::size_t>(j)])
              continue;
            sigma[static_cast<std::size_t>(j)] = static_cast<int>(i);
            taken[static_cast<std::size_t>(i)] = 1;
            ok = true;
            break;
          }
        }
        if (ok && std::find(out.begin(), out.end(), sigma) == out.end()) out.push_back(std::move(sigma));
      }
  return out;
}

FatalSearch exhaustive_min_fatal(const HoverProblem& p, std::span<const std::vector<int>> symmetries, int max_size) {
  const int n = static_cast<int>(p.rotor_count());
  FatalSearch out;
  out.lower_bound_by = "exhaustive";
  if (!hover_feasibility(p, {}).feasible) {
    out.proven = true;  // nothing to fail: the healthy set cannot hover
    return out;
  }
  std::vector<int> set, image;
  for (int k = 1; k <= std::min(max_size, n); ++k) {
    // k-subsets in lexicographic order; a set is checked only when no symmetry maps it to a
    // lexicographically smaller one (its orbit's representative).
    set.resize(static_cast<std::size_t>(k));
    std::iota(set.begin(), set.end(), 0);
    for (;;) {
      bool canonical = true;
      for (std::size_t s = 1; s < symmetries.size() && canonical; ++s) {
        image.clear();
        for (const int j : set) image.push_back(symmetries[s][static_cast<std::size_t>(j)]);
        std::sort(image.begin(), image.end());
        canonical = !std::lexicographical_compare(image.begin(), image.end(), set.begin(), set.end());
      }
      if (canonical) {
        ++out.nodes;
        if (!hover_feasibility(p, set).feasible) {
          out.lower_bound = out.upper_bound = k;
          out.example_fatal_set = set;
          out.proven = true;
          return out;
        }
      }
      // Next combination.
      int i = k - 1;
      while (i >= 0 && set[static_cast<std::size_t>(i)] == n - k + i) --i;
      if (i < 0) break;
      ++set[static_cast<std::size_t>(i)];
      for (int r = i + 1; r < k; ++r) set[static_cast<std::size_t>(r)] = set[static_cast<std::size_t>(r) - 1] + 1;
    }
    out.lower_bound = k + 1;  // every set of size k keeps hover
  }
  return out;
}

namespace {

// The fewest rotors whose removal puts G outside {z : n.z <= h(n)}: contributions a_j =
// max_j max(0, n.c_j) (in `a`, reordered), removed largest first until the rest, sum(a) -
// removed, falls below n.G by more than the tolerance. Returns INT_MAX when that takes `cap` or
// more. Most normals are rejected before any selection: the m = cap - 1 largest sum to at most
// m max_j a_j and (Cauchy-Schwarz) at most sqrt(m sum_j a_j^2); then unsorted, by their sum.
int greedy_count(std::vector<double>& a, double total, double total_sq, double n_dot_G, double tol, int cap, double largest) {
  const double need = total - n_dot_G + tol;  // removed must exceed this
  if (need < 0) return 0;
  if (cap <= 1 || a.empty() || !(need >= 0)) return std::numeric_limits<int>::max();  // (a NaN normal too)
  const double m_cap = static_cast<double>(cap - 1);
  if (m_cap * largest <= need || m_cap * total_sq <= need * need) return std::numeric_limits<int>::max();
  const auto m = std::min<std::size_t>(static_cast<std::size_t>(cap - 1), a.size());
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(m - 1), a.end(), std::greater<>());
  double top = 0.0;
  for (std::size_t i = 0; i < m; ++i) top += a[i];
  if (top <= need) return std::numeric_limits<int>::max();
  std::sort(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(m), std::greater<>());
  double removed = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    removed += a[i];
    if (removed > need) return static_cast<int>(i) + 1;
  }
  return std::numeric_limits<int>::max();
}

// The greedy set itself for normal n: the indices of the largest contributions, ascending.
std::vector<int> greedy_set(const ZonotopeGenerators& z, const Eigen::Vector4d& n, int count) {
  std::vector<std::pair<double, int>> a;
  for (std::size_t j = 0; j < z.size(); ++j) a.emplace_back(std::max(0.0, n.dot(z.edge(j))), z.rotor[j]);
  std::stable_sort(a.begin(), a.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<int> out;
  for (int i = 0; i < count; ++i) out.push_back(a[static_cast<std::size_t>(i)].second);
  std::sort(out.begin(), out.end());
  return out;
}

// The search state shared by the exact pass and the bounded search: the best count so far and
// the normal that gave it.
struct Best {
  int count = std::numeric_limits<int>::max();
  Eigen::Vector4d normal = Eigen::Vector4d::Zero();
  // The smallest facet value min(h(n) - n.G, h(-n) + n.G) seen: the control margin once every
  // facet normal has been visited.
  double margin = std::numeric_limits<double>::infinity();
};

// Both signs of one unit normal: updates `best`; `plus` and `minus` are scratch.
void visit_normal(const ZonotopeGenerators& z, const Eigen::Vector4d& n, const Eigen::Vector4d& G, double tol,
                  std::vector<double>& plus, std::vector<double>& minus, Best& best) {
  plus.clear();
  minus.clear();
  double total_plus = 0, total_minus = 0, sq_plus = 0, sq_minus = 0, max_plus = 0, max_minus = 0;
  for (std::size_t j = 0; j < z.size(); ++j) {
    const double d = n.dot(z.edge(j));
    if (d > 0) {
      plus.push_back(d);
      total_plus += d;
      sq_plus += d * d;
      max_plus = std::max(max_plus, d);
    } else if (d < 0) {
      minus.push_back(-d);
      total_minus -= d;
      sq_minus += d * d;
      max_minus = std::max(max_minus, -d);
    }
  }
  const double at = n.dot(G);
  best.margin = std::min({best.margin, total_plus - at, total_minus + at});
  const int up = greedy_count(plus, total_plus, sq_plus, at, tol, best.count, max_plus);
  if (up < best.count) best = {up, n};
  const int down = greedy_count(minus, total_minus, sq_minus, -at, tol, best.count, max_minus);
  if (down < best.count) best = {down, -n};
}

// How many of normal n's largest contributions it takes to put G outside {z : n.z <= h(n)},
// the last one counted by the fraction of it needed: a score that falls smoothly as a search
// nears a normal with fewer failures.
double fractional_count(const ZonotopeGenerators& z, const Eigen::Vector4d& n, const Eigen::Vector4d& G) {
  std::vector<double> a;
  double total = 0;
  for (std::size_t j = 0; j < z.size(); ++j) {
    const double d = n.dot(z.edge(j));
    if (d > 0) {
      a.push_back(d);
      total += d;
    }
  }
  double need = total - n.dot(G);
  if (need < 0) return 0.0;
  std::sort(a.begin(), a.end(), std::greater<>());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] >= need) return static_cast<double>(i) + need / a[i];
    need -= a[i];
  }
  return static_cast<double>(a.size()) + 1.0;
}

// 2-assemblies: small enough for the exact facet pass (41 664 triples each).
constexpr int kGroupRotors = 64;

// Certified lower bounds beyond the exact pass, from control_margin_bounds' split of the healthy
// hover t into groups of 64 rotors (2-assemblies): G = sum G_g, G_g = sum over g of t_j c_j.
// Fail a set F; a group g it touches can still make G_g - D_g, D_g = sum over F in g of t_j c_j
// (its other rotors as they were), and a group it leaves alone keeps all of its zonotope Z_g.
// The larger of two consequences:
//  - balls: each Z_g holds a ball of radius r_g about G_g (its exact margin there), and balls
//    add up; G stays attainable when |D| <= the untouched groups' sum of r_g. For |F| = k the
//    worst case is the k largest t_j |c_j| against the total less the k largest r_g.
//  - whole groups: a group keeps G_g itself against fewer failures than its own exact minimum
//    (the facet pass with G_g for G), so no set smaller than the smallest group minimum is fatal.
// The split's residual |sum G_g - G| counts against both: the balls' radii, and the groups'
// shares, whose sum is G only to within it (so it must be within the fatal tolerance, and the
// groups' minima are counted with none). `d` returns the healthy margin's bounds (with the
// reserves, as analyze hover gives them), which the split comes from.
int sub_assembly_lower_bound(const HoverProblem& p, double tol, MarginBounds& d) {
  MarginBudget groups;
  groups.group_rotors = kGroupRotors;
  const HoverFeasibility hover = hover_feasibility(p, {});
  const HoverReserves reserves = hover_reserves(p, {}, hover);
  d = control_margin_bounds(p, {}, groups, hover.feasible ? &reserves : nullptr);
  if (d.split_thrust_N.empty()) return 1;
  const auto descending = [](std::vector<double> v) {
    std::sort(v.begin(), v.end(), std::greater<>());
    return v;
  };
  const Eigen::Index n = p.rotor_count();
  // Per group: its exact minimum, counted with no tolerance.
  int per_group = std::numeric_limits<int>::max();
  std::vector<double> plus, minus;
  for (Eigen::Index first = 0; first < n; first += kGroupRotors) {
    const Eigen::Index last = std::min<Eigen::Index>(n, first + kGroupRotors);
    std::vector<int> others;
    for (Eigen::Index j = 0; j < n; ++j)
      if (j < first || j >= last) others.push_back(static_cast<int>(j));
    const ZonotopeGenerators zg = zonotope_generators(p, others);
    Eigen::Vector4d Gg = Eigen::Vector4d::Zero();
    for (Eigen::Index j = first; j < last; ++j) Gg += d.split_thrust_N[static_cast<std::size_t>(j)] * p.per_thrust.col(j);
    Best best;
    for_each_facet_normal(zg, [&](const Eigen::Vector4d& normal) { visit_normal(zg, normal, Gg, 0.0, plus, minus, best); });
    per_group = std::min(per_group, best.count);
  }
  const int by_group = d.split_residual <= tol ? per_group - 1 : 0;  // every set of this size keeps hover
  // Balls.
  std::vector<double> share;
  for (Eigen::Index j = 0; j < n; ++j) share.push_back(d.split_thrust_N[static_cast<std::size_t>(j)] * p.per_thrust.col(j).norm());
  share = descending(share);
  const std::vector<double> radii = descending(d.group_margins);
  int by_balls = 0;
  double untouched = 0, lost = 0;
  for (const double r : radii) untouched += r;
  for (std::size_t k = 0; k < share.size(); ++k) {
    lost += share[k];
    if (k < radii.size()) untouched -= radii[k];
    if (lost + d.split_residual > untouched) break;
    by_balls = static_cast<int>(k) + 1;
  }
  return std::max(by_group, by_balls) + 1;
}

// A certified lower bound on the minimum over all unit directions n of the greedy count k(n)
// (the fewest rotors whose removal puts G outside {z : n.z <= h(n)}), which is the minimum fatal
// set size: a fatal F has a separating facet normal n with k(n) <= |F|. Branch and bound over
// the sphere: the eight cells of the 4-cube's surface projected onto it, split eight ways. Over
// a cell whose directions lie within angle d of its centre u (d the largest angle to a corner:
// u.x / |x| is quasi-concave, so its minimum over the box is at a corner), each n.c_j lies
// between |c_j| cos(theta_j + d) and |c_j| cos(theta_j - d), theta_j the angle from u to c_j;
// so contribution j is at least max_j max(0, |c_j| cos(theta_j + d)) and n.G at most
// |G| cos(theta_G - d), and no n of the cell has k(n) below the greedy count of those lower ends
// against that upper end. Each cell's centre is scored exactly too (an upper bound and its
// fatal set). Best first by the cell's bound; cells that cannot beat the best count are
// dropped. Returns the smallest bound of the cells left open (the best count when none is).
// The eight first cells are evaluated whatever the budget.
int direction_branch_and_bound(const ZonotopeGenerators& z, const Eigen::Vector4d& G, double tol, std::int64_t node_limit,
                               const std::function<bool()>& keep_going, Best& best, std::int64_t& nodes) {
  const std::size_t m = z.size();
  std::vector<Eigen::Vector4d> unit(m);
  std::vector<double> length(m);
  for (std::size_t j = 0; j < m; ++j) {
    const Eigen::Vector4d e = z.edge(j);
    length[j] = e.norm();
    unit[j] = length[j] > 0 ? Eigen::Vector4d(e / length[j]) : Eigen::Vector4d::Zero();
  }
  const double g_norm = G.norm();
  const Eigen::Vector4d g_unit = g_norm > 0 ? Eigen::Vector4d(G / g_norm) : Eigen::Vector4d::Zero();
  struct Cell {
    int bound;
    int axis;
    double sign;
    std::array<double, 3> lo, hi;
  };
  const auto point = [](const Cell& c, const std::array<double, 3>& x) {
    Eigen::Vector4d v;
    for (int i = 0, k = 0; i < 4; ++i) v(i) = i == c.axis ? c.sign : x[static_cast<std::size_t>(k++)];
    return v;
  };
  std::vector<double> alow(m), plus, minus;
  // The cell's lower bound on k, and its centre scored exactly.
  const auto evaluate = [&](Cell& c) {
    ++nodes;
    std::array<double, 3> mid;
    for (int k = 0; k < 3; ++k) mid[static_cast<std::size_t>(k)] = 0.5 * (c.lo[static_cast<std::size_t>(k)] + c.hi[static_cast<std::size_t>(k)]);
    const Eigen::Vector4d u = point(c, mid).normalized();
    visit_normal(z, u, G, tol, plus, minus, best);
    double cos_d = 1.0;
    for (int corner = 0; corner < 8; ++corner) {
      std::array<double, 3> x;
      for (int k = 0; k < 3; ++k) x[static_cast<std::size_t>(k)] = (corner >> k & 1) ? c.hi[static_cast<std::size_t>(k)] : c.lo[static_cast<std::size_t>(k)];
      cos_d = std::min(cos_d, u.dot(point(c, x).normalized()));
    }
    const double sin_d = std::sqrt(std::max(0.0, 1.0 - cos_d * cos_d));
    // The largest and smallest of n.v over the cap for a unit v at cosine ct from u.
    const auto upper = [&](double ct) {
      return ct >= cos_d ? 1.0 : ct * cos_d + std::sqrt(std::max(0.0, 1.0 - ct * ct)) * sin_d;
    };
    const auto lower = [&](double ct) {
      return ct <= -cos_d ? -1.0 : ct * cos_d - std::sqrt(std::max(0.0, 1.0 - ct * ct)) * sin_d;
    };
    // k(n) > m for every n of the cell when even the smallest possible contributions, less
    // their m largest, stay at or above the largest possible n.G: the greedy count on the
    // contributions' lower ends against n.G's upper end (the N - m smallest of a_j(n) sum to at
    // least the N - m smallest of their lower ends).
    double total = 0, total_sq = 0, largest = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const double low = length[j] * std::max(0.0, lower(u.dot(unit[j])));
      alow[j] = low;
      total += low;
      total_sq += low * low;
      largest = std::max(largest, low);
    }
    c.bound = greedy_count(alow, total, total_sq, g_norm * upper(u.dot(g_unit)), tol, best.count, largest);
  };
  const auto worse = [](const Cell& a, const Cell& b) { return a.bound > b.bound; };
  std::vector<Cell> open;
  for (int axis = 0; axis < 4; ++axis)
    for (const double sign : {1.0, -1.0}) {
      Cell c{0, axis, sign, {-1, -1, -1}, {1, 1, 1}};
      evaluate(c);
      if (c.bound < best.count) {
        open.push_back(c);
        std::push_heap(open.begin(), open.end(), worse);
      }
    }
  // A cell splits into eight evaluated at once: it splits only while the budget has room for them.
  while (!open.empty() && open.front().bound < best.count && nodes + 8 <= node_limit && keep_going()) {
    std::pop_heap(open.begin(), open.end(), worse);
    const Cell parent = open.back();
    open.pop_back();
    for (int child = 0; child < 8; ++child) {
      Cell c = parent;
      for (int k = 0; k < 3; ++k) {
        const double mid = 0.5 * (parent.lo[static_cast<std::size_t>(k)] + parent.hi[static_cast<std::size_t>(k)]);
        (child >> k & 1 ? c.lo : c.hi)[static_cast<std::size_t>(k)] = mid;
      }
      evaluate(c);
      c.bound = std::max(c.bound, parent.bound);  // a child's directions are its parent's
      if (c.bound < best.count) {
        open.push_back(c);
        std::push_heap(open.begin(), open.end(), worse);
      }
    }
  }
  // Cells dropped could not beat the best count; the open ones are bounded by their bound.
  int lower_bound = best.count;
  for (const Cell& c : open) lower_bound = std::min(lower_bound, c.bound);
  return lower_bound;
}

}  // namespace

FatalSearch direction_search_min_fatal(const HoverProblem& p, std::int64_t node_limit) {
  const ZonotopeGenerators z = zonotope_generators(p, {});
  const Eigen::Vector4d G(p.weight_N, 0, 0, 0);
  FatalSearch out;
  out.lower_bound_by = "directions";
  Best best;
  out.lower_bound = direction_branch_and_bound(z, G, 1e-9 * p.weight_N, node_limit, [] { return true; }, best, out.nodes);
  if (best.count == std::numeric_limits<int>::max()) return out;  // no fatal set seen within the budget
  out.upper_bound = best.count;
  out.example_fatal_set = greedy_set(z, best.normal, best.count);
  out.lower_bound = std::min(out.lower_bound, out.upper_bound);
  out.proven = out.lower_bound == out.upper_bound;
  return out;
}

// Normals the local search visits before the exact pass.
constexpr std::int64_t kSeedNodes = 2000;

namespace {

// The search with one fatal tolerance (min_fatal_failures below); the example not yet re-checked.
FatalSearch min_fatal_with(const HoverProblem& p, const FatalBudget& budget, int exact_rotor_limit, double tol) {
  const auto start = std::chrono::steady_clock::now();
  const ZonotopeGenerators z = zonotope_generators(p, {});
  const Eigen::Vector4d G(p.weight_N, 0, 0, 0);
  FatalSearch out;
  Best best;
  std::vector<double> plus, minus;
  plus.reserve(z.size());
  minus.reserve(z.size());
  // The local search's score: the fractional greedy count (how many of the largest
  // contributions, the last one in part, it takes), the smaller of the two signs.
  const auto score = [&](const Eigen::Vector4d& n) {
    visit_normal(z, n, G, tol, plus, minus, best);
    return std::min(fractional_count(z, n, G), fractional_count(z, -n, G));
  };
  if (static_cast<int>(z.size()) <= exact_rotor_limit) {
    // A short local search first gives the pass a good count to beat, so that its cheap
    // rejections work from the start (where the pass is long enough for it to pay); the pass
    // alone decides the answer.
    if (z.size() > 64) local_facet_search(z, kSeedNodes, score, [] { return true; });
    for_each_facet_normal(z, [&](const Eigen::Vector4d& n) {
      ++out.nodes;
      visit_normal(z, n, G, tol, plus, minus, best);
    });
    out.lower_bound = best.count;
    out.lower_bound_by = "facets";
    out.healthy_margin_lower = out.healthy_margin_upper = best.margin;
  } else {
    // Beyond the exact pass: the local search with a quarter of node_limit, then the branch and
    // bound over directions with the rest, both stopping at the optional time cap; then the
    // sub-assembly bound (outside the cap: a fixed amount of work). The larger lower bound is
    // reported.
    const std::function<bool()> keep_going = [&] {
      if (budget.time_limit_s <= 0) return true;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() <= budget.time_limit_s) return true;
      out.time_limited = true;
      return false;
    };
    out.nodes = local_facet_search(z, std::max<std::int64_t>(1, budget.node_limit / 4), score, keep_going);
    std::int64_t bb_nodes = 0;
    const int by_directions = direction_branch_and_bound(z, G, tol, budget.node_limit - out.nodes, keep_going, best, bb_nodes);
    out.nodes += bb_nodes;
    MarginBounds healthy;
    const int by_groups = sub_assembly_lower_bound(p, tol, healthy);
    out.lower_bound = std::max(by_directions, by_groups);
    out.lower_bound_by = by_directions >= by_groups ? "directions" : "sub-assemblies";
    out.healthy_margin_lower = healthy.lower;
    out.healthy_margin_upper = healthy.upper;
  }
  if (best.count == std::numeric_limits<int>::max()) throw std::logic_error("min_fatal_failures: no separating normal found");
  out.example_fatal_set = greedy_set(z, best.normal, best.count);
  out.upper_bound = best.count;
  out.lower_bound = std::min(out.lower_bound, out.upper_bound);
  out.proven = out.lower_bound == out.upper_bound;
  return out;
}

}  // namespace

FatalSearch min_fatal_failures(const HoverProblem& p, const FatalBudget& budget, int exact_rotor_limit) {
  FatalSearch out;
  if (!hover_feasibility(p, {}).feasible) {
    out.proven = true;
    out.lower_bound_by = "hover LP";  // the healthy set cannot hover: nothing to fail
    return out;
  }
  // Fatal means G outside the live zonotope by more than 1e-9 of the weight along a unit
  // normal. The hover LP, which re-checks the example, decides with its own tolerance (1e-7 on
  // its scaled rows): where a set is fatal by less than that, the LP still finds it feasible, and
  // the search runs again with the tolerance at 1e-6 of the weight, fatal by a margin the LP sees.
  for (const double share : {1e-9, 1e-6}) {
    out = min_fatal_with(p, budget, exact_rotor_limit, share * p.weight_N);
    if (!hover_feasibility(p, out.example_fatal_set).feasible) return out;
  }
  throw std::logic_error("min_fatal_failures: the hover LP finds the example fatal set feasible");
}

}  // namespace ftasim::assembly
