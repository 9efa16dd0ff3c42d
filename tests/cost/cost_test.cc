// The cost to reach an accuracy (bench/cost/cost.h) on synthetic
// work-precision curves: exact on a power law, reached at the first point,
// not reached, below the floor, a non-monotonic ladder, diverged points, a
// missing timing, accuracy control, and the efficiency.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/cost/cost.h"

namespace {

using modalbench::BenchmarkResults;
using modalbench::BenchmarkTiming;
using modalbench::Json;
using namespace modalbench::cost;

// A variant the results do not describe: nominal order 1 for the convergence
// analysis, whose range then takes a point while the error falls by more
// than sqrt(step ratio).
constexpr const char* kEngine = "synthetic";

struct Job {
  double dt;
  double error;  // NaN: none
  std::string status = "ok";
  double ns = 100.0;  // ns per step; NaN: no timing
  double evaluations = 4.0;
};

// summary.json's rows and the step/ timings of `jobs`, peak theta `peak`.
struct Sweep {
  double peak = 0.1;  // rad
  std::vector<modalbench::SummaryRow> summary;
  BenchmarkResults bench;
  void add(const std::string& variant, const std::string& scenario, const std::vector<Job>& jobs) {
    for (const Job& j : jobs) {
      modalbench::SummaryRow row;
      row.engine = kEngine;
      row.variant = variant;
      row.scenario = scenario;
      row.dt = j.dt;
      row.folder = fmt::format("{}-{}__{}__dt{}", kEngine, variant, scenario, j.dt);
      row.status = j.status;
      row.measured.emplace();
      row.measured->rms_theta_vs_nonlinear = j.error;
      row.measured->rms_theta_vs_nonlinear_normalized = j.error / peak;
      row.measured->dynamics_evaluations_per_step = j.evaluations;
      summary.push_back(std::move(row));
      if (std::isnan(j.ns)) continue;
      BenchmarkTiming t;
      t.name = fmt::format("step/{}:{}/{}/dt={}", kEngine, variant, scenario, j.dt);
      t.kind = "step";
      t.subject = fmt::format("{}:{}", kEngine, variant);
      t.scenario = scenario;
      t.dt = j.dt;
      t.ns_per_step = j.ns;
      bench.timings.push_back(t);
    }
  }
  std::vector<VariantCost> table(std::map<std::string, double> own_dt = {}) const {
    return cost_table(summary, {}, bench, kTargets, own_dt);
  }
};

// e = C dt^p at the sweep's five steps.
std::vector<Job> power_law(double c, double p, double ns = 100.0) {
  std::vector<Job> jobs;
  for (double dt : {1e-2, 3e-3, 1e-3, 3e-4, 1e-4})
    jobs.push_back({dt, c * std::pow(dt, p), "ok", ns});
  return jobs;
}

TEST(CostTest, InterpolationIsExactOnAPowerLaw) {
  // e = 9 dt^2: 9e-4 at the coarsest step, 9e-8 at the finest; the cost
  // 100 ns / dt per simulated second.
  Sweep s;
  s.add("p2", "paper", power_law(9.0, 2.0));
  const auto t = s.table();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].range_points, 5);
  ASSERT_EQ(t[0].targets.size(), 3u);
  // 1e-3 is met at dt 1e-2 already: that step's price.
  EXPECT_EQ(t[0].targets[0].reach, Reach::kAtCoarsest);
  EXPECT_DOUBLE_EQ(t[0].targets[0].cost, 100e-9 / 1e-2);
  EXPECT_DOUBLE_EQ(t[0].targets[0].dt, 1e-2);
  // 1e-6 at dt = sqrt(1e-6 / 9) between 1e-3 and 3e-4: cost 100 ns / dt.
  const TargetCost& mid = t[0].targets[1];
  EXPECT_EQ(mid.reach, Reach::kInterpolated);
  const double dt = std::sqrt(1e-6 / 9.0);
  EXPECT_NEAR(mid.dt, dt, 1e-12 * dt);
  EXPECT_NEAR(mid.cost, 100e-9 / dt, 1e-12 * 100e-9 / dt);
  EXPECT_NEAR(mid.evaluations_per_second, 4.0 / dt, 1e-12 * 4.0 / dt);
  // 1e-9 is below the finest error, 9e-8, and the error still falls there:
  // the ladder ends too soon, nothing is extrapolated.
  EXPECT_EQ(t[0].targets[2].reach, Reach::kNotReached);
  EXPECT_TRUE(std::isnan(t[0].targets[2].cost));
}

TEST(CostTest, InterpolationIsExactOnAPowerLawOfAnyOrderAndCost) {
  // e = 5e4 dt^4 (an RK4), 380 ns per step: 1e-6 and 1e-9 between two steps.
  Sweep s;
  s.add("p4", "paper", power_law(5e4, 4.0, 380.0));
  const auto t = s.table();
  for (std::size_t i = 0; i < 3; ++i) {
    const double target = kTargets[i];
    const double dt = std::pow(target / 5e4, 0.25);
    if (dt > 1e-2 || dt < 1e-4) continue;
    EXPECT_EQ(t[0].targets[i].reach, Reach::kInterpolated) << target;
    EXPECT_NEAR(t[0].targets[i].cost, 380e-9 / dt, 1e-11 * 380e-9 / dt) << target;
  }
}

TEST(CostTest, ATargetMetAtTheFirstPointCostsThatPointsPrice) {
  Sweep s;
  s.add("coarse", "paper", power_law(0.9e-2, 2.0));  // 9e-7 at dt 1e-2
  const auto t = s.table();
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(t[0].targets[i].reach, Reach::kAtCoarsest);
    EXPECT_DOUBLE_EQ(t[0].targets[i].cost, 100e-9 / 1e-2);
  }
  EXPECT_EQ(t[0].targets[2].reach, Reach::kInterpolated);
}

TEST(CostTest, NotReachedWhenTheSmallestErrorIsAboveTheTarget) {
  // 0.5 .. 5e-3 rad, first order, on a peak of 100 rad (so that every
  // point is below a tenth of it, in the asymptotic range).
  Sweep s;
  s.peak = 100.0;
  s.add("poor", "paper", power_law(50.0, 1.0));
  const auto t = s.table();
  EXPECT_EQ(t[0].range_points, 5);
  for (const TargetCost& c : t[0].targets) {
    EXPECT_EQ(c.reach, Reach::kNotReached) << c.target;
    EXPECT_FALSE(reached(c.reach));
    EXPECT_TRUE(std::isnan(c.cost));
  }
}

TEST(CostTest, AFloorAboveTheTargetIsSaidSo) {
  // Falls as dt^2, then stops at 2e-8 (round-off): 1e-9 is below the floor.
  Sweep s;
  s.add("floor", "paper", {{1e-2, 1e-4}, {3e-3, 9e-6}, {1e-3, 1e-6}, {3e-4, 2e-8}, {1e-4, 2.1e-8}});
  const auto t = s.table();
  EXPECT_EQ(t[0].range_points, 4);
  EXPECT_EQ(t[0].targets[0].reach, Reach::kAtCoarsest);
  EXPECT_EQ(t[0].targets[1].reach, Reach::kInterpolated);
  EXPECT_EQ(t[0].targets[2].reach, Reach::kBelowFloor);
}

TEST(CostTest, ANonMonotonicLadderInterpolatesOnlyWithinItsRange) {
  // The error rises at 3e-4 (a solver's floor); 1e-4 happens to be lower
  // again. The range ends at 1e-3; below it, a point that meets the target
  // is taken at its own cost, marked as outside the range, never
  // interpolated across the bump.
  Sweep s;
  s.add("bumpy", "paper", {{1e-2, 1e-3}, {3e-3, 1e-4}, {1e-3, 1e-5}, {3e-4, 3e-5}, {1e-4, 5e-7}});
  const auto t = s.table();
  EXPECT_EQ(t[0].range_points, 3);
  EXPECT_DOUBLE_EQ(t[0].range_dt_min, 1e-3);
  EXPECT_EQ(t[0].targets[0].reach, Reach::kAtCoarsest);
  EXPECT_EQ(t[0].targets[1].reach, Reach::kOutsideRange);
  EXPECT_DOUBLE_EQ(t[0].targets[1].cost, 100e-9 / 1e-4);
  EXPECT_DOUBLE_EQ(t[0].targets[1].dt, 1e-4);
  EXPECT_EQ(t[0].targets[2].reach, Reach::kBelowFloor);
  // Between 1e-4 at dt 3e-3 and 1e-5 at dt 1e-3: a target of 3e-5.
  const double target = 3e-5;
  const auto one = cost_to_accuracy(t[0].ladder, std::span<const double>(&target, 1));
  EXPECT_EQ(one[0].reach, Reach::kInterpolated);
  const double f = std::log(target / 1e-4) / std::log(1e-5 / 1e-4);
  EXPECT_NEAR(one[0].dt, std::exp(std::log(3e-3) + f * std::log(1e-3 / 3e-3)), 1e-15);
}

TEST(CostTest, DivergedPointsAreLeftOutAndADivergedLadderSaysSo) {
  // The coarsest step diverged: the range starts at the next one, and a
  // target met there costs that step, not an extrapolation to the diverged
  // one.
  Sweep s;
  std::vector<Job> jobs = power_law(9.0, 2.0);
  jobs[0].status = "diverged";
  s.add("first-diverged", "paper", jobs);
  std::vector<Job> all = power_law(9.0, 2.0);
  for (Job& j : all) j.status = "diverged";
  s.add("all-diverged", "paper", all);
  const auto t = s.table();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].range_points, 4);
  EXPECT_EQ(t[0].targets[0].reach, Reach::kAtCoarsest);
  EXPECT_DOUBLE_EQ(t[0].targets[0].dt, 3e-3);
  EXPECT_EQ(t[0].targets[1].reach, Reach::kInterpolated);
  for (const TargetCost& c : t[1].targets) EXPECT_EQ(c.reach, Reach::kDiverged);
  // A ladder of refused jobs has no result at all.
  Sweep r;
  r.add("refused", "paper", {{1e-2, NAN, "refused"}, {1e-3, NAN, "refused"}});
  const auto refused = r.table();
  for (const TargetCost& c : refused[0].targets) EXPECT_EQ(c.reach, Reach::kNoResult);
}

TEST(CostTest, AMissingTimingIsNoTimingNotADroppedCell) {
  Sweep s;
  std::vector<Job> jobs = power_law(9.0, 2.0);
  jobs[3].ns = NAN;  // dt 3e-4, an end of the interval of 1e-6
  s.add("untimed", "paper", jobs);
  const auto t = s.table();
  EXPECT_EQ(t[0].targets[0].reach, Reach::kAtCoarsest);
  EXPECT_EQ(t[0].targets[1].reach, Reach::kNoTiming);
  EXPECT_TRUE(std::isnan(t[0].targets[1].cost));
}

TEST(CostTest, AnAccuracyControlledVariantTakesTheCheapestMeasuredPoint) {
  Ladder l;
  l.accuracy_control = true;
  // Its error does not follow dt (the reporting interval); the cost does.
  l.points = {{1e-2, "ok", 2e-7, 5e-3, 100.0},
              {1e-3, "ok", 1e-7, 2e-2, 100.0},
              {1e-4, "ok", 3e-7, 1e-1, 100.0}};
  const auto c = cost_to_accuracy(l, kTargets);
  EXPECT_EQ(c[0].reach, Reach::kMeasured);
  EXPECT_DOUBLE_EQ(c[0].cost, 5e-3);
  EXPECT_EQ(c[1].reach, Reach::kMeasured);
  EXPECT_DOUBLE_EQ(c[1].cost, 5e-3);
  EXPECT_EQ(c[2].reach, Reach::kNotReached);
}

TEST(CostTest, EfficiencyAtTheScenariosOwnStep) {
  Sweep s;
  s.add("p2", "paper", power_law(9.0, 2.0));
  const auto t = s.table({{"paper", 1e-3}});
  // e = 9e-6 rad, cost 100 ns / 1e-3 s = 1e-4 s/s: 1 / (9e-6 x 1e-4).
  EXPECT_DOUBLE_EQ(t[0].efficiency_dt, 1e-3);
  EXPECT_NEAR(t[0].efficiency, 1.0 / (9e-6 * 1e-4), 1e-6 * t[0].efficiency);
  EXPECT_DOUBLE_EQ(t[0].evaluations_per_step, 4.0);
  EXPECT_TRUE(std::isnan(efficiency(0.0, 1.0)));
  EXPECT_TRUE(std::isnan(efficiency(1.0, NAN)));
  // Without the scenario's dt, none, and the reason.
  const auto none = s.table();
  EXPECT_TRUE(std::isnan(none[0].efficiency));
  EXPECT_FALSE(none[0].efficiency_note.empty());
  // A diverged job at that dt: none, saying so.
  Sweep d;
  std::vector<Job> jobs = power_law(9.0, 2.0);
  jobs[2].status = "diverged";
  d.add("p2", "paper", jobs);
  const auto dv = d.table({{"paper", 1e-3}});
  EXPECT_TRUE(std::isnan(dv[0].efficiency));
  EXPECT_EQ(dv[0].efficiency_note, "diverged");
}

TEST(CostTest, TheJsonAndCsvCarryEveryCell) {
  Sweep s;
  s.add("p2", "paper", power_law(9.0, 2.0));
  s.add("poor", "paper", power_law(0.9, 1.0));  // 9e-3 .. 9e-5: first order, 1e-6 not reached
  const auto t = s.table({{"paper", 1e-3}});
  const Json j = cost_json(t);
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["targets"][1]["reach"], "interpolated");
  EXPECT_EQ(j[1]["targets"][1]["reach"], "not_reached");
  EXPECT_TRUE(j[1]["targets"][1]["cpu_seconds_per_simulated_second"].is_null());
  EXPECT_EQ(j[0]["ladder"].size(), 5u);
  const Json rows = cost_csv_rows(t);
  EXPECT_EQ(rows.size(), 6u);  // every variant x target, reached or not
  for (const Json& row : rows) {
    for (const std::string& c : kCsvColumns) EXPECT_TRUE(row.contains(c)) << c;
  }
}

}  // namespace
