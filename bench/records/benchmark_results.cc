#include "bench/records/benchmark_results.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "core/error.h"
#include "core/input_file.h"
#include "core/parse.h"

namespace modalbench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Google Benchmark's time units, in ns.
double ns_per_unit(const std::string& path, const std::string& name, const std::string& unit) {
  if (unit == "ns") return 1.0;
  if (unit == "us") return 1e3;
  if (unit == "ms") return 1e6;
  if (unit == "s") return 1e9;
  throw InputError(fmt::format("{}: benchmark '{}': time_unit '{}' is not one of ns, us, ms, s",
                               path, name, unit));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The quantile `p` of sorted values, interpolated linearly between the two
// nearest (the usual definition, numpy's default).
double quantile(const std::vector<double>& sorted, double p) {
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  if (lo + 1 >= sorted.size()) return sorted.back();
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]);
}

// (Q3 - Q1) / median of the repetitions' times; unknown with fewer than two.
std::optional<double> relative_spread(std::vector<double> ns, double median_ns) {
  if (ns.size() < 2 || !std::isfinite(median_ns) || median_ns <= 0.0) return std::nullopt;
  std::sort(ns.begin(), ns.end());
  return (quantile(ns, 0.75) - quantile(ns, 0.25)) / median_ns;
}

// A load average as modalbench-bench writes it: "0.52 0.61 0.70".
std::optional<std::array<double, 3>> load_average(const std::map<std::string, std::string>& context,
                                                  const std::string& key, const std::string& path) {
  const auto it = context.find(key);
  if (it == context.end()) return std::nullopt;
  std::istringstream in(it->second);
  std::array<double, 3> load{};
  std::string rest;
  for (double& l : load) {
    if (!(in >> l) || !std::isfinite(l) || l < 0.0) {
      in.setstate(std::ios::failbit);
      break;
    }
  }
  if (!in || (in >> rest)) {
    throw InputError(
        fmt::format("{}: context '{}': '{}' is not three load averages (over 1, 5 and 15 minutes)",
                    path, key, it->second));
  }
  return load;
}

// The load averages before and after the run, from the context.
void read_load_averages(BenchmarkResults& r, const Json& context) {
  r.load_before = load_average(r.context, "load_average_before", r.path);
  r.load_after = load_average(r.context, "load_average_after", r.path);
  // Google Benchmark's own "load_avg", taken as the run starts, in a file
  // written before modalbench-bench recorded its own.
  if (!r.load_before && context.contains("load_avg")) {
    const Json& l = context["load_avg"];
    if (l.is_array() && l.size() == 3 && l[0].is_number() && l[1].is_number() && l[2].is_number()) {
      r.load_before = {l[0].get<double>(), l[1].get<double>(), l[2].get<double>()};
    }
  }
}

// "step/mujoco:euler/paper/dt=0.01" -> kind, subject, scenario.
void split_name(BenchmarkTiming& t) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = t.name.find('/', start);
    parts.push_back(t.name.substr(start, slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  t.kind = parts[0];
  if (t.kind == "reference") {  // "reference/build/paper/100s": all of it after the kind
    if (parts.size() > 1) t.subject = t.name.substr(t.kind.size() + 1);
    return;
  }
  if (parts.size() > 1) t.subject = parts[1];
  if (parts.size() > 2) t.scenario = parts[2];
}

// The runs of one benchmark as the JSON lists them.
struct Runs {
  std::vector<double> ns;  // each iteration run's cpu time per iteration
  std::map<std::string, std::vector<double>> counters;  // likewise
  std::map<std::string, double> median_counters;        // the median aggregate's
  double median_ns = kNaN;
  double dt = 0.0;
  int repetitions = 0;
  std::string error;
};

const Json& field(const Json& j, const char* name, const std::string& path,
                  const std::string& where) {
  if (!j.contains(name)) {
    throw InputError(
        fmt::format("{}: {}: no field '{}' (not Google Benchmark's JSON?)", path, where, name));
  }
  return j[name];
}

// `text` with each bare NaN, nan, inf, -inf, Infinity or -Infinity outside
// the strings replaced by null.
std::string non_finite_as_null(const std::string& text) {
  static constexpr std::string_view kTokens[] = {"-Infinity", "Infinity", "-inf", "inf",
                                                 "-nan",      "nan",      "NaN",  "-NaN"};
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[++i];
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') in_string = true;
    bool replaced = false;
    for (std::string_view token : kTokens) {
      if (text.compare(i, token.size(), token) == 0) {
        out += "null";
        i += token.size() - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += c;
  }
  return out;
}

}  // namespace

const BenchmarkTiming* BenchmarkResults::find(std::string_view kind, std::string_view subject,
                                              std::string_view scenario, double dt) const {
  for (const BenchmarkTiming& t : timings) {
    if (t.kind != kind || t.subject != subject || t.scenario != scenario) continue;
    if (dt > 0.0 && !(std::abs(t.dt - dt) <= 1e-9 * dt)) continue;
    return &t;
  }
  return nullptr;
}

BenchmarkResults read_benchmark_results(const std::string& path) {
  const std::string label = printable(path);
  // Google Benchmark writes a NaN or infinite value (a counter's
  // coefficient of variation when its mean is 0) as a bare NaN, inf or
  // -inf, which JSON does not have: read those values as null.
  Json j;
  try {
    j = parse_json_text(non_finite_as_null(read_input_file(path, input_kinds::kBenchmark)), label);
  } catch (const InputError& e) {
    if (std::string_view(e.what()).find(": is not JSON (") == std::string_view::npos) throw;
    throw InputError(
        fmt::format("{}; write it with modalbench-bench --benchmark_format=json or "
                    "--benchmark_out=FILE",
                    e.what()));
  }
  if (!j.is_object()) throw InputError(fmt::format("{}: not Google Benchmark's JSON", label));
  const JsonField top(j, label);
  BenchmarkResults r;
  r.path = path;
  const Json& context = field(j, "context", label, "the top level");
  for (const auto& [key, value] : context.items()) {
    if (value.is_string()) {
      r.context[key] = value.get<std::string>();
    } else if (value.is_primitive()) {
      r.context[key] = value.dump(-1, ' ', false, Json::error_handler_t::replace);
    }
  }
  field(j, "benchmarks", label, "the top level");
  const JsonField benchmarks = top["benchmarks"];
  if (!benchmarks.json().is_array()) {
    throw InputError(fmt::format("{}: 'benchmarks' is not an array", label));
  }

  std::vector<std::string> order;  // first appearance
  std::map<std::string, Runs> runs;
  for (std::size_t i = 0; i < benchmarks.size(); ++i) {
    const JsonField b = benchmarks.element(i);
    const std::string where = fmt::format("benchmarks[{}]", i);
    if (!b.json().is_object()) b.fail("an object");
    if (!b.has("run_name")) field(b.json(), "name", label, where);
    std::string name = b.has("run_name") ? b["run_name"].string() : b["name"].string();
    // A benchmark timed by an external engine's driver is Google
    // Benchmark's manual time, which it marks in the name: the benchmark is
    // the same one without the mark.
    constexpr std::string_view kManual = "/manual_time";
    if (name.ends_with(kManual)) name.resize(name.size() - kManual.size());
    if (!runs.contains(name)) order.push_back(name);
    Runs& run = runs[name];
    if (b.has("error_occurred") && b["error_occurred"].boolean()) {
      run.error = b.has("error_message") ? b["error_message"].string() : "error";
      continue;
    }
    const std::string unit = b.has("time_unit") ? b["time_unit"].string() : "ns";
    // Its time is the driver's clock (the real time Google Benchmark was
    // given); the harness's own CPU time is only its wait.
    const bool by_driver = b.has("driver_timed") && b.json()["driver_timed"].is_number() &&
                           b["driver_timed"].number() == 1.0;
    const char* time_field = by_driver ? "real_time" : "cpu_time";
    field(b.json(), time_field, label, where);
    const double ns = b[time_field].number() * ns_per_unit(label, name, unit);
    const bool aggregate = b.has("run_type") && b["run_type"].string() == "aggregate";
    // The step from an iteration run's counter: an aggregate's "dt" is that
    // statistic of the counter (the coefficient of variation's is 0).
    if (!aggregate && b.has("dt") && b.json()["dt"].is_number()) run.dt = b["dt"].number();
    const bool median_run =
        aggregate && b.has("aggregate_name") && b["aggregate_name"].string() == "median";
    if (median_run) run.median_ns = ns;
    if (aggregate) {
      const int repetitions =
          b.has("repetitions") ? static_cast<int>(b["repetitions"].integer(0, 1'000'000'000)) : 0;
      run.repetitions = std::max(run.repetitions, repetitions);
    } else {
      run.ns.push_back(ns);
    }
    // The user counters: every other number in the object.
    static const std::set<std::string> kFields = {"family_index", "per_family_instance_index",
                                                  "repetitions",  "repetition_index",
                                                  "threads",      "iterations",
                                                  "real_time",    "cpu_time"};
    for (const auto& [key, value] : b.json().items()) {
      if (!value.is_number() || kFields.contains(key)) continue;
      if (median_run) {
        run.median_counters[key] = value.get<double>();
      } else if (!aggregate) {
        run.counters[key].push_back(value.get<double>());
      }
    }
  }
  for (const std::string& name : order) {
    const Runs& run = runs[name];
    BenchmarkTiming t;
    t.name = name;
    split_name(t);
    t.dt = run.dt;
    t.error = run.error;
    if (!run.error.empty()) {
      t.ns_per_step = t.ns_min = t.ns_max = kNaN;
    } else {
      t.ns_per_step = !std::isnan(run.median_ns) ? run.median_ns
                      : run.ns.empty()           ? kNaN
                                                 : median(run.ns);
      if (run.ns.empty()) {
        t.ns_min = t.ns_max = t.ns_per_step;
      } else {
        t.ns_min = *std::min_element(run.ns.begin(), run.ns.end());
        t.ns_max = *std::max_element(run.ns.begin(), run.ns.end());
      }
      t.repetitions = std::max(run.repetitions, static_cast<int>(run.ns.size()));
      t.spread = relative_spread(run.ns, t.ns_per_step);
      t.counters = run.median_counters;
      for (const auto& [key, values] : run.counters) {
        if (!t.counters.contains(key)) t.counters[key] = median(values);
      }
    }
    // The counter's median over the repetitions: a run's benchmarks either
    // all carry it or none does.
    const auto driver = t.counters.find("driver_timed");
    t.driver_timed = driver != t.counters.end() && driver->second == 1.0;
    r.timings.push_back(std::move(t));
  }
  read_load_averages(r, context);
  return r;
}

bool driver_timed(const BenchmarkResults& bench, std::string_view subject) {
  return std::any_of(bench.timings.begin(), bench.timings.end(), [&](const BenchmarkTiming& t) {
    return t.subject == subject && t.driver_timed;
  });
}

std::optional<double> tie_allowance_ns(const BenchmarkTiming& a, const BenchmarkTiming& b) {
  if (!a.error.empty() || !b.error.empty() || !a.spread || !b.spread) return std::nullopt;
  if (!std::isfinite(a.ns_per_step) || !std::isfinite(b.ns_per_step)) return std::nullopt;
  return 0.5 * (*a.spread * a.ns_per_step + *b.spread * b.ns_per_step);
}

Tie timings_tie(const BenchmarkTiming& a, const BenchmarkTiming& b) {
  const std::optional<double> allowance = tie_allowance_ns(a, b);
  if (!allowance) return Tie::kCannotTell;
  return std::abs(a.ns_per_step - b.ns_per_step) <= *allowance ? Tie::kTie : Tie::kDiffer;
}

std::vector<ColumnDisagreement> column_disagreements(const BenchmarkResults& bench) {
  auto by_name = [&](const std::string& name) -> const BenchmarkTiming* {
    for (const BenchmarkTiming& t : bench.timings) {
      if (t.name == name) return t.error.empty() && std::isfinite(t.ns_per_step) ? &t : nullptr;
    }
    return nullptr;
  };
  // Each (part, whole) pair of kinds, checked once per subject and scenario.
  // Not engine_step against step: the two run the same engine step, with
  // code laid out differently, and overhead/ times them side by side.
  static constexpr std::pair<std::string_view, std::string_view> kPairs[] = {
      {"step", "step_readback"}, {"engine_step", "step_readback"}};
  std::vector<ColumnDisagreement> found;
  std::set<std::pair<std::string, std::string>> seen;
  for (const BenchmarkTiming& t : bench.timings) {
    if (t.kind != "engine_step" && t.kind != "step_readback") continue;
    if (!seen.emplace(t.subject, t.scenario).second) continue;
    for (const auto& [part_kind, whole_kind] : kPairs) {
      const BenchmarkTiming* part =
          by_name(fmt::format("{}/{}/{}", part_kind, t.subject, t.scenario));
      const BenchmarkTiming* whole =
          by_name(fmt::format("{}/{}/{}", whole_kind, t.subject, t.scenario));
      if (part == nullptr || whole == nullptr || part->ns_per_step <= whole->ns_per_step) continue;
      const Tie verdict = timings_tie(*part, *whole);
      if (verdict == Tie::kTie) continue;
      ColumnDisagreement d;
      d.subject = t.subject;
      d.scenario = t.scenario;
      d.part = part->name;
      d.whole = whole->name;
      d.part_ns = part->ns_per_step;
      d.whole_ns = whole->ns_per_step;
      d.excess = part->ns_per_step / whole->ns_per_step - 1.0;
      if (const std::optional<double> a = tie_allowance_ns(*part, *whole)) {
        d.allowed = *a / whole->ns_per_step;
      }
      d.verdict = verdict;
      found.push_back(std::move(d));
    }
  }
  return found;
}

std::optional<double> median_spread(const BenchmarkResults& bench, std::string_view kind) {
  std::vector<double> spreads;
  for (const BenchmarkTiming& t : bench.timings) {
    if ((kind.empty() || t.kind == kind) && t.spread) spreads.push_back(*t.spread);
  }
  if (spreads.empty()) return std::nullopt;
  return median(std::move(spreads));
}

WorkPrecision work_precision(const Json& summary, const BenchmarkResults& bench) {
  WorkPrecision wp;
  wp.rows = Json::array();
  for (const Json& row : summary) {
    const std::string variant =
        fmt::format("{}:{}", row.value("engine", ""), row.value("variant", ""));
    const std::string scenario = row.value("scenario", "");
    const double dt = row.value("dt", 0.0);
    const BenchmarkTiming* t = bench.find("step", variant, scenario, dt);
    if (t == nullptr) {
      ++wp.unmatched;
      continue;
    }
    Json out = {{"engine", row.value("engine", "")},
                {"variant", row.value("variant", "")},
                {"scenario", scenario},
                {"dt", dt},
                {"status", row.value("status", "")},
                {"rms_theta_vs_nonlinear", row.value("rms_theta_vs_nonlinear", Json(nullptr))}};
    if (t->error.empty()) {
      out["ns_per_step"] = t->ns_per_step;
      // CPU seconds per simulated second: the cost of a second of motion.
      out["cpu_seconds_per_simulated_second"] = t->ns_per_step * 1e-9 / dt;
      out["real_time_factor"] = dt / (t->ns_per_step * 1e-9);
    } else {
      out["ns_per_step"] = nullptr;
      out["cpu_seconds_per_simulated_second"] = nullptr;
      out["real_time_factor"] = nullptr;
    }
    out["benchmark"] = t->name;
    out["benchmark_error"] = t->error;
    wp.rows.push_back(std::move(out));
  }
  return wp;
}

}  // namespace modalbench
