// Tests of tools/batch/success_expression: precedence, comparisons of numbers, text, booleans and null, and errors that say where.
#include "tools/batch/success_expression.h"

#include <gtest/gtest.h>

namespace ftasim::batch {
namespace {

const std::vector<std::string> kMetrics{"assembled", "collisions", "status", "assembly_time_s", "max_tilt_deg"};

bool holds(const std::string& text, const nlohmann::json& run) { return SuccessExpression(text, kMetrics).holds(run); }

TEST(SuccessExpression, ComparisonsAndTheirPrecedence) {
  const nlohmann::json run = {{"assembled", true}, {"collisions", 0}, {"status", "ok"}, {"assembly_time_s", 31.5}, {"max_tilt_deg", 6.2}};
  EXPECT_TRUE(holds("assembled and collisions == 0", run));
  EXPECT_FALSE(holds("assembled and collisions > 0", run));
  EXPECT_TRUE(holds("status == 'ok' and assembly_time_s < 40", run));
  EXPECT_FALSE(holds("status != 'ok' or assembly_time_s >= 40", run));
  // `and` binds tighter than `or`; `not` tighter than both.
  EXPECT_TRUE(holds("collisions > 0 and assembled or max_tilt_deg <= 10", run));
  EXPECT_FALSE(holds("collisions > 0 and (assembled or max_tilt_deg <= 10)", run));
  EXPECT_TRUE(holds("not collisions > 0", run));
  EXPECT_FALSE(holds("not assembled or collisions == 1", run));
  EXPECT_TRUE(holds("assembly_time_s", run));  // a non-zero number is true
  EXPECT_TRUE(holds("-1 < 0.5e1", run));
}

// A metric the run does not have is null: false in any comparison but == null.
TEST(SuccessExpression, MissingMetricsAreNull) {
  const nlohmann::json run = {{"assembled", false}, {"assembly_time_s", nullptr}};
  EXPECT_FALSE(holds("assembly_time_s < 40", run));
  EXPECT_FALSE(holds("assembly_time_s >= 40", run));
  EXPECT_TRUE(holds("assembly_time_s == null", run));
  EXPECT_TRUE(holds("collisions == null and not assembled", run));
  EXPECT_FALSE(holds("status < 'z'", nlohmann::json{{"status", "ok"}}));  // text orders nothing
}

TEST(SuccessExpression, ErrorsSayWhereAndWhat) {
  for (const auto& [bad, message] :
       {std::pair{"assembled and", "expected a value at character 14"}, std::pair{"colisions == 0", "unknown metric \"colisions\""},
        std::pair{"(assembled", "expected ) at character 11"}, std::pair{"status == 'ok", "a text without its closing '"},
        std::pair{"assembled collisions", "unexpected 'c' at character 11"}, std::pair{"and", "expected a value, got \"and\""}}) {
    try {
      SuccessExpression(bad, kMetrics);
      ADD_FAILURE() << bad << " parsed";
    } catch (const ExpressionError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << bad << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace ftasim::batch
