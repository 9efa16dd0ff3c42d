#include "bench/records/summary.h"

#include <limits>

#include <fmt/format.h>

namespace modalbench {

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
                                                  "exact_zeta_1",
                                                  "exact_zeta_2",
                                                  "measured_zeta_1",
                                                  "measured_zeta_2",
                                                  "reference_zeta_1",
                                                  "reference_zeta_2",
                                                  "dynamics_evaluations_per_step",
                                                  "diverged_at",
                                                  "signal",
                                                  "message",
                                                  "folder",
                                                  "format_version"};

namespace {

// The summary's table has two modes' columns, the planar system's; a
// system of more modes (the ball joint's three) lists its first two there,
// and all of them in its metrics.json.
ModePair first_two(const ModeValues& v) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  return {!v.empty() ? v[0] : kNaN, v.size() > 1 ? v[1] : kNaN};
}

}  // namespace

SummaryRow::Measured summary_fields(const JobMetrics& m) {
  SummaryRow::Measured s;
  s.steps = m.steps;
  s.wall_seconds = m.wall_seconds;
  s.ns_per_step = m.ns_per_step;
  s.diverged_at = m.diverged_at;
  s.rms_theta_vs_nonlinear = m.vs_nonlinear.rms[0];
  s.rms_theta_vs_nonlinear_normalized = m.vs_nonlinear.rms_normalized[0];
  s.rms_x_vs_nonlinear = m.vs_nonlinear.rms[coordinate_count(m.parameters) - 1];
  s.rms_theta_vs_linear = m.vs_linear.rms[0];
  s.energy_drift_final = m.energy.final_value;
  s.energy_drift_max_abs = m.energy.max_abs;
  s.measured_omega = first_two(m.measured_omega);
  s.reference_omega = first_two(m.reference_omega);
  s.exact_zeta = first_two(m.damping_ratio);
  s.measured_zeta = first_two(m.measured_damping_ratio);
  s.reference_zeta = first_two(m.reference_damping_ratio);
  if (m.dynamics_evaluations) s.dynamics_evaluations_per_step = m.dynamics_evaluations->per_step;
  s.engine_version = m.info("engine_version");
  return s;
}

Json to_json(const SummaryRow& r) {
  Json j = {{"engine", r.engine}, {"variant", r.variant}, {"scenario", r.scenario},
            {"dt", r.dt},         {"folder", r.folder},   {"format_version", r.format_version},
            {"status", r.status}, {"message", r.message}, {"signal", optional_json(r.signal)}};
  if (r.measured) {
    const SummaryRow::Measured& m = *r.measured;
    j["steps"] = m.steps;
    j["wall_seconds"] = optional_json(m.wall_seconds);
    j["ns_per_step"] = optional_json(m.ns_per_step);
    j["diverged_at"] = optional_json(m.diverged_at);
    j["rms_theta_vs_nonlinear"] = m.rms_theta_vs_nonlinear;
    j["rms_theta_vs_nonlinear_normalized"] = m.rms_theta_vs_nonlinear_normalized;
    j["rms_x_vs_nonlinear"] = m.rms_x_vs_nonlinear;
    j["rms_theta_vs_linear"] = m.rms_theta_vs_linear;
    j["energy_drift_final"] = m.energy_drift_final;
    j["energy_drift_max_abs"] = m.energy_drift_max_abs;
    j["measured_omega_1"] = m.measured_omega[0];
    j["measured_omega_2"] = m.measured_omega[1];
    j["reference_omega_1"] = m.reference_omega[0];
    j["reference_omega_2"] = m.reference_omega[1];
    j["exact_zeta_1"] = m.exact_zeta[0];
    j["exact_zeta_2"] = m.exact_zeta[1];
    j["measured_zeta_1"] = m.measured_zeta[0];
    j["measured_zeta_2"] = m.measured_zeta[1];
    j["reference_zeta_1"] = m.reference_zeta[0];
    j["reference_zeta_2"] = m.reference_zeta[1];
    j["dynamics_evaluations_per_step"] = optional_json(m.dynamics_evaluations_per_step);
    j["engine_version"] = m.engine_version;
  }
  if (r.external) {
    j["external"] = true;
    j["tool_version"] = r.tool_version;
  }
  return j;
}

Json to_json(const std::vector<SummaryRow>& rows) {
  Json out = Json::array();
  for (const SummaryRow& r : rows) out.push_back(to_json(r));
  return out;
}

void write_summary_files(const std::vector<SummaryRow>& rows, const std::string& folder) {
  const Json j = to_json(rows);
  write_json(folder + "/summary.json", j);
  write_csv(folder + "/summary.csv", kSummaryColumns, j);
}

std::vector<SummaryRow> summary_from_json(const Json& rows, const std::string& file) {
  const JsonField all(rows, file);
  std::vector<SummaryRow> out;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const JsonField j = all.element(i);
    SummaryRow r;
    r.engine = j["engine"].string();
    r.variant = j["variant"].string();
    r.scenario = j["scenario"].string();
    r.dt = j["dt"].positive();
    r.folder = j["folder"].string();
    if (r.folder.empty() || r.folder.find('/') != std::string::npos || r.folder == "." ||
        r.folder == "..") {
      j["folder"].fail("the name of a folder inside the results folder");
    }
    if (j.has("format_version")) {
      r.format_version = static_cast<int>(j["format_version"].integer(1, kResultsFormatVersion));
    }
    r.status = j["status"].string();
    r.message = j.string_or_empty("message");
    if (j.has("signal")) r.signal = j["signal"].string();
    if (j.has("steps")) {
      SummaryRow::Measured m;
      m.steps = j["steps"].integer(0, limits::kMaxSteps);
      m.wall_seconds = j.optional_number("wall_seconds");
      m.ns_per_step = j.optional_number("ns_per_step");
      m.diverged_at = j.optional_number("diverged_at");
      m.rms_theta_vs_nonlinear = j.number_or_nan("rms_theta_vs_nonlinear");
      m.rms_theta_vs_nonlinear_normalized = j.number_or_nan("rms_theta_vs_nonlinear_normalized");
      m.rms_x_vs_nonlinear = j.number_or_nan("rms_x_vs_nonlinear");
      m.rms_theta_vs_linear = j.number_or_nan("rms_theta_vs_linear");
      m.energy_drift_final = j.number_or_nan("energy_drift_final");
      m.energy_drift_max_abs = j.number_or_nan("energy_drift_max_abs");
      m.measured_omega = {j.number_or_nan("measured_omega_1"), j.number_or_nan("measured_omega_2")};
      m.reference_omega = {j.number_or_nan("reference_omega_1"),
                           j.number_or_nan("reference_omega_2")};
      m.exact_zeta = {j.number_or_nan("exact_zeta_1"), j.number_or_nan("exact_zeta_2")};
      m.measured_zeta = {j.number_or_nan("measured_zeta_1"), j.number_or_nan("measured_zeta_2")};
      m.reference_zeta = {j.number_or_nan("reference_zeta_1"), j.number_or_nan("reference_zeta_2")};
      m.dynamics_evaluations_per_step = j.optional_number("dynamics_evaluations_per_step");
      m.engine_version = j.string_or_empty("engine_version");
      r.measured = m;
    }
    if (j.has("external")) r.external = j["external"].boolean();
    if (j.has("tool_version")) r.tool_version = j["tool_version"].string();
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<SummaryRow> read_summary(const std::string& path) {
  return summary_from_json(read_json_file(path), path);
}

}  // namespace modalbench
