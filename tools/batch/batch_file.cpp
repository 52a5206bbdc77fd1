// The batch file's reader: the scenario loader's strict YAML reader (every error at its key), each distribution's parameters checked, key paths and success expressions parsed at their keys.
#include "tools/batch/batch_file.h"

#include <algorithm>
#include <filesystem>
#include <limits>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include "engine/input_file.h"
#include "tools/scenario/scenario_error.h"
#include "tools/scenario/rotor_commands_csv.h"
#include "tools/scenario/scenario_loader.h"
#include "tools/scenario/yaml_reader.h"
#include "tools/scenario/yaml_text.h"

namespace ftasim::batch {

namespace {

using scenario::MapReader;
using scenario::Value;

constexpr std::int64_t kMaxRuns = 100'000'000;

std::pair<double, double> bounds(const Value& v) {
  const std::vector<Value> two = v.items(2, "numbers");
  const double lo = two[0].number(), hi = two[1].number();
  if (!(lo <= hi)) two[1].expected(fmt::format("a number at least the lower bound ({})", fmt::format("{}", lo)));
  return {lo, hi};
}

Distribution read_distribution(MapReader& m, const Value& entry) {
  // Exactly one of the distribution keys.
  const char* names[] = {"uniform", "normal", "truncated_normal", "log_uniform", "integers", "choice"};
  std::vector<std::pair<const char*, Value>> given;
  for (const char* n : names)
    if (auto v = m.get(n)) given.emplace_back(n, *v);
  if (given.size() != 1)
    entry.fail(given.empty() ? "a vary entry needs one distribution: uniform, normal, truncated_normal, log_uniform, integers or choice"
                             : fmt::format("a vary entry has one distribution, this one {} ({} and {})", given.size(), given[0].first, given[1].first));
  const std::string kind = given[0].first;
  const Value& v = given[0].second;
  if (kind == "uniform") {
    const auto [lo, hi] = bounds(v);
    return Uniform{lo, hi};
  }
  if (kind == "log_uniform") {
    const auto [lo, hi] = bounds(v);
    if (!(lo > 0.0)) v.items(2, "numbers")[0].expected("a positive number (its logarithm is drawn)");
    return LogUniform{lo, hi};
  }
  if (kind == "integers") {
    const std::vector<Value> two = v.items(2, "integers");
    const std::int64_t lo = two[0].integer(-(std::int64_t{1} << 62), std::int64_t{1} << 62);
    const std::int64_t hi = two[1].integer(lo, std::int64_t{1} << 62, "at least the lower bound");
    return IntegerRange{lo, hi};
  }
  if (kind == "choice") {
    Choice c;
    for (const Value& item : v.items()) c.values.push_back(item.text(true));
    if (c.values.empty()) v.expected("a list of at least one value");
    return c;
  }
  MapReader p(v);
  double mean = 0.0, sd = 1.0;
  p.read("mean", mean);
  p.require("sd");
  p.read("sd", sd, scenario::NumberRule::Positive);
  if (kind == "normal") {
    p.finish();
    return Normal{mean, sd};
  }
  const Value lo_v = p.require("min"), hi_v = p.require("max");
  p.finish();
  const double lo = lo_v.number(), hi = hi_v.number();
  if (!(lo < hi)) hi_v.expected(fmt::format("a number greater than min ({})", fmt::format("{}", lo)));
  return TruncatedNormal{mean, sd, lo, hi};
}

}  // namespace

BatchFile parse_batch_file(const std::string& yaml_text, const std::string& source_name) {
  scenario::check_scenario_text(yaml_text, source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw scenario::yaml_syntax_error(e, yaml_text, source_name);
  }
  if (!root.IsDefined() || root.IsNull())
    throw scenario::ScenarioError(source_name, 0, 0, "", fmt::format("the file is empty (it must at least say format: {})", kBatchFormat));
  const Value top(root, "", source_name, scenario::place_of(root));
  if (!root.IsMap()) top.expected("a map of keys at the top of the batch file");
  MapReader m(top);
  const std::optional<Value> format = m.get("format");
  if (format && !(format->node().IsScalar() && format->node().Scalar() == kBatchFormat))
    format->expected(kBatchFormat);
  for (const char* key : {"scenario", "runs", "seed", "vary", "metrics", "success"}) m.has(key);
  m.finish();
  m.require("format");
  BatchFile b;
  b.source = source_name;
  const Value scen = m.require("scenario");
  b.scenario_path = scen.text(true);
  const std::filesystem::path base_path = std::filesystem::path(b.scenario_path).is_absolute()
                                              ? std::filesystem::path(b.scenario_path)
                                              : std::filesystem::path(source_name).parent_path() / b.scenario_path;
  b.base = scenario::load_scenario(base_path.lexically_normal().string());
  if (const auto runs = m.get("runs")) b.runs = runs->integer(1, kMaxRuns);
  if (const auto seed = m.get("seed")) b.seed = seed->seed();
  if (const auto vary = m.get("vary")) {
    for (const Value& item : vary->items()) {
      MapReader e(item);
      const Value key = e.require("key");
      Varied v;
      v.key_text = key.text(true);
      try {
        v.key = parse_key_path(v.key_text);
      } catch (const KeyPathError& err) {
        key.fail(err.what());
      }
      v.distribution = read_distribution(e, item);
      e.finish();
      b.vary.push_back(std::move(v));
    }
  }
  const Value metrics = m.require("metrics");
  for (const Value& item : metrics.items()) {
    const std::string name = item.text(true);
    if (std::find(b.metrics.begin(), b.metrics.end(), name) != b.metrics.end()) item.fail(fmt::format("metric \"{}\" listed twice", name));
    b.metrics.push_back(name);
  }
  if (b.metrics.empty()) metrics.expected("a list of at least one metric (a summary.json key)");
  if (const auto success = m.get("success")) {
    MapReader s(*success);
    for (const std::string& name : s.keys()) {
      const Value value = s.require(name);
      try {
        b.success.push_back({name, SuccessExpression(value.text(true), b.metrics)});
      } catch (const ExpressionError& err) {
        value.fail(err.what());
      }
    }
  }
  return b;
}

BatchFile load_batch_file(const std::string& path) {
  std::string text;
  if (const auto problem = scenario::read_file_text(path, text, engine::kMaxScenarioBytes, "a batch file"))
    throw scenario::ScenarioError(path, 0, 0, "", problem->words());
  return parse_batch_file(text, path);
}

}  // namespace ftasim::batch
