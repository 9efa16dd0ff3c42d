#include "bench/sweep/spec.h"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/parse.h"
#include "scenarios/scenario.h"

namespace modalbench::sweep {

namespace {

std::string dt_text(double dt) { return fmt::format("{}", dt); }

std::string folder_name(const std::string& engine, const std::string& scenario, double dt) {
  std::string e = engine;
  std::replace(e.begin(), e.end(), ':', '-');
  return fmt::format("{}__{}__dt{}", e, scenario, dt_text(dt));
}

// Steps of dt between trajectory.csv's rows: the sweep's output_every, or
// about trajectory_rows rows.
std::int64_t output_stride(const Spec& spec, std::int64_t steps) {
  return spec.output_every > 0 ? spec.output_every
                               : std::max<std::int64_t>(1, steps / (spec.trajectory_rows - 1));
}

}  // namespace

std::vector<std::string> split_list(const std::string& text, const char* option) {
  std::vector<std::string> out;
  if (!text.empty() && text.back() == ',') {
    throw InputError(fmt::format("{} {}: an empty item in the list", option, text));
  }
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

namespace {

toml::table parse_toml(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

// A TOML value as the file gives it, for messages.
std::string toml_text(const toml::node& n) {
  std::ostringstream os;
  n.visit([&](const auto& v) { os << v; });
  return os.str();
}

void check_known_keys(const toml::table& t, const std::string& source) {
  const std::vector<std::string> known = {"engines",           "scenarios", "dt",
                                          "scenario_dt",       "duration",  "trajectory_rows",
                                          "trajectory_digits", "timeout",   "engine_options"};
  for (const auto& [key, value] : t) {
    if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
      const std::string near = closest_match(key.str(), known);
      throw InputError(fmt::format("{}: unknown key '{}'{} (allowed: {})", source, key.str(),
                                   near.empty() ? "" : fmt::format("; did you mean '{}'?", near),
                                   fmt::join(known, ", ")));
    }
  }
}

// A non-empty list of strings.
std::vector<std::string> strings(const toml::table& t, const std::string& source, const char* key) {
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
}

// A list of time steps: `key` names it in errors.
std::vector<double> time_steps(const toml::node* n, const std::string& source,
                               const std::string& key) {
  const toml::array* a = n == nullptr ? nullptr : n->as_array();
  if (a == nullptr || a->empty()) {
    throw InputError(fmt::format("{}: {} must be a non-empty list of time steps", source, key));
  }
  std::vector<double> out;
  for (const auto& v : *a) {
    const std::optional<double> d = v.value<double>();
    if (!d || !(*d > 0.0) || !std::isfinite(*d)) {
      throw InputError(fmt::format("{}: {} holds {}: every time step must be a positive number",
                                   source, key,
                                   d ? fmt::format("{}", *d) : std::string("a non-number")));
    }
    out.push_back(*d);
  }
  return out;
}

// [scenario_dt]: a scenario's own time steps, for scenarios of the sweep.
void read_scenario_dts(const toml::table& t, const std::string& source, Spec& spec) {
  spec.scenario_dts.clear();
  const toml::node* n = t.get("scenario_dt");
  if (n == nullptr) return;
  const toml::table* table = n->as_table();
  if (table == nullptr) {
    throw InputError(fmt::format(
        "{}: scenario_dt must be a table of a scenario's own time steps, e.g. [scenario_dt] "
        "resonance = [1e-2, 1e-3]",
        source));
  }
  for (const auto& [key, value] : *table) {
    const std::string name(key.str());
    if (std::find(spec.scenarios.begin(), spec.scenarios.end(), name) == spec.scenarios.end()) {
      throw InputError(fmt::format("{}: scenario_dt.{}: '{}' is not in scenarios ({})", source,
                                   name, name, fmt::join(spec.scenarios, ", ")));
    }
    spec.scenario_dts[name] = time_steps(&value, source, "scenario_dt." + name);
  }
}

// An optional number setting in (lo, hi]; `allowed` says so in errors.
std::optional<double> number_setting(const toml::table& t, const std::string& source,
                                     const char* key, double lo, double hi, const char* allowed) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return std::nullopt;
  const std::optional<double> v = n->is_number() ? n->value<double>() : std::nullopt;
  if (!v || !std::isfinite(*v) || !(*v > lo) || *v > hi) {
    throw InputError(fmt::format("{}: {} = {}: must be {}", source, key, toml_text(*n), allowed));
  }
  return v;
}

// An optional whole-number setting in [lo, hi].
std::optional<std::int64_t> whole_setting(const toml::table& t, const std::string& source,
                                          const char* key, std::int64_t lo, std::int64_t hi,
                                          const char* allowed) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return std::nullopt;
  const std::optional<std::int64_t> v = n->is_integer() ? n->value<std::int64_t>() : std::nullopt;
  if (!v || *v < lo || *v > hi) {
    throw InputError(fmt::format("{}: {} = {}: must be {}", source, key, toml_text(*n), allowed));
  }
  return v;
}

// The optional settings: each, when present, of its type and in its range.
void read_settings(const toml::table& t, const std::string& source, Spec& spec) {
  if (auto d = number_setting(t, source, "duration", 0.0, 1e300, "a positive number of seconds")) {
    spec.duration = *d;
  }
  if (auto r = whole_setting(t, source, "trajectory_rows", 2, limits::kMaxSteps + 1,
                             "a whole number of rows >= 2")) {
    spec.trajectory_rows = *r;
  }
  if (auto d = whole_setting(t, source, "trajectory_digits", 0, 17,
                             "a whole number from 0 (exact) to 17")) {
    spec.trajectory_digits = static_cast<int>(*d);
  }
  if (auto s = number_setting(t, source, "timeout", 0.0, 604800.0,
                              "a number of seconds, > 0 and at most a week")) {
    spec.timeout = *s;
  }
}

// One engine option of the file, `scope` "" for every variant.
void add_engine_option(Spec& spec, const std::string& source, const std::string& scope,
                       const std::string& name, const toml::node& v) {
  const std::string where = scope.empty()
                                ? fmt::format("{}: engine_options.{}", source, name)
                                : fmt::format("{}: engine_options.\"{}\".{}", source, scope, name);
  std::string value;
  if (v.is_integer()) {
    value = fmt::format("{}", v.as_integer()->get());
  } else if (v.is_floating_point()) {
    value = fmt::format("{}", v.as_floating_point()->get());
  } else if (v.is_string()) {
    value = v.as_string()->get();
  } else {
    throw InputError(fmt::format("{} = {}: must be a number or a string", where, toml_text(v)));
  }
  if (value.empty()) throw InputError(fmt::format("{} = \"\": is empty", where));
  spec.engine_options.push_back({scope, name, value, false, where + " = " + value});
}

// The engine options: [engine_options] name = value (every variant), and
// tables of an engine's or a variant's.
void read_engine_options(const toml::table& t, const std::string& source, Spec& spec) {
  spec.engine_options.clear();
  const toml::node* n = t.get("engine_options");
  if (n == nullptr) return;
  const toml::table* table = n->as_table();
  if (table == nullptr) {
    throw InputError(fmt::format(
        "{}: engine_options = {}: must be a table, e.g. [engine_options.\"ode:quickstep\"] "
        "iterations = 100",
        source, toml_text(*n)));
  }
  for (const auto& [key, value] : *table) {
    if (const toml::table* scoped = value.as_table()) {
      for (const auto& [name, v] : *scoped) {
        if (v.is_table()) {
          throw InputError(fmt::format(
              "{}: engine_options.\"{}\".{}: a table in a table; name a variant with quotes, "
              "[engine_options.\"{}:{}\"]",
              source, key.str(), name.str(), key.str(), name.str()));
        }
        add_engine_option(spec, source, std::string(key.str()), std::string(name.str()), v);
      }
    } else {
      add_engine_option(spec, source, "", std::string(key.str()), value);
    }
  }
}

}  // namespace

// The sweep file: engines, scenarios, dt, and optionally scenario_dt,
// duration, trajectory_rows, trajectory_digits, timeout, engine_options.
void read_sweep_file(std::string_view text, const std::string& source, Spec& spec,
                     std::vector<std::string>& engine_patterns) {
  const toml::table t = parse_toml(text, source);
  check_known_keys(t, source);
  engine_patterns = strings(t, source, "engines");
  spec.scenarios = strings(t, source, "scenarios");
  spec.dts = time_steps(t.get("dt"), source, "dt");
  read_scenario_dts(t, source, spec);
  read_settings(t, source, spec);
  read_engine_options(t, source, spec);
}

EngineOption parse_engine_option(const std::string& item) {
  const auto eq = item.find('=');
  const std::string left = eq == std::string::npos ? item : item.substr(0, eq);
  const auto colon = left.rfind(':');
  EngineOption o;
  o.scope = colon == std::string::npos ? "" : left.substr(0, colon);
  o.name = colon == std::string::npos ? left : left.substr(colon + 1);
  o.value = eq == std::string::npos ? "" : item.substr(eq + 1);
  o.command_line = true;
  o.source = "--engine-opt " + item;
  if (eq == std::string::npos || o.name.empty() || o.value.empty() ||
      (colon != std::string::npos && o.scope.empty())) {
    throw InputError(
        fmt::format("--engine-opt {}: expected [ENGINE[:VARIANT]:]NAME=VALUE, e.g. --engine-opt "
                    "iterations=100 or --engine-opt ode:quickstep:iterations=100",
                    item));
  }
  return o;
}

const std::vector<double>& dts_of(const Spec& spec, const std::string& scenario) {
  const auto it = spec.scenario_dts.find(scenario);
  return it == spec.scenario_dts.end() ? spec.dts : it->second;
}

// Every job of the matrix, engine-major, in a fixed order (shards and
// resumes depend on it). Scenarios are resolved here, so a bad one stops the
// sweep before any job starts.
std::vector<Job> job_matrix(const Spec& spec) {
  std::vector<Job> jobs;
  std::map<std::string, std::size_t> by_folder;  // folder -> job
  const std::string sweep = sweep_digest(spec);
  for (const std::string& engine : spec.engines) {
    for (const std::string& scenario : spec.scenarios) {
      for (double dt : dts_of(spec, scenario)) {
        std::vector<Override> overrides = {{"dt", dt_text(dt), "--dt"}};
        if (spec.duration) overrides.push_back({"duration", dt_text(*spec.duration), "--duration"});
        const Scenario s = find_scenario(scenario, overrides);
        Job job{engine,
                scenario,
                s.name,
                s,
                dt,
                s.steps(dt),
                folder_name(engine, s.name, dt),
                options_for(spec, engine),
                {engine, s.name, scenario_digest(s), dt, s.duration,
                 output_stride(spec, s.steps(dt)), sweep}};
        // Two jobs of one folder would overwrite each other, the survivor
        // depending on --jobs: the matrix is refused, naming both.
        const auto [it, fresh] = by_folder.emplace(job.folder, jobs.size());
        if (!fresh) {
          const Job& other = jobs[it->second];
          throw InputError(
              other.scenario != job.scenario
                  ? fmt::format("scenarios: '{}' and '{}' are both named '{}': their jobs would "
                                "share the results folder {}; give each scenario a name of its "
                                "own (its file's `name`)",
                                other.scenario, job.scenario, job.scenario_name, job.folder)
                  : fmt::format("the matrix holds {} on '{}' at dt {} twice (dt {} and {} are one "
                                "step; scenarios '{}' and '{}'): each job needs a folder of its "
                                "own; list each scenario and time step once",
                                engine, job.scenario_name, dt_text(dt), dt_text(other.dt),
                                dt_text(dt), other.scenario, job.scenario));
        }
        jobs.push_back(std::move(job));
      }
    }
  }
  return jobs;
}

std::vector<Job> shard_jobs(const std::vector<Job>& jobs, const std::string& shard) {
  int index = 0, count = 0;
  char slash = 0;
  std::istringstream in(shard);
  if (!(in >> index >> slash >> count) || slash != '/' || !in.eof() || count < 1 || index < 1 ||
      index > count) {
    throw InputError(
        fmt::format("--shard {}: must be I/N with 1 <= I <= N, e.g. --shard 2/4", shard));
  }
  std::vector<Job> mine;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(count)) == index - 1) mine.push_back(jobs[i]);
  }
  return mine;
}

}  // namespace modalbench::sweep
