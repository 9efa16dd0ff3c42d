// The report's first section: the verdict, engine against need.
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/report/sections.h"
#include "bench/report/verdict.h"

namespace modalbench::report {

namespace {

std::string with_ties(const std::string& best, const std::vector<std::string>& ties) {
  if (best.empty()) return "-";
  if (ties.empty()) return best;
  return fmt::format("{} (ties: {})", best, fmt::join(ties, ", "));
}

std::string dt_max_text(const VerdictEngine& e) {
  if (!e.dt_max) return "-";
  return fmt::format(
      "{}{} s{}", e.dt_max_is_bound ? ">= " : "", sig(*e.dt_max, 3),
      e.omega_dt_max ? fmt::format(" (omega_2 dt {})", sig(*e.omega_dt_max, 3)) : "");
}

std::string ns_text(const VerdictEngine& e) {
  if (!std::isfinite(e.ns_per_step)) return "-";
  return e.spread ? fmt::format("{} ± {:.0f} %", sig(e.ns_per_step, 3), *e.spread * 50.0)
                  : fmt::format("{} (spread unknown)", sig(e.ns_per_step, 3));
}

std::string damping_text(const VerdictEngine& e, double resolution) {
  std::vector<std::string> modes;
  for (double d : e.damping_difference) {
    if (!std::isfinite(d)) {
      modes.push_back("-");
    } else if (std::isfinite(resolution) && std::abs(d) <= resolution) {
      modes.push_back("below resolution");
    } else {
      modes.push_back(fmt::format("{:+.2e}", d));
    }
  }
  return fmt::format("{}", fmt::join(modes, " / "));
}

}  // namespace

void verdict_section(Document& doc, const Verdict& v) {
  doc.heading(2, "Verdict", "verdict");
  doc.paragraph(fmt::format(
      "Which variant of each engine to choose, computed from this run on {} at dt = {} s. "
      "Errors within {:.0f} % of each other tie, and so do timings within their spread; a cost "
      "known only as an upper bound is not ranked. The figures are of each engine's most "
      "accurate variant.",
      v.scenario, dt_str(v.dt), kAccuracyMargin * 100.0));
  Table t{{"engine", "most accurate variant", "RMS theta error (rad)",
           fmt::format("cheapest to {} rad", sci(v.target)), "energy", "largest stable dt",
           "ns per step (± half the spread)", "precision",
           "damping ratio minus the reference's (mode 1 / 2)"},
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
    items.push_back(fmt::format("For {}: {}", n.need, n.sentence));
  }
  doc.list(std::move(items));
}

}  // namespace modalbench::report
