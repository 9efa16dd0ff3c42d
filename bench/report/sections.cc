#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include <fmt/format.h>

#include "bench/common/process.h"
#include "bench/report/sections.h"
#include "core/modal.h"
#include "core/paper.h"

namespace modalbench::report {

void about_section(Document& doc, const Report& r, const std::string& bench_path) {
  doc.heading(2, "The run", "run");
  Table t{{"what", "value"}, {}};
  t.rows.push_back({"results folder", r.results.dir});
  if (r.results.manifest) {
    const Provenance& p = r.results.manifest->provenance;
    t.rows.push_back({"sweep date", p.date});
    t.rows.push_back(
        {"modalbench", fmt::format("{} (commit {})", p.modalbench_version, p.git_commit)});
    t.rows.push_back(
        {"compiler and flags", fmt::format("{}, {} {}", p.compiler, p.build_type, p.cxx_flags)});
    t.rows.push_back({"CPU", p.cpu});
    const std::optional<double>& duration = r.results.manifest->inputs.duration;
    t.rows.push_back({"simulated time of every job",
                      duration ? fmt::format("{} s", *duration) : "each scenario's own"});
  }
  std::vector<std::string> dts;
  for (double d : r.dts) dts.push_back(dt_str(d));
  // The scenarios a sweep file gave steps of their own.
  std::vector<std::string> own;
  if (r.results.manifest) {
    for (const auto& [scenario, list] : r.results.manifest->inputs.scenario_dts) {
      std::vector<std::string> steps;
      for (double d : list) steps.push_back(dt_str(d));
      own.push_back(fmt::format("{}: {}", scenario, fmt::join(steps, ", ")));
    }
  }
  t.rows.push_back({"jobs", status_counts(r.results.summary)});
  t.rows.push_back({"engines and variants",
                    fmt::format("{} engines, {} variants", r.engines.size(), r.variants.size())});
  t.rows.push_back({"scenarios", fmt::format("{}", fmt::join(r.scenarios, ", "))});
  t.rows.push_back({"time steps (s)", own.empty() ? fmt::format("{}", fmt::join(dts, ", "))
                                                  : fmt::format("{} ({})", fmt::join(dts, ", "),
                                                                fmt::join(own, "; "))});
  t.rows.push_back({"figures and per-variant tables",
                    fmt::format("scenario {} at dt = {} s", r.scenario, dt_str(r.dt))});
  if (r.bench) {
    const auto& c = r.bench->context;
    auto ctx = [&](const char* key) {
      const auto it = c.find(key);
      return it == c.end() ? std::string("-") : it->second;
    };
    t.rows.push_back({"timing benchmark", bench_path});
    t.rows.push_back({"benchmark build", fmt::format("{} (commit {}), {}", ctx("build_type"),
                                                     ctx("modalbench_commit"), ctx("cxx_flags"))});
    std::vector<std::string> engines;
    for (const auto& [key, value] : c) {
      if (key.starts_with("engine.") && key.ends_with(".version")) {
        const std::string name = key.substr(7, key.size() - 7 - 8);
        const auto p = c.find("engine." + name + ".precision");
        engines.push_back(fmt::format("{} {}{}", name, value,
                                      p == c.end() ? "" : fmt::format(" ({})", p->second)));
      }
    }
    if (!engines.empty()) {
      t.rows.push_back({"engine versions", fmt::format("{}", fmt::join(engines, ", "))});
    }
    t.rows.push_back(
        {"benchmark host",
         fmt::format("{}, {} CPUs at {} MHz, CPU scaling {}, {}", ctx("host_name"), ctx("num_cpus"),
                     ctx("mhz_per_cpu"), ctx("cpu_scaling_enabled"), ctx("date"))});
  } else {
    t.rows.push_back({"timing benchmark", "not given (--bench)"});
  }
  t.rows.push_back({"report written", utc_now("%Y-%m-%d %H:%M:%S UTC")});
  doc.table("The run this report is about", std::move(t));
}

void missing_section(Document& doc, const Report& r, std::size_t frf_variants) {
  doc.heading(2, "What is missing", "missing");
  std::vector<std::string> items;
  for (const std::string& p : r.results.problems) items.push_back(p);
  for (const std::string& p : r.missing) items.push_back(p);
  if (items.empty()) {
    doc.paragraph(
        fmt::format("No job or file: every job of the sweep ran, every file it wrote was "
                    "read, and the timings cover the figures ({}).",
                    status_counts(r.results.summary)));
  } else {
    doc.list(std::move(items));
  }
  const std::vector<std::string> coverage = coverage_items(r, frf_variants);
  if (!coverage.empty()) {
    doc.paragraph("What each part of the page covers, and why not the rest:");
    doc.list(coverage);
  }
}

void eigen_section(Document& doc, const Report& r, const std::optional<FigureRef>& modes) {
  doc.heading(2, "The eigen-solution and the paper", "eigen");
  const Parameters paper{};  // the paper's point mass
  const ModalResponse printed =
      linear_response(paper, {5.0 * std::numbers::pi / 180.0, 0.02, 0, 0});
  std::optional<ModalResponse> mine;
  const bool paper_like = r.have_parameters && is_paper_configuration(r.parameters, r.initial);
  if (paper_like && r.parameters.bob_radius != 0.0) mine = linear_response(r.parameters, r.initial);
  const std::vector<PrintedValue> values = compare_with_paper(printed);
  std::vector<PrintedValue> values_mine;
  if (mine) values_mine = compare_with_paper(*mine);
  Table t{{"quantity", "where", "unit", "printed", "computed (point mass)", "agrees", "erratum"},
          {}};
  if (mine)
    t.header.push_back(fmt::format("computed ({}, r = {} m)", r.scenario, r.parameters.bob_radius));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const PrintedValue& v = values[i];
    std::vector<Cell> row = {
        std::string(v.quantity),
        std::string(v.where),
        std::string(v.unit),
        number(fmt::format("{:.{}f}", v.printed, v.decimals)),
        number(fmt::format("{:.6g}", v.computed)),
        v.agrees() ? Cell("yes", Cell::Tone::kGood) : Cell("no", Cell::Tone::kBad),
        v.erratum == 0 ? Cell("")
                       : Cell(fmt::format("{}: {}", v.erratum, v.note), Cell::Tone::kNote)};
    if (mine) row.push_back(number(fmt::format("{:.6g}", values_mine[i].computed)));
    t.rows.push_back(std::move(row));
  }
  doc.table(
      "The paper's printed values (section 4) beside the eigen-solution, errata flagged "
      "(see the model's specification, docs/model.md)",
      std::move(t));
  std::vector<std::string> errata;
  for (const Erratum& e : paper_errata()) {
    errata.push_back(fmt::format("Erratum {}: {}.", e.number, e.text));
  }
  doc.list(std::move(errata));
  if (!r.have_parameters) return;
  const ModalResponse resp = linear_response(r.parameters, r.initial);
  const ModalSolution& m = resp.modes;
  Table s{{"mode", "lambda (rad^2/s^2)", "omega (rad/s)", "f (Hz)", "x/theta (m/rad)",
           "modal amplitude R", "phase psi (rad)"},
          {}};
  for (int i = 0; i < 2; ++i) {
    s.rows.push_back({std::to_string(i + 1), number(sig(m.eigenvalues(i), 8)),
                      number(sig(m.omega(i), 8)), number(sig(m.frequency_hz(i), 8)),
                      number(m.shapes(0, i) != 0.0 ? sig(m.ratio(i), 8) : "cart alone"),
                      number(sig(resp.amplitude(i), 6)), number(sig(resp.phase(i), 6))});
  }
  doc.table(
      fmt::format("The eigen-solution of {} (m1 = {} kg, m2 = {} kg, k = {} N/m, L = {} m, "
                  "a = {} m, bob radius {} m; theta0 = {:.4g} rad, x0 = {} m)",
                  r.scenario, r.parameters.m1, r.parameters.m2, r.parameters.k, r.parameters.L,
                  r.parameters.a, r.parameters.bob_radius, r.initial.theta, r.initial.x),
      std::move(s));
  if (modes) doc.figure(*modes);
}

namespace {

std::string rel(double a, double b) {
  return std::isfinite(a) && std::isfinite(b) && b != 0.0 ? sci((a - b) / b) : "-";
}

}  // namespace

void tables_section(Document& doc, const Report& r) {
  doc.heading(2, "Natural frequencies", "frequencies");
  doc.paragraph(
      "Measured by projecting each trajectory onto the modal coordinates and fitting damped "
      "sinusoids (docs/model.md); the same estimator on the nonlinear reference gives the "
      "nonlinear system's own frequencies at this amplitude, which differ from the "
      "eigen-solution's by the linearisation.");
  std::vector<const SummaryRow*> focus_rows;
  for (const VariantData& v : r.variants) {
    if (v.row != nullptr && v.row->status == "ok") focus_rows.push_back(v.row);
  }
  const double resolution = damping_resolution(focus_rows);
  doc.paragraph(fmt::format(
      "The numerical damping of each mode is the engine's fitted damping ratio minus the "
      "reference's by the same estimator, positive where the engine damps more than the "
      "reference (the Damping section's sign). The estimator's resolution here, its own error "
      "on the reference against the exact damping ratio (the largest over both modes and these "
      "jobs), is {}; a difference no larger reads \"below resolution\".",
      sci(resolution)));
  Table f{
      {"variant", "status", "omega 1 measured (rad/s)", "omega 1 reference", "omega 1 eigen",
       "rel. to reference", "omega 2 measured (rad/s)", "omega 2 reference", "omega 2 eigen",
       "rel. to reference", "numerical damping 1 (zeta minus reference)", "numerical damping 2"},
      {}};
  Table e{{"variant", "status", "RMS theta (rad)", "of peak", "max theta (rad)", "RMS x (m)",
           "RMS thetadot (rad/s)", "RMS xdot (m/s)", "RMS theta vs eigen-solution (rad)"},
          {}};
  Table d{{"variant", "status", "energy drift, final", "energy drift, largest |.|",
           "pivot drift, largest (m)", "rail drift, largest (m)"},
          {}};
  for (const VariantData& v : r.variants) {
    if (!v.metrics) {
      const std::vector<Cell> blank = {v.full, status_cell(v)};
      auto padded = [&](std::size_t n) {
        std::vector<Cell> row = blank;
        row.resize(n, Cell("-"));
        return row;
      };
      f.rows.push_back(padded(f.header.size()));
      e.rows.push_back(padded(e.header.size()));
      d.rows.push_back(padded(d.header.size()));
      continue;
    }
    const JobMetrics& m = *v.metrics;
    const double w1 = m.measured_omega[0], w2 = m.measured_omega[1];
    const double r1 = m.reference_omega[0], r2 = m.reference_omega[1];
    f.rows.push_back({v.full, status_cell(v), number(sig(w1, 9)), number(sig(r1, 9)),
                      number(sig(m.omega[0], 9)), number(rel(w1, r1)), number(sig(w2, 9)),
                      number(sig(r2, 9)), number(sig(m.omega[1], 9)), number(rel(w2, r2)),
                      v.row ? damping_cell(numerical_damping(*v.row, 0), resolution) : Cell("-"),
                      v.row ? damping_cell(numerical_damping(*v.row, 1), resolution) : Cell("-")});
    const ErrorStats& n = m.vs_nonlinear;
    e.rows.push_back({v.full, status_cell(v), number(sci(n.rms[0])),
                      number(sci(n.rms_normalized[0])), number(sci(n.max[0])),
                      number(sci(n.rms[1])), number(sci(n.rms[2])), number(sci(n.rms[3])),
                      number(sci(m.vs_linear.rms[0]))});
    // An external tool's file has states only: its joints' drift is unknown.
    const char* none = v.external ? "not in a trajectory file" : "none: reduced coordinates";
    const auto& cd = m.constraint_drift;
    d.rows.push_back({v.full, status_cell(v), number(sci(m.energy.final_value)),
                      number(sci(m.energy.max_abs)),
                      cd ? number(sci(cd->pivot_max_abs)) : Cell(none, Cell::Tone::kNote),
                      cd ? number(sci(cd->rail_max_abs)) : Cell(none, Cell::Tone::kNote)});
  }
  doc.table(
      fmt::format("Measured natural frequencies on {} at dt = {} s", r.scenario, dt_str(r.dt)),
      std::move(f));
  doc.heading(2, "Errors", "errors");
  doc.table(fmt::format("Errors against the nonlinear reference (and the eigen-solution) on {} at "
                        "dt = {} s, every step",
                        r.scenario, dt_str(r.dt)),
            std::move(e));
  doc.heading(2, "Energy and constraint drift", "drift");
  doc.paragraph(
      "Energy drift is (E(t) - E(0)) / E(0) on the engine's own state. Constraint drift is "
      "how far an engine in maximal coordinates lets the bob leave its circle about the pivot "
      "and the cart leave its rail; an engine in reduced coordinates has none by construction.");
  doc.table(fmt::format("Energy and constraint drift on {} at dt = {} s", r.scenario, dt_str(r.dt)),
            std::move(d));
}

void order_table(Document& doc, const Report& r) {
  Table t{{"variant", "nominal order"}, {}};
  for (const std::string& s : r.scenarios) t.header.push_back(s);
  std::set<std::string> ladders;  // each fit's steps, said once below the table
  std::vector<std::string> above;
  for (const VariantData& v : r.variants) {
    std::vector<Cell> row = {v.full, v.info && v.info->nominal_order
                                         ? number(std::to_string(*v.info->nominal_order))
                                         : Cell("-")};
    for (const std::string& s : r.scenarios) {
      const ConvergenceRow* c = convergence_row(r, v, s);
      if (c == nullptr) {
        row.push_back("-");
        continue;
      }
      if (!c->observed_order) {
        row.push_back(Cell(c->step_control == "accuracy" ? "accuracy-controlled" : "no fit",
                           Cell::Tone::kNote));
        continue;
      }
      const double o = *c->observed_order;
      ladders.insert(fmt::format("{} steps from dt {} to {} s", c->points,
                                 dt_str(c->dt_max.value_or(kNaN)),
                                 dt_str(c->dt_min.value_or(kNaN))));
      const bool as_nominal = c->nominal_order && std::abs(o - *c->nominal_order) <= 0.3;
      // Above nominal with an iterative solver that stops short: its error
      // is the solver's, falling toward the scheme's own as dt shrinks; a
      // cause, neither a defect nor a virtue.
      const bool unconverged = c->nominal_order && o > *c->nominal_order + 0.3 && v.info &&
                               v.info->unconverged_solver.value_or(false);
      if (unconverged && (above.empty() || above.back() != v.full)) above.push_back(v.full);
      row.push_back(unconverged ? Cell(fmt::format("{:.2f} (solver)", o), Cell::Tone::kNote)
                                : Cell(fmt::format("{:.2f}", o),
                                       as_nominal ? Cell::Tone::kGood : Cell::Tone::kBad));
    }
    t.rows.push_back(std::move(row));
  }
  doc.table(
      "Observed order of convergence on every scenario (green: within 0.3 of nominal; red: "
      "another order; grey: above nominal because an iterative solver stops short)",
      std::move(t));
  if (!ladders.empty()) {
    doc.paragraph(
        fmt::format("Each order is fitted on the asymptotic range of the sweep's steps: {}.",
                    fmt::join(ladders, "; ")));
  }
  if (!above.empty()) {
    doc.paragraph(fmt::format(
        "{} converge{} faster than {} nominal order: {} iterative joint solver does not converge "
        "at coarse steps, so {} error there is the solver's, above the scheme's own, and it falls "
        "toward the scheme's as dt shrinks. A higher observed order here means a larger error at "
        "coarse steps, not a better scheme.",
        fmt::join(above, ", "), above.size() == 1 ? "s" : "", above.size() == 1 ? "its" : "their",
        above.size() == 1 ? "its" : "each one's", above.size() == 1 ? "its" : "their"));
  }
}

std::string busy_machine(const Report& r) {
  if (!r.bench) return "";
  // A variant that chooses its own steps costs more or less per step
  // depending on which part of the run its steps cover, and the columns
  // restart the run at different step counts: its columns need not agree.
  std::vector<ColumnDisagreement> d;
  std::set<std::string> adaptive;
  for (const ColumnDisagreement& c : column_disagreements(*r.bench)) {
    const auto v = std::find_if(r.variants.begin(), r.variants.end(),
                                [&](const VariantData& x) { return x.full == c.subject; });
    if (v != r.variants.end() && v->info && v->info->accuracy_controlled().value_or(false)) {
      adaptive.insert(c.subject);
    } else {
      d.push_back(c);
    }
  }
  const std::string left_out =
      adaptive.empty()
          ? ""
          : fmt::format(
                " Left out of this check: {}, which choose{} {} own steps, so that its cost per "
                "step depends on which part of the run a benchmark's steps cover, and the "
                "columns restart the run at different step counts.",
                fmt::join(adaptive, ", "), adaptive.size() == 1 ? "s" : "",
                adaptive.size() == 1 ? "its" : "their");
  if (d.empty()) {
    return adaptive.empty()
               ? ""
               : "The columns measured in one run agree within their spread." + left_out;
  }
  const ColumnDisagreement* worst = &d.front();
  for (const ColumnDisagreement& c : d) {
    if (c.excess > worst->excess) worst = &c;
  }
  auto load = [](const std::optional<std::array<double, 3>>& l) {
    return l ? fmt::format("{:.2f}", (*l)[0]) : std::string("not recorded");
  };
  return fmt::format(
             "The machine was busy while the benchmark ran: in {} pair{} of columns measured in "
             "one run, a part of a step timed above the whole beyond their spread (the most, {} "
             "at {} ns against {} at {} ns, {:.0f} % above); the 1-minute load average was {} at "
             "the start and {} at the end. Read its timings as rough.",
             d.size(), d.size() == 1 ? "" : "s", worst->part, sig(worst->part_ns, 4), worst->whole,
             sig(worst->whole_ns, 4), worst->excess * 100.0, load(r.bench->load_before),
             load(r.bench->load_after)) +
         left_out;
}

void timing_table(Document& doc, const Report& r) {
  Table t{{"variant", "step (ns, median)", "spread (interquartile, of the median)",
           "step + state readback (ns)", "engine's own step (ns)", "CPU s per simulated second",
           "sweep run, wall ns per step"},
          {}};
  auto spread = [](const BenchmarkTiming* b) {
    return b != nullptr && b->spread ? number(fmt::format("{:.1f} %", *b->spread * 100.0))
                                     : Cell("-");
  };
  for (const VariantData& v : r.variants) {
    const BenchmarkTiming* s = step_timing(r, v);
    const BenchmarkTiming* rb = r.bench->find("step_readback", v.full, r.scenario);
    const BenchmarkTiming* es = r.bench->find("engine_step", v.full, r.scenario);
    auto ns = [](const BenchmarkTiming* b) {
      return b == nullptr ? Cell("-")
                          : (std::isfinite(b->ns_per_step) ? number(sig(b->ns_per_step, 4))
                                                           : Cell(b->error, Cell::Tone::kBad));
    };
    const BenchmarkTiming* any = r.bench->find("step", v.full, r.scenario, r.dt);
    t.rows.push_back(
        {timed_name(r, v.full),
         s ? number(sig(s->ns_per_step, 4)) : (any ? ns(any) : Cell("no timing", Cell::Tone::kBad)),
         spread(s), ns(rb), ns(es), s ? number(sci(s->ns_per_step * 1e-9 / r.dt)) : Cell("-"),
         v.row ? number(sig(measured(*v.row, &Measured::ns_per_step), 4)) : Cell("-")});
  }
  for (const char* f : {"rk4", "semi-implicit-euler"}) {
    const BenchmarkTiming* b = r.bench->find("floor", f, r.scenario);
    if (b == nullptr) continue;
    t.rows.push_back({Cell(fmt::format("cost floor: core's {}", f), Cell::Tone::kNote),
                      number(sig(b->ns_per_step, 4)), spread(b), "-", "-",
                      number(sci(b->ns_per_step * 1e-9 / r.dt)), "-"});
  }
  doc.table(fmt::format("Time per step on {} at dt = {} s (Google Benchmark, the median over its "
                        "repetitions; the last column is the sweep's own wall clock, jobs "
                        "running in parallel, for comparison)",
                        r.scenario, dt_str(r.dt)),
            std::move(t));
  if (any_driver_timed(r)) doc.paragraph(kDriverNote);
  if (const std::string busy = busy_machine(r); !busy.empty()) doc.paragraph(busy);
}

void jobs_section(Document& doc, const Report& r) {
  doc.heading(2, "Every job", "jobs");
  doc.paragraph(status_counts(r.results.summary) +
                ". Every job that did not run to the end normally is listed; the whole matrix is "
                "in data/summary.csv.");
  Table t{{"engine:variant", "scenario", "dt (s)", "status", "message", "folder"}, {}};
  for (const SummaryRow& row : r.results.summary) {
    if (row.status == "ok") continue;
    t.rows.push_back({row.engine + ":" + row.variant, row.scenario, number(dt_str(row.dt)),
                      Cell(status_text(row), Cell::Tone::kBad),
                      Cell(row.message, Cell::Tone::kNote), row.folder});
  }
  if (t.rows.empty()) {
    doc.paragraph("Every job ran to the end.");
  } else {
    doc.table("The jobs that did not run to the end normally", std::move(t));
  }
}

}  // namespace modalbench::report
