// What a reader of results needs to know of the engine variant that made
// them, recorded with the results (a job's metrics.json, a manifest's
// "variants"), so that no reader asks the running build's registry about
// results another build wrote.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bench/records/json.h"

namespace modalbench {

/// One engine option a variant takes: a number in [min, max], whole or not.
struct OptionRange {
  std::string name;
  double min = 0.0;
  double max = 0.0;
  bool whole = false;
};

/// A variant as its results describe it. Text fields are "" and optional
/// ones empty where the results do not say (results written before these
/// were recorded, a tool that does not declare them): unknown, never
/// guessed.
struct VariantInfo {
  std::string engine;  ///< "mujoco", or an external tool's name
  /// The engine this one is a version of ("mujoco" for mujoco3), so that
  /// readers set the two side by side; "" for its own name (and in results
  /// written before it was recorded).
  std::string family;
  std::string variant;         ///< "rk4"
  std::string engine_version;  ///< the engine library's own version
  std::string precision;       ///< "double" or "float"
  /// The core scheme the variant is identified with: "semi-implicit-euler",
  /// "semi-implicit-euler-positions-first", "explicit-runge-kutta" or
  /// "other" (docs/model.md, section 9).
  std::string scheme;
  std::string damping;                     ///< "explicit" or "implicit": how it steps damping
  std::optional<int> nominal_order;        ///< in dt
  std::optional<double> accuracy;          ///< > 0: accuracy-controlled to this; 0: fixed step
  std::optional<bool> unconverged_solver;  ///< an iterative joint solver stopped short
  std::vector<OptionRange> options;        ///< the engine options it takes
  std::string description;                 ///< one line

  std::string full_name() const { return engine + ":" + variant; }
  /// The family, or the engine's own name when it declares none.
  const std::string& family_name() const { return family.empty() ? engine : family; }
  /// Whether it chooses its own steps (its error does not follow dt^order);
  /// nullopt when unknown.
  std::optional<bool> accuracy_controlled() const;
};

/// The JSON object of `v`: unknown fields as null; "family" only when it has one.
Json to_json(const VariantInfo& v);

/// Reads a VariantInfo written by to_json; absent or null fields are
/// unknown. Throws InputError naming the file and field for any other shape.
VariantInfo read_variant_info(const JsonField& j);

/// The variants a manifest records (its "variants"), empty for a manifest
/// written before they were recorded. Throws InputError for a damaged one.
std::vector<VariantInfo> manifest_variants(const Json& manifest, const std::string& file);

}  // namespace modalbench
