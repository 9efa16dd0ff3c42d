#include "bench/sweep/convergence.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace modalbench::sweep {

// The asymptotic range ends where the error stops falling by more than
// max(sqrt(s), s^(p - 1)) for a step ratio s and nominal order p: below that
// it has met its round-off (or a solver's) floor. See docs/model.md,
// "Convergence order".
std::vector<ConvergenceRow> convergence_rows(const std::vector<SummaryRow>& summary,
                                             const std::vector<VariantInfo>& variants) {
  struct Point {
    double dt, error;
  };
  std::map<std::pair<std::string, std::string>, std::vector<Point>> points;
  std::vector<std::pair<std::string, std::string>> order;
  for (const SummaryRow& row : summary) {
    const auto key = std::make_pair(fmt::format("{}:{}", row.engine, row.variant), row.scenario);
    if (points.find(key) == points.end()) order.push_back(key);
    auto& p = points[key];
    // A row whose metrics.json could not be read has no errors.
    if (row.status != "ok" || !row.measured) continue;
    const double e = row.measured->rms_theta_vs_nonlinear;
    const double en = row.measured->rms_theta_vs_nonlinear_normalized;
    if (!(en < 0.1) || !(e > 0.0)) continue;
    p.push_back({row.dt, e});
  }
  std::vector<ConvergenceRow> rows;
  for (const auto& key : order) {
    ConvergenceRow row;
    row.engine = key.first.substr(0, key.first.find(':'));
    row.variant = key.first.substr(key.first.find(':') + 1);
    row.scenario = key.second;
    int nominal = 1;
    const auto described =
        std::find_if(variants.begin(), variants.end(),
                     [&](const VariantInfo& v) { return v.full_name() == key.first; });
    // A variant the results do not describe gets no order, never one guessed.
    if (described != variants.end() && described->nominal_order &&
        described->accuracy_controlled()) {
      nominal = *described->nominal_order;
      row.nominal_order = nominal;
      // Under accuracy control the error does not follow dt: no order.
      const bool accuracy = *described->accuracy_controlled();
      row.step_control = accuracy ? "accuracy" : "fixed";
      if (accuracy) points[key].clear();
    }
    std::vector<Point> p = points[key];
    std::sort(p.begin(), p.end(), [](const Point& a, const Point& b) { return a.dt > b.dt; });
    // Round-off shows as an error that falls by less than the step ratio to
    // the power (nominal order - 1), or its square root for first order.
    std::size_t used = p.empty() ? 0 : 1;
    while (used < p.size()) {
      const double step_ratio = p[used - 1].dt / p[used].dt;
      const double least = std::max(std::sqrt(step_ratio), std::pow(step_ratio, nominal - 1));
      if (!(p[used - 1].error / p[used].error > least)) break;
      ++used;
    }
    row.points = static_cast<int>(used);
    if (used > 0) {
      row.dt_max = p[0].dt;
      row.dt_min = p[used - 1].dt;
    }
    if (used >= 2) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (std::size_t i = 0; i < used; ++i) {
        const double x = std::log(p[i].dt), y = std::log(p[i].error);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
      }
      const double n = static_cast<double>(used);
      row.observed_order = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace modalbench::sweep
