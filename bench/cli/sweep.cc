// modalbench sweep and merge: the job matrix (engine variants x scenarios x
// time steps), each job a child process running `modalbench run`, so that an
// engine that aborts, crashes or hangs costs its own job and nothing else.
#include <fnmatch.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "bench/cli/build_info.h"
#include "bench/cli/commands.h"
#include "bench/cli/json.h"
#include "bench/cli/output_file.h"
#include "bench/cli/process.h"
#include "bench/cli/sweep_results.h"
#include "core/error.h"
#include "core/parse.h"
#include "engines/registry.h"

namespace modalbench::cli {

namespace fs = std::filesystem;

namespace {

// The sweep's inputs, after the file and the command line.
struct SweepSpec {
  std::vector<std::string> engines;    // expanded engine:variant names
  std::vector<std::string> scenarios;  // as given: names or paths
  std::vector<double> dts;
  std::optional<double> duration;
  std::int64_t trajectory_rows = 1000;
  int trajectory_digits = 10;
  std::int64_t output_every = 0;  // 0: from trajectory_rows
  double timeout = 300.0;
};

struct Job {
  std::string engine;    // engine:variant
  std::string scenario;  // as given
  std::string scenario_name;
  double dt = 0.0;
  std::int64_t steps = 0;
  std::string folder;  // under the results folder
};

std::string dt_text(double dt) { return fmt::format("{}", dt); }

std::string folder_name(const std::string& engine, const std::string& scenario, double dt) {
  std::string e = engine;
  std::replace(e.begin(), e.end(), ':', '-');
  return fmt::format("{}__{}__dt{}", e, scenario, dt_text(dt));
}

std::vector<std::string> split_list(const std::string& text, const char* option) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) {
      throw InputError(fmt::format("{} {}: an empty item in the list", option, text));
    }
    out.push_back(item);
  }
  if (out.empty()) throw InputError(fmt::format("{}: an empty list", option));
  return out;
}

double positive_number(const std::string& text, const std::string& where) {
  const double v = parse_number(text).value_or(std::nan(""));
  if (!std::isfinite(v) || !(v > 0.0)) {
    throw InputError(fmt::format("{} = {}: must be a positive number", where, text));
  }
  return v;
}

// The sweep file: engines, scenarios, dt, and optionally duration,
// trajectory_rows, timeout.
void read_config(std::string_view text, const std::string& source, SweepSpec& spec,
                 std::vector<std::string>& engine_patterns) {
  toml::table t;
  try {
    t = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  auto strings = [&](const char* key) {
    std::vector<std::string> out;
    const toml::array* a = t[key].as_array();
    if (a == nullptr || a->empty()) {
      throw InputError(fmt::format("{}: {} must be a non-empty list of strings", source, key));
    }
    for (const auto& v : *a) {
      if (!v.is_string()) {
        throw InputError(fmt::format("{}: {} must be a list of strings", source, key));
      }
      out.push_back(v.as_string()->get());
    }
    return out;
  };
  const std::vector<std::string> known = {
      "engines", "scenarios", "dt", "duration", "trajectory_rows", "trajectory_digits", "timeout"};
  for (const auto& [key, value] : t) {
    if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
      const std::string near = closest_match(key.str(), known);
      throw InputError(fmt::format("{}: unknown key '{}'{} (allowed: {})", source, key.str(),
                                   near.empty() ? "" : fmt::format("; did you mean '{}'?", near),
                                   fmt::join(known, ", ")));
    }
  }
  engine_patterns = strings("engines");
  spec.scenarios = strings("scenarios");
  const toml::array* dts = t["dt"].as_array();
  if (dts == nullptr || dts->empty()) {
    throw InputError(fmt::format("{}: dt must be a non-empty list of time steps", source));
  }
  spec.dts.clear();
  for (const auto& v : *dts) {
    const std::optional<double> d = v.value<double>();
    if (!d || !(*d > 0.0) || !std::isfinite(*d)) {
      throw InputError(fmt::format("{}: dt holds {}: every time step must be a positive number",
                                   source,
                                   d ? fmt::format("{}", *d) : std::string("a non-number")));
    }
    spec.dts.push_back(*d);
  }
  if (auto d = t["duration"].value<double>()) spec.duration = *d;
  if (auto r = t["trajectory_rows"].value<std::int64_t>()) spec.trajectory_rows = *r;
  if (auto s = t["timeout"].value<double>()) spec.timeout = *s;
  if (auto d = t["trajectory_digits"].value<int>()) spec.trajectory_digits = *d;
  if (spec.trajectory_rows < 2 || !(spec.timeout > 0.0) || spec.trajectory_digits < 0 ||
      spec.trajectory_digits > 17) {
    throw InputError(fmt::format(
        "{}: trajectory_rows must be >= 2, trajectory_digits 0 (exact) to 17 and timeout > 0 s",
        source));
  }
}

std::vector<std::string> expand_engines(const std::vector<std::string>& patterns) {
  std::vector<std::string> all;
  for (const EngineVariant& ev : all_variants()) all.push_back(ev.full_name());
  std::vector<std::string> out;
  for (const std::string& p : patterns) {
    bool matched = false;
    for (const std::string& name : all) {
      if (fnmatch(p.c_str(), name.c_str(), 0) == 0) {
        matched = true;
        if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
      }
    }
    if (!matched) {
      const std::string near = closest_match(p, all);
      throw InputError(fmt::format("--engines {}: matches no engine variant{} (available: {})", p,
                                   near.empty() ? "" : fmt::format("; did you mean '{}'?", near),
                                   fmt::join(all, ", ")));
    }
  }
  return out;
}

Json spec_json(const SweepSpec& spec) {
  return {{"engines", spec.engines},
          {"scenarios", spec.scenarios},
          {"dt", spec.dts},
          {"duration", spec.duration ? Json(*spec.duration) : Json(nullptr)},
          {"trajectory_rows", spec.trajectory_rows},
          {"trajectory_digits", spec.trajectory_digits},
          {"output_every", spec.output_every},
          {"timeout", spec.timeout}};
}

SweepSpec spec_from_json(const Json& j) {
  SweepSpec s;
  s.engines = j.at("engines").get<std::vector<std::string>>();
  s.scenarios = j.at("scenarios").get<std::vector<std::string>>();
  s.dts = j.at("dt").get<std::vector<double>>();
  if (!j.at("duration").is_null()) s.duration = j.at("duration").get<double>();
  s.trajectory_rows = j.at("trajectory_rows").get<std::int64_t>();
  s.trajectory_digits = j.at("trajectory_digits").get<int>();
  s.output_every = j.at("output_every").get<std::int64_t>();
  s.timeout = j.at("timeout").get<double>();
  return s;
}

// Every job of the matrix, engine-major, in a fixed order (shards and
// resumes depend on it). Scenarios are resolved here, so a bad one stops the
// sweep before any job starts.
std::vector<Job> job_matrix(const SweepSpec& spec) {
  std::vector<Job> jobs;
  for (const std::string& engine : spec.engines) {
    for (const std::string& scenario : spec.scenarios) {
      for (double dt : spec.dts) {
        std::vector<Override> overrides = {{"dt", dt_text(dt), "--dt"}};
        if (spec.duration) overrides.push_back({"duration", dt_text(*spec.duration), "--duration"});
        const Scenario s = find_scenario(scenario, overrides);
        jobs.push_back(
            {engine, scenario, s.name, dt, s.steps(dt), folder_name(engine, s.name, dt)});
      }
    }
  }
  return jobs;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  }
  return "unknown";
}

std::string last_line(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// ---- running the jobs ----------------------------------------------------

std::atomic<int> g_interrupted{0};
extern "C" void on_interrupt(int signal) { g_interrupted = signal; }

struct Running {
  Job job;
  std::chrono::steady_clock::time_point start;
  bool timed_out = false;
};

pid_t spawn_job(const Job& job, const SweepSpec& spec, const fs::path& out) {
  const fs::path dir = out / job.folder;
  fs::create_directories(dir);
  const std::int64_t every =
      spec.output_every > 0 ? spec.output_every
                            : std::max<std::int64_t>(1, job.steps / (spec.trajectory_rows - 1));
  std::vector<std::string> args = {"modalbench",     "run",
                                   "--engine",       job.engine,
                                   "--scenario",     job.scenario,
                                   "--dt",           fmt::format("{:.17g}", job.dt),
                                   "--output-every", std::to_string(every),
                                   "--out",          dir.string()};
  args.push_back("--trajectory-digits");
  args.push_back(std::to_string(spec.trajectory_digits));
  if (spec.duration) {
    args.push_back("--duration");
    args.push_back(fmt::format("{:.17g}", *spec.duration));
  }
  // Its own process group: a Ctrl-C at the terminal reaches the sweep only,
  // which stops the jobs itself and records none of them as crashed.
  return spawn_logged("/proc/self/exe", std::move(args), (dir / "log.txt").string(),
                      {.working_dir = "", .own_group = true}, "a job");
}

// Records how a job ended in its status.json (written last: its presence
// marks the job done, for --resume).
Json finish_job(const Running& r, int status, const fs::path& out) {
  const fs::path dir = out / r.job.folder;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
  Json s = {{"engine", r.job.engine}, {"scenario", r.job.scenario_name},
            {"dt", r.job.dt},         {"folder", r.job.folder},
            {"wall_seconds", wall},   {"exit_code", nullptr},
            {"signal", nullptr},      {"message", ""}};
  if (r.timed_out) {
    s["status"] = "timed_out";
    s["message"] = "stopped after the time limit";
  } else if (WIFSIGNALED(status)) {
    s["status"] = "crashed";
    s["signal"] = strsignal(WTERMSIG(status));
    s["message"] = last_line(dir / "log.txt");
  } else {
    const int code = WEXITSTATUS(status);
    s["exit_code"] = code;
    if (code == 0) {
      const auto metrics = read_json((dir / "metrics.json").string());
      s["status"] = metrics && metrics->value("diverged", false) ? "diverged" : "ok";
      if (!metrics) s["status"] = "failed";
    } else {
      s["status"] = code == 2 ? "refused" : "failed";
      s["message"] = last_line(dir / "log.txt");
    }
  }
  write_json((dir / "status.json").string(), s);
  return s;
}

// ---- summary ---------------------------------------------------------------

Json summary_rows(const std::vector<Job>& jobs, const fs::path& out) {
  Json rows = Json::array();
  for (const Job& job : jobs) {
    Json row = {{"engine", job.engine.substr(0, job.engine.find(':'))},
                {"variant", job.engine.substr(job.engine.find(':') + 1)},
                {"scenario", job.scenario_name},
                {"dt", job.dt},
                {"folder", job.folder}};
    const auto status = read_json((out / job.folder / "status.json").string());
    row["status"] = status ? (*status)["status"] : Json("not_run");
    row["message"] = status ? (*status)["message"] : Json("");
    row["signal"] = status ? (*status)["signal"] : Json(nullptr);
    const auto m = read_json((out / job.folder / "metrics.json").string());
    if (status && m) {
      const Json& n = (*m)["errors"]["vs_nonlinear"];
      row["steps"] = (*m)["steps"];
      row["wall_seconds"] = (*m)["wall_seconds"];
      row["ns_per_step"] = (*m)["ns_per_step"];
      row["diverged_at"] = (*m)["diverged_at"];
      row["rms_theta_vs_nonlinear"] = n["rms"]["theta"];
      row["rms_theta_vs_nonlinear_normalized"] = n["rms_normalized"]["theta"];
      row["rms_x_vs_nonlinear"] = n["rms"]["x"];
      row["rms_theta_vs_linear"] = (*m)["errors"]["vs_linear"]["rms"]["theta"];
      row["energy_drift_final"] = (*m)["energy_drift"]["final"];
      row["energy_drift_max_abs"] = (*m)["energy_drift"]["max_abs"];
      row["measured_omega_1"] = (*m)["measured_omega_rad_s"][0];
      row["measured_omega_2"] = (*m)["measured_omega_rad_s"][1];
      row["reference_omega_1"] = (*m)["reference_omega_rad_s"][0];
      row["reference_omega_2"] = (*m)["reference_omega_rad_s"][1];
      row["engine_version"] = (*m)["engine_info"].value("engine_version", "");
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

// The observed order of each variant on each scenario: the least-squares
// slope of log(RMS theta error vs the nonlinear reference) on log(dt), over
// the steps in the asymptotic range: the jobs that ran to the end with an
// error below a tenth of the peak, from the coarsest such step to the finest
// at which the error still falls (by at least the square root of the step
// ratio; below that it has met its round-off floor).
Json convergence_rows(const Json& summary) {
  struct Point {
    double dt, error;
  };
  std::map<std::pair<std::string, std::string>, std::vector<Point>> points;
  std::vector<std::pair<std::string, std::string>> order;
  for (const Json& row : summary) {
    const auto key = std::make_pair(
        fmt::format("{}:{}", row["engine"].get<std::string>(), row["variant"].get<std::string>()),
        row["scenario"].get<std::string>());
    if (points.find(key) == points.end()) order.push_back(key);
    auto& p = points[key];
    if (row["status"] != "ok") continue;
    // A row whose metrics.json could not be read has no errors.
    const Json e = row.value("rms_theta_vs_nonlinear", Json());
    const Json en = row.value("rms_theta_vs_nonlinear_normalized", Json());
    if (!e.is_number() || !en.is_number() || !(en.get<double>() < 0.1) ||
        !(e.get<double>() > 0.0)) {
      continue;
    }
    p.push_back({row["dt"].get<double>(), e.get<double>()});
  }
  Json rows = Json::array();
  for (const auto& key : order) {
    Json row = {{"engine", key.first.substr(0, key.first.find(':'))},
                {"variant", key.first.substr(key.first.find(':') + 1)},
                {"scenario", key.second},
                {"nominal_order", nullptr},
                {"step_control", nullptr},
                {"observed_order", nullptr}};
    int nominal = 1;
    try {
      const Variant& v = *find_variant(key.first).variant;
      nominal = v.order;
      row["nominal_order"] = v.order;
      // Under accuracy control the error does not follow dt: no order.
      row["step_control"] = v.accuracy > 0.0 ? "accuracy" : "fixed";
      if (v.accuracy > 0.0) points[key].clear();
    } catch (const InputError&) {
      // merged on a machine without that engine
    }
    std::vector<Point> p = points[key];
    std::sort(p.begin(), p.end(), [](const Point& a, const Point& b) { return a.dt > b.dt; });
    // Round-off shows as an error that falls by less than the step ratio to
    // the power (nominal order - 1), or its square root for first order.
    std::size_t used = p.empty() ? 0 : 1;
    while (used < p.size()) {
      const double step_ratio = p[used - 1].dt / p[used].dt;
      const double least = std::max(std::sqrt(step_ratio), std::pow(step_ratio, nominal - 1));
      if (!(p[used - 1].error / p[used].error > least)) break;
      ++used;
    }
    row["points"] = used;
    row["dt_max"] = used > 0 ? Json(p[0].dt) : Json(nullptr);
    row["dt_min"] = used > 0 ? Json(p[used - 1].dt) : Json(nullptr);
    if (used >= 2) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (std::size_t i = 0; i < used; ++i) {
        const double x = std::log(p[i].dt), y = std::log(p[i].error);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
      }
      const double n = static_cast<double>(used);
      row["observed_order"] = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    }
    rows.push_back(row);
  }
  return rows;
}

namespace {

const std::vector<std::string> kSummaryColumns = {"engine",
                                                  "variant",
                                                  "scenario",
                                                  "dt",
                                                  "status",
                                                  "steps",
                                                  "wall_seconds",
                                                  "ns_per_step",
                                                  "rms_theta_vs_nonlinear",
                                                  "rms_theta_vs_nonlinear_normalized",
                                                  "rms_x_vs_nonlinear",
                                                  "rms_theta_vs_linear",
                                                  "energy_drift_final",
                                                  "energy_drift_max_abs",
                                                  "measured_omega_1",
                                                  "measured_omega_2",
                                                  "reference_omega_1",
                                                  "reference_omega_2",
                                                  "diverged_at",
                                                  "signal",
                                                  "message",
                                                  "folder"};

// summary.csv, summary.json and convergence.csv of the jobs.
void write_summary(const std::vector<Job>& jobs, const fs::path& out) {
  const Json rows = summary_rows(jobs, out);
  write_json((out / "summary.json").string(), rows);
  write_csv((out / "summary.csv").string(), kSummaryColumns, rows);
  write_csv((out / "convergence.csv").string(),
            {"engine", "variant", "scenario", "nominal_order", "step_control", "observed_order",
             "points", "dt_max", "dt_min"},
            convergence_rows(rows));
}

Json manifest(const SweepSpec& spec, const std::string& shard, const Json& engines) {
  return {{"modalbench_version", kModalbenchVersion},
          {"git_commit", kGitCommit},
          {"compiler", kCompiler},
          {"build_type", kBuildType},
          {"cxx_flags", kCxxFlags},
          {"cpu", cpu_model()},
          {"date", utc_now("%Y-%m-%dT%H:%M:%SZ")},
          {"inputs", spec_json(spec)},
          {"shard", shard.empty() ? Json(nullptr) : Json(shard)},
          {"engines", engines}};
}

Json engine_list() {
  Json out = Json::array();
  for (const Engine* e : registered_engines()) {
    out.push_back({{"name", e->name}, {"description", e->description}});
  }
  return out;
}

// Checks the results folder before any job starts.
void check_results_folder(const fs::path& out, const SweepSpec& spec, const std::string& shard,
                          bool resume) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) {
    throw InputError(fmt::format("--out {}: is not a folder", out.string()));
  }
  const auto m = read_json((out / "manifest.json").string());
  if (!m) {
    if (fs::directory_iterator(out, ec) != fs::directory_iterator()) {
      throw InputError(fmt::format(
          "--out {}: holds files but no sweep's manifest.json: choose an empty or new folder",
          out.string()));
    }
    return;
  }
  const bool same = (*m)["inputs"] == spec_json(spec) &&
                    (*m)["shard"] == (shard.empty() ? Json(nullptr) : Json(shard));
  if (!same) {
    throw InputError(fmt::format(
        "--out {}: holds another sweep's results (its manifest.json has other inputs or another "
        "shard): choose another folder",
        out.string()));
  }
  if (!resume) {
    throw InputError(fmt::format(
        "--out {}: holds this sweep's results already: add --resume to run what is missing, or "
        "choose another folder",
        out.string()));
  }
}

class Progress {
 public:
  Progress(std::size_t total) : total_(total), terminal_(::isatty(STDERR_FILENO) == 1) {}

  void job_done(const Json& status) {
    ++done_;
    const std::string s = status["status"].get<std::string>();
    if (s != "ok") ++failed_;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    if (terminal_) {
      fmt::print(stderr, "\rsweep: {}/{} jobs done, {} not ok, ETA {:.0f} s   ", done_, total_,
                 failed_, eta);
    } else {
      fmt::print(stderr, "sweep: [{}/{}] {} {} dt {}: {}{} ({:.2f} s)\n", done_, total_,
                 status["engine"].get<std::string>(), status["scenario"].get<std::string>(),
                 status["dt"].get<double>(), s,
                 status["message"].get<std::string>().empty()
                     ? ""
                     : ": " + status["message"].get<std::string>(),
                 status["wall_seconds"].get<double>());
    }
  }

  void finish() const {
    if (terminal_) fmt::print(stderr, "\n");
  }

 private:
  std::size_t total_;
  std::size_t done_ = 0;
  std::size_t failed_ = 0;
  bool terminal_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

int run_sweep(const SweepOptions& o) {
  SweepSpec spec;
  std::vector<std::string> engine_patterns;
  if (o.config.empty()) {
    read_config(default_sweep_toml(), "scenarios/default-sweep.toml (built in)", spec,
                engine_patterns);
  } else {
    std::ifstream in(o.config);
    if (!in) {
      throw InputError(
          fmt::format("--config {}: cannot read ({})", o.config, std::strerror(errno)));
    }
    std::stringstream text;
    text << in.rdbuf();
    read_config(text.str(), o.config, spec, engine_patterns);
  }
  if (!o.engines.empty()) engine_patterns = split_list(o.engines, "--engines");
  if (!o.scenarios.empty()) spec.scenarios = split_list(o.scenarios, "--scenarios");
  if (!o.dts.empty()) {
    spec.dts.clear();
    for (const std::string& d : split_list(o.dts, "--dt")) {
      spec.dts.push_back(positive_number(d, "--dt " + o.dts + ": " + d));
    }
  }
  if (!o.duration.empty()) spec.duration = positive_number(o.duration, "--duration");
  if (o.output_every < 0) {
    throw InputError(fmt::format("--output-every {}: must be >= 1", o.output_every));
  }
  if (o.output_every > 0) spec.output_every = o.output_every;
  spec.engines = expand_engines(engine_patterns);
  if (o.jobs < 0) throw InputError(fmt::format("--jobs {}: must be >= 1", o.jobs));
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t parallel = o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : cores;

  std::vector<Job> jobs = job_matrix(spec);
  if (!o.shard.empty()) {
    int index = 0, count = 0;
    char slash = 0;
    std::istringstream in(o.shard);
    if (!(in >> index >> slash >> count) || slash != '/' || !in.eof() || count < 1 || index < 1 ||
        index > count) {
      throw InputError(
          fmt::format("--shard {}: must be I/N with 1 <= I <= N, e.g. --shard 2/4", o.shard));
    }
    std::vector<Job> mine;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      if (static_cast<int>(i % static_cast<std::size_t>(count)) == index - 1)
        mine.push_back(jobs[i]);
    }
    jobs = std::move(mine);
  }
  const fs::path out(o.out);
  check_results_folder(out, spec, o.shard, o.resume);
  fs::create_directories(out);
  write_json((out / "manifest.json").string(), manifest(spec, o.shard, engine_list()));

  std::vector<Job> pending;
  for (const Job& job : jobs) {
    if (!(o.resume && fs::exists(out / job.folder / "status.json"))) pending.push_back(job);
  }
  fmt::print(stderr, "sweep: {} jobs ({} to run), {} at a time, into {}\n", jobs.size(),
             pending.size(), parallel, out.string());

  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);

  Progress progress(pending.size());
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  while ((next < pending.size() || !running.empty()) && g_interrupted == 0) {
    while (running.size() < parallel && next < pending.size() && g_interrupted == 0) {
      const Job& job = pending[next++];
      running[spawn_job(job, spec, out)] = {job, std::chrono::steady_clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      progress.job_done(finish_job(it->second, status, out));
      running.erase(it);
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    for (auto& [child, r] : running) {
      if (!r.timed_out && std::chrono::duration<double>(now - r.start).count() > spec.timeout) {
        r.timed_out = true;
        ::kill(child, SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  progress.finish();
  const int interrupted = g_interrupted.exchange(0);
  if (interrupted != 0) {
    // Stop the jobs still running; none of them is recorded, so --resume
    // runs them again. Every finished job's files are complete.
    for (const auto& [child, r] : running) ::kill(child, SIGKILL);
    for (const auto& [child, r] : running) waitpid(child, nullptr, 0);
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  write_summary(jobs, out);
  if (interrupted != 0) {
    fmt::print(stderr, "sweep: interrupted; {} jobs unfinished, run again with --resume\n",
               running.size() + (pending.size() - next));
    return 128 + interrupted;
  }
  fmt::print(stderr, "sweep: wrote {}/summary.csv, summary.json, convergence.csv, manifest.json\n",
             out.string());
  return 0;
}

Json rebuild_summary(const std::string& results_dir, const Json& manifest) {
  const std::vector<Job> jobs = job_matrix(spec_from_json(manifest.at("inputs")));
  return summary_rows(jobs, fs::path(results_dir));
}

int run_merge(const MergeOptions& o) {
  if (o.inputs.empty()) throw InputError("merge: name the results folders to merge");
  std::optional<Json> first;
  for (const std::string& in : o.inputs) {
    const auto m = read_json((fs::path(in) / "manifest.json").string());
    if (!m) throw InputError(fmt::format("{}: no sweep manifest.json here", in));
    if (first && (*m)["inputs"] != (*first)["inputs"]) {
      throw InputError(
          fmt::format("{}: its sweep has other inputs than {}'s: only shards of one "
                      "sweep merge",
                      in, o.inputs.front()));
    }
    if (!first) first = m;
  }
  const fs::path out(o.out);
  if (fs::exists(out / "manifest.json")) {
    throw InputError(fmt::format("--out {}: holds results already: choose a new folder", o.out));
  }
  fs::create_directories(out);
  const SweepSpec spec = spec_from_json((*first)["inputs"]);
  const std::vector<Job> jobs = job_matrix(spec);
  for (const std::string& in : o.inputs) {
    for (const Job& job : jobs) {
      const fs::path from = fs::path(in) / job.folder;
      if (!fs::exists(from / "status.json") || fs::exists(out / job.folder)) continue;
      fs::copy(from, out / job.folder, fs::copy_options::recursive);
    }
  }
  Json m = manifest(spec, "", (*first)["engines"]);
  m["merged_from"] = o.inputs;
  write_json((out / "manifest.json").string(), m);
  write_summary(jobs, out);
  fmt::print(stderr, "merge: {} folders into {}\n", o.inputs.size(), o.out);
  return 0;
}

}  // namespace modalbench::cli
