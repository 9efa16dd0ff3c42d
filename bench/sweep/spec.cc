#include "bench/sweep/spec.h"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/parse.h"
#include "engines/registry.h"
#include "engines/run.h"
#include "scenarios/scenario.h"

namespace modalbench::sweep {

namespace {

std::string dt_text(double dt) { return fmt::format("{}", dt); }

std::string folder_name(const std::string& engine, const std::string& scenario, double dt) {
  std::string e = engine;
  std::replace(e.begin(), e.end(), ':', '-');
  return fmt::format("{}__{}__dt{}", e, scenario, dt_text(dt));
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

// The sweep file: engines, scenarios, dt, and optionally duration,
// trajectory_rows, timeout.
void read_sweep_file(std::string_view text, const std::string& source, Spec& spec,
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
  // The optional settings: each, when present, of its type and in its range.
  auto text_of = [](const toml::node& n) {
    std::ostringstream os;
    n.visit([&](const auto& v) { os << v; });
    return os.str();
  };
  auto number = [&](const char* key, double lo, double hi,
                    const char* allowed) -> std::optional<double> {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    const std::optional<double> v = n->is_number() ? n->value<double>() : std::nullopt;
    if (!v || !std::isfinite(*v) || !(*v > lo) || *v > hi) {
      throw InputError(fmt::format("{}: {} = {}: must be {}", source, key, text_of(*n), allowed));
    }
    return v;
  };
  auto whole = [&](const char* key, std::int64_t lo, std::int64_t hi,
                   const char* allowed) -> std::optional<std::int64_t> {
    const toml::node* n = t.get(key);
    if (n == nullptr) return std::nullopt;
    const std::optional<std::int64_t> v = n->is_integer() ? n->value<std::int64_t>() : std::nullopt;
    if (!v || *v < lo || *v > hi) {
      throw InputError(fmt::format("{}: {} = {}: must be {}", source, key, text_of(*n), allowed));
    }
    return v;
  };
  if (auto d = number("duration", 0.0, 1e300, "a positive number of seconds")) spec.duration = *d;
  if (auto r = whole("trajectory_rows", 2, kMaxSteps + 1, "a whole number of rows >= 2")) {
    spec.trajectory_rows = *r;
  }
  if (auto d = whole("trajectory_digits", 0, 17, "a whole number from 0 (exact) to 17")) {
    spec.trajectory_digits = static_cast<int>(*d);
  }
  if (auto s = number("timeout", 0.0, 604800.0, "a number of seconds, > 0 and at most a week")) {
    spec.timeout = *s;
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

Json spec_json(const Spec& spec) {
  return {{"engines", spec.engines},
          {"scenarios", spec.scenarios},
          {"dt", spec.dts},
          {"duration", spec.duration ? Json(*spec.duration) : Json(nullptr)},
          {"trajectory_rows", spec.trajectory_rows},
          {"trajectory_digits", spec.trajectory_digits},
          {"output_every", spec.output_every},
          {"timeout", spec.timeout}};
}

Spec spec_from_json(const JsonField& j) {
  Spec s;
  s.engines = j["engines"].strings();
  s.scenarios = j["scenarios"].strings();
  s.dts = j["dt"].positives();
  if (j.has("duration")) s.duration = j["duration"].positive();
  s.trajectory_rows = j["trajectory_rows"].integer(2, kMaxSteps);
  s.trajectory_digits = static_cast<int>(j["trajectory_digits"].integer(0, 17));
  s.output_every = j["output_every"].integer(0, kMaxSteps);
  s.timeout = j["timeout"].positive();
  return s;
}

// Every job of the matrix, engine-major, in a fixed order (shards and
// resumes depend on it). Scenarios are resolved here, so a bad one stops the
// sweep before any job starts.
std::vector<Job> job_matrix(const Spec& spec) {
  std::vector<Job> jobs;
  std::map<std::string, std::size_t> by_folder;  // folder -> job
  for (const std::string& engine : spec.engines) {
    for (const std::string& scenario : spec.scenarios) {
      for (double dt : spec.dts) {
        std::vector<Override> overrides = {{"dt", dt_text(dt), "--dt"}};
        if (spec.duration) overrides.push_back({"duration", dt_text(*spec.duration), "--duration"});
        const Scenario s = find_scenario(scenario, overrides);
        Job job{engine, scenario, s.name, s, dt, s.steps(dt), folder_name(engine, s.name, dt)};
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
