// Checks of a scenario file's text before yaml-cpp, and yaml-cpp 0.7's syntax errors (YAML::ErrorMsg) translated into plain words.
#include "tools/scenario/yaml_text.h"

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <optional>

#include "engine/printable_text.h"

namespace ftasim::scenario {

// ---- TextPlaces ----

TextPlaces::TextPlaces(std::string_view text) : text_(text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") bom_ = 3;
  starts_.push_back(0);
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') starts_.push_back(i + 1);
}

Place TextPlaces::at(std::size_t offset) const {
  offset = std::min(offset, text_.size());
  const auto next = std::upper_bound(starts_.begin(), starts_.end(), offset);
  const int line = static_cast<int>(next - starts_.begin());
  std::size_t begin = starts_[static_cast<std::size_t>(line - 1)];
  if (line == 1) begin = std::min(bom_, offset);
  int column = 1;
  for (std::size_t i = begin; i < offset; ++i)
    if ((static_cast<unsigned char>(text_[i]) & 0xC0) != 0x80) ++column;  // continuation bytes do not count
  return {line, column};
}

std::size_t TextPlaces::offset(int line, int byte_column) const {
  if (line < 1 || line > line_count()) return text_.size();
  const std::size_t begin = starts_[static_cast<std::size_t>(line - 1)] + (line == 1 ? bom_ : 0);
  return std::min(text_.size(), begin + static_cast<std::size_t>(std::max(byte_column, 1) - 1));
}

int TextPlaces::character_column(int line, int byte_column) const {
  if (line < 1 || line > line_count()) return byte_column;
  const std::size_t at = offset(line, byte_column);
  const Place p = this->at(at);
  // Past the end of the line (yaml-cpp marks the line end): count the bytes beyond as columns.
  const std::string_view text = this->line(line);
  const std::size_t line_end = static_cast<std::size_t>(text.data() - text_.data()) + text.size();
  return p.column + static_cast<int>(at > line_end ? at - line_end : 0);
}

std::string_view TextPlaces::line(int line) const {
  if (line < 1 || line > line_count()) return {};
  std::size_t begin = starts_[static_cast<std::size_t>(line - 1)];
  if (line == 1) begin += bom_;
  std::size_t end = line < line_count() ? starts_[static_cast<std::size_t>(line)] - 1 : text_.size();
  if (end > begin && text_[end - 1] == '\r') --end;
  return text_.substr(begin, end > begin ? end - begin : 0);
}

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// Offsets below are into one line (a string_view): a ':' ends a key when a blank or the line's
// end follows it; a '#' starts a comment at the line's start or after a blank.
bool ends_key(std::string_view line, std::size_t i) {
  return line[i] == ':' && (i + 1 == line.size() || is_blank(line[i + 1]));
}
bool starts_comment(std::string_view line, std::size_t i) { return line[i] == '#' && (i == 0 || is_blank(line[i - 1])); }
bool is_entry(std::string_view line, std::size_t i) {  // "- " (or "-" at the line's end): a list item
  return line[i] == '-' && (i + 1 == line.size() || is_blank(line[i + 1]));
}
std::size_t skip_blanks(std::string_view line, std::size_t i) {
  while (i < line.size() && is_blank(line[i])) ++i;
  return i;
}

// Past a quoted scalar that opens at line[i] and closes on the same line; npos when it does not.
std::size_t past_quote_on_line(std::string_view line, std::size_t i) {
  const char q = line[i];
  for (std::size_t k = i + 1; k < line.size(); ++k) {
    if (q == '"' && line[k] == '\\') {
      ++k;
    } else if (line[k] == q) {
      if (q == '\'' && k + 1 < line.size() && line[k + 1] == '\'') {
        ++k;  // '' is a quote inside single quotes
        continue;
      }
      return k + 1;
    }
  }
  return std::string_view::npos;
}

// Past YAML node properties at line[i]: anchors (&a) and tags (!t), and the blanks after them.
std::size_t skip_properties(std::string_view line, std::size_t i) {
  while (i < line.size() && (line[i] == '&' || line[i] == '!')) {
    while (i < line.size() && !is_blank(line[i])) ++i;
    i = skip_blanks(line, i);
  }
  return i;
}

// The colon of a "key:" that starts at line[i] (a plain or one-line quoted key), or npos.
std::size_t key_colon(std::string_view line, std::size_t i) {
  if (i >= line.size() || line[i] == '[' || line[i] == '{' || line[i] == '#') return std::string_view::npos;
  if (line[i] == '"' || line[i] == '\'') {
    const std::size_t end = past_quote_on_line(line, i);
    if (end == std::string_view::npos) return std::string_view::npos;
    const std::size_t k = skip_blanks(line, end);
    return k < line.size() && ends_key(line, k) ? k : std::string_view::npos;
  }
  for (std::size_t k = i; k < line.size(); ++k) {
    if (starts_comment(line, k)) return std::string_view::npos;
    if (ends_key(line, k)) return k;
  }
  return std::string_view::npos;
}

// ---- the structure scan: nesting depth and quotes, line by line ----

// Follows the block structure (by indentation: maps at the column of their keys, lists at the
// column of their "- "), the flow collections ([ ] and { }), quoted scalars (across lines) and
// block scalars (| and >, whose lines are skipped), closely enough to measure the nesting and
// find a quote never closed; yaml-cpp then judges the syntax.
class StructureScan {
 public:
  struct Open {
    char bracket;
    std::size_t offset;
  };

  StructureScan(std::string_view text, const TextPlaces& places, const std::string& file)
      : text_(text), places_(places), file_(file) {}

  // Scans the lines that start before `stop` (the line holding `stop` up to it). Throws for
  // nesting beyond kMaxNestingLevels, and for a quote still open at the end of the text.
  void run(std::size_t stop) {
    for (int n = 1; n <= places_.line_count(); ++n) {
      std::string_view line = places_.line(n);
      const std::size_t begin = static_cast<std::size_t>(line.data() - text_.data());
      if (begin > stop || (begin == stop && n > 1)) break;
      if (stop - begin < line.size()) line = line.substr(0, stop - begin);
      scan_line(line, begin);
    }
    if (quote_ && stop >= text_.size())
      fail(quote_offset_, fmt::format("a quoted string that is never closed: its closing {} is missing (YAML would "
                                      "take the rest of the file into it)",
                                      quote_ == '"' ? "\"" : "'"));
  }

  // The [ and { open at the point where run() stopped, innermost last.
  const std::vector<Open>& flows() const { return flows_; }

 private:
  struct Block {
    int column;
    bool sequence;
  };

  [[noreturn]] void fail(std::size_t offset, const std::string& message) const {
    const Place p = places_.at(offset);
    throw ScenarioError(file_, p.line, p.column, "", message);
  }

  void check_depth(std::size_t offset) const {
    if (static_cast<int>(blocks_.size() + flows_.size()) > kMaxNestingLevels)
      fail(offset, fmt::format("nesting deeper than {} levels (lists and maps inside each other; a scenario needs at "
                               "most 6)",
                               kMaxNestingLevels));
  }

  void open_block(int column, bool sequence, std::size_t offset) {
    if (!blocks_.empty() && blocks_.back().column == column && blocks_.back().sequence == sequence) return;
    blocks_.push_back({column, sequence});
    check_depth(offset);
  }

  // Continues the open quote from line[i]; the offset past its closing quote, or npos when the
  // line ends inside it.
  std::size_t continue_quote(std::string_view line, std::size_t i) {
    for (; i < line.size(); ++i) {
      if (quote_ == '"' && line[i] == '\\') {
        ++i;  // an escape (at the line's end: an escaped line break)
      } else if (line[i] == quote_) {
        if (quote_ == '\'' && i + 1 < line.size() && line[i + 1] == '\'') {
          ++i;
          continue;
        }
        quote_ = 0;
        return i + 1;
      }
    }
    return std::string_view::npos;
  }

  // Flow content (and whatever follows a value on a line) from line[i] to the line's end.
  void scan_flow(std::string_view line, std::size_t i, std::size_t base) {
    while (i < line.size()) {
      const char c = line[i];
      if (starts_comment(line, i)) return;
      if (c == '[' || c == '{') {
        flows_.push_back({c, base + i});
        check_depth(base + i);
      } else if (c == ']' || c == '}') {
        if (!flows_.empty()) flows_.pop_back();
      } else if ((c == '"' || c == '\'') && (i == 0 || is_blank(line[i - 1]) || line[i - 1] == '[' || line[i - 1] == '{' ||
                                             line[i - 1] == ',')) {
        quote_ = c;
        quote_offset_ = base + i;
        const std::size_t end = continue_quote(line, i + 1);
        if (end == std::string_view::npos) return;
        i = end;
        continue;
      }
      ++i;
    }
  }

  // A node's value from line[i]: a block scalar's header, a flow collection, a quoted or a plain scalar.
  void scan_value(std::string_view line, std::size_t i, std::size_t base, int parent_column) {
    i = skip_properties(line, i);
    if (i >= line.size() || starts_comment(line, i)) return;
    if (line[i] == '|' || line[i] == '>') {
      block_scalar_ = true;
      block_parent_ = parent_column;
      return;
    }
    if (line[i] == '[' || line[i] == '{' || line[i] == '"' || line[i] == '\'') scan_flow(line, i, base);
  }

  void scan_line(std::string_view line, std::size_t base) {
    std::size_t i = 0;
    if (block_scalar_) {
      const std::size_t first = line.find_first_not_of(' ');
      if (first == std::string_view::npos || static_cast<int>(first) > block_parent_ ||
          line.find_first_not_of(" \t") == std::string_view::npos)
        return;  // a line of the block scalar
      block_scalar_ = false;
    }
    if (quote_) {
      i = continue_quote(line, 0);
      if (i == std::string_view::npos) return;
      scan_flow(line, i, base);  // what follows the quote's end
      return;
    }
    if (!flows_.empty()) {
      scan_flow(line, 0, base);
      return;
    }
    i = skip_blanks(line, 0);
    if (i == line.size() || starts_comment(line, i)) return;
    if (i == 0 && (line.substr(0, 3) == "---" || line.substr(0, 3) == "...") && (line.size() == 3 || is_blank(line[3]))) {
      blocks_.clear();  // a document's start or end
      scan_value(line, skip_blanks(line, 3), base, -1);
      return;
    }
    if (i == 0 && line[0] == '%' && blocks_.empty()) return;  // a directive
    const int indent = static_cast<int>(i);
    while (!blocks_.empty() && blocks_.back().column > indent) blocks_.pop_back();
    // List items, possibly several on one line ("- - a", "- key: value").
    while (i < line.size() && is_entry(line, i)) {
      open_block(static_cast<int>(i), true, base + i);
      i = skip_blanks(line, i + 1);
    }
    if (i >= line.size() || starts_comment(line, i)) return;
    const int column = static_cast<int>(i);
    const std::size_t node = skip_properties(line, i);
    const std::size_t colon = key_colon(line, node);
    if (colon != std::string_view::npos) {
      // A key at the column of a list that is open there ends the list (the list was the value
      // of a key of this map written at the same column).
      while (column == indent && !blocks_.empty() && blocks_.back().column == column && blocks_.back().sequence)
        blocks_.pop_back();
      open_block(column, false, base + i);
      scan_value(line, skip_blanks(line, colon + 1), base, column);
      return;
    }
    scan_value(line, node, base, blocks_.empty() ? -1 : blocks_.back().column);
  }

  std::string_view text_;
  const TextPlaces& places_;
  const std::string& file_;
  std::vector<Block> blocks_;
  std::vector<Open> flows_;
  char quote_ = 0;
  std::size_t quote_offset_ = 0;
  bool block_scalar_ = false;
  int block_parent_ = -1;
};

// ---- bytes ----

[[noreturn]] void fail_at(const TextPlaces& places, const std::string& file, std::size_t offset,
                          const std::string& message) {
  const Place p = places.at(offset);
  throw ScenarioError(file, p.line, p.column, "", message);
}

// Names of the C0 control characters, for messages.
const char* control_name(unsigned char c) {
  static const char* const names[32] = {"NUL", "SOH", "STX", "ETX", "EOT", "ENQ", "ACK", "BEL", "BS", "TAB", "LF",
                                        "VT",  "FF",  "CR",  "SO",  "SI",  "DLE", "DC1", "DC2", "DC3", "DC4", "NAK",
                                        "SYN", "ETB", "CAN", "EM",  "SUB", "ESC", "FS",  "GS",  "RS",  "US"};
  return c < 32 ? names[c] : "DEL";
}

void check_bytes(std::string_view text, const TextPlaces& places, const std::string& file) {
  // UTF-16 and UTF-32 (which yaml-cpp would decode): said as such rather than as a bad byte.
  const auto starts = [&](std::string_view bom) { return text.substr(0, bom.size()) == bom; };
  if (starts(std::string_view("\x00\x00\xFE\xFF", 4)) || starts(std::string_view("\xFF\xFE\x00\x00", 4)))
    throw ScenarioError(file, 1, 1, "", "the file is UTF-32 (it starts with a UTF-32 byte-order mark): scenario files are UTF-8");
  if (starts("\xFE\xFF") || starts("\xFF\xFE"))
    throw ScenarioError(file, 1, 1, "", "the file is UTF-16 (it starts with a UTF-16 byte-order mark): scenario files are UTF-8");
  const std::size_t valid = engine::valid_utf8_prefix(text);
  if (valid < text.size())
    fail_at(places, file, valid,
            fmt::format("invalid UTF-8 byte 0x{:02x}: scenario files are UTF-8", static_cast<unsigned char>(text[valid])));
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\t' || c == '\n' || c == '\r') continue;
    if (c < 0x20 || c == 0x7f)
      fail_at(places, file, i,
              c == 0 ? std::string("a NUL byte (0x00): scenario files are text")
                     : fmt::format("control character 0x{:02x} ({}): scenario files are text (tab, LF and CR are the only "
                                   "control characters they may hold)",
                                   c, control_name(c)));
    // C1 controls U+0080..U+009F are C2 80..C2 9F in UTF-8 (the text is valid UTF-8 by now).
    if (c == 0xC2 && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) < 0xA0)
      fail_at(places, file, i,
              fmt::format("control character U+{:04X}: scenario files are text (tab, LF and CR are the only control "
                          "characters they may hold)",
                          static_cast<unsigned char>(text[i + 1])));
  }
  // A CR not followed by LF: yaml-cpp breaks lines at LF only.
  for (std::size_t i = text.find('\r'); i != std::string_view::npos; i = text.find('\r', i + 1)) {
    if (i + 1 < text.size() && text[i + 1] == '\n') continue;
    if (text.find('\n') == std::string_view::npos) fail_at(places, file, i, "line ends are CR only: use LF or CRLF");
    fail_at(places, file, i, "a CR (carriage return) without an LF after it: line ends are LF or CRLF");
  }
}

// ---- yaml-cpp's messages ----

// The shape of one line, for the messages about indentation.
struct LineShape {
  bool content = false;  // not blank, not only a comment
  int indent = 0;        // blanks before the first character
  bool item = false;     // starts with "- "
  int key_column = -1;   // 0-based byte column of its (first) key, after any "- "
  std::string key;       // that key as written (quotes removed)
  bool has_value = false;  // something after the key's colon (not a comment)
};

LineShape shape_of(std::string_view line) {
  LineShape s;
  std::size_t i = skip_blanks(line, 0);
  if (i == line.size() || starts_comment(line, i)) return s;
  s.content = true;
  s.indent = static_cast<int>(i);
  while (i < line.size() && is_entry(line, i)) {
    s.item = true;
    i = skip_blanks(line, i + 1);
  }
  const std::size_t node = skip_properties(line, i);
  const std::size_t colon = key_colon(line, node);
  if (colon == std::string_view::npos) return s;
  s.key_column = static_cast<int>(node);
  std::string_view key = line.substr(node, colon - node);
  while (!key.empty() && is_blank(key.back())) key.remove_suffix(1);
  if (key.size() >= 2 && (key[0] == '"' || key[0] == '\'') && key.back() == key[0]) key = key.substr(1, key.size() - 2);
  s.key = std::string(key);
  const std::size_t value = skip_blanks(line, colon + 1);
  s.has_value = value < line.size() && !starts_comment(line, value);
  return s;
}

// The nearest line above `line` that holds something, 0 when none.
int content_line_above(const TextPlaces& places, int line) {
  for (int n = line - 1; n >= 1; --n)
    if (shape_of(places.line(n)).content) return n;
  return 0;
}

// The nearest line above `line` that is indented less than `indent` and holds a key: the key a
// line at that indentation belongs to (0 when none).
int enclosing_key_line(const TextPlaces& places, int line, int indent) {
  for (int n = line - 1; n >= 1; --n) {
    const LineShape s = shape_of(places.line(n));
    if (s.content && s.indent < indent && s.key_column >= 0 && s.key_column < indent) return n;
  }
  return 0;
}

// The offset of a tab in the line's indentation (the blanks before its first character,
// including those after "- "), npos when there is none.
std::size_t tab_in_indentation(std::string_view line) {
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '\t') return i;
    if (line[i] == ' ' || is_entry(line, i)) continue;
    break;
  }
  return std::string_view::npos;
}

// "illegal map value": a "key: value" where YAML does not expect one.
std::string map_value_words(const TextPlaces& places, int line, std::size_t column0) {
  const std::string_view text = places.line(line);
  const LineShape here = shape_of(text);
  // A second "key:" after a key on the same line: "sim: a: b".
  if (here.key_column >= 0) {
    const std::size_t first_colon = key_colon(text, static_cast<std::size_t>(here.key_column));
    if (first_colon != std::string_view::npos && first_colon < column0)
      return fmt::format("a second \"key:\" on one line (after {}): a value cannot be a \"key: value\" pair; put the key on "
                         "a line of its own, or quote the value if the colon is part of the text",
                         quote(here.key));
  }
  const int above = content_line_above(places, line);
  if (above > 0) {
    const LineShape prev = shape_of(places.line(above));
    const int here_column = here.key_column >= 0 ? here.key_column : here.indent;
    // Indented under a key that has a value already: a deleted section header, or a line
    // indented too far.
    if (prev.key_column >= 0 && prev.has_value && here_column > prev.key_column)
      return fmt::format("{} is indented under {} (line {}), which already has a value: is a section header missing "
                         "above it, or is the line indented too far?",
                         here.key.empty() ? std::string("this line") : quote(here.key), quote(prev.key), above);
    // Below a line without a colon: YAML read that line as a value, and a value cannot be
    // followed by keys.
    if (prev.key_column < 0 && !prev.item && here.indent <= prev.indent)
      return fmt::format("a \"key: value\" after line {}, which has no \"key:\" (YAML reads it as text, which no key may "
                         "follow): is its colon missing?",
                         above);
  }
  std::string words = "a \"key: value\" where a list item or a section was expected: is a section header missing, or "
                      "the line mis-indented?";
  if (const int owner = enclosing_key_line(places, line, here.indent); owner > 0)
    words += fmt::format(" (it is inside {}, line {})", quote(shape_of(places.line(owner)).key), owner);
  return words;
}

// "end of map not found" and "end of sequence not found": a line that fits no collection above.
std::string end_of_block_words(const TextPlaces& places, int line, std::size_t column0) {
  const std::string_view text = places.line(line);
  const LineShape here = shape_of(text);
  if (!here.content || static_cast<int>(column0) > here.indent)
    return "more text after a complete value: quote a value that holds \", \" or \": \", or start a new line";
  // Walk up the lines above: the first one indented no more than this one says what it meets.
  for (int n = line - 1; n >= 1; --n) {
    const LineShape s = shape_of(places.line(n));
    if (!s.content || s.indent > here.indent) continue;  // deeper lines belong to what this line should close
    if (s.indent == here.indent) {
      if (s.item && !here.item) {
        std::string words = fmt::format("a key at the column of the \"- \" of the list item on line {}: start a new item "
                                        "with \"- \"",
                                        n);
        if (s.key_column >= 0)
          words += fmt::format(", or indent the key to column {} to line it up with {} if it belongs to that item",
                               places.character_column(n, s.key_column + 1), quote(s.key));
        return words;
      }
      if (here.item && !s.item)
        return fmt::format("a \"- \" list item among the keys of a map (line {} holds the key {} at this column): a section "
                           "holds either keys or list items, not both",
                           n, quote(s.key));
      break;
    }
    // s.indent < here.indent: this line is deeper than s but matched no line between.
    return fmt::format("this line's indentation (column {}) matches no line above it: line it up with the keys it belongs "
                       "with (line {} is at column {})",
                       here.indent + 1, n, s.indent + 1);
  }
  return fmt::format("this line's indentation (column {}) matches no line above it: line it up with the keys it belongs "
                     "with",
                     here.indent + 1);
}

// The text at line[i] up to a blank or a flow indicator, for naming an alias or a tag.
std::string word_at(std::string_view line, std::size_t i) {
  std::size_t end = i;
  while (end < line.size() && !is_blank(line[end]) && line[end] != ',' && line[end] != ']' && line[end] != '}') ++end;
  return std::string(line.substr(i, end - i));
}

}  // namespace

void check_scenario_text(std::string_view text, const std::string& file) {
  const TextPlaces places(text);
  check_bytes(text, places, file);
  StructureScan(text, places, file).run(text.size());
}

ScenarioError yaml_syntax_error(const YAML::Exception& e, std::string_view text, const std::string& file) {
  namespace M = YAML::ErrorMsg;
  const TextPlaces places(text);
  const bool placed = e.mark.line >= 0 && e.mark.column >= 0;
  const int line = placed ? e.mark.line + 1 : 0;
  const std::size_t column0 = placed ? static_cast<std::size_t>(e.mark.column) : 0;
  int column = placed ? places.character_column(line, e.mark.column + 1) : 0;
  const std::string_view here = places.line(line);
  const std::string& msg = e.msg;
  const auto is = [&](const char* words) { return msg == words; };
  const auto starts = [&](const char* words) { return msg.rfind(words, 0) == 0; };
  const auto error = [&](const std::string& words) { return ScenarioError(file, line, column, "", words); };
  const char* const tab = "a tab in the indentation: YAML indents with spaces";

  if (dynamic_cast<const YAML::DeepRecursion*>(&e) != nullptr)
    return error(fmt::format("nesting deeper than {} levels (lists and maps inside each other; a scenario needs at most 6)",
                             kMaxNestingLevels));
  // A tab in this line's indentation is the likeliest cause of whatever yaml-cpp says about it.
  if (const std::size_t t = tab_in_indentation(here); placed && t != std::string_view::npos) {
    column = places.character_column(line, static_cast<int>(t) + 1);
    return error(tab);
  }
  if (is(M::TAB_IN_INDENTATION)) return error(tab);
  if (is(M::MAP_VALUE)) return error(map_value_words(places, line, column0));
  if (is(M::END_OF_MAP) || is(M::END_OF_SEQ)) return error(end_of_block_words(places, line, column0));
  if (is(M::END_OF_SEQ_FLOW) || is(M::END_OF_MAP_FLOW)) {
    const bool list = is(M::END_OF_SEQ_FLOW);
    // Where the collection opened, if it is still open at the start of this line.
    StructureScan scan(text, places, file);
    scan.run(places.offset(line, 1));
    const auto open = std::find_if(scan.flows().rbegin(), scan.flows().rend(),
                                   [&](const StructureScan::Open& o) { return o.bracket == (list ? '[' : '{'); });
    if (open != scan.flows().rend()) {
      const Place p = places.at(open->offset);
      return ScenarioError(file, p.line, p.column, "",
                           list ? "this [ list is never closed: a \"]\" is missing (or a \",\" between two of its items)"
                                : "this { map is never closed: a \"}\" is missing (or a \",\" between two of its entries)");
    }
    return error(list ? "unexpected text in a [ ] list: its items are separated by \",\" and it ends with \"]\" (quote an "
                        "item that holds \": \" or \",\")"
                      : "unexpected text in a { } map: its entries are \"key: value\" separated by \",\" and it ends with "
                        "\"}\" (quote a value that holds \": \" or \",\")");
  }
  if (is(M::FLOW_END)) {
    StructureScan scan(text, places, file);
    scan.run(places.offset(line, e.mark.column + 1));
    const char close = column0 < here.size() ? here[column0] : ']';
    if (!scan.flows().empty()) {
      const Place p = places.at(scan.flows().back().offset);
      return error(fmt::format("a \"{}\" where the {} opened at line {}, column {} needs a \"{}\"", close,
                               scan.flows().back().bracket == '[' ? "[ list" : "{ map", p.line, p.column,
                               scan.flows().back().bracket == '[' ? ']' : '}'));
    }
    return error(fmt::format("a \"{}\" with no \"{}\" open before it", close, close == ']' ? '[' : '{'));
  }
  if (is(M::BLOCK_ENTRY))
    return error("a \"- \" list item where none can start: a list item begins a line of its own, under its key and "
                 "indented (inside [ ] the items are separated by \",\"); quote a value that begins with \"- \"");
  if (is(M::MAP_KEY))
    return error("a \"?\" (YAML's explicit key) where no key can start: write the key plainly, or quote a value that "
                 "begins with \"? \"");
  // yaml-cpp marks these past what it read: point at the backslash, or at the | or >.
  const auto back_to = [&](const char* chars) {
    const std::size_t at = here.substr(0, std::min(column0, here.size())).find_last_of(chars);
    if (at != std::string_view::npos) column = places.character_column(line, static_cast<int>(at) + 1);
  };
  if (starts(M::INVALID_ESCAPE) || is(M::INVALID_HEX) || starts(M::INVALID_UNICODE)) back_to("\\");
  if (is(M::ZERO_INDENT_IN_BLOCK) || is(M::CHAR_IN_BLOCK)) back_to("|>");
  if (starts(M::INVALID_ESCAPE))
    return error(fmt::format("unknown escape \"\\{}\" in a double-quoted string: write \"\\\\\" for a backslash, or use "
                             "single quotes",
                             msg.substr(std::string_view(M::INVALID_ESCAPE).size())));
  if (is(M::INVALID_HEX))
    return error("an escape \\x, \\u or \\U in a double-quoted string needs 2, 4 or 8 hexadecimal digits");
  if (starts(M::INVALID_UNICODE)) {
    std::uint64_t code = 0;
    const std::string digits = msg.substr(std::string_view(M::INVALID_UNICODE).size());
    std::from_chars(digits.data(), digits.data() + digits.size(), code);
    return error(fmt::format("the escape gives U+{:04X}, which is not a character (a surrogate half, or beyond U+10FFFF)",
                             code));
  }
  if (is(M::UNKNOWN_TOKEN)) {
    const char c = column0 < here.size() ? here[column0] : '?';
    return error(fmt::format("a value cannot begin with \"{}\" (YAML reserves it): quote the value", c));
  }
  if (is(M::DOC_IN_SCALAR))
    return error("\"---\" or \"...\" at the start of a line inside a quoted string ends the document: indent the line");
  if (is(M::EOF_IN_SCALAR)) return error("the file ends inside a quoted string: its closing quote is missing");
  if (is(M::CHAR_IN_SCALAR)) return error("a character that cannot be in an unquoted value here: quote the value");
  if (is(M::MULTIPLE_ANCHORS)) return error("two anchors (&name) on one value: give it one");
  if (is(M::MULTIPLE_TAGS)) return error("two tags (!tag) on one value: scenario files need no tags");
  if (is(M::MULTIPLE_ALIASES) || is(M::ALIAS_CONTENT))
    return error("an alias (*name) stands for the value it names and stands alone: no anchor, tag or other value with it");
  if (is(M::ALIAS_NOT_FOUND))
    return error("a \"*\" with no name after it: an alias is *name (quote a value that begins with \"*\")");
  if (is(M::ANCHOR_NOT_FOUND))
    return error("an \"&\" with no name after it: an anchor is &name (quote a value that begins with \"&\")");
  if (is(M::CHAR_IN_ALIAS) || is(M::CHAR_IN_ANCHOR))
    return error("a character an anchor or alias name cannot hold (letters, digits, \"-\" and \"_\" are safe)");
  if (is(M::UNKNOWN_ANCHOR))
    return error(fmt::format("{} names no anchor: an alias *name stands for a value marked &name earlier in the file",
                             column0 < here.size() ? word_at(here, column0) : std::string("the alias")));
  if (is(M::AMBIGUOUS_ANCHOR)) return error("one alias for several values: an anchor name marks one value");
  if (is(M::CHAR_IN_TAG_HANDLE) || is(M::TAG_WITH_NO_SUFFIX) || is(M::END_OF_VERBATIM_TAG) || is(M::INVALID_TAG))
    return error("a malformed tag (a word that begins with \"!\"): scenario files need no tags; quote a value that begins "
                 "with \"!\"");
  if (is(M::ZERO_INDENT_IN_BLOCK))
    return error("\"|0\" or \">0\": a block scalar's indentation indicator is a digit from 1 to 9");
  if (is(M::CHAR_IN_BLOCK))
    return error("after \"|\" or \">\" only an indentation digit (1 to 9), \"+\" or \"-\", and a comment may follow on the "
                 "line");
  if (is(M::YAML_DIRECTIVE_ARGS) || starts(M::YAML_VERSION) || is(M::YAML_MAJOR_VERSION) ||
      is(M::REPEATED_YAML_DIRECTIVE))
    return error(fmt::format("a %YAML directive YAML does not accept ({}): scenario files need none; remove the line", msg));
  if (is(M::TAG_DIRECTIVE_ARGS) || is(M::REPEATED_TAG_DIRECTIVE))
    return error(fmt::format("a %TAG directive YAML does not accept ({}): scenario files need none; remove the line", msg));
  // Anything else yaml-cpp may say: its own words, marked as YAML's.
  return error("not valid YAML: " + engine::printable(msg));
}

}  // namespace ftasim::scenario
