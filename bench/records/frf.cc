#include "bench/records/frf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "scenarios/scenario.h"

namespace modalbench {

const std::vector<std::string> kFrfPointStatuses = {"ok", "diverged", "crashed", "timed_out",
                                                    "failed"};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A value the file holds as null when it is not finite.
Json finite_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// A number, or NaN where the file holds null.
double number_or_nan(const JsonField& j) {
  const Json& v = j.number_or_null();
  return v.is_null() ? kNaN : v.get<double>();
}

// A member that older files lack: NaN (unknown) when absent, else a number or null.
double optional_member(const JsonField& j, const char* key) {
  return j.json().is_object() && j.json().contains(key) ? number_or_nan(j[key]) : kNaN;
}

Json peak_json(const FrfPeak& p) {
  if (!p.found) return {{"found", false}, {"omega", nullptr}, {"height", nullptr}};
  return {
      {"found", true}, {"omega", finite_or_null(p.omega)}, {"height", finite_or_null(p.height)}};
}

FrfPeak read_peak(const JsonField& j) {
  FrfPeak p;
  p.found = j["found"].boolean();
  p.omega = number_or_nan(j["omega"]);
  p.height = number_or_nan(j["height"]);
  return p;
}

Json point_json(const FrfPoint& p) {
  return {{"omega", p.omega},
          {"status", p.status},
          {"message", p.message},
          {"settle_seconds", p.settle_seconds},
          {"fit_periods", p.fit_periods},
          {"fit_seconds", p.fit_seconds},
          {"steps", p.steps}};
}

FrfPoint read_point(const JsonField& j) {
  FrfPoint p;
  p.omega = j["omega"].positive();
  p.status = j["status"].string();
  if (std::find(kFrfPointStatuses.begin(), kFrfPointStatuses.end(), p.status) ==
      kFrfPointStatuses.end()) {
    j["status"].fail(fmt::format("one of {}", fmt::join(kFrfPointStatuses, ", ")));
  }
  p.message = j["message"].string();
  p.settle_seconds = j["settle_seconds"].number();
  p.fit_periods = static_cast<int>(j["fit_periods"].integer(1, std::numeric_limits<int>::max()));
  p.fit_seconds = j["fit_seconds"].number();
  p.steps = j["steps"].integer(0, limits::kMaxSteps);
  return p;
}

Json mode_json(const FrfModePeaks& m) {
  return {{"mode", m.mode},
          {"omega_rad_s", finite_or_null(m.omega_rad_s)},
          {"natural_omega_rad_s", finite_or_null(m.natural_omega_rad_s)},
          {"damped_omega_rad_s", finite_or_null(m.damped_omega_rad_s)},
          {"zeta", finite_or_null(m.zeta)},
          {"exact", peak_json(m.exact)},
          {"engine", peak_json(m.engine)},
          {"reference", peak_json(m.reference)},
          {"exact_sampled", peak_json(m.exact_sampled)},
          {"engine_shift", finite_or_null(m.engine_shift)},
          {"engine_height_error", finite_or_null(m.engine_height_error)},
          {"reference_shift", finite_or_null(m.reference_shift)},
          {"reference_height_error", finite_or_null(m.reference_height_error)},
          {"grid_shift", finite_or_null(m.grid_shift)},
          {"grid_height_error", finite_or_null(m.grid_height_error)}};
}

FrfModePeaks read_mode(const JsonField& j) {
  FrfModePeaks m;
  m.mode = static_cast<int>(j["mode"].integer(1, 2));
  // Files written before the frequencies were named as `analyze` names
  // them hold others under other names: these are unknown there.
  m.omega_rad_s = optional_member(j, "omega_rad_s");
  m.natural_omega_rad_s = optional_member(j, "natural_omega_rad_s");
  m.damped_omega_rad_s = optional_member(j, "damped_omega_rad_s");
  m.zeta = number_or_nan(j["zeta"]);
  m.exact = read_peak(j["exact"]);
  m.engine = read_peak(j["engine"]);
  m.reference = read_peak(j["reference"]);
  m.exact_sampled = read_peak(j["exact_sampled"]);
  m.engine_shift = number_or_nan(j["engine_shift"]);
  m.engine_height_error = number_or_nan(j["engine_height_error"]);
  m.reference_shift = number_or_nan(j["reference_shift"]);
  m.reference_height_error = number_or_nan(j["reference_height_error"]);
  m.grid_shift = number_or_nan(j["grid_shift"]);
  m.grid_height_error = number_or_nan(j["grid_height_error"]);
  return m;
}

}  // namespace

Json to_json(const FrfRecord& f) {
  Json parameters = parameters_json(f.parameters, f.initial);
  parameters["Omega"] = nullptr;
  Json points = Json::array();
  for (const FrfPoint& p : f.points) points.push_back(point_json(p));
  Json peaks = Json::array();
  for (const FrfModePeaks& m : f.peaks) peaks.push_back(mode_json(m));
  return {{"engine", f.engine},
          {"variant", f.variant},
          {"scenario", f.scenario},
          {"scenario_source", f.scenario_source},
          {"dt", f.dt},
          {"parameters", parameters},
          {"grid", {{"source", f.grid_source}, {"omega", f.grid}}},
          {"spans",
           {{"slowest_decay_time", f.slowest_decay_time},
            {"settle", f.settle_rule},
            {"fit", f.fit_rule},
            {"initial_state", f.initial_state_rule}}},
          {"points", points},
          {"peak_of", f.peak_of},
          {"peaks", peaks}};
}

FrfRecord frf_from_json(const Json& json, const std::string& file) {
  const JsonField j(json, file);
  FrfRecord f;
  f.engine = j["engine"].string();
  if (f.engine.empty()) j["engine"].fail("an engine's name");
  f.variant = j["variant"].string();
  f.scenario = j["scenario"].string();
  f.scenario_source = j.string_or_empty("scenario_source");
  f.dt = j["dt"].positive();
  // Older files may not name the damping and forcing: unknown, not zero.
  read_parameters(j["parameters"], f.parameters, f.initial, kNaN);
  f.parameters.Omega = kNaN;  // each point has its own; the file's is null
  const JsonField grid = j["grid"];
  f.grid_source = grid["source"].string();
  if (f.grid_source != "default" && f.grid_source != "--omega") {
    grid["source"].fail("\"default\" or \"--omega\"");
  }
  f.grid = grid["omega"].positives();
  const JsonField spans = j["spans"];
  f.slowest_decay_time = spans["slowest_decay_time"].positive();
  f.settle_rule = spans.string_or_empty("settle");
  f.fit_rule = spans.string_or_empty("fit");
  f.initial_state_rule = spans.string_or_empty("initial_state");
  const JsonField points = j["points"];
  for (std::size_t i = 0; i < points.size(); ++i) f.points.push_back(read_point(points.element(i)));
  if (f.points.size() != f.grid.size()) {
    points.fail(fmt::format("a list of one point per frequency of grid.omega ({})", f.grid.size()));
  }
  f.peak_of = j["peak_of"].string();
  const JsonField peaks = j["peaks"];
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    f.peaks.push_back(read_mode(peaks.element(i)));
    if (f.peaks.back().mode != static_cast<int>(i) + 1) {
      peaks.element(i)["mode"].fail(fmt::format("{}, the mode of its place in the list", i + 1));
    }
  }
  return f;
}

FrfRecord read_frf_record(const std::string& path) {
  return frf_from_json(read_json_file(path), path);
}

}  // namespace modalbench
