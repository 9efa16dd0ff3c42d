#include "bench/sweep/spec.h"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/parse.h"
#include "engines/registry.h"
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

Spec spec_from_json(const Json& j) {
  Spec s;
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
std::vector<Job> job_matrix(const Spec& spec) {
  std::vector<Job> jobs;
  for (const std::string& engine : spec.engines) {
    for (const std::string& scenario : spec.scenarios) {
      for (double dt : spec.dts) {
        std::vector<Override> overrides = {{"dt", dt_text(dt), "--dt"}};
        if (spec.duration) overrides.push_back({"duration", dt_text(*spec.duration), "--duration"});
        const Scenario s = find_scenario(scenario, overrides);
        jobs.push_back(
            {engine, scenario, s.name, s, dt, s.steps(dt), folder_name(engine, s.name, dt)});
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
