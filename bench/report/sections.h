// The report's sections: each adds its headings, paragraphs, tables and
// figures to the document, from the report's data.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "bench/records/frf.h"
#include "bench/report/data.h"
#include "bench/report/document.h"

namespace modalbench::compare {
struct Comparison;
}

namespace modalbench::report {

/// The system, its equations, the focus scenario's parameters and what each
/// metric means, for a reader with only the report folder (system.cc).
void system_section(Document& doc, const Report& r);

/// docs/model.md, compiled in.
std::string_view model_specification();

/// model.md of the report folder: docs/model.md under a line naming the
/// commit it is from.
std::string model_specification_file();

/// The run: results folder, build, machine, matrix, and the benchmark's.
void about_section(Document& doc, const Report& r, const std::string& bench_path);

/// Findings computed from the run's numbers (sections_findings.cc).
void findings_section(Document& doc, const Report& r, const Ranking& k);

/// When the benchmark's columns measured in one run contradict each other
/// beyond their spread, a sentence saying the machine was busy, by how much
/// and its load average; "" when they agree.
std::string busy_machine(const Report& r);

/// Each variant as its results describe it, each scenario of the sweep, and
/// the glossary (sections_words.cc).
void variants_section(Document& doc, const Report& r);
void scenarios_section(Document& doc, const Report& r);
void glossary_section(Document& doc);

/// What each part of the page covers of the sweep, and why the rest is not
/// there, one sentence each (sections_coverage.cc); `frf_variants`: the
/// variants with a frequency response.
std::vector<std::string> coverage_items(const Report& r, std::size_t frf_variants);

struct Verdict;
/// The verdict: each engine against each need, and a sentence per need.
void verdict_section(Document& doc, const Verdict& v);

/// Every file that could not be read and every job that did not run.
void missing_section(Document& doc, const Report& r, std::size_t frf_variants);

/// The paper's printed values beside the eigen-solution, the errata, the
/// focus scenario's eigen-solution and the mode-shape figure `modes`.
void eigen_section(Document& doc, const Report& r, const std::optional<FigureRef>& modes);

/// Per variant: measured frequencies, errors, energy and constraint drift.
void tables_section(Document& doc, const Report& r);

/// The observed order of every variant on every scenario.
void order_table(Document& doc, const Report& r);

/// ns per step: step, with read-back, the engine's own, the floor.
void timing_table(Document& doc, const Report& r);

/// The cost to reach RMS theta errors of 1e-3, 1e-6 and 1e-9 rad, per
/// scenario with a ladder of timed steps, with its findings (sections_cost.cc).
void cost_section(Document& doc, const Report& r);

/// The ranking of engines with its reasons (sections_findings.cc).
void ranking_section(Document& doc, const Report& r, const Ranking& k);

/// Every job that did not run to the end normally.
void jobs_section(Document& doc, const Report& r);

/// The damping estimator's resolution over `rows` (the ok jobs of one
/// scenario): its own error on the nonlinear reference against the exact
/// damping ratio, |reference - exact|, the largest over both modes and the
/// jobs (docs/reports.md); NaN where no job measured it.
double damping_resolution(const std::vector<const SummaryRow*>& rows);

/// Numerical damping of mode `mode` (0 or 1) of `row`: its measured damping
/// ratio minus the reference's by the same estimator, positive where the
/// engine damps more than the reference; NaN where not measured.
double numerical_damping(const SummaryRow& row, std::size_t mode);

/// A numerical damping as a table cell: signed, or "below resolution" where
/// its magnitude is at most `resolution`; "-" where not measured.
Cell damping_cell(double difference, double resolution);

class Plotter;
/// The damping section (sections_damping.cc): numerical damping on
/// `damped`, per variant and dt, with a figure and findings; the error on
/// `resonance`.
void damping_section(Document& doc, const Report& r, Plotter& plot);

/// The precision section (sections_precision.cc): the float variants'
/// RMS theta error on paper against dt beside the double variants of their
/// order, a figure, and where float rounding takes over; a note when every
/// variant is double.
void precision_section(Document& doc, const Report& r, Plotter& plot);

/// The stability section (sections_stability.cc): omega_2 dt_max of every
/// variant on paper, stiff and damped beside the theory, from
/// RESULTS/stability/<scenario>/stability.json (`sweep --stability`); a
/// note when the sweep has none.
void stability_section(Document& doc, const Report& r, Plotter& plot);

/// One `modalbench frf` results folder, read whole (sections_frf.cc).
struct FrfResult {
  std::string folder;
  FrfRecord info;  ///< frf.json
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< frf.csv's numeric columns (NaN where not a number)
  std::string variant() const;            ///< engine:variant
};
/// Reads `folder`/frf.json and frf.csv. Throws InputError naming the file.
FrfResult read_frf(const std::string& folder);
/// The frequency response section: Bode plots (|theta| / F0 and its phase
/// against Omega, each variant beside the exact receptance and the nonlinear
/// reference) and the resonance peaks' shifts; a note when there is none.
void frf_section(Document& doc, const std::vector<FrfResult>& frfs, Plotter& plot);

/// "What changed": this run against a baseline, from the comparison
/// `modalbench compare` makes (sections_baseline.cc).
void baseline_section(Document& doc, const compare::Comparison& c);

}  // namespace modalbench::report
