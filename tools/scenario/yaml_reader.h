// Strict typed reading of YAML values (Value, MapReader) with exact places in messages.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tools/scenario/scenario_error.h"

namespace ftasim::scenario {

// A 1-based line and column in the file; line 0 when unknown.
struct Place {
  int line = 0;
  int column = 0;
};

// yaml-cpp marks are 0-based and -1 for nodes that have no place (missing or built in code).
Place place_of(const YAML::Node& node);
Place place_of(const YAML::Mark& mark);

// What a number must be; the words used in messages are those of number_rule_words().
enum class NumberRule { Any, Positive, NonNegative, Fraction };  // Fraction: in (0, 1]
const char* number_rule_words(NumberRule rule);  // "a positive number", ...

// A range of physical values, lo .. hi (lo itself excluded when lo_open), with the unit the
// message names: "a number from 0.01 to 100 m", "a number greater than 0 and at most 1e4 kg".
struct Range {
  double lo = 0;
  double hi = 0;
  const char* unit = "";  // "" for a pure number
  bool lo_open = false;
  bool contains(double value) const { return (lo_open ? value > lo : value >= lo) && value <= hi; }
  std::string words() const;
};

// A bound as messages and docs write it: 0.01, 100, 10000, 1e-12, 1e13 (plain up to 6
// characters, else the shorter of plain and the exponent form without "+").
std::string bound_text(double value);

// The known key closest to an unknown one, or "" when none is close enough to be a helpful
// guess. A key is close when a few edits turn the unknown key into it or into its beginning,
// so that "k_thrst" suggests "k_thrust_N_per_rad2s2" (units are a suffix people forget).
std::string suggest_key(const std::string& unknown, const std::vector<std::string>& known);

// A string in double quotes with YAML escapes: used both in messages and by the writer.
std::string quote(const std::string& text);

// Seeds (sim.seed, and the --seed flag of `ftasim run`, which must read them the same way):
// decimal digits only (no sign, no decimal point, no exponent, no 0x), 0 .. 2^64 - 1. Leading
// zeros are allowed (007 is 7).
std::optional<std::uint64_t> parse_seed_text(std::string_view text);
// "an integer from 0 to 18446744073709551615": what a seed must be, in messages.
std::string seed_rule_words();
// The message for text that parse_seed_text refuses: "expected an integer from 0 to
// 18446744073709551615, got -1" (the text shown as a scenario shows an unquoted value: bare when
// it reads as a number or a boolean, else in quotes: got "abc").
std::string seed_error_message(std::string_view text);

// An unquoted value's text as messages show it: bare when it reads as a number or a boolean
// ("1.50", "-1", "true"), else quoted ("abc" in quotes); cut to one readable line.
std::string shown_plain(std::string_view text);

class MapReader;

// One value of the file: its node, its key path, and the place to report it at (the key's place
// for a map entry, so that messages point where people look; the item's own place in a list).
// The typed reads throw ScenarioError "expected <what>, got <value as written>".
class Value {
 public:
  Value(YAML::Node node, std::string path, std::string file, Place place)
      : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)), place_(place) {}

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  Place place() const { return place_; }

  // A finite number written bare (a quoted "1.5" is a string, true is not a number).
  double number(NumberRule rule = NumberRule::Any) const;
  // A finite number strictly between lo and hi: "expected a number greater than <lo> and less than <hi>".
  double number_between(double lo, double hi) const;
  // A finite number in `range`: "expected a number from 0.01 to 100 m, got 1e300".
  double number_in(const Range& range) const;
  // An integer in lo..hi; `note` says in the range message why those bounds, e.g. "the assembly's level".
  std::int64_t integer(std::int64_t lo, std::int64_t hi, const std::string& note = "") const;
  std::uint64_t seed() const;  // parse_seed_text's rule and message (sim.seed)
  // Any scalar's text (a name may be written 2); never a list, a map or nothing.
  std::string text(bool non_empty = false) const;
  // One of fixed words; the index into `names`.
  std::size_t choice_index(const std::vector<std::string>& names) const;
  template <class T>
  T choice(std::initializer_list<std::pair<const char*, T>> options) const {
    std::vector<std::string> names;
    for (const auto& option : options) names.emplace_back(option.first);
    return (options.begin() + static_cast<std::ptrdiff_t>(choice_index(names)))->second;
  }

  // The items of a list, of any length or of exactly `count` (`what` names them in the message:
  // "expected a list of 3 numbers, got 2 items").
  std::vector<Value> items() const;
  std::vector<Value> items(std::size_t count, const char* what) const;
  template <std::size_t N>
  std::array<double, N> numbers(NumberRule rule = NumberRule::Any) const {
    const std::vector<Value> list = items(N, "numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = list[i].number(rule);
    return out;
  }
  template <std::size_t N>
  std::array<double, N> numbers(const Range& range) const {
    const std::vector<Value> list = items(N, "numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = list[i].number_in(range);
    return out;
  }

  // The value as written, for messages: numbers and booleans bare, strings quoted,
  // "a list", "a map", "nothing" (a key with no value).
  std::string shown() const;
  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void expected(const std::string& what) const;  // "expected <what>, got <shown()>"

 private:
  const std::string& integer_text() const;  // the digits of a bare integer, or the error why not
  double finite_number(const std::string& words) const;  // any finite number; `words` name what was expected
  YAML::Node node_;
  std::string path_;
  std::string file_;
  Place place_;
};

// The entries of one YAML map. Keys are looked up by name in any order; every key asked for
// (whether present or not) becomes known, so that finish() can report the keys nobody asked for.
// Duplicate keys are rejected when the reader is made: yaml-cpp keeps both and returns the first.
class MapReader {
 public:
  explicit MapReader(const Value& value);  // "expected a map, got ..." unless it is a map

  // The value under `key`, if present.
  std::optional<Value> get(const std::string& key);
  // The value under `key`; when missing, "required key is missing" at this map's place
  // (a missing node has no place of its own) with the key's path.
  Value require(const std::string& key);

  // Shorthands: store the value into `out` when present, keep the default otherwise;
  // true when present.
  bool read(const std::string& key, double& out, NumberRule rule = NumberRule::Any);
  bool read(const std::string& key, double& out, const Range& range);
  bool read(const std::string& key, int& out, int lo, int hi, const std::string& note = "");
  bool read(const std::string& key, std::string& out, bool non_empty = false);
  template <std::size_t N>
  bool read(const std::string& key, std::array<double, N>& out, NumberRule rule = NumberRule::Any) {
    const std::optional<Value> value = get(key);
    if (value) out = value->numbers<N>(rule);
    return value.has_value();
  }
  template <std::size_t N>
  bool read(const std::string& key, std::array<double, N>& out, const Range& range) {
    const std::optional<Value> value = get(key);
    if (value) out = value->numbers<N>(range);
    return value.has_value();
  }
  template <class T>
  bool read(const std::string& key, T& out, std::initializer_list<std::pair<const char*, T>> options) {
    const std::optional<Value> value = get(key);
    if (value) out = value->choice(options);
    return value.has_value();
  }
  // Read the map under `key` (when present) with `read_section`, then finish() it.
  bool section(const std::string& key, const std::function<void(MapReader&)>& read_section);

  bool has(const std::string& key);
  // Every key of the map, in file order (for maps whose keys are names the file chooses).
  std::vector<std::string> keys() const;
  std::string path(const std::string& key) const;  // this map's path joined with `key`
  const std::string& path() const { return self_.path(); }
  Place place(const std::string& key) const;  // the key's place when present, else the map's
  Place place() const { return self_.place(); }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  [[noreturn]] void fail(const std::string& message) const;  // about the map itself
  // "expected <what>, got <the value under key as written>"; `key` must be present.
  [[noreturn]] void expected(const std::string& key, const std::string& what);

  // The first key (in file order) that was never asked for is an error:
  // `unknown key "k_thrst"; did you mean "k_thrust_N_per_rad2s2"?` at that key.
  void finish() const;

 private:
  struct Entry {
    std::string key;
    Place place;  // of the key
    YAML::Node value;
  };
  const Entry* find(const std::string& key) const;
  Value value_of(const Entry& entry) const;
  void mark_known(const std::string& key);

  Value self_;
  std::vector<Entry> entries_;
  std::vector<std::string> known_;
};

}  // namespace ftasim::scenario
