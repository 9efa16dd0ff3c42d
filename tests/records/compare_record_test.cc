// compare.json as a record (bench/records/compare.h): a comparison written
// and read back unchanged, NaN and infinities included, and every kind of
// damage named by file and field; and what compare reads of a job's
// metrics that older files lack.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bench/records/compare.h"
#include "bench/records/metrics.h"
#include "core/error.h"
#include "tests/records/support.h"

namespace modalbench {
namespace {

namespace fs = std::filesystem;
using compare::Comparison;
using compare::Verdict;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

using modalbench::testing::error_of;

// A comparison with one of everything compare.json holds.
Comparison comparison() {
  Comparison c;
  c.before_dir = "runs/a";
  c.after_dir = "runs/b";
  c.bench_before = "a.json";
  c.bench_after = "b.json";
  c.tolerance = 1e-6;
  c.versions = {{"git_commit", "abc", "def"}, {"cpu", "x86", "x86"}};
  c.settings = {{"ode:quickstep engine options", "iterations=100", "none"}};
  c.matched = 3;
  const compare::JobId job{"ode", "quickstep", "paper", 0.01};
  c.metrics = {
      {job, "errors.vs_nonlinear.rms.theta", "rad", 1e-3, 2e-3, 1e-3, 1.0, std::log10(2.0),
       Verdict::kWorse},
      {job, "measured_zeta_1 - reference_zeta_1", "", kNaN, 0.5, kNaN, kNaN, kInf,
       Verdict::kBetter},
      {job, "energy_drift.final", "", 0.0, -1e-9, -1e-9, -kInf, kInf, Verdict::kSame},
      {{"ode", "step", "paper", kNaN},
       "observed_order",
       "",
       1.0,
       1.0,
       0.0,
       0.0,
       0.0,
       Verdict::kSame},
      {job, "errors.vs_linear.rms.theta", "rad", 1.0, 1.5, 0.5, 0.5, 0.176, Verdict::kChanged}};
  c.statuses = {{{"ode", "step", "paper", 0.005}, "ok", "crashed", Verdict::kWorse}};
  c.only = {{{"ode", "step", "paper", 0.002}, "before", "ok", "not in the other run's matrix"},
            {{"ode", "step", "paper", 0.001}, "after", "diverged", "its parameters differ: k"}};
  c.timing = {{"step/ode:quickstep/paper/dt=0.001", 100.0, 150.0, 50.0, 0.5, ""},
              {"step/ode:step/paper/dt=0.001", kNaN, 10.0, kNaN, kNaN, "before: failed"}};
  c.notes = {"ode:step paper: observed order not compared"};
  c.problems = {"runs/a/x/metrics.json: engine holds 3: must be text"};
  return c;
}

// The number as compare.json holds it, for comparing NaN with NaN.
bool same_number(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

TEST(CompareRecord, RoundTripsEveryFieldAndItsBytes) {
  const Comparison c = comparison();
  const Json j = to_json(c);
  const Comparison back = comparison_from_json(Json::parse(j.dump(2)), "compare.json");
  EXPECT_EQ(to_json(back).dump(2), j.dump(2));
  EXPECT_EQ(back.before_dir, "runs/a");
  EXPECT_EQ(back.bench_after, "b.json");
  EXPECT_EQ(back.matched, 3u);
  ASSERT_EQ(back.metrics.size(), c.metrics.size());
  for (std::size_t i = 0; i < c.metrics.size(); ++i) {
    const compare::MetricChange &a = c.metrics[i], &b = back.metrics[i];
    EXPECT_EQ(b.job.label(), a.job.label());
    EXPECT_EQ(b.metric, a.metric);
    EXPECT_EQ(b.unit, a.unit);
    EXPECT_TRUE(same_number(b.before, a.before)) << i;
    EXPECT_TRUE(same_number(b.after, a.after)) << i;
    EXPECT_TRUE(same_number(b.change, a.change)) << i;
    EXPECT_TRUE(same_number(b.relative, a.relative)) << i;
    EXPECT_TRUE(same_number(b.decades, a.decades)) << i;
    EXPECT_EQ(b.verdict, a.verdict) << i;
  }
  EXPECT_TRUE(std::isnan(back.metrics[3].job.dt));  // an observed order's
  EXPECT_EQ(back.metrics[2].relative, -kInf);
  EXPECT_EQ(back.statuses[0].verdict, Verdict::kWorse);
  EXPECT_EQ(back.only[1].run, "after");
  EXPECT_EQ(back.only[1].why, "its parameters differ: k");
  EXPECT_EQ(back.timing[1].error, "before: failed");
  EXPECT_TRUE(std::isnan(back.timing[1].before_ns));
  EXPECT_EQ(back.versions[0].after, "def");
  EXPECT_EQ(back.settings[0].before, "iterations=100");
  EXPECT_EQ(back.notes, c.notes);
  EXPECT_EQ(back.problems, c.problems);
  EXPECT_TRUE(back.worse());
}

TEST(CompareRecord, AComparisonWithoutBenchmarksOrChangesRoundTrips) {
  Comparison c;
  c.before_dir = "a";
  c.after_dir = "a";
  const Json j = to_json(c);
  EXPECT_TRUE(j["bench_before"].is_null());
  const Comparison back = comparison_from_json(j, "compare.json");
  EXPECT_EQ(back.bench_before, "");
  EXPECT_EQ(back.bench_after, "");
  EXPECT_FALSE(back.worse());
  EXPECT_EQ(to_json(back), j);
}

// compare --variants records the two variants; a comparison of whole runs
// has null there.
TEST(CompareRecord, TheTwoVariantsComparedRoundTrip) {
  Comparison c;
  c.before_dir = c.after_dir = "a";
  EXPECT_TRUE(to_json(c)["variants"].is_null());
  c.variant_before = "mujoco:euler";
  c.variant_after = "mujoco3:euler";
  const Json j = to_json(c);
  EXPECT_EQ(j["variants"]["after"], "mujoco3:euler");
  const Comparison back = comparison_from_json(j, "compare.json");
  EXPECT_EQ(back.variant_before, "mujoco:euler");
  EXPECT_EQ(back.variant_after, "mujoco3:euler");
  Json one = j;
  one["variants"]["after"] = "";
  EXPECT_THROW(comparison_from_json(one, "compare.json"), InputError);
}

TEST(CompareRecord, ReadsTheFileItNames) {
  const fs::path dir = fs::temp_directory_path() / "modalbench-compare-record-test";
  fs::create_directories(dir);
  const fs::path file = dir / "compare.json";
  write_json(file.string(), to_json(comparison()));
  EXPECT_EQ(to_json(read_comparison(file.string())), to_json(comparison()));
  std::ofstream(dir / "bad.json") << "{\"format\": ";
  EXPECT_NE(error_of([&] {
              read_comparison((dir / "bad.json").string());
            }).find((dir / "bad.json").string() + ": is not JSON"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_comparison((dir / "none.json").string()); }).find("cannot read"),
            std::string::npos);
  fs::remove_all(dir);
}

// The error reading compare.json after `damage`, which must name it.
std::string damaged(const std::function<void(Json&)>& damage) {
  Json j = to_json(comparison());
  damage(j);
  return error_of([&] { comparison_from_json(j, "c.json"); });
}

TEST(CompareRecord, EachKindOfDamageIsNamed) {
  EXPECT_EQ(damaged([](Json& j) { j["format"] = "modalbench-cost"; }),
            "c.json: format holds \"modalbench-cost\": must be \"modalbench-compare\"");
  EXPECT_EQ(damaged([](Json& j) { j["format_version"] = 2; }),
            "c.json: format_version holds 2: must be a whole number from 1 to 1");
  EXPECT_EQ(damaged([](Json& j) { j.erase("tolerance"); }), "c.json: tolerance is missing");
  EXPECT_EQ(damaged([](Json& j) { j["tolerance"] = -1; }),
            "c.json: tolerance holds -1: must be a number >= 0");
  EXPECT_EQ(damaged([](Json& j) { j["bench_after"] = nullptr; }),
            "c.json: bench_after holds null: must be a benchmark JSON when the other is given "
            "(both or neither)");
  EXPECT_EQ(damaged([](Json& j) { j["metrics"][0]["verdict"] = "awful"; }),
            "c.json: metrics[0].verdict holds \"awful\": must be one of same, better, worse, "
            "changed");
  EXPECT_EQ(damaged([](Json& j) { j["metrics"][1]["after"] = "0.5"; }),
            "c.json: metrics[1].after holds \"0.5\": must be a number, null (none), \"inf\" or "
            "\"-inf\"");
  EXPECT_EQ(damaged([](Json& j) { j["metrics"][0]["decades"] = -1; }),
            "c.json: metrics[0].decades holds -1: must be a number >= 0 or \"inf\"");
  EXPECT_EQ(damaged([](Json& j) { j["metrics"][0]["dt"] = -0.01; }),
            "c.json: metrics[0].dt holds -0.01: must be a positive number, or null for an "
            "observed order");
  EXPECT_EQ(damaged([](Json& j) { j["metrics"][0].erase("unit"); }),
            "c.json: metrics[0].unit is missing");
  EXPECT_EQ(damaged([](Json& j) { j["only"][0]["run"] = "during"; }),
            "c.json: only[0].run holds \"during\": must be \"before\" or \"after\"");
  EXPECT_EQ(damaged([](Json& j) { j["status_changes"][0]["after"] = 3; }),
            "c.json: status_changes[0].after holds 3: must be text");
  EXPECT_EQ(damaged([](Json& j) { j["timing"] = Json::object(); }),
            "c.json: timing holds {}: must be a list");
  EXPECT_EQ(damaged([](Json& j) { j["versions"][1]["differs"] = true; }),
            "c.json: versions[1].differs holds true: must be false: before and after are the "
            "same");
  EXPECT_EQ(damaged([](Json& j) { j["notes"] = Json::array({1}); }),
            "c.json: notes[0] holds 1: must be text");
  // What it derives from its lists.
  EXPECT_EQ(damaged([](Json& j) { j["counts"]["only_before"] = 2; }),
            "c.json: counts.only_before holds 2: must be 1, as the lists give");
  EXPECT_EQ(damaged([](Json& j) { j["metrics"].erase(0); }),
            "c.json: counts.metrics holds 5: must be 4, as the lists give");
  EXPECT_EQ(damaged([](Json& j) { j["counts"]["matched_jobs"] = -1; }),
            "c.json: counts.matched_jobs holds -1: must be a whole number from 0 to "
            "9223372036854775807");
  EXPECT_EQ(damaged([](Json& j) {
              j["metrics"][0]["verdict"] = "same";
              j["status_changes"][0]["verdict"] = "same";
              j["counts"]["worse"] = 0;
              j["counts"]["same"] = 4;
            }),
            "c.json: worse holds true: must be false: no metric or status is worse");
  EXPECT_EQ(error_of([] { comparison_from_json(Json::array(), "c.json"); }),
            "c.json: the file holds []: must be an object");
}

// compare judges damping ratios only where a job's metrics.json has them:
// files written before they were measured lack both.
TEST(CompareRecord, MetricsSayWhetherTheyHoldDampingRatios) {
  JobMetrics m;
  m.engine = "ode";
  m.variant = "step";
  m.scenario = "paper";
  m.dt = 0.01;
  Json j = to_json(m);
  EXPECT_TRUE(metrics_from_json(j, "metrics.json").damping_ratios_recorded);
  const std::string written = j.dump(2);
  m.damping_ratios_recorded = false;
  EXPECT_EQ(to_json(m).dump(2), written);  // the writer writes them always
  j.erase("measured_damping_ratio");
  j.erase("reference_damping_ratio");
  const JobMetrics old = metrics_from_json(j, "metrics.json");
  EXPECT_FALSE(old.damping_ratios_recorded);
  EXPECT_TRUE(std::isnan(old.measured_damping_ratio[0]));
}

}  // namespace
}  // namespace modalbench
