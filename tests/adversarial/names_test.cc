// The adversarial suite, names: a scenario, engine, variant or tool name
// becomes a folder's name, so '.', '..', dots only or a '/' are refused
// (a file's stem too) before anything is written, and a legal output name
// of up to 255 bytes works.
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/names.h"
#include "engines/registry.h"
#include "scenarios/scenario.h"
#include "tests/adversarial/adversarial.h"

namespace modalbench::adversarial {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::expect_one_line_error;

// A scenario file with `name_line` (none if empty) and paper's parameters.
std::string scenario_text(const std::string& name_line) {
  return name_line +
         "\n[parameters]\nm1 = 4\nm2 = 6\nk = 100\nL = 0.4\na = 0.2\ng = 9.81\n"
         "bob_radius = 0.01\n[initial]\ntheta0_deg = 5\nx0 = 0.02\nthetadot0 = 0\nxdot0 = 0\n"
         "[simulation]\nduration = 0.05\ndt = 1e-2\n";
}

class NamesTest : public AdversarialTest {
 protected:
  // An earlier sweep's results, which a bad name must never touch.
  void SetUp() override {
    AdversarialTest::SetUp();
    const Result r =
        run("sweep --engines mujoco:euler --scenarios paper --dt 1e-2 --duration 0.05 "
            "--out results");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  std::string sweep_with(const std::string& file) {
    return fmt::format(
        "sweep --engines mujoco:euler --scenarios './{}' --dt 1e-2 --duration 0.05 --stability "
        "--out results --resume",
        file);
  }
};

// name = ".", "..", "...", with a '/', or empty: refused with the rule,
// naming the file, and the results folder left as it was.
TEST_F(NamesTest, AScenarioNameThatIsNoNameIsRefused) {
  const auto before = snapshot(dir_);
  for (const std::string name : {".", "..", "...", "a/b", "../results", "/tmp", "a b"}) {
    SCOPED_TRACE(name);
    std::ofstream(dir_ / "bad.toml") << scenario_text(fmt::format("name = \"{}\"", name));
    const Result r = run(sweep_with("bad.toml"));
    expect_one_line_error(r, "./bad.toml: name = \"" + name + "\": must be letters, digits");
    EXPECT_NE(r.err.find("not made of dots only"), std::string::npos) << r.err;
  }
  fs::remove(dir_ / "bad.toml");
  expect_all_still_there(before, dir_);
}

// A file "...toml" with no name line has the stem "..": refused the same
// way, naming the file and saying to give a name line.
TEST_F(NamesTest, AFileStemThatIsNoNameIsRefused) {
  std::ofstream(dir_ / "...toml") << scenario_text("");
  std::ofstream(dir_ / "..toml") << scenario_text("");
  const auto before = snapshot(dir_);
  for (const char* file : {"...toml", "..toml"}) {
    SCOPED_TRACE(file);
    const Result r = run(sweep_with(file));
    expect_one_line_error(r, fmt::format("./{}: the file's name gives the name", file));
    EXPECT_NE(r.err.find("give a name = line"), std::string::npos) << r.err;
  }
  expect_all_still_there(before, dir_);
  // The same file with a name line runs, into stability/<that name>.
  std::ofstream(dir_ / "...toml") << scenario_text("name = \"a.b\"");
  std::string args = sweep_with("...toml");
  args.replace(args.find("--out results --resume"), std::string::npos, "--out other");
  const Result r = run(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "other" / "stability" / "a.b" / "stability.json"));
}

// score's tool and variant names follow the same rule.
TEST_F(NamesTest, AToolNameThatIsNoNameIsRefused) {
  std::ofstream(dir_ / "t.csv") << "t,theta,x,thetadot,xdot\n0,0.0872664626,0.02,0,0\n";
  const auto before = snapshot(dir_);
  for (const char* name : {"..:x", "tool:..", "a/b:x", "tool:."}) {
    SCOPED_TRACE(name);
    const Result r = run(
        fmt::format("score --trajectory t.csv --scenario paper --name '{}' --out results", name));
    expect_one_line_error(r, "not made of dots only");
  }
  expect_all_still_there(before, dir_);
}

// Every name the tools make folders of obeys the rule: engines, variants
// and the built-in scenarios.
TEST(NameRuleTest, EveryRegisteredNameIsAName) {
  for (const Engine* e : registered_engines()) EXPECT_TRUE(is_name(e->name)) << e->name;
  for (const EngineVariant& ev : all_variants()) {
    EXPECT_TRUE(is_name(ev.engine->name)) << ev.full_name();
    EXPECT_TRUE(is_name(ev.variant->name)) << ev.full_name();
  }
  for (const BuiltinScenario& s : builtin_scenarios()) EXPECT_TRUE(is_name(s.name)) << s.name;
}

TEST(NameRuleTest, TheRule) {
  for (const char* good : {"paper", "a.b", ".hidden", "x..y", "A-Z_0.9", "-"}) {
    EXPECT_TRUE(is_name(good)) << good;
  }
  for (const char* bad : {"", ".", "..", "...", "a/b", "/", "a b", "a\nb", "é", "a:b"}) {
    EXPECT_FALSE(is_name(bad)) << bad;
  }
  EXPECT_EQ(child_path("stability", "paper", "scenario"), fs::path("stability/paper"));
  EXPECT_THROW(child_path("stability", "..", "scenario"), InputError);
  EXPECT_THROW(child_path("stability", "a/../..", "scenario"), InputError);
}

// An output name of 255 bytes, legal on Linux, works for report, merge and
// compare: their staging and temporary names fit.
TEST_F(NamesTest, A255ByteOutputNameWorks) {
  for (const char* command : {"report results", "merge results", "compare results results"}) {
    SCOPED_TRACE(command);
    const std::string out = std::string(255, command[0]);
    const Result r = run(fmt::format("{} --out '{}'", command, out));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_directory(dir_ / out));
    // Again: an earlier output of its kind is replaced, through a staging
    // name of the same length.
    const Result again = run(fmt::format("{} --out '{}'", command, out));
    EXPECT_EQ(again.exit_code, 0) << again.err;
  }
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".partial-"), std::string::npos)
        << entry.path();
  }
}

}  // namespace
}  // namespace modalbench::adversarial
