// The JSON line of an event in events.jsonl (and the replay's event block): the recorder's one serialiser.
#pragma once

#include <string>

#include "engine/events.h"

namespace ftasim::engine {

// One JSON object, no newline; keys in the order docs/outputs.md lists them, numbers in their
// shortest exact decimal form.
std::string event_json(const Event& e);

}  // namespace ftasim::engine
