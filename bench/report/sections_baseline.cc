// The report's "What changed" section: this run against a baseline run
// (`report RESULTS --baseline OLD`), from the same comparison as
// `modalbench compare` (bench/compare/): the versions and settings side by
// side, the status changes, the jobs in one run only, the largest accuracy
// changes with their verdicts and, with both benchmarks, the time per step.
#include <fmt/format.h>

#include "bench/compare/compare.h"
#include "bench/report/sections.h"

namespace modalbench::report {

namespace {

constexpr std::size_t kRows = 30;  // the largest changes shown; compare.md has every one

Cell verdict_cell(compare::Verdict v) {
  const Cell::Tone tone = v == compare::Verdict::kWorse    ? Cell::Tone::kBad
                          : v == compare::Verdict::kBetter ? Cell::Tone::kGood
                                                           : Cell::Tone::kPlain;
  return Cell(compare::verdict_name(v), tone);
}

Table side_by_side(const std::vector<compare::SideBySide>& rows) {
  Table t{{"what", "baseline", "this run"}, {}};
  for (const compare::SideBySide& s : rows) {
    const Cell::Tone tone = s.differs() ? Cell::Tone::kNote : Cell::Tone::kPlain;
    t.rows.push_back({Cell(s.what), Cell(s.before, tone), Cell(s.after, tone)});
  }
  return t;
}

}  // namespace

void baseline_section(Document& doc, const compare::Comparison& c) {
  doc.heading(2, "What changed", "what-changed");
  std::size_t worse_metrics = 0, better_metrics = 0, moved = 0;
  for (const compare::MetricChange& m : c.metrics) {
    if (m.verdict == compare::Verdict::kWorse) ++worse_metrics;
    if (m.verdict == compare::Verdict::kBetter) ++better_metrics;
    if (m.change != 0.0 || m.verdict != compare::Verdict::kSame) ++moved;
  }
  std::size_t only_before = 0;
  for (const compare::OnlyJob& o : c.only)
    if (o.run == "before") ++only_before;
  doc.paragraph(fmt::format(
      "This run against the baseline {}, compared as modalbench compare does (the same "
      "comparison): {} jobs in both, {} in the baseline only, {} in this run only, {} status "
      "changes. Of {} accuracy metrics (errors against the nonlinear reference, energy drift, "
      "measured frequencies and damping ratios against the reference's, constraint drift, "
      "observed orders), {} moved at all; {} got worse and {} better beyond a relative {} "
      "(worse: a larger error or drift, a frequency or damping ratio further from the "
      "reference's, a lower order, an earlier divergence). {}",
      c.before_dir, c.matched, only_before, c.only.size() - only_before, c.statuses.size(),
      c.metrics.size(), moved, worse_metrics, better_metrics, c.tolerance,
      c.worse() ? "modalbench compare would exit 1 on these runs."
                : "modalbench compare would exit 0 on these runs."));
  doc.table("The versions of both runs (highlighted where they differ).", side_by_side(c.versions));
  if (!c.settings.empty()) {
    doc.table(
        "Settings that differ: each variant's engine options as the sweeps gave them, and every "
        "engine setting its jobs record that differs.",
        side_by_side(c.settings));
  }
  if (!c.statuses.empty()) {
    Table t{{"job", "baseline", "this run", "verdict"}, {}};
    for (const compare::StatusChange& s : c.statuses) {
      t.rows.push_back(
          {Cell(s.job.label()), Cell(s.before), Cell(s.after), verdict_cell(s.verdict)});
    }
    doc.table("Jobs whose status changed.", t);
  }
  if (!c.only.empty()) {
    Table t{{"job", "in", "status", "why"}, {}};
    for (const compare::OnlyJob& o : c.only) {
      if (t.rows.size() >= kRows) break;
      t.rows.push_back({Cell(o.job.label()), Cell(o.run == "before" ? "baseline" : "this run"),
                        Cell(o.status), Cell(o.why)});
    }
    doc.table(c.only.size() > kRows
                  ? fmt::format("Jobs in one run only: the first {} of {}.", kRows, c.only.size())
                  : std::string("Jobs in one run only."),
              t);
  }
  Table t{{"job", "metric", "baseline", "this run", "change", "relative", "verdict"}, {}};
  for (const compare::MetricChange& m : c.metrics) {
    if (t.rows.size() >= kRows) break;
    if (m.change == 0.0 && m.verdict == compare::Verdict::kSame) continue;
    t.rows.push_back(
        {Cell(m.job.label()), Cell(m.metric + (m.unit.empty() ? "" : " (" + m.unit + ")")),
         number(compare::format_number(m.before)), number(compare::format_number(m.after)),
         number(compare::format_number(m.change)), number(compare::format_relative(m.relative)),
         verdict_cell(m.verdict)});
  }
  if (t.rows.empty()) {
    doc.paragraph("No accuracy metric of a job in both runs moved.");
  } else {
    doc.table(fmt::format("The {} largest accuracy changes of {} that moved, largest first (in "
                          "decades, |log10(this run / baseline)|; modalbench compare --out lists "
                          "every one).",
                          t.rows.size(), moved),
              t);
  }
  if (!c.timing.empty()) {
    Table tt{{"benchmark", "baseline ns", "this run ns", "relative"}, {}};
    for (const compare::TimingChange& x : c.timing) {
      if (tt.rows.size() >= kRows) break;
      tt.rows.push_back({Cell(x.name), number(compare::format_number(x.before_ns)),
                         number(compare::format_number(x.after_ns)),
                         number(compare::format_relative(x.relative))});
    }
    doc.table(
        "Time per step, the median over each benchmark's repetitions, largest change "
        "first: reported, never judged (this machine's noise is tens of per cent).",
        tt);
  } else {
    doc.paragraph(
        "The time per step is not compared: give the baseline's benchmark with --baseline-bench "
        "beside --bench.");
  }
  if (!c.notes.empty()) doc.list(c.notes);
  if (!c.problems.empty()) doc.list(c.problems);
}

}  // namespace modalbench::report
