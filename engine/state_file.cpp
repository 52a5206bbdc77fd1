// The saved-state file's framing: written and checked in one place.
#include "engine/state_file.h"

#include <algorithm>

#include <fmt/core.h>

#include "engine/state_hash.h"

namespace ftasim::engine {

std::string frame_state(const ScenarioSections& sections, std::string_view body) {
  StateWriter w;
  for (const char c : kStateFileMagic) w.byte(static_cast<std::uint8_t>(c));
  w(kStateFormatVersion);
  w(sections.size());
  for (const auto& [name, digest] : sections) {
    w(std::string_view(name));
    w(digest);
  }
  w(body.size());
  std::string out = w.take();
  out.append(body);
  StateHash h;
  h.bytes(out);
  StateWriter tail;
  tail(h.value());
  out += tail.bytes();
  return out;
}

std::string_view unframe_state(std::string_view file, const ScenarioSections& sections) {
  const std::size_t magic = kStateFileMagic.size();
  if (file.size() < magic || file.substr(0, magic) != kStateFileMagic)
    throw StateFileError("not an ftasim state file (it does not start with FTASTATE)");
  StateReader r(file.substr(magic));
  const std::uint64_t version = r.word();
  if (version != kStateFormatVersion)
    throw StateFileError(fmt::format("state format version {}; this ftasim reads version {}", version, kStateFormatVersion));
  // The header, read leniently: a file shorter than it says is truncated; one whose checksum
  // fails otherwise is damaged (before any section is compared: damage is not a scenario change).
  ScenarioSections saved;
  std::uint64_t body_size = 0;
  bool header_read = false;
  try {
    const std::uint64_t n = r.word();
    if (n <= 64) {
      for (std::uint64_t i = 0; i < n; ++i) {
        const std::uint64_t length = r.word();
        if (length > 64) throw StateFileError("damaged");
        std::string name;
        for (std::uint64_t k = 0; k < length; ++k) name.push_back(static_cast<char>(r.byte()));
        saved.emplace_back(std::move(name), r.word());
      }
      body_size = r.word();
      header_read = true;
    }
  } catch (const StateFileError&) {
  }
  const std::size_t header_end = file.size() - r.remaining();
  if (header_read && (body_size > file.size() || header_end + body_size + 8 > file.size())) throw StateFileError("truncated");
  if (!header_read && r.remaining() < 8) throw StateFileError("truncated");
  StateHash h;
  h.bytes(file.substr(0, file.size() - 8));
  StateReader tail(file.substr(file.size() - 8));
  if (!header_read || tail.word() != h.value() || header_end + body_size + 8 != file.size())
    throw StateFileError("damaged (its checksum does not match its contents)");
  for (const auto& [name, digest] : sections) {
    const auto it = std::find_if(saved.begin(), saved.end(), [&](const auto& s) { return s.first == name; });
    if (it == saved.end() || it->second != digest)
      throw StateFileError(fmt::format(
          "it was saved from a scenario whose {} differs (a continuation needs the same module, assembly, initial, "
          "obstacles, payloads, controller, docking and sim, but for sim.duration_s and sim.seed)",
          name));
  }
  if (saved.size() != sections.size()) throw StateFileError("it was saved from a scenario with other sections");
  return file.substr(header_end, body_size);
}

}  // namespace ftasim::engine
