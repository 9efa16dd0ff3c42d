#include "bench/report/verdict.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/cost/cost.h"
#include "bench/report/sections.h"

namespace modalbench::report {

Energy energy_behaviour(double final_value, double max_abs) {
  if (!std::isfinite(final_value) || !std::isfinite(max_abs)) return Energy::kUnknown;
  // A drift is a trend: the final value near the largest, not an
  // oscillation around 0.
  if (std::abs(final_value) > kEnergyDriftLimit && std::abs(final_value) > 0.5 * max_abs) {
    return final_value < 0.0 ? Energy::kLosing : Energy::kGaining;
  }
  return Energy::kBounded;
}

const char* energy_word(Energy e) {
  switch (e) {
    case Energy::kBounded:
      return "bounded";
    case Energy::kLosing:
      return "drifting down";
    case Energy::kGaining:
      return "growing";
    case Energy::kUnknown:
      break;
  }
  return "unknown";
}

namespace {

// The band a cost can be in: [lo, hi]; an upper bound's lo is 0.
std::pair<double, double> band(const TargetCostBound& c) {
  const double half = std::isfinite(c.spread) ? c.spread / 2.0 : 0.0;
  return {c.upper_bound ? 0.0 : c.cost * (1.0 - half), c.cost * (1.0 + half)};
}

}  // namespace

bool clearly_more_accurate(double a, double b) {
  return std::isfinite(a) && (!std::isfinite(b) || a * (1.0 + kAccuracyMargin) < b);
}

bool clearly_cheaper(const TargetCostBound& a, const TargetCostBound& b) {
  return std::isfinite(a.cost) && (!std::isfinite(b.cost) || band(a).second < band(b).first);
}

std::vector<std::size_t> most_accurate(const std::vector<double>& errors) {
  double best = INFINITY;
  for (double e : errors) {
    if (std::isfinite(e)) best = std::min(best, e);
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (std::isfinite(errors[i]) && errors[i] <= best * (1.0 + kAccuracyMargin)) out.push_back(i);
  }
  std::stable_sort(out.begin(), out.end(),
                   [&](std::size_t a, std::size_t b) { return errors[a] < errors[b]; });
  return out;
}

std::vector<std::size_t> cheapest(const std::vector<TargetCostBound>& costs) {
  std::vector<std::size_t> out;
  for (std::size_t a = 0; a < costs.size(); ++a) {
    if (!std::isfinite(costs[a].cost)) continue;
    bool beaten = false;
    for (std::size_t b = 0; b < costs.size() && !beaten; ++b) {
      beaten =
          b != a && std::isfinite(costs[b].cost) && band(costs[b]).second < band(costs[a]).first;
    }
    if (!beaten) out.push_back(a);
  }
  std::stable_sort(out.begin(), out.end(), [&](std::size_t a, std::size_t b) {
    if (costs[a].upper_bound != costs[b].upper_bound) return !costs[a].upper_bound;
    return costs[a].cost < costs[b].cost;
  });
  return out;
}

TargetCostBound target_cost_bound(const cost::VariantCost& c, std::size_t i,
                                  const BenchmarkResults& bench, const std::string& scenario) {
  const cost::TargetCost& tc = c.targets.at(i);
  if (!cost::reached(tc.reach) || !std::isfinite(tc.cost)) return {};
  TargetCostBound b{tc.cost, tc.dt, tc.reach == cost::Reach::kAtCoarsest, kNaN};
  const std::string full = c.ladder.engine + ":" + c.ladder.variant;
  for (const cost::LadderPoint& p : c.ladder.points) {
    const BenchmarkTiming* t = bench.find("step", full, scenario, p.dt);
    if (t != nullptr && t->spread && !(*t->spread <= b.spread)) b.spread = *t->spread;
  }
  return b;
}

std::string timing_text(const BenchmarkTiming& t) {
  return t.spread ? fmt::format("{} ns ± {:.0f} %", sig(t.ns_per_step, 3), *t.spread * 50.0)
                  : fmt::format("{} ns (spread unknown)", sig(t.ns_per_step, 3));
}

namespace {

// A variant's figures at the report's scenario and dt.
struct Candidate {
  const VariantData* v = nullptr;
  double error = kNaN;
  TargetCostBound cost;
};

double error_of(const VariantData& v) {
  if (v.row == nullptr || v.status != "ok") return kNaN;
  return measured(*v.row, &Measured::rms_theta_vs_nonlinear);
}

// The costs to kVerdictTarget of every variant on the focus scenario, by
// full name; upper bounds marked.
std::map<std::string, TargetCostBound> target_costs(const Report& r) {
  std::map<std::string, TargetCostBound> out;
  if (!r.bench) return out;
  for (const cost::VariantCost& c : r.focus_costs) {
    const TargetCostBound b = target_cost_bound(c, kVerdictTargetIndex, *r.bench, r.scenario);
    if (!std::isfinite(b.cost)) continue;
    const std::string full = c.ladder.engine + ":" + c.ladder.variant;
    out[full] = b;
  }
  return out;
}

// The candidates of `pool` at `indices`.
std::vector<const Candidate*> pick(const std::vector<const Candidate*>& pool,
                                   const std::vector<std::size_t>& indices) {
  std::vector<const Candidate*> out;
  for (std::size_t i : indices) out.push_back(pool[i]);
  return out;
}

std::vector<const Candidate*> cheapest_of(const std::vector<const Candidate*>& pool) {
  std::vector<TargetCostBound> costs;
  for (const Candidate* c : pool) costs.push_back(c->cost);
  return pick(pool, report::cheapest(costs));
}

std::vector<const Candidate*> accurate_of(const std::vector<const Candidate*>& pool) {
  std::vector<double> errors;
  for (const Candidate* c : pool) errors.push_back(c->error);
  return pick(pool, report::most_accurate(errors));
}

std::vector<std::string> names(const std::vector<const Candidate*>& list, std::size_t from = 0) {
  std::vector<std::string> out;
  for (std::size_t i = from; i < list.size(); ++i) out.push_back(list[i]->v->full);
  return out;
}

// "a", "a and b", "a, b and c".
std::string and_list(const std::vector<std::string>& items) {
  if (items.empty()) return "";
  if (items.size() == 1) return items.front();
  std::vector<std::string> head(items.begin(), items.end() - 1);
  return fmt::format("{} and {}", fmt::join(head, ", "), items.back());
}

std::string cost_text(const TargetCostBound& c) {
  return fmt::format("{}{} s/s", c.upper_bound ? "at most " : "", sci(c.cost));
}

VerdictNeed accuracy_need(const Verdict& out, const std::vector<const Candidate*>& all) {
  VerdictNeed n{"accuracy", "accurate vibration", "", {}};
  const std::vector<const Candidate*> best = accurate_of(all);
  n.variants = names(best);
  if (best.empty()) {
    n.sentence = "No variant ran to the end at this step: nothing to compare.";
    return n;
  }
  n.sentence =
      fmt::format("Most accurate on {} at dt = {} s: {} (RMS theta error {} rad)", out.scenario,
                  dt_str(out.dt), best.front()->v->full, sci(best.front()->error));
  if (best.size() > 1) {
    std::vector<std::string> ties;
    for (std::size_t i = 1; i < best.size(); ++i) {
      ties.push_back(fmt::format("{} ({} rad)", best[i]->v->full, sci(best[i]->error)));
    }
    n.sentence +=
        fmt::format(", tied within {:.0f} % by {}", kAccuracyMargin * 100.0, and_list(ties));
  }
  n.sentence += ".";
  return n;
}

VerdictNeed cost_need(const Report& r, const std::vector<const Candidate*>& all) {
  VerdictNeed n{"cost", fmt::format("least cost to {} rad", sig(kVerdictTarget, 2)), "", {}};
  if (!r.bench) {
    n.sentence = "No timing benchmark was given (report --bench): cost is not compared.";
    return n;
  }
  const std::vector<const Candidate*> best = cheapest_of(all);
  n.variants = names(best);
  if (best.empty()) {
    n.sentence = fmt::format(
        "No variant reaches an RMS theta error of {} rad on {} at the "
        "sweep's steps.",
        sig(kVerdictTarget, 2), r.scenario);
    return n;
  }
  std::vector<std::string> values, bounds;
  for (const Candidate* c : best) {
    (c->cost.upper_bound ? bounds : values)
        .push_back(fmt::format("{} ({})", c->v->full, cost_text(c->cost)));
  }
  n.sentence = fmt::format(
      "Least CPU time per simulated second to an RMS theta error of {} rad "
      "on {}: ",
      sig(kVerdictTarget, 2), r.scenario);
  if (!values.empty()) {
    n.sentence += values.size() == 1
                      ? values.front()
                      : fmt::format("{}, which tie within their timings' spread", and_list(values));
  }
  if (!bounds.empty()) {
    n.sentence += fmt::format(
        "{}{} meet it already at their coarsest step, so their cost is an upper bound, not "
        "ranked",
        values.empty() ? "" : "; ", and_list(bounds));
  }
  n.sentence += ".";
  return n;
}

VerdictNeed energy_need(const std::vector<const Candidate*>& all) {
  VerdictNeed n{"energy", "energy behaviour", "", {}};
  std::vector<std::string> bounded, losing, gaining;
  for (const Candidate* c : all) {
    if (c->v->row == nullptr || c->v->status != "ok") continue;
    const Energy e = energy_behaviour(measured(*c->v->row, &Measured::energy_drift_final),
                                      measured(*c->v->row, &Measured::energy_drift_max_abs));
    if (e == Energy::kBounded) bounded.push_back(c->v->full);
    if (e == Energy::kLosing) losing.push_back(c->v->full);
    if (e == Energy::kGaining) gaining.push_back(c->v->full);
  }
  n.variants = bounded;
  std::vector<std::string> parts;
  if (!bounded.empty()) {
    parts.push_back(fmt::format("bounded (no trend beyond {} of E(0)): {}", sci(kEnergyDriftLimit),
                                and_list(bounded)));
  }
  if (!losing.empty()) parts.push_back(fmt::format("drifting down: {}", and_list(losing)));
  if (!gaining.empty()) parts.push_back(fmt::format("growing: {}", and_list(gaining)));
  n.sentence = parts.empty() ? "No job ran to the end: energy is not compared."
                             : fmt::format("Energy over the run: {}.", fmt::join(parts, "; "));
  return n;
}

VerdictNeed stability_need(const Verdict& out, const std::optional<StabilityRecord>& stability,
                           const std::vector<const Candidate*>& all) {
  VerdictNeed n{"stability", "the largest stable step", "", {}};
  if (!stability) {
    n.sentence = fmt::format("No stability search on {} in these results (sweep --stability).",
                             out.scenario);
    return n;
  }
  double best = 0.0;
  std::vector<std::string> capped;
  std::vector<std::pair<double, std::string>> found;
  for (const Candidate* c : all) {
    for (const StabilityVariant& s : stability->variants) {
      if (s.variant != c->v->full || !s.search.dt_max) continue;
      if (s.search.status == "stable_at_cap") {
        capped.push_back(fmt::format("{} (stable up to {} s, the search's cap)", s.variant,
                                     sig(*s.search.dt_max, 3)));
      } else {
        found.emplace_back(*s.search.dt_max, s.variant);
        best = std::max(best, *s.search.dt_max);
      }
    }
  }
  std::vector<std::string> top;
  for (const auto& [dt, name] : found) {
    if (dt >= best * (1.0 - kAccuracyMargin)) {
      top.push_back(fmt::format("{} ({} s, omega_2 dt = {})", name, sig(dt, 3),
                                sig(dt * stability->omega_2, 3)));
      n.variants.push_back(name);
    }
  }
  std::vector<std::string> parts;
  if (!top.empty()) {
    parts.push_back(fmt::format("largest stable step found on {}: {}{}", out.scenario,
                                and_list(top), top.size() > 1 ? " (within 10 %: a tie)" : ""));
  }
  if (!capped.empty()) parts.push_back(fmt::format("a lower bound only: {}", and_list(capped)));
  n.sentence = parts.empty() ? "The stability search found no boundary."
                             : fmt::format("{}.", fmt::join(parts, "; "));
  if (!n.sentence.empty()) n.sentence[0] = static_cast<char>(std::toupper(n.sentence[0]));
  return n;
}

VerdictNeed precision_need(const std::vector<const Candidate*>& all) {
  VerdictNeed n{"precision", "float or double", "", {}};
  std::vector<std::string> single, unknown;
  std::size_t doubles = 0;
  for (const Candidate* c : all) {
    const std::string p = c->v->info ? c->v->info->precision : "";
    if (p == "double") {
      ++doubles;
      n.variants.push_back(c->v->full);
    } else if (p == "float") {
      single.push_back(c->v->full);
    } else {
      unknown.push_back(c->v->full);
    }
  }
  n.sentence = fmt::format("{} variants compute in double precision", doubles);
  n.sentence +=
      single.empty() ? "; none in float" : fmt::format("; in float: {}", and_list(single));
  if (!unknown.empty()) {
    n.sentence += fmt::format("; not recorded in the results: {}", and_list(unknown));
  }
  n.sentence += ".";
  return n;
}

}  // namespace

Verdict make_verdict(const Report& r, const std::optional<StabilityRecord>& stability) {
  Verdict out;
  out.scenario = r.scenario;
  out.dt = r.dt;
  const std::map<std::string, TargetCostBound> costs = target_costs(r);
  std::vector<Candidate> candidates(r.variants.size());
  std::vector<const Candidate*> all;
  for (std::size_t i = 0; i < r.variants.size(); ++i) {
    Candidate& c = candidates[i];
    c.v = &r.variants[i];
    c.error = error_of(*c.v);
    if (const auto it = costs.find(c.v->full); it != costs.end()) c.cost = it->second;
    all.push_back(&c);
  }
  std::vector<const SummaryRow*> rows;
  for (const VariantData& v : r.variants) {
    if (v.row != nullptr) rows.push_back(v.row);
  }
  const double resolution = damping_resolution(rows);
  out.damping_resolution = resolution;
  for (const EngineData& e : r.engines) {
    std::vector<const Candidate*> mine;
    for (std::size_t i : e.variants) mine.push_back(&candidates[i]);
    VerdictEngine row;
    row.engine = e.name;
    const std::vector<const Candidate*> accurate = accurate_of(mine);
    const Candidate* pick = accurate.empty() ? mine.front() : accurate.front();
    row.accurate = accurate.empty() ? "" : pick->v->full;
    row.accurate_ties = names(accurate, 1);
    const std::vector<const Candidate*> cheap = cheapest_of(mine);
    if (!cheap.empty()) {
      row.cheapest = cheap.front()->v->full;
      row.cheapest_ties = names(cheap, 1);
      row.cheapest_cost = cheap.front()->cost;
    }
    const VariantData& v = *pick->v;
    row.error = pick->error;
    if (v.row != nullptr && v.status == "ok") {
      row.energy_final = measured(*v.row, &Measured::energy_drift_final);
      row.energy =
          energy_behaviour(row.energy_final, measured(*v.row, &Measured::energy_drift_max_abs));
      for (std::size_t m = 0; m < 2; ++m) row.damping_difference[m] = numerical_damping(*v.row, m);
    }
    if (stability) {
      for (const StabilityVariant& s : stability->variants) {
        if (s.variant != v.full) continue;
        row.dt_max = s.search.dt_max;
        row.dt_max_is_bound = s.search.status == "stable_at_cap";
        row.omega_dt_max = s.omega_dt_max;
      }
    }
    if (const BenchmarkTiming* t = step_timing(r, v)) {
      row.ns_per_step = t->ns_per_step;
      row.spread = t->spread;
    }
    row.precision = v.info ? v.info->precision : "";
    out.engines.push_back(std::move(row));
  }
  out.needs.push_back(accuracy_need(out, all));
  out.needs.push_back(cost_need(r, all));
  out.needs.push_back(energy_need(all));
  out.needs.push_back(stability_need(out, stability, all));
  out.needs.push_back(precision_need(all));
  return out;
}

Json to_json(const Verdict& v) {
  Json engines = Json::array();
  for (const VerdictEngine& e : v.engines) {
    engines.push_back({{"engine", e.engine},
                       {"most_accurate", text_or_null(e.accurate)},
                       {"most_accurate_ties", e.accurate_ties},
                       {"cheapest", text_or_null(e.cheapest)},
                       {"cheapest_ties", e.cheapest_ties},
                       {"cheapest_cost",
                        std::isfinite(e.cheapest_cost.cost) ? Json(e.cheapest_cost.cost) : Json()},
                       {"cheapest_cost_is_upper_bound", e.cheapest_cost.upper_bound},
                       {"rms_theta_error", std::isfinite(e.error) ? Json(e.error) : Json()},
                       {"energy", energy_word(e.energy)},
                       {"dt_max", optional_json(e.dt_max)},
                       {"dt_max_is_lower_bound", e.dt_max_is_bound},
                       {"omega_dt_max", optional_json(e.omega_dt_max)},
                       {"ns_per_step", std::isfinite(e.ns_per_step) ? Json(e.ns_per_step) : Json()},
                       {"ns_per_step_spread", optional_json(e.spread)},
                       {"precision", text_or_null(e.precision)},
                       {"damping_ratio_minus_reference",
                        pair_json({e.damping_difference[0], e.damping_difference[1]})}});
  }
  Json needs = Json::array();
  for (const VerdictNeed& n : v.needs) {
    needs.push_back(
        {{"id", n.id}, {"need", n.need}, {"sentence", n.sentence}, {"variants", n.variants}});
  }
  return {{"scenario", v.scenario},
          {"dt", v.dt},
          {"target_rms_theta", v.target},
          {"accuracy_margin", kAccuracyMargin},
          {"damping_resolution",
           std::isfinite(v.damping_resolution) ? Json(v.damping_resolution) : Json()},
          {"engines", engines},
          {"needs", needs}};
}

}  // namespace modalbench::report
