#include "bench/report/ranking.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "bench/cost/cost.h"
#include "bench/report/verdict.h"

namespace modalbench::report {

Ranking rank_engines(const Report& r) {
  Ranking k;
  double lo_cost = INFINITY, hi_cost = 0.0;
  for (const VariantData& v : r.variants) {
    for (const WorkPoint& w : work_points(r, v)) {
      lo_cost = std::min(lo_cost, w.cost);
      hi_cost = std::max(hi_cost, w.cost);
    }
  }
  if (!(hi_cost > 0.0)) return k;
  // Accuracy targets: the cost-to-accuracy table's (1e-3, 1e-6, 1e-9 rad),
  // each variant's cost to reach it interpolated on its own work-precision
  // points within its asymptotic range (bench/cost/cost.h), so that engines
  // are compared at the same accuracy rather than at whichever of the
  // sweep's steps happens to land below it. Only targets some variant
  // reaches place the engines. Cost budgets: the decades the measured
  // costs span.
  const std::vector<cost::VariantCost>& costs = r.focus_costs;
  const std::size_t n = r.engines.size();
  std::vector<std::vector<Best>> fastest(n, std::vector<Best>(std::size(cost::kTargets)));
  std::vector<bool> reached(std::size(cost::kTargets), false);
  for (std::size_t e = 0; e < n; ++e) {
    for (std::size_t i : r.engines[e].variants) {
      const VariantData& v = r.variants[i];
      for (const cost::VariantCost& c : costs) {
        if (c.ladder.engine != v.engine || c.ladder.variant != v.variant) continue;
        for (std::size_t t = 0; t < c.targets.size(); ++t) {
          const TargetCostBound tc = target_cost_bound(c, t, *r.bench, r.scenario);
          if (!std::isfinite(tc.cost)) continue;
          reached[t] = true;
          Best& b = fastest[e][t];
          // A value before an upper bound; then the cheaper.
          const bool better = !std::isfinite(b.value) || (b.upper_bound && !tc.upper_bound) ||
                              (b.upper_bound == tc.upper_bound && tc.cost < b.value);
          if (better) b = {tc.cost, v.variant, tc.dt, tc.upper_bound, tc.spread};
        }
      }
    }
  }
  k.fastest.assign(n, {});
  for (std::size_t t = 0; t < reached.size(); ++t) {
    if (!reached[t]) continue;
    k.targets.push_back(cost::kTargets[t]);
    for (std::size_t e = 0; e < n; ++e) k.fastest[e].push_back(fastest[e][t]);
  }
  for (double b = std::pow(10.0, std::ceil(std::log10(lo_cost)));
       b <= hi_cost * 10.0 && k.budgets.size() < 4; b *= 10.0) {
    k.budgets.push_back(b);
  }
  k.most_accurate.assign(n, std::vector<Best>(k.budgets.size()));
  for (std::size_t e = 0; e < n; ++e) {
    for (std::size_t i : r.engines[e].variants) {
      const VariantData& v = r.variants[i];
      for (const WorkPoint& w : work_points(r, v)) {
        for (std::size_t t = 0; t < k.budgets.size(); ++t) {
          Best& b = k.most_accurate[e][t];
          // Within the budget only if its whole band is: a step timed just
          // under it is not counted on noise.
          const double hi = w.cost * (1.0 + (std::isfinite(w.spread) ? w.spread / 2.0 : 0.0));
          if (hi <= k.budgets[t] && !(w.error >= b.value)) b = {w.error, v.variant, w.dt};
        }
      }
    }
  }
  // Each criterion places the engines 1, 2, ...: an engine places behind
  // those clearly better than it (beyond the timings' spread or the
  // accuracy margin; an upper bound is beaten by none and beats only what
  // it lies wholly below), so that ties share a place; one that cannot
  // meet it places after all that can. The overall rank is by the mean place.
  k.mean_place.assign(n, 0.0);
  const std::size_t criteria = k.targets.size() + k.budgets.size();
  auto cost_of = [](const Best& b) {
    return TargetCostBound{b.value, b.dt, b.upper_bound, b.spread};
  };
  auto place = [&](const std::vector<std::vector<Best>>& table, std::size_t c, bool by_cost) {
    for (std::size_t e = 0; e < n; ++e) {
      std::size_t better = 0;
      for (std::size_t o = 0; o < n; ++o) {
        const Best& mine = table[e][c];
        const Best& theirs = table[o][c];
        if (by_cost ? clearly_cheaper(cost_of(theirs), cost_of(mine))
                    : clearly_more_accurate(theirs.value, mine.value)) {
          ++better;
        }
      }
      k.mean_place[e] += static_cast<double>(better + 1) / static_cast<double>(criteria);
    }
  };
  for (std::size_t c = 0; c < k.targets.size(); ++c) place(k.fastest, c, true);
  for (std::size_t c = 0; c < k.budgets.size(); ++c) place(k.most_accurate, c, false);
  for (std::size_t e = 0; e < n; ++e) k.order.push_back(e);
  std::stable_sort(k.order.begin(), k.order.end(),
                   [&](std::size_t a, std::size_t b) { return k.mean_place[a] < k.mean_place[b]; });
  return k;
}

}  // namespace modalbench::report
