// The scenario: the one immutable description of the 2-DOF system that every
// engine reads (parameters, initial conditions, duration, time step, name).
// It knows nothing of engines. Scenarios are TOML files (see
// scenarios/README.md); the built-in ones are the files of this folder,
// compiled into the binary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/input_file.h"
#include "core/model.h"

namespace modalbench {

/// The limits of every input (docs/model.md, section 2, "Input limits"); a
/// scenario outside them is an input error before anything is built.
namespace limits {
inline constexpr double kMinMass = 1e-3;       ///< m1, m2, kg
inline constexpr double kMaxMass = 1e4;        ///< m1, m2, kg
inline constexpr double kMaxStiffness = 1e6;   ///< k, N/m (0 allowed)
inline constexpr double kMinLength = 1e-3;     ///< L and a, m
inline constexpr double kMaxLength = 1e2;      ///< L (and so a), m
inline constexpr double kMaxGravity = 1e3;     ///< g, m/s^2 (0 allowed)
inline constexpr double kMinBobRadius = 1e-4;  ///< bob_radius when not 0, m; also < L
inline constexpr double kMaxAngleDeg = 180.0;  ///< |theta0_deg|
/// |phi0_deg|: phi's coordinates are singular at 90 degrees (docs/model.md, section 10).
inline constexpr double kMaxSwingOutDeg = 60.0;
inline constexpr double kMaxDisplacement = 1e2;       ///< |x0|, m
inline constexpr double kMaxAngularVelocity = 1e3;    ///< |thetadot0|, rad/s
inline constexpr double kMaxVelocity = 1e3;           ///< |xdot0|, m/s
inline constexpr double kMaxDamping = 1e6;            ///< c_theta, c_x (N m s/rad, N s/m)
inline constexpr double kMaxForcing = 1e6;            ///< |F0| N, |T0| N m
inline constexpr double kMinForcingFrequency = 1e-3;  ///< Omega when not 0, rad/s
inline constexpr double kMaxForcingFrequency = 1e4;   ///< Omega, rad/s
inline constexpr double kMinDt = 1e-7;                ///< dt, s
inline constexpr double kMaxDt = 1.0;                 ///< dt, s (and dt <= duration)
inline constexpr double kMaxDuration = 1e5;           ///< duration, s
/// duration / dt: a run keeps three trajectories of that many states (about 3 GB).
inline constexpr std::int64_t kMaxSteps = 25'000'000;
/// How far the fastest motion may go: rate_bound() times the duration, rad;
/// it bounds the work of the nonlinear reference and of adaptive engines,
/// whose steps follow the motion (docs/model.md, "Input limits").
inline constexpr double kMaxReferenceRadians = 1e5;
inline constexpr std::size_t kMaxNameLength = 64;          ///< name, bytes
inline constexpr std::size_t kMaxDescriptionLength = 200;  ///< description, bytes
inline constexpr std::size_t kMaxFileBytes = input_kinds::kScenario.max_bytes;  ///< a scenario file
}  // namespace limits

/// An upper bound on how fast the system can move from `s0`, rad/s: the
/// largest of sqrt((m1 g L + k a (2 a + e_max)) / I), sqrt(2 k / m2),
/// sqrt(2 E / I), c_theta / I, c_x / m2 and (when forced) Omega, E the energy
/// of s0 and e_max = sqrt(2 E / k) the largest spring elongation it allows
/// (docs/model.md). It bounds both natural
/// frequencies, the nonlinear system's local ones and the pendulum's
/// angular velocity; the nonlinear reference's step count grows with it.
double rate_bound(const Parameters& p, const State& s0);

/// Initial conditions as a scenario states them (theta in degrees).
struct InitialConditions {
  double theta0_deg = 0.0;  ///< initial angle, degrees
  double x0 = 0.0;          ///< initial cart displacement, m
  double thetadot0 = 0.0;   ///< initial angular velocity, rad/s
  double phi0_deg = 0.0;    ///< ball joint: initial swing out of the x-z plane, degrees
  double phidot0 = 0.0;     ///< ball joint: its initial rate, rad/s
  double xdot0 = 0.0;       ///< initial cart velocity, m/s
  /// 0, or the linear mode (1 or 2) to excite alone: then x0 and xdot0 are
  /// not given but derived from theta0_deg, thetadot0 and that mode's shape.
  int excite_mode = 0;
};

struct Scenario {
  std::string name;         ///< [A-Za-z0-9._-]+
  std::string description;  ///< one line
  std::string source;       ///< "built-in" or the file it was read from
  Parameters parameters;
  InitialConditions initial;  ///< x0 and xdot0 already derived for excite_mode
  double duration = 0.0;      ///< simulated time, s
  double dt = 0.0;            ///< default time step, s

  /// The initial state in the system's coordinates (coordinate_names(),
  /// angles in rad).
  State initial_state() const;

  /// Number of whole steps of `step` in the duration (a step that would
  /// pass the duration by more than round-off is not taken). Computed as a
  /// double first: a ratio beyond what int64 holds, or a step that is not
  /// positive (0, negative, NaN), gives INT64_MAX, so that a caller's
  /// comparison with a limit refuses it; never the case for the scenario's
  /// own dt, which the loader keeps within limits::kMaxSteps.
  std::int64_t steps(double step) const;
};

/// One `--set name=value` override; `name` is a field name of docs/model.md
/// (m1, k, theta0_deg, ...), `duration`, `dt` or `excite_mode`.
struct Override {
  std::string name;
  std::string value;
  std::string option = "--set";  ///< how the user gave it, for messages ("--dt")
};

/// Parses "name=value". Throws InputError.
Override parse_override(std::string_view text);

/// Parses a scenario from TOML text; `source` names it in errors. Throws
/// InputError (one line: source, field, value, what is allowed).
Scenario parse_scenario(std::string_view toml_text, std::string_view source,
                        std::span<const Override> overrides = {});

/// Reads a scenario file. Throws InputError.
Scenario load_scenario_file(const std::string& path, std::span<const Override> overrides = {});

/// A built-in scenario's name and TOML text.
struct BuiltinScenario {
  std::string_view name;
  std::string_view toml;
};

/// The built-in scenarios, in the order `modalbench list` shows them.
std::span<const BuiltinScenario> builtin_scenarios();

/// A built-in name or a path to a .toml file. Throws InputError naming the
/// closest built-in for an unknown name.
Scenario find_scenario(const std::string& name_or_path, std::span<const Override> overrides = {});

/// Every field a scenario accepts, as [section.]name.
std::vector<std::string> scenario_field_names();

/// The candidate closest to `word` by edit distance, or "" if none is close.
std::string closest_match(std::string_view word, std::span<const std::string> candidates);

}  // namespace modalbench
