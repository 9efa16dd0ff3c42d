// `modalbench frf` through the binary: its files, its refusals and its
// one-line errors for every option.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/modal.h"
#include "scenarios/scenario.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using modalbench::testing::CommandResult;
using modalbench::testing::expect_one_line_error;
using modalbench::testing::read_text;

class FrfCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = modalbench::testing::fresh_test_dir("modalbench-frf-test"); }
  void TearDown() override { fs::remove_all(dir_); }
  CommandResult run(const std::string& args) {
    return modalbench::testing::run_command(MODALBENCH_CLI, args, dir_);
  }
  fs::path dir_;
};

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    std::string cell;
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// MuJoCo's Euler on a short grid at a coarse step (cheap), once with one job
// and once with two: the same files, bit for bit, and their shape.
TEST_F(FrfCliTest, WritesTheSameFilesAtAnyJobs) {
  const std::string common = "frf --engine mujoco:euler --dt 1e-2 --omega 4.5,3.3,6 --out ";
  const CommandResult one = run(common + "'" + (dir_ / "one").string() + "' --jobs 1");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const CommandResult two = run(common + "'" + (dir_ / "two").string() + "' --jobs 2");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  for (const char* f : {"frf.csv", "frf.json"}) {
    EXPECT_EQ(read_text(dir_ / "one" / f), read_text(dir_ / "two" / f)) << f;
  }

  const auto rows = csv_rows(read_text(dir_ / "one" / "frf.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{
                         "omega", "theta_amp", "theta_phase", "x_amp", "x_phase", "theta_amp_lin",
                         "theta_phase_lin", "x_amp_lin", "x_phase_lin", "theta_amp_ref",
                         "theta_phase_ref", "x_amp_ref", "x_phase_ref", "status"}));
  const modalbench::Scenario s = modalbench::find_scenario("forced");
  const std::vector<double> sorted{3.3, 4.5, 6.0};
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 14u);
    EXPECT_EQ(std::stod(rows[i][0]), sorted[i - 1]);
    EXPECT_EQ(rows[i][13], "ok");
    modalbench::Parameters p = s.parameters;
    p.Omega = sorted[i - 1];
    const modalbench::SteadyState lin = modalbench::steady_state(p, p.Omega);
    // The exact columns are steady_state's, every digit (17 significant).
    EXPECT_EQ(std::stod(rows[i][5]), lin.theta.amplitude);
    EXPECT_EQ(std::stod(rows[i][6]), lin.theta.phase);
    EXPECT_EQ(std::stod(rows[i][7]), lin.x.amplitude);
    EXPECT_EQ(std::stod(rows[i][8]), lin.x.phase);
    for (std::size_t c = 1; c < 13; ++c) {
      const double v = std::stod(rows[i][c]);
      EXPECT_TRUE(std::isfinite(v)) << rows[i][c];
      if (c % 2 == 0) {
        EXPECT_TRUE(v > -M_PI && v <= M_PI) << v;  // phases
      }
    }
  }
  const auto j = nlohmann::json::parse(read_text(dir_ / "one" / "frf.json"));
  EXPECT_EQ(j["engine"], "mujoco");
  EXPECT_EQ(j["variant"], "euler");
  EXPECT_EQ(j["scenario"], "forced");
  EXPECT_EQ(j["dt"], 1e-2);
  EXPECT_EQ(j["parameters"]["F0"], 1.0);
  EXPECT_EQ(j["parameters"]["c_x"], 1.0);
  EXPECT_TRUE(j["parameters"]["Omega"].is_null());
  EXPECT_EQ(j["grid"]["source"], "--omega");
  EXPECT_EQ(j["grid"]["omega"].size(), 3u);
  EXPECT_EQ(j["points"].size(), 3u);
  ASSERT_EQ(j["peaks"].size(), 2u);
  // Each mode's frequencies under analyze's names: the undamped omega,
  // |lambda| and Im(lambda) of the damped system's eigenvalues.
  const modalbench::DampedModes damped = modalbench::solve_damped_modes(s.parameters);
  const modalbench::ModalSolution undamped = modalbench::solve_modes(s.parameters);
  for (int m = 0; m < 2; ++m) {
    const auto& peak = j["peaks"][static_cast<std::size_t>(m)];
    EXPECT_EQ(peak["omega_rad_s"], undamped.omega(m));
    EXPECT_NEAR(peak["natural_omega_rad_s"].get<double>(), std::abs(damped.eigenvalues(2 * m)),
                1e-12 * undamped.omega(m));
    EXPECT_EQ(peak["damped_omega_rad_s"], std::abs(damped.eigenvalues(2 * m).imag()));
  }
  for (const auto& peak : j["peaks"]) {
    EXPECT_TRUE(peak["exact"]["found"].get<bool>());
    for (const char* k : {"engine", "reference", "engine_shift", "engine_height_error",
                          "reference_shift", "reference_height_error"}) {
      EXPECT_TRUE(peak.contains(k)) << k;
    }
  }
}

TEST_F(FrfCliTest, RefusesAScenarioWithoutDampingOrForcing) {
  expect_one_line_error(run("frf --engine mujoco:euler --scenario paper --out x"),
                        "a frequency response needs damping: set c_theta or c_x");
  expect_one_line_error(run("frf --engine mujoco:euler --scenario damped --out x"),
                        "a frequency response needs forcing: set F0 or T0");
  expect_one_line_error(run("frf --engine mujoco:euler --set c_theta=0 --set c_x=0 --out x"),
                        "needs damping");
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(FrfCliTest, BadInputIsOneLineNamingTheOption) {
  const std::string out = " --out '" + (dir_ / "out").string() + "'";
  const std::string e = "frf --engine mujoco:euler";
  expect_one_line_error(run("frf --engine nosuch:thing" + out), "nosuch");
  expect_one_line_error(run("frf --omega 4.5" + out), "--engine");
  expect_one_line_error(run(e), "--out");
  expect_one_line_error(run(e + " --scenario nosuch" + out), "nosuch");
  expect_one_line_error(run(e + " --set nosuch=1" + out), "nosuch");
  expect_one_line_error(run(e + " --set F0=abc" + out), "F0");
  for (const char* dt : {"0", "-1e-3", "abc", "nan", "2"}) {
    expect_one_line_error(run(e + " --dt " + dt + out), "--dt");
  }
  // So small a step that a point would take more than the most steps a run may.
  expect_one_line_error(run(e + " --dt 1e-7" + out), "--dt");
  for (const char* omega : {"abc", "1,,2", "0", "nan", "1e5", "4.5,4.5", "''"}) {
    expect_one_line_error(run(e + " --omega " + omega + out), "--omega");
  }
  for (const char* jobs : {"-1", "abc", "1.5"}) {
    expect_one_line_error(run(e + " --jobs " + jobs + out), "--jobs");
  }
  expect_one_line_error(run(e + " --out ''"), "--out");
  // The engine's own refusal: MuJoCo and the point-mass bob.
  expect_one_line_error(run(e + " --set bob_radius=0" + out), "mujoco:euler");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(FrfCliTest, OutMustBeNewOrAnEmptyFolder) {
  const std::string e = "frf --engine mujoco:euler --dt 1e-2 --omega 4.5 --out ";
  fs::create_directories(dir_ / "full");
  std::ofstream(dir_ / "full" / "keep.txt") << "mine\n";
  expect_one_line_error(run(e + "'" + (dir_ / "full").string() + "'"), "holds keep.txt");
  EXPECT_EQ(read_text(dir_ / "full" / "keep.txt"), "mine\n");
  std::ofstream(dir_ / "file") << "mine\n";
  expect_one_line_error(run(e + "'" + (dir_ / "file").string() + "'"), "not a folder");
  expect_one_line_error(run(e + "'" + (dir_ / "no" / "such").string() + "'"), "does not exist");

  fs::create_directories(dir_ / "empty");
  const CommandResult r = run(e + "'" + (dir_ / "empty").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "empty" / "frf.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "empty" / "frf.json"));
}

}  // namespace
