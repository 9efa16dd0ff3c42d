#include "bench/report/data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <map>
#include <numbers>

#include <fmt/format.h>

#include "bench/report/plot.h"
#include "bench/sweep/convergence.h"
#include "core/error.h"
#include "scenarios/scenario.h"

namespace modalbench::report {

namespace fs = std::filesystem;

std::string scenario_label(const std::string& name) {
  return name == "paper" ? "paper (the paper's configuration)" : name;
}

double measured(const SummaryRow& row, double Measured::*field) {
  return row.measured ? (*row.measured).*field : kNaN;
}

double measured(const SummaryRow& row, std::optional<double> Measured::*field) {
  return row.measured ? ((*row.measured).*field).value_or(kNaN) : kNaN;
}

double measured(const SummaryRow& row, ModePair Measured::*field, std::size_t mode) {
  return row.measured ? ((*row.measured).*field)[mode] : kNaN;
}

std::string sci(double v) { return std::isfinite(v) ? fmt::format("{:.3e}", v) : "-"; }
std::string sig(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "-";
}
std::string dt_str(double dt) { return fmt::format("{:g}", dt); }

Cell number(std::string text) { return Cell(std::move(text), Cell::Tone::kNumber); }

const char* const kStatusWords[8] = {"ok",      "diverged",  "refused", "failed",
                                     "crashed", "timed_out", "damaged", "not_run"};

std::string status_text(const SummaryRow& row) {
  const std::string& s = row.status;
  if (s == "diverged") {
    return fmt::format("diverged at t = {} s", sig(measured(row, &Measured::diverged_at), 4));
  }
  if (s == "crashed") return "crashed (" + row.signal.value_or("") + ")";
  if (s == "timed_out") return "timed out";
  if (s == "not_run") return "not run";
  if (s == "damaged") return "damaged files";
  if (s == "truncated") return row.message;
  return s;
}

Cell status_cell(const VariantData& v) {
  if (v.row == nullptr) return Cell("not in the sweep", Cell::Tone::kBad);
  return Cell(status_text(*v.row), v.row->status == "ok" ? Cell::Tone::kPlain : Cell::Tone::kBad);
}

std::string status_counts(const std::vector<SummaryRow>& summary) {
  std::map<std::string, int> counts;
  for (const SummaryRow& row : summary) ++counts[row.status];
  std::vector<std::string> parts;
  for (const char* s : kStatusWords) {
    if (counts.count(s) != 0) parts.push_back(fmt::format("{} {}", counts[s], s));
  }
  for (const auto& [s, c] : counts) {
    if (std::find(std::begin(kStatusWords), std::end(kStatusWords), s) == std::end(kStatusWords)) {
      parts.push_back(fmt::format("{} {}", c, s));
    }
  }
  return fmt::format("{} jobs: {}", summary.size(), fmt::join(parts, ", "));
}

const ConvergenceRow* convergence_row(const Report& r, const VariantData& v,
                                      const std::string& scenario) {
  for (const ConvergenceRow& c : r.convergence) {
    if (c.of(v.engine, v.variant, scenario)) return &c;
  }
  return nullptr;
}

std::string order_text(const ConvergenceRow* c) {
  if (c == nullptr) return "-";
  if (c->step_control == "accuracy") return "accuracy-controlled: no order";
  if (!c->observed_order) return "too few steps in the asymptotic range";
  return fmt::format("order {:.2f}", *c->observed_order);
}

const BenchmarkTiming* step_timing(const Report& r, const VariantData& v) {
  if (!r.bench) return nullptr;
  const BenchmarkTiming* t = r.bench->find("step", v.full, r.scenario, r.dt);
  return t != nullptr && std::isfinite(t->ns_per_step) ? t : nullptr;
}

std::string timed_name(const Report& r, const std::string& full) {
  return r.bench && driver_timed(*r.bench, full) ? full + kDriverMark : full;
}

bool any_driver_timed(const Report& r) {
  return r.bench && std::any_of(r.variants.begin(), r.variants.end(), [&](const VariantData& v) {
           return driver_timed(*r.bench, v.full);
         });
}

std::vector<WorkPoint> work_points(const Report& r, const VariantData& v) {
  std::vector<WorkPoint> out;
  if (!r.bench) return out;
  for (const SummaryRow& row : r.results.summary) {
    if (row.engine != v.engine || row.variant != v.variant || row.scenario != r.scenario ||
        row.status != "ok") {
      continue;
    }
    // The work-precision table's point (bench/records/benchmark_results.h).
    const BenchmarkTiming* t =
        r.bench->find("step", fmt::format("{}:{}", row.engine, row.variant), row.scenario, row.dt);
    if (t == nullptr || !t->error.empty()) continue;
    const double cost = t->ns_per_step * 1e-9 / row.dt;
    const double err = measured(row, &Measured::rms_theta_vs_nonlinear);
    if (cost > 0.0 && err > 0.0) out.push_back({cost, err, row.dt, t->spread.value_or(kNaN)});
  }
  std::sort(out.begin(), out.end(),
            [](const WorkPoint& a, const WorkPoint& b) { return a.dt > b.dt; });
  return out;
}

namespace {

// The focus scenario's default dt: the built-in's, or the scenario file's
// the manifest names, or else the sweep's middle step.
double scenario_default_dt(const Report& r) {
  std::vector<std::string> candidates = {r.scenario};
  if (r.results.manifest) {
    const std::vector<std::string>& given = r.results.manifest->inputs.scenarios;
    candidates.insert(candidates.end(), given.begin(), given.end());
  }
  for (const std::string& c : candidates) {
    try {
      const Scenario s = find_scenario(c);
      if (s.name == r.scenario) return s.dt;
    } catch (const std::exception&) {
      // not this one
    }
  }
  return r.dts.empty() ? 0.0 : r.dts[r.dts.size() / 2];
}

// The sweep's scenarios and time steps, and the focus scenario and step.
void choose_focus(Report& r) {
  for (const SummaryRow& row : r.results.summary) {
    if (std::find(r.scenarios.begin(), r.scenarios.end(), row.scenario) == r.scenarios.end()) {
      r.scenarios.push_back(row.scenario);
    }
    if (std::find(r.dts.begin(), r.dts.end(), row.dt) == r.dts.end()) r.dts.push_back(row.dt);
  }
  std::sort(r.dts.begin(), r.dts.end());
  r.scenario = std::find(r.scenarios.begin(), r.scenarios.end(), "paper") != r.scenarios.end()
                   ? "paper"
                   : (r.scenarios.empty() ? "" : r.scenarios.front());
  r.default_dt = scenario_default_dt(r);
  r.dt = r.dts.empty() ? 0.0 : r.dts.front();
  for (double dt : r.dts) {
    if (std::abs(std::log(dt / r.default_dt)) < std::abs(std::log(r.dt / r.default_dt))) r.dt = dt;
  }
  if (!r.dts.empty() && r.dt != r.default_dt) {
    r.missing.push_back(fmt::format(
        "The scenario {}'s own time step, {} s, is not one of the sweep's: the per-variant "
        "figures and tables use the nearest, {} s.",
        r.scenario, dt_str(r.default_dt), dt_str(r.dt)));
  }
  if (r.results.manifest) r.trajectory_digits = r.results.manifest->inputs.trajectory_digits;
}

// Variants and engines in the summary's order; an external tool's (scored
// from its trajectory file) is marked as such in its name.
void list_variants(Report& r) {
  for (const SummaryRow& row : r.results.summary) {
    const std::string full = row.engine + ":" + row.variant + (row.external ? " (external)" : "");
    auto it = std::find_if(r.variants.begin(), r.variants.end(),
                           [&](const VariantData& v) { return v.full == full; });
    if (it == r.variants.end()) {
      VariantData v;
      v.engine = row.engine;
      v.variant = row.variant;
      v.full = full;
      v.external = row.external;
      v.tool_version = row.tool_version;
      v.id = fmt::format("v{:02}-{}", r.variants.size() + 1, file_id(v.engine + "-" + v.variant));
      const auto described = std::find_if(
          r.results.variants.begin(), r.results.variants.end(),
          [&](const VariantInfo& d) { return d.full_name() == row.engine + ":" + row.variant; });
      if (described != r.results.variants.end()) v.info = *described;
      r.variants.push_back(std::move(v));
      it = r.variants.end() - 1;
    }
    if (row.scenario == r.scenario && row.dt == r.dt) it->row = &row;
  }
  for (std::size_t i = 0; i < r.variants.size(); ++i) {
    VariantData& v = r.variants[i];
    const std::string engine_name =
        v.external ? fmt::format("{} (external, version {})", v.engine,
                                 v.tool_version.empty() ? "unknown" : v.tool_version)
                   : v.engine;
    auto e = std::find_if(r.engines.begin(), r.engines.end(),
                          [&](const EngineData& x) { return x.name == engine_name; });
    if (e == r.engines.end()) {
      r.engines.push_back(
          {engine_name, fmt::format("e{}-{}", r.engines.size() + 1, file_id(v.engine)), {}});
      e = r.engines.end() - 1;
    }
    v.index_in_engine = static_cast<int>(e->variants.size());
    e->variants.push_back(i);
  }
}

// Every job that did not end well, or did not run.
void note_unfinished_jobs(Report& r) {
  for (const SummaryRow& row : r.results.summary) {
    if (row.status == "not_run") {
      r.missing.push_back(fmt::format("{}:{} on {} at dt {} s did not run (folder {}).", row.engine,
                                      row.variant, row.scenario, dt_str(row.dt), row.folder));
    }
    if (row.status == "damaged") r.missing.push_back(row.message);
  }
}

// The jobs the per-variant figures and tables show, read.
void read_focus_jobs(Report& r) {
  for (VariantData& v : r.variants) {
    if (v.row == nullptr) {
      r.missing.push_back(fmt::format("{} has no job on {} at dt {} s in this sweep.", v.full,
                                      r.scenario, dt_str(r.dt)));
      continue;
    }
    v.status = v.row->status;
    if (v.status != "ok" && v.status != "diverged" && v.status != "truncated") continue;
    v.metrics = read_job_metrics(r.results, *v.row, r.missing);
    const fs::path traj = fs::path(r.results.dir) / v.row->folder / "trajectory.csv";
    try {
      v.trajectory = read_trajectory(traj.string());
    } catch (const InputError& e) {
      r.missing.push_back(e.what());
    }
    if (v.metrics && !r.have_parameters) {
      r.parameters = v.metrics->parameters;
      const InitialConditions& i = v.metrics->initial;
      r.initial = {i.theta0_deg * std::numbers::pi / 180.0, i.x0, i.thetadot0, i.xdot0};
      r.have_parameters = true;
    }
    if (v.metrics && !std::isfinite(r.theta_peak)) r.theta_peak = v.metrics->vs_nonlinear.peak[0];
  }
  if (!r.have_parameters) {
    // No job of the focus scenario could be read: a built-in's parameters.
    try {
      const Scenario s = find_scenario(r.scenario);
      r.parameters = s.parameters;
      r.initial = s.initial_state();
      r.have_parameters = true;
    } catch (const std::exception&) {
      r.missing.push_back(fmt::format(
          "No job of {} could be read: the mode-shape figure is left out.", r.scenario));
    }
  }
}

void collect_variants(Report& r) {
  choose_focus(r);
  list_variants(r);
  note_unfinished_jobs(r);
  read_focus_jobs(r);
  r.convergence = sweep::convergence_rows(r.results.summary, r.results.variants);
}

// What the timings lack, added to the report's list of what is missing.
void note_missing_timings(Report& r) {
  if (!r.bench) {
    r.missing.push_back(
        "No timing benchmark was given: the work-precision figure, the time-per-step figure, "
        "the time-per-step table and the ranking need one (build/bin/modalbench-bench "
        "--benchmark_out=bench.json --benchmark_out_format=json, then --bench bench.json; "
        "scripts/report.sh does both).");
    return;
  }
  // The benchmark times one scenario's dt ladder; what of it is missing.
  std::vector<std::string> untimed;
  for (const SummaryRow& row : r.results.summary) {
    if (row.scenario != r.scenario || row.status != "ok") continue;
    if (row.external) continue;  // another tool's: timed elsewhere, if at all
    const std::string full = row.engine + ":" + row.variant;
    const BenchmarkTiming* t = r.bench->find("step", full, r.scenario, row.dt);
    if (t == nullptr || !std::isfinite(t->ns_per_step)) {
      untimed.push_back(fmt::format("{} at dt {}", full, dt_str(row.dt)));
    }
  }
  if (!untimed.empty()) {
    r.missing.push_back(fmt::format(
        "No step timing in {} for {} job(s) of {}, left out of the work-precision figure and "
        "the ranking: {}.",
        r.bench->path, untimed.size(), r.scenario, fmt::join(untimed, ", ")));
  }
}

}  // namespace

Report collect(Results results, std::optional<BenchmarkResults> bench) {
  Report r;
  r.results = std::move(results);
  if (bench) {
    r.bench = std::move(bench);
    r.work = work_precision(to_json(r.results.summary), *r.bench);
  }
  collect_variants(r);
  note_missing_timings(r);
  if (r.bench) {
    std::vector<SummaryRow> rows;
    for (const SummaryRow& row : r.results.summary) {
      if (row.scenario == r.scenario) rows.push_back(row);
    }
    r.focus_costs = cost::cost_table(rows, r.results.variants, *r.bench, cost::kTargets,
                                     {{r.scenario, r.default_dt}});
  }
  return r;
}

}  // namespace modalbench::report
