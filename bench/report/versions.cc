#include "bench/report/versions.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <tuple>

#include <fmt/format.h>

#include "core/error.h"
#include "core/metrics.h"

namespace modalbench::report {

namespace fs = std::filesystem;

namespace {

// A value's rounding in a file of `digits` significant digits is at most
// half a unit of its last digit; the difference of two rounded values at
// most the sum of both. A hair over, for the decimal values' own reading.
constexpr double kReadingSlack = 1.0 + 1e-9;

// The family an engine's results record (its variants' info, from the
// manifest or from a job's metrics.json), "" when they record none.
std::string recorded_family(const Report& r, const std::string& engine) {
  for (const VariantData& v : r.variants) {
    if (v.external || v.engine != engine) continue;
    if (v.info && !v.info->family.empty()) return v.info->family;
    if (v.metrics && v.metrics->variant_info && !v.metrics->variant_info->family.empty()) {
      return v.metrics->variant_info->family;
    }
  }
  return "";
}

// The engines of the sweep (its own jobs, not scored files) by family, in
// the sweep's order, the engine named as the family first.
std::map<std::string, std::vector<std::string>> families(const Report& r) {
  std::vector<std::string> engines;
  for (const VariantData& v : r.variants) {
    if (!v.external && std::find(engines.begin(), engines.end(), v.engine) == engines.end()) {
      engines.push_back(v.engine);
    }
  }
  std::map<std::string, std::vector<std::string>> out;
  for (const std::string& e : engines) {
    const std::string f = recorded_family(r, e);
    out[f.empty() ? e : f].push_back(e);
  }
  for (auto& [family, members] : out) {
    std::stable_partition(members.begin(), members.end(),
                          [&](const std::string& e) { return e == family; });
  }
  return out;
}

std::vector<std::string> variant_names(const Report& r, const std::string& engine) {
  std::vector<std::string> out;
  for (const VariantData& v : r.variants) {
    if (!v.external && v.engine == engine) out.push_back(v.variant);
  }
  return out;
}

using Key = std::tuple<std::string, std::string, std::string, double>;

// An engine's version as its jobs record it: the first that records one.
std::string version_of(const Report& r, const std::string& engine) {
  for (const SummaryRow& row : r.results.summary) {
    if (!row.external && row.engine == engine && row.measured &&
        !row.measured->engine_version.empty()) {
      return row.measured->engine_version;
    }
  }
  for (const VariantData& v : r.variants) {
    if (!v.external && v.engine == engine && v.info && !v.info->engine_version.empty()) {
      return v.info->engine_version;
    }
  }
  return "";
}

bool readable(const std::string& status) {
  return status == "ok" || status == "diverged" || status == "truncated";
}

// The two jobs' trajectories compared row by row, into `job`.
void compare_trajectories(const Report& r, const SummaryRow& a, const SummaryRow& b,
                          VersionJob& job) {
  std::optional<TrajectoryTable> ta, tb;
  try {
    ta = read_trajectory((fs::path(r.results.dir) / a.folder / "trajectory.csv").string());
    tb = read_trajectory((fs::path(r.results.dir) / b.folder / "trajectory.csv").string());
  } catch (const InputError& e) {
    job.note = fmt::format("not compared: {}", e.what());
    return;
  }
  const std::size_t n = std::min(ta->t.size(), tb->t.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(ta->t[i] - tb->t[i]) > 1e-9 * std::max(std::abs(ta->t[i]), job.dt)) {
      job.note = fmt::format("not compared: their rows are at other times (row {}: t = {} and {})",
                             i + 2, ta->t[i], tb->t[i]);
      return;
    }
  }
  const int digits = r.trajectory_digits;
  const double rounding = digits > 0 ? 0.5 * std::pow(10.0, 1 - digits) * kReadingSlack : 0.0;
  job.difference = {0.0, 0.0, 0.0, 0.0};
  job.resolution = {0.0, 0.0, 0.0, 0.0};
  job.below_resolution = {true, true, true, true};
  std::size_t finite_rows = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const PlanarState& sa = ta->engine[i];
    const PlanarState& sb = tb->engine[i];
    const std::array<double, 4> x = {sa.theta, sa.x, sa.thetadot, sa.xdot};
    const std::array<double, 4> y = {sb.theta, sb.x, sb.thetadot, sb.xdot};
    bool finite = true;
    for (std::size_t c = 0; c < 4; ++c)
      finite = finite && std::isfinite(x[c]) && std::isfinite(y[c]);
    if (!finite) continue;  // a diverged run's last rows
    ++finite_rows;
    for (std::size_t c = 0; c < 4; ++c) {
      const double d = std::abs(x[c] - y[c]);
      const double allowed = rounding * (std::abs(x[c]) + std::abs(y[c]));
      job.difference[c] = std::max(job.difference[c], d);
      job.resolution[c] = std::max(job.resolution[c], allowed);
      if (d > allowed) job.below_resolution[c] = false;
    }
  }
  job.rows = finite_rows;
  job.compared = finite_rows > 0;
  if (n > 1) job.steps_per_row = std::llround((ta->t[1] - ta->t[0]) / job.dt);
  if (!job.compared) {
    job.note = "not compared: no row where both states are finite";
  } else if (ta->t.size() != tb->t.size() || finite_rows != n) {
    job.note = fmt::format("compared over {} rows (the files have {} and {})", finite_rows,
                           ta->t.size(), tb->t.size());
  }
}

// One version's metrics of a job, into slot `k` of `job`.
void take_metrics(const SummaryRow& row, std::size_t k, VersionJob& job) {
  job.rms_theta[k] = measured(row, &Measured::rms_theta_vs_nonlinear);
  job.energy_drift[k] = measured(row, &Measured::energy_drift_final);
  for (std::size_t m = 0; m < 2; ++m) {
    job.omega_error[k][m] =
        measured(row, &Measured::measured_omega, m) / measured(row, &Measured::reference_omega, m) -
        1.0;
    const double exact = measured(row, &Measured::exact_zeta, m);
    if (exact > 0.0) job.damped = true;
    job.numerical_damping[k][m] = row.status == "ok"
                                      ? measured(row, &Measured::measured_zeta, m) -
                                            measured(row, &Measured::reference_zeta, m)
                                      : kNaN;
  }
}

std::string digits_text(int digits) {
  return digits > 0 ? fmt::format("{} significant digits", digits) : "full precision";
}

// The sentence that says what changed between the two versions of a variant.
std::string verdict_of(const VersionPair& p, int digits) {
  std::size_t compared = 0, same = 0;
  const VersionJob* largest = nullptr;  // by the largest theta difference
  std::vector<std::string> differing;
  for (const VersionJob& j : p.jobs) {
    if (!j.compared) continue;
    ++compared;
    if (j.same()) {
      ++same;
      continue;
    }
    differing.push_back(fmt::format("{} at dt {}", j.scenario, dt_str(j.dt)));
    if (largest == nullptr || j.difference[0] > largest->difference[0]) largest = &j;
  }
  const std::size_t left = p.jobs.size() - compared;
  const std::string not_compared =
      left == 0 ? ""
                : fmt::format(" ({} of the {} jobs both ran not compared: see the table)", left,
                              p.jobs.size());
  const std::string names = fmt::format("{} and {}", p.full_a(), p.full_b());
  if (compared == 0) {
    return fmt::format("{}: no job both ran could be compared{}.", names, not_compared);
  }
  if (same == compared) {
    return fmt::format(
        "{}: the same to the files' resolution ({}) on every one of the {} jobs compared{}: no "
        "difference between the versions shows in their trajectories.",
        names, digits_text(digits), compared, not_compared);
  }
  std::string s = fmt::format(
      "{}: they differ beyond the files' resolution on {} of the {} jobs compared ({}); the "
      "largest, on {} at dt {} s: theta by {} rad, x by {} m (RMS theta error {} against {} rad)",
      names, differing.size(), compared,
      differing.size() <= 8 ? fmt::format("{}", fmt::join(differing, ", ")) : "see the table",
      largest->scenario, dt_str(largest->dt), sci(largest->difference[0]),
      sci(largest->difference[1]), sci(largest->rms_theta[0]), sci(largest->rms_theta[1]));
  if (same > 0) s += fmt::format("; the same to the files' resolution on the other {}", same);
  return s + not_compared + ".";
}

}  // namespace

std::vector<VersionPair> version_pairs(const Report& r) {
  std::map<Key, const SummaryRow*> rows;
  for (const SummaryRow& row : r.results.summary) {
    if (!row.external) rows[{row.engine, row.variant, row.scenario, row.dt}] = &row;
  }
  std::vector<VersionPair> out;
  for (const auto& [family, engines] : families(r)) {
    for (std::size_t i = 0; i < engines.size(); ++i) {
      for (std::size_t k = i + 1; k < engines.size(); ++k) {
        const std::vector<std::string> theirs = variant_names(r, engines[k]);
        for (const std::string& variant : variant_names(r, engines[i])) {
          if (std::find(theirs.begin(), theirs.end(), variant) == theirs.end()) continue;
          VersionPair p{family,
                        engines[i],
                        engines[k],
                        variant,
                        version_of(r, engines[i]),
                        version_of(r, engines[k]),
                        {},
                        ""};
          for (const std::string& scenario : r.scenarios) {
            for (double dt : r.dts) {
              const auto a = rows.find({p.engine_a, variant, scenario, dt});
              const auto b = rows.find({p.engine_b, variant, scenario, dt});
              if (a == rows.end() || b == rows.end()) continue;
              VersionJob job;
              job.scenario = scenario;
              job.dt = dt;
              job.status_a = a->second->status;
              job.status_b = b->second->status;
              take_metrics(*a->second, 0, job);
              take_metrics(*b->second, 1, job);
              if (readable(job.status_a) && readable(job.status_b)) {
                compare_trajectories(r, *a->second, *b->second, job);
              } else {
                job.note =
                    fmt::format("not compared: {} {}, {} {}", p.full_a(), status_text(*a->second),
                                p.full_b(), status_text(*b->second));
              }
              p.jobs.push_back(std::move(job));
            }
          }
          p.verdict = verdict_of(p, r.trajectory_digits);
          out.push_back(std::move(p));
        }
      }
    }
  }
  return out;
}

Json to_json(const std::vector<VersionPair>& pairs, int trajectory_digits) {
  auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  auto both = [&](const std::array<double, 2>& v) { return Json::array({num(v[0]), num(v[1])}); };
  auto modes = [&](const std::array<ModePair, 2>& v) {
    return Json::array(
        {Json::array({num(v[0][0]), num(v[0][1])}), Json::array({num(v[1][0]), num(v[1][1])})});
  };
  Json out = Json::array();
  for (const VersionPair& p : pairs) {
    Json jobs = Json::array();
    for (const VersionJob& j : p.jobs) {
      Json difference = Json::object(), resolution = Json::object(), below = Json::object();
      for (std::size_t c = 0; c < 4; ++c) {
        difference[kCoordinateNames[c]] = j.compared ? num(j.difference[c]) : Json(nullptr);
        resolution[kCoordinateNames[c]] = j.compared ? num(j.resolution[c]) : Json(nullptr);
        below[kCoordinateNames[c]] = j.compared ? Json(j.below_resolution[c]) : Json(nullptr);
      }
      jobs.push_back(
          {{"scenario", j.scenario},
           {"dt", j.dt},
           {"status", Json::array({j.status_a, j.status_b})},
           {"compared", j.compared},
           {"same_to_resolution", j.same()},
           {"note", j.note},
           {"rows", j.rows},
           {"steps_per_row", j.steps_per_row},
           {"max_difference", difference},
           {"resolution", resolution},
           {"below_resolution", below},
           {"rms_theta_vs_nonlinear", both(j.rms_theta)},
           {"energy_drift_final", both(j.energy_drift)},
           {"omega_relative_error", modes(j.omega_error)},
           {"numerical_damping", j.damped ? modes(j.numerical_damping) : Json(nullptr)}});
    }
    out.push_back({{"family", p.family},
                   {"a", p.full_a()},
                   {"b", p.full_b()},
                   {"engine_version", Json::array({p.version_a, p.version_b})},
                   {"trajectory_digits", trajectory_digits},
                   {"verdict", p.verdict},
                   {"jobs", jobs}});
  }
  return out;
}

}  // namespace modalbench::report
