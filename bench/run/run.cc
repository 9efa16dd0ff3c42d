#include "bench/run/run.h"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>

#include <fmt/format.h>
#include <Eigen/LU>

namespace modalbench {

namespace {

Trajectory sample(const std::vector<double>& times, const auto& f) {
  Trajectory out;
  out.t = times;
  out.q.reserve(times.size());
  for (double t : times) out.q.push_back(f(t));
  return out;
}

// The step count of `scenario` at `dt`, checked against limits::kMaxSteps.
std::int64_t checked_steps(const Scenario& scenario, double dt) {
  const std::int64_t steps = scenario.steps(dt);
  if (steps > limits::kMaxSteps) {
    throw InputError(fmt::format(
        "scenario '{}': {} s at dt {} s is {} steps, more than the {} a run keeps in memory "
        "(the trajectory and both references at every step); use a larger dt or a shorter "
        "duration",
        scenario.name, scenario.duration, dt, steps, limits::kMaxSteps));
  }
  return steps;
}

// The reference covers the engine's last time (or one step, for a run that
// diverged at once).
double reference_end(double last_time, double dt) { return std::max(last_time, dt); }

std::shared_ptr<const References> references_at(const Parameters& p, const State& s0, double dt,
                                                std::vector<double> times, double t_end) {
  NonlinearReference reference(p, s0, t_end);
  ModalResponse linear = linear_response(p, s0);
  Trajectory reference_samples = sample(times, [&](double t) { return reference.state(t); });
  Trajectory linear_samples = sample(times, [&](double t) { return linear.state(t); });
  ModalFit fit = fit_modes(linear.modes, reference_samples);
  return std::make_shared<const References>(
      References{p, s0, dt, std::move(times), std::move(reference), std::move(linear),
                 std::move(reference_samples), std::move(linear_samples), std::move(fit)});
}

}  // namespace

std::shared_ptr<const References> References::at(const Parameters& p, const State& s0, double dt,
                                                 std::vector<double> times) {
  const double t_end = reference_end(times.back(), dt);
  return references_at(p, s0, dt, std::move(times), t_end);
}

std::shared_ptr<const References> References::make(const Scenario& scenario, double dt) {
  const std::int64_t steps = checked_steps(scenario, dt);
  std::vector<double> times(static_cast<std::size_t>(steps) + 1);
  for (std::size_t k = 0; k < times.size(); ++k) times[k] = static_cast<double>(k) * dt;
  const double t_end = static_cast<double>(steps + 1) * dt;
  return references_at(scenario.parameters, scenario.initial_state(), dt, std::move(times), t_end);
}

namespace {

// z + h z'.
State shifted(const State& z, const State& rate, double h) {
  State out = z;
  for (std::size_t i = 0; i < out.values().size(); ++i) out[i] += h * rate[i];
  return out;
}

// z' of the linearised system at time t: A z + (0, M^-1 f sin(Omega t)).
// The planar system's in fixed-size matrices, as it always was; any other's
// in dynamic ones.
class LinearRate {
 public:
  explicit LinearRate(const Parameters& p)
      : p_(p),
        planar_(p.joint == Joint::kHinge),
        a_(state_matrix(p)),
        mass_inverse_(linear_mass_matrix(p).inverse()),
        forcing_(linear_forcing_amplitudes(p)) {
    if (planar_) {
      a4_ = a_;
      mass_inverse2_ = mass_matrix(p).inverse();
    }
  }
  State operator()(const State& z, double t) const {
    if (planar_) {
      const Accelerations f = forcing(p_, t);
      Eigen::Vector4d rate = a4_ * Eigen::Vector4d(z[0], z[1], z[2], z[3]);
      rate.tail<2>() += mass_inverse2_ * Eigen::Vector2d(f.theta, f.x);
      return {rate(0), rate(1), rate(2), rate(3)};
    }
    const auto n = static_cast<Eigen::Index>(z.dof());
    Eigen::VectorXd rate = a_ * Eigen::Map<const Eigen::VectorXd>(z.values().data(), 2 * n);
    if (is_forced(p_)) rate.tail(n) += mass_inverse_ * forcing_ * std::sin(p_.Omega * t);
    State out(z.dof());
    for (Eigen::Index i = 0; i < 2 * n; ++i) out[static_cast<std::size_t>(i)] = rate(i);
    return out;
  }

 private:
  Parameters p_;
  bool planar_;
  Eigen::MatrixXd a_;
  Eigen::MatrixXd mass_inverse_;
  Eigen::VectorXd forcing_;
  Eigen::Matrix4d a4_ = Eigen::Matrix4d::Zero();
  Eigen::Matrix2d mass_inverse2_ = Eigen::Matrix2d::Zero();
};

}  // namespace

std::shared_ptr<const References> References::resampled(std::vector<double> at_times) const {
  // An engine clock that sums dt strays from k dt by round-off: about 1e-12 s
  // after 1e5 steps. For so small a shift h, z(t_k + h) = z_k + h z'(t_k)
  // to well below a double's resolution (what is left is h^2 omega^2 |z| /
  // 2), so the samples at k dt serve, each moved along its own derivative,
  // without evaluating the interpolant again. Larger shifts are evaluated.
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double largest_shift = at_times.size() == times.size() ? 0.0 : kInfinity;
  for (std::size_t k = 0; k < at_times.size() && largest_shift < kInfinity; ++k) {
    largest_shift = std::max(largest_shift, std::abs(at_times[k] - times[k]));
  }
  const double fastest = std::fmax(1.0, std::fmax(linear.modes.omega.maxCoeff(), parameters.Omega));
  if (largest_shift * fastest <= kLargestTaylorShift) {
    Trajectory nonlinear{at_times, {}};
    Trajectory eigen{at_times, {}};
    nonlinear.q.reserve(at_times.size());
    eigen.q.reserve(at_times.size());
    const LinearRate linear_rate(parameters);
    for (std::size_t k = 0; k < at_times.size(); ++k) {
      const double h = at_times[k] - times[k];
      const State& z = reference_samples.q[k];
      const State& l = linear_samples.q[k];
      nonlinear.q.push_back(h == 0.0 ? z : shifted(z, derivative(parameters, z, times[k]), h));
      eigen.q.push_back(h == 0.0 ? l : shifted(l, linear_rate(l, times[k]), h));
    }
    return std::make_shared<const References>(
        References{parameters, initial, dt, std::move(at_times), reference, linear,
                   std::move(nonlinear), std::move(eigen), reference_fit});
  }
  Trajectory nonlinear = sample(at_times, [&](double t) { return reference.state(t); });
  Trajectory eigen = sample(at_times, [&](double t) { return linear.state(t); });
  return std::make_shared<const References>(References{parameters, initial, dt, std::move(at_times),
                                                       reference, linear, std::move(nonlinear),
                                                       std::move(eigen), reference_fit});
}

std::string capture_output(const std::function<void()>& f) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  std::fflush(nullptr);
  std::cout.flush();
  std::cerr.flush();
  std::FILE* temp = std::tmpfile();
  if (temp == nullptr) {  // nowhere to put it: let it through
    f();
    return "";
  }
  const int saved_out = ::dup(STDOUT_FILENO);
  const int saved_err = ::dup(STDERR_FILENO);
  ::dup2(::fileno(temp), STDOUT_FILENO);
  ::dup2(::fileno(temp), STDERR_FILENO);
  auto restore = [&] {
    std::fflush(nullptr);
    std::cout.flush();
    std::cerr.flush();
    ::dup2(saved_out, STDOUT_FILENO);
    ::dup2(saved_err, STDERR_FILENO);
    ::close(saved_out);
    ::close(saved_err);
  };
  try {
    f();
  } catch (...) {
    restore();
    std::fclose(temp);
    throw;
  }
  restore();
  std::string text;
  std::rewind(temp);
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, temp)) > 0;) text.append(buffer, n);
  std::fclose(temp);
  return text;
}

std::string one_line_summary(const std::string& text) {
  std::istringstream in(text);
  std::string first;
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++lines;
    if (first.empty()) {
      // Drop terminal escape sequences (ESC [ ... letter).
      for (std::size_t i = 0; i < line.size(); ++i) {
        if (line[i] == '\x1b' && i + 1 < line.size() && line[i + 1] == '[') {
          i += 2;
          while (i < line.size() && !std::isalpha(static_cast<unsigned char>(line[i]))) ++i;
          continue;
        }
        first += line[i];
      }
    }
  }
  if (lines == 0) return "";
  return lines == 1 ? first : fmt::format("{} (and {} more lines)", first, lines - 1);
}

void measure(RunResult& r, const std::shared_ptr<const References>& nominal) {
  const Scenario& scenario = r.scenario;
  const Trajectory& tr = r.trajectory;
  const State s0 = scenario.initial_state();
  // The references at the trajectory's own times. `nominal` serves when
  // those are its k dt; a clock that sums dt drifts from k dt by round-off,
  // and is compared with the same reference sampled at its own times. Any
  // other times (a run that diverged, a file sampled every Nth step) get a
  // reference and fit of their own span.
  const auto covers = [&](const References& refs) {
    return refs.parameters == scenario.parameters && refs.initial == s0 && refs.dt == r.dt &&
           refs.times.size() == tr.t.size() && tr.t.back() <= refs.reference.t_end();
  };
  if (nominal && covers(*nominal)) {
    r.references = nominal->times == tr.t ? nominal : nominal->resampled(tr.t);
  } else {
    r.references = References::at(scenario.parameters, s0, r.dt, tr.t);
  }
  const References& refs = *r.references;
  r.reference_energy_error = refs.reference.max_relative_energy_error();
  r.modes = refs.linear.modes;
  r.reference_fit = refs.reference_fit;
  r.vs_nonlinear = trajectory_errors(tr, r.reference());
  r.vs_linear = trajectory_errors(tr, r.linear());
  // A damped or forced system's energy is not conserved: its error is
  // against the reference's energy at the same times.
  r.energy = is_damped(scenario.parameters) || is_forced(scenario.parameters)
                 ? energy_error(scenario.parameters, tr, r.reference())
                 : energy_drift(scenario.parameters, tr);
  r.measured = fit_modes(r.modes, tr);
  if (scenario.parameters.joint == Joint::kBall) {
    r.precession_rate = precession_rate(scenario.parameters, tr);
    r.reference_precession_rate = precession_rate(scenario.parameters, r.reference());
  }
}

namespace {

std::string_view scheme_name(Scheme s) {
  switch (s) {
    case Scheme::kSemiImplicitEuler:
      return "semi-implicit-euler";
    case Scheme::kSemiImplicitEulerPositionsFirst:
      return "semi-implicit-euler-positions-first";
    case Scheme::kExplicitRungeKutta:
      return "explicit-runge-kutta";
    case Scheme::kOther:
      break;
  }
  return "other";
}

}  // namespace

VariantInfo describe(const EngineVariant& ev) {
  const Variant& v = *ev.variant;
  VariantInfo d;
  d.engine = std::string(ev.engine->name);
  d.family = std::string(ev.engine->family);
  d.variant = std::string(v.name);
  d.engine_version = ev.engine->version();
  d.precision = v.precision == Precision::kFloat ? "float" : "double";
  d.scheme = std::string(scheme_name(v.scheme));
  // Only the semi-implicit Euler steps differ in how they take damping.
  if (v.scheme == Scheme::kSemiImplicitEuler) {
    d.damping = v.damping == DampingScheme::kImplicit ? "implicit" : "explicit";
  }
  d.nominal_order = v.order;
  d.accuracy = v.accuracy;
  d.unconverged_solver = v.unconverged_solver;
  for (const OptionSpec& o : v.options) {
    d.options.push_back({std::string(o.name), o.min, o.max, o.whole});
  }
  d.description = std::string(v.description);
  return d;
}

RunResult run(const EngineVariant& ev, const Scenario& scenario, const RunSettings& settings) {
  RunResult r;
  r.engine = std::string(ev.engine->name);
  r.variant = std::string(ev.variant->name);
  r.scenario = scenario;
  r.dt = settings.dt > 0.0 ? settings.dt : scenario.dt;
  r.planned_steps = checked_steps(scenario, r.dt);

  BuildResult built;
  r.engine_output = capture_output(
      [&] { built = ev.engine->build(scenario, *ev.variant, r.dt, settings.options); });
  if (!built.simulation) {
    throw RefusedError(fmt::format("{} cannot run scenario '{}': {}", ev.full_name(), scenario.name,
                                   built.refusal));
  }
  r.engine_info = std::move(built.info);
  r.variant_info = describe(ev);
  r.engine_options = settings.options;
  Simulation& sim = *built.simulation;

  const State s0 = scenario.initial_state();
  sim.set_state(s0);
  Trajectory& tr = r.trajectory;
  const auto capacity = static_cast<std::size_t>(r.planned_steps) + 1;
  tr.t.reserve(capacity);
  tr.q.reserve(capacity);
  tr.t.push_back(sim.time());
  tr.q.push_back(sim.state());

  // Constraint drift is read each step only from engines that have it.
  std::optional<ConstraintDrift> drift = sim.constraint_drift();
  auto track_drift = [&] {
    const ConstraintDrift d = *sim.constraint_drift();
    drift->pivot = std::max(drift->pivot, std::abs(d.pivot));
    drift->rail = std::max(drift->rail, std::abs(d.rail));
  };
  if (drift) *drift = {};

  // The ball joint's spin about the rod, which the system holds at 0.
  const bool ball = scenario.parameters.joint == Joint::kBall;
  sim.expect_steps(r.planned_steps);
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < r.planned_steps; ++i) {
    sim.step();
    const State s = sim.state();
    if (divergent(s)) {
      r.diverged = true;
      r.diverged_at = sim.time();
      break;
    }
    tr.t.push_back(sim.time());
    tr.q.push_back(s);
    if (drift) track_drift();
    if (ball) r.spin_max_abs = std::max(r.spin_max_abs, std::abs(sim.spin()));
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.constraint_drift = drift;
  r.engine_statistics = sim.statistics();
  r.steps = static_cast<std::int64_t>(tr.t.size()) - 1 + (r.diverged ? 1 : 0);

  // The shared references (or the same ones built here) serve a run that
  // reached the end; one that diverged is compared over its own span.
  std::shared_ptr<const References> nominal = settings.references;
  if (!nominal && !r.diverged) nominal = References::make(scenario, r.dt);
  measure(r, nominal);
  return r;
}

}  // namespace modalbench
