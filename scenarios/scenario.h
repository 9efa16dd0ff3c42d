// The scenario: the one immutable description of the 2-DOF system that every
// engine reads (parameters, initial conditions, duration, time step, name).
// It knows nothing of engines. Scenarios are TOML files (see
// scenarios/README.md); the built-in ones are the files of this folder,
// compiled into the binary.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/model.h"

namespace modalbench {

/// Initial conditions as a scenario states them (theta in degrees).
struct InitialConditions {
  double theta0_deg = 0.0;  ///< initial angle, degrees
  double x0 = 0.0;          ///< initial cart displacement, m
  double thetadot0 = 0.0;   ///< initial angular velocity, rad/s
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

  /// The initial state in generalised coordinates (theta in rad).
  State initial_state() const;

  /// Number of whole steps of dt in the duration (a step that would pass
  /// the duration by more than round-off is not taken).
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
