// Tests of the text checks before yaml-cpp and of yaml-cpp's syntax errors in plain words: one mutant file per class.
#include "tools/scenario/yaml_text.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "tests/tools/scenario/scenario_error_text.h"
#include "tools/scenario/scenario_loader.h"

namespace ftasim::scenario {
namespace {

using namespace std::string_literals;

using testing::error_of;

const std::string kHead = "format: ftasim/1\n";

// Each mutant and the one line it must give.
void expect_all(const std::vector<std::pair<std::string, std::string>>& cases) {
  for (const auto& [text, message] : cases) EXPECT_EQ(error_of(text), message) << "for the file:\n" << text;
}

TEST(TextPlaces, LinesAndCharacterColumns) {
  const std::string text = "\xEF\xBB\xBF" "ab\ncé d\r\n\nlast";
  const TextPlaces places(text);
  EXPECT_EQ(places.line_count(), 4);
  EXPECT_EQ(places.line(1), "ab");  // without the byte-order mark
  EXPECT_EQ(places.line(2), "cé d");  // without CR LF
  EXPECT_EQ(places.line(3), "");
  EXPECT_EQ(places.line(4), "last");
  EXPECT_EQ(places.at(3).line, 1);
  EXPECT_EQ(places.at(3).column, 1);  // "a": the mark takes no column
  EXPECT_EQ(places.at(text.find('d')).line, 2);
  EXPECT_EQ(places.at(text.find('d')).column, 4);  // c, é (two bytes), blank, d
  EXPECT_EQ(places.character_column(2, 5), 4);     // yaml-cpp's byte column 5 is "d"
  EXPECT_EQ(places.character_column(1, 2), 2);     // line 1's byte columns start after the mark
  EXPECT_EQ(places.offset(4, 1), text.find("last"));
}

// ---- bytes ----

TEST(ScenarioText, NotUtf8) {
  expect_all({
      {kHead + "name: \xff\n", "x.yaml:2:7: invalid UTF-8 byte 0xff: scenario files are UTF-8"},
      {kHead + "name: café \xe9t\xe9\n", "x.yaml:2:12: invalid UTF-8 byte 0xe9: scenario files are UTF-8"},  // Latin-1
      {kHead + "name: \xc0\xaf\n", "x.yaml:2:7: invalid UTF-8 byte 0xc0: scenario files are UTF-8"},  // overlong "/"
      {kHead + "name: \xed\xa0\x80\n", "x.yaml:2:7: invalid UTF-8 byte 0xed: scenario files are UTF-8"},  // a surrogate
      {kHead + "name: ok\n# \xf4\x90\x80\x80 beyond U+10FFFF\n", "x.yaml:3:3: invalid UTF-8 byte 0xf4: scenario files are UTF-8"},
      {"\xff\xfe" "f\0o\0"s, "x.yaml:1:1: the file is UTF-16 (it starts with a UTF-16 byte-order mark): scenario files are UTF-8"},
      {"\xfe\xff\0f"s, "x.yaml:1:1: the file is UTF-16 (it starts with a UTF-16 byte-order mark): scenario files are UTF-8"},
      {"\xff\xfe\0\0f\0\0\0"s,
       "x.yaml:1:1: the file is UTF-32 (it starts with a UTF-32 byte-order mark): scenario files are UTF-8"},
  });
}

TEST(ScenarioText, ControlCharacters) {
  const std::string allowed = " (tab, LF and CR are the only control characters they may hold)";
  expect_all({
      {kHead + "name: a\0b\n"s, "x.yaml:2:8: a NUL byte (0x00): scenario files are text"},
      {kHead + "name: \"a\0b\"\n"s, "x.yaml:2:9: a NUL byte (0x00): scenario files are text"},
      {"\0"s, "x.yaml:1:1: a NUL byte (0x00): scenario files are text"},
      {kHead + "name: a\x1b[31mred\n", "x.yaml:2:8: control character 0x1b (ESC): scenario files are text" + allowed},
      {kHead + "name: a\x07\n", "x.yaml:2:8: control character 0x07 (BEL): scenario files are text" + allowed},
      {kHead + "name: éé\x7f\n", "x.yaml:2:9: control character 0x7f (DEL): scenario files are text" + allowed},
      {kHead + "name: a\xc2\x85z\n", "x.yaml:2:8: control character U+0085: scenario files are text" + allowed},
      {kHead + "name: a\xc2\x9b" "31m\n", "x.yaml:2:8: control character U+009B: scenario files are text" + allowed},
  });
  // Tab, LF and CR LF are text; so are other characters beyond ASCII.
  EXPECT_EQ(parse_scenario(kHead + "name: a\tb\r\ndescription: \xc2\xa0μ\xe2\x80\x94\xf0\x9f\x9a\x81\n", "x.yaml").name,
            "a\tb");
}

TEST(ScenarioText, LineEnds) {
  expect_all({
      {"format: ftasim/1\rname: x\r", "x.yaml:1:17: line ends are CR only: use LF or CRLF"},
      {"format: ftasim/1\r", "x.yaml:1:17: line ends are CR only: use LF or CRLF"},
      {kHead + "name: a\rb\n", "x.yaml:2:8: a CR (carriage return) without an LF after it: line ends are LF or CRLF"},
  });
  EXPECT_EQ(parse_scenario("format: ftasim/1\r\nname: x\r\nsim: {duration_s: 2}\r\n", "x.yaml").sim.duration_s, 2.0);
  EXPECT_EQ(error_of("format: ftasim/1\r\nsim: {duration_s: x}\r\n"),
            "x.yaml:2:7: sim.duration_s: expected a positive number, got \"x\"");
}

TEST(ScenarioText, AUtf8ByteOrderMarkIsAccepted) {
  const Scenario s = parse_scenario("\xEF\xBB\xBF" + kHead + "name: x\n", "x.yaml");
  EXPECT_EQ(s.name, "x");
  // Columns on line 1 start after it, as in an editor.
  EXPECT_EQ(error_of("\xEF\xBB\xBF" "format: ftasim/2\n"), "x.yaml:1:1: format: expected \"ftasim/1\", got \"ftasim/2\"");
  EXPECT_EQ(error_of("\xEF\xBB\xBF" "sim: {}\n"), "x.yaml:1:1: format: required key is missing");
  EXPECT_EQ(error_of("\xEF\xBB\xBF"), "x.yaml: the file is empty (it must at least say format: ftasim/1)");
}

TEST(ScenarioText, ColumnsCountCharactersNotBytes) {
  // "ü" is two bytes: yaml-cpp's mark says column 19, an editor 18.
  EXPECT_EQ(error_of(kHead + "sim: {seed: \"ü\", duration_s: x}\n"),
            "x.yaml:2:18: sim.duration_s: expected a positive number, got \"x\"");
  EXPECT_EQ(error_of(kHead + "name: éé x: 2\n").substr(0, 12), "x.yaml:2:11:");
}

// ---- nesting and quotes ----

TEST(ScenarioText, NestingDeeperThanTheLimit) {
  const std::string deep = "nesting deeper than 64 levels (lists and maps inside each other; a scenario needs at most 6)";
  // The top-level map and 63 lists are 64 levels: a scenario's own error, not the nesting.
  EXPECT_EQ(error_of(kHead + "sim: " + std::string(63, '[') + std::string(63, ']') + "\n"),
            "x.yaml:2:1: sim: expected a map, got a list");
  // One more, and at the bracket that goes too deep; far more (yaml-cpp's "bad file" and its
  // recursion) the same.
  EXPECT_EQ(error_of(kHead + "sim: " + std::string(64, '[') + std::string(64, ']') + "\n"), "x.yaml:2:69: " + deep);
  EXPECT_EQ(error_of(kHead + "sim: " + std::string(100000, '[') + "\n"), "x.yaml:2:69: " + deep);
  std::string maps = kHead + "sim: ";
  for (int i = 0; i < 70; ++i) maps += "{a: ";
  EXPECT_EQ(error_of(maps + "1" + std::string(70, '}') + "\n"), "x.yaml:2:258: " + deep);
  // Block nesting, by indentation: 64 keys each under the one above.
  std::string block = kHead;
  for (int i = 0; i < 64; ++i) block += std::string(static_cast<std::size_t>(i), ' ') + "k:\n";
  EXPECT_EQ(error_of(block + std::string(64, ' ') + "v: 1\n"), "x.yaml:66:65: " + deep);
  EXPECT_EQ(error_of(kHead + "sim:\n  " + [] {
              std::string s;
              for (int i = 0; i < 64; ++i) s += "- ";
              return s;
            }() + "x\n"),
            "x.yaml:3:129: " + deep);
  // Brackets in quotes, comments and block scalars do not nest.
  EXPECT_EQ(parse_scenario(kHead + "name: \"" + std::string(100, '[') + "\"  # " + std::string(100, '{') +
                               "\ndescription: |\n  " + std::string(100, '[') + "\n  '\n",
                           "x.yaml")
                .description,
            std::string(100, '[') + "\n'\n");
}

TEST(ScenarioText, DeepRecursionFromYamlCppIsTranslatedToo) {
  // Should a structure get past the scan, yaml-cpp's own guard says "bad file": the same words.
  const std::string text = "a: " + std::string(1000, '[');
  try {
    YAML::Load(text);
    FAIL() << "yaml-cpp took it";
  } catch (const YAML::Exception& e) {
    EXPECT_EQ(e.msg, "bad file");
    EXPECT_EQ(std::string(yaml_syntax_error(e, text, "x.yaml").message),
              "nesting deeper than 64 levels (lists and maps inside each other; a scenario needs at most 6)");
  }
}

TEST(ScenarioText, AQuoteNeverClosed) {
  // yaml-cpp would take the rest of the file into the name: sim would be silently lost.
  const std::string never = ": a quoted string that is never closed: its closing ";
  expect_all({
      {kHead + "name: \"abc\nsim: {duration_s: 2}\n",
       "x.yaml:2:7" + never + "\" is missing (YAML would take the rest of the file into it)"},
      {kHead + "name: 'it''s\n", "x.yaml:2:7" + never + "' is missing (YAML would take the rest of the file into it)"},
      {kHead + "name: \"a\\\"\n", "x.yaml:2:7" + never + "\" is missing (YAML would take the rest of the file into it)"},
      {kHead + "sim: [a, \"b]\n", "x.yaml:2:10" + never + "\" is missing (YAML would take the rest of the file into it)"},
  });
  // Closed on a later line, or an apostrophe inside a word, or in a comment: fine.
  EXPECT_EQ(parse_scenario(kHead + "name: \"a\n  b\"\n", "x.yaml").name, "a b");
  EXPECT_EQ(parse_scenario(kHead + "name: it's\ndescription: a # \"b\n", "x.yaml").name, "it's");
}

// ---- yaml-cpp's messages ----

TEST(ScenarioSyntax, TabsInTheIndentation) {
  const std::string tab = "a tab in the indentation: YAML indents with spaces";
  expect_all({
      {kHead + "sim:\n\tduration_s: 2\n", "x.yaml:3:1: " + tab},          // yaml-cpp: illegal map value
      {kHead + "sim:\n  duration_s: 2\n\tseed: 3\n", "x.yaml:4:1: " + tab},  // illegal tab when looking for indentation
      {kHead + "sim:\n \tduration_s: 2\n", "x.yaml:3:2: " + tab},
      {kHead + "initial:\n  -\tlevel: 0\n", "x.yaml:3:4: " + tab},
      {kHead + "initial:\n\t- level: 0\n", "x.yaml:3:1: " + tab},  // illegal block entry
      {"\tformat: ftasim/1\n", "x.yaml:1:1: " + tab},
      {kHead + "sim:\n  duration_s: 2\n\t\n", "x.yaml:4:1: " + tab},  // a line of nothing but a tab
  });
  // A tab between a key and its value is no indentation.
  EXPECT_EQ(parse_scenario(kHead + "sim:\n  duration_s:\t2\n", "x.yaml").sim.duration_s, 2.0);
}

TEST(ScenarioSyntax, KeyValueWhereNoneFits) {
  expect_all({
      // A deleted section header: the keys of sim now hang under format's value.
      {kHead + "  duration_s: 2\n",
       "x.yaml:2:13: \"duration_s\" is indented under \"format\" (line 1), which already has a value: is a section header "
       "missing above it, or is the line indented too far?"},
      {kHead + " name: 2\n",
       "x.yaml:2:6: \"name\" is indented under \"format\" (line 1), which already has a value: is a section header missing "
       "above it, or is the line indented too far?"},
      {kHead + "initial:\n  - level: 0\n      position_m: [0, 0, 1]\n",
       "x.yaml:4:17: \"position_m\" is indented under \"level\" (line 3), which already has a value: is a section header "
       "missing above it, or is the line indented too far?"},
      {kHead + "sim:\n  duration_s: 2\n   seed: 3\n",
       "x.yaml:4:8: \"seed\" is indented under \"duration_s\" (line 3), which already has a value: is a section header "
       "missing above it, or is the line indented too far?"},
      // Two keys on one line.
      {kHead + "sim: duration_s: 2\n",
       "x.yaml:2:16: a second \"key:\" on one line (after \"sim\"): a value cannot be a \"key: value\" pair; put the key on "
       "a line of its own, or quote the value if the colon is part of the text"},
      // A colon left out on the line above.
      {kHead + "sim:\n  duration_s 2\n  seed: 3\n",
       "x.yaml:4:7: a \"key: value\" after line 3, which has no \"key:\" (YAML reads it as text, which no key may follow): "
       "is its colon missing?"},
      {kHead + "sim: [a]: b\n",
       "x.yaml:2:9: a second \"key:\" on one line (after \"sim\"): a value cannot be a \"key: value\" pair; put the key "
       "on a line of its own, or quote the value if the colon is part of the text"},
  });
}

TEST(ScenarioSyntax, LinesThatFitNoSectionAbove) {
  expect_all({
      {kHead + "initial:\n  - level: 0\n  position_m: [0, 0, 1]\n",
       "x.yaml:4:3: a key at the column of the \"- \" of the list item on line 3: start a new item with \"- \", or indent "
       "the key to column 5 to line it up with \"level\" if it belongs to that item"},
      {kHead + "sim:\n  duration_s: 2\n  seed: 3\n outputs: {}\n",
       "x.yaml:5:2: this line's indentation (column 2) matches no line above it: line it up with the keys it belongs with "
       "(line 2 is at column 1)"},
      {kHead + "sim:\n  duration_s: 2\n  - 3\n",
       "x.yaml:4:3: a \"- \" list item among the keys of a map (line 3 holds the key \"duration_s\" at this column): a "
       "section holds either keys or list items, not both"},
      {kHead + "- a\n",
       "x.yaml:2:1: a \"- \" list item among the keys of a map (line 1 holds the key \"format\" at this column): a section "
       "holds either keys or list items, not both"},
      {kHead + "sim: [a, b], c\n",
       "x.yaml:2:12: more text after a complete value: quote a value that holds \", \" or \": \", or start a new line"},
  });
}

TEST(ScenarioSyntax, FlowCollections) {
  expect_all({
      {kHead + "sim: [1, 2\nx: 3\n",
       "x.yaml:2:6: this [ list is never closed: a \"]\" is missing (or a \",\" between two of its items)"},
      {kHead + "initial:\n  - {level: 0, position_m: [0, 0, 1]\n",
       "x.yaml:3:5: this { map is never closed: a \"}\" is missing (or a \",\" between two of its entries)"},
      {kHead + "sim: [a: b: c]\n",
       "x.yaml:2:11: unexpected text in a [ ] list: its items are separated by \",\" and it ends with \"]\" (quote an item "
       "that holds \": \" or \",\")"},
      {kHead + "sim: ]\n", "x.yaml:2:6: a \"]\" with no \"[\" open before it"},
      {kHead + "sim: {a: b}}\n", "x.yaml:2:12: a \"}\" with no \"{\" open before it"},
      {kHead + "sim: {a: [b}\n", "x.yaml:2:12: a \"}\" where the [ list opened at line 2, column 10 needs a \"]\""},
  });
}

TEST(ScenarioSyntax, ListItemsWhereNoneCanStart) {
  const std::string words =
      "a \"- \" list item where none can start: a list item begins a line of its own, under its key and indented (inside "
      "[ ] the items are separated by \",\"); quote a value that begins with \"- \"";
  expect_all({
      {kHead + "sim: - a\n", "x.yaml:2:6: " + words},
      {kHead + "sim: [a, - b]\n", "x.yaml:2:10: " + words},
  });
}

TEST(ScenarioSyntax, QuotedStrings) {
  expect_all({
      {kHead + "name: \"C:\\qtemp\"\n",
       "x.yaml:2:10: unknown escape \"\\q\" in a double-quoted string: write \"\\\\\" for a backslash, or use single quotes"},
      {kHead + "name: \"a\\xZZ\"\n",
       "x.yaml:2:9: an escape \\x, \\u or \\U in a double-quoted string needs 2, 4 or 8 hexadecimal digits"},
      {kHead + "name: \"\\uD800\"\n",
       "x.yaml:2:8: the escape gives U+D800, which is not a character (a surrogate half, or beyond U+10FFFF)"},
      {kHead + "name: \"\\U0011FFFF\"\n",
       "x.yaml:2:8: the escape gives U+11FFFF, which is not a character (a surrogate half, or beyond U+10FFFF)"},
      {kHead + "name: 'a\n---\nb'\n",
       "x.yaml:3:1: \"---\" or \"...\" at the start of a line inside a quoted string ends the document: indent the line"},
  });
}

TEST(ScenarioSyntax, AnchorsAliasesTagsAndReservedCharacters) {
  expect_all({
      {kHead + "sim: *foo\n", "x.yaml:2:6: *foo names no anchor: an alias *name stands for a value marked &name earlier in "
                              "the file"},
      {kHead + "sim: &a &b {}\n", "x.yaml:2:9: two anchors (&name) on one value: give it one"},
      {kHead + "sim: !a !b {}\n", "x.yaml:2:9: two tags (!tag) on one value: scenario files need no tags"},
      {kHead + "sim: *\n", "x.yaml:2:7: a \"*\" with no name after it: an alias is *name (quote a value that begins with "
                           "\"*\")"},
      {kHead + "sim: & {}\n", "x.yaml:2:7: an \"&\" with no name after it: an anchor is &name (quote a value that begins "
                              "with \"&\")"},
      {kHead + "sim: !<x {}\n", "x.yaml:2:9: a malformed tag (a word that begins with \"!\"): scenario files need no tags; "
                                "quote a value that begins with \"!\""},
      {kHead + "sim: !a!\n", "x.yaml:2:9: a malformed tag (a word that begins with \"!\"): scenario files need no tags; "
                             "quote a value that begins with \"!\""},
      {kHead + "name: @home\n", "x.yaml:2:7: a value cannot begin with \"@\" (YAML reserves it): quote the value"},
      {kHead + "name: `x`\n", "x.yaml:2:7: a value cannot begin with \"`\" (YAML reserves it): quote the value"},
  });
  // Anchors and aliases that resolve are fine.
  EXPECT_EQ(parse_scenario(kHead + "name: &n x\ndescription: *n\n", "x.yaml").description, "x");
}

TEST(ScenarioSyntax, BlockScalarsAndDirectives) {
  expect_all({
      {kHead + "description: |0\n  x\n",
       "x.yaml:2:14: \"|0\" or \">0\": a block scalar's indentation indicator is a digit from 1 to 9"},
      {kHead + "description: |x\n  x\n",
       "x.yaml:2:14: after \"|\" or \">\" only an indentation digit (1 to 9), \"+\" or \"-\", and a comment may follow on "
       "the line"},
      {"%YAML 2.0\n---\n" + kHead,
       "x.yaml:1:1: a %YAML directive YAML does not accept (YAML major version too large): scenario files need none; "
       "remove the line"},
      {"%YAML 1.2\n%YAML 1.2\n---\n" + kHead,
       "x.yaml:2:1: a %YAML directive YAML does not accept (repeated YAML directive): scenario files need none; remove "
       "the line"},
      {"%YAML\n---\n" + kHead,
       "x.yaml:1:1: a %YAML directive YAML does not accept (YAML directives must have exactly one argument): scenario "
       "files need none; remove the line"},
      {"%YAML 1.x\n---\n" + kHead,
       "x.yaml:1:1: a %YAML directive YAML does not accept (bad YAML version: 1.x): scenario files need none; remove the "
       "line"},
      {"%TAG !a! tag:x\n%TAG !a! tag:y\n---\n" + kHead,
       "x.yaml:2:1: a %TAG directive YAML does not accept (repeated TAG directive): scenario files need none; remove the "
       "line"},
      {"%TAG !a!\n---\n" + kHead,
       "x.yaml:1:1: a %TAG directive YAML does not accept (TAG directives must have exactly two arguments): scenario files "
       "need none; remove the line"},
  });
}

TEST(ScenarioSyntax, EveryParserMessageHasProjectWords) {
  // yaml-cpp 0.7's parser messages (YAML::ErrorMsg); some no file reaches with this yaml-cpp
  // (it takes an unclosed quote to the end of the file without EOF_IN_SCALAR, for one), so
  // they are given here as the parser would throw them, on line 2 of a file.
  namespace M = YAML::ErrorMsg;
  const std::string text = kHead + "sim: x\n";
  const YAML::Mark mark = [] {
    YAML::Mark m;
    m.line = 1;
    m.column = 5;
    return m;
  }();
  for (const std::string& msg :
       {std::string(M::YAML_DIRECTIVE_ARGS), std::string(M::YAML_VERSION) + "1.x", std::string(M::YAML_MAJOR_VERSION),
        std::string(M::REPEATED_YAML_DIRECTIVE), std::string(M::TAG_DIRECTIVE_ARGS), std::string(M::REPEATED_TAG_DIRECTIVE),
        std::string(M::CHAR_IN_TAG_HANDLE), std::string(M::TAG_WITH_NO_SUFFIX), std::string(M::END_OF_VERBATIM_TAG),
        std::string(M::END_OF_MAP), std::string(M::END_OF_MAP_FLOW), std::string(M::END_OF_SEQ),
        std::string(M::END_OF_SEQ_FLOW), std::string(M::MULTIPLE_TAGS), std::string(M::MULTIPLE_ANCHORS),
        std::string(M::MULTIPLE_ALIASES), std::string(M::ALIAS_CONTENT), std::string(M::INVALID_HEX),
        std::string(M::INVALID_UNICODE) + "55296", std::string(M::INVALID_ESCAPE) + "q", std::string(M::UNKNOWN_TOKEN),
        std::string(M::DOC_IN_SCALAR), std::string(M::EOF_IN_SCALAR), std::string(M::CHAR_IN_SCALAR),
        std::string(M::TAB_IN_INDENTATION), std::string(M::FLOW_END), std::string(M::BLOCK_ENTRY), std::string(M::MAP_KEY),
        std::string(M::MAP_VALUE), std::string(M::ALIAS_NOT_FOUND), std::string(M::ANCHOR_NOT_FOUND),
        std::string(M::CHAR_IN_ALIAS), std::string(M::CHAR_IN_ANCHOR), std::string(M::ZERO_INDENT_IN_BLOCK),
        std::string(M::CHAR_IN_BLOCK), std::string(M::AMBIGUOUS_ANCHOR), std::string(M::UNKNOWN_ANCHOR),
        std::string(M::INVALID_TAG)}) {
    SCOPED_TRACE(msg);
    const ScenarioError e = yaml_syntax_error(YAML::ParserException(mark, msg), text, "x.yaml");
    EXPECT_EQ(e.line, 2);
    EXPECT_GE(e.column, 1);
    EXPECT_EQ(e.path, "");
    EXPECT_NE(e.message.rfind("not valid YAML", 0), 0u) << e.message;  // a wording of its own
    EXPECT_EQ(e.message.find('\n'), std::string::npos);
  }
  // Anything else keeps yaml-cpp's words, printable and marked as YAML's.
  EXPECT_EQ(yaml_syntax_error(YAML::ParserException(mark, "something new\x1b"), text, "x.yaml").message,
            "not valid YAML: something new\\x1b");
}

}  // namespace
}  // namespace ftasim::scenario
