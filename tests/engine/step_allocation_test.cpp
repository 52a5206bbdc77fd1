// No allocation in a step without a merge or an event (issue 11), nor in the replay writer's frames and member forces: global operator new/delete and malloc replaced by counting versions.
#include <cxxabi.h>
#include <errno.h>
#include <execinfo.h>
#include <unistd.h>

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "engine/bullet/physics_world.h"
#include "engine/initial_contacts.h"
#include "engine/replay_file.h"
#include "engine/simulation.h"
#include "tests/engine/test_scenarios.h"
#include "tools/scenario/scenario_loader.h"

// ---------------------------------------------------------------------------------------------
// The counter. Bullet allocates with malloc/calloc (btAlignedAlloc), the engine with operator
// new, so both are replaced: the malloc family by strong definitions in this executable (they
// interpose glibc's for every shared library, Bullet's included; glibc 2.36 has no
// __malloc_hook any more), forwarding to glibc's own __libc_* entry points, and every form of
// operator new/delete on top of those, so that an allocation counts once whichever way it came.
// Counting is on only while armed, and atomic: the parallel stepper's work runs on TBB's threads.
// While armed, the stack of each allocation is kept (up to kMaxTraces per window) in static
// storage, so that a failure can say where.
namespace {

constexpr int kTraceDepth = 40;
constexpr int kMaxTraces = 8192;  // the first step of a resting 5-assembly makes about 1500
std::atomic<bool> g_armed{false};
std::atomic<std::int64_t> g_allocations{0};
std::atomic<int> g_traces{0};
std::array<std::array<void*, kTraceDepth>, kMaxTraces> g_trace;
std::array<int, kMaxTraces> g_trace_depth;
thread_local bool t_tracing = false;  // backtrace() may allocate itself (libgcc's unwinder)

void count_allocation() {
  if (!g_armed.load(std::memory_order_relaxed)) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (t_tracing) return;
  const int slot = g_traces.fetch_add(1, std::memory_order_relaxed);
  if (slot >= kMaxTraces) return;
  t_tracing = true;
  g_trace_depth[static_cast<std::size_t>(slot)] = backtrace(g_trace[static_cast<std::size_t>(slot)].data(), kTraceDepth);
  t_tracing = false;
}

}  // namespace

extern "C" {
void* __libc_malloc(std::size_t);
void __libc_free(void*);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);

void* malloc(std::size_t n) {
  count_allocation();
  return __libc_malloc(n);
}
void free(void* p) { __libc_free(p); }
void* calloc(std::size_t n, std::size_t size) {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  if (n != 0 || p == nullptr) count_allocation();  // realloc(p, 0) only frees
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count_allocation();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count_allocation();
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  count_allocation();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  count_allocation();
  return __libc_pvalloc(n);
}
}  // extern "C"

namespace {

void* counted_new(std::size_t n) {
  count_allocation();
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* counted_new(std::size_t n, std::align_val_t a) {
  count_allocation();
  void* p = __libc_memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* counted_new_nothrow(std::size_t n) noexcept {
  count_allocation();
  return __libc_malloc(n == 0 ? 1 : n);
}
void* counted_new_nothrow(std::size_t n, std::align_val_t a) noexcept {
  count_allocation();
  return __libc_memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n);
}

}  // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_new_nothrow(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_new_nothrow(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_new(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_new(n, a); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return counted_new_nothrow(n, a); }
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return counted_new_nothrow(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }

namespace ftasim::engine {
namespace {

// backtrace() loads libgcc's unwinder (and allocates) on its first call: done before any window
// is armed, so that tracing adds no allocation of its own.
const bool g_backtrace_primed = [] {
  void* frames[2];
  return backtrace(frames, 2) > 0;
}();

// Counts the allocations between construction and stop(), on every thread.
class Armed {
 public:
  Armed() {
    g_allocations.store(0);
    g_traces.store(0);
    g_armed.store(true);
  }
  ~Armed() { g_armed.store(false); }
  std::int64_t stop() {
    g_armed.store(false);
    return g_allocations.load();
  }
};

// The stacks of the last window's allocations, each one demangled frame a line from the
// allocating function down to Simulation::step (backtrace_symbols allocates: call only disarmed).
std::vector<std::vector<std::string>> window_traces() {
  std::vector<std::vector<std::string>> out;
  const int n = std::min(g_traces.load(), kMaxTraces);
  for (int t = 0; t < n; ++t) {
    const int depth = g_trace_depth[static_cast<std::size_t>(t)];
    std::unique_ptr<char*, decltype(&std::free)> symbols(
        backtrace_symbols(g_trace[static_cast<std::size_t>(t)].data(), depth), &std::free);
    std::vector<std::string> frames;
    for (int i = 2; i < depth && symbols; ++i) {  // 0 and 1: count_allocation and the replaced function
      std::string line = symbols.get()[i];
      if (frames.empty() && line.find("libLinearMath") != std::string::npos) continue;  // btAlignedAlloc: its caller is the site
      // "path/binary(mangled+0x12) [0x...]": the file name and the demangled function.
      const auto open = line.find('('), plus = line.find('+', open == std::string::npos ? 0 : open);
      std::string where = open == std::string::npos ? line : line.substr(0, open);
      where = where.substr(where.rfind('/') == std::string::npos ? 0 : where.rfind('/') + 1);
      std::string function = "?";
      if (open != std::string::npos && plus != std::string::npos && plus > open + 1) {
        const std::string mangled = line.substr(open + 1, plus - open - 1);
        int status = 0;
        std::unique_ptr<char, decltype(&std::free)> name(abi::__cxa_demangle(mangled.c_str(), nullptr, nullptr, &status),
                                                       &std::free);
        function = status == 0 && name ? name.get() : mangled;
        function = function.substr(0, function.find('('));  // the name without its parameters
        const auto close = line.find(')', plus);
        if (close != std::string::npos) function += line.substr(plus, close - plus);
      } else if (open != std::string::npos) {
        function = line.substr(open + 1, line.find(')', open) - open - 1);
      }
      frames.push_back(where + " " + function);
      if (function.find("Simulation::step") != std::string::npos) break;  // below: the test and gtest
    }
    out.push_back(std::move(frames));
  }
  return out;
}

// Bullet's step, or the shards' layout before it (bodies split into shards or moved into
// another's world: WorldChanges::bodies_moved).
bool in_bullet_step(const std::vector<std::string>& frames) {
  return std::any_of(frames.begin(), frames.end(), [](const std::string& f) {
    return f.find("btDiscreteDynamicsWorld::stepSimulation") != std::string::npos ||
           f.find("PhysicsWorld::begin_step") != std::string::npos;
  });
}

// Allocation sites in the two files another branch is rewriting (engine/simulation.cpp and
// engine/rotor_bank.cpp), which this branch may not change: what allocates there and the fix.
struct KnownSite {
  const char* frame;  // a frame of the stack that identifies the site
  const char* note;
};
constexpr KnownSite kKnownSites[] = {
    {"RotorBank::advance",
     "KNOWN, engine/rotor_bank.cpp (not editable in this branch): RotorBank::prepare_lag's keep_.resize(speed_.size()) "
     "(line 98 at b4580b3) on the first advance of a bank: the first step, and the first step after each merge rebuilt "
     "the bank. Fix: size keep_ with the other per-rotor arrays in RotorBank::add_body (keep_.push_back(0.0))."},
    {"PhysicsWorld::add_pull",
     "KNOWN, engine/simulation.cpp (not editable in this branch): Simulation::apply_loads adds a capture's pull "
     "constraint (world_.add_pull, line 238 at b4580b3) in the step after the capture event, and for a capture a merged "
     "body inherits in the step after the merge. Fix: add the pull in the step of the event, in Simulation::dock at "
     "LatchEvent::Captured and in Simulation::merge where an inherited capture is restored (outputs stay byte-identical)."},
};

std::string describe_site(const std::vector<std::string>& frames) {
  std::string out;
  for (const KnownSite& k : kKnownSites)
    if (std::any_of(frames.begin(), frames.end(), [&](const std::string& f) { return f.find(k.frame) != std::string::npos; }))
      out += fmt::format("  {}\n", k.note);
  for (std::size_t i = 0; i < frames.size(); ++i) out += fmt::format("    #{} {}\n", i, frames[i]);
  return out;
}

// What stepping one run found.
struct StepReport {
  int steps = 0;
  int event_steps = 0;   // an event, or a merge: may allocate
  int growth_steps = 0;  // no event, but the world's structure grew (WorldChanges): Bullet may allocate
  int quiet_steps = 0;   // neither: must not allocate
  std::int64_t growth_allocations_in_bullet = 0;  // allowed (see WorldChanges)
  int merges = 0;
  struct Site {
    std::int64_t first_step = -1;
    int steps = 0;
    std::int64_t allocations = 0;
  };
  // Allocations that are failures, by stack: any in a quiet step, and those outside Bullet's
  // stepSimulation in a growth step.
  std::map<std::vector<std::string>, Site> bad;
  std::int64_t bad_allocations = 0;
  int bad_steps = 0;

  std::string describe() const {
    std::string out = fmt::format("{} allocations that should not be, in {} steps ({} quiet, {} growth, {} event steps of {}):\n",
                                  bad_allocations, bad_steps, quiet_steps, growth_steps, event_steps, steps);
    for (const auto& [frames, s] : bad)
      out += fmt::format("- {} allocations in {} steps, the first in step {}:\n{}", s.allocations, s.steps, s.first_step,
                         describe_site(frames));
    return out;
  }
};

// Steps `sim` until `until_s` (or its end), counting each step's allocations. A step with an
// event or a merge may allocate. A step without either whose last_step_changes() shows the
// world's structure grew may allocate inside Bullet's stepSimulation only (Bullet sizes its work
// arrays for the new structure: see WorldChanges). Every other step is quiet and allocates
// nothing. The events are taken after each step with counting off (take_events allocates
// nothing, but the vector it hands over is freed here).
StepReport run_steps(Simulation& sim, double until_s) {
  StepReport r;
  (void)sim.take_events();  // the constructor's (start, first waypoint)
  const int merges_before = sim.merges();
  while (!sim.finished() && sim.time_s() < until_s - 0.5 * sim.dt_s()) {
    const int merges = sim.merges();
    const std::int64_t step = sim.steps();
    Armed armed;
    sim.step();
    const std::int64_t allocations = armed.stop();
    ++r.steps;
    if (!sim.take_events().empty() || sim.merges() != merges) {
      ++r.event_steps;
      continue;
    }
    const bool growth = sim.world().last_step_changes().any();
    ++(growth ? r.growth_steps : r.quiet_steps);
    if (allocations == 0) continue;
    if (g_traces.load() > kMaxTraces) ADD_FAILURE() << "more allocations in step " << step << " than traced: " << allocations;
    std::map<std::vector<std::string>, int> bad;  // this step's
    for (std::vector<std::string>& frames : window_traces()) {
      if (growth && in_bullet_step(frames)) ++r.growth_allocations_in_bullet;
      else ++bad[std::move(frames)];
    }
    for (const auto& [frames, n] : bad) {
      StepReport::Site& site = r.bad[frames];
      if (site.steps++ == 0) site.first_step = step;
      site.allocations += n;
      r.bad_allocations += n;
    }
    if (!bad.empty()) ++r.bad_steps;
  }
  r.merges = sim.merges() - merges_before;
  return r;
}

scenario::Scenario from_file(const std::string& name) {
  return scenario::load_scenario(std::string(FTASIM_SOURCE_DIR) + "/scenarios/" + name);
}

using testing::rotors_off;

// The check of one run: no allocation where there should be none; enough quiet steps to mean
// something, and growth steps rare (they are Bullet's contact changes, not a steady state).
void expect_no_allocation_in_quiet_steps(const scenario::Scenario& s, double until_s, int min_merges = 0) {
  // Serial and parallel: the parallel stages' tasks come from TBB's own pools, warmed up when
  // the simulation is made (StepExecutor).
  for (const int threads : {1, 2}) {
  SCOPED_TRACE(fmt::format("{} thread{}", threads, threads == 1 ? "" : "s"));
  Simulation sim(s, threads);
  const StepReport r = run_steps(sim, until_s);
  std::printf("  %d thread%s, %d steps: %d quiet, %d growth (%lld allocations in Bullet), %d with events; %d merges\n",
              threads, threads == 1 ? "" : "s", r.steps, r.quiet_steps, r.growth_steps,
              static_cast<long long>(r.growth_allocations_in_bullet), r.event_steps, r.merges);
  EXPECT_GE(r.quiet_steps, r.steps * 9 / 10) << "most steps are quiet";
  EXPECT_LE(r.growth_steps, std::max(10, r.steps / 100)) << "Bullet's structure grows in a few steps only";
  EXPECT_GE(r.merges, min_merges);
  EXPECT_EQ(r.bad_allocations, 0) << r.describe();
  }
}

// ---------------------------------------------------------------------------------------------
// The counter itself: each form counts, on any thread, so that the runs below can fail.

std::int64_t allocations_of(const auto& f) {
  Armed armed;
  f();
  return armed.stop();
}

TEST(StepAllocationCounter, CountsEveryFormOfAllocation) {
  struct alignas(64) Wide {
    double x[8];
  };
  EXPECT_EQ(allocations_of([] { delete new int(1); }), 1);
  EXPECT_EQ(allocations_of([] { delete[] new int[3]; }), 1);
  EXPECT_EQ(allocations_of([] { delete new (std::nothrow) int(1); }), 1);
  EXPECT_EQ(allocations_of([] { delete[] new (std::nothrow) int[3]; }), 1);
  EXPECT_EQ(allocations_of([] { delete new Wide; }), 1);  // the aligned forms
  EXPECT_EQ(allocations_of([] { delete[] new Wide[2]; }), 1);
  EXPECT_EQ(allocations_of([] { delete new (std::nothrow) Wide; }), 1);
  EXPECT_EQ(allocations_of([] { std::free(std::malloc(16)); }), 1);
  EXPECT_EQ(allocations_of([] { std::free(std::calloc(2, 8)); }), 1);
  EXPECT_EQ(allocations_of([] { std::free(std::realloc(nullptr, 8)); }), 1);
  EXPECT_EQ(allocations_of([] { std::free(std::aligned_alloc(64, 64)); }), 1);
  EXPECT_EQ(allocations_of([] {
              void* p = nullptr;
              if (posix_memalign(&p, 64, 64) == 0) std::free(p);
            }),
            1);
  EXPECT_EQ(allocations_of([] { std::vector<int> v(100); }), 1);
  // A shared library's calls reach the replacement: glibc's strdup, Bullet's btAlignedAlloc.
  EXPECT_EQ(allocations_of([] { std::free(strdup("abc")); }), 1);
  EXPECT_GT(allocations_of([] { PhysicsWorld world(1e-3); }), 0);
  // Disarmed, nothing counts.
  {
    Armed armed;
    armed.stop();
    std::free(std::malloc(16));
  }
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(StepAllocationCounter, CountsOtherThreads) {
  // The parallel stepper's work runs on TBB's threads: their allocations count too.
  std::atomic<int> phase{0};
  std::thread worker([&] {
    while (phase.load() == 0) std::this_thread::yield();
    delete new int(2);
    phase.store(2);
  });
  std::int64_t seen = 0;
  {
    Armed armed;
    phase.store(1);
    while (phase.load() != 2) std::this_thread::yield();
    seen = armed.stop();
  }
  worker.join();
  EXPECT_EQ(seen, 1);
}

TEST(StepAllocationCounter, AnAllocationInAQuietStepIsFoundWithItsStack) {
  // An allocation planted in a step's window (from another thread, as a TBB task would) is a
  // failure of run_steps' check, with its stack.
  Simulation sim(testing::scenario_of_level(0));
  (void)run_steps(sim, 0.01);  // past the first step
  std::atomic<bool> stepping{false}, done{false};
  std::thread planter([&] {
    while (!stepping.load()) std::this_thread::yield();
    delete new double(3.0);
    done.store(true);
  });
  {
    Armed armed;
    stepping.store(true);
    sim.step();
    while (!done.load()) std::this_thread::yield();
    EXPECT_EQ(armed.stop(), 1);
  }
  planter.join();
  const auto traces = window_traces();
  ASSERT_EQ(traces.size(), 1u);
  EXPECT_FALSE(in_bullet_step(traces[0]));
  EXPECT_FALSE(traces[0].empty());
}

// ---------------------------------------------------------------------------------------------
// The runs: every step of each is counted, the first one included (Bullet's first step sizes its
// work arrays: a growth step, bodies having been added).

TEST(StepAllocation, HoveringTetracopter) { expect_no_allocation_in_quiet_steps(from_file("hover_tetracopter.yaml"), 10.0); }

TEST(StepAllocation, OneAssemblyCollapsed) {
  scenario::Scenario s = testing::scenario_of_level(1);
  s.initial[0].position_m = {0.0, 0.0, 1.5};
  expect_no_allocation_in_quiet_steps(s, 5.0);
}

TEST(StepAllocation, Level5Collapsed) { expect_no_allocation_in_quiet_steps(from_file("hover_level5.yaml"), 5.0); }

TEST(StepAllocation, TwoAssemblyLinks) {
  scenario::Scenario s = testing::scenario_of_level(2);
  s.assembly.representation = scenario::Representation::Links;
  s.initial[0].position_m = {0.0, 0.0, 2.5};
  expect_no_allocation_in_quiet_steps(s, 5.0);
}

TEST(StepAllocation, WaypointTour) { expect_no_allocation_in_quiet_steps(from_file("waypoint_tour.yaml"), 23.0); }

TEST(StepAllocation, DockLevel1) {
  // Latches near 6, 13 and 20 s: three merges, the captures before them and the quiet steps
  // between and after.
  expect_no_allocation_in_quiet_steps(from_file("dock_level1.yaml"), 22.0, 3);
}

TEST(StepAllocation, DockLevel2) {
  // Sixteen Tetracopters: four 1-assemblies by 20 s, then the 2-assembly (fifteen merges).
  expect_no_allocation_in_quiet_steps(from_file("dock_level2.yaml"), 54.0, 15);
}

TEST(StepAllocation, DockLevel1Links) {
  // The links representation: each merge makes a multibody of more links.
  scenario::Scenario s = from_file("dock_level1.yaml");
  s.assembly.representation = scenario::Representation::Links;
  expect_no_allocation_in_quiet_steps(s, 26.0, 3);
}

TEST(StepAllocation, DockLevel1WrenchPull) {
  // The pull as a wrench on the pair (no Bullet constraint).
  scenario::Scenario s = from_file("dock_level1.yaml");
  s.docking.pull = scenario::PullModel::Wrench;
  expect_no_allocation_in_quiet_steps(s, 26.0, 3);
}

TEST(StepAllocation, DockRetry) {
  // A capture released, a back-off (the pair collides again) and a retry that latches.
  expect_no_allocation_in_quiet_steps(from_file("dock_retry.yaml"), 24.0, 1);
}

TEST(StepAllocation, OneOfFourCrashes) {
  // A crashed body lies on the ground, its rotors stopped, while the others fly on.
  expect_no_allocation_in_quiet_steps(from_file("one_of_four_crashes.yaml"), 8.0);
}

// An n-assembly resting on the ground (its colliders in contact every step) under an open-loop
// table of stopped rotors, for `seconds`.
void expect_no_allocation_resting(scenario::Scenario s, int level, double seconds) {
  s.initial[0].on_ground = true;
  s.initial[0].position_m = {0.0, 0.0, resting_centre_height_m(s.module, level, s.initial[0].rpy_deg)};
  s.sim.duration_s = seconds;
  rotors_off(s);
  expect_no_allocation_in_quiet_steps(s, seconds);
}

TEST(StepAllocation, RestingOnTheGroundOpenLoop) { expect_no_allocation_resting(testing::scenario_of_level(1), 1, 5.0); }

TEST(StepAllocation, Level5RestingOnTheGround) {
  // The collapsed 5-assembly on the ground: a compound of 1024 children, hundreds of contacts.
  expect_no_allocation_resting(from_file("hover_level5.yaml"), 5, 3.0);
}

TEST(StepAllocation, BodiesInShards) {
  // kShardMinBodies free Tetracopters: Bullet's step in two shards (on two threads, in parallel).
  scenario::Scenario s;
  s.name = "free-512";
  s.assembly.level = 5;
  for (int i = 0; i < kShardMinBodies; ++i) {
    scenario::InitialBody b;
    b.first_module = i;
    b.position_m = {1.5 * (i % 16), 1.5 * (i / 16), 10.0};
    s.initial.push_back(b);
  }
  s.sim.duration_s = 0.3;
  expect_no_allocation_in_quiet_steps(s, 0.3);
}

TEST(StepAllocation, TakeOffTourLanding) {
  // Resting, taking off, the tour, landing and resting again, under closed-loop control.
  expect_no_allocation_in_quiet_steps(from_file("takeoff_tour_landing.yaml"), 40.0);
}

// The replay writer a step records with: once its first frame is written (the stream's buffer
// made), frames and their member forces allocate nothing, within the index reserved for the
// header's duration.
TEST(ReplayWriterAllocation, FramesAndTheirMemberForcesAllocateNothing) {
  ReplayHeader h;
  h.modules = 4;
  h.duration_s = 1.0;
  h.member_forces = true;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("ftasim_alloc_forces_" + std::to_string(::getpid()) + ".ftr")).string();
  ReplayWriter w(path, h);
  std::vector<double> pose(28, 0.0), speed(16, 1000.0);
  const std::vector<std::uint16_t> body(4, 0);
  const std::vector<std::uint8_t> flags(16, 0);
  std::vector<float> forces(96, 1.5f);
  w.write_frame(0.0, pose, body, speed, flags);
  w.write_member_forces(forces);
  EXPECT_EQ(allocations_of([&] {
              for (int i = 1; i <= 40; ++i) {
                forces[0] = static_cast<float>(i);
                w.write_frame(i / 50.0, pose, body, speed, flags);
                w.write_member_forces(forces);
              }
            }),
            0);
  w.finish("ok");
  const ReplayReader r(path);
  EXPECT_EQ(r.frame_count(), 41u);
  EXPECT_EQ(r.member_forces(40)[0], 40.0f);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ftasim::engine
