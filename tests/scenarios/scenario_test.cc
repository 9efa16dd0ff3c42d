// Tests scenarios/scenario: the built-in scenarios, overrides, every rule
// between fields with the message it gives, and the paths that are not
// scenario files.
#include "scenarios/scenario.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/modal.h"
#include "tests/scenarios/scenario_support.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using scenario_testing::builtin_text;
using scenario_testing::error_of;
using scenario_testing::expect_error;
using scenario_testing::replace;
using testing::kDeg;
using testing::paper_with_bob;

TEST(ScenarioTest, BuiltinsAreTheFilesOfTheScenariosFolder) {
  std::vector<std::string> names;
  for (const BuiltinScenario& b : builtin_scenarios()) names.emplace_back(b.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"paper", "paper-point-mass", "large-amplitude", "mode1",
                                      "mode2", "stiff", "damped", "forced", "resonance",
                                      "spherical", "spherical-large", "spherical-damped"}));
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
  EXPECT_DOUBLE_EQ(s.initial_state().theta(), 5 * kDeg);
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
               {dangling.string() + ": cannot read (No such file or directory)"}, "dangling link");
  expect_error(error_of([&] { find_scenario((dir_ / "none.toml").string()); }),
               {"none.toml: cannot read"}, "missing");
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
               {"cannot read (File name too long)"}, "long path");
}

TEST(ScenarioEmptyTest, EmptyScenarioNameIsAnError) {
  expect_error(error_of([] { find_scenario(""); }),
               {"--scenario '': empty; give a built-in scenario (paper,"}, "--scenario ''");
}

}  // namespace
}  // namespace modalbench
