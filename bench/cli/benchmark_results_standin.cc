// STAND-IN, to be deleted when main's bench/cli/benchmark_results.cc is
// merged: a minimal implementation of benchmark_results.h so that the report
// links and its tests run before the real one lands. Not the project's
// parser of the benchmark JSON.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "bench/cli/benchmark_results.h"
#include "core/error.h"

namespace modalbench::cli {

const BenchmarkTiming* BenchmarkResults::find(std::string_view kind, std::string_view subject,
                                              std::string_view scenario, double dt) const {
  for (const BenchmarkTiming& t : timings) {
    if (t.kind == kind && t.subject == subject && t.scenario == scenario &&
        (dt == 0.0 || std::abs(t.dt - dt) <= 1e-12 * dt)) {
      return &t;
    }
  }
  return nullptr;
}

BenchmarkResults read_benchmark_results(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("--bench {}: cannot read", path));
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception&) {
    throw InputError(fmt::format("--bench {}: not valid JSON", path));
  }
  if (!j.contains("benchmarks") || !j["benchmarks"].is_array()) {
    throw InputError(fmt::format("--bench {}: no 'benchmarks' array", path));
  }
  BenchmarkResults r;
  r.path = path;
  if (j.contains("context")) {
    for (const auto& [k, v] : j["context"].items()) {
      r.context[k] = v.is_string() ? v.get<std::string>() : v.dump();
    }
  }
  std::map<std::string, std::vector<double>> times;
  std::map<std::string, BenchmarkTiming> by_name;
  std::vector<std::string> order;
  for (const Json& b : j["benchmarks"]) {
    if (b.value("run_type", "iteration") != "iteration") continue;
    const std::string name = b.value("run_name", b.value("name", ""));
    if (!by_name.count(name)) {
      BenchmarkTiming t;
      t.name = name;
      const auto s1 = name.find('/');
      t.kind = name.substr(0, s1);
      const auto s2 = name.find('/', s1 + 1);
      t.subject = name.substr(s1 + 1, s2 - s1 - 1);
      if (s2 != std::string::npos) {
        const auto s3 = name.find('/', s2 + 1);
        t.scenario = name.substr(s2 + 1, s3 == std::string::npos ? s3 : s3 - s2 - 1);
      }
      t.dt = b.value("dt", 0.0);
      t.error = b.value("error_message", "");
      by_name[name] = t;
      order.push_back(name);
    }
    if (!b.value("error_occurred", false)) {
      double ns = b.value("real_time", 0.0);
      const std::string unit = b.value("time_unit", "ns");
      if (unit == "us") ns *= 1e3;
      if (unit == "ms") ns *= 1e6;
      if (unit == "s") ns *= 1e9;
      times[name].push_back(ns);
    }
  }
  for (const std::string& name : order) {
    BenchmarkTiming t = by_name[name];
    std::vector<double> v = times[name];
    std::sort(v.begin(), v.end());
    t.repetitions = static_cast<int>(v.size());
    if (v.empty()) {
      t.ns_per_step = t.ns_min = t.ns_max = std::numeric_limits<double>::quiet_NaN();
    } else {
      t.ns_per_step =
          v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
      t.ns_min = v.front();
      t.ns_max = v.back();
    }
    r.timings.push_back(t);
  }
  return r;
}

WorkPrecision work_precision(const Json& summary, const BenchmarkResults& bench) {
  WorkPrecision w;
  w.rows = Json::array();
  for (const Json& row : summary) {
    const std::string subject = row.value("engine", "") + ":" + row.value("variant", "");
    const double dt = row.value("dt", 0.0);
    const BenchmarkTiming* t = bench.find("step", subject, row.value("scenario", ""), dt);
    if (t == nullptr || !std::isfinite(t->ns_per_step)) {
      ++w.unmatched;
      continue;
    }
    Json out = row;
    out["ns_per_step"] = t->ns_per_step;
    out["wall_seconds_per_simulated_second"] = t->ns_per_step * 1e-9 / dt;
    w.rows.push_back(out);
  }
  return w;
}

}  // namespace modalbench::cli
