#include "bench/records/metrics.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace modalbench {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Json modes_json(const ModeValues& v) {
  Json out = Json::array();
  for (double x : v) out.push_back(x);
  return out;
}

Json errors_json(const ErrorStats& e, const Parameters& p) {
  return {{"rms", per_coordinate_json(e.rms, p)},
          {"max", per_coordinate_json(e.max, p)},
          {"rms_normalized", per_coordinate_json(e.rms_normalized, p)},
          {"max_normalized", per_coordinate_json(e.max_normalized, p)},
          {"reference_peak", per_coordinate_json(e.peak, p)}};
}

Json text_fields_json(const TextFields& fields) {
  Json out = Json::object();
  for (const auto& [name, value] : fields) out[name] = value;
  return out;
}

// One value per mode (`modes` of them), which older files may lack (all
// NaN); required ones are read with `required`.
ModeValues read_modes(const JsonField& j, const char* key, bool required, std::size_t modes) {
  if (!required && !j.has(key)) return ModeValues(modes, kNaN);
  const JsonField p = j[key];
  if (p.size() != modes) p.fail(fmt::format("a list of {} numbers or nulls, one per mode", modes));
  ModeValues out(modes);
  for (std::size_t i = 0; i < modes; ++i) {
    const Json& v = p.element(i).number_or_null();
    out[i] = v.is_null() ? kNaN : v.get<double>();
  }
  return out;
}

PerCoordinate read_per_coordinate(const JsonField& j, const std::vector<std::string>& names) {
  PerCoordinate out(names.size());
  for (std::size_t c = 0; c < out.size(); ++c) {
    const Json& v = j[names[c].c_str()].number_or_null();
    out[c] = v.is_null() ? kNaN : v.get<double>();
  }
  return out;
}

ErrorStats read_errors(const JsonField& j, const Parameters& p) {
  const std::vector<std::string> names = value_names(p);
  ErrorStats e;
  e.rms = read_per_coordinate(j["rms"], names);
  e.max = read_per_coordinate(j["max"], names);
  e.rms_normalized = read_per_coordinate(j["rms_normalized"], names);
  e.max_normalized = read_per_coordinate(j["max_normalized"], names);
  e.peak = read_per_coordinate(j["reference_peak"], names);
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
       {{"vs_nonlinear", errors_json(m.vs_nonlinear, m.parameters)},
        {"vs_linear", errors_json(m.vs_linear, m.parameters)}}},
      {"energy_drift", {{"final", m.energy.final_value}, {"max_abs", m.energy.max_abs}}},
      {"omega_rad_s", modes_json(m.omega)},
      {"measured_omega_rad_s", modes_json(m.measured_omega)},
      {"reference_omega_rad_s", modes_json(m.reference_omega)},
      {"measured_omega_relative_error", modes_json(m.measured_omega_relative_error)},
      {"modal_damping", modes_json(m.modal_damping)},
      {"reference_modal_damping", modes_json(m.reference_modal_damping)},
      {"modal_amplitudes", modes_json(m.modal_amplitudes)},
      {"damping_ratio", modes_json(m.damping_ratio)},
      {"measured_damping_ratio", modes_json(m.measured_damping_ratio)},
      {"reference_damping_ratio", modes_json(m.reference_damping_ratio)},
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
  if (m.spin_max_abs) out["spin_max_abs"] = *m.spin_max_abs;
  if (m.precession_rate) {
    out["precession_rate_rad_s"] = {{"measured", m.precession_rate->first},
                                    {"reference", m.precession_rate->second}};
  }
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
  m.vs_nonlinear = read_errors(j["errors"]["vs_nonlinear"], m.parameters);
  m.vs_linear = read_errors(j["errors"]["vs_linear"], m.parameters);
  // One mode per coordinate.
  const std::size_t modes = coordinate_count(m.parameters);
  const JsonField e = j["energy_drift"];
  m.energy.final_value = e.number_or_nan("final");
  e["final"].number_or_null();
  m.energy.max_abs = e.number_or_nan("max_abs");
  e["max_abs"].number_or_null();
  m.omega = read_modes(j, "omega_rad_s", false, modes);
  m.measured_omega = read_modes(j, "measured_omega_rad_s", true, modes);
  m.reference_omega = read_modes(j, "reference_omega_rad_s", true, modes);
  m.measured_omega_relative_error = read_modes(j, "measured_omega_relative_error", false, modes);
  m.modal_damping = read_modes(j, "modal_damping", false, modes);
  m.reference_modal_damping = read_modes(j, "reference_modal_damping", false, modes);
  m.modal_amplitudes = read_modes(j, "modal_amplitudes", false, modes);
  m.damping_ratio = read_modes(j, "damping_ratio", false, modes);
  m.measured_damping_ratio = read_modes(j, "measured_damping_ratio", false, modes);
  m.reference_damping_ratio = read_modes(j, "reference_damping_ratio", false, modes);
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
  if (j.has("spin_max_abs")) m.spin_max_abs = j["spin_max_abs"].number();
  if (j.has("precession_rate_rad_s")) {
    const JsonField rate = j["precession_rate_rad_s"];
    m.precession_rate = {rate.number_or_nan("measured"), rate.number_or_nan("reference")};
  }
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
