// JSON pieces every record shares: the validating field reader, files
// written whole, and the shapes several records hold.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/metrics.h"
#include "scenarios/scenario.h"

namespace modalbench {

using Json = nlohmann::ordered_json;

class JsonField;

/// The version of the results format (docs/results-format.md) that the
/// records carry as `format_version`: raised when a field is renamed,
/// removed or changes its meaning, not when one is added.
inline constexpr int kResultsFormatVersion = 1;

/// The system's parameters and initial conditions by the names of
/// docs/model.md, in the order the records write them, then the joint (0
/// hinge, 1 ball) and the ball joint's phi0_deg and phidot0 (0 for a
/// hinge), which a record holds for the ball joint only.
std::vector<std::pair<const char*, double>> parameter_values(const Parameters& p,
                                                             const InitialConditions& initial);

/// Reads a "parameters" object as parameters_json writes it: the mechanical
/// parameters and the initial conditions must be numbers; the damping and
/// forcing (c_theta, c_x, F0, T0, Omega), which older files lack, are
/// `absent` where missing or null (none: left as they are).
void read_parameters(const JsonField& j, Parameters& p, InitialConditions& initial,
                     std::optional<double> absent);

/// The scenario's parameters and initial conditions, by the names of
/// docs/model.md; for the ball joint also "joint": "ball", phi0_deg and
/// phidot0.
Json parameters_json(const Scenario& s);
Json parameters_json(const Parameters& p, const InitialConditions& initial);

/// {"theta": v[0], "x": v[1], "thetadot": v[2], "xdot": v[3]} for the
/// hinge: one member per value_names(p).
Json per_coordinate_json(const PerCoordinate& v, const Parameters& p);

/// [v(0), v(1)]; NaN becomes null.
Json pair_json(const Eigen::Vector2d& v);

/// Writes `j`, indented, to `path` whole or not at all (OutputFile).
void write_json(const std::string& path, const Json& j);

/// How deep a file's arrays and objects may nest: far past any record's
/// shape, so that a file built to exhaust the stack is refused.
inline constexpr std::size_t kMaxJsonDepth = 64;

/// The JSON of `text`, the contents of the file `label` names. Throws
/// InputError naming it when `text` is not JSON or nests deeper than
/// kMaxJsonDepth.
Json parse_json_text(const std::string& text, const std::string& label);

/// The JSON in `path`, or nullopt if it cannot be read or parsed.
std::optional<Json> read_json(const std::string& path);

/// The JSON in `path`, read as input_file.h reads a results record. Throws
/// InputError naming the file when it cannot be read, is not a regular file,
/// is larger than a record may be, or is not JSON.
Json read_json_file(const std::string& path);

/// `v`, or null when it has no value.
template <typename T>
Json optional_json(const std::optional<T>& v) {
  return v ? Json(*v) : Json(nullptr);
}

/// `text`, or null when it is empty (unknown).
inline Json text_or_null(const std::string& text) {
  return text.empty() ? Json(nullptr) : Json(text);
}

/// A JSON value of a file, read with its shape checked: each accessor throws
/// InputError naming the file and the field ("inputs.dt[2]"), what it holds
/// and what it must hold. For every file the tools read back (a manifest, a
/// job's status or metrics), so that a damaged one is named, never trusted.
class JsonField {
 public:
  JsonField(const Json& j, std::string file, std::string field = "");

  /// The member `key` of this object; absent or null members fail unless
  /// asked for with `optional`.
  JsonField operator[](const char* key) const;
  /// Whether this object has `key`, not null.
  bool has(const char* key) const;
  JsonField element(std::size_t i) const;
  std::size_t size() const;  ///< of an array

  const Json& json() const { return j_; }
  std::string string() const;
  double number() const;
  bool boolean() const;
  /// The number member `key`; NaN where it is null or (older files) absent.
  double number_or_nan(const char* key) const;
  /// The number member `key`; none where it is null or absent.
  std::optional<double> optional_number(const char* key) const;
  /// The text member `key`; "" where it is null or absent.
  std::string string_or_empty(const char* key) const;
  /// A number, or null (how NaN is written): the JSON value itself.
  const Json& number_or_null() const;
  double positive() const;  ///< finite and > 0
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const;
  std::vector<std::string> strings(bool non_empty = true) const;
  std::vector<double> positives() const;  ///< a non-empty list of numbers > 0

  /// Throws InputError: "<file>: <field> holds <value>: must be <allowed>".
  [[noreturn]] void fail(const std::string& allowed) const;

 private:
  const Json& j_;
  std::string file_;
  std::string field_;
};

/// Writes `rows` (objects) as CSV with `columns`, whole or not at all: a
/// missing field or null is an empty cell, text is quoted where it must be.
void write_csv(const std::string& path, const std::vector<std::string>& columns, const Json& rows);

}  // namespace modalbench
