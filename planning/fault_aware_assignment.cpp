// Fault-aware assignment: every placement of the faulty modules enumerated, each admissible one completed by the optimal assignment of the healthy modules.
#include "planning/fault_aware_assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "assembly/control_margin.h"
#include "assembly/ids.h"
#include "assembly/hover_feasibility.h"

namespace ftasim::planning {

namespace {

// Control margins of level-k assemblies with some modules' rotors derated, cached by level and
// the (module index within the assembly, factors) list.
class MarginCache {
 public:
  MarginCache(const assembly::ModuleSpec& spec, const std::function<void()>& check_point) : spec_(spec), check_point_(check_point) {}

  using Derated = std::vector<std::pair<int, std::array<double, 4>>>;  // sorted by module

  double margin(int level, const Derated& derated) {
    const auto key = std::make_pair(level, derated);
    if (const auto it = cache_.find(key); it != cache_.end()) return it->second;
    if (check_point_) check_point_();
    assembly::HoverProblem p = problem(level);
    std::vector<int> failed;
    for (const auto& [module, factor] : derated)
      for (int k = 0; k < 4; ++k) {
        const auto j = static_cast<std::size_t>(4 * module + k);
        if (factor[static_cast<std::size_t>(k)] <= 0.0) failed.push_back(static_cast<int>(j));
        else p.max_thrust_N[j] *= factor[static_cast<std::size_t>(k)];  // thrust and reaction torque alike
      }
    // Exact up to level 2 (41 664 triples); beyond, the certified lower bound (a margin the
    // assembly has at least).
    constexpr int kExactLevel = 2;
    const double m = level <= kExactLevel ? assembly::control_margin(p, failed) : assembly::control_margin_bounds(p, failed).lower;
    cache_.emplace(key, m);
    return m;
  }

 private:
  const assembly::HoverProblem& problem(int level) {
    auto it = problems_.find(level);
    if (it == problems_.end()) it = problems_.emplace(level, assembly::fault_analysis_problem(spec_, level)).first;
    return it->second;
  }

  assembly::ModuleSpec spec_;
  const std::function<void()>& check_point_;
  std::map<int, assembly::HoverProblem> problems_;
  std::map<std::pair<int, Derated>, double> cache_;
};

}  // namespace

FaultAwareAssignment fault_aware_assignment(const assembly::ModuleSpec& spec, int level, const Eigen::MatrixXd& cost,
                                            std::span<const FaultyModule> faulty, double min_margin_share,
                                            const std::function<void()>& check_point) {
  const int slots = static_cast<int>(assembly::modules_in_level(level));
  const int candidates = static_cast<int>(cost.cols());
  if (cost.rows() != slots) throw std::invalid_argument("fault_aware_assignment: one cost row per slot of the target");
  std::vector<char> is_faulty(static_cast<std::size_t>(candidates), 0);
  for (const FaultyModule& f : faulty) {
    if (f.module < 0 || f.module >= candidates || is_faulty[static_cast<std::size_t>(f.module)])
      throw std::invalid_argument("fault_aware_assignment: a faulty module outside the candidates, or listed twice");
    for (const double x : f.thrust_factor)
      if (!(x >= 0.0 && x <= 1.0)) throw std::invalid_argument("fault_aware_assignment: a thrust factor outside [0, 1]");
    is_faulty[static_cast<std::size_t>(f.module)] = 1;
  }
  std::vector<int> healthy;
  for (int c = 0; c < candidates; ++c)
    if (!is_faulty[static_cast<std::size_t>(c)]) healthy.push_back(c);

  MarginCache margins(spec, check_point);
  FaultAwareAssignment best;
  best.healthy_margin = margins.margin(level, {});
  std::vector<double> healthy_margin_of_level(static_cast<std::size_t>(level + 1));
  for (int k = 1; k <= level; ++k) healthy_margin_of_level[static_cast<std::size_t>(k)] = margins.margin(k, {});
  double best_margin = -std::numeric_limits<double>::infinity(), best_cost = std::numeric_limits<double>::infinity();

  // slot_of[i]: the slot of faulty module i, -1 when it stays out as a spare.
  std::vector<int> slot_of(faulty.size(), -1);
  std::vector<char> taken(static_cast<std::size_t>(slots), 0);
  // The derated modules of the level-k group holding `slot`, by their index within the group.
  const auto derated_in_group = [&](int k, int slot) {
    const int size = static_cast<int>(assembly::modules_in_level(k));
    MarginCache::Derated d;
    for (std::size_t i = 0; i < faulty.size(); ++i)
      if (slot_of[i] >= 0 && slot_of[i] / size == slot / size) d.emplace_back(slot_of[i] % size, faulty[i].thrust_factor);
    std::sort(d.begin(), d.end());
    return d;
  };
  const auto evaluate = [&] {
    ++best.placements;
    int placed = 0;
    for (const int s : slot_of) placed += s >= 0;
    if (static_cast<int>(healthy.size()) < slots - placed) return;  // the healthy cannot fill the rest
    // Every complete group on the way, and the finished assembly, must keep its share.
    for (std::size_t i = 0; i < faulty.size(); ++i) {
      if (slot_of[i] < 0) continue;
      for (int k = 1; k <= level; ++k)
        if (margins.margin(k, derated_in_group(k, slot_of[i])) < min_margin_share * healthy_margin_of_level[static_cast<std::size_t>(k)])
          return;
    }
    const double margin = margins.margin(level, derated_in_group(level, 0));
    if (margin < min_margin_share * best.healthy_margin) return;  // the finished one (a lone module at level 0)
    const double tie = best.assignment.feasible ? 1e-9 * std::max(1.0, std::abs(best_margin)) : 0.0;
    if (margin < best_margin - tie) return;
    // The healthy candidates on the free slots, optimally.
    std::vector<int> free_slots;
    for (int s = 0; s < slots; ++s)
      if (!taken[static_cast<std::size_t>(s)]) free_slots.push_back(s);
    Eigen::MatrixXd sub(static_cast<Eigen::Index>(free_slots.size()), static_cast<Eigen::Index>(healthy.size()));
    for (std::size_t r = 0; r < free_slots.size(); ++r)
      for (std::size_t c = 0; c < healthy.size(); ++c)
        sub(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = cost(free_slots[r], healthy[c]);
    const Assignment rest = optimal_assignment(sub);
    if (!rest.feasible) return;
    double total = rest.total_cost;
    for (std::size_t i = 0; i < faulty.size(); ++i)
      if (slot_of[i] >= 0) total += cost(slot_of[i], faulty[i].module);
    if (!std::isfinite(total)) return;
    if (!best.assignment.feasible || margin > best_margin + tie || total < best_cost) {
      best_margin = std::max(best_margin, margin);
      best_cost = total;
      best.margin = margin;
      best.assignment.feasible = true;
      best.assignment.total_cost = total;
      best.assignment.candidate_of_slot.assign(static_cast<std::size_t>(slots), -1);
      for (std::size_t r = 0; r < free_slots.size(); ++r)
        best.assignment.candidate_of_slot[static_cast<std::size_t>(free_slots[r])] = healthy[static_cast<std::size_t>(rest.candidate_of_slot[r])];
      for (std::size_t i = 0; i < faulty.size(); ++i)
        if (slot_of[i] >= 0) best.assignment.candidate_of_slot[static_cast<std::size_t>(slot_of[i])] = faulty[i].module;
    }
  };
  // Faulty module i in each free slot, or a spare, in turn.
  const auto place = [&](const auto& self, std::size_t i) -> void {
    if (i == faulty.size()) return evaluate();
    for (int s = -1; s < slots; ++s) {
      if (s >= 0 && taken[static_cast<std::size_t>(s)]) continue;
      slot_of[i] = s;
      if (s >= 0) taken[static_cast<std::size_t>(s)] = 1;
      self(self, i + 1);
      if (s >= 0) taken[static_cast<std::size_t>(s)] = 0;
    }
    slot_of[i] = -1;
  };
  place(place, 0);
  if (!best.assignment.feasible) best.assignment.candidate_of_slot.assign(static_cast<std::size_t>(slots), -1);
  return best;
}

}  // namespace ftasim::planning
