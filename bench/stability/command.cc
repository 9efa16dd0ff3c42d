#include "bench/stability/command.h"

#include <fnmatch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "bench/common/job_pool.h"
#include "bench/common/output_file.h"
#include "bench/common/output_folder.h"
#include "bench/run/run.h"
#include "bench/run/run_files.h"
#include "core/error.h"
#include "core/modal.h"
#include "core/names.h"
#include "core/parse.h"

namespace modalbench::stability {

namespace fs = std::filesystem;

namespace {

// ---- what crosses the pipes ---------------------------------------------

StabilityTrial trial_record(const Trial& t) {
  StabilityTrial r;
  r.dt = t.dt;
  r.outcome = outcome_name(t.outcome);
  r.steps = t.steps;
  r.spectral_radius = t.growth.spectral_radius;
  r.run_growth = t.growth.run_growth;
  r.envelope_ratio = t.growth.envelope_ratio;
  r.message = t.message;
  return r;
}

Outcome outcome_of(const std::string& name) {
  for (Outcome o : {Outcome::kStable, Outcome::kGrowing, Outcome::kDiverged, Outcome::kCrashed,
                    Outcome::kFailed, Outcome::kUndecided}) {
    if (name == outcome_name(o)) return o;
  }
  return Outcome::kFailed;
}

Trial trial_of(const StabilityTrial& r) {
  Trial t;
  t.dt = r.dt;
  t.outcome = outcome_of(r.outcome);
  t.steps = r.steps;
  t.growth.spectral_radius = r.spectral_radius;
  t.growth.run_growth = r.run_growth;
  t.growth.envelope_ratio = r.envelope_ratio;
  t.growth.growing = t.outcome == Outcome::kGrowing;
  t.message = r.message;
  return t;
}

std::vector<StabilityTrial> trial_records(const std::vector<Trial>& trials) {
  std::vector<StabilityTrial> out;
  for (const Trial& t : trials) out.push_back(trial_record(t));
  return out;
}

bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// ---- a variant's trials ---------------------------------------------------

class EngineStepper final : public Stepper {
 public:
  explicit EngineStepper(std::unique_ptr<Simulation> sim) : sim_(std::move(sim)) {}
  PlanarState step() override {
    sim_->step();
    return sim_->state();
  }

 private:
  std::unique_ptr<Simulation> sim_;
};

// Thrown in a trial's process when the engine refuses the scenario.
struct Refused {
  std::string why;
};

StepperFactory engine_stepper(const EngineVariant& ev, const EngineOptions& options) {
  return [ev, options](const Scenario& s, double dt) -> std::unique_ptr<Stepper> {
    BuildResult built;
    // The engine's own chatter goes to the trial's log, not the table.
    const std::string chatter =
        capture_output([&] { built = ev.engine->build(s, *ev.variant, dt, options); });
    if (!chatter.empty()) std::fputs(chatter.c_str(), stderr);
    if (!built.simulation) throw RefusedError(built.refusal);
    return std::make_unique<EngineStepper>(std::move(built.simulation));
  };
}

// The trial at `dt`, in its own process: its reply on the pipe `fd`, and
// its exit code 2 when refused or given bad input, 1 when it failed otherwise.
int trial_child(const Settings& s, const EngineVariant& ev, double dt, int fd) {
  TrialReply reply;
  int code = 0;
  try {
    inject_test_fault(ev);  // the tests' crash, abort or hang
    reply.trial = trial_record(run_trial(scaled(s.scenario, s.search.amplitude_scale),
                                         engine_stepper(ev, s.options), dt, s.search.max_steps));
  } catch (const RefusedError& e) {
    reply.refused = e.what();
    code = 2;
  } catch (const InputError& e) {
    reply.failed = e.what();
    code = 2;
  } catch (const std::exception& e) {
    reply.failed = fmt::format("error: {}", e.what());
    code = 1;
  }
  return write_all(fd, to_json(reply).dump()) ? code : 3;
}

// The trial at `dt` in a child process: its verdict on the pipe as JSON.
// A crash or an abort there is an engine that blew up: unstable at `dt`.
Trial forked_trial(const Settings& s, const EngineVariant& ev, double dt) {
  Trial out;
  out.dt = dt;
  auto make = [&](std::size_t) {
    return PoolJob{"", [&](int fd) { return trial_child(s, ev, dt, fd); }};
  };
  auto done = [&](std::size_t, const JobEnd& end) {
    if (end.kind != JobEnd::Kind::kExited) {
      out.outcome = Outcome::kCrashed;
      out.message = describe(end, s.timeout);
      return;
    }
    const Json j = Json::parse(end.result, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      out.outcome = Outcome::kFailed;
      out.message =
          fmt::format("the trial's process ended with {} and no result", describe(end, s.timeout));
      return;
    }
    TrialReply reply;
    try {
      reply = trial_reply_from_json(j, "the trial's result");
    } catch (const InputError& e) {
      out.outcome = Outcome::kFailed;
      out.message = e.what();
      return;
    }
    if (reply.refused) throw RefusedError(*reply.refused);
    if (reply.failed) {
      out.outcome = Outcome::kFailed;
      out.message = *reply.failed;
    } else {
      out = trial_of(*reply.trial);
    }
  };
  run_pool(1, make, done, {1, s.timeout, false, {}});
  return out;
}

// A variant's search, run in the variant's own process.
StabilitySearch variant_search(const Settings& s, const EngineVariant& ev) {
  SearchResult r;
  StabilitySearch out;
  try {
    r = search(
        s.scenario, [&](double dt) { return forked_trial(s, ev, dt); }, s.search);
    out.status = status_name(r.status);
    if ((r.status == SearchStatus::kFailed || r.status == SearchStatus::kUndecided) &&
        !r.trials.empty()) {
      out.message = r.trials.back().message;
    }
  } catch (const RefusedError& e) {
    out.status = "refused";
    out.message = e.what();
  }
  out.dt_max = r.dt_max;
  out.dt_unstable = r.dt_unstable;
  out.trials = trial_records(r.trials);
  return out;
}

std::string fmt_or(const std::optional<double>& v, const char* format, const char* none) {
  return v && std::isfinite(*v) ? fmt::format(fmt::runtime(format), *v) : none;
}

std::optional<double> omega_dt(const VariantResult& r) {
  if (!r.search.dt_max) return std::nullopt;
  return r.omega_2 * *r.search.dt_max;
}

std::optional<double> ratio(const VariantResult& r) {
  const auto w = omega_dt(r);
  if (!w || !r.theory.omega_dt || !(*r.theory.omega_dt > 0.0)) return std::nullopt;
  return *w / *r.theory.omega_dt;
}

}  // namespace

std::vector<EngineVariant> expand_variants(const std::vector<std::string>& patterns,
                                           const std::string& option) {
  std::vector<EngineVariant> out;
  std::vector<std::string> all;
  for (const EngineVariant& ev : all_variants()) all.push_back(ev.full_name());
  for (const std::string& p : patterns) {
    bool matched = false;
    for (const EngineVariant& ev : all_variants()) {
      if (fnmatch(p.c_str(), ev.full_name().c_str(), 0) != 0) continue;
      matched = true;
      const bool seen = std::any_of(out.begin(), out.end(), [&](const EngineVariant& o) {
        return o.full_name() == ev.full_name();
      });
      if (!seen) out.push_back(ev);
    }
    if (!matched) {
      throw InputError(fmt::format("{} {}: matches no engine variant (available: {})", option,
                                   printable(p), fmt::join(all, ", ")));
    }
  }
  if (out.empty()) throw InputError(fmt::format("{}: give at least one engine variant", option));
  return out;
}

void check_options(const Settings& s) {
  for (const EngineVariant& ev : s.variants) {
    // Throws InputError for an option the engine does not know; a refusal
    // of the scenario is the search's to report.
    capture_output(
        [&] { (void)ev.engine->build(s.scenario, *ev.variant, s.scenario.dt, s.options); });
  }
}

std::vector<VariantResult> run_searches(const Settings& s) {
  std::vector<VariantResult> results(s.variants.size());
  const double omega_2 = solve_damped_modes(s.scenario.parameters).omega(1);
  for (std::size_t i = 0; i < s.variants.size(); ++i) {
    results[i].variant = s.variants[i].full_name();
    results[i].theory = theory(*s.variants[i].variant, s.scenario.parameters);
    results[i].omega_2 = omega_2;
  }
  std::size_t finished = 0;
  auto make = [&](std::size_t i) {
    return PoolJob{"", [&s, i](int fd) {
                     return write_all(fd, to_json(variant_search(s, s.variants[i])).dump()) ? 0 : 3;
                   }};
  };
  auto done = [&](std::size_t i, const JobEnd& end) {
    VariantResult& r = results[i];
    r.wall_seconds = end.wall_seconds;
    const Json j = Json::parse(end.result, nullptr, false);
    if (!end.succeeded() || j.is_discarded() || !j.is_object()) {
      r.status = "failed";
      r.message = fmt::format("the search's process ended with {}", describe(end, 0.0));
    } else {
      try {
        const StabilitySearch found = search_from_json(j, "the search's result");
        r.status = found.status;
        r.message = found.message;
        r.search.dt_max = found.dt_max;
        r.search.dt_unstable = found.dt_unstable;
        for (const StabilityTrial& t : found.trials) r.search.trials.push_back(trial_of(t));
      } catch (const InputError& e) {
        r.status = "failed";
        r.message = e.what();
      }
    }
    ++finished;
    fmt::print(stderr, "stability: [{}/{}] {} on {}: {}, omega_2 dt_max {} ({} trials, {:.1f} s)\n",
               finished, results.size(), r.variant, s.scenario.name, r.status,
               fmt_or(omega_dt(r), "{:.4g}", "none"), r.search.trials.size(), r.wall_seconds);
  };
  const PoolOutcome outcome =
      run_pool(s.variants.size(), make, done, {s.jobs, 0.0, /*catch_interrupts=*/true, {}});
  if (outcome.interrupted != 0) {
    throw std::runtime_error(fmt::format("stability: stopped by {} ({} searches unfinished)",
                                         strsignal(outcome.interrupted), outcome.unfinished));
  }
  return results;
}

StabilityRecord results_record(const Scenario& scenario,
                               const std::vector<VariantResult>& results) {
  const DampedModes m = solve_damped_modes(scenario.parameters);
  StabilityRecord out;
  out.scenario = scenario.name;
  out.duration = scenario.duration;
  out.dt = scenario.dt;
  out.omega_2 = m.omega(1);
  out.zeta_2 = m.damping_ratio(1);
  out.growth_limit = kGrowthLimit;
  out.amplitude_scale = kLinearScale;
  for (const VariantResult& r : results) {
    StabilityVariant v;
    v.variant = r.variant;
    v.search = {r.status, r.message, r.search.dt_max, r.search.dt_unstable,
                trial_records(r.search.trials)};
    v.omega_dt_max = omega_dt(r);
    v.theory = r.theory.omega_dt;
    v.theory_formula = r.theory.formula;
    v.ratio = ratio(r);
    v.wall_seconds = r.wall_seconds;
    out.variants.push_back(std::move(v));
  }
  return out;
}

Json results_json(const Scenario& scenario, const std::vector<VariantResult>& results) {
  return to_json(results_record(scenario, results));
}

std::string results_csv(const Scenario& scenario, const std::vector<VariantResult>& results) {
  std::string text =
      "variant,scenario,status,dt_max,dt_unstable,omega_dt_max,theory,ratio,trials,wall_seconds\n";
  auto num = [](const std::optional<double>& v) { return fmt_or(v, "{:.17g}", ""); };
  for (const VariantResult& r : results) {
    text +=
        fmt::format("{},{},{},{},{},{},{},{},{},{:.3f}\n", r.variant, scenario.name, r.status,
                    num(r.search.dt_max), num(r.search.dt_unstable), num(omega_dt(r)),
                    num(r.theory.omega_dt), num(ratio(r)), r.search.trials.size(), r.wall_seconds);
  }
  return text;
}

std::string results_table(const Scenario& scenario, const std::vector<VariantResult>& results) {
  std::string text = fmt::format(
      "Stability boundary on {} (omega_2 = {:.6g} rad/s, {} s): the largest stable dt, to {} "
      "%\n\n",
      scenario.name, results.empty() ? 0.0 : results.front().omega_2, scenario.duration, 1);
  text += fmt::format("{:<32} {:>12} {:>14} {:>8} {:>7} {:>6}  {}\n", "variant", "dt_max (s)",
                      "omega_2 dt_max", "theory", "ratio", "trials", "status");
  for (const VariantResult& r : results) {
    text += fmt::format("{:<32} {:>12} {:>14} {:>8} {:>7} {:>6}  {}{}\n", r.variant,
                        fmt_or(r.search.dt_max, "{:.5g}", "none"),
                        fmt_or(omega_dt(r), "{:.4f}", "none"),
                        fmt_or(r.theory.omega_dt, "{:.4f}", "none"),
                        fmt_or(ratio(r), "{:.3f}", "-"), r.search.trials.size(), r.status,
                        r.message.empty() ? "" : ": " + printable(r.message, 120));
  }
  return text;
}

std::size_t sweep_stability(const std::vector<std::string>& variants,
                            const std::vector<Scenario>& scenarios, const std::string& out,
                            std::size_t jobs) {
  const fs::path root = fs::path(out) / "stability";
  fs::create_directories(root);
  // Every scenario's folder checked before any search runs: an earlier
  // run's is replaced once the new one is whole, anything else refused.
  for (const Scenario& scenario : scenarios) {
    check_out(child_path(root, scenario.name, "scenario").string(), "sweep --stability");
  }
  std::size_t failed = 0;
  for (const Scenario& scenario : scenarios) {
    Settings s;
    s.variants = expand_variants(variants, "engines");
    s.scenario = scenario;
    s.jobs = jobs;
    const auto start = std::chrono::steady_clock::now();
    const std::vector<VariantResult> results = run_searches(s);
    const fs::path target = child_path(root, scenario.name, "scenario");
    write_results(target.string(), scenario, results, "sweep --stability");
    for (const VariantResult& r : results)
      if (r.status == "failed") ++failed;
    fmt::print(stderr, "sweep: stability on {}: {} variants in {:.1f} s, into {}\n", scenario.name,
               results.size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
               target.string());
  }
  return failed;
}

std::vector<Override> sweep_duration(std::optional<double> duration) {
  if (!duration) return {};
  return {{"duration", fmt::format("{}", *duration), "--duration"}};
}

void check_sweep_stability(const std::string& out, const std::vector<std::string>& scenarios,
                           std::optional<double> duration) {
  const fs::path root = fs::path(out) / "stability";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(root, ec))) return;  // made by the sweep
  if (!fs::is_directory(fs::symlink_status(root, ec))) {
    throw InputError(fmt::format("sweep --stability: {} is not a folder: it is not replaced",
                                 printable(root.string())));
  }
  for (const std::string& name : scenarios) {
    const std::string scenario = find_scenario(name, sweep_duration(duration)).name;
    check_out(child_path(root, scenario, "scenario").string(), "sweep --stability");
  }
}

void check_out(const std::string& out, const std::string& option) {
  if (out.empty()) throw InputError(fmt::format("{} '': give a results folder", option));
  check_output_folder(out, "stability", option);
}

void write_results(const std::string& out, const Scenario& scenario,
                   const std::vector<VariantResult>& results, const std::string& option) {
  OutputFolder folder(out, "stability", option);
  write_json((folder.path() / "stability.json").string(), results_json(scenario, results));
  OutputFile csv((folder.path() / "stability.csv").string());
  csv.write(results_csv(scenario, results));
  csv.commit();
  folder.commit();
}

}  // namespace modalbench::stability
