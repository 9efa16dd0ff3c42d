// `modalbench frf`: the points in child processes, and the results folder.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <stdexcept>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "bench/common/job_pool.h"
#include "bench/common/output_file.h"
#include "bench/common/output_folder.h"
#include "bench/frf/frf.h"
#include "bench/records/frf.h"
#include "bench/records/json.h"
#include "bench/run/run.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/modal.h"
#include "core/parse.h"

namespace modalbench::frf {

namespace fs = std::filesystem;

namespace {

// What a point's process sends back through its pipe: small enough (below
// PIPE_BUF) to be written at once without blocking.
struct Wire {
  int status = 0;  // Status
  int exit_code = 0;
  std::int64_t steps = 0;
  double values[12] = {};  // engine theta amp, phase, x amp, phase; reference the same; offsets
  char message[512] = {};
};
static_assert(sizeof(Wire) < PIPE_BUF);

Wire to_wire(const Point& p) {
  Wire w;
  w.status = static_cast<int>(p.status);
  w.steps = p.steps;
  const double v[12] = {
      p.engine.theta.amplitude, p.engine.theta.phase,        p.engine.x.amplitude,
      p.engine.x.phase,         p.reference.theta.amplitude, p.reference.theta.phase,
      p.reference.x.amplitude,  p.reference.x.phase,         p.engine.theta.offset,
      p.engine.x.offset,        p.reference.theta.offset,    p.reference.x.offset};
  std::copy(std::begin(v), std::end(v), w.values);
  std::snprintf(w.message, sizeof w.message, "%s", p.message.c_str());
  return w;
}

Point from_wire(double omega, const Wire& w) {
  Point p;
  p.omega = omega;
  p.status = static_cast<Status>(w.status);
  p.steps = w.steps;
  p.engine = {{w.values[8], w.values[0], w.values[1]}, {w.values[9], w.values[2], w.values[3]}};
  p.reference = {{w.values[10], w.values[4], w.values[5]},
                 {w.values[11], w.values[6], w.values[7]}};
  p.message = w.message;
  return p;
}

// The point's process: its result on the pipe, its exit code that of
// `modalbench run` (2 refused or bad input, 1 failed).
int child(const Settings& s, double omega, int pipe_fd) {
  Wire w;
  try {
    const Point p = run_point(s.engine, s.scenario, omega, s.scenario.dt);
    w = to_wire(p);
  } catch (const InputError& e) {
    w.status = static_cast<int>(Status::kFailed);
    w.exit_code = 2;
    std::snprintf(w.message, sizeof w.message, "%s", e.what());
  } catch (const std::exception& e) {
    w.status = static_cast<int>(Status::kFailed);
    w.exit_code = 1;
    std::snprintf(w.message, sizeof w.message, "error: %s", e.what());
  }
  if (::write(pipe_fd, &w, sizeof w) != static_cast<ssize_t>(sizeof w)) return 3;
  return 0;
}

std::string last_line(const fs::path& path) { return printable(last_log_line(path.string())); }

// How a point's process ended, with what it sent.
Point finish(const Settings& s, std::size_t index, const JobEnd& end, const fs::path& log) {
  const double omega = s.omega[index];
  Wire w;
  const bool whole = end.result.size() == sizeof w;
  if (whole) std::memcpy(&w, end.result.data(), sizeof w);
  Point p;
  p.omega = omega;
  if (end.kind == JobEnd::Kind::kTimedOut) {
    p.status = Status::kTimedOut;
    p.message = fmt::format("stopped after {} s", s.timeout);
  } else if (end.kind == JobEnd::Kind::kSignaled) {
    p.status = Status::kCrashed;
    const std::string line = last_line(log);
    p.message = fmt::format("{}{}", strsignal(end.signal), line.empty() ? "" : ": " + line);
  } else if (!whole || end.exit_code != 0) {
    p.status = Status::kFailed;
    p.message = fmt::format("the point's process exited with {} and no result", end.exit_code);
  } else {
    p = from_wire(omega, w);
    if (w.exit_code == 2) throw InputError(w.message);  // the same for every point
  }
  return p;
}

// Each point in a child process of the pool; its result comes back on the
// pool's pipe.
std::vector<Point> run_points(const Settings& s, const fs::path& logs) {
  std::vector<Point> points(s.omega.size());
  std::size_t done = 0;
  const auto start = std::chrono::steady_clock::now();
  auto log_of = [&](std::size_t i) { return logs / fmt::format("point-{}.log", i); };
  auto make = [&](std::size_t i) {
    return PoolJob{log_of(i).string(),
                   [&s, i](int result_fd) { return child(s, s.omega[i], result_fd); }};
  };
  auto finished = [&](std::size_t i, const JobEnd& end) {
    Point p = finish(s, i, end, log_of(i));
    ++done;
    fmt::print(stderr, "frf: [{}/{}] Omega {:.6g} rad/s: {}{} ({:.1f} s elapsed)\n", done,
               s.omega.size(), p.omega, status_name(p.status),
               p.message.empty() ? "" : ": " + p.message,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    points[i] = std::move(p);
  };
  run_pool(s.omega.size(), make, finished, {s.jobs, s.timeout, /*catch_interrupts=*/false, {}});
  return points;
}

std::string number(double v) {
  if (!std::isfinite(v)) return "nan";
  return fmt::format("{:.17g}", v);
}

FrfPeak peak_record(const Peak& p) {
  FrfPeak out;
  out.found = p.found;
  if (p.found) {
    out.omega = p.omega;
    out.height = p.height;
  }
  return out;
}

// (sampled - exact) / exact of the peak's frequency and height, or NaN.
std::pair<double, double> peak_errors(const Peak& sampled, const Peak& exact) {
  if (!sampled.found || !exact.found) return {std::nan(""), std::nan("")};
  return {(sampled.omega - exact.omega) / exact.omega,
          (sampled.height - exact.height) / exact.height};
}

// The scenario and grid, checked before anything runs: a damped, forced
// system whose every point fits in the step and reference limits. Returns
// the slowest decay time.
double check_scenario(const Settings& s) {
  const Parameters& p = s.scenario.parameters;
  const std::string& name = s.scenario.name;
  if (!is_damped(p)) {
    throw InputError(fmt::format(
        "scenario {}: a frequency response needs damping: set c_theta or c_x (e.g. --set c_x=1)",
        name));
  }
  if (!is_forced(p)) {
    throw InputError(fmt::format(
        "scenario {}: a frequency response needs forcing: set F0 or T0 (e.g. --set F0=1)", name));
  }
  const double tau = slowest_decay_time(p);
  if (!std::isfinite(tau)) {
    throw InputError(fmt::format(
        "scenario {}: a mode does not decay (its decay rate is 0), so no steady state is reached; "
        "give both modes damping and stiffness",
        name));
  }
  if (s.omega.empty()) throw InputError("--omega: no frequencies");
  for (double w : s.omega) {
    const Parameters pw = at_omega(s.scenario, w).parameters;
    const std::int64_t steps = point_steps(pw, w, s.scenario.dt);
    if (steps >= limits::kMaxSteps) {
      throw InputError(fmt::format(
          "--dt {}: the point at Omega = {} rad/s ({:.4g} s to settle and fit; the slowest mode "
          "decays in {:.4g} s) would take more than {} steps; give a larger --dt or more damping",
          s.scenario.dt, w, (spans(pw, w).settle + spans(pw, w).fit), tau, limits::kMaxSteps));
    }
    const Spans sp = spans(pw, w);
    const double radians = rate_bound(pw, steady_initial_state(pw, w)) * (sp.settle + sp.fit);
    if (radians > limits::kMaxReferenceRadians) {
      throw InputError(fmt::format(
          "--omega {}: the point would run {:.4g} s at rates up to {:.4g} rad/s, beyond the "
          "nonlinear reference's {} radians; give lower frequencies",
          w, sp.settle + sp.fit, rate_bound(pw, steady_initial_state(pw, w)),
          limits::kMaxReferenceRadians));
    }
  }
  return tau;
}

// The engine refuses the scenario here, once, rather than in every point.
void check_engine_builds(const Settings& s) {
  BuildResult built;
  const Scenario first = at_omega(s.scenario, s.omega.front());
  const std::string chatter = capture_output(
      [&] { built = s.engine.engine->build(first, *s.engine.variant, s.scenario.dt, {}); });
  if (!built.simulation) {
    throw RefusedError(fmt::format("{} refuses scenario {}: {}", s.engine.full_name(),
                                   s.scenario.name, built.refusal));
  }
  if (const std::string line = one_line_summary(chatter); !line.empty()) {
    fmt::print(stderr, "frf: {} says: {}\n", s.engine.full_name(), line);
  }
}

void write_frf_csv(const Settings& s, const std::vector<Point>& points, const fs::path& path) {
  OutputFile csv(path.string());
  std::string text =
      "omega,theta_amp,theta_phase,x_amp,x_phase,theta_amp_lin,theta_phase_lin,x_amp_lin,"
      "x_phase_lin,theta_amp_ref,theta_phase_ref,x_amp_ref,x_phase_ref,status\n";
  for (const Point& pt : points) {
    const SteadyState lin = steady_state(at_omega(s.scenario, pt.omega).parameters, pt.omega);
    const bool ok = pt.status == Status::kOk;
    const double nan = std::nan("");
    auto e = [&](double v) { return number(ok ? v : nan); };
    text +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", number(pt.omega),
                    e(pt.engine.theta.amplitude), e(pt.engine.theta.phase),
                    e(pt.engine.x.amplitude), e(pt.engine.x.phase), number(lin.theta.amplitude),
                    number(lin.theta.phase), number(lin.x.amplitude), number(lin.x.phase),
                    e(pt.reference.theta.amplitude), e(pt.reference.theta.phase),
                    e(pt.reference.x.amplitude), e(pt.reference.x.phase), status_name(pt.status));
  }
  csv.write(text);
  csv.commit();
}

// frf.json's points: each point's status and spans.
std::vector<FrfPoint> point_records(const Settings& s, const std::vector<Point>& points) {
  std::vector<FrfPoint> out;
  for (const Point& pt : points) {
    const Spans sp = spans(at_omega(s.scenario, pt.omega).parameters, pt.omega);
    out.push_back({pt.omega, status_name(pt.status), pt.message, sp.settle, sp.fit_periods, sp.fit,
                   pt.steps});
  }
  return out;
}

// frf.json's peaks: each mode's exact peak beside the engine's, the
// reference's and the grid's.
std::vector<FrfModePeaks> peak_records(const Settings& s, const std::vector<Point>& points) {
  const Parameters& p = s.scenario.parameters;
  std::vector<double> eng_amp, ref_amp, lin_amp;
  for (const Point& pt : points) {
    const bool ok = pt.status == Status::kOk;
    eng_amp.push_back(ok ? pt.engine.theta.amplitude : std::nan(""));
    ref_amp.push_back(ok ? pt.reference.theta.amplitude : std::nan(""));
    lin_amp.push_back(
        steady_state(at_omega(s.scenario, pt.omega).parameters, pt.omega).theta.amplitude);
  }
  const auto exact = exact_peaks(p);
  const auto eng_peaks = sampled_peaks(p, s.omega, eng_amp);
  const auto ref_peaks = sampled_peaks(p, s.omega, ref_amp);
  // The exact H sampled on the same grid and refined the same way: the
  // grid's own resolution of a peak, below which a sampled peak's shift and
  // height error say nothing of the engine.
  const auto grid_peaks = sampled_peaks(p, s.omega, lin_amp);
  const auto modes = damped_modes(p);
  const ModalSolution undamped = solve_modes(p);
  std::vector<FrfModePeaks> out;
  for (std::size_t m = 0; m < 2; ++m) {
    FrfModePeaks r;
    r.mode = static_cast<int>(m) + 1;
    // As `modalbench analyze` names them: the undamped system's omega,
    // |lambda| and Im(lambda).
    r.omega_rad_s = undamped.omega(static_cast<Eigen::Index>(m));
    r.natural_omega_rad_s = modes[m].omega;
    r.damped_omega_rad_s = modes[m].damped_omega;
    r.zeta = modes[m].zeta;
    r.exact = peak_record(exact[m]);
    r.engine = peak_record(eng_peaks[m]);
    r.reference = peak_record(ref_peaks[m]);
    r.exact_sampled = peak_record(grid_peaks[m]);
    std::tie(r.engine_shift, r.engine_height_error) = peak_errors(eng_peaks[m], exact[m]);
    std::tie(r.reference_shift, r.reference_height_error) = peak_errors(ref_peaks[m], exact[m]);
    std::tie(r.grid_shift, r.grid_height_error) = peak_errors(grid_peaks[m], exact[m]);
    out.push_back(r);
  }
  return out;
}

FrfRecord frf_record(const Settings& s, const std::vector<Point>& points, double tau) {
  FrfRecord f;
  f.engine = std::string(s.engine.engine->name);
  f.variant = std::string(s.engine.variant->name);
  f.scenario = s.scenario.name;
  f.scenario_source = s.scenario.source;
  f.dt = s.scenario.dt;
  // The record writes Omega null: each point's is its frequency of the grid.
  f.parameters = s.scenario.parameters;
  f.initial = s.scenario.initial;
  f.grid_source = s.default_grid ? "default" : "--omega";
  f.grid = s.omega;
  f.slowest_decay_time = tau;
  f.settle_rule = fmt::format("max({} slowest decay times, {} forcing periods)", kSettleDecayTimes,
                              kSettlePeriods);
  f.fit_rule = fmt::format(
      "the fewest whole forcing periods covering max({} slowest decay times, {} periods), ending "
      "at the last step",
      kFitDecayTimes, kFitPeriods);
  f.initial_state_rule = "the exact linear steady state at t = 0";
  f.points = point_records(s, points);
  f.peak_of = s.scenario.parameters.F0 != 0.0 ? "|theta| / F0 (rad/N)" : "|theta| / T0 (rad/(N m))";
  f.peaks = peak_records(s, points);
  return f;
}

}  // namespace

int run(const Settings& s) {
  const double tau = check_scenario(s);
  check_output_folder(s.out, "frf");
  check_engine_builds(s);

  OutputFolder staging(s.out, "frf");
  fs::create_directories(staging.path() / "logs");
  fmt::print(stderr, "frf: {} on {}, dt {} s: {} points, {} at a time, into {}\n",
             s.engine.full_name(), s.scenario.name, s.scenario.dt, s.omega.size(), s.jobs, s.out);
  const std::vector<Point> points = run_points(s, staging.path() / "logs");

  write_frf_csv(s, points, staging.path() / "frf.csv");
  write_json((staging.path() / "frf.json").string(), to_json(frf_record(s, points, tau)));
  // The points' logs, made here in the staging folder, are not kept.
  fs::remove_all(staging.path() / "logs");
  staging.commit();

  std::size_t not_ok = 0;
  for (const Point& pt : points) not_ok += pt.status != Status::kOk;
  fmt::print(stderr, "frf: wrote {}/frf.csv and frf.json ({} points, {} not ok)\n", s.out,
             points.size(), not_ok);
  return 0;
}

}  // namespace modalbench::frf
