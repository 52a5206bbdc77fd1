// Tests of the strict YAML reading utilities: typed reads, places, duplicate and unknown keys.
#include "tools/scenario/yaml_reader.h"

#include <gtest/gtest.h>

#include <string>

namespace ftasim::scenario {
namespace {

// The value of the single key `v` in `text`, as a map entry of file "f.yaml".
Value value_of(const std::string& text) {
  const YAML::Node root = YAML::Load(text);  // a Node handle keeps its document alive
  MapReader map(Value(root, "", "f.yaml", place_of(root)));
  return map.require("v");
}

template <class F>
std::string error_of(F&& read) {
  try {
    read();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScenarioError, FormatsTheLocation) {
  EXPECT_STREQ(ScenarioError("a.yaml", 12, 5, "sim.seed", "bad").what(), "a.yaml:12:5: sim.seed: bad");
  EXPECT_STREQ(ScenarioError("a.yaml", 0, 0, "sim.seed", "bad").what(), "a.yaml: sim.seed: bad");
  EXPECT_STREQ(ScenarioError("a.yaml", 3, 1, "", "bad").what(), "a.yaml:3:1: bad");
  EXPECT_STREQ(ScenarioError("a.yaml", 0, 0, "", "bad").what(), "a.yaml: bad");
}

TEST(YamlReader, PlacesAreOneBased) {
  const YAML::Node node = YAML::Load("a: 1\nb:\n  c: 2\n");
  const Place p = place_of(node["b"]["c"]);
  EXPECT_EQ(p.line, 3);
  EXPECT_EQ(p.column, 6);
  EXPECT_EQ(place_of(YAML::Node()).line, 0);
}

TEST(YamlReader, NumbersInEveryDecimalSpelling) {
  EXPECT_EQ(value_of("v: 1").number(), 1.0);
  EXPECT_EQ(value_of("v: -2.5").number(), -2.5);
  EXPECT_EQ(value_of("v: +3").number(), 3.0);
  EXPECT_EQ(value_of("v: .5").number(), 0.5);
  EXPECT_EQ(value_of("v: 5.").number(), 5.0);
  EXPECT_EQ(value_of("v: 1.716e-6").number(), 1.716e-6);
  EXPECT_EQ(value_of("v: 2E+3").number(), 2000.0);
  EXPECT_EQ(value_of("v: 0.30000000000000004").number(), 0.1 + 0.2);
}

TEST(YamlReader, NotNumbers) {
  EXPECT_EQ(error_of([] { value_of("v: 0x10").number(); }), "f.yaml:1:1: v: expected a number, got 0x10");
  EXPECT_EQ(error_of([] { value_of("v: 1_000").number(); }), "f.yaml:1:1: v: expected a number, got 1_000");
  EXPECT_EQ(error_of([] { value_of("v: 1e").number(); }), "f.yaml:1:1: v: expected a number, got 1e");
  EXPECT_EQ(error_of([] { value_of("v: false").number(); }), "f.yaml:1:1: v: expected a number, got false");
  EXPECT_EQ(error_of([] { value_of("v: '1.5'").number(); }), "f.yaml:1:1: v: expected a number, got \"1.5\" "
                                                              "(a quoted string: write the number without quotes)");
  EXPECT_EQ(error_of([] { value_of("v: !!float 1.5").number(); }), "f.yaml:1:1: v: expected a number, got \"1.5\" "
                                                                   "(tagged !!float: write the number without a tag)");
  EXPECT_EQ(error_of([] { value_of("v: !!int 2").integer(0, 5); }), "f.yaml:1:1: v: expected an integer, got \"2\" "
                                                                    "(tagged !!int: write the number without a tag)");
  EXPECT_EQ(error_of([] { value_of("v: -.inf").number(); }), "f.yaml:1:1: v: expected a number, got -.inf (numbers must be finite)");
  EXPECT_EQ(error_of([] { value_of("v: {a: 1}").number(); }), "f.yaml:1:1: v: expected a number, got a map");
}

TEST(YamlReader, NumberRules) {
  EXPECT_EQ(value_of("v: 0").number(NumberRule::NonNegative), 0.0);
  EXPECT_EQ(value_of("v: 1").number(NumberRule::Fraction), 1.0);
  EXPECT_EQ(error_of([] { value_of("v: -0.0").number(NumberRule::Positive); }),
            "f.yaml:1:1: v: expected a positive number, got -0.0");
  EXPECT_EQ(error_of([] { value_of("v: -1e-9").number(NumberRule::NonNegative); }),
            "f.yaml:1:1: v: expected a non-negative number, got -1e-9");
  EXPECT_EQ(error_of([] { value_of("v: 1.0000001").number(NumberRule::Fraction); }),
            "f.yaml:1:1: v: expected a number greater than 0 and at most 1, got 1.0000001");
}

TEST(YamlReader, NumbersInARange) {
  const Range edge{0.01, 100.0, "m"};
  EXPECT_EQ(value_of("v: 0.01").number_in(edge), 0.01);
  EXPECT_EQ(value_of("v: 100").number_in(edge), 100.0);
  EXPECT_EQ(error_of([&] { value_of("v: 1e300").number_in(edge); }), "f.yaml:1:1: v: expected a number from 0.01 to 100 m, got 1e300");
  EXPECT_EQ(error_of([&] { value_of("v: 1e-300").number_in(edge); }),
            "f.yaml:1:1: v: expected a number from 0.01 to 100 m, got 1e-300");
  EXPECT_EQ(error_of([&] { value_of("v: x").number_in(edge); }), "f.yaml:1:1: v: expected a number from 0.01 to 100 m, got \"x\"");
  const Range mass{0.0, 1e4, "kg", true};
  EXPECT_EQ(error_of([&] { value_of("v: 0").number_in(mass); }),
            "f.yaml:1:1: v: expected a number greater than 0 and at most 10000 kg, got 0");
  EXPECT_EQ(value_of("v: 5e-324").number_in(mass), 5e-324);
  EXPECT_EQ(error_of([&] { value_of("v: [1, 2e3]").numbers<2>(Range{0.0, 1.0}); }),
            "f.yaml:1:8: v[1]: expected a number from 0 to 1, got 2e3");
}

TEST(YamlReader, BoundsAreWrittenShort) {
  EXPECT_EQ(bound_text(0.01), "0.01");
  EXPECT_EQ(bound_text(100), "100");
  EXPECT_EQ(bound_text(1e4), "10000");
  EXPECT_EQ(bound_text(1e5), "100000");
  EXPECT_EQ(bound_text(1e6), "1e6");
  EXPECT_EQ(bound_text(1e-12), "1e-12");
  EXPECT_EQ(bound_text(1e13), "1e13");
  EXPECT_EQ(bound_text(-36000), "-36000");
  EXPECT_EQ(bound_text(0.0001), "0.0001");
  EXPECT_EQ(bound_text(0.1 + 0.2), "0.30000000000000004");  // never rounded
}

TEST(YamlReader, Integers) {
  EXPECT_EQ(value_of("v: 7").integer(0, 10), 7);
  EXPECT_EQ(value_of("v: +7").integer(0, 10), 7);
  EXPECT_EQ(value_of("v: -7").integer(-10, 10), -7);
  EXPECT_EQ(error_of([] { value_of("v: 7").integer(0, 5, "why"); }), "f.yaml:1:1: v: expected an integer from 0 to 5 (why), got 7");
  EXPECT_EQ(error_of([] { value_of("v: 7").integer(3, 3); }), "f.yaml:1:1: v: expected 3, got 7");
  EXPECT_EQ(error_of([] { value_of("v: 7.0").integer(0, 10); }), "f.yaml:1:1: v: expected an integer, got 7.0");
  EXPECT_EQ(error_of([] { value_of("v: seven").integer(0, 10); }), "f.yaml:1:1: v: expected an integer, got \"seven\"");
}

TEST(YamlReader, SeedsAreDecimalDigitsUpToTwoToTheSixtyFourMinusOne) {
  EXPECT_EQ(parse_seed_text("0"), 0u);
  EXPECT_EQ(parse_seed_text("007"), 7u);
  EXPECT_EQ(parse_seed_text("18446744073709551615"), 18446744073709551615u);
  for (const char* bad : {"", "0x10", "abc", "-1", "-0", "+5", "1e3", "1.0", "18446744073709551616",
                          "99999999999999999999999", " 5", "5 ", "١"})
    EXPECT_EQ(parse_seed_text(bad), std::nullopt) << bad;
  EXPECT_EQ(seed_error_message("-1"), "expected an integer from 0 to 18446744073709551615, got -1");
  EXPECT_EQ(seed_error_message("1e3"), "expected an integer from 0 to 18446744073709551615, got 1e3");
  EXPECT_EQ(seed_error_message("0x10"), "expected an integer from 0 to 18446744073709551615, got 0x10");
  EXPECT_EQ(seed_error_message("abc"), "expected an integer from 0 to 18446744073709551615, got \"abc\"");
  EXPECT_EQ(seed_error_message("18446744073709551616"),
            "expected an integer from 0 to 18446744073709551615, got 18446744073709551616");
}

TEST(YamlReader, SimSeedAndTheFreeFunctionAgree) {
  // The --seed flag reads its text with parse_seed_text: the same numbers, the same refusals,
  // the same words as a seed in a file.
  for (const std::string text : {"0", "007", "18446744073709551615", "0x10", "abc", "-1", "-0", "+5", "1e3", "2.0",
                                 "18446744073709551616", "true", ".inf"}) {
    SCOPED_TRACE(text);
    const std::optional<std::uint64_t> free = parse_seed_text(text);
    const std::string error = error_of([&] { value_of("v: " + text).seed(); });
    if (free) {
      EXPECT_EQ(value_of("v: " + text).seed(), *free);
      EXPECT_EQ(error, "(no error)");
    } else {
      EXPECT_EQ(error, "f.yaml:1:1: v: " + seed_error_message(text));
    }
  }
  EXPECT_EQ(error_of([] { value_of("v: '12'").seed(); }),
            "f.yaml:1:1: v: expected an integer from 0 to 18446744073709551615, got \"12\" "
            "(a quoted string: write the number without quotes)");
  EXPECT_EQ(error_of([] { value_of("v: [1]").seed(); }),
            "f.yaml:1:1: v: expected an integer from 0 to 18446744073709551615, got a list");
}

TEST(YamlReader, TextAndChoices) {
  EXPECT_EQ(value_of("v: hello world").text(), "hello world");
  EXPECT_EQ(value_of("v: 12").text(), "12");
  EXPECT_EQ(value_of("v: ''").text(), "");
  EXPECT_EQ(error_of([] { value_of("v: ''").text(true); }), "f.yaml:1:1: v: expected a non-empty string, got \"\"");
  EXPECT_EQ(value_of("v: b").choice({std::pair{"a", 1}, std::pair{"b", 2}}), 2);
  EXPECT_EQ(value_of("v: 'b'").choice({std::pair{"a", 1}, std::pair{"b", 2}}), 2);  // quoting a word is fine
  EXPECT_EQ(error_of([] { value_of("v: B").choice({std::pair{"a", 1}, std::pair{"b", 2}}); }),
            "f.yaml:1:1: v: expected one of a, b, got \"B\"");
}

TEST(YamlReader, ShownAsWritten) {
  EXPECT_EQ(value_of("v: 1.50").shown(), "1.50");
  EXPECT_EQ(value_of("v: abc").shown(), "\"abc\"");
  EXPECT_EQ(value_of("v: \"say \\\"hi\\\"\"").shown(), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(value_of("v: [1]").shown(), "a list");
  EXPECT_EQ(value_of("v:").shown(), "nothing");
  EXPECT_EQ(value_of("v: " + std::string(80, 'x')).shown(), "\"" + std::string(57, 'x') + "\"...");
}

TEST(YamlReader, ListItemsHaveTheirOwnPlaceAndPath) {
  const Value v = value_of("v: [1, 2,\n  oops]");
  EXPECT_EQ(error_of([&] { v.numbers<3>(); }), "f.yaml:2:3: v[2]: expected a number, got \"oops\"");
  EXPECT_EQ(error_of([&] { v.numbers<2>(); }), "f.yaml:1:1: v: expected a list of 2 numbers, got 3 items");
  EXPECT_EQ(error_of([&] { v.number(); }), "f.yaml:1:1: v: expected a number, got a list");
  EXPECT_EQ(value_of("v: []").items().size(), 0u);
  EXPECT_EQ(error_of([] { value_of("v:\n  - 1\n  -\n").items()[1].number(); }), "f.yaml:1:1: v[1]: expected a number, got nothing");
}

TEST(YamlReader, MapReaderRejectsDuplicatesWhenMade) {
  const YAML::Node node = YAML::Load("a: 1\nb: 2\na: 3\n");
  EXPECT_EQ(error_of([&] { MapReader m(Value(node, "sec", "f.yaml", {1, 1})); }),
            "f.yaml:3:1: sec.a: duplicate key \"a\" (first at line 1)");
  const YAML::Node complex_key = YAML::Load("? [x]\n: 1\n");
  EXPECT_EQ(error_of([&] { MapReader m(Value(complex_key, "", "f.yaml", {1, 1})); }),
            "f.yaml:1:3: expected a key name, got a list");
}

TEST(YamlReader, MapReaderReportsTheFirstKeyNeverAskedFor) {
  const YAML::Node node = YAML::Load("speed: 1\nmass: 2\nzzz: 3\n");
  MapReader m(Value(node, "top", "f.yaml", {1, 1}));
  double mass = 0.0;
  EXPECT_TRUE(m.read("mass_kg", mass) == false);
  EXPECT_TRUE(m.read("speed", mass));
  EXPECT_EQ(mass, 1.0);
  EXPECT_FALSE(m.has("other"));
  EXPECT_EQ(error_of([&] { m.finish(); }), "f.yaml:2:1: top: unknown key \"mass\"; did you mean \"mass_kg\"?");
  m.get("mass");
  EXPECT_EQ(error_of([&] { m.finish(); }), "f.yaml:3:1: top: unknown key \"zzz\"");
  m.get("zzz");
  EXPECT_NO_THROW(m.finish());
}

TEST(YamlReader, RequiredKeyIsReportedAtTheMap) {
  const YAML::Node node = YAML::Load("x:\n  a: 1\n");
  MapReader outer(Value(node, "", "f.yaml", {1, 1}));
  MapReader inner(outer.require("x"));
  EXPECT_EQ(error_of([&] { inner.require("b"); }), "f.yaml:1:1: x.b: required key is missing");
  EXPECT_EQ(inner.place("a").line, 2);
  EXPECT_EQ(inner.place("b").line, 1);
}

TEST(YamlReader, SectionsAreFinished) {
  const YAML::Node node = YAML::Load("s: {a: 1, b: 2}\n");
  MapReader m(Value(node, "", "f.yaml", {1, 1}));
  EXPECT_EQ(error_of([&] { m.section("s", [](MapReader& r) { r.get("a"); }); }), "f.yaml:1:11: s: unknown key \"b\"");
  EXPECT_FALSE(m.section("absent", [](MapReader&) { FAIL() << "called for an absent section"; }));
}

TEST(YamlReader, Suggestions) {
  const std::vector<std::string> rotor = {"radius_m", "k_thrust_N_per_rad2s2", "k_drag_Nm_per_rad2s2",
                                          "speed_min_rad_s", "speed_max_rad_s", "spin"};
  EXPECT_EQ(suggest_key("k_thrst", rotor), "k_thrust_N_per_rad2s2");
  EXPECT_EQ(suggest_key("radius", rotor), "radius_m");
  EXPECT_EQ(suggest_key("raduis_m", rotor), "radius_m");           // swapped letters
  EXPECT_EQ(suggest_key("speed_max", rotor), "speed_max_rad_s");   // not speed_min_rad_s
  EXPECT_EQ(suggest_key("spni", rotor), "spin");
  EXPECT_EQ(suggest_key("k", rotor), "");                           // too short to guess
  EXPECT_EQ(suggest_key("colour", rotor), "");
  EXPECT_EQ(suggest_key("b", {"a"}), "");                           // every letter changed
  EXPECT_EQ(suggest_key("dri", {"dir"}), "dir");
  EXPECT_EQ(suggest_key("", {"a"}), "");
  EXPECT_EQ(suggest_key("faults", {"format", "name", "description", "module", "assembly", "initial", "payloads",
                                   "sim", "outputs"}),
            "");
}

TEST(YamlReader, QuoteEscapes) {
  EXPECT_EQ(quote("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\nd\\x01\"");
  EXPECT_EQ(YAML::Load(quote("a\"b\\c\nd\x01\t\xc3\xa9")).as<std::string>(), "a\"b\\c\nd\x01\t\xc3\xa9");
}

}  // namespace
}  // namespace ftasim::scenario
