// The events of a run as typed values (start, waypoint, docking, end), serialised only by the recorder.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "assembly/fractal.h"
#include "assembly/ids.h"
#include "engine/body_id.h"
#include "engine/run_status.h"

namespace ftasim::engine {

// One struct per event type of events.jsonl (docs/outputs.md lists their keys); `t_s` is the
// simulated time. Docking events name the pair as {receiving, arriving}.
namespace event {

struct Start {
  double t_s = 0;
  std::size_t bodies = 0, modules = 0, rotors = 0;
};
// A waypoint of a body's path takes over (the first one included).
struct Waypoint {
  double t_s = 0;
  BodyId body;
  std::size_t waypoint = 0;
};
struct Capture {
  double t_s = 0;
  std::array<BodyId, 2> bodies;
  double gap_m = 0, lateral_m = 0, attitude_deg = 0, closing_speed_m_s = 0;
};
// A capture that did not close; `why` is one of LatchPair's reasons ("timeout", "gap_opened").
struct Release {
  double t_s = 0;
  std::array<BodyId, 2> bodies;
  std::string_view why;
  double gap_m = 0;
};
struct BackedOff {
  double t_s = 0;
  std::array<BodyId, 2> bodies;
  double gap_m = 0;
};
struct Latch {
  double t_s = 0;
  std::array<BodyId, 2> bodies;
  double gap_m = 0, lateral_m = 0, attitude_deg = 0;
};
// The two bodies became `body`; momenta world frame, angular about the world origin.
struct Merge {
  double t_s = 0;
  std::array<BodyId, 2> bodies;
  BodyId body;
  int level = 0;
  std::vector<assembly::Port> ports;       // the ports the merge closed
  std::vector<assembly::ModuleId> modules;  // the merged body's
  double correction_m = 0, correction_deg = 0;
  Eigen::Vector3d linear_momentum_before = Eigen::Vector3d::Zero(), linear_momentum_after = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum_before = Eigen::Vector3d::Zero(), angular_momentum_after = Eigen::Vector3d::Zero();
};
// A body touched the ground gently enough (landed) or not (crashed): the touching point's approach
// speed just before the contact, and the body's tilt then.
struct Landed {
  double t_s = 0;
  BodyId body;
  double speed_m_s = 0, tilt_deg = 0;
};
struct Crashed {
  double t_s = 0;
  BodyId body;
  double speed_m_s = 0, tilt_deg = 0;
};
// Two bodies not docking with each other came into contact (`other` a body, obstacle -1), or a
// flying body struck obstacle `obstacle` (other kNoBody) and crashed; speed_m_s: the bodies'
// relative speed (their centres') or the struck point's, as the step began.
struct Collision {
  double t_s = 0;
  BodyId body, other;
  int obstacle = -1;
  double speed_m_s = 0;
};
// A resting body left the ground.
struct TookOff {
  double t_s = 0;
  BodyId body;
};
// Rotors of one module get a fault (`mode`: off, stuck, degraded; `detection`: immediate,
// delayed, never), and the controller learns of it. Rotors by flat id 4 module + k.
struct Fault {
  double t_s = 0;
  int module = 0;
  std::vector<int> rotors;
  std::string_view mode, detection;
};
struct FaultDetected {
  double t_s = 0;
  int module = 0;
  std::vector<int> rotors;
  std::string_view mode;
};
// The last event of every run: why it ended; `body` kNoBody when no body caused it.
struct End {
  double t_s = 0;
  RunStatus status = RunStatus::Ok;
  BodyId body;
  std::string why;
};

}  // namespace event

using Event = std::variant<event::Start, event::Waypoint, event::Capture, event::Release, event::BackedOff,
                           event::Latch, event::Merge, event::Landed, event::Crashed, event::Collision, event::TookOff,
                           event::Fault, event::FaultDetected, event::End>;

// The event's simulated time, s.
double event_time_s(const Event& e);
// Its name in the outputs ("start", "waypoint", "capture", ...).
std::string_view event_type(const Event& e);

}  // namespace ftasim::engine
