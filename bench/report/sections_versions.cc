// The report's section "Versions of one engine": for each variant name two
// versions of an engine share, per scenario and dt both ran, how far apart
// their trajectories are and their metrics side by side, in one table, with
// a sentence of verdict per variant (the numbers are versions.cc's).
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "bench/report/versions.h"

namespace modalbench::report {

namespace {

// A largest difference as a cell: "below resolution" when every row's is
// within what the files' rounding can make.
Cell difference_cell(const VersionJob& j, std::size_t c) {
  if (!j.compared) return Cell("-");
  if (j.difference[c] == 0.0) return number("0");
  if (j.below_resolution[c]) return Cell("below resolution", Cell::Tone::kNote);
  return number(sci(j.difference[c]));
}

// Both versions' values as shown: "a / b", or once with "(both)" when they
// are equal, "(both to 4 digits)" when they differ only further down.
Cell both_text(const std::string& a, const std::string& b, bool equal) {
  if (equal) return number(a + " (both)");
  if (a == b) return number(a + " (both to 4 digits)");
  return number(fmt::format("{} / {}", a, b));
}

Cell both_cell(double a, double b) {
  if (!std::isfinite(a) && !std::isfinite(b)) return Cell("-");
  return both_text(sci(a), sci(b), a == b);
}

Cell modes_cell(const std::array<ModePair, 2>& v) {
  return both_text(fmt::format("{}, {}", sci(v[0][0]), sci(v[0][1])),
                   fmt::format("{}, {}", sci(v[1][0]), sci(v[1][1])),
                   v[0][0] == v[1][0] && v[0][1] == v[1][1]);
}

std::string version_text(const std::string& engine, const std::string& version) {
  return fmt::format("{} {}", engine, version.empty() ? "(version unknown)" : version);
}

}  // namespace

void versions_section(Document& doc, const Report& r, const std::vector<VersionPair>& pairs) {
  if (pairs.empty()) return;
  doc.heading(2, "Versions of one engine", "versions");
  std::set<std::string> engines;
  std::vector<std::string> versions;
  for (const VersionPair& p : pairs) {
    for (const auto& [e, v] : {std::pair{p.engine_a, p.version_a}, {p.engine_b, p.version_b}}) {
      if (engines.insert(e).second) versions.push_back(version_text(e, v));
    }
  }
  const std::string resolution =
      r.trajectory_digits > 0
          ? fmt::format(
                "The files hold {} significant digits: a value's rounding is at most half a unit "
                "of its last digit, so a difference within the two values' roundings at every "
                "row is below resolution, nothing the files can show (two states closer than "
                "about {} of their size read the same).",
                r.trajectory_digits, sig(std::pow(10.0, 1 - r.trajectory_digits), 1))
          : "The files hold every value at full precision: a difference shown is the states' own.";
  doc.paragraph(fmt::format(
      "Engines of the sweep that are versions of one engine ({}), as their results record it "
      "(a variant's family), compared variant by variant under the same name, on every scenario "
      "and dt both ran: the largest difference of each state coordinate between the two "
      "versions' trajectories over the run, and both versions' metrics side by side. The "
      "differences are read from the jobs' trajectory.csv files, at their rows only (at most "
      "{} rows a job, one every 'steps a row' steps: a difference between rows does not show). "
      "{}",
      fmt::join(versions, ", "),
      r.results.manifest ? std::to_string(r.results.manifest->inputs.trajectory_rows)
                         : std::string("a thousand or so"),
      resolution));
  std::vector<std::string> verdicts;
  for (const VersionPair& p : pairs) verdicts.push_back(p.verdict);
  doc.list(verdicts);

  Table t{{"variants", "scenario", "dt (s)", "rows (steps a row)", "largest |d theta| (rad)",
           "largest |d x| (m)", "largest |d thetadot| (rad/s)", "largest |d xdot| (m/s)",
           "RMS theta error (rad)", "energy drift (final)", "omega 1, 2 rel. error",
           "numerical damping zeta 1, 2", "note"},
          {}};
  for (const VersionPair& p : pairs) {
    for (const VersionJob& j : p.jobs) {
      t.rows.push_back(
          {fmt::format("{} / {}", p.full_a(), p.full_b()), j.scenario, number(dt_str(j.dt)),
           j.compared ? number(fmt::format("{} ({})", j.rows, j.steps_per_row)) : Cell("-"),
           difference_cell(j, 0), difference_cell(j, 1), difference_cell(j, 2),
           difference_cell(j, 3), both_cell(j.rms_theta[0], j.rms_theta[1]),
           both_cell(j.energy_drift[0], j.energy_drift[1]), modes_cell(j.omega_error),
           j.damped ? modes_cell(j.numerical_damping) : Cell("undamped"),
           Cell(j.note, j.compared ? Cell::Tone::kNote : Cell::Tone::kBad)});
    }
  }
  doc.fold("Every job of both versions, side by side (show)");
  doc.table(
      "Each job of two versions of one engine: the largest state difference over the run "
      "(from trajectory.csv) and each version's metrics, a / b (the first version named, then "
      "the second; '(both)' where they are equal, '(both to 4 digits)' where they differ "
      "further down)",
      std::move(t));
  doc.unfold();
}

}  // namespace modalbench::report
