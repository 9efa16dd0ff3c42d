// The report's conclusions: the findings computed from the run's numbers,
// and the ranking with its reasons.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "bench/report/sections.h"
#include "bench/report/verdict.h"

namespace modalbench::report {

namespace {

// The most and least accurate variants, and the linearisation error.
void accuracy_findings(std::vector<std::string>& items, const Report& r) {
  const VariantData* best = nullptr;
  const VariantData* worst = nullptr;
  const auto error = [](const VariantData& v) {
    return measured(*v.row, &Measured::rms_theta_vs_nonlinear);
  };
  const auto normalized = [](const VariantData& v) {
    return measured(*v.row, &Measured::rms_theta_vs_nonlinear_normalized);
  };
  for (const VariantData& v : r.variants) {
    if (v.row == nullptr || v.status != "ok") continue;
    const double e = error(v);
    if (!std::isfinite(e)) continue;
    if (best == nullptr || e < error(*best)) best = &v;
    if (worst == nullptr || e > error(*worst)) worst = &v;
  }
  if (best != nullptr) {
    items.push_back(fmt::format(
        "Most accurate: {}, RMS theta error {} rad against the nonlinear reference ({} of the "
        "peak); least accurate of those that ran to the end: {}, {} rad ({} of the peak).",
        best->full, sci(error(*best)), sci(normalized(*best)), worst->full, sci(error(*worst)),
        sci(normalized(*worst))));
    // The linearisation error, from the best variant's error against the
    // eigen-solution (the engine is far closer to the nonlinear model).
    items.push_back(fmt::format(
        "The eigen-solution (the linearised model) is {} rad RMS in theta from the best engine "
        "run and so from the nonlinear model: at {} deg that is the linearisation error, the "
        "paper's 'small differences' between its linear and nonlinear curves; every variant "
        "with a smaller error than this is closer to the nonlinear model than the linear model "
        "is.",
        sci(measured(*best->row, &Measured::rms_theta_vs_linear)),
        r.have_parameters ? sig(r.initial.theta * 180.0 / std::numbers::pi, 3) : "-"));
  }
}

// The observed orders against the nominal ones.
void order_findings(std::vector<std::string>& items, const Report& r) {
  std::vector<std::string> as_nominal, below, no_order, solver;
  for (const VariantData& v : r.variants) {
    const ConvergenceRow* c = convergence_row(r, v, r.scenario);
    if (c == nullptr) continue;
    if (!c->observed_order || !c->nominal_order) {
      no_order.push_back(fmt::format("{} ({})", v.full, order_text(c)));
    } else if (const double o = *c->observed_order; std::abs(o - *c->nominal_order) <= 0.3) {
      as_nominal.push_back(fmt::format("{} {:.2f}", v.full, o));
    } else if (o > *c->nominal_order && v.info && v.info->unconverged_solver.value_or(false)) {
      solver.push_back(fmt::format("{} {:.2f} (nominal {})", v.full, o, *c->nominal_order));
    } else {
      below.push_back(fmt::format("{} {:.2f} (nominal {})", v.full, o, *c->nominal_order));
    }
  }
  if (!as_nominal.empty()) {
    items.push_back(fmt::format("Converge at their nominal order (within 0.3): {}.",
                                fmt::join(as_nominal, ", ")));
  }
  if (!below.empty()) {
    items.push_back(
        fmt::format("Converge at another order than nominal: {}.", fmt::join(below, ", ")));
  }
  if (!solver.empty()) {
    items.push_back(fmt::format(
        "Converge faster than nominal because an iterative joint solver stops short at coarse "
        "steps (its error is above the scheme's own and falls toward it; see Convergence): {}.",
        fmt::join(solver, ", ")));
  }
  if (!no_order.empty()) {
    items.push_back(fmt::format("No observed order: {}.", fmt::join(no_order, ", ")));
  }
}

// The steps a row's job took, NaN where it has no metrics.
double steps(const SummaryRow& row) {
  return row.measured ? static_cast<double>(row.measured->steps) : kNaN;
}

// The variants whose energy drifts, and the steadiest.
void energy_findings(std::vector<std::string>& items, const Report& r) {
  std::vector<std::string> drifting;
  const VariantData* steadiest = nullptr;
  for (const VariantData& v : r.variants) {
    if (v.row == nullptr || v.status != "ok") continue;
    const double f = measured(*v.row, &Measured::energy_drift_final);
    const double m = measured(*v.row, &Measured::energy_drift_max_abs);
    if (!std::isfinite(m)) continue;
    if (steadiest == nullptr || m < measured(*steadiest->row, &Measured::energy_drift_max_abs)) {
      steadiest = &v;
    }
    if (const Energy e = energy_behaviour(f, m); e == Energy::kLosing || e == Energy::kGaining) {
      drifting.push_back(fmt::format("{} ({} after {} s: {} energy)", v.full, sci(f),
                                     sig(steps(*v.row) * v.row->dt, 4), f < 0 ? "loses" : "gains"));
    }
  }
  if (!drifting.empty()) {
    items.push_back(fmt::format("Energy drifts by more than 1e-3 of E(0), steadily: {}.",
                                fmt::join(drifting, ", ")));
  }
  if (steadiest != nullptr) {
    items.push_back(fmt::format("Best energy behaviour: {}, largest |E - E(0)| / E(0) = {}.",
                                steadiest->full,
                                sci(measured(*steadiest->row, &Measured::energy_drift_max_abs))));
  }
}

// The jobs of every scenario that did not finish normally.
void failure_findings(std::vector<std::string>& items, const Report& r) {
  std::vector<std::string> bad;
  for (const SummaryRow& row : r.results.summary) {
    const std::string& s = row.status;
    if (s == "diverged" || s == "crashed" || s == "timed_out" || s == "failed") {
      bad.push_back(fmt::format("{}:{} on {} at dt {} ({})", row.engine, row.variant, row.scenario,
                                dt_str(row.dt), status_text(row)));
    }
  }
  if (!bad.empty()) {
    items.push_back(fmt::format("{} jobs did not finish normally (all scenarios): {}.", bad.size(),
                                fmt::join(bad, "; ")));
  }
}

// The cheapest step, and those that tie with it, beside core's own, when a
// benchmark was given.
void cost_findings(std::vector<std::string>& items, const Report& r) {
  if (!r.bench) return;
  const BenchmarkTiming* fastest = nullptr;
  const VariantData* fastest_variant = nullptr;
  for (const VariantData& v : r.variants) {
    const BenchmarkTiming* t = step_timing(r, v);
    if (t != nullptr && (fastest == nullptr || t->ns_per_step < fastest->ns_per_step)) {
      fastest = t;
      fastest_variant = &v;
    }
  }
  if (fastest == nullptr) return;
  std::vector<std::string> ties;
  bool unknown = false;
  for (const VariantData& v : r.variants) {
    const BenchmarkTiming* t = step_timing(r, v);
    if (t == nullptr || &v == fastest_variant) continue;
    const Tie tie = timings_tie(*t, *fastest);
    if (tie == Tie::kTie) ties.push_back(fmt::format("{} ({})", v.full, timing_text(*t)));
    unknown = unknown || tie == Tie::kCannotTell;
  }
  std::string s =
      fmt::format("Cheapest step: {}, {}", fastest_variant->full, timing_text(*fastest));
  if (!ties.empty()) {
    s += fmt::format("; tied with it within their spread: {}", fmt::join(ties, ", "));
  }
  if (unknown) s += " (some timings have one repetition: whether they tie cannot be told)";
  const BenchmarkTiming* floor = r.bench->find("floor", "semi-implicit-euler", r.scenario);
  if (floor != nullptr && std::isfinite(floor->ns_per_step)) {
    switch (timings_tie(*fastest, *floor)) {
      case Tie::kDiffer:
        s += fmt::format("; {:.3g} times core's own semi-implicit Euler step ({})",
                         fastest->ns_per_step / floor->ns_per_step, timing_text(*floor));
        break;
      case Tie::kTie:
        s += fmt::format("; as cheap as core's own semi-implicit Euler step within the spread ({})",
                         timing_text(*floor));
        break;
      case Tie::kCannotTell:
        s += fmt::format("; core's own semi-implicit Euler step: {}", timing_text(*floor));
        break;
    }
  }
  items.push_back(s + ".");
  if (const std::string busy = busy_machine(r); !busy.empty()) items.push_back(busy);
}

// The engines in the order the ranking places them.
void ranking_finding(std::vector<std::string>& items, const Report& r, const Ranking& k) {
  if (!k.order.empty()) {
    std::vector<std::string> places;
    for (std::size_t e : k.order) {
      places.push_back(fmt::format("{} (mean place {:.2f})", r.engines[e].name, k.mean_place[e]));
    }
    items.push_back(
        fmt::format("Ranking on this problem (see Ranking): {}.", fmt::join(places, ", ")));
  }
}

}  // namespace

void findings_section(Document& doc, const Report& r, const Ranking& k) {
  doc.heading(2, "Findings", "findings");
  doc.paragraph(
      fmt::format("Computed from this run's numbers, on {} at dt = {} s unless said otherwise.",
                  scenario_label(r.scenario), dt_str(r.dt)));
  std::vector<std::string> items;
  accuracy_findings(items, r);
  order_findings(items, r);
  energy_findings(items, r);
  failure_findings(items, r);
  cost_findings(items, r);
  ranking_finding(items, r, k);
  doc.list(std::move(items));
}

void ranking_section(Document& doc, const Report& r, const Ranking& k) {
  doc.heading(2, "Ranking", "ranking");
  if (k.order.empty()) {
    doc.paragraph("No ranking: it needs jobs that ran to the end with a step timing each.");
    return;
  }
  doc.paragraph(fmt::format(
      "On {}: for each accuracy of the cost-to-accuracy table (1e-3, 1e-6 and 1e-9 rad, "
      "those some variant reaches), the engine whose cheapest variant reaches it at the least "
      "CPU time per simulated second, as Cost to accuracy interpolates it on the variant's own "
      "work-precision points within its asymptotic range (a measured step alone would favour "
      "whichever ladder happens to land just below the target); for each cost budget, the "
      "engine whose variant within it is the most accurate, from the measured points (each "
      "variant at each dt of the sweep). Each criterion places the engines 1, 2, ...; one that "
      "cannot meet a criterion places after every one that can. Engines are ranked by their "
      "mean place. Nothing is extrapolated past a ladder: an engine may do better at a dt the "
      "sweep did not try.",
      r.scenario));
  Table t{{"place", "engine", "mean place"}, {}};
  for (double target : k.targets) {
    t.header.push_back(
        fmt::format("least cost to RMS theta {} rad ({} of peak)", sci(target),
                    std::isfinite(r.theta_peak) ? sig(target / r.theta_peak, 2) : "-"));
  }
  for (double budget : k.budgets) {
    t.header.push_back(fmt::format("most accurate within {} s per simulated s", sig(budget, 2)));
  }
  auto winner = [&](const std::vector<std::vector<Best>>& table, std::size_t c) {
    double best = INFINITY;
    for (const auto& e : table) best = std::min(best, e[c].value);
    return best;
  };
  std::vector<std::string> reasons;
  for (std::size_t place = 0; place < k.order.size(); ++place) {
    const std::size_t e = k.order[place];
    std::vector<Cell> row = {number(std::to_string(place + 1)), r.engines[e].name,
                             number(fmt::format("{:.2f}", k.mean_place[e]))};
    // Each criterion in a few words: first, or how far behind the first.
    std::vector<std::string> why;
    for (std::size_t c = 0; c < k.targets.size(); ++c) {
      const Best& b = k.fastest[e][c];
      if (!std::isfinite(b.value)) {
        row.push_back(Cell("does not reach it", Cell::Tone::kNote));
        why.push_back(fmt::format("does not reach {} rad", sci(k.targets[c])));
        continue;
      }
      const double best = winner(k.fastest, c);
      row.push_back(Cell(fmt::format("{} s/s ({}, dt {})", sci(b.value), b.variant, dt_str(b.dt)),
                         b.value == best ? Cell::Tone::kGood : Cell::Tone::kNumber));
      why.push_back(b.value == best
                        ? fmt::format("cheapest to {} rad ({} at dt {} s)", sci(k.targets[c]),
                                      b.variant, dt_str(b.dt))
                        : fmt::format("{:.3g} times the cheapest's cost to reach {} rad",
                                      b.value / best, sci(k.targets[c])));
    }
    for (std::size_t c = 0; c < k.budgets.size(); ++c) {
      const Best& b = k.most_accurate[e][c];
      if (!std::isfinite(b.value)) {
        row.push_back(Cell("nothing this cheap", Cell::Tone::kNote));
        why.push_back(fmt::format("nothing within {} s/s", sig(k.budgets[c], 2)));
        continue;
      }
      const double best = winner(k.most_accurate, c);
      row.push_back(Cell(fmt::format("{} rad ({}, dt {})", sci(b.value), b.variant, dt_str(b.dt)),
                         b.value == best ? Cell::Tone::kGood : Cell::Tone::kNumber));
      why.push_back(b.value == best ? fmt::format("most accurate within {} s/s ({} at dt {} s)",
                                                  sig(k.budgets[c], 2), b.variant, dt_str(b.dt))
                                    : fmt::format("{:.3g} times the best error within {} s/s",
                                                  b.value / best, sig(k.budgets[c], 2)));
    }
    t.rows.push_back(std::move(row));
    reasons.push_back(
        fmt::format("Place {}, {}: {}.", place + 1, r.engines[e].name, fmt::join(why, "; ")));
  }
  // One column per engine, best first: the criteria are rows.
  Table by_engine{{"criterion"}, {}};
  for (std::size_t place = 0; place < k.order.size(); ++place) {
    by_engine.header.push_back(fmt::format("{}. {}", place + 1, r.engines[k.order[place]].name));
  }
  for (std::size_t c = 2; c < t.header.size(); ++c) {
    std::vector<Cell> row = {Cell(t.header[c])};
    for (const auto& engine_row : t.rows) row.push_back(engine_row[c]);
    by_engine.rows.push_back(std::move(row));
  }
  doc.table(fmt::format("Engines ranked on {} (green: first at that criterion)", r.scenario),
            std::move(by_engine));
  doc.list(std::move(reasons));
}

}  // namespace modalbench::report
