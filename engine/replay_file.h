// The replay file (.ftr): a flight recorded frame by frame for a renderer, its writer and its reader.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/atomic_output.h"

namespace ftasim::engine {

// The byte layout is docs/replay-format.md; these are the versions this code writes and reads.
inline constexpr std::uint16_t kReplayVersionMajor = 1;  // readers reject a newer major version
inline constexpr std::uint16_t kReplayVersionMinor = 3;  // additions only: readers accept any minor (1: fault bits, 2: obstacles and planned paths, 3: member forces)

// Since minor 3: the truss members of one module whose axial forces a LOAD record holds, member
// 6 s + e being edge e of submodule s (assembly::module_set_truss's order).
inline constexpr int kMembersPerModule = 24;

// Bits of a rotor's flags byte; bits 2..7 are reserved (written 0, ignored by readers).
inline constexpr std::uint8_t kRotorFailed = 1u << 0;      // the rotor is out (off: bounded to zero speed)
inline constexpr std::uint8_t kRotorSaturated = 1u << 1;   // its command was clipped at a speed bound
inline constexpr std::uint8_t kRotorStuck = 1u << 2;       // since minor 1: held at one speed by a fault
inline constexpr std::uint8_t kRotorDegraded = 1u << 3;    // since minor 1: its thrust reduced by a fault
inline constexpr std::uint8_t kRotorUndetected = 1u << 4;  // since minor 1: the controller does not know its fault

// A payload as drawn: a point mass at one vertex of one module.
struct ReplayPayload {
  std::string name;
  double mass_kg = 0.0;
  int module = 0;  // module id
  int vertex = 4;  // 1..4: the module vertex in direction p_1..p_4 (4 = top)

  bool operator==(const ReplayPayload&) const = default;
};

// A static obstacle of the field as drawn (since minor 2): a box (its centre, its full lengths
// along its own axes, turned by yaw_deg about the vertical) or a vertical cylinder (its centre,
// radius and height). Only the shape's own fields are stored; the other shape's keep their defaults.
enum class ReplayObstacleShape { Box, Cylinder };
struct ReplayObstacle {
  ReplayObstacleShape shape = ReplayObstacleShape::Box;
  std::array<double, 3> centre_m = {0.0, 0.0, 0.0};  // the shape's centre, world frame
  std::array<double, 3> size_m = {1.0, 1.0, 1.0};    // box
  double yaw_deg = 0.0;                              // box
  double radius_m = 0.5;                             // cylinder
  double height_m = 1.0;                             // cylinder

  bool operator==(const ReplayObstacle&) const = default;
};

// An initial body's planned reference path (since minor 2): where its reference (the body's
// geometric centre) is at each of the times t_s, so that a renderer draws the plan beside the flight.
struct ReplayPlannedPath {
  int body = 0;                                 // the initial body's id, 0..M-1, each at most once
  std::vector<double> t_s;                      // finite, at least 0, strictly increasing; not empty
  std::vector<std::array<double, 3>> points_m;  // one per time, world frame

  bool operator==(const ReplayPlannedPath&) const = default;
};

// What a renderer needs to redraw the flight without the scenario; stored as the header's JSON.
// The rules each field follows (which the writer enforces and the reader requires) are in
// docs/replay-format.md; the defaults follow them, except duration_s, which a writer must set.
struct ReplayHeader {
  std::string scenario;  // the scenario's name
  std::uint64_t seed = 0;
  int level = 0;    // the target assembly's level, 0..scenario::kMaxLevel
  int modules = 1;  // M, 1..4^kMaxLevel; the rotors are R = 4 M, rotor 4 m + (k - 1) being rotor k of module m
  double record_rate_hz = 50.0;
  double duration_s = 0.0;  // the scenario's planned duration (positive); the recorded one is the last frame's time
  double module_edge_m = 0.4891;
  double submodule_edge_m = 0.24455;
  double rotor_radius_m = 0.0635;
  std::array<std::array<double, 3>, 4> rotor_hub_m{};  // module frame: origin at the module's centroid
  std::array<std::array<double, 3>, 4> rotor_axis{{{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}}};  // module frame
  std::array<int, 4> rotor_spin = {+1, -1, +1, -1};  // +1 counter-clockwise seen from above
  double rotor_speed_max_rad_s = 2930.0;             // to colour a rotor by its thrust fraction
  std::vector<ReplayPayload> payloads;
  std::vector<ReplayObstacle> obstacles;           // since minor 2: an older file reads with none
  std::vector<ReplayPlannedPath> planned_paths;    // since minor 2: an older file reads with none
  // Since minor 3: every frame is followed by the member forces of its modules (a LOAD record).
  // Written as a key only when true, so that a replay without them has the bytes it had before.
  bool member_forces = false;
  nlohmann::json extra = nlohmann::json::object();  // free-form additions, stored under "extra"

  int rotors() const { return 4 * modules; }
  bool operator==(const ReplayHeader&) const = default;
};

// One frame, viewing the reader's bytes: valid while the reader lives.
struct ReplayFrameView {
  double t_s = 0.0;
  std::span<const float> module_pose;          // M x 7: centroid x y z [m], unit quaternion w x y z; world frame
  std::span<const float> rotor_speed_rad_s;    // R
  std::span<const std::uint16_t> module_body;  // M: the rigid body each module belongs to at this time
  std::span<const std::uint8_t> rotor_flags;   // R: kRotorFailed | kRotorSaturated | kRotorStuck | ...
};

// One event: the stored JSON object, with its "type" and "t" read out.
struct ReplayEvent {
  double t_s = 0.0;
  std::string type;
  nlohmann::json data;  // the whole object, "type" and "t" included
};

// What is wrong with a replay file, for callers that react differently (a renderer may offer to
// play a truncated file's frames; the command line only reports).
enum class ReplayProblem {
  Unreadable,    // missing, unreadable, a folder
  Foreign,       // not an ftasim replay (bad magic)
  NewerVersion,  // a major version this code does not read
  Truncated,     // no valid trailer at the end: the writer did not finish
  Damaged,       // a checksum mismatch, an inconsistent record, or a value the format does not allow
};

// A replay file that cannot be read; what() is one line: "<file>: <problem>".
class ReplayError : public std::runtime_error {
 public:
  ReplayError(ReplayProblem problem, const std::string& file, const std::string& message)
      : std::runtime_error(file + ": " + message), problem_(problem) {}
  ReplayProblem problem() const { return problem_; }

 private:
  ReplayProblem problem_;
};

// Streams a replay to "<path>.tmp.<pid>" and renames it to <path> in finish(): the target path
// never holds a half-written replay. Destroyed without finish(), it removes the temporary.
// I/O failures throw std::runtime_error naming the path; misuse (wrong sizes, time going
// backwards, writing after finish) throws std::invalid_argument or std::logic_error. It refuses
// (std::invalid_argument) whatever ReplayReader would refuse to read: the header, event and
// status rules of both are the same code.
class ReplayWriter {
 public:
  ReplayWriter(const std::string& path, const ReplayHeader& header);
  ~ReplayWriter();
  ReplayWriter(const ReplayWriter&) = delete;
  ReplayWriter& operator=(const ReplayWriter&) = delete;

  // module_pose is M x 7 (x y z [m], qw qx qy qz), stored as float32; t_s is finite, at least 0,
  // strictly increases from frame to frame and is not before the last event. Allocates nothing
  // once the index reserved in the constructor (duration x rate frames) is not outgrown.
  void write_frame(double t_s, std::span<const double> module_pose, std::span<const std::uint16_t> module_body,
                   std::span<const double> rotor_speed_rad_s, std::span<const std::uint8_t> rotor_flags);
  // Since minor 3, only for a header with member_forces, and then once right after every
  // write_frame (before the next frame, event or finish()): the axial force [N, tension positive]
  // of each module's kMembersPerModule members, module-major (24 m + 6 s + e), NaN where the
  // frame has none (a free module, a body the model does not solve). Stored bit for bit.
  // Throws std::logic_error when not called so (std::invalid_argument for the wrong size, or
  // write_frame, write_event or finish() before it), and allocates nothing.
  void write_member_forces(std::span<const float> forces_N);
  // event is a JSON object with a string "type", UTF-8 strings and at most 64 levels of nesting;
  // its "t" is set to t_s (finite, at least 0, not before the last frame or event).
  void write_event(double t_s, const nlohmann::json& event);
  // Writes the trailer with the final status ("ok", "crashed", ...; UTF-8) and renames the file into place.
  void finish(const std::string& status);

  std::size_t frames_written() const { return frame_offsets_.size(); }
  std::size_t events_written() const { return event_offsets_.size(); }

 private:
  void write_record(const char (&tag)[5], std::uint32_t seq, const std::uint8_t* payload, std::size_t length);
  void put(const void* data, std::size_t n);
  void check_open(const char* what) const;
  void check_no_forces_due(const char* what) const;

  std::string path_;
  std::optional<AtomicOutput> output_;  // the temporary, made once the header is checked
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;  // bytes written so far
  int modules_ = 0;
  double last_frame_t_s_ = 0.0;
  double last_event_t_s_ = 0.0;
  bool finished_ = false;
  bool member_forces_ = false;     // the header says every frame is followed by its member forces
  bool member_forces_due_ = false;  // a frame was written and its member forces not yet
  std::vector<std::uint8_t> frame_buffer_;  // one whole frame record, reused
  std::vector<std::uint64_t> frame_offsets_;
  std::vector<std::uint64_t> event_offsets_;
};

// Opens a replay and validates all of it up front (every checksum, the header's fields, the
// events and the time order of all records, the trailer and its index), so that frame(i)
// afterwards is a constant-time view into the memory-mapped file. Only regular files are
// opened (a FIFO or a device is refused before any read could block or never end).
class ReplayReader {
 public:
  explicit ReplayReader(const std::string& path);  // throws ReplayError
  ~ReplayReader();
  ReplayReader(const ReplayReader&) = delete;
  ReplayReader& operator=(const ReplayReader&) = delete;

  const std::string& path() const { return path_; }
  const ReplayHeader& header() const { return header_; }
  std::uint16_t version_minor() const { return version_minor_; }
  std::size_t frame_count() const { return frame_times_s_.size(); }
  ReplayFrameView frame(std::size_t i) const;  // throws std::out_of_range
  double frame_time_s(std::size_t i) const { return frame_times_s_.at(i); }
  // The last frame at or before t_s; frame 0 for a time before it. Throws std::out_of_range without frames.
  std::size_t frame_at_time(double t_s) const;
  // Since minor 3: whether every frame has its member forces (the header's member_forces), and
  // frame i's: M x kMembersPerModule axial forces [N], tension positive, NaN where not computed;
  // a view into the mapped file like frame(). Empty for a replay without member forces; throws
  // std::out_of_range for a frame past the last.
  bool has_member_forces() const { return header_.member_forces; }
  std::span<const float> member_forces(std::size_t frame) const;
  // The largest finite |force| over every frame's member forces [N]; nullopt when the replay
  // has none, or none is finite. Reads every LOAD record (on demand: opening does not).
  std::optional<double> largest_member_force_N() const;
  const std::vector<ReplayEvent>& events() const { return events_; }
  const std::string& status() const { return status_; }
  double duration_s() const;  // the last frame's time (0 without frames)
  std::uint64_t file_size_bytes() const { return size_; }

 private:
  void parse();
  void parse_trailer(const std::uint8_t* payload, std::uint32_t length, std::uint64_t at);

  std::string path_;
  const std::uint8_t* data_ = nullptr;  // the mapped file
  std::uint64_t size_ = 0;
  std::uint16_t version_minor_ = 0;
  ReplayHeader header_;
  std::vector<std::uint64_t> frame_payload_offsets_;
  std::vector<double> frame_times_s_;
  std::vector<ReplayEvent> events_;
  std::vector<std::uint64_t> event_record_offsets_;  // to check the trailer's index
  std::uint64_t trailer_offset_ = 0;
  std::string status_;
};

}  // namespace ftasim::engine
