// Micro-benchmark of Allocator::allocate on n-assemblies of Tetracopters: unsaturated, saturated, warm-started.
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "assembly/allocation.h"
#include "assembly/gravity.h"
#include "assembly/assembly_mass.h"
#include "assembly/rotor_set.h"

namespace {

using namespace ftasim::assembly;

struct Scene {
  Effectiveness b;
  std::vector<double> lower, upper, hover;
  std::vector<Eigen::Vector4d> gentle;     // hover with small random perturbations: no bound reached
  std::vector<Eigen::Vector4d> saturated;  // random, near full thrust with large torques
  std::vector<Eigen::Vector4d> path;       // a smooth periodic path in and out of saturation
};

// One scene per level, built once; the wrench lists cycle so that no call repeats the last one.
Scene make_scene(int level) {
  const ModuleSpec spec;
  const AssemblyMass mass = assembly_mass(spec, level);
  const auto rotors = assembly_rotors(spec, level);
  Scene s;
  s.b = effectiveness_matrix(rotors, mass.total.com_m, spec.rotor.k_thrust_N_per_rad2s2, spec.rotor.k_drag_Nm_per_rad2s2);
  const auto n = static_cast<std::size_t>(s.b.cols());
  s.lower.assign(n, spec.rotor.speed_min_rad_s * spec.rotor.speed_min_rad_s);
  s.upper.assign(n, spec.rotor.speed_max_rad_s * spec.rotor.speed_max_rad_s);
  s.hover.assign(n, 0.0);
  const double weight_N = mass.total.mass_kg * ftasim::assembly::kGravity_m_s2;
  Allocator alloc(s.b);
  alloc.allocate(Eigen::Vector4d(weight_N, 0, 0, 0), s.lower, s.upper, std::vector<double>(n, 0.0), s.hover);

  // Half the reach of each row: every rotor at whichever bound helps it, about the mid-range.
  Eigen::Vector4d reach = Eigen::Vector4d::Zero();
  for (Eigen::Index j = 0; j < s.b.cols(); ++j) reach += s.b.col(j).cwiseAbs() * 0.5 * (s.upper[j] - s.lower[j]);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 64; ++k) {
    s.gentle.emplace_back(weight_N * (1.0 + 0.05 * u(rng)), 0.01 * reach(1) * u(rng), 0.01 * reach(2) * u(rng),
                          0.01 * reach(3) * u(rng));
    s.saturated.emplace_back(2.0 * reach(0) * (0.9 + 0.15 * u(rng)), 0.3 * reach(1) * u(rng),
                             0.3 * reach(2) * u(rng), 0.3 * reach(3) * u(rng));
  }
  const int steps = 512;
  for (int k = 0; k < steps; ++k) {
    const double t = 2 * M_PI * k / steps;
    s.path.emplace_back(2.0 * reach(0) * (0.55 + 0.45 * std::sin(t)), 0.3 * reach(1) * std::cos(4 * t),
                        0.3 * reach(2) * std::sin(4 * t), 0.2 * reach(3) * std::sin(8 * t));
  }
  return s;
}

const Scene& scene(int level) {
  static const std::vector<Scene> scenes = [] {
    std::vector<Scene> v;
    for (int l = 0; l <= 6; ++l) v.push_back(make_scene(l));
    return v;
  }();
  return scenes[static_cast<std::size_t>(level)];
}

enum class Case { kUnsaturated, kSaturated, kPathCold, kPathWarm };

void run(benchmark::State& state, Case which) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  AllocatorOptions options;
  options.warm_start = which == Case::kPathWarm;
  Allocator alloc(s.b, options);
  std::vector<double> out(s.hover.size());
  const auto& wrenches = which == Case::kUnsaturated ? s.gentle : (which == Case::kSaturated ? s.saturated : s.path);
  std::size_t k = 0;
  long iterations = 0, saturated_calls = 0;
  for (auto _ : state) {
    const AllocationResult r = alloc.allocate(wrenches[k], s.lower, s.upper, s.hover, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    iterations += r.iterations;
    saturated_calls += r.saturated;
    k = (k + 1) % wrenches.size();
  }
  const auto calls = static_cast<double>(state.iterations());
  const auto rotors = static_cast<double>(s.hover.size());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.hover.size()));
  state.counters["rotors"] = rotors;
  state.counters["iters_per_call"] = static_cast<double>(iterations) / calls;
  state.counters["saturated_share"] = static_cast<double>(saturated_calls) / calls;
  // A rate of calls * rotors * 1e-9, inverted: nanoseconds per rotor.
  state.counters["ns_per_rotor"] =
      benchmark::Counter(calls * rotors * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_AllocateUnsaturated(benchmark::State& state) { run(state, Case::kUnsaturated); }
void BM_AllocateSaturated(benchmark::State& state) { run(state, Case::kSaturated); }
void BM_AllocatePathCold(benchmark::State& state) { run(state, Case::kPathCold); }
void BM_AllocatePathWarm(benchmark::State& state) { run(state, Case::kPathWarm); }

BENCHMARK(BM_AllocateUnsaturated)->DenseRange(0, 6);
BENCHMARK(BM_AllocateSaturated)->DenseRange(0, 6);
BENCHMARK(BM_AllocatePathCold)->DenseRange(0, 6);
BENCHMARK(BM_AllocatePathWarm)->DenseRange(0, 6);

}  // namespace

BENCHMARK_MAIN();
