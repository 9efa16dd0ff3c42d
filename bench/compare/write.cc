// Writing a comparison for a person: compare.md and the text `modalbench
// compare` prints (compare.json is bench/records/compare.h's).
#include <algorithm>
#include <cstddef>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/compare/compare.h"

namespace modalbench::compare {

namespace {

// Text in a Markdown table cell.
std::string cell(std::string s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|')
      out += "\\|";
    else if (ch == '\n')
      out += ' ';
    else
      out += ch;
  }
  return out;
}

std::string md_table(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  std::string out = "| " + fmt::format("{}", fmt::join(header, " | ")) + " |\n|";
  for (std::size_t i = 0; i < header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : rows) {
    std::vector<std::string> cells;
    for (const std::string& s : r) cells.push_back(cell(s));
    out += "| " + fmt::format("{}", fmt::join(cells, " | ")) + " |\n";
  }
  return out;
}

// A plain-text table, columns padded.
std::string text_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width(header.size(), 0);
  auto measure = [&width](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < r.size() && i < width.size(); ++i) {
      width[i] = std::max(width[i], r[i].size());
    }
  };
  measure(header);
  for (const auto& r : rows) measure(r);
  auto line = [&width](const std::vector<std::string>& r) {
    std::string out = " ";
    for (std::size_t i = 0; i < r.size(); ++i) {
      out += fmt::format(" {:<{}}", r[i], i + 1 < r.size() ? width[i] : 0);
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out + "\n";
  };
  std::string out = line(header);
  for (const auto& r : rows) out += line(r);
  return out;
}

std::vector<std::vector<std::string>> metric_rows(const Comparison& c, std::size_t limit,
                                                  bool changed_only) {
  std::vector<std::vector<std::string>> rows;
  for (const MetricChange& m : c.metrics) {
    if (changed_only && m.verdict == Verdict::kSame && m.change == 0.0) continue;
    if (limit > 0 && rows.size() >= limit) break;
    rows.push_back({m.job.label(), m.metric + (m.unit.empty() ? "" : " (" + m.unit + ")"),
                    format_number(m.before), format_number(m.after), format_number(m.change),
                    format_relative(m.relative), verdict_name(m.verdict)});
  }
  return rows;
}

std::size_t changed_count(const Comparison& c) {
  return static_cast<std::size_t>(std::count_if(
      c.metrics.begin(), c.metrics.end(),
      [](const MetricChange& m) { return !(m.verdict == Verdict::kSame && m.change == 0.0); }));
}

std::string verdict_line(const Comparison& c) {
  return c.worse()
             ? fmt::format("WORSE: {} accuracy metrics or statuses got worse beyond a relative {}",
                           c.count(Verdict::kWorse), c.tolerance)
             : fmt::format("no accuracy metric or status got worse beyond a relative {}",
                           c.tolerance);
}

std::string counts_line(const Comparison& c) {
  std::size_t before_only = 0, worse = 0, better = 0, same = 0, moved = 0, changed = 0;
  for (const OnlyJob& o : c.only)
    if (o.run == "before") ++before_only;
  for (const MetricChange& m : c.metrics) {
    if (m.verdict == Verdict::kWorse) ++worse;
    if (m.verdict == Verdict::kBetter) ++better;
    if (m.verdict == Verdict::kSame) ++same;
    if (m.verdict == Verdict::kSame && m.change != 0.0) ++moved;
    if (m.verdict == Verdict::kChanged) ++changed;
  }
  return fmt::format(
      "{} jobs in both runs, {} in the before run only, {} in the after run only; {} status "
      "changes; {} metrics compared: {} worse, {} better, {} within the tolerance ({} of them "
      "moved at all), {} changed but not judged",
      c.matched, before_only, c.only.size() - before_only, c.statuses.size(), c.metrics.size(),
      worse, better, same, moved, changed);
}

std::vector<std::vector<std::string>> side_rows(const std::vector<SideBySide>& rows,
                                                bool differing_only) {
  std::vector<std::vector<std::string>> out;
  for (const SideBySide& s : rows) {
    if (differing_only && !s.differs()) continue;
    out.push_back({s.what, s.before, s.after, s.differs() ? "differs" : ""});
  }
  return out;
}

std::vector<std::vector<std::string>> timing_rows(const Comparison& c, std::size_t limit) {
  std::vector<std::vector<std::string>> rows;
  for (const TimingChange& t : c.timing) {
    if (limit > 0 && rows.size() >= limit) break;
    rows.push_back({t.name, format_number(t.before_ns), format_number(t.after_ns),
                    format_number(t.change_ns), format_relative(t.relative), t.error});
  }
  return rows;
}

// " (variant mujoco:euler)" after a run's folder when two variants are compared.
std::string variant_note(const std::string& variant, bool markdown) {
  if (variant.empty()) return "";
  return markdown ? fmt::format(" (variant `{}`)", variant) : fmt::format(" (variant {})", variant);
}

// Where two variants are compared, what the job names mean.
std::string variants_line(const Comparison& c) {
  if (c.variant_before.empty()) return "";
  return fmt::format(
      "Two variants compared: {} against {}, their jobs matched by scenario and dt; each job is "
      "named by {}.",
      c.variant_before, c.variant_after, c.variant_before);
}

const std::vector<std::string> kMetricHeader = {"job",    "metric",   "before", "after",
                                                "change", "relative", "verdict"};
const std::vector<std::string> kTimingHeader = {"benchmark", "before ns", "after ns",
                                                "change ns", "relative",  "note"};

}  // namespace

std::string comparison_markdown(const Comparison& c) {
  std::string out =
      fmt::format("# modalbench compare\n\nBefore: `{}`{}{}  \nAfter: `{}`{}{}\n\n", c.before_dir,
                  variant_note(c.variant_before, true),
                  c.bench_before.empty() ? "" : fmt::format(" (bench `{}`)", c.bench_before),
                  c.after_dir, variant_note(c.variant_after, true),
                  c.bench_after.empty() ? "" : fmt::format(" (bench `{}`)", c.bench_after));
  if (!c.variant_before.empty()) out += variants_line(c) + "\n\n";
  out += fmt::format("**{}.**\n\n{}.\n\n", verdict_line(c), counts_line(c));
  out += "## Versions\n\n" +
         md_table({"what", "before", "after", ""}, side_rows(c.versions, false)) + "\n";
  out += "## Settings that differ\n\n";
  out += c.settings.empty()
             ? "None: the same engine options, and every engine setting the jobs record is the "
               "same.\n\n"
             : md_table({"what", "before", "after", ""}, side_rows(c.settings, false)) + "\n";
  out += "## Status changes\n\n";
  if (c.statuses.empty()) {
    out += "None.\n\n";
  } else {
    std::vector<std::vector<std::string>> rows;
    for (const StatusChange& s : c.statuses) {
      rows.push_back({s.job.label(), s.before, s.after, verdict_name(s.verdict)});
    }
    out += md_table({"job", "before", "after", "verdict"}, rows) + "\n";
  }
  out += "## Jobs in one run only\n\n";
  if (c.only.empty()) {
    out += "None: both runs have the same matrix.\n\n";
  } else {
    std::vector<std::vector<std::string>> rows;
    for (const OnlyJob& o : c.only) rows.push_back({o.job.label(), o.run, o.status, o.why});
    out += md_table({"job", "run", "status", "why"}, rows) + "\n";
  }
  out += fmt::format(
      "## Accuracy\n\nEvery metric that changed at all, largest change first (in decades, "
      "|log10(after / before)|; {} of {} compared; a tolerance of {} relative).\n\n",
      changed_count(c), c.metrics.size(), c.tolerance);
  const auto rows = metric_rows(c, 0, true);
  out += rows.empty() ? "No metric changed.\n\n" : md_table(kMetricHeader, rows) + "\n";
  out += "## Time per step\n\n";
  out += c.timing.empty()
             ? "Not compared: give both --bench-before and --bench-after.\n\n"
             : "The median CPU time per step over each benchmark's repetitions, as modalbench "
               "timing shows it; reported, never judged (this machine's noise is tens of per "
               "cent).\n\n" +
                   md_table(kTimingHeader, timing_rows(c, 0)) + "\n";
  if (!c.notes.empty()) {
    out += "## Not compared\n\n";
    for (const std::string& n : c.notes) out += "- " + cell(n) + "\n";
    out += "\n";
  }
  if (!c.problems.empty()) {
    out += "## Problems\n\n";
    for (const std::string& p : c.problems) out += "- " + cell(p) + "\n";
    out += "\n";
  }
  return out;
}

std::string comparison_text(const Comparison& c, std::size_t limit) {
  std::string out = fmt::format("compare: before {}{}\n         after  {}{}\n", c.before_dir,
                                variant_note(c.variant_before, false), c.after_dir,
                                variant_note(c.variant_after, false));
  if (!c.variant_before.empty()) out += variants_line(c) + "\n";
  const auto versions = side_rows(c.versions, false);
  out += "versions:\n" + text_table({"what", "before", "after", ""}, versions);
  if (!c.settings.empty()) {
    out += "settings that differ:\n" +
           text_table({"what", "before", "after", ""}, side_rows(c.settings, false));
  }
  out += counts_line(c) + ".\n";
  if (!c.statuses.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const StatusChange& s : c.statuses) {
      rows.push_back({s.job.label(), s.before, s.after, verdict_name(s.verdict)});
    }
    out += "status changes:\n" + text_table({"job", "before", "after", "verdict"}, rows);
  }
  if (!c.only.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const OnlyJob& o : c.only) {
      if (limit > 0 && rows.size() >= limit) break;
      rows.push_back({o.job.label(), o.run, o.status, o.why});
    }
    out += fmt::format("jobs in one run only{}:\n",
                       limit > 0 && c.only.size() > limit
                           ? fmt::format(" (the first {} of {})", limit, c.only.size())
                           : "") +
           text_table({"job", "run", "status", "why"}, rows);
  }
  const std::size_t changed = changed_count(c);
  if (changed > 0) {
    out += fmt::format("accuracy, largest change first (in decades, |log10(after / before)|){}:\n",
                       limit > 0 && changed > limit
                           ? fmt::format(" (the {} largest of {} changed)", limit, changed)
                           : "") +
           text_table(kMetricHeader, metric_rows(c, limit, true));
  } else {
    out += "accuracy: no metric changed.\n";
  }
  if (!c.timing.empty()) {
    out += fmt::format("time per step (median ns; reported, never judged){}:\n",
                       limit > 0 && c.timing.size() > limit
                           ? fmt::format(" (the {} largest of {})", limit, c.timing.size())
                           : "") +
           text_table(kTimingHeader, timing_rows(c, limit));
  }
  for (const std::string& n : c.notes) out += "note: " + n + "\n";
  for (const std::string& p : c.problems) out += "problem: " + p + "\n";
  out += verdict_line(c) + "\n";
  return out;
}

}  // namespace modalbench::compare
