// The report's answer: for each engine, the variant to choose for each need
// a user brings (accurate vibration, the least cost at a tolerance, energy
// behaviour, the largest stable step, float or double), with the figures
// behind it, and one sentence per need naming the variants that meet it.
// Differences smaller than the measurement can tell are ties, never ranks:
// timings within their spread, errors within kAccuracyMargin, and a cost
// known only as an upper bound is never placed as a value.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bench/cost/cost.h"
#include "bench/records/json.h"
#include "bench/records/stability.h"
#include "bench/report/data.h"

namespace modalbench::report {

/// Errors within this relative margin of each other tie.
inline constexpr double kAccuracyMargin = 0.10;

/// The error the verdict's cost column is at, rad RMS theta: the first of
/// the cost-to-accuracy table's targets.
inline constexpr std::size_t kVerdictTargetIndex = 0;
inline constexpr double kVerdictTarget = cost::kTargets[kVerdictTargetIndex];

/// An energy drift larger than this, relative to E(0), that is also a trend
/// (its final value more than half its largest) is drifting or growing.
inline constexpr double kEnergyDriftLimit = 1e-3;

/// How a job's energy behaves over its run.
enum class Energy { kUnknown, kBounded, kLosing, kGaining };

/// The behaviour of a drift with final value `final_value` and largest
/// magnitude `max_abs` (relative to E(0)).
Energy energy_behaviour(double final_value, double max_abs);
/// "bounded", "drifting down", "growing", "unknown".
const char* energy_word(Energy e);

/// A variant's cost to reach kVerdictTarget: a value, or an upper bound
/// (met already at the coarsest step of its ladder).
struct TargetCostBound {
  double cost = kNaN;  ///< CPU s per simulated s; NaN: not reached
  double dt = kNaN;
  bool upper_bound = false;
  double spread = kNaN;  ///< relative, of the step timing behind it; NaN unknown
};

/// Whether error `a` is smaller than `b` beyond kAccuracyMargin.
bool clearly_more_accurate(double a, double b);

/// Whether cost `a` lies wholly below `b`'s band (see `cheapest`).
bool clearly_cheaper(const TargetCostBound& a, const TargetCostBound& b);

/// The indices of `errors` (NaN: none) within kAccuracyMargin of the
/// smallest, smallest first: the most accurate and those that tie with it.
std::vector<std::size_t> most_accurate(const std::vector<double>& errors);

/// The indices of `costs` (NaN cost: not reached) that no other is cheaper
/// than beyond what their timings can tell: a value's band is its cost
/// times (1 +- spread / 2), an upper bound's reaches down to 0, and A beats
/// B only when A's band lies wholly below B's. Values first, cheapest
/// first, then upper bounds: a bound is listed, never placed by its value.
std::vector<std::size_t> cheapest(const std::vector<TargetCostBound>& costs);

/// Target `i` of `c` as a cost band: NaN when not reached (or without a
/// timing), an upper bound when met at the ladder's coarsest step, with the
/// largest spread of the variant's step timings on `scenario`.
TargetCostBound target_cost_bound(const cost::VariantCost& c, std::size_t i,
                                  const BenchmarkResults& bench, const std::string& scenario);

/// A timing in words: "1.23e+03 ns ± 4 %" (half the spread), or with
/// "spread unknown" for one repetition.
std::string timing_text(const BenchmarkTiming& t);

/// One engine's row of the verdict.
struct VerdictEngine {
  std::string engine;
  /// The engine's most accurate variant at the report's dt, and the others
  /// of the engine that tie with it (within kAccuracyMargin).
  std::string accurate;
  std::vector<std::string> accurate_ties;
  /// The engine's cheapest variant to kVerdictTarget ("" when none reaches
  /// it), and the others that cannot be told apart from it.
  std::string cheapest;
  std::vector<std::string> cheapest_ties;
  TargetCostBound cheapest_cost;
  // The figures of `accurate`:
  double error = kNaN;  ///< RMS theta error against the nonlinear reference, rad
  Energy energy = Energy::kUnknown;
  double energy_final = kNaN;
  std::optional<double> dt_max;  ///< largest stable step found, s
  bool dt_max_is_bound = false;  ///< stable up to the search's cap: a lower bound
  std::optional<double> omega_dt_max;
  double ns_per_step = kNaN;
  std::optional<double> spread;  ///< relative, of ns_per_step
  std::string precision;         ///< "double", "float" or "" unknown
  /// Numerical damping: the engine's fitted damping ratio of each mode minus
  /// the reference's by the same estimator; NaN where not measured.
  ModePair damping_difference{kNaN, kNaN};
};

/// One need, and the sentence that answers it.
struct VerdictNeed {
  std::string id;                     ///< "accuracy", "cost", "energy", "stability", "precision"
  std::string need;                   ///< in words
  std::string sentence;               ///< the answer, ties named as ties
  std::vector<std::string> variants;  ///< the variants that meet it best (ties together)
};

struct Verdict {
  std::string scenario;
  double dt = 0.0;
  double target = kVerdictTarget;
  /// The estimator's resolution of a damping ratio: its error on the
  /// reference, |reference - exact|, the largest over the variants' jobs.
  double damping_resolution = kNaN;
  std::vector<VerdictEngine> engines;
  std::vector<VerdictNeed> needs;
};

/// The verdict of the report's data; `stability` is the focus scenario's
/// stability.json when there is one.
Verdict make_verdict(const Report& r, const std::optional<StabilityRecord>& stability);

/// report.json's "verdict".
Json to_json(const Verdict& v);

}  // namespace modalbench::report
