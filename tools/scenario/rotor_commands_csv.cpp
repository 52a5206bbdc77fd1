// The rotor-commands CSV: header, rows and numbers checked strictly, with line and column in messages.
#include "tools/scenario/rotor_commands_csv.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <system_error>
#include <utility>
#include <vector>

#include "engine/input_file.h"
#include "tools/scenario/yaml_reader.h"

namespace ftasim::scenario {
namespace {

// One comma-separated field: its text without the spaces and tabs around it, and where it starts.
struct Field {
  std::string_view text;
  std::size_t offset = 0;  // byte offset in the line of the text (of the field, when empty)
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// Without the blanks around it; `offset` moves to the text's start (kept at the field's when all blank).
std::string_view trim(std::string_view s, std::size_t& offset) {
  std::size_t begin = 0, end = s.size();
  while (begin < end && is_blank(s[begin])) ++begin;
  if (begin == end) return s.substr(0, 0);
  while (is_blank(s[end - 1])) --end;
  offset += begin;
  return s.substr(begin, end - begin);
}

void split(std::string_view line, std::vector<Field>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::size_t offset = start;
    const std::string_view text = trim(line.substr(start, end - start), offset);
    fields.push_back({text, offset});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

// The 1-based character column of byte `offset` of a UTF-8 line (continuation bytes do not count).
int column_of(std::string_view line, std::size_t offset) {
  int column = 1;
  for (std::size_t i = 0; i < offset && i < line.size(); ++i)
    if ((static_cast<unsigned char>(line[i]) & 0xC0) != 0x80) ++column;
  return column + static_cast<int>(offset > line.size() ? offset - line.size() : 0);
}

// The level whose assembly has `rotors` rotors (4^(level+1)), or -1 when none has.
int level_of(std::size_t rotors) {
  int level = -1;
  for (std::size_t n = 4; n <= rotors; n *= 4, ++level)
    if (n == rotors) return level + 1;
  return -1;
}

enum class Parsed { Number, NotANumber, NonFinite, OutOfRange };

// A decimal number as std::from_chars reads it (locale-free, correctly rounded), with an
// optional leading '+' as in the scenario files.
Parsed parse_number(std::string_view text, double& value) {
  std::string_view digits = text;
  if (!digits.empty() && digits[0] == '+') {
    digits.remove_prefix(1);
    if (!digits.empty() && (digits[0] == '+' || digits[0] == '-')) return Parsed::NotANumber;
  }
  if (digits.empty()) return Parsed::NotANumber;
  const char* last = digits.data() + digits.size();
  const auto [end, error] = std::from_chars(digits.data(), last, value, std::chars_format::general);
  if (end != last) return Parsed::NotANumber;
  if (error == std::errc::result_out_of_range) return Parsed::OutOfRange;
  if (error != std::errc()) return Parsed::NotANumber;
  if (!std::isfinite(value)) return Parsed::NonFinite;
  return Parsed::Number;
}

// A field as written, for messages: a number bare, anything else quoted, nothing as "nothing".
std::string shown(std::string_view text, Parsed parsed) {
  if (text.empty()) return "nothing";
  if (parsed == Parsed::Number) return std::string(text);
  std::string s(text);
  if (s.size() > 60) {  // one readable line; cut between UTF-8 characters
    std::size_t cut = 57;
    while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
    return quote(s.substr(0, cut)) + "...";
  }
  return quote(s);
}

class Parser {
 public:
  Parser(const std::string& name, std::size_t rotors) : name_(name), rotors_(rotors) {}

  [[noreturn]] void fail_at(std::size_t offset, const std::string& message) const {
    throw ScenarioError(name_, line_no_, column_of(line_, offset), "", message);
  }

  // The field's number, or "expected <what>, got <field>" with the reason when it is not one.
  double number(const Field& f, const std::string& what) const {
    double value = 0.0;
    const Parsed parsed = parse_number(f.text, value);
    switch (parsed) {
      case Parsed::Number: return value;
      case Parsed::NonFinite:
        fail_at(f.offset, fmt::format("expected {}, got {} (numbers must be finite)", what, shown(f.text, parsed)));
      case Parsed::OutOfRange:
        fail_at(f.offset, fmt::format("expected {}, got {} (beyond the range of a double)", what, shown(f.text, parsed)));
      case Parsed::NotANumber: break;
    }
    fail_at(f.offset, fmt::format("expected {}, got {}", what, shown(f.text, parsed)));
  }

  // A wrong number of fields: at the first surplus field, or just past the line's end.
  [[noreturn]] void wrong_count(const std::string& message) const {
    fail_at(fields_.size() > rotors_ + 1 ? fields_[rotors_ + 1].offset : line_.size(), message);
  }

  void header() {
    if (fields_[0].text != "t")
      fail_at(fields_[0].offset, fmt::format("expected a header line whose first column is t (the time in seconds), got {}",
                                             shown(fields_[0].text, Parsed::NotANumber)));
    if (fields_.size() != rotors_ + 1) {
      const int level = level_of(rotors_);
      wrong_count(fmt::format("expected {} rotor column{} after t{}, got {}", rotors_, rotors_ == 1 ? "" : "s",
                              level >= 0 ? fmt::format(" for the level-{} assembly", level) : std::string(),
                              fields_.size() - 1));
    }
    for (std::size_t i = 1; i < fields_.size(); ++i)
      if (fields_[i].text.empty())
        fail_at(fields_[i].offset, fmt::format("expected a name for the column of rotor {}, got nothing", i - 1));
  }

  void row(RotorCommandTable& table) {
    if (fields_.size() != rotors_ + 1)
      wrong_count(fmt::format("expected {} values (t and {} rotor speeds), got {}", rotors_ + 1, rotors_, fields_.size()));
    const double t = number(fields_[0], "a time in seconds");
    if (table.t_s.empty()) {
      if (!(t >= 0.0)) fail_at(fields_[0].offset, fmt::format("expected a non-negative time, got {}", fields_[0].text));
    } else if (!(t > table.t_s.back())) {
      fail_at(fields_[0].offset, fmt::format("expected a time after the previous row's {} s, got {}", table.t_s.back(),
                                             fields_[0].text));
    }
    table.t_s.push_back(t);
    for (std::size_t i = 1; i < fields_.size(); ++i) {
      const double speed = number(fields_[i], "a non-negative rotor speed");
      if (!(speed >= 0.0))
        fail_at(fields_[i].offset, fmt::format("expected a non-negative rotor speed, got {}", fields_[i].text));
      table.speed_rad_s.push_back(speed);
    }
  }

  RotorCommandTable run(std::string_view text, const std::string& written_as) {
    RotorCommandTable table;
    table.file = written_as;
    table.rotors = rotors_;
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a byte-order mark, as spreadsheets write
    // Lines end at LF (a CR before it is dropped): a file of CR-only line ends (old Mac
    // spreadsheets) would be one long line, reported as a header with too many columns.
    if (const std::size_t cr = text.find('\r'); cr != std::string_view::npos && text.find('\n') == std::string_view::npos &&
                                                 cr + 1 < text.size())
      throw ScenarioError(name_, 1, column_of(text, cr), "", "line ends are CR only: use LF or CRLF");
    bool have_header = false;
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t newline = text.find('\n', start);
      const std::size_t end = newline == std::string_view::npos ? text.size() : newline;
      line_ = text.substr(start, end - start);
      if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
      ++line_no_;
      start = end + 1;
      std::size_t first = 0;
      while (first < line_.size() && is_blank(line_[first])) ++first;
      if (first == line_.size() || line_[first] == '#') continue;  // blank or a comment
      split(line_, fields_);
      if (!have_header) {
        header();
        have_header = true;
      } else {
        row(table);
      }
    }
    if (!have_header)
      throw ScenarioError(name_, 0, 0, "",
                          fmt::format("the file is empty: expected a header line (t, then {} rotor columns) and data rows",
                                      rotors_));
    if (table.t_s.empty()) throw ScenarioError(name_, 0, 0, "", "no data rows");
    return table;
  }

 private:
  const std::string& name_;
  std::size_t rotors_;
  std::string_view line_;
  int line_no_ = 0;
  std::vector<Field> fields_;  // of the current line; reused so that long tables allocate once
};

}  // namespace

std::string FileProblem::words(const std::string& path) const {
  if (path.empty()) return reason;
  // "cannot open file: ..." names the file before its colon; "is a FIFO, ..." after it.
  // Appended piece by piece: GCC 12 at -O3 gives a false -Wrestrict for "literal" + std::string.
  std::string out;
  const std::size_t colon = reason.find(": ");
  if (reason.rfind("cannot ", 0) == 0 && colon != std::string::npos) {
    out = reason.substr(0, colon);
    out += ' ';
    out += quote(path);
    out += reason.substr(colon);
  } else {
    out = quote(path);
    out += ' ';
    out += reason;
  }
  return out;
}

std::optional<FileProblem> read_file_text(const std::string& path, std::string& text, std::uint64_t max_bytes,
                                          const char* what) {
  if (auto problem = engine::read_regular_file(path, text, max_bytes, what)) return FileProblem{std::move(problem->words)};
  return std::nullopt;
}

RotorCommandTable parse_rotor_commands(std::string_view csv_text, const std::string& csv_name,
                                       const std::string& written_as, std::size_t rotors) {
  return Parser(csv_name, rotors).run(csv_text, written_as);
}

RotorCommandTable read_rotor_commands(const std::string& csv_path, const std::string& written_as, std::size_t rotors) {
  std::string text;
  if (const auto problem = read_file_text(csv_path, text, engine::kMaxCsvBytes, "a rotor-commands CSV"))
    throw ScenarioError(csv_path, 0, 0, "", problem->words());
  return parse_rotor_commands(text, csv_path, written_as, rotors);
}

}  // namespace ftasim::scenario
