// A batch's success criteria: a small expression over a run's metrics (`assembled and collisions == 0`), parsed once and evaluated per run.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace ftasim::batch {

// An expression that is not one, or names an unknown metric: the message says where (1-based
// character) and what.
class ExpressionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Grammar (docs/batch.md), loosest first:
//   or:   and ("or" and)*          and:  not ("and" not)*          not: "not" not | compare
//   compare: value (("==" | "!=" | "<" | "<=" | ">" | ">=") value)?
//   value: number | 'text' | true | false | null | metric name | "(" or ")"
// A lone value is true when it is true, or a non-zero number. Comparing numbers compares their
// values; text and booleans compare only for (in)equality; a comparison with null (a metric
// the run did not have) is false except null == null. `and`/`or` take truth values.
class SuccessExpression {
 public:
  // `metrics`: the names a run may have (others are an error at parse time).
  SuccessExpression(std::string_view text, const std::vector<std::string>& metrics);
  ~SuccessExpression();
  SuccessExpression(SuccessExpression&&) noexcept;
  SuccessExpression& operator=(SuccessExpression&&) noexcept;

  // `run`: the run's metrics by name (absent or null: null).
  bool holds(const nlohmann::json& run) const;
  const std::string& text() const { return text_; }

  struct Node;

 private:
  std::string text_;
  std::unique_ptr<Node> root_;
};

}  // namespace ftasim::batch
