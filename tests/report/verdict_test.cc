// Tests the verdict's rules: errors within the accuracy margin tie, costs
// that their timings cannot tell apart tie, an upper bound is never placed
// by its value, and energy behaviour is read as a trend, not a wobble.
#include "bench/report/verdict.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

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
