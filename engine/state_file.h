// The saved-state file: its framing around the state's canonical bytes (magic, format version, the scenario's section digests, a checksum).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ftasim::engine {

// A state file: "FTASTATE", the format version, the digests of the scenario sections a
// continuation must share (name and 64-bit digest each), the body (Simulation's structure and
// field list, engine/state_hash.h), and the FNV-1a hash of every byte before it. All integers
// as 8 bytes little-endian; a text as its length and bytes.
inline constexpr std::string_view kStateFileMagic = "FTASTATE";
inline constexpr std::uint64_t kStateFormatVersion = 6;  // 6: the step-start states and latch totals beside the state

// Each section's name and digest, in a fixed order (tools/scenario/scenario_digest.h makes them).
using ScenarioSections = std::vector<std::pair<std::string, std::uint64_t>>;

std::string frame_state(const ScenarioSections& sections, std::string_view body);

// The body of a state file, once its framing holds and the scenario's sections match those it
// was saved from; StateFileError (engine/state_hash.h) with one line otherwise: not a state
// file, another format version, truncated, damaged, or saved from a scenario that differs in a
// named section.
std::string_view unframe_state(std::string_view file, const ScenarioSections& sections);

}  // namespace ftasim::engine
