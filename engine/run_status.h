// RunStatus: how a run ended, with the names the outputs use.
#pragma once

#include <ostream>
#include <string_view>

namespace ftasim::engine {

enum class RunStatus {
  Ok,           // the planned duration was reached
  Crashed,      // a body hit the ground (or another obstacle) too hard
  Diverged,     // the state left the finite range
  LostControl,  // a body tilted past 90 degrees
};

// "ok", "crashed", "diverged", "lost_control": summary.json's `status`, the end event's, the replay's.
constexpr std::string_view status_name(RunStatus s) {
  switch (s) {
    case RunStatus::Ok: return "ok";
    case RunStatus::Crashed: return "crashed";
    case RunStatus::Diverged: return "diverged";
    case RunStatus::LostControl: return "lost_control";
  }
  return "unknown";
}

inline std::ostream& operator<<(std::ostream& out, RunStatus s) { return out << status_name(s); }

}  // namespace ftasim::engine
