// Tests the timing binary without timing anything: every registered variant
// has its benchmarks; a short run gives Google Benchmark's JSON with the
// counters and the context; `modalbench timing` and `workprecision` read it;
// Google Benchmark's own compare.py reads it unchanged. No test asserts a
// time.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engines/registry.h"
#include "scenarios/scenario.h"
#include "tests/engines/precision.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using modalbench::testing::CommandResult;
using modalbench::testing::read_text;

// Google Benchmark's JSON has "error_occurred" only for a benchmark that
// reported one.
class BenchTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = modalbench::testing::fresh_test_dir("modalbench-bench-test"); }
  void TearDown() override { fs::remove_all(dir_); }

  CommandResult bench(const std::string& args) {
    return modalbench::testing::run_command(MODALBENCH_BENCH, args, dir_);
  }
  CommandResult cli(const std::string& args) {
    return modalbench::testing::run_command(MODALBENCH_CLI, args, dir_);
  }

  // A short run of `filter`, as JSON in `file`.
  Json short_run(const std::string& filter, const fs::path& file, const std::string& extra = "") {
    const CommandResult r = bench(
        fmt::format("--benchmark_filter='{}' --benchmark_min_time=0.001 --benchmark_format=json "
                    "--benchmark_out='{}' {}",
                    filter, file.string(), extra));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return Json::parse(read_text(file));
  }

  fs::path dir_;
};

TEST_F(BenchTest, EveryRegisteredVariantHasItsBenchmarks) {
  const CommandResult r = bench("--benchmark_list_tests");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::set<std::string> listed;
  std::string::size_type start = 0;
  for (auto end = r.out.find('\n'); end != std::string::npos; end = r.out.find('\n', start)) {
    listed.insert(r.out.substr(start, end - start));
    start = end + 1;
  }
  const auto variants = modalbench::all_variants();
  ASSERT_FALSE(variants.empty());
  for (const auto& ev : variants) {
    const std::string v = ev.full_name();
    if (!ev.engine->external_folder.empty()) {
      // Timed by its driver (manual time, in the name), on `paper` alone, with
      // no engine_step/ or overhead/ (docs/timing.md).
      EXPECT_TRUE(listed.contains(fmt::format("step/{}/paper/manual_time", v))) << v;
      for (const char* dt : {"0.01", "0.003", "0.0003", "0.0001"}) {
        EXPECT_TRUE(listed.contains(fmt::format("step/{}/paper/dt={}/manual_time", v, dt)))
            << v << " " << dt;
      }
      EXPECT_TRUE(listed.contains(fmt::format("step_readback/{}/paper/manual_time", v))) << v;
      EXPECT_FALSE(listed.contains(fmt::format("step/{}/stiff/manual_time", v))) << v;
      EXPECT_FALSE(listed.contains(fmt::format("engine_step/{}/paper", v))) << v;
      EXPECT_FALSE(listed.contains(fmt::format("overhead/{}/paper", v))) << v;
      continue;
    }
    for (const auto& s : modalbench::builtin_scenarios()) {
      // Unless the variant refuses the scenario (RefusedScenarioIsSkippedWithItsReason).
      const modalbench::Scenario sc = modalbench::find_scenario(std::string(s.name));
      const bool refused = !ev.engine->build(sc, *ev.variant, sc.dt, {}).simulation;
      EXPECT_EQ(listed.contains(fmt::format("step/{}/{}", v, s.name)), !refused)
          << v << " " << s.name;
    }
    for (const char* dt : {"0.01", "0.003", "0.0003", "0.0001"}) {
      EXPECT_TRUE(listed.contains(fmt::format("step/{}/paper/dt={}", v, dt))) << v << " " << dt;
    }
    EXPECT_TRUE(listed.contains(fmt::format("step_readback/{}/paper", v))) << v;
    EXPECT_TRUE(listed.contains(fmt::format("engine_step/{}/paper", v))) << v;
    EXPECT_TRUE(listed.contains(fmt::format("overhead/{}/paper", v))) << v;
  }
  // The floor is core's planar steps: the planar scenarios only.
  for (const auto& s : modalbench::builtin_scenarios()) {
    const bool planar = modalbench::find_scenario(std::string(s.name)).parameters.joint ==
                        modalbench::Joint::kHinge;
    EXPECT_EQ(listed.contains(fmt::format("floor/rk4/{}", s.name)), planar) << s.name;
    EXPECT_EQ(listed.contains(fmt::format("floor/semi-implicit-euler/{}", s.name)), planar)
        << s.name;
  }
}

// A scenario a variant refuses (the point-mass bob, for the engines that
// need rotational inertia) is not registered to fail with "ERROR OCCURRED":
// it is skipped, with the refusal in the context (the console's header and
// the JSON's), and nothing on stderr.
TEST_F(BenchTest, RefusedScenarioIsSkippedWithItsReason) {
  std::string refusing;
  for (const auto& ev : modalbench::all_variants()) {
    const modalbench::Scenario s = modalbench::find_scenario("paper-point-mass");
    if (!ev.engine->build(s, *ev.variant, s.dt, {}).simulation) {
      refusing = ev.full_name();
      break;
    }
  }
  if (refusing.empty()) GTEST_SKIP() << "no registered variant refuses paper-point-mass";
  const std::string name = fmt::format("step/{}/paper-point-mass", refusing);
  const CommandResult listed = bench("--benchmark_list_tests");
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_EQ(listed.out.find(name + "\n"), std::string::npos) << name;
  EXPECT_EQ(listed.err, "");
  const Json j = short_run("^step/[^/]*/paper-point-mass$", dir_ / "b.json");
  const Json& context = j["context"];
  ASSERT_TRUE(context.contains("skipped." + name)) << context.dump();
  const std::string reason = context["skipped." + name];
  EXPECT_NE(reason.find("bob_radius"), std::string::npos) << reason;
  for (const Json& b : j["benchmarks"]) {
    EXPECT_FALSE(b.contains("error_occurred")) << b.dump();
    const std::string ran = b["name"];
    EXPECT_NE(ran, name);
  }
}

// Every variant's step/ benchmark on `paper` runs (no error, no refusal),
// with its counters; the context names the build and every engine.
TEST_F(BenchTest, ShortRunGivesJsonWithCountersAndContext) {
  const Json j = short_run("^step/[^/]*/paper(/manual_time)?$|^floor/rk4/paper$", dir_ / "b.json");
  const Json& context = j["context"];
  for (const char* key : {"modalbench_commit", "build_type", "cxx_flags", "compiler", "cpu_model",
                          "reset", "num_cpus", "mhz_per_cpu"}) {
    EXPECT_TRUE(context.contains(key)) << key;
  }
  EXPECT_EQ(context["reset"], "duration");
  EXPECT_EQ(context["random_interleaving"], "true (modalbench-bench's default)");
  // How busy the machine was as the run started and ended: three numbers.
  for (const char* key : {"load_average_before", "load_average_after"}) {
    ASSERT_TRUE(context.contains(key)) << key << ": " << context.dump();
    std::istringstream load(context[key].get<std::string>());
    double one = -1, five = -1, fifteen = -1;
    std::string rest;
    EXPECT_TRUE(load >> one >> five >> fifteen) << key << ": " << context[key];
    EXPECT_FALSE(load >> rest) << key << ": " << context[key];
    EXPECT_GE(std::min({one, five, fifteen}), 0.0) << key << ": " << context[key];
  }
  for (const modalbench::Engine* e : modalbench::registered_engines()) {
    const std::string version = fmt::format("engine.{}.version", e->name);
    ASSERT_TRUE(context.contains(version)) << version;
    EXPECT_EQ(context[version].get<std::string>().find("unknown"), std::string::npos)
        << context[version];
    // Its precision's first word names its type (tests/engines/precision.h).
    const std::string precision = context[fmt::format("engine.{}.precision", e->name)];
    EXPECT_TRUE(modalbench::testing::parse_precision(precision)) << e->name << ": " << precision;
  }
  std::set<std::string> ran;
  for (const Json& b : j["benchmarks"]) {
    const std::string name = b["name"];
    ran.insert(name);
    EXPECT_FALSE(b.contains("error_occurred")) << name << ": " << b.dump();
    EXPECT_GT(b["iterations"].get<double>(), 0) << name;
    EXPECT_GT(b["items_per_second"].get<double>(), 0) << name;
    EXPECT_EQ(b["dt"].get<double>(), 1e-3) << name;
    // Simulated seconds per second: steps per second times dt.
    EXPECT_NEAR(b["real_time_factor"].get<double>(), 1e-3 * b["items_per_second"].get<double>(),
                1e-9 * b["real_time_factor"].get<double>())
        << name;
  }
  for (const auto& ev : modalbench::all_variants()) {
    const bool by_driver = !ev.engine->external_folder.empty();
    EXPECT_TRUE(ran.contains(
        fmt::format("step/{}/paper{}", ev.full_name(), by_driver ? "/manual_time" : "")))
        << ev.full_name();
  }
  EXPECT_TRUE(ran.contains("floor/rk4/paper"));
}

// The interleaving flag given on the command line is recorded as given;
// each repetition is a run of its own in the JSON, for the spread.
TEST_F(BenchTest, InterleavingAsGivenIsInTheContext) {
  const Json j =
      short_run("^floor/rk4/paper$", dir_ / "b.json",
                "--benchmark_repetitions=3 --benchmark_enable_random_interleaving=false");
  EXPECT_EQ(j["context"]["random_interleaving"], "false (as given on the command line)");
  int iterations = 0;
  for (const Json& b : j["benchmarks"]) iterations += b["run_type"] == "iteration" ? 1 : 0;
  EXPECT_EQ(iterations, 3) << j["benchmarks"].dump();
}

// Long enough to pass the scenario's duration (1e4 steps of `paper`) several
// times: the reset keeps the run in the scenario and reports no error.
TEST_F(BenchTest, RunsPastTheScenarioDurationReset) {
  const auto variants = modalbench::all_variants();
  ASSERT_FALSE(variants.empty());
  const std::string v = variants.front().full_name();
  const Json j = short_run(fmt::format("^(step|engine_step)/{}/paper$", v), dir_ / "b.json",
                           "--benchmark_min_time=0.3");
  ASSERT_EQ(j["benchmarks"].size(), 2u);
  for (const Json& b : j["benchmarks"]) {
    EXPECT_FALSE(b.contains("error_occurred")) << b.dump();
    const double steps = b["iterations"].get<double>();
    ASSERT_GT(steps, 1e4) << b["name"];
    // One reset after each 1e4 steps (engine_step's batches of 100 end
    // exactly there).
    EXPECT_EQ(b["resets"].get<double>(), std::ceil(steps / 1e4) - 1) << b["name"];
  }
}

TEST_F(BenchTest, UnknownResetPolicyIsAOneLineError) {
  const CommandResult r = bench("--modalbench_reset=sometimes --benchmark_list_tests");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("'sometimes' is not a reset policy; allowed: duration, never"),
            std::string::npos)
      << r.err;
}

// The timing table pairs each variant's step with its engine's own step, and
// the work-precision table joins a sweep's errors with the step times.
TEST_F(BenchTest, TimingAndWorkPrecisionReadTheJson) {
  const auto variants = modalbench::all_variants();
  ASSERT_FALSE(variants.empty());
  const std::string v = variants.front().full_name();
  const fs::path json = dir_ / "b.json";
  short_run(
      fmt::format("^(step|step_readback|engine_step|overhead)/{}/paper(/dt=0.01)?$|^floor/", v),
      json);

  const fs::path csv = dir_ / "timing.csv";
  const CommandResult t = cli(fmt::format("timing '{}' --csv '{}'", json.string(), csv.string()));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find(fmt::format("| {} |", v)), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("| paper |"), std::string::npos) << t.out;
  const std::string table = read_text(csv);
  EXPECT_EQ(table.rfind("variant,step_ns,step_readback_ns,engine_step_ns,step_over_engine", 0), 0u)
      << table;
  EXPECT_NE(table.find(v + ","), std::string::npos) << table;

  const fs::path results = dir_ / "results";
  const CommandResult s =
      cli(fmt::format("sweep --engines '{}' --scenarios paper,mode1 --dt 1e-2,1e-3 --duration 0.5 "
                      "--out '{}'",
                      v, results.string()));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const fs::path wp = dir_ / "wp.csv";
  const CommandResult w = cli(fmt::format("workprecision '{}' --bench '{}' --out '{}'",
                                          results.string(), json.string(), wp.string()));
  ASSERT_EQ(w.exit_code, 0) << w.err;
  // Both dts of `paper` have a timing; `mode1` has none at 1e-2 and is not
  // benchmarked in this run at all: 2 rows, 2 unmatched.
  EXPECT_NE(w.err.find("2 jobs with a timing; 2 of the sweep's jobs have no"), std::string::npos)
      << w.err;
  const std::string text = read_text(wp);
  EXPECT_EQ(text.rfind("engine,variant,scenario,dt,status,rms_theta_vs_nonlinear,ns_per_step,"
                       "cpu_seconds_per_simulated_second",
                       0),
            0u)
      << text;
  EXPECT_NE(text.find(fmt::format("step/{}/paper/dt=0.01", v)), std::string::npos) << text;
  EXPECT_NE(text.find(fmt::format("step/{}/paper,", v)), std::string::npos) << text;
}

// Google Benchmark writes a counter's NaN (the coefficient of variation of a
// counter whose mean is 0) as a bare NaN; the median comes from the
// repetitions when the file has no aggregates.
TEST_F(BenchTest, TimingReadsNaNAndMedianOfRepetitions) {
  const fs::path json = dir_ / "b.json";
  std::ofstream(json) << R"({"context": {"date": "today", "cpu_model": "test cpu"},
    "benchmarks": [
      {"name": "step/e:v/paper", "run_name": "step/e:v/paper", "run_type": "iteration",
       "cpu_time": 3.0, "time_unit": "us", "dt": 0.001, "odd": NaN},
      {"name": "step/e:v/paper", "run_name": "step/e:v/paper", "run_type": "iteration",
       "cpu_time": 1.0, "time_unit": "us", "dt": 0.001, "odd": -inf},
      {"name": "step/e:v/paper", "run_name": "step/e:v/paper", "run_type": "iteration",
       "cpu_time": 2.0, "time_unit": "us", "dt": 0.001},
      {"name": "engine_step/e:v/paper", "run_name": "engine_step/e:v/paper",
       "run_type": "iteration", "cpu_time": 1000.0, "time_unit": "ns", "dt": 0.001},
      {"name": "step_readback/e:v/paper", "run_name": "step_readback/e:v/paper",
       "error_occurred": true, "error_message": "refused: no"},
      {"name": "overhead/e:v/paper", "run_name": "overhead/e:v/paper", "run_type": "iteration",
       "cpu_time": 1.0, "time_unit": "ms", "step_over_engine": 1.2},
      {"name": "overhead/e:v/paper", "run_name": "overhead/e:v/paper", "run_type": "iteration",
       "cpu_time": 1.0, "time_unit": "ms", "step_over_engine": 1.04},
      {"name": "overhead/e:v/paper", "run_name": "overhead/e:v/paper", "run_type": "iteration",
       "cpu_time": 1.0, "time_unit": "ms", "step_over_engine": 1.05}]})";
  const CommandResult r = cli(fmt::format("timing '{}'", json.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("on test cpu"), std::string::npos) << r.out;
  // Median of 3, 1 and 2 us; the engine's 1000 ns; the read-back's error;
  // a spread of (3 - 1) / 2; the side-by-side ratio's median of 1.2, 1.04
  // and 1.05, over 3 %.
  EXPECT_NE(r.out.find("| e:v | 2000.0 | error | 1000.0 | 100.0 % | 1.050 | over 3 % |"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("1 variant(s) whose step costs more than 3 % over"), std::string::npos)
      << r.err;
}

// A run filtered to the side-by-side benchmarks alone still gets its rows.
TEST_F(BenchTest, TimingOfOverheadAloneHasItsRows) {
  const fs::path json = dir_ / "b.json";
  std::ofstream(json) << R"({"context": {}, "benchmarks": [
      {"name": "overhead/e:v/paper", "run_name": "overhead/e:v/paper", "run_type": "iteration",
       "cpu_time": 1.0, "time_unit": "ms", "step_over_engine": 1.01}]})";
  const CommandResult r = cli(fmt::format("timing '{}'", json.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| e:v | - | - | - | - | 1.010 |  |"), std::string::npos) << r.out;
}

TEST_F(BenchTest, WorkPrecisionBadInputNamesTheFile) {
  const fs::path missing = dir_ / "no-such-results";
  CommandResult r =
      cli(fmt::format("workprecision '{}' --bench x.json --out wp.csv", missing.string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(missing.string() + ": no such results folder"), std::string::npos) << r.err;

  const fs::path results = dir_ / "results";
  fs::create_directories(results);
  {
    std::ofstream(results / "summary.json") << "[]";
    std::ofstream(dir_ / "bad.json") << "{\"benchmarks\": [";
  }
  r = cli(fmt::format("workprecision '{}' --bench '{}' --out '{}'", results.string(),
                      (dir_ / "bad.json").string(), (dir_ / "wp.csv").string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((dir_ / "bad.json").string() + ": is not JSON"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "wp.csv"));
}

// Two runs compare with Google Benchmark's own tool, as they are.
TEST_F(BenchTest, CompareDotPyReadsTwoRuns) {
  const std::string filter = "^floor/rk4/paper$|^step/[^/]*/mode1$";
  short_run(filter, dir_ / "a.json");
  short_run(filter, dir_ / "b.json");
  const CommandResult r = modalbench::testing::run_command(
      MODALBENCH_PYTHON3,
      fmt::format("'{}' benchmarks '{}' '{}'", MODALBENCH_COMPARE_PY, (dir_ / "a.json").string(),
                  (dir_ / "b.json").string()),
      dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("floor/rk4/paper"), std::string::npos) << r.out;
  EXPECT_NE(
      r.out.find(fmt::format("step/{}/mode1", modalbench::all_variants().front().full_name())),
      std::string::npos)
      << r.out;
}

}  // namespace
