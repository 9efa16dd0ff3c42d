// modalbench report: a sweep's results (and, optionally, modalbench-bench's
// timings) as one page of figures and tables, index.html and README.md, for
// every engine variant: the paper's Figures 6 to 10 for each, then the
// engines against each other. Every statement the report makes is computed
// from the numbers of the run it reads.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/cli/benchmark_results.h"
#include "bench/cli/build_info.h"
#include "bench/cli/commands.h"
#include "bench/cli/json.h"
#include "bench/cli/output_file.h"
#include "bench/cli/process.h"
#include "bench/cli/report_data.h"
#include "bench/cli/report_document.h"
#include "bench/cli/report_plot.h"
#include "bench/cli/sweep_results.h"
#include "core/error.h"
#include "core/modal.h"
#include "core/paper.h"
#include "engines/registry.h"
#include "scenarios/scenario.h"

namespace modalbench::cli {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- numbers as text -------------------------------------------------------

double num(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return kNaN;
  return j[key].get<double>();
}

double num_at(const Json& j, const char* key, std::size_t i) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_array() || j[key].size() <= i ||
      !j[key][i].is_number()) {
    return kNaN;
  }
  return j[key][i].get<double>();
}

std::string str(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return "";
  return j[key].get<std::string>();
}

// 3 significant digits in scientific notation; "-" for a missing value.
std::string sci(double v) { return std::isfinite(v) ? fmt::format("{:.3e}", v) : "-"; }
std::string sig(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "-";
}
std::string dt_str(double dt) { return fmt::format("{:g}", dt); }

Cell number(std::string text) { return Cell(std::move(text), Cell::Tone::kNumber); }

// ---- what the report is about ---------------------------------------------

// One engine variant of the sweep, with its job at the report's scenario and
// step, and what was read for it.
struct VariantData {
  std::string engine, variant, full;
  std::string id;  // file name part
  int index_in_engine = 0;
  std::optional<Variant> info;  // from the registry, when compiled in
  const Json* row = nullptr;    // the job at the focus scenario and dt, if in the sweep
  std::optional<Json> metrics;
  std::optional<TrajectoryTable> trajectory;
  std::string status = "absent";
};

struct EngineData {
  std::string name;
  std::string id;
  std::vector<std::size_t> variants;  // indices into Report::variants
};

// Colours: one per engine for the figures that compare engines; a
// qualitative palette for the variants of one engine.
const char* const kEngineColours[] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd",
                                      "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
const char* const kVariantColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                       "#8c564b", "#e377c2", "#7f7f7f", "#17becf", "#bcbd22"};
constexpr int kPointTypes[] = {7, 5, 9, 11, 13, 15, 1, 2, 3, 4};

struct Report {
  Results results;
  std::optional<BenchmarkResults> bench;
  std::optional<WorkPrecision> work;
  std::string scenario;                // the focus scenario
  double default_dt = 0.0;             // that scenario's own dt
  double dt = 0.0;                     // the sweep's step nearest it
  Json convergence;                    // convergence_rows(summary)
  std::vector<std::string> scenarios;  // of the sweep, in order
  std::vector<double> dts;             // of the sweep, ascending
  std::vector<VariantData> variants;
  std::vector<EngineData> engines;
  std::vector<std::string> missing;  // shown in "What is missing"
  Parameters parameters;             // of the focus scenario
  State initial;
  bool have_parameters = false;
  int trajectory_digits = 0;  // 0: exact
  double theta_peak = kNaN;   // of the nonlinear reference, focus scenario
};

const char* kStatusWords[] = {"ok",      "diverged",  "refused", "failed",
                              "crashed", "timed_out", "not_run"};

std::string status_text(const Json& row) {
  const std::string s = str(row, "status");
  if (s == "diverged") return fmt::format("diverged at t = {} s", sig(num(row, "diverged_at"), 4));
  if (s == "crashed") return "crashed (" + str(row, "signal") + ")";
  if (s == "timed_out") return "timed out";
  if (s == "not_run") return "not run";
  return s;
}

Cell status_cell(const VariantData& v) {
  if (v.row == nullptr) return Cell("not in the sweep", Cell::Tone::kBad);
  const std::string s = str(*v.row, "status");
  return Cell(status_text(*v.row), s == "ok" ? Cell::Tone::kPlain : Cell::Tone::kBad);
}

// The focus scenario's default dt: the built-in's, or the scenario file's
// the manifest names, or else the sweep's middle step.
double scenario_default_dt(const Report& r) {
  std::vector<std::string> candidates = {r.scenario};
  if (r.results.manifest) {
    const Json& in = (*r.results.manifest)["inputs"];
    if (in.contains("scenarios") && in["scenarios"].is_array()) {
      for (const Json& s : in["scenarios"]) {
        if (s.is_string()) candidates.push_back(s.get<std::string>());
      }
    }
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

void collect(Report& r) {
  const Json& summary = r.results.summary;
  for (const Json& row : summary) {
    const std::string s = row["scenario"].get<std::string>();
    if (std::find(r.scenarios.begin(), r.scenarios.end(), s) == r.scenarios.end()) {
      r.scenarios.push_back(s);
    }
    const double dt = row["dt"].get<double>();
    if (std::find(r.dts.begin(), r.dts.end(), dt) == r.dts.end()) r.dts.push_back(dt);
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
  if (r.results.manifest) {
    const Json& in = (*r.results.manifest)["inputs"];
    if (in.contains("trajectory_digits") && in["trajectory_digits"].is_number_integer()) {
      r.trajectory_digits = in["trajectory_digits"].get<int>();
    }
  }

  // Variants and engines in the summary's order.
  for (const Json& row : summary) {
    const std::string full =
        row["engine"].get<std::string>() + ":" + row["variant"].get<std::string>();
    auto it = std::find_if(r.variants.begin(), r.variants.end(),
                           [&](const VariantData& v) { return v.full == full; });
    if (it == r.variants.end()) {
      VariantData v;
      v.engine = row["engine"].get<std::string>();
      v.variant = row["variant"].get<std::string>();
      v.full = full;
      v.id = fmt::format("v{:02}-{}", r.variants.size() + 1, file_id(v.engine + "-" + v.variant));
      try {
        v.info = *find_variant(full).variant;
      } catch (const std::exception&) {
        // an engine this build does not have
      }
      r.variants.push_back(std::move(v));
      it = r.variants.end() - 1;
    }
    if (row["scenario"] == r.scenario && row["dt"].get<double>() == r.dt) it->row = &row;
  }
  for (std::size_t i = 0; i < r.variants.size(); ++i) {
    VariantData& v = r.variants[i];
    auto e = std::find_if(r.engines.begin(), r.engines.end(),
                          [&](const EngineData& x) { return x.name == v.engine; });
    if (e == r.engines.end()) {
      r.engines.push_back(
          {v.engine, fmt::format("e{}-{}", r.engines.size() + 1, file_id(v.engine)), {}});
      e = r.engines.end() - 1;
    }
    v.index_in_engine = static_cast<int>(e->variants.size());
    e->variants.push_back(i);
  }

  // Every job that did not end well, or did not run.
  for (const Json& row : summary) {
    const std::string s = str(row, "status");
    if (s == "not_run") {
      r.missing.push_back(fmt::format("{}:{} on {} at dt {} s did not run (folder {}).",
                                      str(row, "engine"), str(row, "variant"), str(row, "scenario"),
                                      dt_str(num(row, "dt")), str(row, "folder")));
    }
  }

  // The jobs the per-variant figures and tables show.
  for (VariantData& v : r.variants) {
    if (v.row == nullptr) {
      r.missing.push_back(fmt::format("{} has no job on {} at dt {} s in this sweep.", v.full,
                                      r.scenario, dt_str(r.dt)));
      continue;
    }
    v.status = str(*v.row, "status");
    if (v.status != "ok" && v.status != "diverged") continue;
    v.metrics = read_job_metrics(r.results, *v.row, r.missing);
    const fs::path traj = fs::path(r.results.dir) / str(*v.row, "folder") / "trajectory.csv";
    try {
      v.trajectory = read_trajectory(traj.string());
    } catch (const InputError& e) {
      r.missing.push_back(e.what());
    }
    if (v.metrics && !r.have_parameters) {
      r.parameters = metrics_parameters(*v.metrics);
      r.initial = metrics_initial_state(*v.metrics);
      r.have_parameters = true;
    }
    if (v.metrics && !std::isfinite(r.theta_peak)) {
      const Json e = (*v.metrics)["errors"].value("vs_nonlinear", Json::object());
      if (e.contains("reference_peak")) r.theta_peak = num(e["reference_peak"], "theta");
    }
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
  r.convergence = convergence_rows(summary);
}

// ---- figures -----------------------------------------------------------------

std::string trajectory_csv(const TrajectoryTable& t) {
  std::string out = std::string(kTrajectoryHeader) + "\n";
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    const State& q = t.engine[k];
    const State& e = t.reference[k];
    const State& l = t.linear[k];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_number(t.t[k]),
                       csv_number(q.theta), csv_number(q.x), csv_number(q.thetadot),
                       csv_number(q.xdot), csv_number(e.theta), csv_number(e.x),
                       csv_number(e.thetadot), csv_number(e.xdot), csv_number(l.theta),
                       csv_number(l.x), csv_number(l.thetadot), csv_number(l.xdot));
  }
  return out;
}

// |error| as a positive number for a log axis, or NaN (not drawn) at zero.
double positive(double v) { return v > 0.0 && std::isfinite(v) ? v : kNaN; }

// Per time: |theta - theta_ref|, |x - x_ref|, the eigen-solution's
// |theta_lin - theta_ref| and the relative energy drift |E - E0| / E0.
std::string error_csv(const TrajectoryTable& t, const Parameters& p, const State& s0) {
  const double e0 = energy(p, s0);
  std::string out = "t,theta_error,x_error,linear_theta_error,energy_drift\n";
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    const double drift = std::abs(energy(p, t.engine[k]) - e0) / (e0 != 0.0 ? std::abs(e0) : 1.0);
    out += fmt::format("{},{},{},{},{}\n", csv_number(t.t[k]),
                       csv_number(positive(std::abs(t.engine[k].theta - t.reference[k].theta))),
                       csv_number(positive(std::abs(t.engine[k].x - t.reference[k].x))),
                       csv_number(positive(std::abs(t.linear[k].theta - t.reference[k].theta))),
                       csv_number(positive(drift)));
  }
  return out;
}

double peak_of(const TrajectoryTable& t, int c) {
  double peak = 0.0;
  for (const State& s : t.reference) {
    const double v[4] = {s.theta, s.x, s.thetadot, s.xdot};
    peak = std::max(peak, std::abs(v[c]));
  }
  return peak;
}

// The paper's Figures 7 to 10 for one variant: four panels.
FigureRef paper_figure(Plotter& plot, const Report& r, const VariantData& v) {
  const std::string data = plot.data(v.id + "_trajectory.csv", trajectory_csv(*v.trajectory));
  const char* names[4] = {"theta", "x", "thetadot", "xdot"};
  const char* titles[4] = {"Pendulum angle theta(t) (paper Fig. 7)",
                           "Cart position x(t) (paper Fig. 8)",
                           "Pendulum angular velocity thetadot(t) (paper Fig. 9)",
                           "Cart velocity xdot(t) (paper Fig. 10)"};
  const char* units[4] = {"theta (rad)", "x (m)", "thetadot (rad/s)", "xdot (m/s)"};
  const bool diverged = v.status == "diverged";
  std::string body = fmt::format(
      "set multiplot layout 2,2 title {} noenhanced font ',13' margins 0.07,0.98,0.07,0.87 "
      "spacing 0.08,0.11\n"
      "set key at screen 0.5,0.925 center horizontal noenhanced font ',12' samplen 4 width 2\n"
      "set xlabel 'time t (s)'\n",
      gp_quote(fmt::format(
          "{} on {}, dt = {} s: the engine, the nonlinear reference and the "
          "eigen-solution{}",
          v.full, r.scenario, dt_str(r.dt),
          diverged ? fmt::format(" (DIVERGED at t = {} s)", sig(num(*v.row, "diverged_at"), 4))
                   : "")));
  for (int c = 0; c < 4; ++c) {
    // The references' range, so that a diverging engine leaves the axes readable.
    const double peak = peak_of(*v.trajectory, c);
    body += fmt::format(
        "set title {} noenhanced\nset ylabel {} noenhanced\nset yrange [{}:{}]\n"
        "plot '{}' using 't':'{}' with lines lw 2.2 lc rgb 'black' title {} noenhanced, \\\n"
        "     '' using 't':'{}_ref' with lines lw 1.6 dt 2 lc rgb '#1f4fd8' title 'nonlinear "
        "reference', \\\n"
        "     '' using 't':'{}_lin' with lines lw 1.3 dt 4 lc rgb '#d62728' title "
        "'eigen-solution (linear)'\n",
        gp_quote(titles[c]), gp_quote(units[c]), csv_number(-1.35 * peak), csv_number(1.35 * peak),
        data, names[c], gp_quote("engine: " + v.full), names[c], names[c]);
    if (c == 0) body += "unset key\n";  // one legend for the four panels
  }
  body += "unset multiplot\n";
  return plot.figure(
      v.id + "_paper", 1300, 900,
      fmt::format("{}: theta, x, thetadot and xdot against both models", v.full),
      fmt::format(
          "The paper's Figures 7 to 10 for {} on {} at dt = {} s: the engine (solid black), "
          "the nonlinear reference (dashed blue) and the eigen-solution of the linearised model "
          "(dash-dot red), as the paper draws its physical, nonlinear and linear models.{}",
          v.full, r.scenario, dt_str(r.dt),
          diverged ? " The run diverged; the axes keep the references' range." : ""),
      body, {data});
}

std::string rounding_note(const Report& r) {
  if (r.trajectory_digits == 0) return "";
  return fmt::format(
      " trajectory.csv keeps {} significant digits, so errors below about {} rad (the dotted "
      "line) are its rounding, not the engine's.",
      r.trajectory_digits, sci(0.5 * std::pow(10.0, 1 - r.trajectory_digits) * r.theta_peak));
}

// A figure of one engine's variants on a log axis, from each variant's
// error file: the error against the nonlinear reference, or the energy drift.
FigureRef engine_error_figure(Plotter& plot, const Report& r, const EngineData& e,
                              const std::map<std::size_t, std::string>& error_files,
                              bool energy_figure, std::vector<std::string>& left_out) {
  std::string plots;
  std::vector<std::string> files;
  std::vector<std::size_t> drawn;
  for (std::size_t i : e.variants) {
    const VariantData& v = r.variants[i];
    if (error_files.find(i) == error_files.end()) {
      left_out.push_back(fmt::format("{} ({})", v.full, v.row ? status_text(*v.row) : "absent"));
      continue;
    }
    drawn.push_back(i);
  }
  // Variants whose trajectories are the same to within round-off draw one
  // curve: the later one is dashed, so that the earlier shows through, and
  // the caption says so.
  std::vector<std::string> same;
  std::set<std::size_t> dashed;
  for (std::size_t a = 0; a < drawn.size(); ++a) {
    for (std::size_t b = a + 1; b < drawn.size(); ++b) {
      const TrajectoryTable& ta = *r.variants[drawn[a]].trajectory;
      const TrajectoryTable& tb = *r.variants[drawn[b]].trajectory;
      if (ta.t.size() != tb.t.size()) continue;
      double diff = 0.0, peak = 0.0;
      for (std::size_t k = 0; k < ta.t.size(); ++k) {
        diff = std::max(diff, std::abs(ta.engine[k].theta - tb.engine[k].theta));
        peak = std::max(peak, std::abs(ta.engine[k].theta));
      }
      if (diff <= 1e-9 * peak) {
        same.push_back(fmt::format("{} and {} ({})", r.variants[drawn[a]].variant,
                                   r.variants[drawn[b]].variant,
                                   diff == 0.0 ? std::string("identical")
                                               : fmt::format("theta within {} rad", sci(diff))));
        dashed.insert(drawn[b]);
      }
    }
  }
  for (std::size_t i : drawn) {
    const VariantData& v = r.variants[i];
    const std::string& file = error_files.at(i);
    plots += fmt::format(
        "{}'{}' using 't':'{}' with lines lw 2 {}lc rgb '{}' title {} noenhanced",
        plots.empty() ? "" : ", \\\n     ", file, energy_figure ? "energy_drift" : "theta_error",
        dashed.count(i) != 0 ? "dt (6,6) " : "", kVariantColours[v.index_in_engine % 10],
        gp_quote(v.variant + (v.status == "diverged" ? " (diverged)" : "") +
                 (dashed.count(i) != 0 ? " (dashed: coincides)" : "")));
    files.push_back(file);
  }
  if (energy_figure && !files.empty() && r.trajectory_digits > 0) {
    plots += fmt::format(
        ", \\\n     {} with lines lw 1 dt 3 lc rgb '#555555' title 'rounding of trajectory.csv'",
        csv_number(std::pow(10.0, 1 - r.trajectory_digits)));
  }
  if (!energy_figure && !files.empty()) {
    plots += fmt::format(
        ", \\\n     '{}' using 't':'linear_theta_error' with lines lw 1.2 dt 4 lc rgb '#999999' "
        "title 'eigen-solution (linearisation error)'",
        files.front());
    if (r.trajectory_digits > 0 && std::isfinite(r.theta_peak)) {
      plots += fmt::format(
          ", \\\n     {} with lines lw 1 dt 3 lc rgb '#555555' title 'rounding "
          "of trajectory.csv'",
          csv_number(0.5 * std::pow(10.0, 1 - r.trajectory_digits) * r.theta_peak));
    }
  }
  const std::string what = energy_figure ? "relative energy drift" : "theta error";
  const std::string title =
      fmt::format("{}: {} over time, {} at dt = {} s", e.name, what, r.scenario, dt_str(r.dt));
  std::string body = fmt::format(
      "set title {} noenhanced\nset logscale y\nset format y '10^{{%L}}'\n"
      "set xlabel 'time t (s)'\nset ylabel {} noenhanced\n"
      "set key outside right top Left reverse noenhanced\n",
      gp_quote(title),
      gp_quote(energy_figure ? "|E(t) - E(0)| / E(0) (relative)" : "|theta - theta_ref| (rad)"));
  body += plots.empty() ? "set label 1 'no variant of this engine ran' at graph 0.3,0.5\n"
                          "plot [0:1] [1:10] NaN notitle\n"
                        : "plot " + plots + "\n";
  std::string caption =
      energy_figure
          ? fmt::format(
                "|E(t) - E(0)| / E(0), with E = T + U on the engine's state, every "
                "variant of {}.{}",
                e.name,
                r.trajectory_digits > 0
                    ? fmt::format(" The energy is computed from trajectory.csv's {} significant "
                                  "digits, so a drift below about {} (the dotted line) is their "
                                  "rounding; the drift table uses every step at full precision.",
                                  r.trajectory_digits, sci(std::pow(10.0, 1 - r.trajectory_digits)))
                    : std::string())
          : fmt::format(
                "|theta_engine(t) - theta_reference(t)| for every variant of {}, with the "
                "eigen-solution's distance from the nonlinear reference (grey) for "
                "scale.{}",
                e.name, rounding_note(r));
  if (!same.empty()) {
    caption +=
        fmt::format(" Coinciding curves, drawn one over the other: {}.", fmt::join(same, "; "));
  }
  if (!left_out.empty()) {
    caption += fmt::format(" Not drawn: {}.", fmt::join(left_out, ", "));
  }
  return plot.figure(fmt::format("{}_{}", e.id, energy_figure ? "energy" : "error"), 1100, 560,
                     title, caption, body, files);
}

const Json* convergence_row(const Report& r, const VariantData& v, const std::string& scenario) {
  for (const Json& c : r.convergence) {
    if (c["engine"] == v.engine && c["variant"] == v.variant && c["scenario"] == scenario)
      return &c;
  }
  return nullptr;
}

std::string order_text(const Json* c) {
  if (c == nullptr) return "-";
  if (str(*c, "step_control") == "accuracy") return "accuracy-controlled: no order";
  const double o = num(*c, "observed_order");
  if (!std::isfinite(o)) return "too few steps in the asymptotic range";
  return fmt::format("order {:.2f}", o);
}

FigureRef convergence_figure(Plotter& plot, const Report& r, const EngineData& e) {
  std::string plots;
  std::vector<std::string> files, left_out;
  for (std::size_t i : e.variants) {
    const VariantData& v = r.variants[i];
    std::string csv = "dt,rms_theta_error\n";
    int points = 0;
    std::vector<std::string> bad;
    for (const Json& row : r.results.summary) {
      if (row["engine"] != v.engine || row["variant"] != v.variant || row["scenario"] != r.scenario)
        continue;
      const double err = num(row, "rms_theta_vs_nonlinear");
      if (str(row, "status") == "ok" && err > 0.0) {
        csv += fmt::format("{},{}\n", csv_number(num(row, "dt")), csv_number(err));
        ++points;
      } else {
        bad.push_back(fmt::format("dt {} {}", dt_str(num(row, "dt")), status_text(row)));
      }
    }
    if (!bad.empty()) left_out.push_back(fmt::format("{} ({})", v.full, fmt::join(bad, ", ")));
    if (points == 0) continue;
    const std::string file = plot.data(v.id + "_convergence.csv", csv);
    files.push_back(file);
    const Json* c = convergence_row(r, v, r.scenario);
    std::string nominal = v.info ? fmt::format(", nominal {}", v.info->order) : "";
    plots += fmt::format(
        "{}'{}' using 'dt':'rms_theta_error' with linespoints lw 1.6 pt {} ps 1.3 lc rgb '{}' "
        "title {} noenhanced",
        plots.empty() ? "" : ", \\\n     ", file, kPointTypes[v.index_in_engine % 10],
        kVariantColours[v.index_in_engine % 10],
        gp_quote(fmt::format("{}: {}{}", v.variant, order_text(c), nominal)));
  }
  const std::string title =
      fmt::format("{}: convergence, RMS theta error against dt on {}", e.name, r.scenario);
  std::string body = fmt::format(
      "set title {} noenhanced\nset logscale xy\nset format x '10^{{%L}}'\n"
      "set format y '10^{{%L}}'\nset xlabel 'time step dt (s)'\n"
      "set ylabel 'RMS theta error vs nonlinear reference (rad)'\n"
      "set key outside right top Left reverse noenhanced\n"
      "set xrange [{}:{}]\n",
      gp_quote(title), csv_number(r.dts.empty() ? 1e-4 : r.dts.front() / 1.5),
      csv_number(r.dts.empty() ? 1e-2 : r.dts.back() * 1.5));
  body += plots.empty() ? "set label 1 'no job of this engine ran to the end' at graph 0.3,0.5\n"
                          "plot [] [1:10] NaN notitle\n"
                        : "plot " + plots + "\n";
  std::string caption = fmt::format(
      "RMS error of theta against the nonlinear reference at each time step of the sweep, "
      "every variant of {} on {}. The legend gives the observed order: the least-squares slope "
      "over the steps in the asymptotic range (convergence.csv).",
      e.name, r.scenario);
  if (!left_out.empty()) caption += fmt::format(" Not drawn: {}.", fmt::join(left_out, "; "));
  return plot.figure(e.id + "_convergence", 1100, 600, title, caption, body, files);
}

// The paper's Figure 6: the system drawn in each mode shape.
FigureRef mode_figure(Plotter& plot, const Report& r, const ModalSolution& m) {
  const Parameters& p = r.parameters;
  const double amplitude = 20.0 * std::numbers::pi / 180.0;  // drawn exaggerated
  const double cart_rest = p.L * 0.9 + 0.25, half = 0.07;
  std::string body = fmt::format(
      "set multiplot layout 1,2 title {} noenhanced font ',13'\n"
      "set datafile nocolumnheaders\n"
      "set size ratio -1\nset xlabel 'horizontal position (m)'\nset ylabel 'height (m)'\n"
      "set key top right\n",
      gp_quote(
          fmt::format("Mode shapes of {} (paper Fig. 6), drawn at theta = +/-20 deg", r.scenario)));
  std::vector<std::string> files;
  for (int i = 0; i < 2; ++i) {
    // Three configurations (rest, +, -), each as line segments: the rod,
    // the spring and the cart's outline; then the bobs.
    std::string lines = "# x (m), z (m): rod, spring and cart outline of each configuration\n";
    std::string bobs = "# x (m), z (m): bob centre at rest, +shape, -shape\n";
    for (int s = 0; s < 3; ++s) {
      const double sign = s == 0 ? 0.0 : (s == 1 ? 1.0 : -1.0);
      const double th = sign * (m.shapes(0, i) != 0.0 ? amplitude : 0.0);
      const double x = sign * amplitude * (m.shapes(0, i) != 0.0 ? m.ratio(i) : 1.0);
      const double bx = p.L * std::sin(th), bz = -p.L * std::cos(th);
      const double px = p.a * std::sin(th), pz = -p.a * std::cos(th);
      const double cx = cart_rest + x, cz = -p.a;
      lines += fmt::format("0,0\n{},{}\n\n\n", bx, bz);
      lines += fmt::format("{},{}\n{},{}\n\n\n", px, pz, cx - half, cz);
      lines += fmt::format("{0},{1}\n{2},{1}\n{2},{3}\n{0},{3}\n{0},{1}\n\n\n", cx - half,
                           cz - 0.035, cx + half, cz + 0.035);
      bobs += fmt::format("{},{}\n", bx, bz);
    }
    const std::string lf = plot.data(fmt::format("mode{}_lines.csv", i + 1), lines);
    const std::string bf = plot.data(fmt::format("mode{}_bobs.csv", i + 1), bobs);
    files.push_back(lf);
    files.push_back(bf);
    const std::string shape = m.shapes(0, i) != 0.0
                                  ? fmt::format("x/theta = {:.4f} m/rad", m.ratio(i))
                                  : std::string("the cart alone");
    body += fmt::format(
        "set title {} noenhanced\n"
        "set xrange [-0.25:{}]\nset yrange [{}:0.08]\n"
        "set arrow 1 from -0.2,{} to {},{} nohead lc rgb '#888888' lw 1 dt 3\n"
        "set label 1 'pivot' at 0.03,0.03 font ',9' tc rgb '#555555'\n"
        "set label 2 'rail' at -0.19,{} font ',9' tc rgb '#555555'\n"
        "set label 3 'cart at rest' at {},{} center font ',9' tc rgb '#555555'\n"
        "set label 4 'spring' at {},{} center font ',9' tc rgb '#555555'\n"
        "plot for [k=0:2] '{}' index k using 1:2 with lines lw 3 lc rgb '#bbbbbb' "
        "notitle, \\\n"
        "     for [k=3:5] '{}' index k using 1:2 with lines lw 3 lc rgb '#1f4fd8' "
        "title (k==3 ? '+ mode shape' : ''), \\\n"
        "     for [k=6:8] '{}' index k using 1:2 with lines lw 3 lc rgb '#d62728' "
        "title (k==6 ? '- mode shape' : ''), \\\n"
        "     '{}' every ::0::0 using 1:2 with points pt 7 ps 3 lc rgb '#bbbbbb' title "
        "'at rest', \\\n"
        "     '' every ::1::1 using 1:2 with points pt 7 ps 3 lc rgb '#1f4fd8' notitle, \\\n"
        "     '' every ::2::2 using 1:2 with points pt 7 ps 3 lc rgb '#d62728' notitle\n",
        gp_quote(fmt::format("Mode {}: omega = {:.4f} rad/s (f = {:.4f} Hz), {}", i + 1, m.omega(i),
                             m.frequency_hz(i), shape)),
        cart_rest + 0.35, -p.L - 0.08, -p.a - 0.035, cart_rest + 0.3, -p.a - 0.035, -p.a - 0.06,
        cart_rest, -p.a + 0.065, 0.5 * (cart_rest - half), -p.a - 0.03, lf, lf, lf, bf);
  }
  body += "unset multiplot\n";
  return plot.figure(
      "modes", 1300, 470, fmt::format("Mode shapes of {} (paper Fig. 6)", r.scenario),
      fmt::format("The pendulum (pivot at the origin, bob as a disc) and the cart on its rail in "
                  "each mode of the eigen-solution, at theta = +20 deg (blue) and -20 deg (red) "
                  "with the cart displaced by x = (x/theta) theta; grey: at rest. The "
                  "angle is exaggerated for legibility; the spring's rest length is a drawing "
                  "choice (MODEL.md's horizontal spring has none)."),
      body, files);
}

// ---- timings -----------------------------------------------------------------

const BenchmarkTiming* step_timing(const Report& r, const VariantData& v) {
  if (!r.bench) return nullptr;
  const BenchmarkTiming* t = r.bench->find("step", v.full, r.scenario, r.dt);
  return t != nullptr && std::isfinite(t->ns_per_step) ? t : nullptr;
}

FigureRef time_figure(Plotter& plot, const Report& r) {
  std::string csv = "variant,ns_per_step,ns_min,ns_max,colour\n";
  std::vector<std::string> left_out;
  int bars = 0;
  bool spread = false;  // repetitions give a min to max
  for (const EngineData& e : r.engines) {
    for (std::size_t i : e.variants) {
      const VariantData& v = r.variants[i];
      const BenchmarkTiming* t = step_timing(r, v);
      if (t == nullptr) {
        const BenchmarkTiming* any = r.bench->find("step", v.full, r.scenario, r.dt);
        left_out.push_back(
            fmt::format("{} ({})", v.full, any && !any->error.empty() ? any->error : "no timing"));
        continue;
      }
      std::string label = v.full;
      std::replace(label.begin(), label.end(), ',', ' ');
      std::replace(label.begin(), label.end(), '"', '\'');
      const auto colour_index = static_cast<std::size_t>(&e - r.engines.data()) % 8;
      csv +=
          fmt::format("\"{}\",{},{},{},{}\n", label, csv_number(t->ns_per_step),
                      csv_number(t->ns_min), csv_number(t->ns_max),
                      std::stoi(std::string(kEngineColours[colour_index]).substr(1), nullptr, 16));
      ++bars;
      spread = spread || t->repetitions > 1;
    }
  }
  const std::string file = plot.data("time_per_step.csv", csv);
  std::string floors;
  std::vector<std::string> floor_text;
  const char* floor_names[2] = {"rk4", "semi-implicit-euler"};
  const char* floor_styles[2] = {"dt 2 lc rgb 'black'", "dt 3 lc rgb '#555555'"};
  for (int k = 0; k < 2; ++k) {
    const BenchmarkTiming* f = r.bench->find("floor", floor_names[k], r.scenario);
    if (f == nullptr || !std::isfinite(f->ns_per_step)) continue;
    floors += fmt::format(
        ", \\\n     {} with lines lw 2 {} title {}", csv_number(f->ns_per_step), floor_styles[k],
        gp_quote(fmt::format("floor: core's {} ({:.3g} ns)", floor_names[k], f->ns_per_step)));
    floor_text.push_back(fmt::format("{} {:.3g} ns", floor_names[k], f->ns_per_step));
  }
  const std::string title =
      fmt::format("Time per step of every variant, {} at dt = {} s", r.scenario, dt_str(r.dt));
  std::string body = fmt::format(
      "set title {} noenhanced\nset logscale y\nset format y '10^{{%L}}'\n"
      "set ylabel 'CPU time per step (ns)'\nset style fill solid 0.85 border -1\n"
      "set boxwidth 0.7\nset xtics rotate by -40 left noenhanced font ',10'\n"
      "set key outside below center horizontal noenhanced\nset xrange [-0.6:{}]\n",
      gp_quote(title), std::max(bars, 1) - 0.4);
  const std::string errorbars =
      spread ? ", \\\n     '' using 0:'ns_per_step':'ns_min':'ns_max' with yerrorbars lc rgb "
               "'black' pt 0 ps 0 title 'min to max over repetitions'"
             : "";
  body += bars == 0 ? "set label 1 'no step timing in the benchmark file' at graph 0.3,0.5\n"
                      "plot [0:1] [1:10] NaN notitle\n"
                    : fmt::format(
                          "plot '{}' using 0:'ns_per_step':'colour':xtic(1) with boxes lc "
                          "rgb variable notitle{}{}\n",
                          file, errorbars, floors);
  std::string caption = fmt::format(
      "{} of one step() (Google Benchmark, step/<variant>/{}), bars coloured by engine; the "
      "lines are the cost floor, core's own integrators on the same 4-state system ({}).",
      spread ? "Median CPU time over the repetitions" : "CPU time (one run each)", r.scenario,
      floor_text.empty() ? std::string("not in the benchmark file")
                         : fmt::format("{}", fmt::join(floor_text, ", ")));
  if (!left_out.empty()) caption += fmt::format(" Not drawn: {}.", fmt::join(left_out, ", "));
  return plot.figure("time_per_step", 1150, 680, title, caption, body, {file});
}

// The work-precision rows of one variant: (cost s/s, RMS theta error, dt), ok jobs only.
struct WorkPoint {
  double cost, error, dt;
};
std::vector<WorkPoint> work_points(const Report& r, const VariantData& v) {
  std::vector<WorkPoint> out;
  if (!r.work) return out;
  for (const Json& row : r.work->rows) {
    if (str(row, "engine") != v.engine || str(row, "variant") != v.variant ||
        str(row, "scenario") != r.scenario || str(row, "status") != "ok") {
      continue;
    }
    const double cost = num(row, "cpu_seconds_per_simulated_second");
    const double err = num(row, "rms_theta_vs_nonlinear");
    if (cost > 0.0 && err > 0.0) out.push_back({cost, err, num(row, "dt")});
  }
  std::sort(out.begin(), out.end(),
            [](const WorkPoint& a, const WorkPoint& b) { return a.dt > b.dt; });
  return out;
}

FigureRef work_figure(Plotter& plot, const Report& r) {
  std::string plots;
  std::vector<std::string> files, left_out;
  for (std::size_t ei = 0; ei < r.engines.size(); ++ei) {
    for (std::size_t i : r.engines[ei].variants) {
      const VariantData& v = r.variants[i];
      const std::vector<WorkPoint> p = work_points(r, v);
      if (p.empty()) {
        left_out.push_back(v.full);
        continue;
      }
      std::string csv = "cost_s_per_s,rms_theta_error,dt\n";
      for (const WorkPoint& w : p) {
        csv += fmt::format("{},{},{}\n", csv_number(w.cost), csv_number(w.error), csv_number(w.dt));
      }
      const std::string file = plot.data(v.id + "_work_precision.csv", csv);
      files.push_back(file);
      plots += fmt::format(
          "{}'{}' using 'cost_s_per_s':'rms_theta_error' with linespoints lw 1.5 pt {} ps 1.3 "
          "lc rgb '{}' title {} noenhanced",
          plots.empty() ? "" : ", \\\n     ", file, kPointTypes[v.index_in_engine % 10],
          kEngineColours[ei % 8], gp_quote(v.full));
    }
  }
  const std::string title = fmt::format("Work-precision on {}: error against cost", r.scenario);
  std::string body = fmt::format(
      "set title {} noenhanced\nset logscale xy\nset format x '10^{{%L}}'\n"
      "set format y '10^{{%L}}'\n"
      "set xlabel 'cost: CPU time per simulated second (s/s), from the benchmark'\n"
      "set ylabel 'RMS theta error vs nonlinear reference (rad)'\n"
      "set key outside right top Left reverse noenhanced font ',10'\n",
      gp_quote(title));
  body += plots.empty() ? "set label 1 'no variant has both a timing and an accuracy' at graph "
                          "0.2,0.5\nplot [1e-4:1] [1:10] NaN notitle\n"
                        : "plot " + plots + "\n";
  std::string caption = fmt::format(
      "Each point is one time step of the sweep on {}: its RMS theta error (sweep) against the "
      "benchmark's median CPU time per step divided by dt, the CPU time one simulated second "
      "costs; colours are engines, markers variants. Down and to the left is better.",
      r.scenario);
  if (!left_out.empty()) {
    caption += fmt::format(" Not drawn (no job that ran to the end with a timing): {}.",
                           fmt::join(left_out, ", "));
  }
  return plot.figure("work_precision", 1250, 700, title, caption, body, files);
}

// ---- the ranking -------------------------------------------------------------

struct Best {
  double value = kNaN;  // cost (s/s) or error (rad)
  std::string variant;
  double dt = kNaN;
};

struct Ranking {
  std::vector<double> targets;  // error, rad
  std::vector<double> budgets;  // cost, s/s
  // [engine][criterion]
  std::vector<std::vector<Best>> fastest, most_accurate;
  std::vector<double> mean_place;
  std::vector<std::size_t> order;  // engines, best first
};

Ranking rank_engines(const Report& r) {
  Ranking k;
  double lo_cost = INFINITY, hi_cost = 0.0, lo_err = INFINITY, hi_err = 0.0;
  for (const VariantData& v : r.variants) {
    for (const WorkPoint& w : work_points(r, v)) {
      lo_cost = std::min(lo_cost, w.cost);
      hi_cost = std::max(hi_cost, w.cost);
      lo_err = std::min(lo_err, w.error);
      hi_err = std::max(hi_err, w.error);
    }
  }
  if (!(hi_cost > 0.0)) return k;
  // Accuracy targets: decades of the peak theta from 1e-2 down to the best
  // reached; cost budgets: the decades the measured costs span.
  const double peak = std::isfinite(r.theta_peak) ? r.theta_peak : 1.0;
  for (int d = 2; d <= 12 && k.targets.size() < 4; d += 2) {
    const double t = peak * std::pow(10.0, -d);
    if (t >= lo_err) k.targets.push_back(t);
  }
  for (double b = std::pow(10.0, std::ceil(std::log10(lo_cost)));
       b <= hi_cost * 10.0 && k.budgets.size() < 4; b *= 10.0) {
    k.budgets.push_back(b);
  }
  const std::size_t n = r.engines.size();
  k.fastest.assign(n, std::vector<Best>(k.targets.size()));
  k.most_accurate.assign(n, std::vector<Best>(k.budgets.size()));
  for (std::size_t e = 0; e < n; ++e) {
    for (std::size_t i : r.engines[e].variants) {
      const VariantData& v = r.variants[i];
      for (const WorkPoint& w : work_points(r, v)) {
        for (std::size_t t = 0; t < k.targets.size(); ++t) {
          Best& b = k.fastest[e][t];
          if (w.error <= k.targets[t] && !(w.cost >= b.value)) b = {w.cost, v.variant, w.dt};
        }
        for (std::size_t t = 0; t < k.budgets.size(); ++t) {
          Best& b = k.most_accurate[e][t];
          if (w.cost <= k.budgets[t] && !(w.error >= b.value)) b = {w.error, v.variant, w.dt};
        }
      }
    }
  }
  // Each criterion places the engines 1, 2, ...; one that cannot meet it
  // places after all that can. The overall rank is by the mean place.
  k.mean_place.assign(n, 0.0);
  const std::size_t criteria = k.targets.size() + k.budgets.size();
  auto place = [&](const std::vector<std::vector<Best>>& table, std::size_t c) {
    for (std::size_t e = 0; e < n; ++e) {
      std::size_t better = 0;
      for (std::size_t o = 0; o < n; ++o) {
        const double mine = table[e][c].value, theirs = table[o][c].value;
        if (std::isfinite(theirs) && (!std::isfinite(mine) || theirs < mine)) ++better;
      }
      k.mean_place[e] += static_cast<double>(better + 1) / static_cast<double>(criteria);
    }
  };
  for (std::size_t c = 0; c < k.targets.size(); ++c) place(k.fastest, c);
  for (std::size_t c = 0; c < k.budgets.size(); ++c) place(k.most_accurate, c);
  for (std::size_t e = 0; e < n; ++e) k.order.push_back(e);
  std::stable_sort(k.order.begin(), k.order.end(),
                   [&](std::size_t a, std::size_t b) { return k.mean_place[a] < k.mean_place[b]; });
  return k;
}

// ---- the document --------------------------------------------------------------

std::string status_counts(const Json& summary) {
  std::map<std::string, int> counts;
  for (const Json& row : summary) ++counts[str(row, "status")];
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

void about_section(Document& doc, const Report& r, const std::string& bench_path) {
  doc.heading(2, "The run", "run");
  Table t{{"what", "value"}, {}};
  t.rows.push_back({"results folder", r.results.dir});
  if (r.results.manifest) {
    const Json& m = *r.results.manifest;
    t.rows.push_back({"sweep date", str(m, "date")});
    t.rows.push_back({"modalbench", fmt::format("{} (commit {})", str(m, "modalbench_version"),
                                                str(m, "git_commit"))});
    t.rows.push_back(
        {"compiler and flags",
         fmt::format("{}, {} {}", str(m, "compiler"), str(m, "build_type"), str(m, "cxx_flags"))});
    t.rows.push_back({"CPU", str(m, "cpu")});
    const Json& in = m["inputs"];
    if (in.contains("duration") && in["duration"].is_number()) {
      t.rows.push_back({"simulated time of every job", fmt::format("{} s", num(in, "duration"))});
    } else {
      t.rows.push_back({"simulated time of every job", "each scenario's own"});
    }
  }
  std::vector<std::string> dts;
  for (double d : r.dts) dts.push_back(dt_str(d));
  t.rows.push_back({"jobs", status_counts(r.results.summary)});
  t.rows.push_back({"engines and variants",
                    fmt::format("{} engines, {} variants", r.engines.size(), r.variants.size())});
  t.rows.push_back({"scenarios", fmt::format("{}", fmt::join(r.scenarios, ", "))});
  t.rows.push_back({"time steps (s)", fmt::format("{}", fmt::join(dts, ", "))});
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
  for (const Json& row : r.results.summary) {
    if (str(row, "scenario") != r.scenario || str(row, "status") != "ok") continue;
    const std::string full = str(row, "engine") + ":" + str(row, "variant");
    const BenchmarkTiming* t = r.bench->find("step", full, r.scenario, num(row, "dt"));
    if (t == nullptr || !std::isfinite(t->ns_per_step)) {
      untimed.push_back(fmt::format("{} at dt {}", full, dt_str(num(row, "dt"))));
    }
  }
  if (!untimed.empty()) {
    r.missing.push_back(fmt::format(
        "No step timing in {} for {} job(s) of {}, left out of the work-precision figure and "
        "the ranking: {}.",
        r.bench->path, untimed.size(), r.scenario, fmt::join(untimed, ", ")));
  }
}

void missing_section(Document& doc, const Report& r) {
  doc.heading(2, "What is missing", "missing");
  std::vector<std::string> items;
  for (const std::string& p : r.results.problems) items.push_back(p);
  for (const std::string& p : r.missing) items.push_back(p);
  if (items.empty()) {
    doc.paragraph(
        fmt::format("Nothing: every job of the sweep ran, every file it wrote was "
                    "read, and the timings cover the figures ({}).",
                    status_counts(r.results.summary)));
  } else {
    doc.list(std::move(items));
  }
}

void findings_section(Document& doc, const Report& r, const Ranking& k) {
  doc.heading(2, "Findings", "findings");
  doc.paragraph(
      fmt::format("Computed from this run's numbers, on {} at dt = {} s unless said otherwise.",
                  r.scenario, dt_str(r.dt)));
  std::vector<std::string> items;
  // Accuracy.
  const VariantData* best = nullptr;
  const VariantData* worst = nullptr;
  for (const VariantData& v : r.variants) {
    if (v.row == nullptr || v.status != "ok") continue;
    const double e = num(*v.row, "rms_theta_vs_nonlinear");
    if (!std::isfinite(e)) continue;
    if (best == nullptr || e < num(*best->row, "rms_theta_vs_nonlinear")) best = &v;
    if (worst == nullptr || e > num(*worst->row, "rms_theta_vs_nonlinear")) worst = &v;
  }
  if (best != nullptr) {
    items.push_back(fmt::format(
        "Most accurate: {}, RMS theta error {} rad against the nonlinear reference ({} of the "
        "peak); least accurate of those that ran to the end: {}, {} rad ({} of the peak).",
        best->full, sci(num(*best->row, "rms_theta_vs_nonlinear")),
        sci(num(*best->row, "rms_theta_vs_nonlinear_normalized")), worst->full,
        sci(num(*worst->row, "rms_theta_vs_nonlinear")),
        sci(num(*worst->row, "rms_theta_vs_nonlinear_normalized"))));
    // The linearisation error, from the best variant's error against the
    // eigen-solution (the engine is far closer to the nonlinear model).
    items.push_back(fmt::format(
        "The eigen-solution (the linearised model) is {} rad RMS in theta from the best engine "
        "run and so from the nonlinear model: at {} deg that is the linearisation error, the "
        "paper's 'small differences' between its linear and nonlinear curves; every variant "
        "with a smaller error than this is closer to the nonlinear model than the linear model "
        "is.",
        sci(num(*best->row, "rms_theta_vs_linear")),
        r.have_parameters ? sig(r.initial.theta * 180.0 / std::numbers::pi, 3) : "-"));
  }
  // Orders.
  std::vector<std::string> as_nominal, below, no_order;
  for (const VariantData& v : r.variants) {
    const Json* c = convergence_row(r, v, r.scenario);
    if (c == nullptr) continue;
    const double o = num(*c, "observed_order");
    const double nominal = num(*c, "nominal_order");
    if (!std::isfinite(o) || !std::isfinite(nominal)) {
      no_order.push_back(fmt::format("{} ({})", v.full, order_text(c)));
    } else if (std::abs(o - nominal) <= 0.3) {
      as_nominal.push_back(fmt::format("{} {:.2f}", v.full, o));
    } else {
      below.push_back(fmt::format("{} {:.2f} (nominal {})", v.full, o, nominal));
    }
  }
  if (!as_nominal.empty()) {
    items.push_back(fmt::format("Converge at their nominal order (within 0.3): {}.",
                                fmt::join(as_nominal, ", ")));
  }
  if (!below.empty()) {
    items.push_back(
        fmt::format("Converge at another order than nominal: {}.", fmt::join(below, ", ")));
  }
  if (!no_order.empty()) {
    items.push_back(fmt::format("No observed order: {}.", fmt::join(no_order, ", ")));
  }
  // Energy.
  std::vector<std::string> drifting;
  const VariantData* steadiest = nullptr;
  for (const VariantData& v : r.variants) {
    if (v.row == nullptr || v.status != "ok") continue;
    const double f = num(*v.row, "energy_drift_final");
    const double m = num(*v.row, "energy_drift_max_abs");
    if (!std::isfinite(m)) continue;
    if (steadiest == nullptr || m < num(*steadiest->row, "energy_drift_max_abs")) steadiest = &v;
    // A drift is a trend: the final value near the largest, not an oscillation around 0.
    if (std::abs(f) > 1e-3 && std::abs(f) > 0.5 * m) {
      drifting.push_back(fmt::format("{} ({} after {} s: {} energy)", v.full, sci(f),
                                     sig(num(*v.row, "steps") * num(*v.row, "dt"), 4),
                                     f < 0 ? "loses" : "gains"));
    }
  }
  if (!drifting.empty()) {
    items.push_back(fmt::format("Energy drifts by more than 1e-3 of E(0), steadily: {}.",
                                fmt::join(drifting, ", ")));
  }
  if (steadiest != nullptr) {
    items.push_back(fmt::format("Best energy behaviour: {}, largest |E - E(0)| / E(0) = {}.",
                                steadiest->full,
                                sci(num(*steadiest->row, "energy_drift_max_abs"))));
  }
  // Failures.
  std::vector<std::string> bad;
  for (const Json& row : r.results.summary) {
    const std::string s = str(row, "status");
    if (s == "diverged" || s == "crashed" || s == "timed_out" || s == "failed") {
      bad.push_back(fmt::format("{}:{} on {} at dt {} ({})", str(row, "engine"),
                                str(row, "variant"), str(row, "scenario"), dt_str(num(row, "dt")),
                                status_text(row)));
    }
  }
  if (!bad.empty()) {
    items.push_back(fmt::format("{} jobs did not finish normally (all scenarios): {}.", bad.size(),
                                fmt::join(bad, "; ")));
  }
  // Cost.
  if (r.bench) {
    const VariantData* fastest = nullptr;
    for (const VariantData& v : r.variants) {
      const BenchmarkTiming* t = step_timing(r, v);
      if (t != nullptr &&
          (fastest == nullptr || t->ns_per_step < step_timing(r, *fastest)->ns_per_step)) {
        fastest = &v;
      }
    }
    const BenchmarkTiming* floor = r.bench->find("floor", "semi-implicit-euler", r.scenario);
    if (fastest != nullptr) {
      const double ns = step_timing(r, *fastest)->ns_per_step;
      items.push_back(fmt::format(
          "Cheapest step: {}, {:.3g} ns{}.", fastest->full, ns,
          floor != nullptr && std::isfinite(floor->ns_per_step)
              ? fmt::format(", {:.3g} times core's own semi-implicit Euler step ({:.3g} ns)",
                            ns / floor->ns_per_step, floor->ns_per_step)
              : ""));
    }
  }
  if (!k.order.empty()) {
    std::vector<std::string> places;
    for (std::size_t e : k.order) {
      places.push_back(fmt::format("{} (mean place {:.2f})", r.engines[e].name, k.mean_place[e]));
    }
    items.push_back(
        fmt::format("Ranking on this problem (see Ranking): {}.", fmt::join(places, ", ")));
  }
  doc.list(std::move(items));
}

void eigen_section(Document& doc, Plotter& plot, const Report& r) {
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
      "The paper's printed values (section 4) beside the eigen-solution, errata of "
      "MODEL.md flagged",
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
  doc.figure(mode_figure(plot, r, m));
}

std::string rel(double a, double b) {
  return std::isfinite(a) && std::isfinite(b) && b != 0.0 ? sci((a - b) / b) : "-";
}

void tables_section(Document& doc, const Report& r) {
  doc.heading(2, "Natural frequencies", "frequencies");
  doc.paragraph(
      "Measured by projecting each trajectory onto the modal coordinates and fitting damped "
      "sinusoids (MODEL.md); the same estimator on the nonlinear reference gives the "
      "nonlinear system's own frequencies at this amplitude, which differ from the "
      "eigen-solution's by the linearisation. The growth rate is the numerical damping "
      "(negative) or excitation (positive) of each mode.");
  Table f{{"variant", "status", "omega 1 measured (rad/s)", "omega 1 reference", "omega 1 eigen",
           "rel. to reference", "omega 2 measured (rad/s)", "omega 2 reference", "omega 2 eigen",
           "rel. to reference", "growth 1 (1/s)", "growth 2 (1/s)"},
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
    const Json& m = *v.metrics;
    const double w1 = num_at(m, "measured_omega_rad_s", 0),
                 w2 = num_at(m, "measured_omega_rad_s", 1);
    const double r1 = num_at(m, "reference_omega_rad_s", 0),
                 r2 = num_at(m, "reference_omega_rad_s", 1);
    f.rows.push_back(
        {v.full, status_cell(v), number(sig(w1, 9)), number(sig(r1, 9)),
         number(sig(num_at(m, "omega_rad_s", 0), 9)), number(rel(w1, r1)), number(sig(w2, 9)),
         number(sig(r2, 9)), number(sig(num_at(m, "omega_rad_s", 1), 9)), number(rel(w2, r2)),
         number(sci(num_at(m, "modal_damping", 0))), number(sci(num_at(m, "modal_damping", 1)))});
    const Json n = m["errors"].value("vs_nonlinear", Json::object());
    const Json l = m["errors"].value("vs_linear", Json::object());
    auto c = [](const Json& j, const char* group, const char* coord) {
      return j.contains(group) ? num(j[group], coord) : kNaN;
    };
    e.rows.push_back({v.full, status_cell(v), number(sci(c(n, "rms", "theta"))),
                      number(sci(c(n, "rms_normalized", "theta"))),
                      number(sci(c(n, "max", "theta"))), number(sci(c(n, "rms", "x"))),
                      number(sci(c(n, "rms", "thetadot"))), number(sci(c(n, "rms", "xdot"))),
                      number(sci(c(l, "rms", "theta")))});
    const Json& ed = m.contains("energy_drift") ? m["energy_drift"] : Json::object();
    const Json& cd = m.contains("constraint_drift") ? m["constraint_drift"] : Json();
    const bool has_cd = cd.is_object();
    d.rows.push_back({v.full, status_cell(v), number(sci(num(ed, "final"))),
                      number(sci(num(ed, "max_abs"))),
                      has_cd ? number(sci(num(cd, "pivot_max_abs")))
                             : Cell("none: reduced coordinates", Cell::Tone::kNote),
                      has_cd ? number(sci(num(cd, "rail_max_abs")))
                             : Cell("none: reduced coordinates", Cell::Tone::kNote)});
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
  for (const VariantData& v : r.variants) {
    std::vector<Cell> row = {v.full, v.info ? number(std::to_string(v.info->order)) : Cell("-")};
    for (const std::string& s : r.scenarios) {
      const Json* c = convergence_row(r, v, s);
      if (c == nullptr) {
        row.push_back("-");
        continue;
      }
      const double o = num(*c, "observed_order"), nominal = num(*c, "nominal_order");
      if (!std::isfinite(o)) {
        row.push_back(Cell(str(*c, "step_control") == "accuracy" ? "accuracy-controlled" : "no fit",
                           Cell::Tone::kNote));
        continue;
      }
      const std::string text =
          fmt::format("{:.2f} ({} steps, dt {} to {})", o, static_cast<int>(num(*c, "points")),
                      dt_str(num(*c, "dt_max")), dt_str(num(*c, "dt_min")));
      const bool good = std::isfinite(nominal) && std::abs(o - nominal) <= 0.3;
      row.push_back(Cell(text, good ? Cell::Tone::kGood : Cell::Tone::kBad));
    }
    t.rows.push_back(std::move(row));
  }
  doc.table("Observed order of convergence on every scenario (green: within 0.3 of nominal)",
            std::move(t));
}

void timing_table(Document& doc, const Report& r) {
  Table t{{"variant", "step (ns)", "min to max over repetitions (ns)", "step + state readback (ns)",
           "engine's own step (ns)", "CPU s per simulated second", "sweep run, wall ns per step"},
          {}};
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
        {v.full,
         s ? number(sig(s->ns_per_step, 4)) : (any ? ns(any) : Cell("no timing", Cell::Tone::kBad)),
         s && s->repetitions > 1
             ? number(fmt::format("{} to {}", sig(s->ns_min, 4), sig(s->ns_max, 4)))
             : Cell("-"),
         ns(rb), ns(es), s ? number(sci(s->ns_per_step * 1e-9 / r.dt)) : Cell("-"),
         v.row ? number(sig(num(*v.row, "ns_per_step"), 4)) : Cell("-")});
  }
  for (const char* f : {"rk4", "semi-implicit-euler"}) {
    const BenchmarkTiming* b = r.bench->find("floor", f, r.scenario);
    if (b == nullptr) continue;
    t.rows.push_back({Cell(fmt::format("cost floor: core's {}", f), Cell::Tone::kNote),
                      number(sig(b->ns_per_step, 4)),
                      b->repetitions > 1
                          ? number(fmt::format("{} to {}", sig(b->ns_min, 4), sig(b->ns_max, 4)))
                          : Cell("-"),
                      "-", "-", number(sci(b->ns_per_step * 1e-9 / r.dt)), "-"});
  }
  doc.table(fmt::format("Time per step on {} at dt = {} s (Google Benchmark; the last column is "
                        "the sweep's own wall clock, jobs running in parallel, for comparison)",
                        r.scenario, dt_str(r.dt)),
            std::move(t));
}

void ranking_section(Document& doc, const Report& r, const Ranking& k) {
  doc.heading(2, "Ranking", "ranking");
  if (k.order.empty()) {
    doc.paragraph("No ranking: it needs jobs that ran to the end with a step timing each.");
    return;
  }
  doc.paragraph(fmt::format(
      "On {}, from the work-precision points (each variant at each dt of the sweep): for each "
      "accuracy, the engine whose cheapest variant reaches it; for each cost budget, the engine "
      "whose variant within it is the most accurate. Each criterion places the engines 1, 2, "
      "...; one that cannot meet a criterion places after every one that can. Engines are "
      "ranked by their mean place. Only the measured steps count: an engine may do better at a "
      "dt the sweep did not try.",
      r.scenario));
  Table t{{"place", "engine", "mean place"}, {}};
  for (double target : k.targets) {
    t.header.push_back(
        fmt::format("fastest to RMS theta <= {} rad ({} of peak)", sci(target),
                    std::isfinite(r.theta_peak) ? sig(target / r.theta_peak, 2) : "-"));
  }
  for (double budget : k.budgets) {
    t.header.push_back(fmt::format("most accurate within {} s per simulated s", sig(budget, 2)));
  }
  auto winner = [&](const std::vector<std::vector<Best>>& table, std::size_t c) {
    double best = INFINITY;
    for (const auto& e : table) best = std::min(best, e[c].value);
    return best;
  };
  std::vector<std::string> reasons;
  for (std::size_t place = 0; place < k.order.size(); ++place) {
    const std::size_t e = k.order[place];
    std::vector<Cell> row = {number(std::to_string(place + 1)), r.engines[e].name,
                             number(fmt::format("{:.2f}", k.mean_place[e]))};
    // Each criterion in a few words: first, or how far behind the first.
    std::vector<std::string> why;
    for (std::size_t c = 0; c < k.targets.size(); ++c) {
      const Best& b = k.fastest[e][c];
      if (!std::isfinite(b.value)) {
        row.push_back(Cell("does not reach it", Cell::Tone::kNote));
        why.push_back(fmt::format("does not reach {} rad", sci(k.targets[c])));
        continue;
      }
      const double best = winner(k.fastest, c);
      row.push_back(Cell(fmt::format("{} s/s ({}, dt {})", sci(b.value), b.variant, dt_str(b.dt)),
                         b.value == best ? Cell::Tone::kGood : Cell::Tone::kNumber));
      why.push_back(b.value == best ? fmt::format("fastest to {} rad ({} at dt {} s)",
                                                  sci(k.targets[c]), b.variant, dt_str(b.dt))
                                    : fmt::format("{:.3g} times the fastest's cost to reach {} rad",
                                                  b.value / best, sci(k.targets[c])));
    }
    for (std::size_t c = 0; c < k.budgets.size(); ++c) {
      const Best& b = k.most_accurate[e][c];
      if (!std::isfinite(b.value)) {
        row.push_back(Cell("nothing this cheap", Cell::Tone::kNote));
        why.push_back(fmt::format("nothing within {} s/s", sig(k.budgets[c], 2)));
        continue;
      }
      const double best = winner(k.most_accurate, c);
      row.push_back(Cell(fmt::format("{} rad ({}, dt {})", sci(b.value), b.variant, dt_str(b.dt)),
                         b.value == best ? Cell::Tone::kGood : Cell::Tone::kNumber));
      why.push_back(b.value == best ? fmt::format("most accurate within {} s/s ({} at dt {} s)",
                                                  sig(k.budgets[c], 2), b.variant, dt_str(b.dt))
                                    : fmt::format("{:.3g} times the best error within {} s/s",
                                                  b.value / best, sig(k.budgets[c], 2)));
    }
    t.rows.push_back(std::move(row));
    reasons.push_back(
        fmt::format("Place {}, {}: {}.", place + 1, r.engines[e].name, fmt::join(why, "; ")));
  }
  // One column per engine, best first: the criteria are rows.
  Table by_engine{{"criterion"}, {}};
  for (std::size_t place = 0; place < k.order.size(); ++place) {
    by_engine.header.push_back(fmt::format("{}. {}", place + 1, r.engines[k.order[place]].name));
  }
  for (std::size_t c = 2; c < t.header.size(); ++c) {
    std::vector<Cell> row = {Cell(t.header[c])};
    for (const auto& engine_row : t.rows) row.push_back(engine_row[c]);
    by_engine.rows.push_back(std::move(row));
  }
  doc.table(fmt::format("Engines ranked on {} (green: first at that criterion)", r.scenario),
            std::move(by_engine));
  doc.list(std::move(reasons));
}

void jobs_section(Document& doc, const Report& r) {
  doc.heading(2, "Every job", "jobs");
  doc.paragraph(status_counts(r.results.summary) +
                ". Every job that did not run to the end normally is listed; the whole matrix is "
                "in data/summary.csv.");
  Table t{{"engine:variant", "scenario", "dt (s)", "status", "message", "folder"}, {}};
  for (const Json& row : r.results.summary) {
    if (str(row, "status") == "ok") continue;
    t.rows.push_back({str(row, "engine") + ":" + str(row, "variant"), str(row, "scenario"),
                      number(dt_str(num(row, "dt"))), Cell(status_text(row), Cell::Tone::kBad),
                      Cell(str(row, "message"), Cell::Tone::kNote), str(row, "folder")});
  }
  if (t.rows.empty()) {
    doc.paragraph("Every job ran to the end.");
  } else {
    doc.table("The jobs that did not run to the end normally", std::move(t));
  }
}

// summary.json's rows as CSV, for data/summary.csv.
std::string summary_csv(const Json& summary) {
  std::vector<std::string> columns;
  for (const Json& row : summary) {
    for (const auto& [key, value] : row.items()) {
      if (std::find(columns.begin(), columns.end(), key) == columns.end()) columns.push_back(key);
    }
  }
  auto field = [](const Json& v) -> std::string {
    if (v.is_null()) return "";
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

// The report folder is built beside its destination and renamed into place,
// so that a reader never finds half a report; an old report is replaced.
class ReportFolder {
 public:
  explicit ReportFolder(const fs::path& out) : out_(out.lexically_normal()) {
    // "report/" names the folder "report".
    if (out_.filename().empty() && out_.has_parent_path()) out_ = out_.parent_path();
    std::error_code ec;
    if (fs::exists(out_, ec)) {
      if (!fs::is_directory(out_, ec)) {
        throw InputError(fmt::format("--out {}: is a file, not a folder", out_.string()));
      }
      const bool empty = fs::directory_iterator(out_, ec) == fs::directory_iterator();
      if (!empty && !fs::exists(out_ / "report.json")) {
        throw InputError(fmt::format(
            "--out {}: holds files but no report (no report.json): choose an empty or new folder",
            out_.string()));
      }
    }
    const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, ec)) {
      throw InputError(
          fmt::format("--out {}: its folder {} does not exist", out_.string(), parent.string()));
    }
    temp_ = parent / fmt::format(".{}.partial-{}", out_.filename().string(), ::getpid());
    fs::remove_all(temp_);
    for (const char* sub : {"data", "plots", "figures"}) fs::create_directories(temp_ / sub);
  }
  ~ReportFolder() {
    std::error_code ec;
    if (!committed_) fs::remove_all(temp_, ec);
  }
  ReportFolder(const ReportFolder&) = delete;
  ReportFolder& operator=(const ReportFolder&) = delete;

  const fs::path& temp() const { return temp_; }

  void commit() {
    std::error_code ec;
    fs::path old;
    if (fs::exists(out_, ec)) {
      old = out_.parent_path() / fmt::format(".{}.old-{}", out_.filename().string(), ::getpid());
      fs::remove_all(old);
      fs::rename(out_, old);
    }
    fs::rename(temp_, out_);
    committed_ = true;
    if (!old.empty()) fs::remove_all(old, ec);
  }

 private:
  fs::path out_, temp_;
  bool committed_ = false;
};

std::string find_gnuplot(const std::string& given) {
  const std::string path = given.empty() ? kGnuplot : given;
  if (::access(path.c_str(), X_OK) != 0) {
    throw std::runtime_error(fmt::format(
        "gnuplot not found at {} ({}): install the Debian package gnuplot-nox, or give its path "
        "with --gnuplot",
        path, std::strerror(errno)));
  }
  return path;
}

}  // namespace

int run_report(const ReportOptions& o) {
  Report r;
  r.results = read_results(o.results);
  if (r.results.summary.empty()) {
    throw InputError(fmt::format("{}/summary.json: holds no jobs", o.results));
  }
  if (!o.bench.empty()) {
    r.bench = read_benchmark_results(o.bench);
    r.work = work_precision(r.results.summary, *r.bench);
  }
  const std::string gnuplot = find_gnuplot(o.gnuplot);
  collect(r);
  note_missing_timings(r);

  ReportFolder folder(o.out);
  Plotter plot(folder.temp().string(), gnuplot);
  plot.data("summary.csv", summary_csv(r.results.summary));
  if (r.bench) {
    Json rows = r.work->rows;
    write_json((folder.temp() / "data" / "work_precision.json").string(), rows);
  }

  const Ranking ranking = r.work ? rank_engines(r) : Ranking{};
  Document doc(
      fmt::format("modalbench report: {} engines on the pendulum-spring-cart", r.engines.size()));
  doc.paragraph(
      "Every engine variant of the sweep on the two-degree-of-freedom pendulum-spring-cart of "
      "Öksüz (Vibration Analysis: Validation of the Mathematical Model and the Physical Simulink "
      "Multibody Model), measured against the nonlinear reference and the eigen-solution "
      "(shared/MODEL.md): the paper's Figures 6 to 10 for every variant, then the engines "
      "against each other. Every number and every statement here is computed from the results "
      "named below.");
  about_section(doc, r, o.bench);
  findings_section(doc, r, ranking);
  missing_section(doc, r);
  eigen_section(doc, plot, r);

  // The per-variant figures.
  std::map<std::size_t, std::string> error_files;
  doc.heading(2, "Each variant against both models (the paper's Figures 7 to 10)", "paper-figures");
  doc.paragraph(fmt::format(
      "For each engine variant on {} at dt = {} s: theta(t), x(t), thetadot(t) and xdot(t) of "
      "the engine, the nonlinear reference and the eigen-solution, one panel each.",
      r.scenario, dt_str(r.dt)));
  for (const EngineData& e : r.engines) {
    doc.heading(3, e.name, "paper-" + e.id);
    std::vector<std::string> absent;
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
      doc.figure(paper_figure(plot, r, v));
      error_files[i] =
          plot.data(v.id + "_errors.csv", error_csv(*v.trajectory, r.parameters, r.initial));
    }
    if (!absent.empty()) {
      doc.paragraph(fmt::format("No figure for {}.", fmt::join(absent, ", ")));
    }
  }

  doc.heading(2, "Error over time", "error-time");
  for (const EngineData& e : r.engines) {
    std::vector<std::string> left_out;
    doc.figure(engine_error_figure(plot, r, e, error_files, false, left_out));
  }
  tables_section(doc, r);
  doc.heading(3, "Energy drift over time", "energy-time");
  for (const EngineData& e : r.engines) {
    std::vector<std::string> left_out;
    doc.figure(engine_error_figure(plot, r, e, error_files, true, left_out));
  }

  doc.heading(2, "Convergence", "convergence");
  for (const EngineData& e : r.engines) doc.figure(convergence_figure(plot, r, e));
  order_table(doc, r);

  doc.heading(2, "Cost", "cost");
  if (r.bench) {
    doc.figure(time_figure(plot, r));
    timing_table(doc, r);
    doc.heading(2, "Work-precision", "work-precision");
    doc.figure(work_figure(plot, r));
  } else {
    doc.paragraph("No timing benchmark was given (--bench): see What is missing.");
  }
  ranking_section(doc, r, ranking);
  jobs_section(doc, r);

  doc.heading(2, "Files", "files");
  doc.paragraph(
      "Beside this page: figures/ (the PNGs), plots/ (one gnuplot script per figure) and "
      "data/ (the CSV files the scripts read, and summary.csv of the whole sweep). To restyle a "
      "figure, edit its script and run gnuplot plots/<figure>.gp from this folder.");

  plot.draw();

  Json figures = Json::array();
  Json tables = Json::array();
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::Kind::kFigure) {
      figures.push_back({{"image", b.figure.image}, {"title", b.figure.title}});
    }
    if (b.kind == Block::Kind::kTable) tables.push_back(b.text);
  }
  Json missing = Json::array();
  for (const std::string& p : r.results.problems) missing.push_back(p);
  for (const std::string& p : r.missing) missing.push_back(p);
  {
    OutputFile html((folder.temp() / "index.html").string());
    html.write(render_html(doc));
    html.commit();
    OutputFile md((folder.temp() / "README.md").string());
    md.write(render_markdown(doc));
    md.commit();
  }
  write_json((folder.temp() / "report.json").string(),
             {{"results", o.results},
              {"bench", o.bench.empty() ? Json(nullptr) : Json(o.bench)},
              {"scenario", r.scenario},
              {"dt", r.dt},
              {"figures", figures},
              {"tables", tables},
              {"missing", missing},
              {"written", utc_now("%Y-%m-%d %H:%M:%S UTC")}});
  folder.commit();

  for (const Json& m : missing) fmt::print(stderr, "report: missing: {}\n", m.get<std::string>());
  fmt::print("report: {} figures and {} tables in {}/index.html (and README.md)\n", figures.size(),
             tables.size(), o.out);
  return 0;
}

}  // namespace modalbench::cli
