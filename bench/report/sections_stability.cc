// The report's stability section: the stability boundary of every variant
// (`modalbench sweep --stability` writes RESULTS/stability/<scenario>/
// stability.json; docs/model.md section 9) on paper, stiff and damped, as
// omega_2 dt_max beside the theory of its scheme, a table and a figure, and
// findings computed from them. Failed and unstable cells are shown as such.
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

const char* const kScenarios[] = {"paper", "stiff", "damped"};

double value_or_nan(const std::optional<double>& v) { return v.value_or(kNaN); }

// stability.json of each scenario there is, and why each file there that
// could not be read could not (the reader's message names it).
std::map<std::string, StabilityRecord> read_stability(const fs::path& dir,
                                                      std::vector<std::string>& unreadable) {
  std::map<std::string, StabilityRecord> by_scenario;
  for (const char* s : kScenarios) {
    const fs::path file = dir / s / "stability.json";
    if (!fs::exists(file)) continue;
    try {
      by_scenario[s] = read_stability_record(file.string());
    } catch (const InputError& e) {
      unreadable.push_back(e.what());
    }
  }
  return by_scenario;
}

// The boundaries as the table, the figure's data and the findings use them.
struct Boundaries {
  Table table{{"variant"}, {}};
  std::ostringstream csv;
  std::vector<std::string> order;  // the variants, in the order first met
  std::vector<std::string> off_theory, unstable;
  int with_theory = 0, near_theory = 0;  // found boundaries with a theory; within 2 % of it
  std::map<std::string, std::pair<double, std::string>> largest;  // scenario -> (w, variant)
};

// One variant's entry on one scenario: its table cell, its data line, and
// what the findings count of it.
Cell boundary_cell(Boundaries& b, const std::string& name, std::size_t i, const std::string& s,
                   const StabilityVariant& v) {
  const std::string& status = v.search.status;
  const double w = value_or_nan(v.omega_dt_max);
  const double th = value_or_nan(v.theory);
  const std::string theory = std::isfinite(th) ? fmt::format(" ({})", sig(th, 4)) : "";
  b.csv << name << ',' << i << ',' << s << ',' << csv_number(w) << ',' << csv_number(th) << ','
        << status << '\n';
  if (status == "found") {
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
    return number(sig(w, 4) + theory);
  }
  if (status == "stable_at_cap") {
    return Cell(fmt::format(">= {}{} (stable to the cap)", sig(w, 4), theory), Cell::Tone::kNote);
  }
  if (status == "unstable_everywhere") {
    b.unstable.push_back(fmt::format("{} on {}", name, s));
    return Cell("unstable at every dt tried" + theory, Cell::Tone::kBad);
  }
  return Cell(status, Cell::Tone::kBad);
}

// A row per variant, a column per scenario.
void fill_boundaries(Boundaries& b, const std::map<std::string, StabilityRecord>& by_scenario) {
  for (const auto& [s, j] : by_scenario) {
    b.table.header.push_back(fmt::format("{} (omega_2 = {} rad/s)", s, sig(j.omega_2, 4)));
  }
  b.csv << "variant,index,scenario,omega_dt_max,theory,status\n";
  // variant -> scenario -> entry
  std::map<std::string, std::map<std::string, const StabilityVariant*>> cells;
  for (const auto& [s, j] : by_scenario) {
    for (const StabilityVariant& v : j.variants) {
      const std::string& name = v.variant;
      if (!cells.count(name)) b.order.push_back(name);
      cells[name][s] = &v;
    }
  }
  for (std::size_t i = 0; i < b.order.size(); ++i) {
    const std::string& name = b.order[i];
    std::vector<Cell> row = {name};
    for (const auto& [s, j] : by_scenario) {
      const auto it = cells[name].find(s);
      row.push_back(it == cells[name].end() ? Cell("-")
                                            : boundary_cell(b, name, i, s, *it->second));
    }
    b.table.rows.push_back(std::move(row));
  }
}

FigureRef stability_figure(Plotter& plot, const std::map<std::string, StabilityRecord>& by_scenario,
                           const Boundaries& b) {
  const std::string data = plot.data("stability.csv", b.csv.str());
  std::vector<std::string> curves;
  int k = 0;
  for (const auto& [s, j] : by_scenario) {
    curves.push_back(fmt::format(
        "'{}' using ($2 + {}):(stringcolumn(3) eq {} ? $4 : NaN) with points pt 7 ps 1.2 title {}",
        data, 0.2 * (k - 1), gp_quote(s), gp_quote(s + ": measured")));
    curves.push_back(fmt::format(
        "'{}' using ($2 + {}):(stringcolumn(3) eq {} ? $5 : NaN) with points pt 6 ps 2 title {}",
        data, 0.2 * (k - 1), gp_quote(s), gp_quote(s + ": theory")));
    ++k;
  }
  std::vector<std::string> tics;
  for (std::size_t i = 0; i < b.order.size(); ++i)
    tics.push_back(fmt::format("{} {}", gp_quote(b.order[i]), i));
  const std::string body = fmt::format(
      "set xtics rotate by -45 noenhanced ({})\nset xrange [-0.5:{}]\nset ylabel 'omega_2 "
      "dt_max'\nset yrange [0:*]\nset grid ytics\nset key outside right noenhanced\nplot {}\n",
      fmt::join(tics, ", "), static_cast<double>(b.order.size()) - 0.5,
      fmt::join(curves, ", \\\n     "));
  return plot.figure("stability", 1100, 600, "The stability boundary of every variant",
                     "omega_2 dt_max of each variant (filled) and its scheme's theory "
                     "(open), per scenario; a variant unstable at every dt or whose search "
                     "failed has no point (the table says which).",
                     body, {data});
}

std::vector<std::string> stability_findings(const Boundaries& b,
                                            const std::vector<std::string>& unreadable) {
  std::vector<std::string> items;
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

}  // namespace

void stability_section(Document& doc, const Report& r, Plotter& plot) {
  doc.heading(2, "Stability boundary", "stability");
  std::vector<std::string> unreadable;
  const std::map<std::string, StabilityRecord> by_scenario =
      read_stability(fs::path(r.results.dir) / "stability", unreadable);
  if (by_scenario.empty()) {
    doc.paragraph(
        "The sweep ran without its stability search (modalbench sweep --stability), so the "
        "largest stable step of each variant is not measured here; modalbench stability "
        "--engine '*:*' --scenario stiff --out RESULTS/stability/stiff adds it for one "
        "scenario.");
    return;
  }
  doc.paragraph(
      "The largest step at which each variant stays stable over the scenario's duration, found "
      "by bisection in log dt to 1 % (docs/model.md, section 9: a trial is unstable when it "
      "diverges, crashes, or its fitted one-step map grows the run by more than 1e-4, from the "
      "scenario's state scaled into the linear regime), as omega_2 dt_max, omega_2 the highest "
      "natural frequency; beside it in brackets the boundary the theory gives for the "
      "variant's scheme (none where no theory is known).");
  Boundaries b;
  fill_boundaries(b, by_scenario);
  doc.table("omega_2 dt_max per variant (theory in brackets)", std::move(b.table));
  doc.figure(stability_figure(plot, by_scenario, b));
  const std::vector<std::string> items = stability_findings(b, unreadable);
  if (!items.empty()) doc.list(items);
}

}  // namespace modalbench::report
