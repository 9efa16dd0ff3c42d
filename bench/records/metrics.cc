#include "bench/records/metrics.h"

#include <cmath>
#include <limits>

namespace modalbench {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Json pair_json(const ModePair& v) { return Json::array({v[0], v[1]}); }

Json errors_json(const ErrorStats& e) {
  return {{"rms", per_coordinate_json(e.rms)},
          {"max", per_coordinate_json(e.max)},
          {"rms_normalized", per_coordinate_json(e.rms_normalized)},
          {"max_normalized", per_coordinate_json(e.max_normalized)},
          {"reference_peak", per_coordinate_json(e.peak)}};
}

Json text_fields_json(const TextFields& fields) {
  Json out = Json::object();
  for (const auto& [name, value] : fields) out[name] = value;
  return out;
}

// A pair that older files may lack (NaN, NaN); required ones are read
// with `required`.
ModePair read_pair(const JsonField& j, const char* key, bool required) {
  if (!required && !j.has(key)) return {kNaN, kNaN};
  const JsonField p = j[key];
  if (p.size() != 2) p.fail("a list of 2 numbers or nulls");
  ModePair out;
  for (std::size_t i = 0; i < 2; ++i) {
    const Json& v = p.element(i).number_or_null();
    out[i] = v.is_null() ? kNaN : v.get<double>();
  }
  return out;
}

PerCoordinate read_per_coordinate(const JsonField& j) {
  PerCoordinate out(kCoordinateNames.size(), 0.0);  // the planar system's values
  for (std::size_t c = 0; c < out.size(); ++c) {
    const Json& v = j[kCoordinateNames[c]].number_or_null();
    out[c] = v.is_null() ? kNaN : v.get<double>();
  }
  return out;
}

ErrorStats read_errors(const JsonField& j) {
  ErrorStats e;
  e.rms = read_per_coordinate(j["rms"]);
  e.max = read_per_coordinate(j["max"]);
  e.rms_normalized = read_per_coordinate(j["rms_normalized"]);
  e.max_normalized = read_per_coordinate(j["max_normalized"]);
  e.peak = read_per_coordinate(j["reference_peak"]);
  return e;
}

TextFields read_text_fields(const JsonField& j) {
  if (!j.json().is_object()) j.fail("an object of text values");
  TextFields out;
  for (const auto& [name, value] : j.json().items()) {
    out.emplace_back(name, j[name.c_str()].string());
  }
  return out;
}

}  // namespace

std::string JobMetrics::info(std::string_view key) const {
  for (const auto& [name, value] : engine_info) {
    if (name == key) return value;
  }
  return "";
}

Json to_json(const JobMetrics& m) {
  Json statistics = Json::object();
  for (const auto& [name, value] : m.engine_statistics) statistics[name] = value;
  Json out = {
      {"format_version", m.format_version},
      {"engine", m.engine},
      {"variant", m.variant},
      {"scenario", m.scenario},
      {"scenario_source", m.scenario_source},
      {"parameters", parameters_json(m.parameters, m.initial)},
      {"dt", m.dt},
      {"duration", m.duration},
      {"simulated_seconds", m.simulated_seconds},
      {"steps", m.steps},
      {"planned_steps", m.planned_steps},
      {"wall_seconds", optional_json(m.wall_seconds)},
      {"ns_per_step", optional_json(m.ns_per_step)},
      {"diverged", m.diverged},
      {"diverged_at", optional_json(m.diverged_at)},
      {"errors",
       {{"vs_nonlinear", errors_json(m.vs_nonlinear)}, {"vs_linear", errors_json(m.vs_linear)}}},
      {"energy_drift", {{"final", m.energy.final_value}, {"max_abs", m.energy.max_abs}}},
      {"omega_rad_s", pair_json(m.omega)},
      {"measured_omega_rad_s", pair_json(m.measured_omega)},
      {"reference_omega_rad_s", pair_json(m.reference_omega)},
      {"measured_omega_relative_error", pair_json(m.measured_omega_relative_error)},
      {"modal_damping", pair_json(m.modal_damping)},
      {"reference_modal_damping", pair_json(m.reference_modal_damping)},
      {"modal_amplitudes", pair_json(m.modal_amplitudes)},
      {"damping_ratio", pair_json(m.damping_ratio)},
      {"measured_damping_ratio", pair_json(m.measured_damping_ratio)},
      {"reference_damping_ratio", pair_json(m.reference_damping_ratio)},
      {"reference",
       {{"method", m.reference_method},
        {"max_relative_energy_error", m.reference_max_relative_energy_error}}},
      {"engine_info", text_fields_json(m.engine_info)},
      {"engine_options", text_fields_json(m.engine_options)},
      {"constraint_drift", m.constraint_drift
                               ? Json{{"pivot_max_abs", m.constraint_drift->pivot_max_abs},
                                      {"rail_max_abs", m.constraint_drift->rail_max_abs}}
                               : Json(nullptr)},
      {"engine_statistics", statistics},
      {"dynamics_evaluations",
       m.dynamics_evaluations ? Json{{"total", m.dynamics_evaluations->total},
                                     {"per_step", optional_json(m.dynamics_evaluations->per_step)},
                                     {"counted", m.dynamics_evaluations->counted}}
                              : Json(nullptr)},
  };
  if (m.variant_info) out["variant_info"] = to_json(*m.variant_info);
  if (m.truncated) {
    out["truncated"] = *m.truncated;
    out["truncated_at"] = optional_json(m.truncated_at);
  }
  if (m.external) {
    const ExternalSource& e = *m.external;
    out["external"] = {{"tool", e.tool},
                       {"variant", e.variant},
                       {"tool_version", e.tool_version},
                       {"file", e.file},
                       {"rows", e.rows},
                       {"sample_every", e.sample_every},
                       {"header", text_fields_json(e.header)}};
  }
  return out;
}

JobMetrics metrics_from_json(const Json& json, const std::string& file) {
  const JsonField j(json, file);
  JobMetrics m;
  if (j.has("format_version"))
    m.format_version = static_cast<int>(j["format_version"].integer(1, 1));
  m.engine = j["engine"].string();
  m.variant = j["variant"].string();
  m.scenario = j["scenario"].string();
  m.scenario_source = j.string_or_empty("scenario_source");
  // Older files lack damping and forcing: the system had none.
  read_parameters(j["parameters"], m.parameters, m.initial, std::nullopt);
  m.dt = j["dt"].positive();
  m.duration = j.number_or_nan("duration");
  m.simulated_seconds = j.number_or_nan("simulated_seconds");
  m.steps = j["steps"].integer(0, limits::kMaxSteps);
  m.planned_steps = j.has("planned_steps") ? j["planned_steps"].integer(0, limits::kMaxSteps) : 0;
  j["wall_seconds"].number_or_null();  // present, null for a scored file
  m.wall_seconds = j.optional_number("wall_seconds");
  j["ns_per_step"].number_or_null();
  m.ns_per_step = j.optional_number("ns_per_step");
  m.diverged = j.has("diverged") && j["diverged"].boolean();
  j["diverged_at"].number_or_null();
  m.diverged_at = j.optional_number("diverged_at");
  m.vs_nonlinear = read_errors(j["errors"]["vs_nonlinear"]);
  m.vs_linear = read_errors(j["errors"]["vs_linear"]);
  const JsonField e = j["energy_drift"];
  m.energy.final_value = e.number_or_nan("final");
  e["final"].number_or_null();
  m.energy.max_abs = e.number_or_nan("max_abs");
  e["max_abs"].number_or_null();
  m.omega = read_pair(j, "omega_rad_s", false);
  m.measured_omega = read_pair(j, "measured_omega_rad_s", true);
  m.reference_omega = read_pair(j, "reference_omega_rad_s", true);
  m.measured_omega_relative_error = read_pair(j, "measured_omega_relative_error", false);
  m.modal_damping = read_pair(j, "modal_damping", false);
  m.reference_modal_damping = read_pair(j, "reference_modal_damping", false);
  m.modal_amplitudes = read_pair(j, "modal_amplitudes", false);
  m.damping_ratio = read_pair(j, "damping_ratio", false);
  m.measured_damping_ratio = read_pair(j, "measured_damping_ratio", false);
  m.reference_damping_ratio = read_pair(j, "reference_damping_ratio", false);
  m.damping_ratios_recorded = j.has("measured_damping_ratio") && j.has("reference_damping_ratio");
  if (j.has("reference")) {
    const JsonField r = j["reference"];
    m.reference_method = r.string_or_empty("method");
    m.reference_max_relative_energy_error = r.number_or_nan("max_relative_energy_error");
  }
  m.engine_info = read_text_fields(j["engine_info"]);
  if (j.has("engine_options")) m.engine_options = read_text_fields(j["engine_options"]);
  if (j.has("constraint_drift")) {
    const JsonField d = j["constraint_drift"];
    m.constraint_drift = JobMetrics::Drift{d["pivot_max_abs"].number(), d["rail_max_abs"].number()};
  }
  if (j.has("engine_statistics")) {
    const JsonField s = j["engine_statistics"];
    if (!s.json().is_object()) s.fail("an object of numbers");
    for (const auto& [name, value] : s.json().items()) {
      m.engine_statistics.emplace_back(name, s[name.c_str()].number());
    }
  }
  if (j.has("dynamics_evaluations")) {
    const JsonField d = j["dynamics_evaluations"];
    m.dynamics_evaluations = JobMetrics::Evaluations{
        d["total"].number(), d.optional_number("per_step"), d.string_or_empty("counted")};
  }
  if (j.has("variant_info")) m.variant_info = read_variant_info(j["variant_info"]);
  if (j.has("truncated")) {
    m.truncated = j["truncated"].boolean();
    m.truncated_at = j.optional_number("truncated_at");
  }
  if (j.has("external")) {
    const JsonField x = j["external"];
    ExternalSource s;
    s.tool = x["tool"].string();
    s.variant = x["variant"].string();
    s.tool_version = x["tool_version"].string();
    s.file = x["file"].string();
    s.rows = x["rows"].integer(0, std::numeric_limits<std::int64_t>::max());
    s.sample_every = x["sample_every"].integer(1, std::numeric_limits<std::int64_t>::max());
    if (x.has("header")) s.header = read_text_fields(x["header"]);
    m.external = std::move(s);
  }
  return m;
}

JobMetrics read_metrics(const std::string& path) {
  return metrics_from_json(read_json_file(path), path);
}

}  // namespace modalbench
