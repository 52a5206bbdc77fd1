// Test helper: a replay taken apart into its records and put back with valid checksums, index and footer.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <zlib.h>

namespace ftasim::testing {

// A replay as its preamble version, its records in file order (the header first, the trailer
// left out) and its final status. bytes() writes every checksum, the trailer's index and the
// footer afresh, so a test can change what a record holds (a header field, an event's time, the
// status) and get a file that is sound byte by byte but breaks a rule of the content.
struct ReplayParts {
  struct Record {
    std::string tag;  // 4 characters
    std::uint32_t seq = 0;
    std::string payload;
  };

  std::uint16_t major = 1, minor = 0;
  std::vector<Record> records;
  std::string status;

  template <class T>
  static T load(const std::string& b, std::size_t at) {
    T v;
    std::memcpy(&v, b.data() + at, sizeof v);
    return v;
  }

  // A valid replay (as the writer wrote it) taken apart.
  static ReplayParts of(const std::string& b) {
    ReplayParts parts;
    parts.major = load<std::uint16_t>(b, 8);
    parts.minor = load<std::uint16_t>(b, 10);
    std::size_t at = 16;
    for (;;) {
      Record r{b.substr(at, 4), load<std::uint32_t>(b, at + 4), ""};
      const auto length = load<std::uint32_t>(b, at + 8);
      r.payload = b.substr(at + 16, length);
      at += 16 + ((length + 7) & ~std::size_t{7});
      if (r.tag == "TRLR") {
        const auto frames = load<std::uint64_t>(r.payload, 0), events = load<std::uint64_t>(r.payload, 8);
        const std::size_t index_end = 16 + 8 * (frames + events);
        parts.status = r.payload.substr(index_end + 4, load<std::uint32_t>(r.payload, index_end));
        return parts;
      }
      parts.records.push_back(std::move(r));
    }
  }

  // The header's JSON, and a new one in its place (compact with sorted keys, as the writer writes it).
  nlohmann::json header() const { return nlohmann::json::parse(records.at(0).payload); }
  void set_header(const nlohmann::json& j) { records.at(0).payload = j.dump(); }

  // The index in `records` of event k and of frame k.
  std::size_t event_record(std::size_t k) const { return nth("EVNT", k); }
  std::size_t frame_record(std::size_t k) const { return nth("FRAM", k); }
  nlohmann::json event(std::size_t k) const { return nlohmann::json::parse(records.at(event_record(k)).payload); }
  void set_event(std::size_t k, const nlohmann::json& e) { records.at(event_record(k)).payload = e.dump(); }
  void set_frame_time(std::size_t k, double t_s) { std::memcpy(records.at(frame_record(k)).payload.data(), &t_s, 8); }

  // Byte offsets of the records as bytes() lays them out, and of the trailer after them.
  std::vector<std::uint64_t> offsets() const {
    std::vector<std::uint64_t> at;
    std::uint64_t o = 16;
    for (const Record& r : records) {
      at.push_back(o);
      o += 16 + ((r.payload.size() + 7) & ~std::size_t{7});
    }
    at.push_back(o);
    return at;
  }
  std::uint64_t trailer_at() const { return offsets().back(); }

  // The trailer's payload: counts, the index of every FRAM and EVNT record, the status.
  std::string trailer() const {
    const std::vector<std::uint64_t> at = offsets();
    std::vector<std::uint64_t> frames, events;
    for (std::size_t i = 0; i < records.size(); ++i) {
      if (records[i].tag == "FRAM") frames.push_back(at[i]);
      if (records[i].tag == "EVNT") events.push_back(at[i]);
    }
    std::string t;
    append<std::uint64_t>(t, frames.size());
    append<std::uint64_t>(t, events.size());
    for (const auto o : frames) append(t, o);
    for (const auto o : events) append(t, o);
    append<std::uint32_t>(t, static_cast<std::uint32_t>(status.size()));
    return t + status;
  }

  // The whole file, with `trailer_payload` (default: trailer()) as the trailer's payload.
  std::string bytes() const { return bytes(trailer()); }
  std::string bytes(const std::string& trailer_payload) const {
    std::string b = "FTREPLAY";
    append(b, major);
    append(b, minor);
    append(b, crc(b));
    for (const Record& r : records) b += record(r);
    const std::uint64_t at = b.size();
    b += record({"TRLR", 0, trailer_payload});
    append(b, at);
    return b + "FTREPEND";
  }

 private:
  template <class T>
  static void append(std::string& b, T v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  static std::uint32_t crc(const std::string& s, std::uint32_t start = 0) {
    return static_cast<std::uint32_t>(
        crc32(start, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size())));
  }
  static std::string record(const Record& r) {
    if (r.tag.size() != 4) throw std::invalid_argument("a record tag is 4 characters: " + r.tag);
    std::string head = r.tag;
    append(head, r.seq);
    append(head, static_cast<std::uint32_t>(r.payload.size()));
    const std::string body = r.payload + std::string((8 - r.payload.size() % 8) % 8, '\0');
    append(head, crc(body, crc(head)));
    return head + body;
  }
  std::size_t nth(const char* tag, std::size_t k) const {
    for (std::size_t i = 0; i < records.size(); ++i)
      if (records[i].tag == tag && k-- == 0) return i;
    throw std::out_of_range(std::string("no such ") + tag + " record");
  }
};

}  // namespace ftasim::testing
