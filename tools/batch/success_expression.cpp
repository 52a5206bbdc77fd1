// The success expression: a recursive-descent parser into a small tree, evaluated against a run's metrics as JSON values.
#include "tools/batch/success_expression.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <fmt/format.h>

namespace ftasim::batch {

struct SuccessExpression::Node {
  enum class Kind { Literal, Metric, Not, And, Or, Compare };
  Kind kind = Kind::Literal;
  nlohmann::json literal;
  std::string metric, op;
  std::unique_ptr<Node> a, b;
};

namespace {

using Node = SuccessExpression::Node;

class Parser {
 public:
  Parser(std::string_view t, const std::vector<std::string>& metrics) : t_(t), metrics_(metrics) {}

  std::unique_ptr<Node> parse() {
    auto n = parse_or();
    skip();
    if (i_ < t_.size()) fail(fmt::format("unexpected '{}'", t_[i_]));
    return n;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ExpressionError(fmt::format("success expression \"{}\": {} at character {}", t_, what, i_ + 1));
  }
  void skip() {
    while (i_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[i_]))) ++i_;
  }
  // The next word (letters, digits, underscores), without taking it.
  std::string_view peek_word() {
    skip();
    std::size_t j = i_;
    while (j < t_.size() && (std::isalnum(static_cast<unsigned char>(t_[j])) || t_[j] == '_')) ++j;
    return t_.substr(i_, j - i_);
  }
  bool take_word(std::string_view w) {
    if (peek_word() != w) return false;
    i_ += w.size();
    return true;
  }
  static std::unique_ptr<Node> join(Node::Kind k, std::unique_ptr<Node> a, std::unique_ptr<Node> b, std::string op = "") {
    auto n = std::make_unique<Node>();
    n->kind = k;
    n->a = std::move(a);
    n->b = std::move(b);
    n->op = std::move(op);
    return n;
  }
  std::unique_ptr<Node> parse_or() {
    auto n = parse_and();
    while (take_word("or")) n = join(Node::Kind::Or, std::move(n), parse_and());
    return n;
  }
  std::unique_ptr<Node> parse_and() {
    auto n = parse_not();
    while (take_word("and")) n = join(Node::Kind::And, std::move(n), parse_not());
    return n;
  }
  std::unique_ptr<Node> parse_not() {
    if (take_word("not")) return join(Node::Kind::Not, parse_not(), nullptr);
    return parse_compare();
  }
  std::unique_ptr<Node> parse_compare() {
    auto n = parse_value();
    skip();
    for (const char* op : {"==", "!=", "<=", ">=", "<", ">"}) {
      const std::string_view o(op);
      if (t_.substr(i_, o.size()) == o) {
        i_ += o.size();
        return join(Node::Kind::Compare, std::move(n), parse_value(), std::string(o));
      }
    }
    return n;
  }
  std::unique_ptr<Node> parse_value() {
    skip();
    if (i_ >= t_.size()) fail("expected a value");
    auto n = std::make_unique<Node>();
    const char c = t_[i_];
    if (c == '(') {
      ++i_;
      n = parse_or();
      skip();
      if (i_ >= t_.size() || t_[i_] != ')') fail("expected )");
      ++i_;
      return n;
    }
    if (c == '\'') {
      const std::size_t end = t_.find('\'', i_ + 1);
      if (end == std::string_view::npos) fail("a text without its closing '");
      n->literal = std::string(t_.substr(i_ + 1, end - i_ - 1));
      i_ = end + 1;
      return n;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.') {
      std::size_t used = 0;
      double x = 0.0;
      try {
        x = std::stod(std::string(t_.substr(i_)), &used);
      } catch (const std::exception&) {
        fail("expected a number");
      }
      if (!std::isfinite(x)) fail("expected a finite number");
      n->literal = x;
      i_ += used;
      return n;
    }
    const std::string word(peek_word());
    if (word.empty()) fail(fmt::format("unexpected '{}'", c));
    if (word == "and" || word == "or" || word == "not") fail(fmt::format("expected a value, got \"{}\"", word));
    if (word == "true" || word == "false") n->literal = word == "true";
    else if (word == "null") n->literal = nullptr;
    else if (std::find(metrics_.begin(), metrics_.end(), word) == metrics_.end())
      fail(fmt::format("unknown metric \"{}\" (the batch's metrics: {})", word, fmt::join(metrics_, ", ")));
    else {
      n->kind = Node::Kind::Metric;
      n->metric = word;
    }
    i_ += word.size();
    return n;
  }

  std::string_view t_;
  const std::vector<std::string>& metrics_;
  std::size_t i_ = 0;
};

nlohmann::json value_of(const Node& n, const nlohmann::json& run);

bool truth(const nlohmann::json& v) {
  if (v.is_boolean()) return v.get<bool>();
  if (v.is_number()) return v.get<double>() != 0.0;
  return false;  // null, text
}

bool compare(const nlohmann::json& x, const nlohmann::json& y, const std::string& op) {
  if (x.is_null() || y.is_null()) return op == "==" ? x.is_null() && y.is_null() : op == "!=" ? !(x.is_null() && y.is_null()) : false;
  if (x.is_number() && y.is_number()) {
    const double a = x.get<double>(), b = y.get<double>();
    if (op == "==") return a == b;
    if (op == "!=") return a != b;
    if (op == "<") return a < b;
    if (op == "<=") return a <= b;
    if (op == ">") return a > b;
    return a >= b;
  }
  if (op == "==") return x == y;
  if (op == "!=") return x != y;
  return false;  // ordering text or booleans: false
}

nlohmann::json value_of(const Node& n, const nlohmann::json& run) {
  switch (n.kind) {
    case Node::Kind::Literal: return n.literal;
    case Node::Kind::Metric: return run.contains(n.metric) ? run.at(n.metric) : nlohmann::json(nullptr);
    case Node::Kind::Not: return !truth(value_of(*n.a, run));
    case Node::Kind::And: return truth(value_of(*n.a, run)) && truth(value_of(*n.b, run));
    case Node::Kind::Or: return truth(value_of(*n.a, run)) || truth(value_of(*n.b, run));
    case Node::Kind::Compare: return compare(value_of(*n.a, run), value_of(*n.b, run), n.op);
  }
  return nullptr;
}

}  // namespace

SuccessExpression::SuccessExpression(std::string_view text, const std::vector<std::string>& metrics)
    : text_(text), root_(Parser(text, metrics).parse()) {}
SuccessExpression::~SuccessExpression() = default;
SuccessExpression::SuccessExpression(SuccessExpression&&) noexcept = default;
SuccessExpression& SuccessExpression::operator=(SuccessExpression&&) noexcept = default;

bool SuccessExpression::holds(const nlohmann::json& run) const { return truth(value_of(*root_, run)); }

}  // namespace ftasim::batch
