// The replay file (.ftr): its writer, streaming to a temporary, and its reader, validating everything up front.
#include "engine/replay_file.h"
#include "engine/atomic_output.h"
#include "engine/input_file.h"
#include "engine/printable_text.h"
#include "engine/scenario.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string_view>
#include <utility>

#include <sys/mman.h>

#include <fmt/core.h>
#include <zlib.h>

namespace ftasim::engine {

// The file's numbers are little-endian and the reader views them in place.
static_assert(std::endian::native == std::endian::little, "the replay format is little-endian");
static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr char kMagic[9] = "FTREPLAY";              // bytes 0..7 of every replay
constexpr char kEndMagic[9] = "FTREPEND";           // the last 8 bytes of a finished replay
constexpr std::size_t kPreambleBytes = 16;          // magic, u16 major, u16 minor, u32 crc32 of bytes 0..11
constexpr std::size_t kRecordHeaderBytes = 16;      // tag[4], u32 seq, u32 length, u32 crc32
constexpr std::size_t kFooterBytes = 16;            // u64 trailer offset, end magic
constexpr std::uint32_t kMaxEventBytes = 1u << 24;  // longer is a damaged length, not an event

constexpr char kHeadTag[5] = "HEAD";
constexpr char kFrameTag[5] = "FRAM";
constexpr char kEventTag[5] = "EVNT";
constexpr char kTrailerTag[5] = "TRLR";
constexpr char kLoadTag[5] = "LOAD";  // since minor 3: a frame's member forces, right after it

constexpr std::size_t padded8(std::size_t n) { return (n + 7) & ~std::size_t{7}; }

// Frame payload: f64 t, f32 pose[M][7], f32 speed[R], u16 body[M], u8 flags[R]; R = 4 M.
constexpr std::size_t frame_payload_bytes(std::size_t modules) {
  return 8 + 28 * modules + 16 * modules + 2 * modules + 4 * modules;
}
constexpr std::size_t pose_offset(std::size_t) { return 8; }
constexpr std::size_t speed_offset(std::size_t m) { return 8 + 28 * m; }
constexpr std::size_t body_offset(std::size_t m) { return 8 + 44 * m; }
constexpr std::size_t flags_offset(std::size_t m) { return 8 + 46 * m; }

// Member-forces payload: f32 force[M][24]; a multiple of 8 bytes, so it needs no padding.
constexpr std::size_t member_forces_bytes(std::size_t modules) { return 4 * kMembersPerModule * modules; }

template <class T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <class T>
void store(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

std::uint32_t crc_of(const std::uint8_t* p, std::size_t n, std::uint32_t crc = 0) {
  if (n == 0) return crc;  // zlib answers a null buffer with the initial value, whatever crc was
  return static_cast<std::uint32_t>(crc32_z(crc, p, n));
}

const std::uint8_t* bytes_of(const char* s) { return reinterpret_cast<const std::uint8_t*>(s); }

// ---------------------------------------------------------------------------------------------
// The rules of a valid replay (docs/replay-format.md, "What a valid replay holds"). The writer
// refuses to write what breaks them and the reader refuses a file that does, with the same code,
// so that the two cannot drift apart.

constexpr int kMaxModules = 1 << (2 * scenario::kMaxLevel);  // the largest target assembly, 4^kMaxLevel
static_assert(2 * kMaxModules <= 65536, "body ids (fewer than 2 M: B initial bodies, then one per merge) are u16");
constexpr int kMaxJsonDepth = 64;  // nesting of arrays and objects: deeper would overflow the stack when copied
constexpr double kUnitLengthTolerance = 1e-6;  // a rotor axis is unit length to this (doubles round-trip exactly)
constexpr std::size_t kMaxShownChars = 60;     // of a bad value quoted in a message

// A broken rule, in words that follow the name of what broke it ("header ", "event 3 (...) ").
class RuleBroken : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void broken(const std::string& words) { throw RuleBroken(words); }

// Where `text` stops being UTF-8, in words ("byte 3 of it is 0xff"); empty when all of it is.
std::string utf8_problem(std::string_view text, const char* of_it = "of it") {
  const std::size_t k = valid_utf8_prefix(text);
  if (k == text.size()) return "";
  return fmt::format("byte {} {} is 0x{:02x}", k, of_it, static_cast<unsigned char>(text[k]));
}

// A JSON value as a message quotes it: the number as the file holds it (2^62 stays
// 4611686018427387904), ASCII only, cut short when long.
std::string shown(const json& v) {
  if (v.is_number_float() && !std::isfinite(v.get<double>())) return fmt::format("{}", v.get<double>());
  std::string s = v.dump(-1, ' ', true, json::error_handler_t::replace);
  if (s.size() > kMaxShownChars) s = s.substr(0, kMaxShownChars - 3) + "...";
  return s;
}

// The first byte of JSON text where arrays and objects nest deeper than kMaxJsonDepth, or npos.
// Checked before parsing: nlohmann::json parses any depth but copies and prints recursively.
std::size_t too_deep_at(std::string_view text) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string_view::npos;
}

// The nesting depth of a value (0 for a number, 1 for [1, 2]), measured without recursion: a
// value too deep to copy or print must not overflow the stack while it is measured.
int depth_of(const json& v) {
  std::vector<std::pair<const json*, int>> stack = {{&v, 1}};
  int deepest = 0;
  while (!stack.empty()) {
    const auto [p, d] = stack.back();
    stack.pop_back();
    if (!p->is_structured()) continue;
    deepest = std::max(deepest, d);
    if (deepest > kMaxJsonDepth) break;
    for (const json& child : *p) stack.emplace_back(&child, d + 1);
  }
  return deepest;
}

// What a JSON text (a header or an event) must be before it is parsed: UTF-8, not too deep.
std::string json_text_problem(std::string_view text) {
  if (std::string p = utf8_problem(text, "of its JSON"); !p.empty()) return "is not UTF-8 text: " + p;
  if (const std::size_t at = too_deep_at(text); at != std::string_view::npos)
    return fmt::format("nests JSON deeper than {} levels (at byte {} of its text)", kMaxJsonDepth, at);
  return "";
}

const char* json_kind(const json& v) {
  switch (v.type()) {
    case json::value_t::object:
      return "a JSON object";
    case json::value_t::array:
      return "a JSON array";
    case json::value_t::string:
      return "a JSON string";
    case json::value_t::boolean:
      return "a JSON boolean";
    case json::value_t::null:
      return "JSON null";
    default:
      return "a JSON number";
  }
}

// Parses a record's JSON text, checked first by json_text_problem.
json parse_json(const std::uint8_t* p, std::size_t n) {
  const std::string_view text(reinterpret_cast<const char*>(p), n);
  if (std::string problem = json_text_problem(text); !problem.empty()) broken(problem);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    broken(fmt::format("is not valid JSON (a syntax error at byte {} of its text)", e.byte));
  } catch (const json::out_of_range&) {
    broken("is not valid JSON (a number in it is too large for a 64-bit float)");
  } catch (const json::exception&) {
    broken("is not valid JSON");
  }
}

// Fields of the header and of events, named in messages by their path ("payloads[1].module").
[[noreturn]] void expected(const std::string& name, const json& v, const std::string& what) {
  broken(fmt::format("field \"{}\" is {}: expected {}", name, shown(v), what));
}

const json& field(const json& object, const std::string& prefix, const char* key) {
  const auto it = object.find(key);
  if (it == object.end()) broken(fmt::format("field \"{}{}\" is missing", prefix, key));
  return *it;
}

// An integer of the JSON (4.5 and 4.0 are not), lo..hi; `note` follows the range in the message.
std::int64_t integer_in(const json& v, const std::string& name, std::int64_t lo, std::int64_t hi,
                        const std::string& note = "") {
  bool ok = false;
  std::int64_t i = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    ok = u <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    i = static_cast<std::int64_t>(u);
  } else if (v.is_number_integer()) {
    ok = true;
    i = v.get<std::int64_t>();
  }
  if (!ok || i < lo || i > hi) expected(name, v, fmt::format("an integer {}..{}{}", lo, hi, note));
  return i;
}

double finite_number(const json& v, const std::string& name) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) expected(name, v, "a finite number");
  return v.get<double>();
}

double positive_number(const json& v, const std::string& name) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0))
    expected(name, v, "a positive number");
  return v.get<double>();
}

std::string text_field(const json& v, const std::string& name) {
  if (!v.is_string()) expected(name, v, "a string");
  const auto& s = v.get_ref<const std::string&>();
  if (std::string p = utf8_problem(s); !p.empty()) broken(fmt::format("field \"{}\" is not UTF-8 text: {}", name, p));
  return s;
}

// Four [x, y, z] of finite numbers, one per rotor of a module; unit length when `unit`.
std::array<std::array<double, 3>, 4> per_rotor_vectors(const json& v, const std::string& name, bool unit) {
  const char* what =
      unit ? "4 unit vectors [x, y, z], one per rotor" : "4 points [x, y, z] of finite numbers, one per rotor";
  if (!v.is_array() || v.size() != 4) expected(name, v, what);
  std::array<std::array<double, 3>, 4> out{};
  for (std::size_t k = 0; k < 4; ++k) {
    const std::string name_k = fmt::format("{}[{}]", name, k);
    if (!v[k].is_array() || v[k].size() != 3) expected(name_k, v[k], "[x, y, z]: three finite numbers");
    for (std::size_t a = 0; a < 3; ++a) out[k][a] = finite_number(v[k][a], fmt::format("{}[{}]", name_k, a));
    if (unit) {
      const double length = std::hypot(out[k][0], out[k][1], out[k][2]);
      if (!(std::abs(length - 1.0) <= kUnitLengthTolerance))
        expected(name_k, v[k], fmt::format("a unit vector (its length is {})", length));
    }
  }
  return out;
}

// [x, y, z]: three finite numbers, or three positive ones (a box's lengths).
std::array<double, 3> xyz(const json& v, const std::string& name, bool positive) {
  const char* what = positive ? "[x, y, z]: three positive numbers" : "[x, y, z]: three finite numbers";
  if (!v.is_array() || v.size() != 3) expected(name, v, what);
  std::array<double, 3> out{};
  for (std::size_t a = 0; a < 3; ++a) {
    const std::string name_a = fmt::format("{}[{}]", name, a);
    out[a] = positive ? positive_number(v[a], name_a) : finite_number(v[a], name_a);
  }
  return out;
}

// `obstacles` (since minor 2): boxes and vertical cylinders, each with its own shape's keys.
std::vector<ReplayObstacle> obstacles_from_json(const json& v) {
  if (!v.is_array()) expected("obstacles", v, "an array of obstacles");
  std::vector<ReplayObstacle> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const json& oj = v[i];
    const std::string name = fmt::format("obstacles[{}]", i);
    if (!oj.is_object()) expected(name, oj, "an object {\"shape\": \"box\" or \"cylinder\", \"centre_m\", ...}");
    const std::string prefix = name + ".";
    ReplayObstacle o;
    const json& shape = field(oj, prefix, "shape");
    if (shape == "box")
      o.shape = ReplayObstacleShape::Box;
    else if (shape == "cylinder")
      o.shape = ReplayObstacleShape::Cylinder;
    else
      expected(prefix + "shape", shape, "\"box\" or \"cylinder\"");
    o.centre_m = xyz(field(oj, prefix, "centre_m"), prefix + "centre_m", false);
    if (o.shape == ReplayObstacleShape::Box) {
      o.size_m = xyz(field(oj, prefix, "size_m"), prefix + "size_m", true);
      o.yaw_deg = finite_number(field(oj, prefix, "yaw_deg"), prefix + "yaw_deg");
    } else {
      o.radius_m = positive_number(field(oj, prefix, "radius_m"), prefix + "radius_m");
      o.height_m = positive_number(field(oj, prefix, "height_m"), prefix + "height_m");
    }
    out.push_back(o);
  }
  return out;
}

// `planned_paths` (since minor 2): one per initial body at most, its times increasing, a point
// per time. Element names are made only for a message: a path holds hundreds of samples.
std::vector<ReplayPlannedPath> planned_paths_from_json(const json& v, int modules) {
  if (!v.is_array()) expected("planned_paths", v, "an array of planned paths");
  std::vector<ReplayPlannedPath> out;
  out.reserve(v.size());
  std::vector<int> path_of_body(static_cast<std::size_t>(modules), -1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const json& pj = v[i];
    const std::string name = fmt::format("planned_paths[{}]", i);
    if (!pj.is_object()) expected(name, pj, "an object {\"body\", \"t_s\", \"points_m\"}");
    const std::string prefix = name + ".";
    ReplayPlannedPath p;
    const json& body = field(pj, prefix, "body");
    p.body = static_cast<int>(integer_in(body, prefix + "body", 0, modules - 1,
                                         fmt::format(" (an initial body's id: at most one per module of the {})", modules)));
    int& earlier = path_of_body[static_cast<std::size_t>(p.body)];
    if (earlier >= 0)
      expected(prefix + "body", body,
               fmt::format("a body without a path before it (planned_paths[{}] is body {}'s)", earlier, p.body));
    earlier = static_cast<int>(i);
    const json& t = field(pj, prefix, "t_s");
    if (!t.is_array() || t.empty()) expected(prefix + "t_s", t, "a non-empty array of times [s]");
    p.t_s.reserve(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) {
      const json& tk = t[k];
      const double value = tk.is_number() ? tk.get<double>() : std::numeric_limits<double>::quiet_NaN();
      if (!std::isfinite(value) || value < 0)
        expected(fmt::format("{}t_s[{}]", prefix, k), tk, "a finite time of at least 0 s");
      if (k > 0 && !(value > p.t_s.back()))
        expected(fmt::format("{}t_s[{}]", prefix, k), tk, fmt::format("a time after t_s[{}] ({} s)", k - 1, p.t_s.back()));
      p.t_s.push_back(value);
    }
    const json& points = field(pj, prefix, "points_m");
    if (!points.is_array() || points.size() != t.size())
      expected(prefix + "points_m", points, fmt::format("{} points [x, y, z], one per time of t_s", t.size()));
    p.points_m.resize(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) {
      const json& pk = points[k];
      bool ok = pk.is_array() && pk.size() == 3;
      for (std::size_t a = 0; ok && a < 3; ++a) {
        ok = pk[a].is_number() && std::isfinite(pk[a].get<double>());
        if (ok) p.points_m[k][a] = pk[a].get<double>();
      }
      if (!ok) xyz(pk, fmt::format("{}points_m[{}]", prefix, k), false);  // names what is wrong, and throws
    }
    out.push_back(std::move(p));
  }
  return out;
}

// The header from its JSON, every field checked; `major` is the preamble's version.
ReplayHeader header_from_json(const json& j, std::uint16_t major) {
  if (!j.is_object()) broken(fmt::format("is {}, not a JSON object", json_kind(j)));
  const json& format = field(j, "", "format");
  if (format != "ftasim-replay") expected("format", format, "\"ftasim-replay\"");
  const json& version = field(j, "", "version");
  if (!version.is_array() || version.size() != 2) expected("version", version, "[major, minor]");
  for (std::size_t k = 0; k < 2; ++k) integer_in(version[k], fmt::format("version[{}]", k), 0, 65535);
  if (version[0] != major) expected("version", version, fmt::format("major version {}, as in the preamble", major));

  ReplayHeader h;
  h.scenario = text_field(field(j, "", "scenario"), "scenario");
  const json& seed = field(j, "", "seed");
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<std::int64_t>() >= 0))
    expected("seed", seed, "an integer 0..18446744073709551615");
  h.seed = seed.get<std::uint64_t>();
  h.level = static_cast<int>(integer_in(field(j, "", "level"), "level", 0, scenario::kMaxLevel));
  h.modules = static_cast<int>(integer_in(field(j, "", "modules"), "modules", 1, kMaxModules));
  const json& rotors = field(j, "", "rotors");
  if (integer_in(rotors, "rotors", 4, 4 * kMaxModules) != h.rotors())
    expected("rotors", rotors, fmt::format("4 x \"modules\" = {}", h.rotors()));
  h.record_rate_hz = positive_number(field(j, "", "record_rate_hz"), "record_rate_hz");
  h.duration_s = positive_number(field(j, "", "duration_s"), "duration_s");
  h.module_edge_m = positive_number(field(j, "", "module_edge_m"), "module_edge_m");
  h.submodule_edge_m = positive_number(field(j, "", "submodule_edge_m"), "submodule_edge_m");
  h.rotor_radius_m = positive_number(field(j, "", "rotor_radius_m"), "rotor_radius_m");
  h.rotor_hub_m = per_rotor_vectors(field(j, "", "rotor_hub_m"), "rotor_hub_m", false);
  h.rotor_axis = per_rotor_vectors(field(j, "", "rotor_axis"), "rotor_axis", true);
  const json& spin = field(j, "", "rotor_spin");
  if (!spin.is_array() || spin.size() != 4) expected("rotor_spin", spin, "4 spins, +1 or -1, one per rotor");
  for (std::size_t k = 0; k < 4; ++k) {
    const json& s = spin[k];
    if (!s.is_number_integer() || (s != 1 && s != -1)) expected(fmt::format("rotor_spin[{}]", k), s, "+1 or -1");
    h.rotor_spin[k] = s.get<int>();
  }
  h.rotor_speed_max_rad_s = positive_number(field(j, "", "rotor_speed_max_rad_s"), "rotor_speed_max_rad_s");
  const json& payloads = field(j, "", "payloads");
  if (!payloads.is_array()) expected("payloads", payloads, "an array of payloads");
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    const json& pj = payloads[i];
    const std::string name = fmt::format("payloads[{}]", i);
    if (!pj.is_object()) expected(name, pj, "an object {\"name\", \"mass_kg\", \"module\", \"vertex\"}");
    const std::string prefix = name + ".";
    ReplayPayload p;
    p.name = text_field(field(pj, prefix, "name"), prefix + "name");
    p.mass_kg = positive_number(field(pj, prefix, "mass_kg"), prefix + "mass_kg");
    p.module = static_cast<int>(integer_in(field(pj, prefix, "module"), prefix + "module", 0, h.modules - 1,
                                           fmt::format(" (a module of the {} in the replay)", h.modules)));
    p.vertex = static_cast<int>(integer_in(field(pj, prefix, "vertex"), prefix + "vertex", 1, 4));
    h.payloads.push_back(std::move(p));
  }
  // Optional since minor 2: a reader of an older file sees no obstacles and no paths.
  if (const auto obstacles = j.find("obstacles"); obstacles != j.end()) h.obstacles = obstacles_from_json(*obstacles);
  if (const auto paths = j.find("planned_paths"); paths != j.end())
    h.planned_paths = planned_paths_from_json(*paths, h.modules);
  // Optional since minor 3: absent is false (an older file, or a run without them).
  if (const auto forces = j.find("member_forces"); forces != j.end()) {
    if (!forces->is_boolean()) expected("member_forces", *forces, "true or false (a JSON boolean)");
    h.member_forces = forces->get<bool>();
  }
  // Optional: a reader of files without it sees {} (the writer always writes it).
  if (const auto extra = j.find("extra"); extra != j.end()) {
    if (!extra->is_object()) expected("extra", *extra, "a JSON object");
    h.extra = *extra;
  }
  return h;
}

// What an event's JSON must hold: an object with a string "type" and a number "t" (checked by
// the time rules below); returns "t".
double event_time(const json& e) {
  if (!e.is_object()) broken(fmt::format("is {}, not a JSON object", json_kind(e)));
  text_field(field(e, "", "type"), "type");
  const json& t = field(e, "", "t");
  if (!t.is_number()) expected("t", t, "a number (the time in s)");
  return t.get<double>();
}

// The time order of the records: every time finite and at least 0; frame times strictly
// increasing; no record earlier than one before it in the file (an event at a frame's time may
// come before or after it). The words follow "frame 3" or "event 3"; empty when nothing is wrong.
struct RecordTimes {
  std::size_t frames = 0;  // frames and events before this record
  double last_frame_t_s = 0.0;
  std::size_t events = 0;
  double last_event_t_s = 0.0;
};

std::string time_problem(const RecordTimes& before, double t_s, bool is_frame) {
  if (!std::isfinite(t_s) || t_s < 0) return fmt::format("has time {} s: expected a finite time of at least 0 s", t_s);
  if (before.frames > 0 && (is_frame ? !(t_s > before.last_frame_t_s) : t_s < before.last_frame_t_s))
    return fmt::format("has time {} s, {} frame {} before it ({} s)", t_s, is_frame ? "not after" : "earlier than",
                       before.frames - 1, before.last_frame_t_s);
  if (before.events > 0 && t_s < before.last_event_t_s)
    return fmt::format("has time {} s, earlier than event {} before it ({} s)", t_s, before.events - 1,
                       before.last_event_t_s);
  return "";
}

json header_json(const ReplayHeader& h) {
  // nlohmann::json keeps object keys sorted and prints numbers in shortest round-trip form,
  // so the same header always gives the same bytes.
  json j;
  j["format"] = "ftasim-replay";
  j["version"] = {kReplayVersionMajor, kReplayVersionMinor};
  j["scenario"] = h.scenario;
  j["seed"] = h.seed;
  j["level"] = h.level;
  j["modules"] = h.modules;
  j["rotors"] = h.rotors();
  j["record_rate_hz"] = h.record_rate_hz;
  j["duration_s"] = h.duration_s;
  j["module_edge_m"] = h.module_edge_m;
  j["submodule_edge_m"] = h.submodule_edge_m;
  j["rotor_radius_m"] = h.rotor_radius_m;
  j["rotor_hub_m"] = h.rotor_hub_m;
  j["rotor_axis"] = h.rotor_axis;
  j["rotor_spin"] = h.rotor_spin;
  j["rotor_speed_max_rad_s"] = h.rotor_speed_max_rad_s;
  j["payloads"] = json::array();
  for (const auto& p : h.payloads)
    j["payloads"].push_back({{"name", p.name}, {"mass_kg", p.mass_kg}, {"module", p.module}, {"vertex", p.vertex}});
  j["obstacles"] = json::array();
  for (const auto& o : h.obstacles) {
    if (o.shape == ReplayObstacleShape::Box)
      j["obstacles"].push_back({{"shape", "box"}, {"centre_m", o.centre_m}, {"size_m", o.size_m}, {"yaw_deg", o.yaw_deg}});
    else
      j["obstacles"].push_back(
          {{"shape", "cylinder"}, {"centre_m", o.centre_m}, {"radius_m", o.radius_m}, {"height_m", o.height_m}});
  }
  j["planned_paths"] = json::array();
  for (const auto& p : h.planned_paths)
    j["planned_paths"].push_back({{"body", p.body}, {"t_s", p.t_s}, {"points_m", p.points_m}});
  // Only when true: a replay without member forces keeps the header it had before minor 3.
  if (h.member_forces) j["member_forces"] = true;
  j["extra"] = h.extra;
  return j;
}

// The header's JSON text; std::invalid_argument where the reader would refuse the header.
std::string checked_header_text(const ReplayHeader& h) {
  const auto refuse = [](const std::string& words) { throw std::invalid_argument("replay header: " + words); };
  // Measured before header_json copies it: the copy recurses.
  if (1 + depth_of(h.extra) > kMaxJsonDepth)
    refuse(fmt::format("field \"extra\" nests JSON deeper than the {} levels a header may have", kMaxJsonDepth));
  const json j = header_json(h);
  try {
    header_from_json(j, kReplayVersionMajor);
  } catch (const RuleBroken& e) {
    refuse(e.what());
  }
  try {
    return j.dump();
  } catch (const json::type_error&) {  // only "extra" is not checked string by string above
    refuse("field \"extra\" holds a string that is not UTF-8 text");
  }
  return "";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer

ReplayWriter::ReplayWriter(const std::string& path, const ReplayHeader& header)
    : path_(path), modules_(header.modules), member_forces_(header.member_forces) {
  const std::string text = checked_header_text(header);
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  if (ec) throw std::runtime_error(path + ": cannot create folder: " + ec.message());
  if (fs::is_directory(target, ec)) throw std::runtime_error(path + ": cannot write: a folder of that name exists");
  output_.emplace(path, AtomicOutput::Kind::File);
  file_ = output_->open_stream();

  try {  // a constructor that throws runs no destructor: the stream is closed here
    frame_buffer_.assign(padded8(frame_payload_bytes(static_cast<std::size_t>(modules_))), 0);
    const double expected_frames = header.duration_s * header.record_rate_hz + 2;
    frame_offsets_.reserve(static_cast<std::size_t>(std::min(expected_frames, 1e7)));

    std::uint8_t preamble[kPreambleBytes] = {};
    std::memcpy(preamble, kMagic, 8);
    store<std::uint16_t>(preamble + 8, kReplayVersionMajor);
    store<std::uint16_t>(preamble + 10, kReplayVersionMinor);
    store<std::uint32_t>(preamble + 12, crc_of(preamble, 12));
    put(preamble, sizeof preamble);
    write_record(kHeadTag, 0, bytes_of(text.data()), text.size());
  } catch (...) {
    if (file_) std::fclose(file_);  // output_, a member, removes the temporary as it goes
    file_ = nullptr;
    throw;
  }
}

ReplayWriter::~ReplayWriter() {
  if (file_) std::fclose(file_);
  // output_ goes next, and removes the temporary unless finish() committed it.
}

void ReplayWriter::check_open(const char* what) const {
  if (finished_) throw std::logic_error(path_ + ": " + what + " after finish()");
  if (!file_) throw std::logic_error(path_ + ": " + what + " after a write failed");
}

void ReplayWriter::check_no_forces_due(const char* what) const {
  if (member_forces_due_)
    throw std::logic_error(fmt::format("{}: {} before the member forces of frame {} (the header says member_forces: "
                                       "write_member_forces comes right after each write_frame)",
                                       path_, what, frame_offsets_.size() - 1));
}

void ReplayWriter::put(const void* data, std::size_t n) {
  if (std::fwrite(data, 1, n, file_) != n) {
    const std::string why = std::strerror(errno);
    std::fclose(file_);
    file_ = nullptr;  // the destructor removes the temporary
    throw std::runtime_error(path_ + ": cannot write: " + why);
  }
  offset_ += n;
}

void ReplayWriter::write_record(const char (&tag)[5], std::uint32_t seq, const std::uint8_t* payload,
                                std::size_t length) {
  if (length > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument(path_ + ": a replay record longer than 4 GiB");
  std::uint8_t head[kRecordHeaderBytes];
  std::memcpy(head, tag, 4);
  store<std::uint32_t>(head + 4, seq);
  store<std::uint32_t>(head + 8, static_cast<std::uint32_t>(length));
  static constexpr std::uint8_t zeros[8] = {};
  const std::size_t pad = padded8(length) - length;
  // The checksum covers every byte of the record but itself, padding included.
  std::uint32_t crc = crc_of(head, 12);
  crc = crc_of(payload, length, crc);
  crc = crc_of(zeros, pad, crc);
  store<std::uint32_t>(head + 12, crc);
  put(head, sizeof head);
  put(payload, length);
  put(zeros, pad);
}

void ReplayWriter::write_frame(double t_s, std::span<const double> module_pose,
                               std::span<const std::uint16_t> module_body, std::span<const double> rotor_speed_rad_s,
                               std::span<const std::uint8_t> rotor_flags) {
  check_open("write_frame");
  check_no_forces_due("write_frame");
  const auto m = static_cast<std::size_t>(modules_);
  if (module_pose.size() != 7 * m || module_body.size() != m || rotor_speed_rad_s.size() != 4 * m ||
      rotor_flags.size() != 4 * m)
    throw std::invalid_argument(fmt::format(
        "{}: write_frame wants {} pose values, {} body ids, {} rotor speeds and {} flags; got {}, {}, {}, {}", path_,
        7 * m, m, 4 * m, 4 * m, module_pose.size(), module_body.size(), rotor_speed_rad_s.size(), rotor_flags.size()));
  const RecordTimes before{frame_offsets_.size(), last_frame_t_s_, event_offsets_.size(), last_event_t_s_};
  if (const std::string problem = time_problem(before, t_s, true); !problem.empty())
    throw std::invalid_argument(fmt::format("{}: frame {} {}", path_, frame_offsets_.size(), problem));

  std::uint8_t* p = frame_buffer_.data();
  store<double>(p, t_s);
  for (std::size_t i = 0; i < 7 * m; ++i) store<float>(p + pose_offset(m) + 4 * i, static_cast<float>(module_pose[i]));
  for (std::size_t i = 0; i < 4 * m; ++i)
    store<float>(p + speed_offset(m) + 4 * i, static_cast<float>(rotor_speed_rad_s[i]));
  std::memcpy(p + body_offset(m), module_body.data(), 2 * m);
  std::memcpy(p + flags_offset(m), rotor_flags.data(), 4 * m);

  const std::uint64_t at = offset_;
  write_record(kFrameTag, static_cast<std::uint32_t>(frame_offsets_.size()), p, frame_payload_bytes(m));
  frame_offsets_.push_back(at);
  last_frame_t_s_ = t_s;
  member_forces_due_ = member_forces_;
}

void ReplayWriter::write_member_forces(std::span<const float> forces_N) {
  check_open("write_member_forces");
  if (!member_forces_)
    throw std::logic_error(path_ + ": write_member_forces in a replay whose header does not say member_forces");
  if (!member_forces_due_)
    throw std::logic_error(frame_offsets_.empty()
                               ? path_ + ": write_member_forces before the first frame (they follow their frame)"
                               : fmt::format("{}: write_member_forces twice for frame {} (once after each write_frame)",
                                             path_, frame_offsets_.size() - 1));
  const auto m = static_cast<std::size_t>(modules_);
  if (forces_N.size() != kMembersPerModule * m)
    throw std::invalid_argument(fmt::format("{}: write_member_forces wants {} forces ({} per module of {}); got {}",
                                            path_, kMembersPerModule * m, kMembersPerModule, m, forces_N.size()));
  // Little-endian float32 as the file holds them (asserted above): written as they are, NaN's bits too.
  write_record(kLoadTag, static_cast<std::uint32_t>(frame_offsets_.size() - 1),
               reinterpret_cast<const std::uint8_t*>(forces_N.data()), member_forces_bytes(m));
  member_forces_due_ = false;
}

void ReplayWriter::write_event(double t_s, const nlohmann::json& event) {
  check_open("write_event");
  check_no_forces_due("write_event");
  const std::size_t n = event_offsets_.size();
  const auto refuse = [&](const std::string& words) {
    throw std::invalid_argument(
        fmt::format("{}: event {}{}{}", path_, n, words.rfind("field ", 0) == 0 ? ": " : " ", words));
  };
  if (!event.is_object()) refuse(fmt::format("is {}, not a JSON object with a string \"type\"", json_kind(event)));
  if (depth_of(event) > kMaxJsonDepth) refuse(fmt::format("nests JSON deeper than {} levels", kMaxJsonDepth));
  json e = event;
  e["t"] = t_s;
  try {
    event_time(e);
  } catch (const RuleBroken& ex) {
    refuse(ex.what());
  }
  const RecordTimes before{frame_offsets_.size(), last_frame_t_s_, n, last_event_t_s_};
  if (const std::string problem = time_problem(before, t_s, false); !problem.empty()) refuse(problem);
  std::string text;
  try {
    text = e.dump();
  } catch (const json::type_error&) {
    refuse("holds a string that is not UTF-8 text");
  }
  if (text.size() > kMaxEventBytes)
    refuse(fmt::format("is {} bytes of JSON, more than the 16 MiB an event may be", text.size()));
  const std::uint64_t at = offset_;
  write_record(kEventTag, static_cast<std::uint32_t>(n), bytes_of(text.data()), text.size());
  event_offsets_.push_back(at);
  last_event_t_s_ = t_s;
}

void ReplayWriter::finish(const std::string& status) {
  check_open("finish");
  check_no_forces_due("finish");
  if (const std::string problem = utf8_problem(status); !problem.empty())
    throw std::invalid_argument(fmt::format("{}: the final status is not UTF-8 text: {}", path_, problem));
  const std::size_t frames = frame_offsets_.size(), events = event_offsets_.size();
  std::vector<std::uint8_t> trailer(16 + 8 * (frames + events) + 4 + status.size());
  std::uint8_t* p = trailer.data();
  store<std::uint64_t>(p, frames);
  store<std::uint64_t>(p + 8, events);
  p += 16;
  for (const std::uint64_t o : frame_offsets_) store<std::uint64_t>(p, o), p += 8;
  for (const std::uint64_t o : event_offsets_) store<std::uint64_t>(p, o), p += 8;
  store<std::uint32_t>(p, static_cast<std::uint32_t>(status.size()));
  std::memcpy(p + 4, status.data(), status.size());

  const std::uint64_t trailer_at = offset_;
  write_record(kTrailerTag, 0, trailer.data(), trailer.size());
  std::uint8_t footer[kFooterBytes];
  store<std::uint64_t>(footer, trailer_at);
  std::memcpy(footer + 8, kEndMagic, 8);
  put(footer, sizeof footer);

  const bool flushed = std::fflush(file_) == 0;
  const std::string why = std::strerror(errno);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) throw std::runtime_error(path_ + ": cannot write: " + why);
  output_->commit();
  finished_ = true;
}

// ---------------------------------------------------------------------------------------------
// Reader

namespace {

// One record, checked against its checksum.
struct Record {
  std::uint64_t offset = 0;  // of its tag
  char tag[4] = {};
  std::uint32_t seq = 0;
  std::uint32_t length = 0;
  const std::uint8_t* payload = nullptr;
  std::uint64_t end = 0;  // offset of the next record

  bool is(const char (&t)[5]) const { return std::memcmp(tag, t, 4) == 0; }
};

// A record as messages name it: "frame 12", "event 3", "the header", "the trailer", "record "XTRA"".
std::string record_name(const char* tag, std::uint32_t seq) {
  if (std::memcmp(tag, kFrameTag, 4) == 0) return fmt::format("frame {}", seq);
  if (std::memcmp(tag, kEventTag, 4) == 0) return fmt::format("event {}", seq);
  if (std::memcmp(tag, kHeadTag, 4) == 0) return "the header";
  if (std::memcmp(tag, kTrailerTag, 4) == 0) return "the trailer";
  if (std::memcmp(tag, kLoadTag, 4) == 0) return fmt::format("the member forces of frame {}", seq);
  return fmt::format("record \"{}\"", printable(std::string_view(tag, 4)));
}

}  // namespace

ReplayReader::ReplayReader(const std::string& path) : path_(path) {
  // Regular files only, checked before the open: a FIFO's open would wait for a writer forever,
  // a device (/dev/zero) would never end. No size cap: the file is mapped, not read.
  InputFile file;
  if (const auto problem = open_regular_file(path, file, 0, "a replay"))
    throw ReplayError(ReplayProblem::Unreadable, path, problem->words);
  size_ = file.size();
  if (size_ == 0) throw ReplayError(ReplayProblem::Foreign, path, "not an ftasim replay (the file is empty)");
  void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, file.fd(), 0);
  const int map_errno = errno;
  if (map == MAP_FAILED)
    throw ReplayError(ReplayProblem::Unreadable, path,
                      std::string("cannot map the file into memory: ") + std::strerror(map_errno));
  data_ = static_cast<const std::uint8_t*>(map);
  try {
    parse();
  } catch (...) {
    ::munmap(const_cast<std::uint8_t*>(data_), size_);
    data_ = nullptr;
    throw;
  }
}

ReplayReader::~ReplayReader() {
  if (data_) ::munmap(const_cast<std::uint8_t*>(data_), size_);
}

void ReplayReader::parse() {
  const std::uint8_t* d = data_;
  const std::uint64_t size = size_;
  const auto error = [&](ReplayProblem p, const std::string& m) { return ReplayError(p, path_, m); };
  const auto damaged = [&](const std::string& m) { return error(ReplayProblem::Damaged, "damaged: " + m); };

  // Preamble.
  if (std::memcmp(d, kMagic, std::min<std::uint64_t>(size, 8)) != 0)
    throw error(ReplayProblem::Foreign, "not an ftasim replay (bad magic: its first 8 bytes are not FTREPLAY)");
  if (size < kPreambleBytes)
    throw error(
        ReplayProblem::Truncated,
        fmt::format("truncated: the file ends inside its preamble (it is {} bytes long, the preamble 16)", size));
  if (load<std::uint32_t>(d + 12) != crc_of(d, 12))
    throw damaged("checksum mismatch in the preamble at byte 0 (its bytes 12..15 do not match bytes 0..11)");
  const auto major = load<std::uint16_t>(d + 8);
  version_minor_ = load<std::uint16_t>(d + 10);
  if (major > kReplayVersionMajor)
    throw error(
        ReplayProblem::NewerVersion,
        fmt::format("replay format version {} is newer than this ftasim reads ({})", major, kReplayVersionMajor));
  if (major < 1) throw damaged("the preamble gives format version 0, which does not exist (versions start at 1)");

  // A finished file ends with a footer pointing at a trailer: then a record running past the end
  // is damage, not truncation. (The trailer itself is checked when the scan reaches it.)
  bool finished = false;
  std::uint64_t footer_trailer_at = 0;
  if (size >= kPreambleBytes + kRecordHeaderBytes + kFooterBytes && std::memcmp(d + size - 8, kEndMagic, 8) == 0) {
    footer_trailer_at = load<std::uint64_t>(d + size - kFooterBytes);
    finished = footer_trailer_at % 8 == 0 && footer_trailer_at >= kPreambleBytes &&
               footer_trailer_at <= size - kFooterBytes - kRecordHeaderBytes &&
               std::memcmp(d + footer_trailer_at, kTrailerTag, 4) == 0;
  }
  bool in_header = true;
  // Set from a frame's record to its member forces' (when the header has them): the frame is
  // not complete until they have come.
  bool forces_due = false;
  // The file ends before the record at `at` does.
  const auto cut_short = [&](const std::string& name, std::uint64_t at) {
    if (finished)
      return damaged(
          fmt::format("{} at byte {} runs past the end of the file ({} bytes), though the file ends with "
                      "a footer pointing at a trailer (at byte {})",
                      name, at, size, footer_trailer_at));
    if (in_header) return error(ReplayProblem::Truncated, "truncated: the file ends inside its header");
    const std::size_t complete = frame_times_s_.size() - (forces_due ? 1 : 0);
    if (complete == 0) return error(ReplayProblem::Truncated, "truncated: no trailer and no complete frame");
    return error(ReplayProblem::Truncated,
                 fmt::format("truncated: no trailer; the last complete frame is at t = {} s (frame {})",
                             frame_times_s_[complete - 1], complete - 1));
  };

  std::size_t frame_length = 0;   // known once the header is read
  std::size_t forces_length = 0;  // known once the header is read, and only where it has member forces
  const auto read_record = [&](std::uint64_t at) {
    if (size - at < kRecordHeaderBytes) throw cut_short("the record", at);
    Record r;
    r.offset = at;
    std::memcpy(r.tag, d + at, 4);
    r.seq = load<std::uint32_t>(d + at + 4);
    r.length = load<std::uint32_t>(d + at + 8);
    const std::string name = record_name(r.tag, r.seq);
    // A length no writer produces is damage even where it would also run past the end.
    if (r.is(kFrameTag) && frame_length != 0 && r.length != frame_length)
      throw damaged(fmt::format("{} at byte {} has length {}, not the {} bytes of a frame of {} modules", name, at,
                                r.length, frame_length, header_.modules));
    if (r.is(kLoadTag) && forces_length != 0 && r.length != forces_length)
      throw damaged(fmt::format("{} at byte {} are {} bytes long, not the {} bytes of {} forces (float32) for each "
                                "of {} modules",
                                name, at, r.length, forces_length, kMembersPerModule, header_.modules));
    if (r.is(kEventTag) && r.length > kMaxEventBytes)
      throw damaged(
          fmt::format("{} at byte {} has length {}, more than the 16 MiB an event may be", name, at, r.length));
    const std::uint64_t body = padded8(r.length);
    if (body > size - at - kRecordHeaderBytes) throw cut_short(name, at);
    r.payload = d + at + kRecordHeaderBytes;
    r.end = at + kRecordHeaderBytes + body;
    const std::uint32_t crc = crc_of(r.payload, body, crc_of(d + at, 12));
    if (crc != load<std::uint32_t>(d + at + 12))
      throw damaged(fmt::format("checksum mismatch in {} at byte {}", name, at));
    return r;
  };

  std::uint64_t at = kPreambleBytes;
  const Record head = read_record(at);
  if (!head.is(kHeadTag))
    throw damaged(
        fmt::format("the first record (at byte {}) is {}, not the header", at, record_name(head.tag, head.seq)));
  try {
    header_ = header_from_json(parse_json(head.payload, head.length), major);
  } catch (const RuleBroken& e) {
    // "header field ..." for a field, "the header (...) is ..." for the whole text.
    const std::string words = e.what();
    throw damaged(words.rfind("field ", 0) == 0 ? "header " + words
                                                : fmt::format("the header (record at byte {}) {}", at, words));
  }
  const auto m = static_cast<std::size_t>(header_.modules);
  frame_length = frame_payload_bytes(m);
  if (header_.member_forces) forces_length = member_forces_bytes(m);
  in_header = false;
  at = head.end;
  const std::size_t per_frame_bytes =
      kRecordHeaderBytes + padded8(frame_length) + (forces_length ? kRecordHeaderBytes + forces_length : 0);
  frame_payload_offsets_.reserve(
      static_cast<std::size_t>(std::min(static_cast<double>((size - at) / per_frame_bytes + 1), 1e7)));
  frame_times_s_.reserve(frame_payload_offsets_.capacity());

  Record previous = head;  // the record before the one read, for a message
  const auto times_so_far = [&]() {
    return RecordTimes{frame_times_s_.size(), frame_times_s_.empty() ? 0.0 : frame_times_s_.back(), events_.size(),
                       events_.empty() ? 0.0 : events_.back().t_s};
  };
  for (;;) {
    if (at == size) {
      if (finished)
        throw damaged(
            fmt::format("the records end at the end of the file (byte {}) without the trailer that the "
                        "footer points at (byte {})",
                        size, footer_trailer_at));
      throw cut_short("the record", at);
    }
    const Record r = read_record(at);
    // A frame of a replay with member forces is followed by them and nothing else: its LOAD
    // record, whose seq is the frame's number.
    if (forces_due) {
      const std::size_t frame = frame_times_s_.size() - 1;
      const std::uint64_t frame_at = frame_payload_offsets_.back() - kRecordHeaderBytes;
      if (!r.is(kLoadTag))
        throw damaged(fmt::format("frame {} at byte {} is not followed by its member forces (the header says "
                                  "member_forces: true): the record after it, at byte {}, is {}",
                                  frame, frame_at, at, record_name(r.tag, r.seq)));
      if (r.seq != frame)
        throw damaged(fmt::format("the member forces at byte {} are numbered {} (seq), but follow frame {}", at, r.seq,
                                  frame));
      forces_due = false;
      previous = r;
      at = r.end;
      continue;
    }
    if (r.is(kLoadTag)) {
      if (!header_.member_forces)
        throw damaged(fmt::format("member forces (a LOAD record, numbered {}) at byte {}, but the header does not say "
                                  "member_forces: true",
                                  r.seq, at));
      throw damaged(fmt::format("member forces (a LOAD record, numbered {}) at byte {} that follow no frame: each "
                                "comes right after its own, and the record before it is {}",
                                r.seq, at, record_name(previous.tag, previous.seq)));
    }
    if (r.is(kFrameTag)) {
      if (r.seq != frame_times_s_.size())
        throw damaged(fmt::format("frame {} at byte {} is out of sequence (expected frame {})", r.seq, at,
                                  frame_times_s_.size()));
      const double t = load<double>(r.payload);
      if (const std::string problem = time_problem(times_so_far(), t, true); !problem.empty())
        throw damaged(fmt::format("frame {} at byte {} {}", r.seq, at, problem));
      frame_payload_offsets_.push_back(at + kRecordHeaderBytes);
      frame_times_s_.push_back(t);
      forces_due = header_.member_forces;
    } else if (r.is(kEventTag)) {
      if (r.seq != events_.size())
        throw damaged(
            fmt::format("event {} at byte {} is out of sequence (expected event {})", r.seq, at, events_.size()));
      ReplayEvent e;
      try {
        e.data = parse_json(r.payload, r.length);
        e.t_s = event_time(e.data);
      } catch (const RuleBroken& ex) {
        const std::string words = ex.what();
        throw damaged(fmt::format("event {} (record at byte {}){}{}", r.seq, at,
                                  words.rfind("field ", 0) == 0 ? ": " : " ", words));
      }
      if (const std::string problem = time_problem(times_so_far(), e.t_s, false); !problem.empty())
        throw damaged(fmt::format("event {} (record at byte {}) {}", r.seq, at, problem));
      e.type = e.data["type"].get<std::string>();
      events_.push_back(std::move(e));
      event_record_offsets_.push_back(at);
    } else if (r.is(kTrailerTag)) {
      parse_trailer(r.payload, r.length, at);
      at = r.end;
      break;
    } else if (r.is(kHeadTag)) {
      throw damaged(
          fmt::format("a second header at byte {} (the header is the first record, at byte {})", at, kPreambleBytes));
    }
    // Any other tag is a record a later minor version added: its checksum held, so skip it.
    previous = r;
    at = r.end;
  }

  // The footer: the trailer's offset, then the end magic, and nothing after.
  if (size - at < kFooterBytes)
    throw error(ReplayProblem::Truncated,
                fmt::format("truncated: the file ends inside the footer at byte {} (the trailer's offset and the end "
                            "marker, 16 bytes; {} are there)",
                            at, size - at));
  if (size - at > kFooterBytes)
    throw damaged(
        fmt::format("{} stray bytes after the footer (the trailer's footer is at byte {}, so the file should "
                    "end at byte {})",
                    size - at - kFooterBytes, at, at + kFooterBytes));
  if (std::memcmp(d + at + 8, kEndMagic, 8) != 0)
    throw damaged(fmt::format("the end marker at byte {} is not FTREPEND", at + 8));
  const auto points_at = load<std::uint64_t>(d + at);
  if (points_at != trailer_offset_) {
    // Name what the offset points at, so that the message says what is wrong, not only that something is.
    std::string what;
    const auto frame_it =
        std::find(frame_payload_offsets_.begin(), frame_payload_offsets_.end(), points_at + kRecordHeaderBytes);
    const auto event_it = std::find(event_record_offsets_.begin(), event_record_offsets_.end(), points_at);
    // A frame's member forces come right after it: at its payload's end.
    const auto forces_it =
        std::find_if(frame_payload_offsets_.begin(), frame_payload_offsets_.end(), [&](std::uint64_t p) {
          return header_.member_forces && p + padded8(frame_length) == points_at;
        });
    if (points_at >= size)
      what = fmt::format("past the end of the file ({} bytes)", size);
    else if (points_at < kPreambleBytes)
      what = "inside the preamble";
    else if (points_at == kPreambleBytes)
      what = "the header";
    else if (frame_it != frame_payload_offsets_.end())
      what = fmt::format("frame {}", frame_it - frame_payload_offsets_.begin());
    else if (event_it != event_record_offsets_.end())
      what = fmt::format("event {}", event_it - event_record_offsets_.begin());
    else if (forces_it != frame_payload_offsets_.end())
      what = fmt::format("the member forces of frame {}", forces_it - frame_payload_offsets_.begin());
    else
      what = "not the start of a frame, an event or the header";
    throw damaged(
        fmt::format("the footer at byte {} says the trailer is at byte {}, which is {}, not a trailer record "
                    "(the trailer is at byte {})",
                    at, points_at, what, trailer_offset_));
  }
}

void ReplayReader::parse_trailer(const std::uint8_t* p, std::uint32_t length, std::uint64_t at) {
  const auto damaged = [&](const std::string& m) {
    return ReplayError(ReplayProblem::Damaged, path_,
                       fmt::format("damaged: the trailer (record at byte {}) {}", at, m));
  };
  if (length < 20)
    throw damaged(fmt::format("is {} bytes long, too short for its counts and status length (20 bytes)", length));
  const auto frames = load<std::uint64_t>(p), events = load<std::uint64_t>(p + 8);
  if (frames != frame_times_s_.size() || events != events_.size())
    throw damaged(fmt::format("counts {} frames and {} events, but the file holds {} and {}", frames, events,
                              frame_times_s_.size(), events_.size()));
  const std::uint64_t index_end = 16 + 8 * (frames + events);
  if (index_end + 4 > length)
    throw damaged(fmt::format("is {} bytes long, too short for an index of {} frames and {} events ({} bytes)", length,
                              frames, events, index_end + 4));
  for (std::uint64_t i = 0; i < frames; ++i) {
    const auto indexed = load<std::uint64_t>(p + 16 + 8 * i);
    if (indexed != frame_payload_offsets_[i] - kRecordHeaderBytes)
      throw damaged(fmt::format("has frame {} at byte {} in its index, but it is at byte {}", i, indexed,
                                frame_payload_offsets_[i] - kRecordHeaderBytes));
  }
  for (std::uint64_t i = 0; i < events; ++i) {
    const auto indexed = load<std::uint64_t>(p + 16 + 8 * (frames + i));
    if (indexed != event_record_offsets_[i])
      throw damaged(fmt::format("has event {} at byte {} in its index, but it is at byte {}", i, indexed,
                                event_record_offsets_[i]));
  }
  const auto status_length = load<std::uint32_t>(p + index_end);
  if (index_end + 4 + status_length != length)
    throw damaged(fmt::format("gives its status a length of {} bytes, but {} bytes follow the length", status_length,
                              length - index_end - 4));
  status_.assign(reinterpret_cast<const char*>(p + index_end + 4), status_length);
  if (const std::string problem = utf8_problem(status_); !problem.empty())
    throw damaged("has a final status that is not UTF-8 text: " + problem);
  trailer_offset_ = at;
}

ReplayFrameView ReplayReader::frame(std::size_t i) const {
  if (i >= frame_payload_offsets_.size())
    throw std::out_of_range(fmt::format("{}: frame {} of {}", path_, i, frame_payload_offsets_.size()));
  const auto m = static_cast<std::size_t>(header_.modules);
  const std::uint8_t* p = data_ + frame_payload_offsets_[i];
  // Payloads start 8-aligned in the file and the map is page-aligned, so these views are aligned.
  ReplayFrameView v;
  v.t_s = frame_times_s_[i];
  v.module_pose = {reinterpret_cast<const float*>(p + pose_offset(m)), 7 * m};
  v.rotor_speed_rad_s = {reinterpret_cast<const float*>(p + speed_offset(m)), 4 * m};
  v.module_body = {reinterpret_cast<const std::uint16_t*>(p + body_offset(m)), m};
  v.rotor_flags = {p + flags_offset(m), 4 * m};
  return v;
}

std::size_t ReplayReader::frame_at_time(double t_s) const {
  if (frame_times_s_.empty()) throw std::out_of_range(path_ + ": frame_at_time in a replay without frames");
  const auto after = std::upper_bound(frame_times_s_.begin(), frame_times_s_.end(), t_s);
  return after == frame_times_s_.begin() ? 0 : static_cast<std::size_t>(after - frame_times_s_.begin() - 1);
}

std::span<const float> ReplayReader::member_forces(std::size_t i) const {
  if (i >= frame_payload_offsets_.size())
    throw std::out_of_range(
        fmt::format("{}: member forces of frame {} of {}", path_, i, frame_payload_offsets_.size()));
  if (!header_.member_forces) return {};
  const auto m = static_cast<std::size_t>(header_.modules);
  // The LOAD record right after the frame's (checked when the file was opened); its payload is
  // 8-aligned like every payload.
  const std::uint8_t* p = data_ + frame_payload_offsets_[i] + padded8(frame_payload_bytes(m)) + kRecordHeaderBytes;
  return {reinterpret_cast<const float*>(p), kMembersPerModule * m};
}

std::optional<double> ReplayReader::largest_member_force_N() const {
  std::optional<double> largest;
  if (!header_.member_forces) return largest;
  for (std::size_t i = 0; i < frame_count(); ++i) {
    for (const float f : member_forces(i)) {
      if (std::isfinite(f)) largest = std::max(largest.value_or(0.0), static_cast<double>(std::abs(f)));
    }
  }
  return largest;
}

double ReplayReader::duration_s() const { return frame_times_s_.empty() ? 0.0 : frame_times_s_.back(); }

}  // namespace ftasim::engine
