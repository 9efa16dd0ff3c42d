// JSON pieces the commands share.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/metrics.h"
#include "scenarios/scenario.h"

namespace modalbench::cli {

using Json = nlohmann::ordered_json;

/// The scenario's parameters and initial conditions, by MODEL.md's names.
Json parameters_json(const Scenario& s);

/// {"theta": v[0], "x": v[1], "thetadot": v[2], "xdot": v[3]}.
Json per_coordinate_json(const PerCoordinate& v);

/// [v(0), v(1)]; NaN becomes null.
Json pair_json(const Eigen::Vector2d& v);

/// Writes `j`, indented, to `path` whole or not at all (OutputFile).
void write_json(const std::string& path, const Json& j);

}  // namespace modalbench::cli
