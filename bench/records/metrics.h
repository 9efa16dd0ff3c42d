// A job's metrics.json (docs/results-format.md, section 2): one run's
// inputs, its errors against both references, energy and constraint drift,
// measured frequencies and damping, the engine's info and statistics, and
// the variant that made it. Written by `run`, every sweep job and `score`;
// read by the sweep's summary, `report` and `compare`.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/records/json.h"
#include "bench/records/variant_info.h"
#include "core/metrics.h"
#include "core/model.h"
#include "scenarios/scenario.h"

namespace modalbench {

/// [mode 1, mode 2]; NaN where the file holds null.
using ModePair = std::array<double, 2>;
/// One value per mode of the system, in the order of its modes (omega
/// ascending): two for the planar system, three for the spherical one.
using ModeValues = std::vector<double>;

/// Text settings in a stable order (engine_info, engine_options).
using TextFields = std::vector<std::pair<std::string, std::string>>;

/// What `score` adds for a trajectory another tool wrote.
struct ExternalSource {
  std::string tool, variant, tool_version, file;
  std::int64_t rows = 0;
  std::int64_t sample_every = 1;  ///< steps of dt between rows
  TextFields header;              ///< every "# key: value" line of the file
};

struct JobMetrics {
  int format_version = kResultsFormatVersion;
  std::string engine, variant, scenario, scenario_source;
  Parameters parameters;
  InitialConditions initial;  ///< x0 and xdot0 after excite_mode (excite_mode itself 0)
  double dt = 0.0, duration = 0.0, simulated_seconds = 0.0;
  std::int64_t steps = 0, planned_steps = 0;
  std::optional<double> wall_seconds, ns_per_step;  ///< none for a scored file
  bool diverged = false;
  std::optional<double> diverged_at;
  ErrorStats vs_nonlinear, vs_linear;
  EnergyDrift energy;
  // Two zeros unless set: the planar system's two modes, as a record that
  // sets none of them holds.
  ModeValues omega = ModeValues(2, 0.0), measured_omega = ModeValues(2, 0.0),
             reference_omega = ModeValues(2, 0.0),
             measured_omega_relative_error = ModeValues(2, 0.0);
  ModeValues modal_damping = ModeValues(2, 0.0), reference_modal_damping = ModeValues(2, 0.0),
             modal_amplitudes = ModeValues(2, 0.0);
  ModeValues damping_ratio = ModeValues(2, 0.0), measured_damping_ratio = ModeValues(2, 0.0),
             reference_damping_ratio = ModeValues(2, 0.0);
  /// Whether the file holds measured_damping_ratio and reference_damping_ratio
  /// (older files lack them; the writer writes them always).
  bool damping_ratios_recorded = true;
  std::string reference_method;
  double reference_max_relative_energy_error = 0.0;
  TextFields engine_info;
  TextFields engine_options;
  struct Drift {
    double pivot_max_abs = 0.0, rail_max_abs = 0.0;
  };
  std::optional<Drift> constraint_drift;  ///< engines in maximal coordinates only
  /// The ball joint's largest |spin| about the rod over the run, rad/s
  /// (docs/model.md, section 10); none for the hinge.
  std::optional<double> spin_max_abs;
  /// The ball joint's swing-plane precession rate of the run and of the
  /// reference over the same times, rad/s; none for the hinge.
  std::optional<std::pair<double, double>> precession_rate;
  std::vector<std::pair<std::string, double>> engine_statistics;
  struct Evaluations {
    double total = 0.0;
    std::optional<double> per_step;
    std::string counted;
  };
  std::optional<Evaluations> dynamics_evaluations;
  /// The variant that made it; none in files written before it was recorded.
  std::optional<VariantInfo> variant_info;
  std::optional<bool> truncated;       ///< score: ends before the scenario's end
  std::optional<double> truncated_at;  ///< score: its last row's time when truncated
  std::optional<ExternalSource> external;

  /// engine_info's value of `key`, "" if none.
  std::string info(std::string_view key) const;
};

/// metrics.json's object for `m`.
Json to_json(const JobMetrics& m);

/// Reads a metrics.json. Throws InputError naming the file and the field
/// when it is missing, not JSON, or of another shape; fields that older
/// results lack are left unknown (NaN, empty).
JobMetrics read_metrics(const std::string& path);

/// Reads the object `j` of a metrics.json (`file` names it in errors).
JobMetrics metrics_from_json(const Json& j, const std::string& file);

}  // namespace modalbench
