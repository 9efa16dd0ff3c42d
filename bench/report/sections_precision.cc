// The report's precision section: the error floor against dt of the
// variants whose engine computes in float (as the results record them)
// beside the double variants of the same order, on `paper`, a
// figure of it, and findings computed from it: at each dt how far the float
// variant is from the double ones, and below which dt float rounding takes
// over (its error stops falling at its order while the double ones' does
// not).
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/report/plot.h"
#include "bench/report/sections.h"

namespace modalbench::report {

namespace {

constexpr const char* kScenario = "paper";

// A float variant's error is taken over by rounding at a dt where it is
// more than this many times the double variants' median of the same order.
constexpr double kTakenOver = 2.0;

// "double", "float", or "" where the results do not say.
std::string precision_of(const VariantData& v) { return v.info ? v.info->precision : ""; }

// RMS theta error against the nonlinear reference on `paper`, by dt (ok jobs).
std::map<double, double> errors_of(const Report& r, const VariantData& v) {
  std::map<double, double> out;
  for (const SummaryRow& row : r.results.summary) {
    if (row.engine == v.engine && row.variant == v.variant && row.scenario == kScenario &&
        row.status == "ok") {
      out[row.dt] = measured(row, &Measured::rms_theta_vs_nonlinear);
    }
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The double variants' median error at each dt of the sweep (NaN where
// none has one).
std::map<double, double> peer_medians(const Report& r,
                                      const std::vector<const VariantData*>& peers) {
  std::map<double, double> peer_median;
  for (double dt : r.dts) {
    std::vector<double> values;
    for (const VariantData* d : peers) {
      const auto e = errors_of(r, *d);
      if (const auto it = e.find(dt); it != e.end() && std::isfinite(it->second)) {
        values.push_back(it->second);
      }
    }
    peer_median[dt] = median(values);
  }
  return peer_median;
}

// The finding of one float variant beside the double variants of its order.
std::string float_finding(const Report& r, const VariantData& f,
                          const std::vector<const VariantData*>& peers, int order) {
  const auto mine = errors_of(r, f);
  std::map<double, double> peer_median = peer_medians(r, peers);
  // Below which dt the float variant's error is taken over by rounding,
  // from the largest dt down; and its ratio to the double median at each.
  double taken_over = kNaN;
  std::vector<std::string> ratios;
  for (auto it = r.dts.rbegin(); it != r.dts.rend(); ++it) {
    const auto e = mine.find(*it);
    if (e == mine.end() || !std::isfinite(peer_median[*it])) continue;
    const double ratio = e->second / peer_median[*it];
    ratios.push_back(fmt::format("{} at dt {} s", sig(ratio, 3), dt_str(*it)));
    if (ratio > kTakenOver && !std::isfinite(taken_over)) taken_over = *it;
  }
  if (peers.empty()) {
    return fmt::format(
        "{} has no double variant of its order ({}) in the sweep to "
        "compare with.",
        f.full, order > 0 ? std::to_string(order) : "unknown");
  }
  if (std::isfinite(taken_over)) {
    return fmt::format(
        "{} (float): float rounding takes over at dt = {} s, where its RMS theta error is "
        "more than {} times the median of the {} double variants of order {}; its error "
        "over theirs: {}.",
        f.full, dt_str(taken_over), kTakenOver, peers.size(), order, fmt::join(ratios, ", "));
  }
  return fmt::format(
      "{} (float): float rounding does not take over within the sweep's steps (down to "
      "dt = {} s): its RMS theta error over the median of the {} double variants of "
      "order {}: {}.",
      f.full, r.dts.empty() ? "-" : dt_str(r.dts.front()), peers.size(), order,
      fmt::join(ratios, ", "));
}

// The errors of the variants shown, by dt, as the table and the figure's
// data (into `csv`).
Table precision_table(const Report& r, const std::vector<const VariantData*>& shown,
                      std::ostringstream& csv) {
  Table t{{"variant", "precision"}, {}};
  for (double dt : r.dts) t.header.push_back(fmt::format("dt {} s", dt_str(dt)));
  for (const VariantData* v : shown) {
    const auto e = errors_of(r, *v);
    std::vector<Cell> row = {v->full, precision_of(*v)};
    for (double dt : r.dts) {
      const auto it = e.find(dt);
      row.push_back(it == e.end() ? Cell("-") : number(sci(it->second)));
      if (it != e.end()) {
        csv << v->full << ',' << precision_of(*v) << ',' << csv_number(dt) << ','
            << csv_number(it->second) << '\n';
      }
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

FigureRef precision_figure(Plotter& plot, const std::vector<const VariantData*>& shown,
                           const std::string& csv) {
  const std::string data = plot.data("precision.csv", csv);
  std::string body =
      "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n"
      "set xlabel 'dt (s)'\nset ylabel 'RMS theta error (rad)'\n"
      "set key outside right noenhanced\nplot ";
  std::vector<std::string> curves;
  for (const VariantData* v : shown) {
    curves.push_back(
        fmt::format("'{}' using (stringcolumn(1) eq {} ? $3 : NaN):4 with linespoints {} title {}",
                    data, gp_quote(v->full), precision_of(*v) == "float" ? "lw 3" : "lw 1",
                    gp_quote(fmt::format("{} ({})", v->full, precision_of(*v)))));
  }
  body += fmt::format("{}\n", fmt::join(curves, ", \\\n     "));
  return plot.figure(
      "precision", 1100, 600, fmt::format("Float against double: the error floor on {}", kScenario),
      "RMS theta error against dt, the float variants (thick) beside the double variants of "
      "their order (log axes).",
      body, {data});
}

}  // namespace

void precision_section(Document& doc, const Report& r, Plotter& plot) {
  doc.heading(2, "Float against double", "precision");
  std::vector<const VariantData*> floats, doubles;
  for (const VariantData& v : r.variants) {
    const std::string p = precision_of(v);
    if (p == "float") floats.push_back(&v);
    if (p == "double") doubles.push_back(&v);
  }
  if (floats.empty()) {
    std::vector<std::string> unknown;
    for (const VariantData& v : r.variants) {
      if (precision_of(v).empty()) unknown.push_back(v.full);
    }
    doc.paragraph(
        unknown.empty()
            ? std::string("Every variant of the sweep declares double precision (engine_info "
                          "precision): there is no float engine to compare.")
            : fmt::format("No variant of the sweep declares float precision, and the results do "
                          "not record the precision of {}: there is no float engine to compare.",
                          fmt::join(unknown, ", ")));
    return;
  }
  doc.paragraph(fmt::format(
      "The variants whose engine computes in float (their engine_info precision) beside the "
      "double variants of the same nominal order, on {}: RMS theta error against the "
      "nonlinear reference at every dt of the sweep. A double variant's error falls at its "
      "order down to the smallest step here; a float one's stops falling where the rounding "
      "of its state, about 6e-8 of each coordinate at every step, outweighs the scheme's own "
      "error, and then grows as the steps multiply. Float rounding is said to take over at a "
      "dt where the float variant's error is more than {} times the median of the double "
      "variants of its order.",
      kScenario, kTakenOver));

  std::vector<std::string> items;
  std::vector<const VariantData*> shown;  // each float variant, then its double peers
  for (const VariantData* f : floats) {
    const int order = f->info && f->info->nominal_order ? *f->info->nominal_order : 0;
    std::vector<const VariantData*> peers;
    for (const VariantData* d : doubles) {
      if (order > 0 && d->info && d->info->nominal_order == order) peers.push_back(d);
    }
    items.push_back(float_finding(r, *f, peers, order));
    shown.push_back(f);
    for (const VariantData* d : peers) {
      if (std::find(shown.begin(), shown.end(), d) == shown.end()) shown.push_back(d);
    }
  }
  std::ostringstream csv;
  csv << "variant,precision,dt,rms_theta\n";
  Table t = precision_table(r, shown, csv);
  doc.table(fmt::format("RMS theta error (rad) on {}, float variants and the double variants "
                        "of their order",
                        kScenario),
            std::move(t));
  doc.figure(precision_figure(plot, shown, csv.str()));
  doc.list(items);
}

}  // namespace modalbench::report
