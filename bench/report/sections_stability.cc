// The report's stability section: the stability boundary of every variant
// (`modalbench sweep --stability` writes RESULTS/stability/<scenario>/
// stability.json; docs/model.md section 9) on every scenario searched, as
// dt_max in seconds and as omega_2 dt_max beside the theory of its scheme, a
// table and a figure, and findings computed from them. Failed and unstable
// cells are shown as such, and a boundary known only as the search's cap as
// a bound.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "bench/records/stability.h"
#include "bench/report/plot.h"
#include "bench/report/sections.h"
#include "core/error.h"

namespace modalbench::report {

namespace {

namespace fs = std::filesystem;

using Records = std::vector<std::pair<std::string, StabilityRecord>>;

double value_or_nan(const std::optional<double>& v) { return v.value_or(kNaN); }

// The scenario folders under `dir`: the sweep's scenarios first, in the
// sweep's order, then any other folder there, by name.
std::vector<std::string> scenario_folders(const fs::path& dir,
                                          const std::vector<std::string>& sweep) {
  std::vector<std::string> others;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && std::find(sweep.begin(), sweep.end(), name) == sweep.end()) {
      others.push_back(name);
    }
  }
  std::sort(others.begin(), others.end());
  std::vector<std::string> out = sweep;
  out.insert(out.end(), others.begin(), others.end());
  return out;
}

// stability.json of each scenario there is, in scenario_folders' order, and
// why each file there that could not be read could not (the reader's
// message names it).
Records read_stability(const fs::path& dir, const std::vector<std::string>& sweep,
                       std::vector<std::string>& unreadable) {
  Records out;
  for (const std::string& s : scenario_folders(dir, sweep)) {
    const fs::path file = dir / s / "stability.json";
    if (!fs::exists(file)) continue;
    try {
      out.emplace_back(s, read_stability_record(file.string()));
    } catch (const InputError& e) {
      unreadable.push_back(e.what());
    }
  }
  return out;
}

// The boundaries as the table, the figure's data and the findings use them.
struct Boundaries {
  Table table{{"variant"}, {}};
  std::ostringstream csv;
  std::vector<std::string> order;  // the variants, in the order first met
  std::vector<std::string> off_theory, unstable;
  int with_theory = 0, near_theory = 0;  // found boundaries with a theory; within 2 % of it
  std::map<std::string, std::pair<double, std::string>> largest;  // scenario -> (w, variant)
  double y_min = kNaN, y_max = kNaN;                              // of every value drawn
};

void widen(Boundaries& b, double y) {
  if (!(y > 0.0) || !std::isfinite(y)) return;
  if (!(y >= b.y_min)) b.y_min = y;
  if (!(y <= b.y_max)) b.y_max = y;
}

// A step in seconds to 3 significant digits, as far as the search's 1 % goes.
std::string seconds(double dt) { return fmt::format("{:.2e}", dt); }

// dt_max in seconds, then omega_2 dt_max and the theory's.
std::string boundary_text(double dt, double w, double th) {
  const std::string theory = std::isfinite(th) ? fmt::format("; theory {}", sig(th, 3)) : "";
  return fmt::format("{} s ({}{})", seconds(dt), sig(w, 3), theory);
}

// One variant's entry on one scenario: its table cell, its data line, and
// what the findings count of it. The data line has the found boundary and
// the cap in columns of their own, so that the figure draws them apart.
Cell boundary_cell(Boundaries& b, const std::string& name, std::size_t i, const std::string& s,
                   const StabilityVariant& v) {
  const std::string& status = v.search.status;
  const double dt = value_or_nan(v.search.dt_max);
  const double w = value_or_nan(v.omega_dt_max);
  const double th = value_or_nan(v.theory);
  const bool found = status == "found", cap = status == "stable_at_cap";
  b.csv << name << ',' << i << ',' << s << ',' << csv_number(found ? w : kNaN) << ','
        << csv_number(cap ? w : kNaN) << ',' << csv_number(th) << ',' << status << '\n';
  widen(b, th);
  if (found || cap) widen(b, w);
  if (found) {
    const double ratio = value_or_nan(v.ratio);
    if (std::isfinite(ratio)) {
      ++b.with_theory;
      if (std::abs(ratio - 1.0) <= 0.02) ++b.near_theory;
    }
    if (std::isfinite(w) && (!b.largest.count(s) || w > b.largest[s].first)) {
      b.largest[s] = {w, name};
    }
    if (std::isfinite(ratio) && std::abs(ratio - 1.0) > 0.02) {
      b.off_theory.push_back(fmt::format("{} on {}: {} against the theory's {} ({:+.1f} %)", name,
                                         s, sig(w, 4), sig(th, 4), 100 * (ratio - 1)));
    }
    return number(boundary_text(dt, w, th));
  }
  if (cap) {
    return Cell(">= " + boundary_text(dt, w, th) + ", stable to the cap", Cell::Tone::kNote);
  }
  const std::string theory = std::isfinite(th) ? fmt::format(" (theory {})", sig(th, 3)) : "";
  if (status == "unstable_everywhere") {
    b.unstable.push_back(fmt::format("{} on {}", name, s));
    return Cell("unstable at every dt tried" + theory, Cell::Tone::kBad);
  }
  if (status == "undecided") {
    // A run too short to resolve growth of the limit's size: no verdict.
    return Cell("undecided: the run is too short to resolve the growth" + theory,
                Cell::Tone::kNote);
  }
  return Cell(status, Cell::Tone::kBad);
}

// A row per variant, a column per scenario.
void fill_boundaries(Boundaries& b, const Records& records) {
  for (const auto& [s, j] : records) {
    b.table.header.push_back(
        fmt::format("{}: dt_max (omega_2 dt_max), omega_2 = {} rad/s", s, sig(j.omega_2, 4)));
  }
  b.csv << "variant,index,scenario,omega_dt_max,omega_dt_cap,theory,status\n";
  // variant -> scenario -> entry
  std::map<std::string, std::map<std::string, const StabilityVariant*>> cells;
  for (const auto& [s, j] : records) {
    for (const StabilityVariant& v : j.variants) {
      const std::string& name = v.variant;
      if (!cells.count(name)) b.order.push_back(name);
      cells[name][s] = &v;
    }
  }
  for (std::size_t i = 0; i < b.order.size(); ++i) {
    const std::string& name = b.order[i];
    std::vector<Cell> row = {name};
    for (const auto& [s, j] : records) {
      const auto it = cells[name].find(s);
      row.push_back(it == cells[name].end() ? Cell("-")
                                            : boundary_cell(b, name, i, s, *it->second));
    }
    b.table.rows.push_back(std::move(row));
  }
}

// One colour per scenario, distinct from each other.
const char* const kScenarioColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                        "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};

FigureRef stability_figure(Plotter& plot, const Records& records, const Boundaries& b) {
  const std::string data = plot.data("stability.csv", b.csv.str());
  std::vector<std::string> curves;
  const double n = static_cast<double>(records.size());
  const double slot = 0.8 / std::max(1.0, n);  // each scenario's share of a variant's width
  for (std::size_t k = 0; k < records.size(); ++k) {
    const std::string& s = records[k].first;
    const std::string x =
        fmt::format("($2 + {})", csv_number(slot * (static_cast<double>(k) - (n - 1) / 2)));
    const std::string colour = fmt::format("lc rgb '{}'", kScenarioColours[k % 10]);
    const std::string only = fmt::format("(stringcolumn(3) eq {} ? ", gp_quote(s));
    curves.push_back(fmt::format("'{}' using {}:{}$4 : NaN) with points pt 7 ps 1.2 {} title {}",
                                 data, x, only, colour, gp_quote(s)));
    // Stable to the cap: an arrow up from an open triangle at the cap, a bound and not a value.
    curves.push_back(fmt::format(
        "'{}' using {}:{}$5 : NaN):(0):{}$5 : NaN) with vectors head filled size screen 0.008,25 "
        "{} notitle",
        data, x, only, only, colour));
    curves.push_back(fmt::format("'{}' using {}:{}$5 : NaN) with points pt 8 ps 1.2 {} notitle",
                                 data, x, only, colour));
    curves.push_back(fmt::format(
        "'{}' using {}:{}$6 : NaN):({}) with xerrorbars pt 7 ps 0 lw 1.5 lc rgb 'black' {}", data,
        x, only, csv_number(slot / 2), k == 0 ? "title 'theory'" : "notitle"));
  }
  curves.push_back("NaN with points pt 8 lc rgb 'black' title 'stable to the cap (a bound)'");
  std::vector<std::string> tics;
  for (std::size_t i = 0; i < b.order.size(); ++i)
    tics.push_back(fmt::format("{} {}", gp_quote(b.order[i]), i));
  // A decade of margin below and an arrow's length above, so that every mark is inside.
  const std::string yrange =
      std::isfinite(b.y_min)
          ? fmt::format("set yrange [{}:{}]\n", csv_number(b.y_min / 2), csv_number(b.y_max * 4))
          : "";
  const std::string body = fmt::format(
      "set xtics rotate by -45 noenhanced ({})\nset xrange [-0.5:{}]\n"
      "set logscale y\nset format y '10^{{%L}}'\n{}"
      "set ylabel 'omega_2 dt_max' noenhanced\nset grid ytics mytics\n"
      "set key outside top center horizontal noenhanced\nplot {}\n",
      fmt::join(tics, ", "), static_cast<double>(b.order.size()) - 0.5, yrange,
      fmt::join(curves, ", \\\n     "));
  return plot.figure("stability", 1400, 650, "The stability boundary of every variant",
                     "omega_2 dt_max of each variant per scenario (filled, log axis), its "
                     "scheme's theory (black bar), and an open triangle with an arrow up where "
                     "the variant was still stable at the search's cap: the boundary lies "
                     "above it. A variant unstable at every dt or whose search failed has no "
                     "mark (the table says which).",
                     body, {data});
}
// The jobs the sweep ran "ok" at a dt above the variant's boundary on that
// scenario: they ran to the end although their response grew by more than
// the search's limit over the run.
struct OkAbove {
  int count = 0;
  std::vector<std::string> examples;
};

OkAbove ok_above_boundary(const Report& r, const Records& records) {
  OkAbove out;
  for (const auto& [s, j] : records) {
    for (const StabilityVariant& v : j.variants) {
      if (v.search.status != "found" || !v.search.dt_max) continue;
      double largest = kNaN;
      for (const SummaryRow& row : r.results.summary) {
        if (row.scenario == s && row.status == "ok" &&
            row.engine + ":" + row.variant == v.variant && row.dt > *v.search.dt_max * 1.01 &&
            !(row.dt <= largest)) {
          largest = row.dt;
        }
      }
      if (!std::isfinite(largest)) continue;
      ++out.count;
      if (out.examples.size() < 3) {
        out.examples.push_back(fmt::format("{} on {} (dt_max {} s, ok at dt = {} s)", v.variant, s,
                                           seconds(*v.search.dt_max), dt_str(largest)));
      }
    }
  }
  return out;
}

std::vector<std::string> stability_findings(const Boundaries& b, const OkAbove& ok,
                                            const std::vector<std::string>& unreadable) {
  std::vector<std::string> items;
  if (ok.count > 0) {
    items.push_back(fmt::format(
        "{} boundaries lie below a dt at which the sweep ran the same variant on the same "
        "scenario to the end (\"ok\"), for example {}: there its response grew, by more than the "
        "search allows and too slowly to diverge within the run.",
        ok.count, fmt::join(ok.examples, "; ")));
  }
  if (b.with_theory > 0) {
    items.push_back(fmt::format(
        "{} of the {} boundaries found where the variant's scheme has a theory are within 2 % "
        "of it.",
        b.near_theory, b.with_theory));
  }
  for (const auto& [s, best] : b.largest) {
    items.push_back(fmt::format(
        "The largest step found on {}: {}, omega_2 dt_max = {} (variants still stable at the "
        "search's cap aside).",
        s, best.second, sig(best.first, 4)));
  }
  if (!b.off_theory.empty()) {
    items.push_back(fmt::format("More than 2 % from the theory of their declared scheme: {}.",
                                fmt::join(b.off_theory, "; ")));
  }
  if (!b.unstable.empty()) {
    items.push_back(fmt::format("Unstable at every step tried: {}.", fmt::join(b.unstable, ", ")));
  }
  for (const std::string& u : unreadable) items.push_back(fmt::format("Could not read {}.", u));
  return items;
}

// The sweep's scenarios with no stability search, in words; "" when none.
std::string not_searched(const Report& r, const Records& records) {
  std::vector<std::string> out;
  for (const std::string& s : r.scenarios) {
    const bool have = std::any_of(records.begin(), records.end(),
                                  [&](const auto& rec) { return rec.first == s; });
    if (!have) out.push_back(s);
  }
  if (out.empty()) return "";
  return fmt::format(
      " Not searched: {} (no RESULTS/stability/<scenario>/stability.json; modalbench stability "
      "--engine '*:*' --scenario S --out RESULTS/stability/S adds one).",
      fmt::join(out, ", "));
}

}  // namespace

void stability_section(Document& doc, const Report& r, Plotter& plot) {
  doc.heading(2, "Stability boundary", "stability");
  std::vector<std::string> unreadable;
  const Records records =
      read_stability(fs::path(r.results.dir) / "stability", r.scenarios, unreadable);
  if (records.empty()) {
    doc.paragraph(
        "The sweep ran without its stability search (modalbench sweep --stability), so the "
        "largest stable step of each variant is not measured here; modalbench stability "
        "--engine '*:*' --scenario stiff --out RESULTS/stability/stiff adds it for one "
        "scenario.");
    for (const std::string& u : unreadable) doc.paragraph(fmt::format("Could not read {}.", u));
    return;
  }
  const double limit = records.front().second.growth_limit - 1.0;
  doc.paragraph(fmt::format(
      "The largest step at which each variant stays stable over the scenario's duration, found "
      "by bisection in log dt to 1 % (docs/model.md, section 9: a trial is unstable when it "
      "diverges, crashes, or its fitted one-step map grows the run by more than {}, from the "
      "scenario's state scaled into the linear regime), in seconds and as omega_2 dt_max, "
      "omega_2 the highest natural frequency; beside it the boundary the theory gives for the "
      "variant's scheme (none where no theory is known).{}",
      sig(limit, 2), not_searched(r, records)));
  doc.paragraph(fmt::format(
      "What this means against the sweep's statuses: a sweep job is \"ok\" when it ran to the "
      "end without diverging, while the boundary here is the step above which the response "
      "grows, by more than a factor 1 + {} over the run. Growth that slight takes far longer "
      "than a run to reach divergence, so a variant can run \"ok\" in the sweep at a dt above "
      "its boundary: read the boundary as the largest step with no growth at all, and the "
      "sweep's \"ok\" as no blow-up within the run.",
      sig(limit, 2)));
  Boundaries b;
  fill_boundaries(b, records);
  doc.table("dt_max per variant, in seconds and (in brackets) as omega_2 dt_max beside the theory",
            std::move(b.table));
  doc.figure(stability_figure(plot, records, b));
  const std::vector<std::string> items =
      stability_findings(b, ok_above_boundary(r, records), unreadable);
  if (!items.empty()) doc.list(items);
}

}  // namespace modalbench::report
