// `modalbench stability` through the binary: its JSON, its files, a crash
// counted as unstable, and its one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using modalbench::testing::CommandResult;
using modalbench::testing::expect_one_line_error;
using Json = nlohmann::json;

class StabilityCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = modalbench::testing::fresh_test_dir("modalbench-stab-test"); }
  void TearDown() override {
    unsetenv("MODALBENCH_TEST_FAULT");
    fs::remove_all(dir_);
  }
  CommandResult run(const std::string& args) {
    return modalbench::testing::run_command(MODALBENCH_CLI, args, dir_);
  }
  fs::path dir_;
};

const Json* variant(const Json& j, const std::string& name) {
  for (const Json& v : j["variants"]) {
    if (v["variant"] == name) return &v;
  }
  return nullptr;
}

// MuJoCo's semi-implicit Euler (its damping implicit) and RK4 on `paper`:
// each variant's fields, the boundary beside the theory, and the files.
TEST_F(StabilityCliTest, JsonFieldsAndFiles) {
  const fs::path out = dir_ / "out";
  const CommandResult r =
      run("stability --engine mujoco:euler --engine 'mujoco:rk*' --json --jobs 2 --out '" +
          out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["scenario"], "paper");
  EXPECT_NEAR(j["omega_2"].get<double>(), 6.010035, 1e-6);
  ASSERT_EQ(j["variants"].size(), 2u);
  const Json* euler = variant(j, "mujoco:euler");
  const Json* rk4 = variant(j, "mujoco:rk4");
  ASSERT_TRUE(euler && rk4);
  for (const Json* v : {euler, rk4}) {
    EXPECT_EQ((*v)["status"], "found");
    for (const char* key : {"dt_max", "omega_dt_max", "theory", "ratio"}) {
      ASSERT_TRUE((*v)[key].is_number()) << key;
    }
    EXPECT_NEAR((*v)["omega_dt_max"].get<double>(),
                (*v)["dt_max"].get<double>() * j["omega_2"].get<double>(), 1e-12);
    EXPECT_NEAR((*v)["ratio"].get<double>(), 1.0, 0.01);
    EXPECT_GT((*v)["trials"].get<int>(), 3);
  }
  EXPECT_NEAR((*euler)["theory"].get<double>(), 2.0, 1e-12);
  EXPECT_NEAR((*rk4)["theory"].get<double>(), 2.0 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(Json::parse(modalbench::testing::read_text(out / "stability.json")), j);
  const std::string csv = modalbench::testing::read_text(out / "stability.csv");
  EXPECT_EQ(csv.rfind("variant,scenario,status,dt_max,", 0), 0u) << csv;
  EXPECT_NE(csv.find("mujoco:rk4,paper,found,"), std::string::npos) << csv;
}

// A variant whose scheme has no known theory gets null, and a table row.
TEST_F(StabilityCliTest, NoTheoryIsNull) {
  const CommandResult r = run("stability --engine ode:quickstep --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_TRUE(j["variants"][0]["theory"].is_null());
  EXPECT_TRUE(j["variants"][0]["ratio"].is_null());
  const CommandResult t = run("stability --engine ode:quickstep");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("ode:quickstep"), std::string::npos) << t.out;
}

// An engine that crashes at every step (the test fault: SIGSEGV in each
// trial's process) is unstable at every dt tried, each crash recorded.
TEST_F(StabilityCliTest, ACrashIsUnstableAndRecorded) {
  setenv("MODALBENCH_TEST_FAULT", "mujoco:euler=segv", 1);
  const CommandResult r = run("stability --engine mujoco:euler --engine mujoco:rk4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  const Json* euler = variant(j, "mujoco:euler");
  ASSERT_TRUE(euler);
  EXPECT_EQ((*euler)["status"], "unstable_everywhere");
  EXPECT_TRUE((*euler)["dt_max"].is_null());
  ASSERT_FALSE((*euler)["trial_log"].empty());
  for (const Json& t : (*euler)["trial_log"]) {
    EXPECT_EQ(t["outcome"], "crashed");
    EXPECT_NE(t["message"].get<std::string>().find("Segmentation"), std::string::npos) << t;
  }
  EXPECT_EQ((*variant(j, "mujoco:rk4"))["status"], "found");  // the other variant is unharmed
}

TEST_F(StabilityCliTest, BadInputIsOneLineExit2) {
  expect_one_line_error(run("stability --engine nosuch:thing"), "--engine nosuch:thing");
  expect_one_line_error(run("stability --engine mujoco:euler --scenario nosuch"), "nosuch");
  expect_one_line_error(run("stability --engine mujoco:euler --set k=-1"), "k");
  expect_one_line_error(run("stability --engine mujoco:euler --jobs -1"), "--jobs");
  expect_one_line_error(run("stability --engine mujoco:euler --engine-opt nosuch=1"), "nosuch");
  const fs::path full = dir_ / "full";
  fs::create_directories(full);
  std::ofstream(full / "x") << "x";
  expect_one_line_error(run("stability --engine mujoco:euler --out '" + full.string() + "'"),
                        "holds x");
  expect_one_line_error(run("stability"), "--engine");
}

// `sweep --stability` writes every variant's search on every scenario of
// the sweep into RESULTS/stability/<scenario>/, and the report shows it: a
// table cell per variant and scenario, the theory beside it, and a variant
// unstable everywhere (here one that crashes at every step) shown as such.
TEST_F(StabilityCliTest, SweepStabilityAndTheReport) {
  setenv("MODALBENCH_TEST_FAULT", "mujoco:rk4=segv", 1);
  const fs::path results = dir_ / "results";
  const CommandResult s =
      run("sweep --engines mujoco:euler,mujoco:rk4 --scenarios paper,damped --dt 1e-2 "
          "--duration 5 --stability --jobs 2 --out '" +
          results.string() + "'");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  for (const char* scenario : {"paper", "damped"}) {
    const fs::path file = results / "stability" / scenario / "stability.json";
    ASSERT_TRUE(fs::exists(file)) << file;
    const Json j = Json::parse(modalbench::testing::read_text(file));
    EXPECT_EQ(j["scenario"], scenario);
    EXPECT_EQ(j["duration"], 5.0);
    ASSERT_EQ(j["variants"].size(), 2u);
    EXPECT_EQ((*variant(j, "mujoco:euler"))["status"], "found");
  }
  const Json paper = Json::parse(
      modalbench::testing::read_text(results / "stability" / "paper" / "stability.json"));
  EXPECT_EQ((*variant(paper, "mujoco:rk4"))["status"], "unstable_everywhere");
  const fs::path report = dir_ / "report";
  const CommandResult r = run("report '" + results.string() + "' --out '" + report.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = modalbench::testing::read_text(report / "README.md");
  const auto at = md.find("## Stability boundary");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, 4000);
  EXPECT_NE(section.find("mujoco:euler"), std::string::npos) << section;
  EXPECT_NE(section.find("; theory 2)"), std::string::npos) << section;  // the theory beside it
  EXPECT_NE(section.find("unstable at every dt tried"), std::string::npos) << section;
  // The findings, computed: mujoco:euler is the only boundary found on each
  // scenario, and semi-implicit Euler's is within 2 % of its theory.
  EXPECT_NE(section.find("2 of the 2 boundaries found where the variant's scheme has a theory "
                         "are within 2 % of it."),
            std::string::npos)
      << section;
  EXPECT_NE(section.find("The largest step found on paper: mujoco:euler"), std::string::npos)
      << section;
  EXPECT_TRUE(fs::exists(report / "data" / "stability.csv"));
}

// A run too short for the growth test to resolve growth of the limit's size
// (Simbody's adaptive RKM over 0.5 s) is undecided, saying by how much,
// never unstable at every step; over 2 s the same variant decides as before.
TEST_F(StabilityCliTest, ARunTooShortToResolveGrowthIsUndecided) {
  const CommandResult r = run("stability --engine simbody:rkm-adaptive --set duration=0.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  const Json* v = variant(j, "simbody:rkm-adaptive");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ((*v)["status"], "undecided");
  EXPECT_TRUE((*v)["dt_max"].is_null());
  const std::string message = (*v)["message"].get<std::string>();
  EXPECT_NE(message.find("run too short to resolve growth of"), std::string::npos) << message;
  EXPECT_NE(message.find("the fit's resolution is"), std::string::npos) << message;
  EXPECT_EQ((*v)["trial_log"].back()["outcome"], "undecided");
  const CommandResult longer =
      run("stability --engine simbody:rkm-adaptive --set duration=2 --json");
  ASSERT_EQ(longer.exit_code, 0) << longer.err;
  const Json k = Json::parse(longer.out);
  const Json* decided = variant(k, "simbody:rkm-adaptive");
  ASSERT_NE(decided, nullptr);
  EXPECT_EQ((*decided)["status"], "stable_at_cap");
  for (const Json& t : (*decided)["trial_log"]) EXPECT_EQ(t["outcome"], "stable") << t.dump();
}

}  // namespace
