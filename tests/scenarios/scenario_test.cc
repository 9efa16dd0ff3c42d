// Tests scenarios/scenario: the built-in scenarios, overrides, and every
// validation rule with the message it gives.
#include "scenarios/scenario.h"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/modal.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using testing::kDeg;
using testing::paper_with_bob;

// The message of the InputError that `f` throws ("" if it throws none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string builtin_text(std::string_view name) {
  for (const BuiltinScenario& b : builtin_scenarios()) {
    if (b.name == name) return std::string(b.toml);
  }
  return "";
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(ScenarioTest, BuiltinsAreTheFilesOfTheScenariosFolder) {
  ASSERT_EQ(builtin_scenarios().size(), 6u);
  for (const BuiltinScenario& b : builtin_scenarios()) {
    const std::string path =
        std::string(MODALBENCH_SOURCE_DIR) + "/scenarios/" + std::string(b.name) + ".toml";
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_EQ(testing::read_text(path), b.toml) << b.name;
    const Scenario s = find_scenario(std::string(b.name));
    EXPECT_EQ(s.name, b.name);
    EXPECT_FALSE(s.description.empty());
    EXPECT_EQ(s.description.find('\n'), std::string::npos);
  }
}

TEST(ScenarioTest, PaperIsThePapersSystemWithACentimetreBob) {
  const Scenario s = find_scenario("paper");
  const Parameters& p = s.parameters;
  EXPECT_EQ(p.m1, 4.0);
  EXPECT_EQ(p.m2, 6.0);
  EXPECT_EQ(p.k, 100.0);
  EXPECT_EQ(p.L, 0.4);
  EXPECT_EQ(p.a, 0.2);
  EXPECT_EQ(p.g, 9.81);
  EXPECT_EQ(p.bob_radius, 0.01);
  EXPECT_EQ(s.initial.theta0_deg, 5.0);
  EXPECT_EQ(s.initial.x0, 0.02);
  EXPECT_EQ(s.duration, 10.0);
  EXPECT_EQ(s.dt, 1e-3);
  EXPECT_EQ(s.steps(s.dt), 10000);
  EXPECT_DOUBLE_EQ(s.initial_state().theta, 5 * kDeg);
  EXPECT_EQ(s.source, "built-in");
}

TEST(ScenarioTest, TheOtherBuiltins) {
  EXPECT_EQ(find_scenario("paper-point-mass").parameters.bob_radius, 0.0);
  const Scenario large = find_scenario("large-amplitude");
  EXPECT_EQ(large.initial.theta0_deg, 60.0);
  EXPECT_EQ(large.initial.x0, 0.0);
  EXPECT_EQ(find_scenario("stiff").parameters.k, 1e4);
  for (int mode : {1, 2}) {
    const Scenario s = find_scenario(mode == 1 ? "mode1" : "mode2");
    const ModalSolution m = solve_modes(s.parameters);
    EXPECT_EQ(s.initial.excite_mode, mode);
    EXPECT_DOUBLE_EQ(s.initial.x0, m.ratio(mode - 1) * 5 * kDeg);
    const ModalResponse r = linear_response(s.parameters, s.initial_state());
    EXPECT_NEAR(r.amplitude(2 - mode), 0.0, 1e-16) << "mode " << mode << " alone";
  }
}

TEST(ScenarioTest, OverridesApplyByNameOrSectionAndName) {
  const Override set[] = {{"k", "200"}, {"initial.theta0_deg", "10"}, {"dt", "1e-4"}};
  const Scenario s = find_scenario("paper", set);
  EXPECT_EQ(s.parameters.k, 200.0);
  EXPECT_EQ(s.initial.theta0_deg, 10.0);
  EXPECT_EQ(s.dt, 1e-4);
  EXPECT_EQ(s.steps(s.dt), 100000);
}

TEST(ScenarioTest, ModeExcitationFollowsAnOverriddenParameter) {
  const Override set[] = {{"k", "300"}};
  const Scenario s = find_scenario("mode1", set);
  EXPECT_DOUBLE_EQ(s.initial.x0, solve_modes(s.parameters).ratio(0) * 5 * kDeg);
  EXPECT_NE(s.initial.x0, find_scenario("mode1").initial.x0);
}

TEST(ScenarioTest, StepsRoundOnlyWhatIsRoundOff) {
  const Scenario s = find_scenario("paper");
  EXPECT_EQ(s.steps(3e-3), 3333);
  EXPECT_EQ(s.steps(1e-2), 1000);
  EXPECT_EQ(s.steps(3e-4), 33333);
  EXPECT_EQ(s.steps(0.1), 100);  // 10 / 0.1 = 99.99999999999999 in binary
}

TEST(ScenarioTest, OverrideNeedsNameEqualsValue) {
  EXPECT_EQ(parse_override("k=5").name, "k");
  EXPECT_EQ(parse_override("k=5").value, "5");
  for (const char* bad : {"k", "=5", "k="}) {
    EXPECT_NE(error_of([&] { parse_override(bad); }).find("expected name=value"), std::string::npos)
        << bad;
  }
}

// One rule a row: the value that breaks it, in the file and with --set.
struct Rule {
  const char* field;      // as in the file
  const char* file_line;  // the line of paper.toml to replace
  const char* bad;        // a value the rule rejects
  const char* expected;   // what the message says is allowed
};

const Rule kRules[] = {
    {"m1", "m1 = 4.0", "0", "must be > 0"},
    {"m1", "m1 = 4.0", "-4", "must be > 0"},
    {"m2", "m2 = 6.0", "0", "must be > 0"},
    {"k", "k = 100.0", "-1", "must be >= 0"},
    {"L", "L = 0.4", "0", "must be > 0"},
    {"a", "a = 0.2", "0", "must be > 0"},
    {"a", "a = 0.2", "0.5", "must satisfy 0 < a <= L"},
    {"g", "g = 9.81", "-9.81", "must be >= 0"},
    {"bob_radius", "bob_radius = 0.01", "-0.01", "must be >= 0"},
    {"theta0_deg", "theta0_deg = 5.0", "inf", "must be a finite number"},
    {"x0", "x0 = 0.02", "nan", "must be a finite number"},
    {"thetadot0", "thetadot0 = 0.0", "-inf", "must be a finite number"},
    {"duration", "duration = 10.0", "0", "must be > 0"},
    {"dt", "dt = 1e-3", "0", "must be > 0"},
    {"dt", "dt = 1e-3", "20", "must satisfy 0 < dt <= duration"},
};

class ScenarioRuleTest : public ::testing::TestWithParam<Rule> {};

TEST_P(ScenarioRuleTest, FileValueIsRejectedWithFileKeyValueAndRange) {
  const Rule& r = GetParam();
  const std::string bad_value = std::string(r.bad);
  const std::string text =
      replace(builtin_text("paper"), r.file_line, std::string(r.field) + " = " + bad_value);
  const std::string message = error_of([&] { parse_scenario(text, "my.toml"); });
  ASSERT_FALSE(message.empty()) << r.field << " = " << r.bad << " was accepted";
  EXPECT_EQ(message.rfind("my.toml", 0), 0u) << message;
  EXPECT_NE(message.find(std::string("] ") + r.field), std::string::npos) << message;
  EXPECT_NE(message.find(r.expected), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST_P(ScenarioRuleTest, OverrideIsRejectedTheSameWay) {
  const Rule& r = GetParam();
  const Override set[] = {{r.field, r.bad}};
  const std::string message = error_of([&] { find_scenario("paper", set); });
  ASSERT_FALSE(message.empty()) << r.field << " = " << r.bad << " was accepted";
  EXPECT_NE(message.find(std::string("--set ") + r.field), std::string::npos) << message;
  EXPECT_NE(message.find(r.expected), std::string::npos) << message;
  EXPECT_NE(message.find("paper"), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(Rules, ScenarioRuleTest, ::testing::ValuesIn(kRules),
                         [](const auto& test) {
                           return std::string(test.param.field) + "_" + std::to_string(test.index);
                         });

TEST(ScenarioTest, ErrorNamesTheValue) {
  const Override set[] = {{"m1", "-4"}};
  EXPECT_EQ(error_of([&] { find_scenario("paper", set); }),
            "built-in scenario 'paper' with --set m1 = -4: must be > 0 (bob mass, kg)");
}

TEST(ScenarioTest, DedicatedFlagIsNamedInItsError) {
  const Override set[] = {{"dt", "-1", "--dt"}};
  EXPECT_EQ(error_of([&] { find_scenario("paper", set); }),
            "built-in scenario 'paper' with --dt = -1: must be > 0 (time step, s, at most the "
            "duration)");
}

TEST(ScenarioTest, NumberBeyondADoubleIsRejected) {
  const Override set[] = {{"m1", "1e400"}};
  EXPECT_EQ(error_of([&] { find_scenario("paper", set); }),
            "built-in scenario 'paper' with --set m1 = 1e400: not a number (bob mass, kg)");
  const std::string text = replace(builtin_text("paper"), "m1 = 4.0", "m1 = 1e400");
  EXPECT_NE(error_of([&] { parse_scenario(text, "my.toml"); }).find("my.toml:9:"),
            std::string::npos);
}

TEST(ScenarioTest, ExciteModeMustBeZeroOneOrTwo) {
  const Override set[] = {{"excite_mode", "3"}};
  EXPECT_NE(error_of([&] { find_scenario("mode1", set); }).find("must be 0, 1 or 2"),
            std::string::npos);
}

TEST(ScenarioTest, ExciteModeDerivesX0SoX0CannotBeGiven) {
  const Override set[] = {{"x0", "0.01"}};
  const std::string message = error_of([&] { find_scenario("mode1", set); });
  EXPECT_NE(message.find("not allowed with excite_mode = 1"), std::string::npos) << message;
  const Override unset[] = {{"excite_mode", "0"}, {"x0", "0.01"}};
  EXPECT_EQ(find_scenario("mode1", unset).initial.x0, 0.01);
}

TEST(ScenarioTest, UnknownKeySuggestsTheNearestName) {
  const std::string text = replace(builtin_text("paper"), "m1 = 4.0", "m3 = 4.0");
  const std::string message = error_of([&] { parse_scenario(text, "my.toml"); });
  EXPECT_NE(message.find("unknown key 'm3' in [parameters]; did you mean 'm1'?"), std::string::npos)
      << message;

  const Override set[] = {{"thetta0_deg", "3"}};
  EXPECT_NE(error_of([&] { find_scenario("paper", set); }).find("did you mean 'theta0_deg'?"),
            std::string::npos);

  const std::string top = replace(builtin_text("paper"), "[simulation]", "[simulaton]");
  EXPECT_NE(error_of([&] { parse_scenario(top, "my.toml"); }).find("did you mean 'simulation'?"),
            std::string::npos);
}

TEST(ScenarioTest, KeyInTheWrongPlaceIsPointedToItsTable) {
  const std::string text = "k = 5\n" + builtin_text("paper");
  EXPECT_NE(error_of([&] {
              parse_scenario(text, "my.toml");
            }).find("'k' belongs in the [parameters] table"),
            std::string::npos);
}

TEST(ScenarioTest, WrongTypeMissingKeyAndBadSyntax) {
  // The error of paper.toml with one piece of text replaced.
  auto error_with = [](const std::string& from, const std::string& to) {
    const std::string text = replace(builtin_text("paper"), from, to);
    return error_of([&] { parse_scenario(text, "my.toml"); });
  };
  EXPECT_NE(error_with("m1 = 4.0", "m1 = \"four\"")
                .find("my.toml: [parameters] m1 = 'four': must be a number"),
            std::string::npos);
  EXPECT_NE(error_with("k = 100.0", "").find("my.toml: missing [parameters] k"), std::string::npos);
  EXPECT_NE(error_with("m1 = 4.0", "m1 = = 4").find("my.toml:9:"), std::string::npos);
  EXPECT_NE(error_with("name = \"paper\"", "name = \"a b\"").find("must be letters, digits"),
            std::string::npos);
}

TEST(ScenarioTest, UnknownScenarioSuggestsABuiltin) {
  const std::string message = error_of([] { find_scenario("papr"); });
  EXPECT_NE(message.find("did you mean 'paper'?"), std::string::npos) << message;
  EXPECT_NE(error_of([] { find_scenario("no/such/file.toml"); }).find("cannot read"),
            std::string::npos);
}

TEST(ScenarioTest, FileWithoutANameTakesItsStem) {
  const std::string text = replace(builtin_text("paper"), "name = \"paper\"", "");
  EXPECT_EQ(parse_scenario(text, "dir/my-case.toml").name, "my-case");
}

TEST(ScenarioTest, ClosestMatchIgnoresFarWords) {
  const std::string names[] = {"paper", "stiff"};
  EXPECT_EQ(closest_match("STIFF", names), "stiff");
  EXPECT_EQ(closest_match("pendulum", names), "");
}

}  // namespace
}  // namespace modalbench
