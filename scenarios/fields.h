// Inside the scenario loader: the fields a scenario file holds with their
// limits, and the reading of a file and its overrides (read.cc) into values
// that scenario.cc then checks against those limits and each other.
#pragma once

#include <array>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "scenarios/scenario.h"

namespace modalbench::scenario_fields {

enum class Kind {
  kNumber,
  kMode,   ///< a whole number: excite_mode
  kJoint,  ///< "hinge" or "ball", held as 0 or 1
};

/// The names of the joint field's values, by Joint's value.
inline constexpr std::array<std::string_view, 2> kJointNames = {"hinge", "ball"};

/// One field of a scenario file, where it lives and what it accepts:
/// [min, max] (and 0 as well when `zero_too`); the rules between fields
/// (a <= L, bob_radius < L, dt <= duration, the step count, the reference's
/// work) are checked after every field.
struct Field {
  std::string_view section;
  std::string_view key;
  Kind kind;
  double min;
  double max;
  bool zero_too;
  bool required;
  std::string_view meaning;
  std::string_view unit;
  double& (*ref)(Scenario&, double& scratch);
};

extern const std::array<Field, 22> kFields;

inline constexpr std::array<std::string_view, 2> kTopLevelStrings = {"name", "description"};

/// The field `key` of `section`, of any section when `section` is empty, or
/// nullptr.
const Field* find_field(std::string_view section, std::string_view key);

/// "; did you mean 'x'?" for the closest candidate, or "".
std::string suggestion(std::string_view word, std::span<const std::string> candidates);

std::string format_value(double v);

/// A limit as docs/model.md writes it: 0.001, 100, 1e4, 1e-7.
std::string limit_text(double v);

/// "from 0.001 to 10000 kg" (or "0 or from ...").
std::string range_text(const Field& f);

std::string join(std::span<const std::string> items);

/// A field's value, as the user wrote it, and where it came from
/// ("file.toml: [parameters] k").
struct Value {
  double number;
  std::string text;
  std::string origin;
};

/// The given fields' values, keyed by field key.
using Values = std::map<std::string_view, Value>;

/// What a scenario file states, each value of the right type but not yet
/// checked against its limits.
struct FileContents {
  std::string name;
  std::string description;
  bool name_given = false;
  Values values;
};

/// Reads the TOML text; `source` is the printable name of `source_text`.
/// Throws InputError for bad TOML, a key of no field, or a value of the wrong
/// type.
FileContents read_scenario_toml(std::string_view toml_text, std::string_view source_text,
                                const std::string& source);

/// Puts each override's value into `values`, over the file's. Throws
/// InputError for an unknown field or a value that is not a number.
void read_overrides(std::span<const Override> overrides, const std::string& source, Values& values);

}  // namespace modalbench::scenario_fields
