// Versions of one engine: the engines of a sweep that are versions of one
// (an engine whose family, as its results record it, is another engine's
// name, or two of the same family: mujoco3 beside mujoco), compared per
// shared variant name, scenario and dt: how far apart their trajectories
// are (from the jobs' trajectory.csv files, to what their rounding can
// show) and their metrics side by side (versions.cc computes, and
// sections_versions.cc writes the section).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "bench/records/json.h"
#include "bench/report/data.h"
#include "bench/report/document.h"

namespace modalbench::report {

/// One job (scenario and dt) both versions of a variant ran.
struct VersionJob {
  std::string scenario;
  double dt = 0.0;
  std::string status_a, status_b;
  /// Both trajectories were read and compared row by row at the same times.
  bool compared = false;
  std::string note;             ///< why not compared, or what was compared of them; "" otherwise
  std::size_t rows = 0;         ///< rows compared
  long long steps_per_row = 0;  ///< steps of dt between the files' rows
  std::array<double, 4> difference{kNaN, kNaN, kNaN, kNaN};  ///< largest |a - b|: theta, x, ...
  /// The largest difference the files' rounding alone can make at a row
  /// (half a unit of the last digit of each value, summed); 0 for exact files.
  std::array<double, 4> resolution{kNaN, kNaN, kNaN, kNaN};
  /// Every row's difference within that row's rounding: nothing the files can show.
  std::array<bool, 4> below_resolution{};
  // The metrics of each version, [0] a and [1] b (NaN where not measured).
  std::array<double, 2> rms_theta{kNaN, kNaN};     ///< RMS theta error, vs nonlinear, rad
  std::array<double, 2> energy_drift{kNaN, kNaN};  ///< final, relative
  std::array<ModePair, 2> omega_error{};           ///< measured / reference - 1, per mode
  bool damped = false;                             ///< the scenario has damping
  std::array<ModePair, 2> numerical_damping{};     ///< measured zeta - reference zeta

  /// Whether every coordinate is below the files' resolution.
  bool same() const {
    return compared && below_resolution[0] && below_resolution[1] && below_resolution[2] &&
           below_resolution[3];
  }
};

/// One variant name in two versions of its engine: a (the engine named as
/// the family, else the first in the sweep) and b.
struct VersionPair {
  std::string family;                ///< "mujoco"
  std::string engine_a, engine_b;    ///< "mujoco", "mujoco3"
  std::string variant;               ///< "euler"
  std::string version_a, version_b;  ///< engine_version, as the jobs record it; "" unknown
  std::vector<VersionJob> jobs;      ///< in the sweep's scenario order, then by dt
  std::string verdict;               ///< one sentence

  std::string full_a() const { return engine_a + ":" + variant; }
  std::string full_b() const { return engine_b + ":" + variant; }
};

/// Every pair of versions of one engine in the sweep, each shared variant
/// name, with its jobs compared (reads their trajectory.csv files). Empty
/// when the sweep has no two engines of one family.
std::vector<VersionPair> version_pairs(const Report& r);

/// report.json's "versions": every pair with its jobs, as the section shows them.
Json to_json(const std::vector<VersionPair>& pairs, int trajectory_digits);

/// The section "Versions of one engine" (sections_versions.cc); nothing
/// when `pairs` is empty.
void versions_section(Document& doc, const Report& r, const std::vector<VersionPair>& pairs);

}  // namespace modalbench::report
