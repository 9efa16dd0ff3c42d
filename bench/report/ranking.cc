#include "bench/report/ranking.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace modalbench::report {

Ranking rank_engines(const Report& r) {
  Ranking k;
  double lo_cost = INFINITY, hi_cost = 0.0, lo_err = INFINITY, hi_err = 0.0;
  for (const VariantData& v : r.variants) {
    for (const WorkPoint& w : work_points(r, v)) {
      lo_cost = std::min(lo_cost, w.cost);
      hi_cost = std::max(hi_cost, w.cost);
      lo_err = std::min(lo_err, w.error);
      hi_err = std::max(hi_err, w.error);
    }
  }
  if (!(hi_cost > 0.0)) return k;
  // Accuracy targets: decades of the peak theta from 1e-2 down to the best
  // reached; cost budgets: the decades the measured costs span.
  const double peak = std::isfinite(r.theta_peak) ? r.theta_peak : 1.0;
  for (int d = 2; d <= 12 && k.targets.size() < 4; d += 2) {
    const double t = peak * std::pow(10.0, -d);
    if (t >= lo_err) k.targets.push_back(t);
  }
  for (double b = std::pow(10.0, std::ceil(std::log10(lo_cost)));
       b <= hi_cost * 10.0 && k.budgets.size() < 4; b *= 10.0) {
    k.budgets.push_back(b);
  }
  const std::size_t n = r.engines.size();
  k.fastest.assign(n, std::vector<Best>(k.targets.size()));
  k.most_accurate.assign(n, std::vector<Best>(k.budgets.size()));
  for (std::size_t e = 0; e < n; ++e) {
    for (std::size_t i : r.engines[e].variants) {
      const VariantData& v = r.variants[i];
      for (const WorkPoint& w : work_points(r, v)) {
        for (std::size_t t = 0; t < k.targets.size(); ++t) {
          Best& b = k.fastest[e][t];
          if (w.error <= k.targets[t] && !(w.cost >= b.value)) b = {w.cost, v.variant, w.dt};
        }
        for (std::size_t t = 0; t < k.budgets.size(); ++t) {
          Best& b = k.most_accurate[e][t];
          if (w.cost <= k.budgets[t] && !(w.error >= b.value)) b = {w.error, v.variant, w.dt};
        }
      }
    }
  }
  // Each criterion places the engines 1, 2, ...; one that cannot meet it
  // places after all that can. The overall rank is by the mean place.
  k.mean_place.assign(n, 0.0);
  const std::size_t criteria = k.targets.size() + k.budgets.size();
  auto place = [&](const std::vector<std::vector<Best>>& table, std::size_t c) {
    for (std::size_t e = 0; e < n; ++e) {
      std::size_t better = 0;
      for (std::size_t o = 0; o < n; ++o) {
        const double mine = table[e][c].value, theirs = table[o][c].value;
        if (std::isfinite(theirs) && (!std::isfinite(mine) || theirs < mine)) ++better;
      }
      k.mean_place[e] += static_cast<double>(better + 1) / static_cast<double>(criteria);
    }
  };
  for (std::size_t c = 0; c < k.targets.size(); ++c) place(k.fastest, c);
  for (std::size_t c = 0; c < k.budgets.size(); ++c) place(k.most_accurate, c);
  for (std::size_t e = 0; e < n; ++e) k.order.push_back(e);
  std::stable_sort(k.order.begin(), k.order.end(),
                   [&](std::size_t a, std::size_t b) { return k.mean_place[a] < k.mean_place[b]; });
  return k;
}

}  // namespace modalbench::report
