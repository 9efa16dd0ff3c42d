// `modalbench cost` through the binary, on a synthetic results folder and
// benchmark JSON: its tables, JSON and CSV, and its one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using modalbench::testing::CommandResult;
using modalbench::testing::expect_one_line_error;
using modalbench::testing::read_text;
using Json = nlohmann::ordered_json;

class CostCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = modalbench::testing::fresh_test_dir("modalbench-cost-test");
    fs::create_directories(dir_ / "results");
    // mujoco:rk4 on paper as a fourth-order power law, e = 1e5 dt^4, at 400
    // ns per step; ode:step as first order, e = 0.5 dt, at 900 ns.
    Json summary = Json::array();
    Json benchmarks = Json::array();
    for (const auto& [variant, c, p, ns] :
         {std::tuple{"mujoco:rk4", 1e5, 4.0, 400.0}, std::tuple{"ode:step", 0.5, 1.0, 900.0}}) {
      const std::string v = variant;
      for (double dt : {1e-2, 3e-3, 1e-3, 3e-4}) {
        const double e = c * std::pow(dt, p);
        summary.push_back({{"engine", v.substr(0, v.find(':'))},
                           {"variant", v.substr(v.find(':') + 1)},
                           {"scenario", "paper"},
                           {"dt", dt},
                           {"folder", fmt::format("{}__paper__dt{}", v, dt)},
                           {"status", "ok"},
                           {"steps", static_cast<int>(std::lround(2.0 / dt))},
                           {"rms_theta_vs_nonlinear", e},
                           {"rms_theta_vs_nonlinear_normalized", e / 0.087},
                           {"dynamics_evaluations_per_step", v == "mujoco:rk4" ? 4 : 1}});
        const std::string name = dt == 1e-3 ? fmt::format("step/{}/paper", v)
                                            : fmt::format("step/{}/paper/dt={}", v, dt);
        benchmarks.push_back({{"name", name},
                              {"run_name", name},
                              {"run_type", "iteration"},
                              {"iterations", 1000},
                              {"real_time", ns},
                              {"cpu_time", ns},
                              {"time_unit", "ns"},
                              {"dt", dt}});
        // With repetitions, Google Benchmark adds aggregates whose counters
        // are statistics of the counter: the coefficient of variation's dt
        // is 0, which must not become the benchmark's step.
        benchmarks.push_back({{"name", name + "_cv"},
                              {"run_name", name},
                              {"run_type", "aggregate"},
                              {"aggregate_name", "cv"},
                              {"repetitions", 3},
                              {"iterations", 3},
                              {"real_time", 0.01},
                              {"cpu_time", 0.01},
                              {"time_unit", "ns"},
                              {"dt", 0.0}});
      }
    }
    std::ofstream(dir_ / "results" / "summary.json") << summary.dump(1);
    std::ofstream(dir_ / "bench.json")
        << Json{{"context", {{"date", "today"}}}, {"benchmarks", benchmarks}}.dump(1);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // `args` with every {} the test's folder.
  CommandResult run(const std::string& args) {
    std::string a = args;
    for (auto at = a.find("{}"); at != std::string::npos; at = a.find("{}", at)) {
      a.replace(at, 2, dir_.string());
    }
    return modalbench::testing::run_command(MODALBENCH_CLI, a, dir_);
  }
  fs::path dir_;
};

TEST_F(CostCliTest, JsonHasEveryTargetOfEveryVariant) {
  const CommandResult r = run("cost {}/results --bench {}/bench.json --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["engine"], "mujoco");
  ASSERT_EQ(j[0]["targets"].size(), 3u);
  // 1e-6 rad at dt = (1e-11)^(1/4) = 1.78e-3, 400 ns per step.
  const double dt = std::pow(1e-6 / 1e5, 0.25);
  EXPECT_EQ(j[0]["targets"][1]["reach"], "interpolated");
  EXPECT_NEAR(j[0]["targets"][1]["cpu_seconds_per_simulated_second"].get<double>(), 400e-9 / dt,
              1e-9 * 400e-9 / dt);
  EXPECT_NEAR(j[0]["targets"][1]["dynamics_evaluations_per_simulated_second"].get<double>(), 4 / dt,
              1e-9 * 4 / dt);
  EXPECT_EQ(j[0]["dynamics_evaluations_per_step"], 4);
  // First order at 0.5 dt: 1e-3 at dt 2e-3, never 1e-6 on this ladder.
  EXPECT_EQ(j[1]["targets"][0]["reach"], "interpolated");
  EXPECT_EQ(j[1]["targets"][1]["reach"], "not_reached");
  EXPECT_EQ(j[1]["targets"][2]["reach"], "not_reached");
  // paper is built in: its own dt, 1e-3, gives the efficiency.
  EXPECT_EQ(j[0]["efficiency"]["dt"], 1e-3);
  EXPECT_NEAR(j[0]["efficiency"]["per_rad"].get<double>(), 1.0 / (1e5 * 1e-12 * 400e-6),
              1e-6 / (1e5 * 1e-12 * 400e-6));
}

TEST_F(CostCliTest, TablesAndCsv) {
  const CommandResult r = run("cost {}/results --bench {}/bench.json --out {}/cost.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| mujoco:rk4 | 4 |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not reached"), std::string::npos) << r.out;
  const std::string csv = read_text(dir_ / "cost.csv");
  EXPECT_EQ(csv.rfind("engine,variant,scenario,rms_theta,reach,", 0), 0u) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // header + 2 variants x 3 targets
}

TEST_F(CostCliTest, BadInputIsOneLineNamingTheOption) {
  expect_one_line_error(run("cost {}/nowhere --bench {}/bench.json"),
                        "nowhere: no such results folder");
  fs::create_directories(dir_ / "empty");
  expect_one_line_error(run("cost {}/empty --bench {}/bench.json"),
                        "summary.json: cannot read (No such file or directory)");
  // A summary of another shape, and a damaged manifest, name the file and the field.
  fs::create_directories(dir_ / "bad");
  std::ofstream(dir_ / "bad" / "summary.json") << R"([{"engine": "mujoco", "variant": 4}])";
  expect_one_line_error(run("cost {}/bad --bench {}/bench.json"),
                        "summary.json: [0].variant holds 4: must be text");
  std::ofstream(dir_ / "results" / "manifest.json") << R"({"inputs": {"engines": 3}})";
  expect_one_line_error(run("cost {}/results --bench {}/bench.json"),
                        "manifest.json: inputs.engines holds 3: must be a non-empty list of text");
  fs::remove(dir_ / "results" / "manifest.json");
  std::ofstream(dir_ / "bad.json") << "not json";
  expect_one_line_error(run("cost {}/results --bench {}/bad.json"), "bad.json: is not JSON");
  expect_one_line_error(run("cost {}/results --bench {}/bench.json --scenario stiff"),
                        "--scenario: 'stiff' is not a scenario of");
  std::ofstream(dir_ / "other.json")
      << R"({"context": {}, "benchmarks": [{"name": "step/dart:step/stiff", "cpu_time": 1,
             "time_unit": "ns", "dt": 0.001}]})";
  expect_one_line_error(run("cost {}/results --bench {}/other.json"), "no sweep job has a step/");
  const CommandResult missing = run("cost {}/results");
  EXPECT_EQ(missing.exit_code, 2);
}

}  // namespace
