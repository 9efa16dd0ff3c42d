// JSON pieces the commands share.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/metrics.h"
#include "scenarios/scenario.h"

namespace modalbench {

using Json = nlohmann::ordered_json;

/// The scenario's parameters and initial conditions, by the names of docs/model.md.
Json parameters_json(const Scenario& s);

/// {"theta": v[0], "x": v[1], "thetadot": v[2], "xdot": v[3]}.
Json per_coordinate_json(const PerCoordinate& v);

/// [v(0), v(1)]; NaN becomes null.
Json pair_json(const Eigen::Vector2d& v);

/// Writes `j`, indented, to `path` whole or not at all (OutputFile).
void write_json(const std::string& path, const Json& j);

/// The JSON in `path`, or nullopt if it cannot be read or parsed.
std::optional<Json> read_json(const std::string& path);

/// Writes `rows` (objects) as CSV with `columns`, whole or not at all: a
/// missing field or null is an empty cell, text is quoted where it must be.
void write_csv(const std::string& path, const std::vector<std::string>& columns, const Json& rows);

}  // namespace modalbench
