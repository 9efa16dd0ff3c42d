// What each part of the page covers of the sweep, and why the rest is not
// there: the scenarios the per-variant parts leave out, the scenarios with
// no timed ladder, the accuracies variants do not reach, and the variants
// without a frequency response.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/cost/cost.h"
#include "bench/report/sections.h"

namespace modalbench::report {

namespace {

// The scenarios with step/ timings at two or more of their steps: those a
// cost to accuracy can be interpolated on.
std::vector<std::string> timed_scenarios(const Report& r) {
  std::vector<std::string> out;
  if (!r.bench) return out;
  for (const std::string& s : r.scenarios) {
    std::map<std::string, std::set<double>> steps;  // variant -> timed dts
    for (const BenchmarkTiming& t : r.bench->timings) {
      if (t.kind == "step" && t.scenario == s && t.dt > 0.0 && t.error.empty()) {
        steps[t.subject].insert(t.dt);
      }
    }
    if (std::any_of(steps.begin(), steps.end(),
                    [](const auto& v) { return v.second.size() > 1; })) {
      out.push_back(s);
    }
  }
  return out;
}

// The accuracies some variants do not reach on the focus scenario's ladder.
void reach_items(std::vector<std::string>& items, const Report& r) {
  if (!r.bench || r.dts.empty()) return;
  const std::vector<cost::VariantCost>& costs = r.focus_costs;
  for (std::size_t i = 0; i < std::size(cost::kTargets); ++i) {
    std::vector<std::string> not_reached;
    for (const cost::VariantCost& c : costs) {
      if (c.targets[i].reach == cost::Reach::kNotReached) {
        not_reached.push_back(c.ladder.engine + ":" + c.ladder.variant);
      }
    }
    if (not_reached.empty()) continue;
    items.push_back(fmt::format(
        "Cost to accuracy, {} rad on {}: {} of {} variants do not reach it on the sweep's steps "
        "(the finest is {} s; their error is still falling there, so a finer step would reach "
        "it): {}.",
        sig(cost::kTargets[i], 2), r.scenario, not_reached.size(), costs.size(),
        dt_str(r.dts.front()), fmt::join(not_reached, ", ")));
  }
}

}  // namespace

std::vector<std::string> coverage_items(const Report& r, std::size_t frf_variants) {
  std::vector<std::string> items;
  std::vector<std::string> others;
  for (const std::string& s : r.scenarios) {
    if (s != r.scenario) others.push_back(s);
  }
  if (!others.empty()) {
    items.push_back(fmt::format(
        "The per-variant figures and tables (the paper's figures, errors, frequencies, energy, "
        "damping of each variant) are on {} at dt = {} s only; {} appear in the convergence "
        "orders, the stability boundary and data/summary.csv.",
        r.scenario, dt_str(r.dt), fmt::join(others, ", ")));
  }
  if (!r.bench) {
    items.push_back(
        "Cost, work-precision, cost to accuracy and the ranking: no benchmark was "
        "given (--bench).");
  } else {
    const std::vector<std::string> timed = timed_scenarios(r);
    std::vector<std::string> untimed;
    for (const std::string& s : r.scenarios) {
      if (std::find(timed.begin(), timed.end(), s) == timed.end()) untimed.push_back(s);
    }
    if (!untimed.empty()) {
      items.push_back(fmt::format(
          "Work-precision, cost to accuracy and the ranking cover {}: the benchmark timed no "
          "variant at two or more steps of {} (modalbench-bench times the sweep's steps on "
          "paper only).",
          timed.empty() ? std::string("no scenario") : fmt::format("{}", fmt::join(timed, ", ")),
          fmt::join(untimed, ", ")));
    }
    reach_items(items, r);
  }
  if (frf_variants < r.variants.size()) {
    items.push_back(fmt::format(
        "The frequency response covers {} of the {} variants{}.", frf_variants, r.variants.size(),
        frf_variants == 0 ? " (no --frf was given)"
                          : " (the main job measures one variant of each engine: a frequency "
                            "response is a sweep of its own per variant)"));
  }
  return items;
}

}  // namespace modalbench::report
