// The report's damping section: on the `damped` scenario, each variant's
// numerical damping per mode (its measured damping ratio minus the nonlinear
// reference's by the same estimator, docs/model.md section 7) at every dt,
// against the estimator's resolution, a figure of it, and findings computed
// from it; and the `resonance` scenario's error against the reference as the
// response grows. The damping helpers the frequencies table shares are here.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "bench/report/plot.h"
#include "bench/report/sections.h"

namespace modalbench::report {

namespace {

constexpr const char* kDamped = "damped";
constexpr const char* kResonance = "resonance";

// The summary rows of `scenario` for a variant, by dt.
std::map<double, const SummaryRow*> rows_of(const Report& r, const VariantData& v,
                                            const std::string& scenario) {
  std::map<double, const SummaryRow*> out;
  for (const SummaryRow& row : r.results.summary) {
    if (row.engine == v.engine && row.variant == v.variant && row.scenario == scenario) {
      out[row.dt] = &row;
    }
  }
  return out;
}

// The ok jobs of `scenario`, at every dt.
std::vector<const SummaryRow*> ok_rows(const Report& r, const std::string& scenario) {
  std::vector<const SummaryRow*> out;
  for (const SummaryRow& row : r.results.summary) {
    if (row.scenario == scenario && row.status == "ok") out.push_back(&row);
  }
  return out;
}

// The time steps the sweep ran `scenario` at (a sweep file can give a
// scenario steps of its own), ascending.
std::vector<double> dts_of(const Report& r, const std::string& scenario) {
  std::vector<double> out;
  for (double dt : r.dts) {
    for (const SummaryRow& row : r.results.summary) {
      if (row.scenario == scenario && row.dt == dt) {
        out.push_back(dt);
        break;
      }
    }
  }
  return out;
}

bool has_scenario(const Report& r, const std::string& scenario) {
  return std::find(r.scenarios.begin(), r.scenarios.end(), scenario) != r.scenarios.end();
}

// The exact and the reference's damping ratios of each mode, from any ok
// job on damped.
struct Ratios {
  double exact[2] = {kNaN, kNaN}, reference[2] = {kNaN, kNaN};
};

Ratios damping_ratios(const Report& r) {
  Ratios out;
  for (const SummaryRow& row : r.results.summary) {
    if (row.scenario != kDamped || row.status != "ok") continue;
    for (std::size_t i = 0; i < 2; ++i) {
      if (!std::isfinite(out.exact[i])) out.exact[i] = measured(row, &Measured::exact_zeta, i);
      if (!std::isfinite(out.reference[i])) {
        out.reference[i] = measured(row, &Measured::reference_zeta, i);
      }
    }
  }
  return out;
}

// Each variant's numerical damping on damped at every dt: the table, the
// figure's data, and what the findings name.
struct NumericalDamping {
  Table table{{"variant"}, {}};
  std::ostringstream csv;
  struct Worst {
    double value = 0.0;
    std::string variant;
  };
  double resolution = kNaN;
  std::map<double, Worst> most;  // by dt: the largest |numerical damping| of mode 1, resolved
  std::vector<std::string> negative;
  int shown = 0, below = 0;  // values shown, and of those below the resolution
};

bool resolved(double d, double resolution) {
  return std::isfinite(d) && !(std::isfinite(resolution) && std::abs(d) <= resolution);
}

void fill_numerical_damping(NumericalDamping& n, const Report& r) {
  n.resolution = damping_resolution(ok_rows(r, kDamped));
  const std::vector<double> damped_dts = dts_of(r, kDamped);
  for (double dt : damped_dts) {
    n.table.header.push_back(fmt::format("dt {} s: mode 1, mode 2", dt_str(dt)));
  }
  n.csv << "variant,dt,numerical_damping_1,numerical_damping_2\n";
  for (const VariantData& v : r.variants) {
    const auto rows = rows_of(r, v, kDamped);
    std::vector<Cell> row = {v.full};
    for (double dt : damped_dts) {
      const auto it = rows.find(dt);
      if (it == rows.end()) {
        row.push_back("-");
        continue;
      }
      if (it->second->status != "ok") {
        row.push_back(Cell(status_text(*it->second), Cell::Tone::kBad));
        continue;
      }
      const double d1 = numerical_damping(*it->second, 0);
      const double d2 = numerical_damping(*it->second, 1);
      const Cell c1 = damping_cell(d1, n.resolution), c2 = damping_cell(d2, n.resolution);
      row.push_back(number(fmt::format("{}, {}", c1.text, c2.text)));
      n.csv << v.full << ',' << csv_number(dt) << ',' << csv_number(d1) << ',' << csv_number(d2)
            << '\n';
      for (double d : {d1, d2}) {
        n.shown += std::isfinite(d) ? 1 : 0;
        n.below += std::isfinite(d) && !resolved(d, n.resolution) ? 1 : 0;
      }
      if (resolved(d1, n.resolution) && std::abs(d1) > std::abs(n.most[dt].value)) {
        n.most[dt] = {d1, v.full};
      }
      if (dt == r.dt && resolved(d1, n.resolution) && d1 < 0.0) {
        n.negative.push_back(fmt::format("{} ({:+.2e})", v.full, d1));
      }
    }
    n.table.rows.push_back(std::move(row));
  }
}

FigureRef numerical_damping_figure(Plotter& plot, const Report& r, const std::string& csv,
                                   double resolution) {
  const std::string data = plot.data("numerical_damping.csv", csv);
  std::string body = fmt::format(
      "set logscale xy\nset format x '10^{{%L}}'\nset format y '10^{{%L}}'\n"
      "set xlabel 'dt (s)'\nset ylabel '|numerical damping| of mode 1 (damping ratio)'\n"
      "set key outside right noenhanced\nplot ");
  std::vector<std::string> curves;
  if (std::isfinite(resolution) && resolution > 0.0) {
    curves.push_back(fmt::format("{} with lines dt 2 lw 2 lc rgb 'gray40' title {}",
                                 csv_number(resolution), gp_quote("the estimator's resolution")));
  }
  for (const VariantData& v : r.variants) {
    curves.push_back(fmt::format(
        "'{}' using (stringcolumn(1) eq {} ? $2 : NaN):(abs($3)) with linespoints title {}", data,
        gp_quote(v.full), gp_quote(v.full)));
  }
  body += fmt::format("{}\n", fmt::join(curves, ", \\\n     "));
  return plot.figure(
      "numerical-damping", 1100, 600, "Numerical damping against the step, on damped",
      "Each variant's |damping ratio minus the reference's| of mode 1 on damped, at every dt of "
      "the sweep (log axes; the table above has the sign and mode 2). Points under the dashed "
      "line, the estimator's resolution, cannot be told from the estimator's own error.",
      body, {data});
}

std::vector<std::string> damping_findings(const NumericalDamping& n, const Report& r,
                                          double exact_zeta_1) {
  std::vector<std::string> items;
  if (n.shown > 0 && std::isfinite(n.resolution)) {
    items.push_back(
        fmt::format("{} of the {} numerical dampings measured (both modes, every dt) are below the "
                    "estimator's resolution, {}: no finding is drawn from them.",
                    n.below, n.shown, sci(n.resolution)));
  }
  for (const auto& [dt, w] : n.most) {
    if (w.variant.empty()) continue;
    items.push_back(
        fmt::format("At dt = {} s the largest numerical damping of mode 1 in size is "
                    "{}'s: {:+.2e} ({} of the exact damping ratio).",
                    dt_str(dt), w.variant, w.value, sci(w.value / exact_zeta_1)));
  }
  if (!n.negative.empty()) {
    items.push_back(fmt::format(
        "At dt = {} s these variants damp mode 1 less than the reference does, by more than the "
        "resolution (negative numerical damping, energy the scheme adds): {}.",
        dt_str(r.dt), fmt::join(n.negative, ", ")));
  }
  return items;
}

// The resonance scenario's error against the reference at every dt.
void resonance_section(Document& doc, const Report& r) {
  doc.heading(3, "Resonance", "resonance");
  doc.paragraph(
      "On resonance (driven from rest at the first natural frequency; the response grows "
      "towards the resonant steady state): each variant's RMS theta error against the "
      "nonlinear reference, relative to the reference's peak, at every dt. A variant that "
      "adds numerical damping grows too slowly, one that removes it too fast.");
  const std::vector<double> resonance_dts = dts_of(r, kResonance);
  Table g{{"variant"}, {}};
  for (double dt : resonance_dts) g.header.push_back(fmt::format("dt {} s", dt_str(dt)));
  for (const VariantData& v : r.variants) {
    const auto rows = rows_of(r, v, kResonance);
    std::vector<Cell> row = {v.full};
    for (double dt : resonance_dts) {
      const auto it = rows.find(dt);
      if (it == rows.end()) {
        row.push_back("-");
      } else if (it->second->status != "ok") {
        row.push_back(Cell(status_text(*it->second), Cell::Tone::kBad));
      } else {
        row.push_back(
            number(sci(measured(*it->second, &Measured::rms_theta_vs_nonlinear_normalized))));
      }
    }
    g.rows.push_back(std::move(row));
  }
  doc.table("RMS theta error on resonance, relative to the reference's peak", std::move(g));
}

}  // namespace

double damping_resolution(const std::vector<const SummaryRow*>& rows) {
  double out = kNaN;
  for (const SummaryRow* row : rows) {
    for (std::size_t m = 0; m < 2; ++m) {
      const double d = std::abs(measured(*row, &Measured::reference_zeta, m) -
                                measured(*row, &Measured::exact_zeta, m));
      if (std::isfinite(d) && !(d <= out)) out = d;
    }
  }
  return out;
}

double numerical_damping(const SummaryRow& row, std::size_t mode) {
  if (row.status != "ok") return kNaN;
  return measured(row, &Measured::measured_zeta, mode) -
         measured(row, &Measured::reference_zeta, mode);
}

Cell damping_cell(double difference, double resolution) {
  if (!std::isfinite(difference)) return Cell("-");
  if (std::isfinite(resolution) && std::abs(difference) <= resolution) {
    return Cell("below resolution", Cell::Tone::kNote);
  }
  return number(fmt::format("{:+.2e}", difference));
}

void damping_section(Document& doc, const Report& r, Plotter& plot) {
  doc.heading(2, "Damping", "damping");
  if (!has_scenario(r, kDamped)) {
    doc.paragraph(
        "The sweep has no job on the damped scenario, so nothing here measures the engines' "
        "damping: run a sweep that includes it (the default sweep does).");
    return;
  }
  const Ratios z = damping_ratios(r);
  NumericalDamping n;
  fill_numerical_damping(n, r);
  doc.paragraph(fmt::format(
      "On damped (free decay with hinge and cart damping): each mode's damping ratio as the "
      "modal fit measures it, zeta = -sigma / omega from the fitted decay rate sigma, for the "
      "engine and, with the same estimator, for the nonlinear reference. The numerical damping "
      "is their difference, the engine's minus the reference's: positive where the engine "
      "damps more than the reference, negative where it damps less (energy the scheme adds), "
      "the sign the whole report uses. The exact damping ratios of the linearised system are "
      "{} and {}; the estimator gives {} and {} on the nonlinear reference. The larger of "
      "those two errors of the estimator, over every job on damped, is its resolution, {} (a "
      "cautious one: it holds the nonlinearity's share too): a difference no larger is shown "
      "as \"below resolution\", not as a finding.",
      sig(z.exact[0], 6), sig(z.exact[1], 6), sig(z.reference[0], 6), sig(z.reference[1], 6),
      sci(n.resolution)));
  doc.table("Numerical damping on damped: damping ratio minus the reference's, per mode",
            std::move(n.table));
  doc.figure(numerical_damping_figure(plot, r, n.csv.str(), n.resolution));
  const std::vector<std::string> items = damping_findings(n, r, z.exact[0]);
  if (!items.empty()) doc.list(items);

  if (has_scenario(r, kResonance)) resonance_section(doc, r);
}

}  // namespace modalbench::report
