// Serialising typed events: each type's JSON object, and the event helpers of events.h.
#include "engine/event_json.h"

#include <fmt/core.h>

namespace ftasim::engine {

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

std::string vec_json(const Eigen::Vector3d& v) { return fmt::format("[{},{},{}]", v.x(), v.y(), v.z()); }
std::string pair_json(const std::array<BodyId, 2>& b) { return fmt::format("[{},{}]", b[0].value, b[1].value); }
std::string ints_json(const std::vector<int>& v) {
  std::string out = "[";
  for (const int x : v) out += fmt::format("{}{}", out.size() > 1 ? "," : "", x);
  return out + "]";
}

}  // namespace

double event_time_s(const Event& e) {
  return std::visit([](const auto& x) { return x.t_s; }, e);
}

std::string_view event_type(const Event& e) {
  return std::visit(Overloaded{
                        [](const event::Start&) { return std::string_view("start"); },
                        [](const event::Waypoint&) { return std::string_view("waypoint"); },
                        [](const event::Capture&) { return std::string_view("capture"); },
                        [](const event::Release&) { return std::string_view("release"); },
                        [](const event::BackedOff&) { return std::string_view("backed_off"); },
                        [](const event::Latch&) { return std::string_view("latch"); },
                        [](const event::Merge&) { return std::string_view("merge"); },
                        [](const event::Landed&) { return std::string_view("landed"); },
                        [](const event::Crashed&) { return std::string_view("crashed"); },
                        [](const event::Collision&) { return std::string_view("collision"); },
                        [](const event::TookOff&) { return std::string_view("took_off"); },
                        [](const event::Fault&) { return std::string_view("fault"); },
                        [](const event::FaultDetected&) { return std::string_view("fault_detected"); },
                        [](const event::End&) { return std::string_view("end"); },
                    },
                    e);
}

std::string event_json(const Event& e) {
  return std::visit(
      Overloaded{
          [](const event::Start& s) {
            return fmt::format(R"({{"type":"start","t":{},"bodies":{},"modules":{},"rotors":{}}})", s.t_s, s.bodies,
                               s.modules, s.rotors);
          },
          [](const event::Waypoint& w) {
            return fmt::format(R"({{"type":"waypoint","t":{},"body":{},"waypoint":{}}})", w.t_s, w.body.value,
                               w.waypoint);
          },
          [](const event::Capture& c) {
            return fmt::format(
                R"({{"type":"capture","t":{},"bodies":{},"gap_m":{},"lateral_m":{},"attitude_deg":{},"closing_speed_m_s":{}}})",
                c.t_s, pair_json(c.bodies), c.gap_m, c.lateral_m, c.attitude_deg, c.closing_speed_m_s);
          },
          [](const event::Release& r) {
            return fmt::format(R"({{"type":"release","t":{},"bodies":{},"why":"{}","gap_m":{}}})", r.t_s,
                               pair_json(r.bodies), r.why, r.gap_m);
          },
          [](const event::BackedOff& b) {
            return fmt::format(R"({{"type":"backed_off","t":{},"bodies":{},"gap_m":{}}})", b.t_s, pair_json(b.bodies),
                               b.gap_m);
          },
          [](const event::Latch& l) {
            return fmt::format(R"({{"type":"latch","t":{},"bodies":{},"gap_m":{},"lateral_m":{},"attitude_deg":{}}})",
                               l.t_s, pair_json(l.bodies), l.gap_m, l.lateral_m, l.attitude_deg);
          },
          [](const event::Merge& m) {
            std::string ports = "[", modules = "[";
            for (const assembly::Port& p : m.ports)
              ports += fmt::format(R"({}{{"level":{},"modules":[{},{}],"vertices":[{},{}]}})", ports.size() > 1 ? "," : "",
                                   p.level, p.module_a.value, p.module_b.value, p.vertex_a + 1, p.vertex_b + 1);
            for (const assembly::ModuleId id : m.modules) {
              if (modules.size() > 1) modules += ',';
              modules += std::to_string(id.value);
            }
            return fmt::format(
                R"({{"type":"merge","t":{},"bodies":{},"body":{},"level":{},"ports":{}],"modules":{}],"correction_m":{},"correction_deg":{},"linear_momentum_before":{},"linear_momentum_after":{},"angular_momentum_before":{},"angular_momentum_after":{}}})",
                m.t_s, pair_json(m.bodies), m.body.value, m.level, ports, modules, m.correction_m, m.correction_deg,
                vec_json(m.linear_momentum_before), vec_json(m.linear_momentum_after), vec_json(m.angular_momentum_before),
                vec_json(m.angular_momentum_after));
          },
          [](const event::Landed& l) {
            return fmt::format(R"({{"type":"landed","t":{},"body":{},"speed_m_s":{},"tilt_deg":{}}})", l.t_s,
                               l.body.value, l.speed_m_s, l.tilt_deg);
          },
          [](const event::Crashed& c) {
            return fmt::format(R"({{"type":"crashed","t":{},"body":{},"speed_m_s":{},"tilt_deg":{}}})", c.t_s,
                               c.body.value, c.speed_m_s, c.tilt_deg);
          },
          [](const event::Collision& c) {
            if (c.obstacle >= 0)
              return fmt::format(R"({{"type":"collision","t":{},"body":{},"obstacle":{},"speed_m_s":{}}})", c.t_s,
                                 c.body.value, c.obstacle, c.speed_m_s);
            return fmt::format(R"({{"type":"collision","t":{},"bodies":[{},{}],"speed_m_s":{}}})", c.t_s, c.body.value,
                               c.other.value, c.speed_m_s);
          },
          [](const event::TookOff& o) {
            return fmt::format(R"({{"type":"took_off","t":{},"body":{}}})", o.t_s, o.body.value);
          },
          [](const event::Fault& f) {
            return fmt::format(R"({{"type":"fault","t":{},"module":{},"rotors":{},"mode":"{}","detection":"{}"}})", f.t_s,
                               f.module, ints_json(f.rotors), f.mode, f.detection);
          },
          [](const event::FaultDetected& f) {
            return fmt::format(R"({{"type":"fault_detected","t":{},"module":{},"rotors":{},"mode":"{}"}})", f.t_s,
                               f.module, ints_json(f.rotors), f.mode);
          },
          [](const event::End& e) {
            // `why` is the engine's own words (never a file's): no character needs escaping.
            return fmt::format(R"({{"type":"end","t":{},"status":"{}","body":{},"why":"{}"}})", e.t_s,
                               status_name(e.status), e.body.value, e.why);
          },
      },
      e);
}

}  // namespace ftasim::engine
