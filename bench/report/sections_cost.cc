// The cost-to-accuracy section: per scenario with a ladder of timed steps,
// the CPU time and the dynamics evaluations per simulated second each
// variant needs to reach RMS theta errors of 1e-3, 1e-6 and 1e-9 rad
// (bench/cost/cost.h), the cheapest in bold, every cell that is not reached
// shown as such, and the findings computed from the table.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/cost/cost.h"
#include "bench/report/sections.h"
#include "bench/report/verdict.h"

namespace modalbench::report {
namespace {

using cost::Reach;
using cost::TargetCost;
using cost::VariantCost;

// A reached target's value in one of the two currencies.
double value_of(const TargetCost& t, bool evaluations) {
  if (!cost::reached(t.reach)) return kNaN;
  return evaluations ? t.evaluations_per_second : t.cost;
}

Cell target_cell(const TargetCost& t, bool evaluations, double best) {
  if (!cost::reached(t.reach)) {
    return Cell(std::string(cost::reach_text(t.reach)),
                t.reach == Reach::kDiverged ? Cell::Tone::kBad : Cell::Tone::kNote);
  }
  const double v = value_of(t, evaluations);
  if (!std::isfinite(v)) return Cell(evaluations ? "not counted" : "no timing", Cell::Tone::kNote);
  std::string text =
      fmt::format("{}{} (dt {})", t.reach == Reach::kAtCoarsest ? "<= " : "", sci(v), sig(t.dt, 3));
  if (t.reach == Reach::kOutsideRange) text += ", outside the asymptotic range";
  if (t.reach == Reach::kMeasured) text += ", measured";
  return Cell(std::move(text), v == best ? Cell::Tone::kBest : Cell::Tone::kNumber);
}

std::string full_name(const VariantCost& c) {
  return fmt::format("{}:{}", c.ladder.engine, c.ladder.variant);
}

int timed_points(const VariantCost& c) {
  int n = 0;
  for (const cost::LadderPoint& p : c.ladder.points) n += std::isfinite(p.cost) ? 1 : 0;
  return n;
}

// For target i: the variants that are cheapest (those the measurements
// cannot tell apart tie; upper bounds are named as such, never placed), in
// words.
std::string finding(const std::vector<const VariantCost*>& rows, std::size_t i, bool evaluations,
                    const std::string& scenario, const BenchmarkResults& bench) {
  std::vector<TargetCostBound> costs;
  std::vector<std::string> not_reached;
  std::size_t reached = 0;
  for (const VariantCost* c : rows) {
    TargetCostBound b = target_cost_bound(*c, i, bench, c->ladder.scenario);
    // Evaluations are counted, not timed: no spread.
    if (evaluations) b = {value_of(c->targets[i], true), b.dt, b.upper_bound, kNaN};
    if (std::isfinite(b.cost)) {
      ++reached;
    } else if (!evaluations) {
      not_reached.push_back(
          fmt::format("{} ({})", full_name(*c), cost::reach_text(c->targets[i].reach)));
    }
    costs.push_back(b);
  }
  const double target = cost::kTargets[i];
  const char* unit = evaluations ? "dynamics evaluations per simulated second" : "s/s";
  const std::string where = fmt::format("RMS theta {} rad on {}{}", sig(target, 2), scenario,
                                        evaluations ? ", in evaluations" : "");
  if (reached == 0) return where + ": no variant reaches it on this ladder.";
  std::vector<std::string> values, bounds;
  for (std::size_t k : cheapest(costs)) {
    (costs[k].upper_bound ? bounds : values)
        .push_back(fmt::format("{} ({}{} {})", full_name(*rows[k]),
                               costs[k].upper_bound ? "at most " : "", sci(costs[k].cost), unit));
  }
  std::string s = where + ": ";
  if (!values.empty()) {
    s += values.size() == 1 ? "cheapest " + values.front()
                            : fmt::format("cheapest, tied{}: {}",
                                          evaluations ? "" : " within their timings' spread",
                                          fmt::join(values, ", "));
  }
  if (!bounds.empty()) {
    s += fmt::format("{}met already at the coarsest step (an upper bound, not ranked): {}",
                     values.empty() ? "" : "; ", fmt::join(bounds, ", "));
  }
  if (!evaluations) {
    s += fmt::format("; {} of {} variants reach it", reached, rows.size());
    if (!not_reached.empty() && not_reached.size() <= 6) {
      s += fmt::format(" (not: {})", fmt::join(not_reached, ", "));
    }
  }
  return s + ".";
}

}  // namespace

void cost_section(Document& doc, const Report& r) {
  doc.heading(2, "Cost to accuracy", "cost-to-accuracy");
  if (!r.bench) {
    doc.paragraph("No timing benchmark was given (--bench): no cost to accuracy.");
    return;
  }
  const std::vector<VariantCost> table = cost::cost_table(
      r.results.summary, r.results.variants, *r.bench, cost::kTargets,
      cost::scenario_dts(r.results.summary, r.results.manifest ? &*r.results.manifest : nullptr));
  doc.paragraph(
      "What each variant pays to reach an RMS theta error of 1e-3, 1e-6 and 1e-9 rad against "
      "the nonlinear reference: CPU seconds per simulated second (the step/ benchmark's median "
      "time per step over dt), and dynamics evaluations per simulated second (the engine's own "
      "count per step over dt, which this machine's noise does not move). Interpolated in "
      "log-log between the variant's two work-precision points on either side of the target, "
      "within its asymptotic range (the convergence analysis's, see Convergence), never "
      "extrapolated past its ladder of steps. '<=' marks a target met at the range's coarsest "
      "step already: that step's cost, an upper bound; 'outside the asymptotic range', one "
      "met only at a step past it, at that step's own cost; 'not reached', a ladder whose "
      "smallest error is above the target while still falling; 'below the floor', an error "
      "that stopped falling above it; 'measured', an accuracy-controlled variant's cheapest "
      "point that meets it. The cheapest of each column is in bold. The efficiency is 1 / "
      "(error x cost) at the scenario's own dt, in 1/rad. docs/model.md, Cost to accuracy, "
      "gives the rule.");
  std::vector<std::string> findings, single;
  for (const std::string& scenario : r.scenarios) {
    std::vector<const VariantCost*> rows;
    int ladders = 0;
    for (const VariantData& v : r.variants) {
      for (const VariantCost& c : table) {
        if (c.ladder.engine == v.engine && c.ladder.variant == v.variant &&
            c.ladder.scenario == scenario) {
          rows.push_back(&c);
          ladders += timed_points(c) >= 2 ? 1 : 0;
        }
      }
    }
    if (rows.empty()) continue;
    if (ladders == 0) {
      single.push_back(scenario);
      continue;
    }
    for (bool evaluations : {false, true}) {
      std::vector<double> best(std::size(cost::kTargets), INFINITY);
      for (const VariantCost* c : rows) {
        for (std::size_t i = 0; i < best.size(); ++i) {
          const double v = value_of(c->targets[i], evaluations);
          if (std::isfinite(v)) best[i] = std::min(best[i], v);
        }
      }
      Table t{{"variant", "evaluations per step"}, {}};
      for (double target : cost::kTargets) {
        t.header.push_back(fmt::format("RMS theta {} rad", sig(target, 2)));
      }
      if (!evaluations) t.header.push_back("efficiency (1/rad) at the scenario's dt");
      for (const VariantCost* c : rows) {
        // Evaluations are counted by the harness, not timed: no mark there.
        std::vector<Cell> row = {
            Cell(evaluations ? full_name(*c) : timed_name(r, full_name(*c))),
            number(std::isfinite(c->evaluations_per_step) ? sig(c->evaluations_per_step, 4) : "-")};
        for (std::size_t i = 0; i < best.size(); ++i) {
          row.push_back(target_cell(c->targets[i], evaluations, best[i]));
        }
        if (!evaluations) {
          row.push_back(
              std::isfinite(c->efficiency)
                  ? number(fmt::format("{} (dt {})", sci(c->efficiency), sig(c->efficiency_dt, 3)))
                  : Cell(c->efficiency_note, Cell::Tone::kNote));
        }
        t.rows.push_back(std::move(row));
      }
      doc.table(evaluations
                    ? fmt::format("Dynamics evaluations per simulated second to reach an "
                                  "accuracy on {} (cheapest in bold)",
                                  scenario)
                    : fmt::format("CPU seconds per simulated second to reach an accuracy on {} "
                                  "(cheapest in bold)",
                                  scenario),
                std::move(t));
      for (std::size_t i = 0; i < best.size(); ++i) {
        findings.push_back(finding(rows, i, evaluations, scenario, *r.bench));
      }
    }
  }
  if (any_driver_timed(r)) doc.paragraph(kDriverNote);
  if (!single.empty()) {
    findings.push_back(fmt::format(
        "No table for {}: the benchmark timed no variant there at two or more of the sweep's "
        "steps, and a cost to accuracy is interpolated between timed steps (modalbench-bench "
        "times every dt of the sweep on paper only).",
        fmt::join(single, ", ")));
  }
  if (!findings.empty()) doc.list(std::move(findings));
}

}  // namespace modalbench::report
