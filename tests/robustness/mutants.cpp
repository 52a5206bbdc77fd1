// The robustness suite's mutation operators, driven by SplitMix64 only.
#include "tests/robustness/mutants.h"

#include <algorithm>
#include <cctype>

#include <fmt/format.h>

namespace ftasim::robustness {

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

const std::vector<std::string>& extreme_values() {
  static const std::vector<std::string> values = {
      "1e308", "-1e308", "1e-308", "4.9e-324", "1e309", "0", "-0", "-1", "1e16", "1e19",
      "9223372036854775808", "18446744073709551616", "99999999999999999999999", ".nan", ".inf", "-.inf",
      "nan", "0x10", "1_000", "abc", "\"\"", "~", "null", "true", "[]", "{}", "\"1.5\"", "!!str 3", "1e-9", "2.5"};
  return values;
}

namespace {

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      if (start < text.size()) lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

std::string join_lines(const std::vector<std::string>& lines, const std::string& end = "\n") {
  std::string out;
  for (const auto& l : lines) out += l + end;
  return out;
}

// Positions of number-like tokens (digits with sign, dot and exponent) in `text`.
std::vector<std::pair<std::size_t, std::size_t>> number_tokens(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    if (std::isdigit(static_cast<unsigned char>(text[i]))) {
      std::size_t b = i;
      if (b > 0 && (text[b - 1] == '-' || text[b - 1] == '+')) --b;
      std::size_t e = i;
      while (e < text.size() && (std::isdigit(static_cast<unsigned char>(text[e])) || text[e] == '.' ||
                                 text[e] == 'e' || text[e] == 'E' || text[e] == '-' || text[e] == '+'))
        ++e;
      tokens.emplace_back(b, e - b);
      i = e;
    } else {
      ++i;
    }
  }
  return tokens;
}

// Positions just after "key:" of the YAML map keys in `text` (where a value begins).
std::vector<std::pair<std::size_t, std::size_t>> key_tokens(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> keys;
  std::size_t i = 0;
  while (i < text.size()) {
    if (std::isalpha(static_cast<unsigned char>(text[i])) && (i == 0 || !std::isalnum(static_cast<unsigned char>(text[i - 1])))) {
      std::size_t e = i;
      while (e < text.size() && (std::isalnum(static_cast<unsigned char>(text[e])) || text[e] == '_')) ++e;
      if (e < text.size() && text[e] == ':') keys.emplace_back(i, e - i);
      i = e;
    } else {
      ++i;
    }
  }
  return keys;
}

// One edit that makes sense for any file: bytes.
std::string byte_edit(std::string& s, SplitMix64& rng) {
  if (s.empty()) {
    s = "\xff";
    return "empty -> 0xff";
  }
  const std::size_t at = rng.below(s.size());
  switch (rng.below(6)) {
    case 0: {
      const int bit = static_cast<int>(rng.below(8));
      s[at] = static_cast<char>(s[at] ^ (1 << bit));
      return fmt::format("bit {} of byte {} flipped", bit, at);
    }
    case 1: {
      const auto b = static_cast<char>(rng.below(256));
      s.insert(at, 1, b);
      return fmt::format("byte 0x{:02x} inserted at {}", static_cast<unsigned char>(b), at);
    }
    case 2: {
      const std::size_t n = 1 + rng.below(20);
      s.erase(at, n);
      return fmt::format("{} bytes deleted at {}", n, at);
    }
    case 3:
      s.resize(at);
      return fmt::format("truncated at {}", at);
    case 4:
      s.insert(at, 1, '\0');
      return fmt::format("NUL inserted at {}", at);
    default: {
      static const char* const bad[] = {"\xff", "\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\x1b[2J"};
      const char* b = bad[rng.below(6)];
      s.insert(at, b);
      return fmt::format("invalid UTF-8 or a control sequence inserted at {}", at);
    }
  }
}

std::string line_edit(std::string& s, SplitMix64& rng) {
  std::vector<std::string> lines = split_lines(s);
  if (lines.size() < 2) return byte_edit(s, rng);
  const std::size_t i = rng.below(lines.size()), j = rng.below(lines.size());
  std::string what;
  switch (rng.below(5)) {
    case 0:
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i), lines[i]);
      what = fmt::format("line {} duplicated", i + 1);
      break;
    case 1:
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i));
      what = fmt::format("line {} deleted", i + 1);
      break;
    case 2:
      std::swap(lines[i], lines[j]);
      what = fmt::format("lines {} and {} swapped", i + 1, j + 1);
      break;
    case 3: {
      const std::size_t n = 1 + rng.below(4);
      if (rng.chance(30)) {
        lines[i].insert(0, "\t");
        what = fmt::format("tab put before line {}", i + 1);
      } else if (rng.chance(50)) {
        lines[i].insert(0, std::string(n, ' '));
        what = fmt::format("line {} indented {} more", i + 1, n);
      } else {
        const std::size_t lead = lines[i].find_first_not_of(' ');
        lines[i].erase(0, std::min(n, lead == std::string::npos ? lines[i].size() : lead));
        what = fmt::format("line {} indented {} less", i + 1, n);
      }
      break;
    }
    default: {
      const bool cr_only = rng.chance(50);
      s = join_lines(lines, cr_only ? "\r" : "\r\n");
      return cr_only ? "CR-only line ends" : "CRLF line ends";
    }
  }
  s = join_lines(lines);
  return what;
}

std::string yaml_edit(std::string& s, SplitMix64& rng) {
  switch (rng.below(5)) {
    case 0: {
      const auto tokens = number_tokens(s);
      if (tokens.empty()) break;
      const auto [at, n] = tokens[rng.below(tokens.size())];
      const std::string& v = extreme_values()[rng.below(extreme_values().size())];
      s.replace(at, n, v);
      return fmt::format("number at {} replaced by {}", at, v);
    }
    case 1: {
      const auto keys = key_tokens(s);
      if (keys.empty()) break;
      const auto [at, n] = keys[rng.below(keys.size())];
      const std::size_t k = at + rng.below(n);
      if (rng.chance(50)) s.erase(k, 1);
      else s.insert(k, 1, static_cast<char>('a' + rng.below(26)));
      return fmt::format("key at {} misspelt", at);
    }
    case 2: {
      const auto keys = key_tokens(s);
      if (keys.empty()) break;
      const auto [at, n] = keys[rng.below(keys.size())];
      const std::size_t value = at + n + 1;
      const std::size_t end = std::min(s.find('\n', value), s.size());
      static const char* const shapes[] = {" [1, 2, 3]", " {a: 1}", " ", " [[[[]]]]", " &x 1", " *x", " !!binary AA==",
                                           " \"\\e[31m\\u0000\""};
      const char* shape = shapes[rng.below(8)];
      s.replace(value, end - value, shape);
      return fmt::format("value of the key at {} replaced by{}", at, shape);
    }
    case 3: {
      const std::size_t depth = 50 + rng.below(2000);
      const std::string nest = rng.chance(50) ? std::string(depth, '[') + std::string(depth, ']')
                                              : std::string(depth, '{') + std::string(depth, '}');
      s += "description: " + nest + "\n";
      return fmt::format("nesting {} deep appended", depth);
    }
    default: {
      const std::size_t n = 1 + rng.below(1 << 20);
      s += "name: \"" + std::string(n, 'x') + "\"\n";
      return fmt::format("a {}-byte name appended", n);
    }
  }
  return byte_edit(s, rng);
}

std::string csv_edit(std::string& s, SplitMix64& rng) {
  std::vector<std::string> lines = split_lines(s);
  if (lines.empty() || rng.chance(30)) return yaml_edit(s, rng);  // numbers and bytes alike
  const std::size_t i = rng.below(lines.size());
  std::string what;
  switch (rng.below(3)) {
    case 0:
      lines[i] += ",1";
      what = fmt::format("a field added to line {}", i + 1);
      break;
    case 1: {
      const std::size_t comma = lines[i].rfind(',');
      if (comma != std::string::npos) lines[i].erase(comma);
      what = fmt::format("the last field of line {} dropped", i + 1);
      break;
    }
    default: {
      const std::size_t comma = lines[i].find(',');
      if (comma != std::string::npos) lines[i].insert(comma + 1, ",");
      what = fmt::format("an empty field put in line {}", i + 1);
    }
  }
  s = join_lines(lines);
  return what;
}

template <class Edit>
Mutant apply_edits(const std::string& text, SplitMix64& rng, Edit edit) {
  Mutant m{text, ""};
  const std::size_t edits = 1 + rng.below(3);
  for (std::size_t k = 0; k < edits; ++k) m.what += (k ? "; " : "") + edit(m.bytes, rng);
  return m;
}

}  // namespace

Mutant mutate_yaml(const std::string& text, SplitMix64& rng) {
  return apply_edits(text, rng, [](std::string& s, SplitMix64& r) {
    const std::size_t kind = r.below(10);
    return kind < 3 ? byte_edit(s, r) : kind < 6 ? line_edit(s, r) : yaml_edit(s, r);
  });
}

Mutant mutate_csv(const std::string& text, SplitMix64& rng) {
  return apply_edits(text, rng, [](std::string& s, SplitMix64& r) {
    const std::size_t kind = r.below(10);
    return kind < 3 ? byte_edit(s, r) : kind < 5 ? line_edit(s, r) : csv_edit(s, r);
  });
}

Mutant mutate_binary(const std::string& bytes, SplitMix64& rng) {
  return apply_edits(bytes, rng, [](std::string& s, SplitMix64& r) -> std::string {
    if (s.empty()) {
      s = "x";
      return "empty -> one byte";
    }
    const std::size_t at = r.below(s.size());
    const std::size_t n = 1 + r.below(64);
    switch (r.below(6)) {
      case 0: {
        const int bit = static_cast<int>(r.below(8));
        s[at] = static_cast<char>(s[at] ^ (1 << bit));
        return fmt::format("bit {} of byte {} flipped", bit, at);
      }
      case 1:
        for (std::size_t k = at; k < std::min(s.size(), at + n); ++k) s[k] = static_cast<char>(r.below(256));
        return fmt::format("{} bytes at {} overwritten", n, at);
      case 2:
        for (std::size_t k = at; k < std::min(s.size(), at + n); ++k) s[k] = 0;
        return fmt::format("{} bytes at {} zeroed", n, at);
      case 3:
        s.resize(at);
        return fmt::format("truncated at {}", at);
      case 4: {
        for (std::size_t k = 0; k < n; ++k) s += static_cast<char>(r.below(256));
        return fmt::format("{} bytes appended", n);
      }
      default: {
        const std::size_t from = r.below(s.size());
        const std::string block = s.substr(from, n);
        s.replace(at, std::min(block.size(), s.size() - at), block);
        return fmt::format("{} bytes copied from {} to {}", block.size(), from, at);
      }
    }
  });
}

}  // namespace ftasim::robustness
