// Tests the verdict's rules: errors within the accuracy margin tie, costs
// that their timings cannot tell apart tie, an upper bound is never placed
// by its value, and energy behaviour is read as a trend, not a wobble.
#include "bench/report/verdict.h"

#include <string>

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "bench/report/sections.h"

namespace {

using modalbench::report::cheapest;
using modalbench::report::Energy;
using modalbench::report::energy_behaviour;
using modalbench::report::kAccuracyMargin;
using modalbench::report::kNaN;
using modalbench::report::most_accurate;
using modalbench::report::TargetCostBound;

TEST(VerdictTest, ErrorsWithinTheMarginTie) {
  // 3.168e-5 against 3.254e-5 rad: one scheme, two engines; a tie.
  const std::vector<double> errors = {3.254e-5, 7.4e-2, 3.168e-5, kNaN, 3.168e-5 * 1.5};
  const std::vector<std::size_t> best = most_accurate(errors);
  ASSERT_EQ(best.size(), 2u);
  EXPECT_EQ(best[0], 2u);  // the smallest first
  EXPECT_EQ(best[1], 0u);
}

TEST(VerdictTest, AnErrorJustPastTheMarginDoesNotTie) {
  const std::vector<double> errors = {1e-4, 1e-4 * (1.0 + kAccuracyMargin) * 1.01};
  EXPECT_EQ(most_accurate(errors), std::vector<std::size_t>{0});
}

TEST(VerdictTest, NoErrorNoWinner) {
  EXPECT_TRUE(most_accurate({kNaN, kNaN}).empty());
  EXPECT_TRUE(most_accurate({}).empty());
}

TEST(VerdictTest, CostsWithinTheirSpreadTie) {
  // 9,903 ns against 10,704 ns with a 10 % spread each: the bands overlap.
  const std::vector<TargetCostBound> costs = {{10704e-9 / 1e-3, 1e-3, false, 0.10},
                                              {9903e-9 / 1e-3, 1e-3, false, 0.10}};
  const std::vector<std::size_t> best = cheapest(costs);
  ASSERT_EQ(best.size(), 2u);
  EXPECT_EQ(best[0], 1u);  // the cheaper median first, but both named
}

TEST(VerdictTest, CostsBeyondTheirSpreadDoNotTie) {
  const std::vector<TargetCostBound> costs = {{2.0e-3, 1e-3, false, 0.05},
                                              {1.0e-3, 1e-3, false, 0.05}};
  EXPECT_EQ(cheapest(costs), std::vector<std::size_t>{1});
}

TEST(VerdictTest, AnUnknownSpreadTiesOnlyEqualCosts) {
  const std::vector<TargetCostBound> costs = {{1.0e-3, 1e-3, false, kNaN},
                                              {1.01e-3, 1e-3, false, kNaN}};
  EXPECT_EQ(cheapest(costs), std::vector<std::size_t>{0});
}

TEST(VerdictTest, AnUpperBoundIsListedAfterTheValuesAndNeverBeaten) {
  // The bound (at most 5e-3) is not beaten by the cheaper value (1e-3: the
  // bound may be lower still), nor placed ahead of it by its number.
  const std::vector<TargetCostBound> costs = {
      {5.0e-3, 1e-2, true, 0.05}, {1.0e-3, 1e-3, false, 0.05}, {9.0e-3, 1e-3, false, 0.05}};
  EXPECT_EQ(cheapest(costs), (std::vector<std::size_t>{1, 0}));
}

TEST(VerdictTest, AnUpperBoundBelowAValueBeatsIt) {
  const std::vector<TargetCostBound> costs = {{1.0e-4, 1e-2, true, 0.05},
                                              {1.0e-3, 1e-3, false, 0.05}};
  EXPECT_EQ(cheapest(costs), std::vector<std::size_t>{0});
}

TEST(VerdictTest, NotReachedIsLeftOut) {
  const std::vector<TargetCostBound> costs = {{kNaN, kNaN, false, kNaN},
                                              {1.0e-3, 1e-3, false, 0.05}};
  EXPECT_EQ(cheapest(costs), std::vector<std::size_t>{1});
}

TEST(VerdictTest, EnergyIsReadAsATrend) {
  EXPECT_EQ(energy_behaviour(-2e-2, 2.1e-2), Energy::kLosing);
  EXPECT_EQ(energy_behaviour(5e-2, 5e-2), Energy::kGaining);
  // A semi-implicit Euler's wobble: large at its worst, small at the end.
  EXPECT_EQ(energy_behaviour(1e-4, 8e-3), Energy::kBounded);
  EXPECT_EQ(energy_behaviour(5e-4, 6e-4), Energy::kBounded);  // below the limit
  EXPECT_EQ(energy_behaviour(kNaN, 1e-3), Energy::kUnknown);
}

}  // namespace

namespace {

using modalbench::BenchmarkTiming;
using modalbench::VariantInfo;
using modalbench::report::Report;
using modalbench::report::VariantData;

BenchmarkTiming timing(const std::string& kind, const std::string& subject, double ns) {
  BenchmarkTiming t;
  t.name = kind + "/" + subject + "/paper";
  t.kind = kind;
  t.subject = subject;
  t.scenario = "paper";
  t.ns_per_step = ns;
  t.repetitions = 7;
  t.spread = 0.01;
  return t;
}

// A report whose benchmark times `subject`'s engine step 10 % above its
// step with read-back, far beyond a 1 % spread.
Report contradicting(const std::string& subject, double accuracy) {
  Report r;
  r.bench.emplace();
  r.bench->timings = {timing("engine_step", subject, 1100.0),
                      timing("step_readback", subject, 1000.0)};
  VariantData v;
  v.full = subject;
  VariantInfo info;
  info.accuracy = accuracy;
  v.info = info;
  r.variants.push_back(v);
  return r;
}

TEST(BusyMachineTest, AFixedStepVariantsContradictionSaysTheMachineWasBusy) {
  const std::string s = modalbench::report::busy_machine(contradicting("e:fixed", 0.0));
  EXPECT_EQ(s.rfind("The machine was busy", 0), 0u) << s;
  EXPECT_NE(s.find("10 % above"), std::string::npos) << s;
}

TEST(BusyMachineTest, AnAccuracyControlledVariantIsLeftOutAndSaidSo) {
  const std::string s = modalbench::report::busy_machine(contradicting("e:adaptive", 1e-6));
  EXPECT_EQ(s.find("busy"), std::string::npos) << s;
  EXPECT_NE(s.find("agree within their spread"), std::string::npos) << s;
  EXPECT_NE(s.find("Left out of this check: e:adaptive"), std::string::npos) << s;
}

TEST(BusyMachineTest, AgreeingColumnsSayNothing) {
  Report r = contradicting("e:fixed", 0.0);
  r.bench->timings[0].ns_per_step = 1005.0;  // within the spreads
  EXPECT_EQ(modalbench::report::busy_machine(r), "");
}

}  // namespace
