// Tests `modalbench analyze` on damped and forced scenarios (docs/model.md,
// section 8): the state-space eigenvalues, damping ratios, damped
// frequencies and steady state in its JSON and its text, and an undamped
// scenario's JSON unchanged from before damping existed.
#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support.h"

namespace {

namespace fs = std::filesystem;

using Result = modalbench::testing::CommandResult;
using modalbench::testing::read_text;

class AnalyzeDampedTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = modalbench::testing::fresh_test_dir("modalbench-analyze-damped"); }
  void TearDown() override { fs::remove_all(dir_); }

  nlohmann::json analyze_json(const std::string& args) {
    const Result r =
        modalbench::testing::run_command(MODALBENCH_CLI, "analyze " + args + " --json", dir_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }
  Result analyze_text(const std::string& args) {
    return modalbench::testing::run_command(MODALBENCH_CLI, "analyze " + args, dir_);
  }

  fs::path dir_;
};

void expect_relative(const nlohmann::json& v, double expected, double rel,
                     const std::string& what) {
  ASSERT_TRUE(v.is_number()) << what << ": " << v.dump();
  EXPECT_LE(std::abs(v.get<double>() - expected), rel * std::abs(expected))
      << what << ": " << v.get<double>() << " against " << expected;
}

// The 1 cm bob with c_theta = 0.1, c_x = 1 (docs/model.md, section 8),
// computed independently with NumPy.
constexpr double kLambda[4] = {-0.082205255569119021, 3.3625443062347493, -0.079233551395806762,
                               6.0095105016157815};
constexpr double kOmega[2] = {3.3635490059511421, 6.0100328139451245};
constexpr double kZeta[2] = {0.024440035041461534, 0.013183547219902119};
constexpr double kRel = 1e-8;

void expect_damped_modes(const nlohmann::json& j) {
  const auto& e = j["state_eigenvalues"];
  ASSERT_EQ(e.size(), 4u);
  for (std::size_t m = 0; m < 2; ++m) {
    expect_relative(e[2 * m][0], kLambda[2 * m], kRel, "Re lambda");
    expect_relative(e[2 * m][1], kLambda[2 * m + 1], kRel, "Im lambda");
    EXPECT_EQ(e[2 * m + 1][0], e[2 * m][0]);
    EXPECT_EQ(e[2 * m + 1][1].get<double>(), -e[2 * m][1].get<double>());
    expect_relative(j["damping_ratio"][m], kZeta[m], kRel, "zeta");
    expect_relative(j["damped_omega_rad_s"][m], kLambda[2 * m + 1], kRel, "omega_d");
    expect_relative(j["natural_omega_rad_s"][m], kOmega[m], kRel, "|lambda|");
  }
  EXPECT_EQ(j["damping_matrix"], nlohmann::json::parse("[[0.1, 0.0], [0.0, 1.0]]"));
  EXPECT_EQ(j["parameters"]["c_theta"], 0.1);
  EXPECT_EQ(j["parameters"]["c_x"], 1.0);
}

TEST_F(AnalyzeDampedTest, DampedJsonHasTheStateSpaceModes) {
  const nlohmann::json j = analyze_json("--scenario damped");
  expect_damped_modes(j);
  EXPECT_FALSE(j.contains("steady_state"));  // not forced
}

TEST_F(AnalyzeDampedTest, ForcedJsonHasTheSteadyState) {
  const nlohmann::json j = analyze_json("--scenario forced");
  expect_damped_modes(j);
  ASSERT_TRUE(j.contains("steady_state"));
  const auto& s = j["steady_state"];
  EXPECT_EQ(s["omega_rad_s"], 4.5);
  expect_relative(s["theta_amp"], 0.036551838383712135, kRel, "theta_amp");
  expect_relative(s["theta_phase"], -3.103894356849739, kRel, "theta_phase");
  expect_relative(s["x_amp"], 0.012332191218883631, kRel, "x_amp");
  expect_relative(s["x_phase"], -3.0371562427396923, kRel, "x_phase");
  EXPECT_EQ(j["parameters"]["F0"], 1.0);
  EXPECT_EQ(j["parameters"]["Omega"], 4.5);
}

// At the first natural frequency, |lambda_1|, given with all its digits: the
// team's resonant steady state (the `resonance` scenario's Omega is rounded
// to 8 decimals, which moves the phases in their 8th digit).
TEST_F(AnalyzeDampedTest, ResonantSteadyStateAtTheFirstNaturalFrequency) {
  const nlohmann::json j = analyze_json("--scenario resonance --set Omega=3.3635490059511421");
  const auto& s = j["steady_state"];
  expect_relative(s["theta_amp"], 0.075895814568556916, kRel, "theta_amp");
  expect_relative(s["theta_phase"], -1.5922793423394495, kRel, "theta_phase");
  expect_relative(s["x_amp"], 0.047275941751456059, kRel, "x_amp");
  expect_relative(s["x_phase"], -1.5652772027544775, kRel, "x_phase");
}

TEST_F(AnalyzeDampedTest, TextNamesTheDampedQuantities) {
  const Result r = analyze_text("--scenario forced");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"M q'' + C q' + K q = f sin(Omega t)", "State-space eigenvalues",
                        "-0.08220525557 +- 3.362544306 i", "-0.0792335514 +- 6.009510502 i",
                        "0.024440035", "0.013183547", "Steady state at Omega = 4.5 rad/s",
                        "theta: amplitude 0.03655183838 rad, phase -3.103894357 rad",
                        "x:     amplitude 0.01233219122 m, phase -3.037156243 rad",
                        "z(t) = exp(A t) (z0 - z_ss(0)) + z_ss(t)"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  }
}

// An undamped scenario: every field the JSON had before damping existed is
// there with the same value (tests/cli holds that JSON, written by the
// build before this change), and the new ones say "undamped".
TEST_F(AnalyzeDampedTest, UndampedJsonKeepsEveryExistingField) {
  for (const char* scenario : {"paper", "paper-point-mass", "stiff"}) {
    const nlohmann::json before = nlohmann::json::parse(
        read_text(fs::path(MODALBENCH_SOURCE_DIR) / "tests/cli" /
                  (std::string("analyze-") + scenario + "-before-damping.json")));
    ASSERT_FALSE(before.empty()) << scenario;
    const nlohmann::json now = analyze_json(std::string("--scenario ") + scenario);
    std::set<std::string> added;
    for (const auto& [key, value] : now.items()) {
      if (key == "parameters") {
        // The five of damping and forcing are recorded too, as 0.
        nlohmann::json old_ones = value;
        for (const char* added_key : {"c_theta", "c_x", "F0", "T0", "Omega"}) {
          EXPECT_EQ(value.value(added_key, -1.0), 0.0) << scenario << ": " << added_key;
          old_ones.erase(added_key);
        }
        EXPECT_EQ(old_ones, before[key]) << scenario << ": " << key;
      } else if (before.contains(key)) {
        EXPECT_EQ(value, before[key]) << scenario << ": " << key;
      } else {
        added.insert(key);
      }
    }
    for (const auto& [key, value] : before.items()) EXPECT_TRUE(now.contains(key)) << key;
    EXPECT_EQ(added, (std::set<std::string>{"damping_matrix", "damping_ratio", "damped_omega_rad_s",
                                            "natural_omega_rad_s", "state_eigenvalues"}))
        << scenario;
    for (std::size_t m = 0; m < 2; ++m) {
      EXPECT_EQ(now["damping_ratio"][m], 0.0);
      EXPECT_EQ(now["damped_omega_rad_s"][m], now["omega_rad_s"][m]);
      EXPECT_EQ(now["natural_omega_rad_s"][m], now["omega_rad_s"][m]);
      EXPECT_EQ(now["state_eigenvalues"][2 * m][0], 0.0);
      EXPECT_EQ(now["state_eigenvalues"][2 * m][1], now["omega_rad_s"][m]);
    }
  }
}

}  // namespace
