// Strict typed reading of YAML values: number syntax, ranges, duplicate and unknown keys.
#include "tools/scenario/yaml_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <system_error>

namespace ftasim::scenario {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// YAML 1.2 core-schema decimal: [-+]? ( \.[0-9]+ | [0-9]+ (\.[0-9]*)? ) ([eE][-+]?[0-9]+)?
// Checked by hand because from_chars and strtod also take hex, "inf", "nan" and so on.
bool is_decimal(const std::string& s) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < s.size() && is_digit(s[i])) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && is_digit(s[i])) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exponent_digits = 0;
    while (i < s.size() && is_digit(s[i])) ++i, ++exponent_digits;
    if (exponent_digits == 0) return false;
  }
  return i == s.size();
}

bool is_integer_text(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == s.size()) return false;
  return std::all_of(s.begin() + static_cast<std::ptrdiff_t>(i), s.end(), is_digit);
}

// YAML's spellings of infinity and not-a-number, which are numbers to YAML but not to us.
bool is_non_finite_word(std::string s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.erase(0, 1);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s == ".inf" || s == ".nan" || s == "inf" || s == "nan" || s == "infinity";
}

// from_chars takes no leading '+'.
const char* skip_plus(const std::string& s) { return s.data() + (!s.empty() && s[0] == '+' ? 1 : 0); }

// Plain scalars that read as numbers or booleans are shown bare; everything else as a string.
bool looks_bare(const std::string& s) {
  if (s.empty()) return false;
  const char c = s[0];
  if (is_digit(c) || c == '+' || c == '-' || c == '.') return true;
  static const char* const words[] = {"true", "false", "True", "False", "TRUE", "FALSE", "yes", "no",
                                      "Yes",  "No",    "YES",  "NO",    "on",   "off",   "On",  "Off",
                                      "ON",   "OFF"};
  return std::find(std::begin(words), std::end(words), s) != std::end(words);
}

// A plain scalar is one written without quotes or tag: yaml-cpp gives it the tag "?";
// quoted scalars get "!", explicitly tagged ones their tag.
bool is_plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() == "?"; }

// Why a scalar that reads as a number was not taken as one: quotes or a tag make it something else.
std::string not_plain_note(const YAML::Node& node) {
  if (node.Tag() == "!") return " (a quoted string: write the number without quotes)";
  std::string tag = node.Tag();
  const std::string core = "tag:yaml.org,2002:";
  if (tag.rfind(core, 0) == 0) tag = "!!" + tag.substr(core.size());
  return " (tagged " + tag + ": write the number without a tag)";
}

std::string integer_range_words(std::int64_t lo, std::int64_t hi, const std::string& note) {
  std::string words = lo == hi ? fmt::format("{}", lo) : fmt::format("an integer from {} to {}", lo, hi);
  if (!note.empty()) words += " (" + note + ")";
  return words;
}

// Optimal-string-alignment distance (edits: insert, delete, substitute, swap neighbours) from
// `a` to `b` and, as `to_prefix`, to the closest beginning of `b`.
std::pair<std::size_t, std::size_t> edit_distances(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  const std::size_t to_prefix = *std::min_element(d[n].begin(), d[n].end());
  return {d[n][m], to_prefix};
}

// A string value in quotes, cut between UTF-8 characters to keep the message one readable line.
std::string shown_quoted(const std::string& text) {
  if (text.size() > 60) {
    std::size_t cut = 57;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
    return quote(text.substr(0, cut)) + "...";
  }
  return quote(text);
}

}  // namespace

Place place_of(const YAML::Mark& mark) {
  if (mark.line < 0 || mark.column < 0) return {};
  return {mark.line + 1, mark.column + 1};
}

Place place_of(const YAML::Node& node) { return node.IsDefined() ? place_of(node.Mark()) : Place{}; }

std::string bound_text(double value) {
  std::string plain = fmt::format("{}", value);
  // The exponent form without "+" and leading zeros: 1e+13 -> 1e13, 1e-05 -> 1e-5.
  std::string exponent = fmt::format("{:e}", value);
  const std::size_t e = exponent.find('e');
  std::string mantissa = exponent.substr(0, e);
  if (mantissa.find('.') != std::string::npos) {
    while (mantissa.back() == '0') mantissa.pop_back();
    if (mantissa.back() == '.') mantissa.pop_back();
  }
  int power = 0;
  std::from_chars(exponent.data() + e + 1 + (exponent[e + 1] == '+' ? 1 : 0), exponent.data() + exponent.size(), power);
  const std::string compact = fmt::format("{}e{}", mantissa, power);
  if (std::stod(compact) != value) return plain;  // never a bound that reads back different
  return plain.size() <= 6 || plain.size() <= compact.size() ? plain : compact;
}

std::string Range::words() const {
  const std::string u = *unit ? std::string(" ") + unit : std::string();
  if (lo_open) return fmt::format("a number greater than {} and at most {}{}", bound_text(lo), bound_text(hi), u);
  return fmt::format("a number from {} to {}{}", bound_text(lo), bound_text(hi), u);
}

const char* number_rule_words(NumberRule rule) {
  switch (rule) {
    case NumberRule::Positive: return "a positive number";
    case NumberRule::NonNegative: return "a non-negative number";
    case NumberRule::Fraction: return "a number greater than 0 and at most 1";
    case NumberRule::Any: break;
  }
  return "a number";
}

std::string suggest_key(const std::string& unknown, const std::vector<std::string>& known) {
  if (unknown.empty()) return {};
  // A short word is a guess whatever it is compared with: allow one edit below 6 letters, two
  // from there on, never half the letters or more ("b" is not "a"), and only match the
  // beginning of a key from 4 letters ("m" is not "motor_kg").
  const std::size_t allowed = std::min<std::size_t>(unknown.size() < 6 ? 1 : 2, (unknown.size() - 1) / 2);
  std::string best;
  std::size_t best_score = allowed + 1, best_full = 0;
  for (const std::string& key : known) {
    const auto [full, to_prefix] = edit_distances(unknown, key);
    const std::size_t score = unknown.size() >= 4 ? std::min(full, to_prefix) : full;
    if (score < best_score || (score == best_score && full < best_full)) {
      best = key;
      best_score = score;
      best_full = full;
    }
  }
  return best_score <= allowed ? best : std::string();
}

std::string quote(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (u < 0x20 || u == 0x7f) out += fmt::format("\\x{:02x}", u);
        else out += c;
    }
  }
  return out + "\"";
}

// ---- shown values and seeds ----

std::string shown_plain(std::string_view text) {
  const std::string s(text);
  return looks_bare(s) ? s : shown_quoted(s);
}

std::optional<std::uint64_t> parse_seed_text(std::string_view text) {
  if (text.empty() || !std::all_of(text.begin(), text.end(), is_digit)) return std::nullopt;
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;  // beyond 2^64 - 1
  return value;
}

std::string seed_rule_words() {
  return fmt::format("an integer from 0 to {}", std::numeric_limits<std::uint64_t>::max());
}

std::string seed_error_message(std::string_view text) {
  return "expected " + seed_rule_words() + ", got " + shown_plain(text);
}

// ---- Value ----

std::string Value::shown() const {
  if (!node_.IsDefined() || node_.IsNull()) return "nothing";
  if (node_.IsSequence()) return "a list";
  if (node_.IsMap()) return "a map";
  return is_plain_scalar(node_) ? shown_plain(node_.Scalar()) : shown_quoted(node_.Scalar());
}

void Value::fail(const std::string& message) const {
  throw ScenarioError(file_, place_.line, place_.column, path_, message);
}

void Value::expected(const std::string& what) const { fail("expected " + what + ", got " + shown()); }

double Value::finite_number(const std::string& words) const {
  if (!is_plain_scalar(node_)) {
    if (node_.IsScalar() && is_decimal(node_.Scalar()))
      fail(fmt::format("expected {}, got {}{}", words, shown(), not_plain_note(node_)));
    expected(words);
  }
  const std::string& text = node_.Scalar();
  if (!is_decimal(text)) {
    if (is_non_finite_word(text)) fail(fmt::format("expected {}, got {} (numbers must be finite)", words, shown()));
    expected(words);
  }
  double value = 0.0;
  const auto [end, error] = std::from_chars(skip_plus(text), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range || !std::isfinite(value))
    fail(fmt::format("expected {}, got {} (beyond the range of a double)", words, shown()));
  if (error != std::errc() || end != text.data() + text.size()) expected(words);
  return value;
}

double Value::number(NumberRule rule) const {
  const char* words = number_rule_words(rule);
  const double value = finite_number(words);
  bool ok = true;
  switch (rule) {
    case NumberRule::Any: break;
    case NumberRule::Positive: ok = value > 0.0; break;
    case NumberRule::NonNegative: ok = value >= 0.0; break;
    case NumberRule::Fraction: ok = value > 0.0 && value <= 1.0; break;
  }
  if (!ok) expected(words);
  return value;
}

double Value::number_between(double lo, double hi) const {
  const std::string words = fmt::format("a number greater than {} and less than {}", lo, hi);
  const double value = finite_number(words);
  if (!(value > lo && value < hi)) expected(words);
  return value;
}

double Value::number_in(const Range& range) const {
  const std::string words = range.words();
  const double value = finite_number(words);
  if (!range.contains(value)) expected(words);
  return value;
}

const std::string& Value::integer_text() const {
  if (!is_plain_scalar(node_)) {
    if (node_.IsScalar() && is_integer_text(node_.Scalar()))
      fail("expected an integer, got " + shown() + not_plain_note(node_));
    expected("an integer");
  }
  if (!is_integer_text(node_.Scalar())) expected("an integer");
  return node_.Scalar();
}

std::int64_t Value::integer(std::int64_t lo, std::int64_t hi, const std::string& note) const {
  const std::string& text = integer_text();
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(skip_plus(text), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < lo || value > hi)
    expected(integer_range_words(lo, hi, note));  // too many digits for 64 bits is out of range too
  return value;
}

std::uint64_t Value::seed() const {
  if (node_.IsScalar() && !is_plain_scalar(node_) && parse_seed_text(node_.Scalar()))
    fail("expected " + seed_rule_words() + ", got " + shown() + not_plain_note(node_));
  const std::optional<std::uint64_t> value = is_plain_scalar(node_) ? parse_seed_text(node_.Scalar()) : std::nullopt;
  if (!value) expected(seed_rule_words());
  return *value;
}

std::string Value::text(bool non_empty) const {
  const char* words = non_empty ? "a non-empty string" : "a string";
  if (!node_.IsScalar()) expected(words);
  if (non_empty && node_.Scalar().empty()) expected(words);
  return node_.Scalar();
}

std::size_t Value::choice_index(const std::vector<std::string>& names) const {
  if (node_.IsScalar()) {
    const auto it = std::find(names.begin(), names.end(), node_.Scalar());
    if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
  }
  std::string words = "one of ";
  for (std::size_t i = 0; i < names.size(); ++i) words += (i ? ", " : "") + names[i];
  expected(words);
}

std::vector<Value> Value::items() const {
  if (!node_.IsSequence()) expected("a list");
  std::vector<Value> out;
  out.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) {
    const YAML::Node item = node_[i];
    // An empty item has no mark of its own (yaml-cpp gives the next token's): use the list's.
    const Place where = item.IsNull() ? place_ : place_of(item);
    out.emplace_back(item, fmt::format("{}[{}]", path_, i), file_, where);
  }
  return out;
}

std::vector<Value> Value::items(std::size_t count, const char* what) const {
  const std::string words = fmt::format("a list of {} {}", count, what);
  if (!node_.IsSequence()) expected(words);
  if (node_.size() != count)
    fail(fmt::format("expected {}, got {} item{}", words, node_.size(), node_.size() == 1 ? "" : "s"));
  return items();
}

// ---- MapReader ----

MapReader::MapReader(const Value& value) : self_(value) {
  if (!value.node().IsMap()) value.expected("a map");
  for (auto it = value.node().begin(); it != value.node().end(); ++it) {
    const Value key(it->first, value.path(), value.file(), place_of(it->first));
    if (!it->first.IsScalar()) key.expected("a key name");
    const std::string name = it->first.Scalar();
    if (const Entry* first = find(name))
      throw ScenarioError(value.file(), key.place().line, key.place().column, path(name),
                          fmt::format("duplicate key {} (first at line {})", quote(name), first->place.line));
    entries_.push_back({name, key.place(), it->second});
  }
}

const MapReader::Entry* MapReader::find(const std::string& key) const {
  for (const Entry& entry : entries_)
    if (entry.key == key) return &entry;
  return nullptr;
}

void MapReader::mark_known(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
}

Value MapReader::value_of(const Entry& entry) const {
  return Value(entry.value, path(entry.key), self_.file(), entry.place);
}

std::optional<Value> MapReader::get(const std::string& key) {
  mark_known(key);
  const Entry* entry = find(key);
  if (!entry) return std::nullopt;
  return value_of(*entry);
}

Value MapReader::require(const std::string& key) {
  std::optional<Value> value = get(key);
  if (!value) fail(key, "required key is missing");
  return *value;
}

bool MapReader::read(const std::string& key, double& out, NumberRule rule) {
  const std::optional<Value> value = get(key);
  if (value) out = value->number(rule);
  return value.has_value();
}

bool MapReader::read(const std::string& key, double& out, const Range& range) {
  const std::optional<Value> value = get(key);
  if (value) out = value->number_in(range);
  return value.has_value();
}

bool MapReader::read(const std::string& key, int& out, int lo, int hi, const std::string& note) {
  const std::optional<Value> value = get(key);
  if (value) out = static_cast<int>(value->integer(lo, hi, note));
  return value.has_value();
}

bool MapReader::read(const std::string& key, std::string& out, bool non_empty) {
  const std::optional<Value> value = get(key);
  if (value) out = value->text(non_empty);
  return value.has_value();
}

bool MapReader::section(const std::string& key, const std::function<void(MapReader&)>& read_section) {
  const std::optional<Value> value = get(key);
  if (!value) return false;
  MapReader reader(*value);
  read_section(reader);
  reader.finish();
  return true;
}

bool MapReader::has(const std::string& key) {
  mark_known(key);
  return find(key) != nullptr;
}

std::vector<std::string> MapReader::keys() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_) out.push_back(e.key);
  return out;
}

std::string MapReader::path(const std::string& key) const {
  return self_.path().empty() ? key : self_.path() + "." + key;
}

Place MapReader::place(const std::string& key) const {
  const Entry* entry = find(key);
  return entry ? entry->place : self_.place();
}

void MapReader::fail(const std::string& key, const std::string& message) const {
  const Place where = place(key);
  throw ScenarioError(self_.file(), where.line, where.column, path(key), message);
}

void MapReader::fail(const std::string& message) const { self_.fail(message); }

void MapReader::expected(const std::string& key, const std::string& what) {
  const std::optional<Value> value = get(key);
  if (!value) fail(key, "expected " + what);
  value->expected(what);
}

void MapReader::finish() const {
  for (const Entry& entry : entries_) {
    if (std::find(known_.begin(), known_.end(), entry.key) != known_.end()) continue;
    std::string message = "unknown key " + quote(entry.key);
    const std::string guess = suggest_key(entry.key, known_);
    if (!guess.empty()) message += "; did you mean " + quote(guess) + "?";
    throw ScenarioError(self_.file(), entry.place.line, entry.place.column, self_.path(), message);
  }
}

}  // namespace ftasim::scenario
