// Judging the matched jobs: each accuracy metric and status of both runs,
// and the observed orders, with a verdict by the direction that is worse.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <tuple>

#include <fmt/format.h>

#include "bench/compare/internal.h"
#include "bench/sweep/convergence.h"

namespace modalbench::compare {

// The size of a change in decades, |log10(|after| / |before|)|: symmetric,
// so that an error divided by 1e4 ranks with one multiplied by 1e4 (a
// relative change cannot fall below -100 %). A value lost, gained, or
// changed from or to 0 is infinite; an unchanged one 0.
double change_decades(double before, double after) {
  if (std::isnan(before) && std::isnan(after)) return 0.0;
  if (before == after) return 0.0;
  if (std::isnan(before) || std::isnan(after) || before == 0.0 || after == 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  return std::abs(std::log10(std::abs(after) / std::abs(before)));
}

namespace detail {

double relative_change(double before, double after) {
  if (std::isnan(before) || std::isnan(after)) return kNaN;
  const double change = after - before;
  if (change == 0.0) return 0.0;
  if (before == 0.0)
    return change > 0.0 ? std::numeric_limits<double>::infinity()
                        : -std::numeric_limits<double>::infinity();
  return change / std::abs(before);
}

namespace {

Verdict judge(double before, double after, Better better, double tol) {
  if (std::isnan(before) && std::isnan(after)) return Verdict::kSame;
  if (better == Better::kNotJudged) {
    if (std::isnan(before) != std::isnan(after)) return Verdict::kChanged;
    return std::abs(after - before) <= tol * std::abs(before) ? Verdict::kSame : Verdict::kChanged;
  }
  if (std::isnan(after)) return Verdict::kWorse;  // a value lost (a fit that failed)
  if (std::isnan(before)) return Verdict::kBetter;
  auto badness = [better](double v) {
    return better == Better::kSmaller ? v : better == Better::kSmallerAbs ? std::abs(v) : -v;
  };
  const double b = badness(before), a = badness(after);
  if (a - b > tol * std::abs(b)) return Verdict::kWorse;
  if (b - a > tol * std::abs(b)) return Verdict::kBetter;
  return Verdict::kSame;
}

struct Metric {
  std::string name, unit;
  double value;
  Better better;
};

// The accuracy metrics of one job's metrics.json (docs/compare.md lists them).
std::vector<Metric> job_metrics(const JobMetrics& m, bool diverged) {
  std::vector<Metric> out;
  if (diverged) {
    // A run that diverged has errors only up to its divergence: its time is
    // what compares.
    out.push_back({"diverged_at", "s", m.diverged_at.value_or(kNaN), Better::kLarger});
    return out;
  }
  const char* units[] = {"rad", "m", "rad/s", "m/s"};
  for (const auto& [kind, values] :
       {std::pair{"rms", &m.vs_nonlinear.rms}, {"max", &m.vs_nonlinear.max}}) {
    for (std::size_t c = 0; c < 4; ++c) {
      out.push_back({fmt::format("errors.vs_nonlinear.{}.{}", kind, kCoordinateNames[c]), units[c],
                     (*values)[c], Better::kSmaller});
    }
  }
  for (std::size_t c = 0; c < 2; ++c) {
    out.push_back({fmt::format("errors.vs_linear.rms.{}", kCoordinateNames[c]), units[c],
                   m.vs_linear.rms[c], Better::kNotJudged});
  }
  out.push_back({"energy_drift.final", "", m.energy.final_value, Better::kSmallerAbs});
  out.push_back({"energy_drift.max_abs", "", m.energy.max_abs, Better::kSmaller});
  for (std::size_t i = 0; i < 2; ++i) {
    out.push_back({fmt::format("measured_omega_{0} - reference_omega_{0}", i + 1), "rad/s",
                   m.measured_omega[i] - m.reference_omega[i], Better::kSmallerAbs});
  }
  if (m.damping_ratios_recorded) {
    for (std::size_t i = 0; i < 2; ++i) {
      out.push_back({fmt::format("measured_zeta_{0} - reference_zeta_{0}", i + 1), "",
                     m.measured_damping_ratio[i] - m.reference_damping_ratio[i],
                     Better::kSmallerAbs});
    }
  }
  if (m.constraint_drift) {
    out.push_back({"constraint_drift.pivot_max_abs", "m", m.constraint_drift->pivot_max_abs,
                   Better::kSmaller});
    out.push_back(
        {"constraint_drift.rail_max_abs", "m", m.constraint_drift->rail_max_abs, Better::kSmaller});
  }
  return out;
}

MetricChange change_of(const JobId& job, const std::string& metric, const std::string& unit,
                       double before, double after, Better better, double tol) {
  MetricChange c;
  c.job = job;
  c.metric = metric;
  c.unit = unit;
  c.before = before;
  c.after = after;
  c.change = after - before;
  c.relative = relative_change(before, after);
  c.decades = change_decades(before, after);
  c.verdict = judge(before, after, better, tol);
  return c;
}

Verdict status_verdict(const std::string& before, const std::string& after) {
  if (before == "ok") return Verdict::kWorse;
  if (after == "ok") return Verdict::kBetter;
  return Verdict::kChanged;
}

// One matched job's metrics: those of the before run, each with the after
// run's value of the same name (NaN when it has none).
void compare_metrics(Comparison& c, const JobId& id, const JobMetrics& before, bool before_diverged,
                     const JobMetrics& after, bool after_diverged, double tol) {
  const std::vector<Metric> xb = job_metrics(before, before_diverged);
  const std::vector<Metric> xa = job_metrics(after, after_diverged);
  for (const Metric& b : xb) {
    double value = kNaN;
    for (const Metric& a : xa) {
      if (a.name == b.name) value = a.value;
    }
    c.metrics.push_back(change_of(id, b.name, b.unit, b.value, value, b.better, tol));
  }
}

// The range of time steps an observed order was fitted on, each step as
// JSON writes it.
std::string fit_range(const ConvergenceRow& row) {
  auto text = [](const std::optional<double>& dt) {
    return dt ? Json(*dt).dump() : std::string("-");
  };
  return fmt::format("dt {} to {} ({} points)", text(row.dt_max), text(row.dt_min), row.points);
}

}  // namespace

void compare_jobs(Comparison& c, const Run& before, const Run& after,
                  const std::vector<JobPair>& pairs, double tol) {
  SeenSettings setting_seen;
  for (const auto& [rb, ra] : pairs) {
    const JobId id = job_id(*rb);
    const std::string& sb = rb->status;
    const std::string& sa = ra->status;
    if (sb != sa) {
      c.statuses.push_back({id, sb, sa, status_verdict(sb, sa)});
      continue;
    }
    const auto mb = before.metrics.find(rb->folder);
    const auto ma = after.metrics.find(ra->folder);
    if (mb == before.metrics.end() || ma == after.metrics.end()) continue;
    compare_metrics(c, id, mb->second, sb == "diverged", ma->second, sa == "diverged", tol);
    compare_engine_info(c, id, mb->second, ma->second, setting_seen);
  }
}

void compare_orders(Comparison& c, const Run& before, const Run& after, double tol) {
  const std::vector<ConvergenceRow> cb = sweep::convergence_rows(before.summary, before.variants);
  const std::vector<ConvergenceRow> ca = sweep::convergence_rows(after.summary, after.variants);
  // A job in one run only is reported, never judged: nor is an order fitted
  // on it (the variant and scenario of each, with how many).
  // Two variants compared: each run's rows are its variant's alone, so the
  // scenario says which rows go together.
  const bool two_variants = !before.variant.empty();
  using Key = std::tuple<std::string, std::string, std::string>;
  auto key = [two_variants](const std::string& engine, const std::string& variant,
                            const std::string& scenario) {
    return two_variants ? Key{"", "", scenario} : Key{engine, variant, scenario};
  };
  std::map<Key, int> unmatched;
  for (const OnlyJob& o : c.only) ++unmatched[key(o.job.engine, o.job.variant, o.job.scenario)];
  for (const ConvergenceRow& b : cb) {
    for (const ConvergenceRow& a : ca) {
      if (key(a.engine, a.variant, a.scenario) != key(b.engine, b.variant, b.scenario)) continue;
      const double ob_ = b.observed_order.value_or(kNaN), oa_ = a.observed_order.value_or(kNaN);
      if (std::isnan(ob_) && std::isnan(oa_)) continue;
      const JobId id{b.engine, b.variant, b.scenario, kNaN};
      if (const auto it = unmatched.find(key(b.engine, b.variant, b.scenario));
          it != unmatched.end()) {
        c.notes.push_back(fmt::format(
            "{}: observed order not compared: {} of the jobs it is fitted on are in one run only",
            id.label(), it->second));
        continue;
      }
      // A slope over other steps is another measurement (the order of a
      // first-order scheme drifts with the range it is fitted on): compared
      // only when both runs fitted it on the same steps.
      if (!std::isnan(ob_) && !std::isnan(oa_) && fit_range(a) != fit_range(b)) {
        c.notes.push_back(
            fmt::format("{}: observed order not compared: fitted over {} before, {} after",
                        id.label(), fit_range(b), fit_range(a)));
        continue;
      }
      c.metrics.push_back(change_of(id, "observed_order", "", ob_, oa_, Better::kLarger, tol));
    }
  }
}

void sort_metrics(Comparison& c) {
  std::stable_sort(
      c.metrics.begin(), c.metrics.end(), [](const MetricChange& a, const MetricChange& b) {
        if (a.decades != b.decades) return a.decades > b.decades;
        auto size = [](double change) {  // a value lost or gained first
          return std::isnan(change) ? std::numeric_limits<double>::infinity() : std::abs(change);
        };
        return size(a.change) > size(b.change);
      });
}

}  // namespace detail

}  // namespace modalbench::compare
