#include "bench/report/report.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>

#include <fmt/format.h>

#include "bench/common/build_info.h"
#include "bench/common/output_file.h"
#include "bench/common/process.h"
#include "bench/compare/compare.h"
#include "bench/report/data.h"
#include "bench/report/figures.h"
#include "bench/report/folder.h"
#include "bench/report/model_page.h"
#include "bench/report/ranking.h"
#include "bench/report/sections.h"
#include "bench/report/verdict.h"
#include "bench/report/versions.h"
#include "core/error.h"

namespace modalbench::report {

namespace fs = std::filesystem;

namespace {

// The focus scenario's stability.json, when the sweep ran its stability
// search; a damaged one is left out here (the stability section names it).
std::optional<StabilityRecord> focus_stability(const Report& r) {
  const std::filesystem::path file =
      std::filesystem::path(r.results.dir) / "stability" / r.scenario / "stability.json";
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  try {
    return read_stability_record(file.string());
  } catch (const InputError&) {
    return std::nullopt;
  }
}

// summary.json's rows as CSV, for data/summary.csv: every field any row
// has, in the order they first appear.
std::string summary_csv(const std::vector<SummaryRow>& rows) {
  const Json summary = to_json(rows);
  std::vector<std::string> columns;
  for (const Json& row : summary) {
    for (const auto& [key, value] : row.items()) {
      if (std::find(columns.begin(), columns.end(), key) == columns.end()) columns.push_back(key);
    }
  }
  auto field = [](const Json& v) -> std::string {
    // A row holds summary.json's nulls as NaN.
    if (v.is_null() || (v.is_number_float() && !std::isfinite(v.get<double>()))) return "";
    std::string s = v.is_string() ? v.get<std::string>() : v.dump();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  std::string out = fmt::format("{}\n", fmt::join(columns, ","));
  for (const Json& row : summary) {
    std::vector<std::string> fields;
    for (const std::string& c : columns) fields.push_back(row.contains(c) ? field(row[c]) : "");
    out += fmt::format("{}\n", fmt::join(fields, ","));
  }
  return out;
}

std::string find_gnuplot(const std::string& given) {
  const std::string path = given.empty() ? build_info::kGnuplot : given;
  if (::access(path.c_str(), X_OK) != 0) {
    throw std::runtime_error(fmt::format(
        "gnuplot not found at {} ({}): install the Debian package gnuplot-nox, or give its path "
        "with --gnuplot",
        path, std::strerror(errno)));
  }
  return path;
}

// The comparison with --baseline (and --baseline-bench), when given.
std::optional<compare::Comparison> baseline_comparison(const Options& o) {
  if (o.baseline.empty()) {
    if (!o.baseline_bench.empty()) {
      throw InputError(fmt::format("--baseline-bench {}: give the baseline run with --baseline",
                                   o.baseline_bench));
    }
    return std::nullopt;
  }
  if (!o.baseline_bench.empty() && o.bench.empty()) {
    throw InputError(fmt::format("--baseline-bench {}: give this run's benchmark with --bench too",
                                 o.baseline_bench));
  }
  compare::Options c;
  c.before = o.baseline;
  c.after = o.results;
  if (!o.baseline_bench.empty()) {
    c.bench_before = o.baseline_bench;
    c.bench_after = o.bench;
  }
  return compare::compare_runs(c);
}

// The paper's Figures 7 to 10 for each variant, a figure per engine; returns
// the error data file of each variant drawn, by its index.
std::map<std::size_t, std::string> paper_figures_section(Document& doc, Plotter& plot,
                                                         const Report& r) {
  std::map<std::size_t, std::string> error_files;
  doc.heading(2, "Each variant against both models (the paper's Figures 7 to 10)", "paper-figures");
  doc.paragraph(fmt::format(
      "For each engine variant on {} at dt = {} s: theta(t), x(t), thetadot(t) and xdot(t) of "
      "the engine, the nonlinear reference and the eigen-solution, as the paper draws its "
      "physical, nonlinear and linear models: a row of four panels per variant, a figure per "
      "engine.",
      r.scenario, dt_str(r.dt)));
  std::vector<std::string> absent;
  for (const EngineData& e : r.engines) {
    std::vector<std::size_t> drawn;
    for (std::size_t i : e.variants) {
      const VariantData& v = r.variants[i];
      if (!v.trajectory || !r.have_parameters) {
        absent.push_back(fmt::format("{} ({})", v.full,
                                     v.row == nullptr ? "no job"
                                     : (v.status == "ok" || v.status == "diverged")
                                         ? "its files could not be read"
                                         : status_text(*v.row)));
        continue;
      }
      drawn.push_back(i);
      error_files[i] = error_data(plot, r, v);
    }
    if (!drawn.empty()) doc.figure(paper_figure(plot, r, e, drawn));
  }
  if (!absent.empty()) doc.paragraph(fmt::format("No figure for {}.", fmt::join(absent, ", ")));
  return error_files;
}

// Every engine's errors and energy drift over time, around the error tables.
void error_time_section(Document& doc, Plotter& plot, const Report& r,
                        const std::map<std::size_t, std::string>& error_files) {
  doc.heading(2, "Error over time", "error-time");
  std::vector<std::string> left_out;
  doc.figure(error_figure(plot, r, error_files, false, left_out));
  tables_section(doc, r);
  doc.heading(3, "Energy drift over time", "energy-time");
  left_out.clear();
  doc.figure(error_figure(plot, r, error_files, true, left_out));
}

// The cost: time per step and work-precision, when a benchmark was given.
void cost_sections(Document& doc, Plotter& plot, const Report& r) {
  doc.heading(2, "Cost", "cost");
  if (r.bench) {
    doc.figure(time_figure(plot, r));
    timing_table(doc, r);
    doc.heading(2, "Work-precision", "work-precision");
    doc.figure(work_figure(plot, r));
    cost_section(doc, r);
  } else {
    doc.paragraph("No timing benchmark was given (--bench): see What is missing.");
  }
}

// Runs `section`, which writes one section, and folds what it wrote after
// its heading behind `summary`: reference material the verdict and the
// findings summarise.
template <typename Section>
void folded(Document& doc, const std::string& summary, Section&& section) {
  const std::size_t heading = doc.blocks().size();
  section();
  doc.fold_since(heading + 1, summary);
}

// Every section of the page, in order.
void build_document(Document& doc, Plotter& plot, const Report& r, const Options& o,
                    const std::optional<compare::Comparison>& baseline,
                    const std::vector<FrfResult>& frfs, const Verdict& verdict,
                    const std::vector<VersionPair>& versions) {
  const Ranking ranking = r.work ? rank_engines(r) : Ranking{};
  verdict_section(doc, verdict);
  doc.paragraph(
      "Every engine variant of the sweep on the two-degree-of-freedom pendulum-spring-cart of "
      "Öksüz (Vibration Analysis: Validation of the Mathematical Model and the Physical Simulink "
      "Multibody Model), measured against the nonlinear reference and the eigen-solution "
      "(see The system): the paper's Figures 6 to 10 for every variant, then the engines "
      "against each other. Every number and every statement here is computed from the results "
      "named below.");
  folded(doc, "The system: its sketch, equations and parameters (show)",
         [&] { system_section(doc, r); });
  about_section(doc, r, o.bench);
  findings_section(doc, r, ranking);
  missing_section(doc, r, frfs.size());
  variants_section(doc, r);
  scenarios_section(doc, r);
  if (baseline) baseline_section(doc, *baseline);
  folded(doc, "The natural frequencies and mode shapes against the paper's (show)", [&] {
    eigen_section(doc, r, r.have_parameters ? std::optional(mode_figure(plot, r)) : std::nullopt);
  });

  std::map<std::size_t, std::string> error_files;
  folded(doc, "The paper's Figures 7 to 10 for every variant, one figure per engine (show)",
         [&] { error_files = paper_figures_section(doc, plot, r); });
  folded(doc, "Error and energy over time, and each variant's numbers (show)",
         [&] { error_time_section(doc, plot, r, error_files); });

  doc.heading(2, "Convergence", "convergence");
  doc.figure(convergence_figure(plot, r));
  order_table(doc, r);

  folded(doc, "Numerical damping of every variant (show)", [&] { damping_section(doc, r, plot); });
  folded(doc, "Float against double: the same schemes in both precisions (show)",
         [&] { precision_section(doc, r, plot); });
  versions_section(doc, r, versions);
  stability_section(doc, r, plot);
  frf_section(doc, frfs, plot);
  cost_sections(doc, plot, r);
  folded(doc, "The engines ranked on every accuracy target and cost budget (show)",
         [&] { ranking_section(doc, r, ranking); });
  jobs_section(doc, r);
  glossary_section(doc);

  doc.heading(2, "Files", "files");
  doc.paragraph(
      "Beside this page: figures/ (the PNGs), plots/ (one gnuplot script per figure) and "
      "data/ (the CSV files the scripts read, and summary.csv of the whole sweep). To restyle a "
      "figure, edit its script and run gnuplot plots/<figure>.gp from this folder.");
}

// report.json: the inputs, every figure and table of the page, and what is
// missing.
Json report_json(const Document& doc, const Report& r, const Options& o, const Json& missing) {
  Json figures = Json::array();
  Json tables = Json::array();
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::Kind::kFigure) {
      figures.push_back({{"image", b.figure.image}, {"title", b.figure.title}});
    }
    if (b.kind == Block::Kind::kTable) tables.push_back(b.text);
  }
  return {{"results", o.results},
          {"bench", o.bench.empty() ? Json(nullptr) : Json(o.bench)},
          {"baseline", o.baseline.empty() ? Json(nullptr) : Json(o.baseline)},
          {"scenario", r.scenario},
          {"dt", r.dt},
          {"figures", figures},
          {"tables", tables},
          {"missing", missing},
          {"written", utc_now("%Y-%m-%d %H:%M:%S UTC")}};
}

// The page as HTML and Markdown, and the model specification beside it.
void write_pages(const ReportFolder& folder, const Document& doc) {
  OutputFile html((folder.temp() / "index.html").string());
  html.write(render_html(doc));
  html.commit();
  OutputFile md((folder.temp() / "README.md").string());
  md.write(render_markdown(doc));
  md.commit();
  OutputFile model((folder.temp() / "model.md").string());
  model.write(model_specification_file());
  model.commit();
  OutputFile model_page((folder.temp() / "model.html").string());
  model_page.write(model_html(model_specification(), build_info::kGitCommit));
  model_page.commit();
}

}  // namespace

void write_report(const Options& o) {
  Results results = read_results(o.results);
  if (results.summary.empty()) {
    throw InputError(fmt::format("{}/summary.json: holds no jobs", o.results));
  }
  std::optional<BenchmarkResults> bench;
  if (!o.bench.empty()) bench = read_benchmark_results(o.bench);
  std::vector<FrfResult> frfs;
  for (const std::string& f : o.frf) frfs.push_back(read_frf(f));
  const std::optional<compare::Comparison> baseline = baseline_comparison(o);
  const std::string gnuplot = find_gnuplot(o.gnuplot);
  const Report r = collect(std::move(results), std::move(bench));

  const Verdict verdict = make_verdict(r, focus_stability(r));
  const std::vector<VersionPair> versions = version_pairs(r);

  // Held while the folder is being built, so that SIGINT or SIGTERM kill
  // gnuplot and remove the folder (its destructor) on the way out.
  const InterruptGuard interrupts;
  ReportFolder folder(o.out);
  Plotter plot(folder.temp().string(), gnuplot, o.gnuplot_timeout);
  register_series(plot, r);
  plot.data("summary.csv", summary_csv(r.results.summary));
  if (r.bench) {
    Json rows = r.work->rows;
    write_json((folder.temp() / "data" / "work_precision.json").string(), rows);
  }
  Document doc(
      fmt::format("modalbench report: {} engines on the pendulum-spring-cart", r.engines.size()));
  build_document(doc, plot, r, o, baseline, frfs, verdict, versions);
  plot.draw();

  Json missing = Json::array();
  for (const std::string& p : r.results.problems) missing.push_back(p);
  for (const std::string& p : r.missing) missing.push_back(p);
  write_pages(folder, doc);
  Json report = report_json(doc, r, o, missing);
  report["verdict"] = to_json(verdict);
  report["versions"] = to_json(versions, r.trajectory_digits);
  write_json((folder.temp() / "report.json").string(), report);
  InterruptGuard::check();
  folder.commit();

  for (const Json& m : missing) fmt::print(stderr, "report: missing: {}\n", m.get<std::string>());
  fmt::print("report: {} figures and {} tables in {}/index.html (and README.md)\n",
             report["figures"].size(), report["tables"].size(), o.out);
}

}  // namespace modalbench::report
