#include "bench/cost/cost.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "bench/sweep/convergence.h"
#include "core/error.h"
#include "scenarios/scenario.h"

namespace modalbench::cost {
namespace {

bool same_dt(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(a, b); }

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

bool has_error(const LadderPoint& p) {
  return p.status == "ok" && std::isfinite(p.error) && p.error > 0.0;
}

// The target reached at point `p`, at its own measured cost.
TargetCost at_point(double target, Reach reach, const LadderPoint& p) {
  if (!std::isfinite(p.cost)) return {target, Reach::kNoTiming, kNaN, p.dt, kNaN};
  return {target, reach, p.cost, p.dt, p.evaluations / p.dt};
}

// Of the points that meet `target`, the cheapest with a timing; or the first
// without one when none has a timing; or null.
const LadderPoint* cheapest_meeting(const std::vector<const LadderPoint*>& candidates,
                                    double target) {
  const LadderPoint* best = nullptr;
  for (const LadderPoint* p : candidates) {
    if (!(p->error <= target)) continue;
    if (best == nullptr || (std::isfinite(p->cost) && !(best->cost <= p->cost))) best = p;
  }
  return best;
}

TargetCost one_target(const Ladder& ladder, double target) {
  std::vector<const LadderPoint*> range, others;
  bool any_diverged = false;
  for (const LadderPoint& p : ladder.points) {
    any_diverged = any_diverged || p.status == "diverged";
    if (!has_error(p)) continue;
    (p.in_range && !ladder.accuracy_control ? range : others).push_back(&p);
  }
  if (range.empty() && others.empty()) {
    return {target, any_diverged ? Reach::kDiverged : Reach::kNoResult, kNaN, kNaN, kNaN};
  }
  std::sort(range.begin(), range.end(),
            [](const LadderPoint* a, const LadderPoint* b) { return a->dt > b->dt; });
  if (range.empty()) {
    // Accuracy control (or no point in an asymptotic range): no power law
    // to interpolate on; the cheapest measured point that meets it.
    if (const LadderPoint* p = cheapest_meeting(others, target)) {
      return at_point(target, ladder.accuracy_control ? Reach::kMeasured : Reach::kOutsideRange,
                      *p);
    }
    return {target, Reach::kNotReached, kNaN, kNaN, kNaN};
  }
  // Met at the coarsest step of the range: that step's cost, not an
  // extrapolation towards coarser ones.
  if (range.front()->error <= target) return at_point(target, Reach::kAtCoarsest, *range.front());
  for (std::size_t i = 0; i + 1 < range.size(); ++i) {
    const LadderPoint& a = *range[i];
    const LadderPoint& b = *range[i + 1];
    if (!(a.error > target && b.error <= target)) continue;
    if (!std::isfinite(a.cost) || !std::isfinite(b.cost)) {
      return {target, Reach::kNoTiming, kNaN, kNaN, kNaN};
    }
    // Log-log: exact on a power law cost = C error^-q between the two.
    const double f = std::log(target / a.error) / std::log(b.error / a.error);
    const double cost = std::exp(std::log(a.cost) + f * std::log(b.cost / a.cost));
    const double dt = std::exp(std::log(a.dt) + f * std::log(b.dt / a.dt));
    // Evaluations per step are the scheme's, the same at both points for a
    // fixed-step scheme; their rate follows the interpolated dt.
    const double evals =
        std::isfinite(a.evaluations) && std::isfinite(b.evaluations)
            ? std::exp(std::log(a.evaluations / a.dt) +
                       f * std::log((b.evaluations / b.dt) / (a.evaluations / a.dt)))
            : kNaN;
    return {target, Reach::kInterpolated, cost, dt, evals};
  }
  // Below the range's finest error: a point beyond the range (in its floor)
  // may still meet it; else the floor is above the target when the ladder
  // goes on past the range, and otherwise the ladder simply ends too soon.
  const double finest_in_range = range.back()->dt;
  std::vector<const LadderPoint*> finer;
  for (const LadderPoint* p : others) {
    if (p->dt < finest_in_range) finer.push_back(p);
  }
  if (const LadderPoint* p = cheapest_meeting(others, target)) {
    return at_point(target, Reach::kOutsideRange, *p);
  }
  return {target, finer.empty() ? Reach::kNotReached : Reach::kBelowFloor, kNaN, kNaN, kNaN};
}

}  // namespace

std::string_view reach_name(Reach r) {
  switch (r) {
    case Reach::kInterpolated:
      return "interpolated";
    case Reach::kAtCoarsest:
      return "at_coarsest_step";
    case Reach::kMeasured:
      return "measured";
    case Reach::kOutsideRange:
      return "outside_asymptotic_range";
    case Reach::kNotReached:
      return "not_reached";
    case Reach::kBelowFloor:
      return "below_floor";
    case Reach::kDiverged:
      return "diverged";
    case Reach::kNoTiming:
      return "no_timing";
    case Reach::kNoResult:
      return "no_result";
  }
  return "";
}

std::string_view reach_text(Reach r) {
  switch (r) {
    case Reach::kInterpolated:
      return "interpolated";
    case Reach::kAtCoarsest:
      return "at the coarsest step (at most)";
    case Reach::kMeasured:
      return "measured (accuracy-controlled)";
    case Reach::kOutsideRange:
      return "outside the asymptotic range";
    case Reach::kNotReached:
      return "not reached";
    case Reach::kBelowFloor:
      return "below the floor";
    case Reach::kDiverged:
      return "diverged";
    case Reach::kNoTiming:
      return "no timing";
    case Reach::kNoResult:
      return "no result";
  }
  return "";
}

bool reached(Reach r) {
  return r == Reach::kInterpolated || r == Reach::kAtCoarsest || r == Reach::kMeasured ||
         r == Reach::kOutsideRange;
}

std::vector<TargetCost> cost_to_accuracy(const Ladder& ladder, std::span<const double> targets) {
  std::vector<TargetCost> out;
  for (double t : targets) out.push_back(one_target(ladder, t));
  return out;
}

double efficiency(double error, double cost) {
  if (!(std::isfinite(error) && error > 0.0 && std::isfinite(cost) && cost > 0.0)) return kNaN;
  return 1.0 / (error * cost);
}

std::vector<VariantCost> cost_table(const std::vector<SummaryRow>& summary,
                                    const std::vector<VariantInfo>& variants,
                                    const BenchmarkResults& bench, std::span<const double> targets,
                                    const std::map<std::string, double>& scenario_dt) {
  const std::vector<ConvergenceRow> convergence = sweep::convergence_rows(summary, variants);
  std::vector<VariantCost> table;
  auto find = [&](const std::string& e, const std::string& v, const std::string& s) {
    for (VariantCost& c : table) {
      if (c.ladder.engine == e && c.ladder.variant == v && c.ladder.scenario == s) return &c;
    }
    return static_cast<VariantCost*>(nullptr);
  };
  for (const SummaryRow& row : summary) {
    const std::string &e = row.engine, &v = row.variant, &s = row.scenario;
    VariantCost* c = find(e, v, s);
    if (c == nullptr) {
      table.emplace_back();
      c = &table.back();
      c->ladder.engine = e;
      c->ladder.variant = v;
      c->ladder.scenario = s;
    }
    LadderPoint p;
    p.dt = row.dt;
    p.status = row.status;
    if (row.measured) {
      p.error = row.measured->rms_theta_vs_nonlinear;
      p.evaluations = row.measured->dynamics_evaluations_per_step.value_or(kNaN);
    }
    const BenchmarkTiming* t = bench.find("step", fmt::format("{}:{}", e, v), s, p.dt);
    if (t != nullptr && t->error.empty() && std::isfinite(t->ns_per_step) && p.dt > 0.0) {
      p.cost = t->ns_per_step * 1e-9 / p.dt;
    }
    c->ladder.points.push_back(std::move(p));
  }
  for (VariantCost& c : table) {
    std::sort(c.ladder.points.begin(), c.ladder.points.end(),
              [](const LadderPoint& a, const LadderPoint& b) { return a.dt > b.dt; });
    for (const ConvergenceRow& k : convergence) {
      if (!k.of(c.ladder.engine, c.ladder.variant, c.ladder.scenario)) continue;
      c.step_control = k.step_control;
      c.ladder.accuracy_control = c.step_control == "accuracy";
      c.range_points = k.points;
      c.range_dt_max = k.dt_max.value_or(kNaN);
      c.range_dt_min = k.dt_min.value_or(kNaN);
    }
    // The range's points: the convergence analysis's (ok, an error below a
    // tenth of the peak, between its dt_max and dt_min).
    for (LadderPoint& p : c.ladder.points) {
      p.in_range = c.range_points > 0 && has_error(p) && p.dt <= c.range_dt_max * (1 + 1e-9) &&
                   p.dt >= c.range_dt_min * (1 - 1e-9);
    }
    c.targets = cost_to_accuracy(c.ladder, targets);
    const auto own = scenario_dt.find(c.ladder.scenario);
    if (own == scenario_dt.end()) {
      c.efficiency_note = "the scenario's own dt is not known";
    } else {
      c.efficiency_dt = own->second;
      const LadderPoint* at = nullptr;
      for (const LadderPoint& p : c.ladder.points) {
        if (same_dt(p.dt, own->second)) at = &p;
      }
      if (at == nullptr) {
        c.efficiency_note = "no job at the scenario's dt";
      } else if (at->status != "ok") {
        c.efficiency_note = at->status;
      } else if (!std::isfinite(at->cost)) {
        c.efficiency_note = "no timing";
      } else {
        c.efficiency = efficiency(at->error, at->cost);
        if (!std::isfinite(c.efficiency)) c.efficiency_note = "no error";
      }
      if (at != nullptr) c.evaluations_per_step = at->evaluations;
    }
    for (const LadderPoint& p : c.ladder.points) {
      if (!std::isfinite(c.evaluations_per_step) && p.status == "ok") {
        c.evaluations_per_step = p.evaluations;
      }
    }
  }
  return table;
}

std::map<std::string, double> scenario_dts(const std::vector<SummaryRow>& summary,
                                           const Manifest* manifest) {
  std::vector<std::string> specs;
  if (manifest != nullptr) specs = manifest->inputs.scenarios;
  for (const SummaryRow& row : summary) specs.push_back(row.scenario);
  std::map<std::string, double> out;
  for (const std::string& spec : specs) {
    if (spec.empty()) continue;
    try {
      const Scenario s = find_scenario(spec);
      out.emplace(s.name, s.dt);
    } catch (const InputError&) {
      // a file no longer there, or a name that is not built in
    }
  }
  return out;
}

Json cost_json(const std::vector<VariantCost>& table) {
  Json out = Json::array();
  for (const VariantCost& c : table) {
    Json targets = Json::array();
    for (const TargetCost& t : c.targets) {
      targets.push_back({{"rms_theta", t.target},
                         {"reach", reach_name(t.reach)},
                         {"cpu_seconds_per_simulated_second", number_or_null(t.cost)},
                         {"dt", number_or_null(t.dt)},
                         {"dynamics_evaluations_per_simulated_second",
                          number_or_null(t.evaluations_per_second)}});
    }
    Json ladder = Json::array();
    for (const LadderPoint& p : c.ladder.points) {
      ladder.push_back({{"dt", p.dt},
                        {"status", p.status},
                        {"rms_theta_vs_nonlinear", number_or_null(p.error)},
                        {"cpu_seconds_per_simulated_second", number_or_null(p.cost)},
                        {"dynamics_evaluations_per_step", number_or_null(p.evaluations)},
                        {"in_asymptotic_range", p.in_range}});
    }
    out.push_back({{"engine", c.ladder.engine},
                   {"variant", c.ladder.variant},
                   {"scenario", c.ladder.scenario},
                   {"step_control", c.step_control.empty() ? Json(nullptr) : Json(c.step_control)},
                   {"asymptotic_range",
                    {{"points", c.range_points},
                     {"dt_max", number_or_null(c.range_dt_max)},
                     {"dt_min", number_or_null(c.range_dt_min)}}},
                   {"dynamics_evaluations_per_step", number_or_null(c.evaluations_per_step)},
                   {"efficiency",
                    {{"dt", number_or_null(c.efficiency_dt)},
                     {"per_rad", number_or_null(c.efficiency)},
                     {"note", c.efficiency_note}}},
                   {"targets", targets},
                   {"ladder", ladder}});
  }
  return out;
}

const std::vector<std::string> kCsvColumns = {"engine",
                                              "variant",
                                              "scenario",
                                              "rms_theta",
                                              "reach",
                                              "cpu_seconds_per_simulated_second",
                                              "dt",
                                              "dynamics_evaluations_per_simulated_second",
                                              "dynamics_evaluations_per_step",
                                              "efficiency_dt",
                                              "efficiency_per_rad"};

Json cost_csv_rows(const std::vector<VariantCost>& table) {
  Json rows = Json::array();
  for (const VariantCost& c : table) {
    for (const TargetCost& t : c.targets) {
      rows.push_back(
          {{"engine", c.ladder.engine},
           {"variant", c.ladder.variant},
           {"scenario", c.ladder.scenario},
           {"rms_theta", t.target},
           {"reach", reach_name(t.reach)},
           {"cpu_seconds_per_simulated_second", number_or_null(t.cost)},
           {"dt", number_or_null(t.dt)},
           {"dynamics_evaluations_per_simulated_second", number_or_null(t.evaluations_per_second)},
           {"dynamics_evaluations_per_step", number_or_null(c.evaluations_per_step)},
           {"efficiency_dt", number_or_null(c.efficiency_dt)},
           {"efficiency_per_rad", number_or_null(c.efficiency)}});
    }
  }
  return rows;
}

}  // namespace modalbench::cost
