// Tests scenarios/scenario: the built-in scenarios, overrides, and every
// validation rule with the message it gives.
#include "scenarios/scenario.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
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
  std::vector<std::string> names;
  for (const BuiltinScenario& b : builtin_scenarios()) names.emplace_back(b.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"paper", "paper-point-mass", "large-amplitude", "mode1",
                                      "mode2", "stiff", "damped", "forced", "resonance"}));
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
    {"m1", "m1 = 4.0", "0", "must be from 0.001 to 1e4 kg"},
    {"m1", "m1 = 4.0", "-4", "must be from 0.001 to 1e4 kg"},
    {"m2", "m2 = 6.0", "0", "must be from 0.001 to 1e4 kg"},
    {"k", "k = 100.0", "-1", "must be from 0 to 1e6 N/m"},
    {"L", "L = 0.4", "0", "must be from 0.001 to 100 m"},
    {"a", "a = 0.2", "0", "must be from 0.001 to 100 m"},
    {"a", "a = 0.2", "0.5", "must satisfy a <= L"},
    {"g", "g = 9.81", "-9.81", "must be from 0 to 1000 m/s^2"},
    {"bob_radius", "bob_radius = 0.01", "-0.01", "must be 0 or from 0.0001 to 100 m"},
    {"theta0_deg", "theta0_deg = 5.0", "inf", "must be a finite number"},
    {"x0", "x0 = 0.02", "nan", "must be a finite number"},
    {"thetadot0", "thetadot0 = 0.0", "-inf", "must be a finite number"},
    {"duration", "duration = 10.0", "0", "must be from 1e-7 to 1e5 s"},
    {"dt", "dt = 1e-3", "0", "must be from 1e-7 to 1 s"},
    {"dt", "dt = 1e-3", "1.5", "must be from 1e-7 to 1 s"},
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
            "built-in scenario 'paper' with --set m1 = -4: must be from 0.001 to 1e4 kg (bob "
            "mass)");
}

TEST(ScenarioTest, DedicatedFlagIsNamedInItsError) {
  const Override set[] = {{"dt", "-1", "--dt"}};
  EXPECT_EQ(
      error_of([&] { find_scenario("paper", set); }),
      "built-in scenario 'paper' with --dt = -1: must be from 1e-7 to 1 s (time step, at most "
      "the duration)");
}

TEST(ScenarioTest, NumberBeyondADoubleIsRejected) {
  const Override set[] = {{"m1", "1e400"}};
  EXPECT_EQ(error_of([&] { find_scenario("paper", set); }),
            "built-in scenario 'paper' with --set m1 = 1e400: not a number within a double's range "
            "(bob mass: from 0.001 to 1e4 kg)");
  const std::string text = replace(builtin_text("paper"), "m1 = 4.0", "m1 = 1e400");
  EXPECT_NE(error_of([&] { parse_scenario(text, "my.toml"); }).find("my.toml:9:"),
            std::string::npos);
}

// Damping and forcing (docs/model.md, section 8): 0 unless given; each
// field's range, and Omega required when the system is forced.
TEST(ScenarioTest, DampingAndForcingAreZeroUnlessGivenAndValidated) {
  const Parameters paper = find_scenario("paper").parameters;
  EXPECT_EQ(paper.c_theta, 0.0);
  EXPECT_EQ(paper.c_x, 0.0);
  EXPECT_EQ(paper.F0, 0.0);
  EXPECT_EQ(paper.T0, 0.0);
  EXPECT_EQ(paper.Omega, 0.0);
  const Parameters forced = find_scenario("forced").parameters;
  EXPECT_EQ(forced.c_theta, 0.1);
  EXPECT_EQ(forced.c_x, 1.0);
  EXPECT_EQ(forced.F0, 1.0);
  EXPECT_EQ(forced.Omega, 4.5);

  auto error = [](std::initializer_list<Override> set, const char* scenario = "paper") {
    const std::vector<Override> v(set);
    return error_of([&] { find_scenario(scenario, v); });
  };
  EXPECT_EQ(error({{"c_theta", "-0.1"}}),
            "built-in scenario 'paper' with --set c_theta = -0.1: must be from 0 to 1e6 N m s/rad "
            "(hinge damping, -c_theta thetadot)");
  EXPECT_EQ(error({{"c_x", "2e6"}}),
            "built-in scenario 'paper' with --set c_x = 2e6: must be from 0 to 1e6 N s/m (cart "
            "damping, -c_x xdot)");
  EXPECT_NE(error({{"c_x", "nan"}}).find("--set c_x = nan"), std::string::npos);
  EXPECT_NE(error({{"F0", "-2e6"}}).find("must be from -1e6 to 1e6 N"), std::string::npos);
  EXPECT_NE(error({{"T0", "inf"}}).find("--set T0 = inf"), std::string::npos);
  EXPECT_NE(error({{"Omega", "1e-4"}}).find("must be 0 or from 0.001 to 1e4 rad/s"),
            std::string::npos);
  // Forced without a forcing frequency, or with Omega = 0.
  EXPECT_EQ(error({{"F0", "1"}}),
            "built-in scenario 'paper' with --set F0 = 1: needs [parameters] Omega, the forcing "
            "frequency (from 0.001 to 1e4 rad/s)");
  EXPECT_EQ(error({{"Omega", "0"}}, "forced"),
            "built-in scenario 'forced' with --set Omega = 0: must be more than 0 when F0 is not 0 "
            "(forcing frequency: from 0.001 to 1e4 rad/s)");
  EXPECT_NE(error({{"T0", "0.5"}}).find("T0 = 0.5: needs [parameters] Omega"), std::string::npos);
  // In a file: the file and the key are named.
  const std::string text =
      replace(builtin_text("paper"), "bob_radius = 0.01", "bob_radius = 0.01\nc_theta = -1");
  EXPECT_NE(error_of([&] { parse_scenario(text, "my.toml"); }).find("my.toml"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_scenario(text, "my.toml"); }).find("c_theta = -1"),
            std::string::npos);
  // Omega alone (no forcing) is allowed and changes nothing.
  EXPECT_EQ(error({{"Omega", "3"}}), "");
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
                .find("my.toml: [parameters] m1 = \"four\": must be a number, not a string"),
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

// ---------------------------------------------------------------------------
// Adversarial input: every case asserts the message is one line, starts with
// the source, names the field and the value as given, and says what is
// allowed.

// An error of one line that holds every fragment.
void expect_error(const std::string& message, std::initializer_list<std::string> fragments,
                  const std::string& what) {
  ASSERT_FALSE(message.empty()) << what << " was accepted";
  EXPECT_EQ(message.find_first_of("\n\r"), std::string::npos) << what << ": " << message;
  for (const std::string& f : fragments) {
    EXPECT_NE(message.find(f), std::string::npos) << what << ": '" << f << "' not in: " << message;
  }
}

// One numeric field: the line of paper.toml (or mode1.toml) that holds it,
// what the message says is allowed, values outside it and the edges inside.
struct FieldLimit {
  const char* field;
  const char* table;
  const char* scenario;
  const char* file_line;
  const char* allowed;
  std::vector<const char*> bad;
};

const std::vector<FieldLimit>& field_limits() {
  static const std::vector<FieldLimit> limits = {
      {"m1",
       "parameters",
       "paper",
       "m1 = 4.0",
       "from 0.001 to 1e4 kg",
       {"0.0009", "10001", "1e300", "-1e300", "1e-300", "0", "-4", "inf", "-inf", "nan"}},
      {"m2",
       "parameters",
       "paper",
       "m2 = 6.0",
       "from 0.001 to 1e4 kg",
       {"0.0009", "10001", "1e300", "-1e300", "1e-300", "0", "-6", "inf", "-inf", "nan"}},
      {"k",
       "parameters",
       "paper",
       "k = 100.0",
       "from 0 to 1e6 N/m",
       {"-1e-300", "1000001", "1e300", "-1e300", "-1", "inf", "-inf", "nan"}},
      {"L",
       "parameters",
       "paper",
       "L = 0.4",
       "from 0.001 to 100 m",
       {"0.0009", "101", "1e300", "-1e300", "1e-300", "0", "inf", "-inf", "nan"}},
      {"a",
       "parameters",
       "paper",
       "a = 0.2",
       "from 0.001 to 100 m",
       {"0.0009", "101", "1e300", "-1e300", "1e-300", "0", "inf", "-inf", "nan"}},
      {"g",
       "parameters",
       "paper",
       "g = 9.81",
       "from 0 to 1000 m/s^2",
       {"-1e-300", "1001", "1e300", "-1e300", "-9.81", "inf", "-inf", "nan"}},
      {"bob_radius",
       "parameters",
       "paper",
       "bob_radius = 0.01",
       "0 or from 0.0001 to 100 m",
       {"5e-5", "101", "1e300", "-1e300", "1e-300", "-0.01", "inf", "-inf", "nan"}},
      {"theta0_deg",
       "initial",
       "paper",
       "theta0_deg = 5.0",
       "from -180 to 180 degrees",
       {"180.5", "-180.5", "1e300", "-1e300", "inf", "-inf", "nan"}},
      {"x0",
       "initial",
       "paper",
       "x0 = 0.02",
       "from -100 to 100 m",
       {"100.5", "-100.5", "1e300", "-1e300", "inf", "-inf", "nan"}},
      {"thetadot0",
       "initial",
       "paper",
       "thetadot0 = 0.0",
       "from -1000 to 1000 rad/s",
       {"1001", "-1001", "1e300", "-1e300", "inf", "-inf", "nan"}},
      {"xdot0",
       "initial",
       "paper",
       "xdot0 = 0.0",
       "from -1000 to 1000 m/s",
       {"1001", "-1001", "1e300", "-1e300", "inf", "-inf", "nan"}},
      {"excite_mode",
       "initial",
       "mode1",
       "excite_mode = 1",
       "1 or 2",
       {"3", "-1", "1.5", "1e300", "-1e300", "inf", "nan"}},
      {"duration",
       "simulation",
       "paper",
       "duration = 10.0",
       "from 1e-7 to 1e5 s",
       {"5e-8", "100001", "1e300", "-1e300", "1e-300", "0", "-10", "inf", "-inf", "nan"}},
      {"dt",
       "simulation",
       "paper",
       "dt = 1e-3",
       "from 1e-7 to 1 s",
       {"5e-8", "1.5", "1e300", "-1e300", "1e-300", "1e-19", "0", "-1e-3", "inf", "-inf", "nan"}},
  };
  return limits;
}

TEST(ScenarioLimitsTest, EveryFieldRefusesValuesPastItsLimitsInAFile) {
  for (const FieldLimit& f : field_limits()) {
    for (const char* bad : f.bad) {
      // 1.5 is not an integer: a file's excite_mode is refused for its type.
      if (std::string(f.field) == "excite_mode" && std::string(bad) == "1.5") continue;
      const std::string text =
          replace(builtin_text(f.scenario), f.file_line, std::string(f.field) + " = " + bad);
      const std::string message = error_of([&] { parse_scenario(text, "my.toml"); });
      expect_error(
          message,
          {"my.toml: [" + std::string(f.table) + "] " + f.field + " = " + bad + ": must be",
           f.allowed},
          std::string(f.field) + " = " + bad);
      EXPECT_EQ(message.rfind("my.toml", 0), 0u) << message;
    }
  }
}

TEST(ScenarioLimitsTest, EveryFieldRefusesValuesPastItsLimitsWithSet) {
  for (const FieldLimit& f : field_limits()) {
    for (const char* bad : f.bad) {
      for (const bool with_table : {false, true}) {
        const std::string name = with_table ? std::string(f.table) + "." + f.field : f.field;
        const Override set[] = {{name, bad}};
        const std::string message = error_of([&] { find_scenario(f.scenario, set); });
        expect_error(message,
                     {std::string("built-in scenario '") + f.scenario + "' with --set " + f.field +
                          " = " + bad + ": must be",
                      f.allowed},
                     "--set " + name + "=" + bad);
      }
    }
  }
}

TEST(ScenarioLimitsTest, DedicatedFlagsRefuseAbsurdValuesNamingTheFlag) {
  for (const char* field : {"dt", "duration"}) {
    for (const char* bad : {"1e-19", "1e300", "-1e300", "0", "-1", "inf", "nan", "1e-300", "1e400",
                            "5e-324", "abc", "", "1e-3x", "0x"}) {
      const Override set[] = {{field, bad, std::string("--") + field}};
      const std::string message = error_of([&] { find_scenario("paper", set); });
      expect_error(message, {std::string("with --") + field + " = " + bad + ":"},
                   std::string("--") + field + " " + bad);
    }
  }
}

TEST(ScenarioLimitsTest, EveryEdgeIsAccepted) {
  using Set = std::vector<Override>;
  // The parameters' edges (tests/support.h) and the time step's, each with
  // what it needs beside it (dt <= duration, the step count and the
  // reference's work).
  std::vector<Set> edges = testing::parameter_edges();
  const std::vector<Set> steps = {
      {{"dt", "1e-7"}, {"duration", "1e-7"}},
      {{"dt", "1e-7"}, {"duration", "2.5"}},  // exactly 25,000,000 steps
      {{"dt", "1"}},
      {{"dt", "1"}, {"duration", "1"}},
      {{"duration", "1e5"}, {"dt", "1"}, {"k", "0"}, {"g", "1e-2"}},
      {{"excite_mode", "0"}},
  };
  edges.insert(edges.end(), steps.begin(), steps.end());
  for (const Set& set : edges) {
    std::string what;
    for (const Override& o : set) what += o.name + "=" + o.value + " ";
    EXPECT_EQ(error_of([&] { find_scenario("paper", set); }), "") << what;
  }
  const Override both[] = {{"dt", "1e-7"}, {"duration", "2.5"}};
  EXPECT_EQ(find_scenario("paper", both).steps(1e-7), limits::kMaxSteps);
}

TEST(ScenarioLimitsTest, StepsNeverOverflow) {
  const Scenario s = find_scenario("paper");  // 10 s
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  // Too many to count, or a step that is not one: INT64_MAX, which any
  // limit refuses.
  for (const double step :
       {1e-300, 1e-19, 1e-18, 5e-324, 0.0, -0.0, -1.0, -1e-300, std::nan(""), std::ldexp(1.0, -60),
        std::numeric_limits<double>::min(), -std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(s.steps(step), kMax) << step;
  }
  EXPECT_EQ(s.steps(std::numeric_limits<double>::infinity()), 0);
  EXPECT_EQ(s.steps(std::ldexp(1.0, -59)), 10 * (std::int64_t{1} << 59));  // fits, exactly
}

TEST(ScenarioLimitsTest, StepCountPastTheLimitIsRefusedBeforeAnyCast) {
  struct Pair {
    const char* duration;
    const char* dt;
  };
  for (const Pair& p : {Pair{"1e5", "1e-7"}, Pair{"1e5", "1e-3"}, Pair{"10", "1e-7"},
                        Pair{"2.5000001", "1e-7"}, Pair{"25.1", "1e-6"}, Pair{"1e5", "3.9e-3"}}) {
    const Override set[] = {{"duration", p.duration}, {"dt", p.dt}};
    expect_error(error_of([&] { find_scenario("paper", set); }),
                 {std::string("with --set dt = ") + p.dt, "more than the 25000000"},
                 std::string(p.duration) + " / " + p.dt);
    // The same in a file.
    const std::string text = replace(
        replace(builtin_text("paper"), "duration = 10.0", std::string("duration = ") + p.duration),
        "dt = 1e-3", std::string("dt = ") + p.dt);
    expect_error(error_of([&] { parse_scenario(text, "my.toml"); }),
                 {std::string("my.toml: [simulation] dt = ") + p.dt, "more than the 25000000"},
                 std::string("file ") + p.duration + " / " + p.dt);
  }
}

TEST(ScenarioLimitsTest, ReferenceWorkPastTheLimitIsRefusedNamingTheLongestDuration) {
  struct Case {
    const char* scenario;
    std::vector<Override> set;
    bool accepted;
  };
  const std::vector<Case> cases = {
      {"paper", {{"duration", "1.6e4"}, {"dt", "1"}}, true},
      {"paper", {{"duration", "1.63e4"}, {"dt", "1"}}, false},
      {"paper", {{"duration", "1e5"}, {"dt", "1"}}, false},
      {"stiff", {{"duration", "1700"}, {"dt", "1e-2"}}, true},
      {"stiff", {{"duration", "1800"}, {"dt", "1e-2"}}, false},
      {"paper", {{"k", "1e6"}, {"m2", "1e-3"}, {"duration", "2.2"}}, true},
      {"paper", {{"k", "1e6"}, {"m2", "1e-3"}, {"duration", "10"}}, false},
      // Far from the linear frequencies: a stretched spring on a light rod.
      {"paper",
       {{"m1", "1e-3"},
        {"L", "1e-3"},
        {"a", "1e-3"},
        {"bob_radius", "1e-4"},
        {"x0", "100"},
        {"duration", "1e-2"}},
       false},
      {"paper", {{"thetadot0", "1e3"}, {"duration", "1000"}, {"dt", "1e-2"}}, false},
  };
  for (const Case& c : cases) {
    const std::string message = error_of([&] { find_scenario(c.scenario, c.set); });
    std::string what = c.scenario;
    for (const Override& o : c.set) what += " " + o.name + "=" + o.value;
    if (c.accepted) {
      EXPECT_EQ(message, "") << what;
    } else {
      expect_error(message, {"duration = ", "the nonlinear reference would follow", "at most"},
                   what);
    }
  }
}

TEST(ScenarioLimitsTest, RateBoundHoldsTheNaturalFrequencies) {
  for (const BuiltinScenario& b : builtin_scenarios()) {
    const Scenario s = find_scenario(std::string(b.name));
    EXPECT_GE(rate_bound(s.parameters, s.initial_state()), solve_modes(s.parameters).omega(1))
        << b.name;
  }
}

TEST(ScenarioLimitsTest, DerivedModeStartObeysTheLimitsOfAGivenOne) {
  const Override tiny_k[] = {{"k", "1e-9"}, {"theta0_deg", "180"}};
  expect_error(error_of([&] { find_scenario("mode1", tiny_k); }),
               {"excite_mode = 1: derives x0 = ", "from -100 to 100 m", "theta0_deg"}, "mode1 k");
  const Override fast[] = {{"k", "1e6"}, {"m2", "1e-3"}};
  expect_error(error_of([&] { find_scenario("mode2", fast); }),
               {"excite_mode = 2: derives x0 = ", "from -100 to 100 m"}, "mode2 fast");
  const Override spin[] = {
      {"k", "1e6"}, {"m2", "1e-3"}, {"theta0_deg", "0.5"}, {"thetadot0", "1"}, {"duration", "1"}};
  expect_error(error_of([&] { find_scenario("mode2", spin); }),
               {"excite_mode = 2: derives xdot0 = ", "from -1000 to 1000 m/s", "thetadot0"},
               "mode2 xdot0");
  const Override zero_k[] = {{"k", "1e-300"}};
  expect_error(error_of([&] { find_scenario("mode1", zero_k); }),
               {"excite_mode = 1", "does not move the pendulum", "k = 1e-300"}, "mode1 k tiny");
}

TEST(ScenarioLimitsTest, DtMustNotPassTheDuration) {
  const Override set[] = {{"duration", "0.1"}, {"dt", "0.5"}};
  expect_error(error_of([&] { find_scenario("paper", set); }),
               {"with --set dt = 0.5: must satisfy dt <= duration (duration = 0.1 s)"},
               "dt > duration");
}

TEST(ScenarioLimitsTest, BobRadiusMustBeLessThanL) {
  for (const char* r : {"0.4", "0.5", "99"}) {
    const Override set[] = {{"bob_radius", r}};
    expect_error(error_of([&] { find_scenario("paper", set); }),
                 {std::string("--set bob_radius = ") + r, "must be less than L (L = 0.4 m)"},
                 std::string("bob_radius ") + r);
  }
}

// Every value type TOML has but a number, in every numeric field.
TEST(ScenarioTypesTest, EveryNumericFieldRefusesEveryOtherType) {
  struct Wrong {
    const char* text;
    const char* type;
  };
  const Wrong wrongs[] = {
      {"\"4\"", "a string"},
      {"'4.0'", "a string"},
      {"\"\"", "a string"},
      {"true", "a boolean"},
      {"false", "a boolean"},
      {"[4]", "an array"},
      {"[]", "an array"},
      {"{ v = 4 }", "a table"},
      {"1979-05-27", "a date or time"},
      {"07:32:00", "a date or time"},
      {"1979-05-27T07:32:00Z", "a date or time"},
  };
  for (const FieldLimit& f : field_limits()) {
    for (const Wrong& w : wrongs) {
      const std::string text =
          replace(builtin_text(f.scenario), f.file_line, std::string(f.field) + " = " + w.text);
      const std::string message = error_of([&] { parse_scenario(text, "my.toml"); });
      expect_error(message,
                   {"my.toml: [" + std::string(f.table) + "] " + f.field + " = ",
                    std::string("must be a number, not ") + w.type, f.allowed},
                   std::string(f.field) + " = " + w.text);
    }
    // A table header where the number should be.
    const std::string header = replace(builtin_text(f.scenario), f.file_line, "") +
                               fmt::format("\n[{}.{}]\nv = 1\n", f.table, f.field);
    expect_error(error_of([&] { parse_scenario(header, "my.toml"); }),
                 {fmt::format("my.toml: [{}] {} = {{ v = 1 }}", f.table, f.field),
                  "must be a number, not a table"},
                 std::string("[") + f.table + "." + f.field + "]");
  }
}

TEST(ScenarioTypesTest, ExciteModeMustBeAnIntegerInAFile) {
  for (const char* v : {"1.0", "2.0", "0.0", "1e0"}) {
    const std::string text =
        replace(builtin_text("mode1"), "excite_mode = 1", std::string("excite_mode = ") + v);
    expect_error(error_of([&] { parse_scenario(text, "my.toml"); }),
                 {std::string("my.toml: [initial] excite_mode = ") + v,
                  "must be an integer, not a floating-point number", "0 (none), 1 or 2"},
                 std::string("excite_mode = ") + v);
  }
}

TEST(ScenarioTypesTest, NameAndDescriptionMustBeStringsOfOneLine) {
  auto error_with = [](const std::string& from, const std::string& to) {
    return error_of([&] { parse_scenario(replace(builtin_text("paper"), from, to), "my.toml"); });
  };
  const std::string name_line = "name = \"paper\"";
  const std::string description_line = builtin_text("paper").substr(
      builtin_text("paper").find("description = "),
      builtin_text("paper").find('\n', builtin_text("paper").find("description = ")) -
          builtin_text("paper").find("description = "));
  for (const char* v : {"4", "true", "[\"a\"]", "{ a = 1 }", "1979-05-27", "4.5"}) {
    expect_error(error_with(name_line, std::string("name = ") + v),
                 {std::string("my.toml: name = "), "must be a string, not"},
                 std::string("name = ") + v);
    expect_error(error_with(description_line, std::string("description = ") + v),
                 {std::string("my.toml: description = "), "must be a string, not"},
                 std::string("description = ") + v);
  }
  expect_error(error_with(name_line, "name = \"\""), {"my.toml: name = \"\": must not be empty"},
               "empty name");
  expect_error(error_with(name_line, "name = \"a\\nb\""),
               {"my.toml: name = \"a\\nb\"", "must be letters"}, "name with a line break");
  expect_error(error_with(name_line, "name = \"" + std::string(65, 'n') + "\""),
               {"my.toml: name = \"nnn", "must be at most 64 characters"}, "long name");
  EXPECT_EQ(error_with(name_line, "name = \"" + std::string(64, 'n') + "\""), "");
  for (const char* d : {"\"a\\nb\"", "\"a\\rb\"", "\"\"\"\nfirst\nsecond\"\"\"", "\"a\\tb\"",
                        "\"red \\u001b[31m\""}) {
    expect_error(error_with(description_line, std::string("description = ") + d),
                 {"my.toml: description = ", "must be one line"},
                 std::string("description = ") + d);
  }
  expect_error(error_with(description_line, "description = \"" + std::string(201, 'd') + "\""),
               {"my.toml: description = ", "must be at most 200 bytes"}, "long description");
}

TEST(ScenarioTypesTest, TablesMustBeTables) {
  const std::string paper = builtin_text("paper");
  for (const char* section : {"parameters", "initial", "simulation"}) {
    // [[section]]: an array of tables.
    const std::string header = std::string("[") + section + "]";
    expect_error(error_of([&] {
                   parse_scenario(replace(paper, header, "[[" + std::string(section) + "]]"),
                                  "my.toml");
                 }),
                 {std::string("my.toml: ") + section + " = ", "must be a table", "not an array"},
                 std::string("[[") + section + "]]");
    // section = 4, its table gone.
    const auto at = paper.find(header);
    const auto next = paper.find("\n[", at + 1);
    const std::string without =
        paper.substr(0, at) + (next == std::string::npos ? "" : paper.substr(next + 1));
    expect_error(
        error_of([&] { parse_scenario(std::string(section) + " = 4\n" + without, "my.toml"); }),
        {std::string("my.toml: ") + section + " = 4: must be a table", "not an integer"},
        std::string(section) + " = 4");
  }
  // A field in the wrong table is pointed to its own.
  expect_error(error_of([&] {
                 parse_scenario(replace(paper, "[initial]", "[initial]\nm1 = 3"), "my.toml");
               }),
               {"my.toml: [initial] m1: belongs in the [parameters] table"}, "m1 in [initial]");
}

TEST(ScenarioTypesTest, OverrideNamesMustBeWhole) {
  for (const char* name : {".k", "parameters.", "parameters.dt", "simulation.k", "a.b.c", "K"}) {
    const Override set[] = {{name, "1"}};
    expect_error(error_of([&] { find_scenario("paper", set); }),
                 {std::string("--set ") + name + "=1: unknown field"}, name);
  }
  for (const char* text : {"", "=", "k", "=5", "k="}) {
    expect_error(error_of([&] { parse_override(text); }), {"expected name=value"},
                 std::string("--set '") + text + "'");
  }
}

TEST(ScenarioTypesTest, ControlCharactersNeverBreakTheLine) {
  const Override set[] = {{"k", "1\n2"}};
  expect_error(error_of([&] { find_scenario("paper", set); }), {"--set k = 1\\n2"}, "value");
  const Override name[] = {{"k\x1b[31m", "1"}};
  expect_error(error_of([&] { find_scenario("paper", name); }), {"--set k\\x1b[31m=1"}, "name");
  expect_error(
      error_of([&] { parse_scenario(builtin_text("paper") + "\"m\\n1\" = 3\n", "my.toml"); }),
      {"unknown key 'm\\n1'"}, "key");
  expect_error(error_of([&] { parse_scenario("m1 = = 4", "dir\nname.toml"); }),
               {"dir\\nname.toml:1:"}, "source");
  expect_error(error_of([&] { find_scenario("no\nsuch"); }), {"--scenario no\\nsuch"}, "name");
  // A long value is cut, not printed whole.
  const Override huge[] = {{"k", std::string(100000, '9') + "x"}};
  const std::string message = error_of([&] { find_scenario("paper", huge); });
  expect_error(message, {"--set k = 999", "..."}, "long value");
  EXPECT_LT(message.size(), 400u);
}

// Paths that are not scenario files: refused from stat alone, never opened.
class ScenarioFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::fresh_test_dir("modalbench-scenario-file-test"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ScenarioFileTest, FoldersFifosDevicesAndSocketsAreRefusedByKind) {
  namespace fs = std::filesystem;
  const fs::path folder = dir_ / "folder.toml";
  fs::create_directory(folder);
  const fs::path fifo = dir_ / "fifo.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path socket_path = dir_ / "socket.toml";
  const int sock = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", socket_path.c_str());
  const bool bound = ::bind(sock, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  const fs::path link_to_fifo = dir_ / "link-to-fifo.toml";
  fs::create_symlink(fifo, link_to_fifo);
  const fs::path link_to_folder = dir_ / "link-to-folder";
  fs::create_directory_symlink(folder, link_to_folder);
  struct Case {
    std::string path;
    std::string kind;
  };
  std::vector<Case> cases = {
      {folder.string(), "is a folder"},
      {fifo.string(), "is a FIFO (named pipe)"},
      {link_to_fifo.string(), "is a FIFO (named pipe)"},
      {link_to_folder.string(), "is a folder"},
      {"/dev/zero", "is a character device"},
      {"/dev/null", "is a character device"},
      {"/dev/urandom", "is a character device"},
      {dir_.string() + "/", "is a folder"},
      {".", "is a folder"},
      {"/", "is a folder"},
  };
  if (bound) cases.push_back({socket_path.string(), "is a socket"});
  // Opening the FIFO for reading would block: a regression ends the test
  // here instead of hanging it.
  ::alarm(20);
  for (const Case& c : cases) {
    expect_error(error_of([&] { find_scenario(c.path); }),
                 {c.path + ": " + c.kind + ", not a scenario file"}, c.path);
    const Override set[] = {{"k", "200"}};
    expect_error(error_of([&] { load_scenario_file(c.path, set); }), {c.path + ": " + c.kind},
                 c.path + " (load)");
  }
  ::alarm(0);
  ::close(sock);
}

TEST_F(ScenarioFileTest, MissingEmptyHugeAndDanglingFilesSayWhat) {
  namespace fs = std::filesystem;
  const fs::path dangling = dir_ / "dangling.toml";
  fs::create_symlink(dir_ / "nowhere.toml", dangling);
  expect_error(error_of([&] { find_scenario(dangling.string()); }),
               {dangling.string() + ": cannot read scenario file (No such file or directory)"},
               "dangling link");
  expect_error(error_of([&] { find_scenario((dir_ / "none.toml").string()); }),
               {"none.toml: cannot read scenario file"}, "missing");
  const fs::path empty = dir_ / "empty.toml";
  std::ofstream(empty).close();
  expect_error(error_of([&] { find_scenario(empty.string()); }),
               {empty.string() + ": missing [parameters] m1"}, "empty file");
  const fs::path huge = dir_ / "huge.toml";
  {
    std::ofstream out(huge);
    out << builtin_text("paper") << "\n#" << std::string(limits::kMaxFileBytes, 'x') << "\n";
  }
  expect_error(error_of([&] { find_scenario(huge.string()); }),
               {huge.string() + ": is ", "bytes, more than the 1048576"}, "huge file");
  const fs::path binary = dir_ / "binary.toml";
  std::ofstream(binary) << std::string("\0\xff\xfe\n", 4);
  expect_error(error_of([&] { find_scenario(binary.string()); }),
               {binary.string() + ":1:", "invalid TOML"}, "binary file");
  // A link to a regular file is a scenario file.
  const fs::path real = dir_ / "real.toml";
  std::ofstream(real) << builtin_text("paper");
  const fs::path link = dir_ / "link.toml";
  fs::create_symlink(real, link);
  EXPECT_EQ(find_scenario(link.string()).name, "paper");
  // A name too long for the file system is a path that cannot be read.
  expect_error(error_of([&] { find_scenario(std::string(5000, 'p')); }),
               {"--scenario ppp", "unknown scenario"}, "long name");
  expect_error(error_of([&] { find_scenario(std::string(5000, 'p') + ".toml"); }),
               {"cannot read scenario file (File name too long)"}, "long path");
}

TEST(ScenarioEmptyTest, EmptyScenarioNameIsAnError) {
  expect_error(error_of([] { find_scenario(""); }),
               {"--scenario '': empty; give a built-in scenario (paper,"}, "--scenario ''");
}

// Last in the file: the number of adversarial cases tried above.

}  // namespace
}  // namespace modalbench
