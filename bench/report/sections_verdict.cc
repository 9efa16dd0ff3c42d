// The report's first section: the verdict, engine against need.
#include <cctype>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/report/sections.h"
#include "bench/report/verdict.h"

namespace modalbench::report {

namespace {

// The pick, and how many tie with it (the sentences below the table, and
// report.json, name them).
std::string with_ties(const std::string& best, const std::vector<std::string>& ties) {
  if (best.empty()) return "-";
  if (ties.empty()) return best;
  if (ties.size() == 1) return fmt::format("{} (tie: {})", best, ties.front());
  return fmt::format("{} (+{} tied)", best, ties.size());
}

std::string dt_max_text(const VerdictEngine& e) {
  if (!e.dt_max) return "-";
  return fmt::format(
      "{}{} s{}", e.dt_max_is_bound ? ">= " : "", sig(*e.dt_max, 3),
      e.omega_dt_max ? fmt::format(" (omega_2 dt {})", sig(*e.omega_dt_max, 3)) : "");
}

std::string ns_text(const VerdictEngine& e) {
  if (!std::isfinite(e.ns_per_step)) return "-";
  const std::string ns =
      e.ns_per_step >= 100.0 ? fmt::format("{:.0f}", e.ns_per_step) : sig(e.ns_per_step, 3);
  return e.spread ? fmt::format("{} ± {:.0f} %", ns, *e.spread * 50.0)
                  : fmt::format("{} (spread unknown)", ns);
}

// Both modes' numerical damping, or "below resolution" once for both.
std::string damping_text(const VerdictEngine& e, double resolution) {
  const std::string m1 = damping_cell(e.damping_difference[0], resolution).text;
  const std::string m2 = damping_cell(e.damping_difference[1], resolution).text;
  return m1 == m2 ? m1 : fmt::format("{} / {}", m1, m2);
}

}  // namespace

void verdict_section(Document& doc, const Verdict& v) {
  doc.heading(2, "Verdict", "verdict");
  doc.paragraph(fmt::format(
      "Which variant of each engine to choose, from this run on {} at dt = {} s; the figures "
      "are of each engine's most accurate variant. Errors within {:.0f} % tie, so do timings "
      "within their spread, and an upper bound is not ranked.",
      scenario_label(v.scenario), dt_str(v.dt), kAccuracyMargin * 100.0));
  Table t{{"engine", "most accurate variant", "RMS theta error (rad)",
           fmt::format("cheapest to {} rad", sig(v.target, 2)), "energy", "largest stable dt",
           "ns per step", "precision", "numerical damping (mode 1 / 2)"},
          {}};
  for (const VerdictEngine& e : v.engines) {
    t.rows.push_back({Cell(e.engine), Cell(with_ties(e.accurate, e.accurate_ties)),
                      number(sci(e.error)),
                      Cell(e.cheapest.empty()
                               ? std::string("does not reach it")
                               : fmt::format("{}, {}{} s/s", with_ties(e.cheapest, e.cheapest_ties),
                                             e.cheapest_cost.upper_bound ? "at most " : "",
                                             sci(e.cheapest_cost.cost))),
                      Cell(energy_word(e.energy)), number(dt_max_text(e)), number(ns_text(e)),
                      Cell(e.precision.empty() ? std::string("unknown") : e.precision),
                      Cell(damping_text(e, v.damping_resolution))});
  }
  doc.table("The verdict: each engine against each need", std::move(t));
  std::vector<std::string> items;
  for (const VerdictNeed& n : v.needs) {
    std::string need = n.need;
    if (!need.empty())
      need[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(need[0])));
    items.push_back(fmt::format("{}: {}", need, n.sentence));
  }
  doc.list(std::move(items));
}

}  // namespace modalbench::report
