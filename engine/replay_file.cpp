// The replay file (.ftr): its writer, streaming to a temporary, and its reader, validating everything up front.
#include "engine/replay_file.h"
#include "engine/temporary_file.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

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
constexpr int kMaxModules = std::numeric_limits<std::uint16_t>::max();  // body ids are u16

constexpr char kHeadTag[5] = "HEAD";
constexpr char kFrameTag[5] = "FRAM";
constexpr char kEventTag[5] = "EVNT";
constexpr char kTrailerTag[5] = "TRLR";

constexpr std::size_t padded8(std::size_t n) { return (n + 7) & ~std::size_t{7}; }

// Frame payload: f64 t, f32 pose[M][7], f32 speed[R], u16 body[M], u8 flags[R]; R = 4 M.
constexpr std::size_t frame_payload_bytes(std::size_t modules) {
  return 8 + 28 * modules + 16 * modules + 2 * modules + 4 * modules;
}
constexpr std::size_t pose_offset(std::size_t) { return 8; }
constexpr std::size_t speed_offset(std::size_t m) { return 8 + 28 * m; }
constexpr std::size_t body_offset(std::size_t m) { return 8 + 44 * m; }
constexpr std::size_t flags_offset(std::size_t m) { return 8 + 46 * m; }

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

bool finite(double x) { return std::isfinite(x); }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("replay header: " + what);
}

void check_header(const ReplayHeader& h) {
  require(h.modules >= 1 && h.modules <= kMaxModules,
          fmt::format("modules must be 1..{}, not {}", kMaxModules, h.modules));
  require(h.level >= 0, "level must not be negative");
  require(finite(h.record_rate_hz) && h.record_rate_hz > 0, "record_rate_hz must be positive");
  require(finite(h.duration_s) && h.duration_s >= 0, "duration_s must not be negative");
  require(finite(h.module_edge_m) && finite(h.submodule_edge_m) && finite(h.rotor_radius_m) &&
              finite(h.rotor_speed_max_rad_s),
          "the geometry must be finite");
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 3; ++a)
      require(finite(h.rotor_hub_m[k][a]) && finite(h.rotor_axis[k][a]), "rotor hubs and axes must be finite");
  for (const auto& p : h.payloads) {
    require(p.module >= 0 && p.module < h.modules, "payload '" + p.name + "' is on a module that is not in the replay");
    require(p.vertex >= 1 && p.vertex <= 4, "payload '" + p.name + "' vertex must be 1..4");
    require(finite(p.mass_kg), "payload '" + p.name + "' mass must be finite");
  }
  require(h.extra.is_object(), "extra must be a JSON object");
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
  j["extra"] = h.extra;
  return j;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer

ReplayWriter::ReplayWriter(const std::string& path, const ReplayHeader& header)
    : path_(path), modules_(header.modules) {
  check_header(header);
  std::string text;
  try {
    text = header_json(header).dump();
  } catch (const json::exception& e) {  // a string that is not UTF-8
    throw std::invalid_argument("replay header: " + std::string(e.what()));
  }
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  if (ec) throw std::runtime_error(path + ": cannot create folder: " + ec.message());
  if (fs::is_directory(target, ec)) throw std::runtime_error(path + ": cannot write: a folder of that name exists");
  tmp_path_ = temporary_path_for(path);
  file_ = create_owned_temporary(tmp_path_, path);

  frame_buffer_.assign(padded8(frame_payload_bytes(static_cast<std::size_t>(modules_))), 0);
  const double expected_frames = header.duration_s * header.record_rate_hz + 2;
  frame_offsets_.reserve(static_cast<std::size_t>(std::min(expected_frames, 1e7)));

  std::uint8_t preamble[kPreambleBytes] = {};
  std::memcpy(preamble, kMagic, 8);
  store<std::uint16_t>(preamble + 8, kReplayVersionMajor);
  store<std::uint16_t>(preamble + 10, kReplayVersionMinor);
  store<std::uint32_t>(preamble + 12, crc_of(preamble, 12));
  try {
    put(preamble, sizeof preamble);
    write_record(kHeadTag, 0, bytes_of(text.data()), text.size());
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    fs::remove(tmp_path_, ec);
    throw;
  }
}

ReplayWriter::~ReplayWriter() {
  if (file_) std::fclose(file_);
  if (!finished_ && !tmp_path_.empty()) {
    std::error_code ignored;
    fs::remove(tmp_path_, ignored);
  }
}

void ReplayWriter::check_open(const char* what) const {
  if (finished_) throw std::logic_error(path_ + ": " + what + " after finish()");
  if (!file_) throw std::logic_error(path_ + ": " + what + " after a write failed");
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
  const auto m = static_cast<std::size_t>(modules_);
  if (module_pose.size() != 7 * m || module_body.size() != m || rotor_speed_rad_s.size() != 4 * m ||
      rotor_flags.size() != 4 * m)
    throw std::invalid_argument(fmt::format(
        "{}: write_frame wants {} pose values, {} body ids, {} rotor speeds and {} flags; got {}, {}, {}, {}", path_,
        7 * m, m, 4 * m, 4 * m, module_pose.size(), module_body.size(), rotor_speed_rad_s.size(), rotor_flags.size()));
  if (!finite(t_s) || (!frame_offsets_.empty() && !(t_s > last_frame_t_s_)) || (any_record_ && t_s < last_t_s_))
    throw std::invalid_argument(fmt::format("{}: frame time {} s is not after the last frame and event", path_, t_s));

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
  last_frame_t_s_ = last_t_s_ = t_s;
  any_record_ = true;
}

void ReplayWriter::write_event(double t_s, const nlohmann::json& event) {
  check_open("write_event");
  if (!event.is_object() || !event.contains("type") || !event["type"].is_string())
    throw std::invalid_argument(path_ + ": an event must be a JSON object with a string \"type\"");
  if (!finite(t_s) || (any_record_ && t_s < last_t_s_))
    throw std::invalid_argument(fmt::format("{}: event time {} s is before the last frame or event", path_, t_s));
  json e = event;
  e["t"] = t_s;
  std::string text;
  try {
    text = e.dump();
  } catch (const json::exception& ex) {
    throw std::invalid_argument(path_ + ": event: " + ex.what());
  }
  if (text.size() > kMaxEventBytes) throw std::invalid_argument(path_ + ": an event longer than 16 MiB");
  const std::uint64_t at = offset_;
  write_record(kEventTag, static_cast<std::uint32_t>(event_offsets_.size()), bytes_of(text.data()), text.size());
  event_offsets_.push_back(at);
  last_t_s_ = t_s;
  any_record_ = true;
}

void ReplayWriter::finish(const std::string& status) {
  check_open("finish");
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
  std::error_code ec;
  fs::rename(tmp_path_, path_, ec);
  if (ec) throw std::runtime_error(path_ + ": cannot rename into place: " + ec.message());
  finished_ = true;
}

// ---------------------------------------------------------------------------------------------
// Reader

namespace {

// Reads the header's JSON back, naming the key that is missing or of the wrong type.
class HeaderFields {
 public:
  HeaderFields(const json& j, const std::string& file) : j_(j), file_(file) {}

  template <class T>
  T get(const char* key) const {
    if (!j_.contains(key)) fail(fmt::format("bad header: no \"{}\"", key));
    try {
      return j_.at(key).get<T>();
    } catch (const json::exception&) {
      fail(fmt::format("bad header: \"{}\" is not {}", key, kind<T>()));
    }
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw ReplayError(ReplayProblem::Damaged, file_, message);
  }

 private:
  template <class T>
  static const char* kind() {
    if constexpr (std::is_same_v<T, std::string>) return "a string";
    if constexpr (std::is_arithmetic_v<T>) return "a number";
    return "of the expected shape";
  }

  const json& j_;
  const std::string& file_;
};

ReplayHeader parse_header(const std::uint8_t* p, std::size_t n, const std::string& file, std::uint16_t major) {
  json j;
  try {
    j = json::parse(p, p + n);
  } catch (const json::exception&) {
    throw ReplayError(ReplayProblem::Damaged, file, "bad header: not valid JSON");
  }
  if (!j.is_object()) throw ReplayError(ReplayProblem::Damaged, file, "bad header: not a JSON object");
  const HeaderFields f(j, file);
  if (f.get<std::string>("format") != "ftasim-replay") f.fail("bad header: \"format\" is not \"ftasim-replay\"");
  const auto version = f.get<std::vector<int>>("version");
  if (version.empty() || version[0] != major) f.fail("bad header: \"version\" disagrees with the preamble");
  ReplayHeader h;
  h.scenario = f.get<std::string>("scenario");
  h.seed = f.get<std::uint64_t>("seed");
  h.level = f.get<int>("level");
  h.modules = f.get<int>("modules");
  if (h.modules < 1 || h.modules > kMaxModules) f.fail(fmt::format("bad header: \"modules\" is {}", h.modules));
  if (f.get<int>("rotors") != h.rotors()) f.fail("bad header: \"rotors\" is not 4 x \"modules\"");
  h.record_rate_hz = f.get<double>("record_rate_hz");
  h.duration_s = f.get<double>("duration_s");
  h.module_edge_m = f.get<double>("module_edge_m");
  h.submodule_edge_m = f.get<double>("submodule_edge_m");
  h.rotor_radius_m = f.get<double>("rotor_radius_m");
  h.rotor_hub_m = f.get<std::array<std::array<double, 3>, 4>>("rotor_hub_m");
  h.rotor_axis = f.get<std::array<std::array<double, 3>, 4>>("rotor_axis");
  h.rotor_spin = f.get<std::array<int, 4>>("rotor_spin");
  h.rotor_speed_max_rad_s = f.get<double>("rotor_speed_max_rad_s");
  const json payloads = f.get<json>("payloads");
  if (!payloads.is_array()) f.fail("bad header: \"payloads\" is not an array");
  for (const json& pj : payloads) {
    const HeaderFields pf(pj, file);
    if (!pj.is_object()) f.fail("bad header: a payload is not an object");
    h.payloads.push_back(
        {pf.get<std::string>("name"), pf.get<double>("mass_kg"), pf.get<int>("module"), pf.get<int>("vertex")});
  }
  if (j.contains("extra")) {
    h.extra = j["extra"];
    if (!h.extra.is_object()) f.fail("bad header: \"extra\" is not an object");
  }
  return h;
}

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

}  // namespace

ReplayReader::ReplayReader(const std::string& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw ReplayError(ReplayProblem::Unreadable, path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool folder = S_ISDIR(st.st_mode);
    ::close(fd);
    throw ReplayError(ReplayProblem::Unreadable, path,
                      folder ? "cannot read: it is a folder" : "cannot read: not a regular file");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  if (size_ == 0) {
    ::close(fd);
    throw ReplayError(ReplayProblem::Foreign, path, "not an ftasim replay (empty file)");
  }
  void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
  const int map_errno = errno;
  ::close(fd);
  if (map == MAP_FAILED)
    throw ReplayError(ReplayProblem::Unreadable, path, std::string("cannot map: ") + std::strerror(map_errno));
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

  // Preamble.
  if (std::memcmp(d, kMagic, std::min<std::uint64_t>(size, 8)) != 0)
    throw error(ReplayProblem::Foreign, "not an ftasim replay (bad magic)");
  if (size < kPreambleBytes) throw error(ReplayProblem::Truncated, "truncated: the file ends inside its preamble");
  if (load<std::uint32_t>(d + 12) != crc_of(d, 12))
    throw error(ReplayProblem::Damaged, "damaged: checksum mismatch in the preamble at byte 0");
  const auto major = load<std::uint16_t>(d + 8);
  version_minor_ = load<std::uint16_t>(d + 10);
  if (major > kReplayVersionMajor)
    throw error(
        ReplayProblem::NewerVersion,
        fmt::format("replay format version {} is newer than this ftasim reads ({})", major, kReplayVersionMajor));
  if (major < 1) throw error(ReplayProblem::Damaged, "damaged: replay format version 0 does not exist");

  // A finished file ends with a footer pointing at a trailer: then a record running past the end
  // is damage, not truncation. (The trailer itself is checked when the scan reaches it.)
  bool finished = false;
  if (size >= kPreambleBytes + kRecordHeaderBytes + kFooterBytes && std::memcmp(d + size - 8, kEndMagic, 8) == 0) {
    const auto at = load<std::uint64_t>(d + size - kFooterBytes);
    finished = at % 8 == 0 && at >= kPreambleBytes && at <= size - kFooterBytes - kRecordHeaderBytes &&
               std::memcmp(d + at, kTrailerTag, 4) == 0;
  }
  bool in_header = true;
  const auto truncated = [&]() {
    if (finished) return error(ReplayProblem::Damaged, "damaged: a record runs past the end of the file");
    if (in_header) return error(ReplayProblem::Truncated, "truncated: the file ends inside its header");
    if (frame_times_s_.empty()) return error(ReplayProblem::Truncated, "truncated: no trailer and no complete frame");
    return error(ReplayProblem::Truncated,
                 fmt::format("truncated: no trailer; the last complete frame is at t = {} s (frame {})",
                             frame_times_s_.back(), frame_times_s_.size() - 1));
  };
  const auto damaged = [&](const std::string& m) { return error(ReplayProblem::Damaged, "damaged: " + m); };

  std::size_t frame_length = 0;  // known once the header is read
  const auto read_record = [&](std::uint64_t at) {
    if (size - at < kRecordHeaderBytes) throw truncated();
    Record r;
    r.offset = at;
    std::memcpy(r.tag, d + at, 4);
    r.seq = load<std::uint32_t>(d + at + 4);
    r.length = load<std::uint32_t>(d + at + 8);
    const char* what = r.is(kFrameTag)     ? "frame"
                       : r.is(kEventTag)   ? "event"
                       : r.is(kHeadTag)    ? "header"
                       : r.is(kTrailerTag) ? "trailer"
                                           : "record";
    const std::string name = r.is(kFrameTag) || r.is(kEventTag) ? fmt::format("{} {}", what, r.seq) : std::string(what);
    // A length no writer produces is damage even where it would also run past the end.
    if (r.is(kFrameTag) && frame_length != 0 && r.length != frame_length)
      throw damaged(fmt::format("{} at byte {} has length {}, not {}", name, at, r.length, frame_length));
    if (r.is(kEventTag) && r.length > kMaxEventBytes)
      throw damaged(fmt::format("{} at byte {} has length {}", name, at, r.length));
    const std::uint64_t body = padded8(r.length);
    if (body > size - at - kRecordHeaderBytes) throw truncated();
    r.payload = d + at + kRecordHeaderBytes;
    r.end = at + kRecordHeaderBytes + body;
    const std::uint32_t crc = crc_of(r.payload, body, crc_of(d + at, 12));
    if (crc != load<std::uint32_t>(d + at + 12))
      throw damaged(fmt::format("checksum mismatch in {} at byte {}", name, at));
    return r;
  };

  std::uint64_t at = kPreambleBytes;
  const Record head = read_record(at);
  if (!head.is(kHeadTag)) throw damaged("the first record is not the header");
  header_ = parse_header(head.payload, head.length, path_, major);
  const auto m = static_cast<std::size_t>(header_.modules);
  frame_length = frame_payload_bytes(m);
  in_header = false;
  at = head.end;
  frame_payload_offsets_.reserve(static_cast<std::size_t>(
      std::min(static_cast<double>((size - at) / (kRecordHeaderBytes + padded8(frame_length)) + 1), 1e7)));
  frame_times_s_.reserve(frame_payload_offsets_.capacity());

  for (;;) {
    if (at == size) throw truncated();
    const Record r = read_record(at);
    if (r.is(kFrameTag)) {
      if (r.seq != frame_times_s_.size())
        throw damaged(fmt::format("frame {} at byte {} is out of sequence (expected frame {})", r.seq, at,
                                  frame_times_s_.size()));
      const double t = load<double>(r.payload);
      if (!finite(t) || (!frame_times_s_.empty() && !(t > frame_times_s_.back())))
        throw damaged(fmt::format("frame {} at byte {} has time {} s, not after the frame before", r.seq, at, t));
      frame_payload_offsets_.push_back(at + kRecordHeaderBytes);
      frame_times_s_.push_back(t);
    } else if (r.is(kEventTag)) {
      if (r.seq != events_.size())
        throw damaged(
            fmt::format("event {} at byte {} is out of sequence (expected event {})", r.seq, at, events_.size()));
      ReplayEvent e;
      try {
        e.data = json::parse(r.payload, r.payload + r.length);
      } catch (const json::exception&) {
        throw damaged(fmt::format("event {} at byte {} is not valid JSON", r.seq, at));
      }
      if (!e.data.is_object() || !e.data.contains("type") || !e.data["type"].is_string() || !e.data.contains("t") ||
          !e.data["t"].is_number())
        throw damaged(
            fmt::format("event {} at byte {} is not an object with a string \"type\" and a number \"t\"", r.seq, at));
      e.type = e.data["type"].get<std::string>();
      e.t_s = e.data["t"].get<double>();
      events_.push_back(std::move(e));
      event_record_offsets_.push_back(at);
    } else if (r.is(kTrailerTag)) {
      parse_trailer(r.payload, r.length, at);
      at = r.end;
      break;
    } else if (r.is(kHeadTag)) {
      throw damaged(fmt::format("a second header at byte {}", at));
    }
    // Any other tag is a record a later minor version added: its checksum held, so skip it.
    at = r.end;
  }

  // The footer: the trailer's offset, then the end magic, and nothing after.
  if (size - at < kFooterBytes)
    throw error(ReplayProblem::Truncated, "truncated: the end marker after the trailer is missing");
  if (size - at > kFooterBytes)
    throw damaged(fmt::format("{} stray bytes after the trailer", size - at - kFooterBytes));
  if (std::memcmp(d + at + 8, kEndMagic, 8) != 0 || load<std::uint64_t>(d + at) != trailer_offset_)
    throw damaged(fmt::format("bad end marker at byte {}", at));
}

void ReplayReader::parse_trailer(const std::uint8_t* p, std::uint32_t length, std::uint64_t at) {
  const auto damaged = [&](const std::string& m) {
    return ReplayError(ReplayProblem::Damaged, path_, fmt::format("damaged: trailer at byte {}: {}", at, m));
  };
  if (length < 20) throw damaged("too short");
  const auto frames = load<std::uint64_t>(p), events = load<std::uint64_t>(p + 8);
  if (frames != frame_times_s_.size() || events != events_.size())
    throw damaged(fmt::format("it counts {} frames and {} events, the file holds {} and {}", frames, events,
                              frame_times_s_.size(), events_.size()));
  const std::uint64_t index_end = 16 + 8 * (frames + events);
  if (index_end + 4 > length) throw damaged("too short for its index");
  for (std::uint64_t i = 0; i < frames; ++i)
    if (load<std::uint64_t>(p + 16 + 8 * i) != frame_payload_offsets_[i] - kRecordHeaderBytes)
      throw damaged(fmt::format("its index disagrees with frame {}", i));
  for (std::uint64_t i = 0; i < events; ++i)
    if (load<std::uint64_t>(p + 16 + 8 * (frames + i)) != event_record_offsets_[i])
      throw damaged(fmt::format("its index disagrees with event {}", i));
  const auto status_length = load<std::uint32_t>(p + index_end);
  if (index_end + 4 + status_length != length) throw damaged("its status string has the wrong length");
  status_.assign(reinterpret_cast<const char*>(p + index_end + 4), status_length);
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

double ReplayReader::duration_s() const { return frame_times_s_.empty() ? 0.0 : frame_times_s_.back(); }

}  // namespace ftasim::engine
