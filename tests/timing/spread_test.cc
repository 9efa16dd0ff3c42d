// The timings' spread, ties and column check on fixture benchmark files
// written here in Google Benchmark's JSON (bench/records/benchmark_results.h):
// the median and spread of repetitions, one repetition's spread unknown, a
// within-spread difference a tie and a large one not, a part of a step timed
// above its whole caught, the load average read. No time is measured.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bench/records/benchmark_results.h"
#include "core/error.h"

namespace modalbench {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// One benchmark's repetitions: its name and each repetition's CPU ns.
struct Fixture {
  std::string name;
  std::vector<double> ns;
};

// Google Benchmark's JSON of `benchmarks`: one iteration run per repetition
// and, with more than one and `aggregates`, the median aggregate after them,
// as --benchmark_repetitions writes it.
Json bench_json(const std::vector<Fixture>& benchmarks, bool aggregates = true,
                Json context = Json::object()) {
  context["date"] = "today";
  Json j = {{"context", context}, {"benchmarks", Json::array()}};
  for (const Fixture& f : benchmarks) {
    const int n = static_cast<int>(f.ns.size());
    for (int i = 0; i < n; ++i) {
      j["benchmarks"].push_back({{"name", f.name},
                                 {"run_name", f.name},
                                 {"run_type", "iteration"},
                                 {"repetitions", n},
                                 {"repetition_index", i},
                                 {"cpu_time", f.ns[static_cast<std::size_t>(i)]},
                                 {"time_unit", "ns"},
                                 {"dt", 0.001}});
    }
    if (aggregates && n > 1) {
      std::vector<double> sorted = f.ns;
      std::sort(sorted.begin(), sorted.end());
      const std::size_t h = sorted.size() / 2;
      const double median = n % 2 == 1 ? sorted[h] : 0.5 * (sorted[h - 1] + sorted[h]);
      j["benchmarks"].push_back({{"name", f.name + "_median"},
                                 {"run_name", f.name},
                                 {"run_type", "aggregate"},
                                 {"aggregate_name", "median"},
                                 {"repetitions", n},
                                 {"cpu_time", median},
                                 {"time_unit", "ns"},
                                 {"dt", 0.001}});
    }
  }
  return j;
}

class SpreadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("modalbench-spread-test-{}-{}", getpid(),
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  BenchmarkResults read(const std::string& text) {
    const fs::path p = dir_ / "bench.json";
    std::ofstream(p) << text;
    return read_benchmark_results(p.string());
  }
  BenchmarkResults read(const Json& j) { return read(j.dump(2)); }

  fs::path dir_;
};

const BenchmarkTiming& named(const BenchmarkResults& r, const std::string& name) {
  for (const BenchmarkTiming& t : r.timings) {
    if (t.name == name) return t;
  }
  throw std::runtime_error("no timing " + name);
}

TEST_F(SpreadTest, MedianAndSpreadOfRepetitions) {
  for (const bool aggregates : {true, false}) {
    const BenchmarkResults r = read(
        bench_json({{"step/e:v/paper", {100, 104, 96, 120, 98}}, {"floor/rk4/paper", {1, 2, 3, 4}}},
                   aggregates));
    // Sorted 96 98 100 104 120: the median 100, Q1 98 and Q3 104.
    const BenchmarkTiming& five = named(r, "step/e:v/paper");
    EXPECT_EQ(five.repetitions, 5);
    EXPECT_DOUBLE_EQ(five.ns_per_step, 100.0);
    EXPECT_DOUBLE_EQ(five.ns_min, 96.0);
    EXPECT_DOUBLE_EQ(five.ns_max, 120.0);
    ASSERT_TRUE(five.spread.has_value());
    EXPECT_NEAR(*five.spread, (104.0 - 98.0) / 100.0, 1e-12);
    // 1 2 3 4: the median 2.5, Q1 1.75 and Q3 3.25 interpolated.
    const BenchmarkTiming& four = named(r, "floor/rk4/paper");
    EXPECT_DOUBLE_EQ(four.ns_per_step, 2.5);
    ASSERT_TRUE(four.spread.has_value());
    EXPECT_NEAR(*four.spread, 1.5 / 2.5, 1e-12);
  }
}

// One outlying repetition moves the range, not the interquartile range.
TEST_F(SpreadTest, SpreadIgnoresOneOutlier) {
  const BenchmarkResults r = read(bench_json(
      {{"step/e:v/paper", {100, 102, 96, 104, 98}}, {"step/e:w/paper", {100, 102, 96, 400, 98}}}));
  const BenchmarkTiming& quiet = named(r, "step/e:v/paper");
  const BenchmarkTiming& outlier = named(r, "step/e:w/paper");
  ASSERT_TRUE(quiet.spread && outlier.spread);
  EXPECT_NEAR(*quiet.spread, 0.04, 1e-12);
  EXPECT_NEAR(*outlier.spread, 0.04, 1e-12);
  EXPECT_DOUBLE_EQ(outlier.ns_max, 400.0);
}

// A file of one repetition per benchmark (the main job's before this) is
// read as before; its spread is unknown, and no tie can be told.
TEST_F(SpreadTest, OneRepetitionHasUnknownSpread) {
  Json j = bench_json({{"step/e:v/paper", {100}}, {"step/e:w/paper", {300}}});
  j["benchmarks"].push_back({{"name", "step/e:x/paper"},
                             {"run_name", "step/e:x/paper"},
                             {"error_occurred", true},
                             {"error_message", "diverged"}});
  const BenchmarkResults r = read(j);
  const BenchmarkTiming& v = named(r, "step/e:v/paper");
  EXPECT_EQ(v.repetitions, 1);
  EXPECT_DOUBLE_EQ(v.ns_per_step, 100.0);
  EXPECT_DOUBLE_EQ(v.ns_min, 100.0);
  EXPECT_DOUBLE_EQ(v.ns_max, 100.0);
  EXPECT_FALSE(v.spread.has_value());
  EXPECT_FALSE(named(r, "step/e:x/paper").spread.has_value());
  // Even three times as slow: with no spread it cannot tell.
  EXPECT_EQ(timings_tie(v, named(r, "step/e:w/paper")), Tie::kCannotTell);
  EXPECT_EQ(timings_tie(v, named(r, "step/e:x/paper")), Tie::kCannotTell);
  EXPECT_FALSE(tie_allowance_ns(v, named(r, "step/e:w/paper")).has_value());
  EXPECT_FALSE(median_spread(r).has_value());
}

// modalbench-bench's driver_timed counter marks an external engine's
// timings, which its driver measured in its own process.
TEST_F(SpreadTest, DriverTimedCounterMarksTheTiming) {
  Json j = bench_json({{"step/ext:v/paper", {100, 101, 99}}, {"step/e:v/paper", {50, 51, 49}}});
  // As modalbench-bench writes it: the driver's time as manual (real) time,
  // marked in the name; the harness's own CPU time only its wait.
  for (Json& b : j["benchmarks"]) {
    if (b["run_name"] != "step/ext:v/paper") continue;
    b["driver_timed"] = 1.0;
    b["real_time"] = b["cpu_time"];
    b["cpu_time"] = 0.01;
    b["run_name"] = "step/ext:v/paper/manual_time";
    b["name"] = b["name"].get<std::string>() + "/manual_time";
  }
  const BenchmarkResults r = read(j);
  EXPECT_TRUE(named(r, "step/ext:v/paper").driver_timed);
  EXPECT_DOUBLE_EQ(named(r, "step/ext:v/paper").ns_per_step, 100.0);
  EXPECT_FALSE(named(r, "step/e:v/paper").driver_timed);
  EXPECT_TRUE(driver_timed(r, "ext:v"));
  EXPECT_FALSE(driver_timed(r, "e:v"));
}

TEST_F(SpreadTest, WithinSpreadIsATieAndALargeDifferenceIsNot) {
  const BenchmarkResults r = read(bench_json({
      {"step/e:a/paper", {90, 95, 100, 105, 110}},   // median 100, IQR 10
      {"step/e:b/paper", {97, 103, 108, 113, 119}},  // median 108, IQR 10
      {"step/e:c/paper", {120, 125, 130, 135, 140}}  // median 130, IQR 10
  }));
  const BenchmarkTiming& a = named(r, "step/e:a/paper");
  const BenchmarkTiming& b = named(r, "step/e:b/paper");
  const BenchmarkTiming& c = named(r, "step/e:c/paper");
  // 8 ns apart, within (10 + 10) / 2; 30 ns apart, beyond it.
  ASSERT_TRUE(tie_allowance_ns(a, b).has_value());
  EXPECT_NEAR(*tie_allowance_ns(a, b), 10.0, 1e-12);
  EXPECT_EQ(timings_tie(a, b), Tie::kTie);
  EXPECT_EQ(timings_tie(b, a), Tie::kTie);
  EXPECT_EQ(timings_tie(a, c), Tie::kDiffer);
  EXPECT_EQ(timings_tie(c, a), Tie::kDiffer);
  EXPECT_EQ(timings_tie(b, c), Tie::kDiffer);  // 22 ns apart
  EXPECT_EQ(timings_tie(a, a), Tie::kTie);
}

// mujoco:rk4's engine's own step above its step with read-back, as one
// repetition of a busy run gave it: with spreads, caught as beyond them.
TEST_F(SpreadTest, ColumnCheckCatchesTheEnginesStepAboveTheReadback) {
  const BenchmarkResults r = read(bench_json({
      // e:v: the engine's own step far above the read-back.
      {"step/e:v/paper", {98, 99, 100, 101, 102}},
      {"step_readback/e:v/paper", {108, 109, 110, 111, 112}},
      {"engine_step/e:v/paper", {140, 145, 150, 155, 160}},
      // e:w: the engine's own step 1 % above the read-back, within their spreads.
      {"step/e:w/paper", {90, 95, 100, 105, 110}},
      {"step_readback/e:w/paper", {90, 95, 100, 105, 110}},
      {"engine_step/e:w/paper", {91, 96, 101, 106, 111}},
  }));
  const std::vector<ColumnDisagreement> d = column_disagreements(r);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].subject, "e:v");
  EXPECT_EQ(d[0].scenario, "paper");
  EXPECT_EQ(d[0].part, "engine_step/e:v/paper");
  EXPECT_EQ(d[0].whole, "step_readback/e:v/paper");
  EXPECT_DOUBLE_EQ(d[0].part_ns, 150.0);
  EXPECT_DOUBLE_EQ(d[0].whole_ns, 110.0);
  EXPECT_NEAR(d[0].excess, 150.0 / 110.0 - 1.0, 1e-12);
  ASSERT_TRUE(d[0].allowed.has_value());
  EXPECT_NEAR(*d[0].allowed, (10.0 + 2.0) / 2 / 110.0, 1e-12);
  EXPECT_EQ(d[0].verdict, Tie::kDiffer);
}

// The step chosen is the one at the scenario's dt, not another dt's.
TEST_F(SpreadTest, ColumnCheckCatchesAStepAboveItsReadback) {
  const BenchmarkResults r = read(bench_json({
      {"step/e:v/paper/dt=0.01", {100, 100, 100, 100, 100}},
      {"step/e:v/paper", {290, 291, 292, 293, 294}},
      {"step_readback/e:v/paper", {180, 181, 182, 183, 184}},
      {"engine_step/e:v/paper", {170, 171, 172, 173, 174}},
      {"step/e:w/paper", {90, 91, 92, 93, 94}},
      {"step/e:w/paper/dt=0.01", {500, 500, 500, 500, 500}},
      {"step_readback/e:w/paper", {100, 101, 102, 103, 104}},
      {"engine_step/e:w/paper", {85, 86, 87, 88, 89}},
  }));
  const std::vector<ColumnDisagreement> d = column_disagreements(r);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].part, "step/e:v/paper");
  EXPECT_EQ(d[0].whole, "step_readback/e:v/paper");
  EXPECT_NEAR(d[0].excess, 292.0 / 182.0 - 1.0, 1e-12);
  EXPECT_EQ(d[0].verdict, Tie::kDiffer);
}

// Columns in order, or reversed within their spreads, agree; the engine's
// own step above the adapter's is overhead/'s to judge, not this check's.
TEST_F(SpreadTest, ColumnsInOrderAgree) {
  const BenchmarkResults r = read(bench_json({
      {"step/e:v/paper", {98, 99, 100, 101, 102}},
      {"step_readback/e:v/paper", {108, 109, 110, 111, 112}},
      {"engine_step/e:v/paper", {103, 104, 105, 106, 107}},
      {"step/e:w/paper", {90, 95, 100, 105, 110}},
      {"step_readback/e:w/paper", {89, 94, 99, 104, 109}},
      {"engine_step/e:w/paper", {85, 90, 95, 100, 105}},
  }));
  EXPECT_TRUE(column_disagreements(r).empty());
}

// With one repetition a reversed order is reported, but as cannot tell.
TEST_F(SpreadTest, ColumnCheckOfOneRepetitionCannotTell) {
  const BenchmarkResults r = read(bench_json({
      {"step/e:v/paper", {100}},
      {"step_readback/e:v/paper", {110}},
      {"engine_step/e:v/paper", {115.5}},
  }));
  const std::vector<ColumnDisagreement> d = column_disagreements(r);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].part, "engine_step/e:v/paper");
  EXPECT_EQ(d[0].whole, "step_readback/e:v/paper");
  EXPECT_NEAR(d[0].excess, 0.05, 1e-12);
  EXPECT_FALSE(d[0].allowed.has_value());
  EXPECT_EQ(d[0].verdict, Tie::kCannotTell);
}

TEST_F(SpreadTest, MedianSpreadOverBenchmarks) {
  const BenchmarkResults r = read(bench_json({
      {"step/e:a/paper", {90, 95, 100, 105, 110}},    // 0.10
      {"step/e:b/paper", {196, 198, 200, 202, 204}},  // 0.02
      {"step/e:c/paper", {100}},                      // unknown: left out
      {"floor/rk4/paper", {30, 40, 50, 60, 70}},      // 0.40
  }));
  ASSERT_TRUE(median_spread(r).has_value());
  EXPECT_NEAR(*median_spread(r), 0.10, 1e-12);
  ASSERT_TRUE(median_spread(r, "step").has_value());
  EXPECT_NEAR(*median_spread(r, "step"), 0.06, 1e-12);
  EXPECT_FALSE(median_spread(r, "engine_step").has_value());
}

TEST_F(SpreadTest, LoadAverageBeforeAndAfter) {
  BenchmarkResults r = read(bench_json({{"step/e:v/paper", {1, 2}}}, true,
                                       {{"load_average_before", "1.50 2.00 2.50"},
                                        {"load_average_after", "0.25 0.50 0.75"},
                                        {"load_avg", {9.0, 9.0, 9.0}}}));
  ASSERT_TRUE(r.load_before && r.load_after);
  EXPECT_EQ(*r.load_before, (std::array<double, 3>{1.5, 2.0, 2.5}));
  EXPECT_EQ(*r.load_after, (std::array<double, 3>{0.25, 0.5, 0.75}));

  // A file without them: Google Benchmark's own load_avg, taken at the start.
  r = read(bench_json({{"step/e:v/paper", {1, 2}}}, true, {{"load_avg", {3.0, 2.0, 1.0}}}));
  ASSERT_TRUE(r.load_before.has_value());
  EXPECT_EQ(*r.load_before, (std::array<double, 3>{3.0, 2.0, 1.0}));
  EXPECT_FALSE(r.load_after.has_value());
  r = read(bench_json({{"step/e:v/paper", {1, 2}}}));
  EXPECT_FALSE(r.load_before.has_value());
  EXPECT_FALSE(r.load_after.has_value());
}

TEST_F(SpreadTest, BadLoadAverageNamesTheFileAndTheKey) {
  for (const char* bad : {"1.5 2", "1.5 x 2", "1 2 3 4", "-1 2 3", ""}) {
    std::string message;
    try {
      read(bench_json({{"step/e:v/paper", {1}}}, true, {{"load_average_after", bad}}));
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find((dir_ / "bench.json").string() + ": context 'load_average_after'"),
              std::string::npos)
        << "'" << bad << "': " << message;
  }
}

}  // namespace
}  // namespace modalbench
