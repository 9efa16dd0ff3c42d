#include "bench/records/stability.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace modalbench {

const std::vector<std::string> kTrialOutcomes = {"stable",  "growing", "diverged",
                                                 "crashed", "failed",  "undecided"};
const std::vector<std::string> kSearchStatuses = {"found",   "stable_at_cap", "unstable_everywhere",
                                                  "refused", "failed",        "undecided"};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Json finite_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
Json finite_or_null(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? Json(*v) : Json(nullptr);
}

// A number member that may be null or absent: NaN then.
double nan_if_null(const JsonField& j, const char* key) {
  if (j.json().is_object() && j.json().contains(key)) j[key].number_or_null();
  return j.number_or_nan(key);
}

std::string one_of(const JsonField& j, const std::vector<std::string>& allowed) {
  std::string v = j.string();
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    j.fail(fmt::format("one of {}", fmt::join(allowed, ", ")));
  }
  return v;
}

StabilityTrial read_trial(const JsonField& j) {
  StabilityTrial t;
  t.dt = j["dt"].positive();
  t.outcome = one_of(j["outcome"], kTrialOutcomes);
  t.steps = j["steps"].integer(0, std::numeric_limits<std::int64_t>::max());
  t.spectral_radius = nan_if_null(j, "spectral_radius");
  t.run_growth = nan_if_null(j, "run_growth");
  t.envelope_ratio = nan_if_null(j, "envelope_ratio");
  t.message = j["message"].string();
  return t;
}

std::vector<StabilityTrial> read_trials(const JsonField& j) {
  std::vector<StabilityTrial> out;
  for (std::size_t i = 0; i < j.size(); ++i) out.push_back(read_trial(j.element(i)));
  return out;
}

std::optional<double> optional_nonnegative(const JsonField& j, const char* key) {
  if (j.json().is_object() && j.json().contains(key)) j[key].number_or_null();
  const std::optional<double> v = j.optional_number(key);
  if (v && !(*v >= 0.0 && std::isfinite(*v))) j[key].fail("a number >= 0 or null");
  return v;
}

// The search's fields, shared by a variant's entry and its process's reply;
// `trials` names the member holding the trials.
StabilitySearch read_search(const JsonField& j, const char* trials) {
  StabilitySearch s;
  s.status = one_of(j["status"], kSearchStatuses);
  s.message = j["message"].string();
  s.dt_max = optional_nonnegative(j, "dt_max");
  s.dt_unstable = optional_nonnegative(j, "dt_unstable");
  s.trials = read_trials(j[trials]);
  return s;
}

Json trials_json(const std::vector<StabilityTrial>& trials) {
  Json out = Json::array();
  for (const StabilityTrial& t : trials) out.push_back(to_json(t));
  return out;
}

Json variant_json(const StabilityVariant& v) {
  return {{"variant", v.variant},
          {"status", v.search.status},
          {"message", v.search.message},
          {"dt_max", finite_or_null(v.search.dt_max)},
          {"dt_unstable", finite_or_null(v.search.dt_unstable)},
          {"omega_dt_max", finite_or_null(v.omega_dt_max)},
          {"theory", finite_or_null(v.theory)},
          {"theory_formula", v.theory_formula},
          {"ratio", finite_or_null(v.ratio)},
          {"trials", v.search.trials.size()},
          {"wall_seconds", v.wall_seconds},
          {"trial_log", trials_json(v.search.trials)}};
}

StabilityVariant read_variant(const JsonField& j) {
  StabilityVariant v;
  v.variant = j["variant"].string();
  if (v.variant.find(':') == std::string::npos) j["variant"].fail("engine:variant");
  v.search = read_search(j, "trial_log");
  const std::int64_t count = j["trials"].integer(0, std::numeric_limits<std::int64_t>::max());
  if (static_cast<std::size_t>(count) != v.search.trials.size()) {
    j["trials"].fail(fmt::format("the number of trial_log's entries, {}", v.search.trials.size()));
  }
  v.omega_dt_max = optional_nonnegative(j, "omega_dt_max");
  v.theory = optional_nonnegative(j, "theory");
  v.theory_formula = j.string_or_empty("theory_formula");
  v.ratio = optional_nonnegative(j, "ratio");
  v.wall_seconds = j["wall_seconds"].number();
  return v;
}

}  // namespace

Json to_json(const StabilityTrial& t) {
  return {{"dt", t.dt},
          {"outcome", t.outcome},
          {"steps", t.steps},
          {"spectral_radius", finite_or_null(t.spectral_radius)},
          {"run_growth", finite_or_null(t.run_growth)},
          {"envelope_ratio", finite_or_null(t.envelope_ratio)},
          {"message", t.message}};
}

Json to_json(const TrialReply& r) {
  if (r.trial) return to_json(*r.trial);
  if (r.refused) return {{"refused", *r.refused}};
  return {{"failed", r.failed.value_or("")}};
}

Json to_json(const StabilitySearch& s) {
  return {{"status", s.status},
          {"message", s.message},
          {"dt_max", finite_or_null(s.dt_max)},
          {"dt_unstable", finite_or_null(s.dt_unstable)},
          {"trials", trials_json(s.trials)}};
}

Json to_json(const StabilityRecord& s) {
  Json variants = Json::array();
  for (const StabilityVariant& v : s.variants) variants.push_back(variant_json(v));
  return {{"scenario", s.scenario},
          {"duration", s.duration},
          {"dt", s.dt},
          {"omega_2", s.omega_2},
          {"zeta_2", finite_or_null(s.zeta_2)},
          {"growth_limit", s.growth_limit},
          {"amplitude_scale", s.amplitude_scale},
          {"variants", variants}};
}

TrialReply trial_reply_from_json(const Json& json, const std::string& source) {
  const JsonField j(json, source);
  if (!json.is_object()) j.fail("an object");
  TrialReply r;
  if (j.has("refused")) {
    r.refused = j["refused"].string();
  } else if (j.has("failed")) {
    r.failed = j["failed"].string();
  } else {
    r.trial = read_trial(j);
  }
  return r;
}

StabilitySearch search_from_json(const Json& json, const std::string& source) {
  return read_search(JsonField(json, source), "trials");
}

StabilityRecord stability_from_json(const Json& json, const std::string& file) {
  const JsonField j(json, file);
  StabilityRecord s;
  s.scenario = j["scenario"].string();
  s.duration = j["duration"].positive();
  s.dt = j["dt"].positive();
  s.omega_2 = j["omega_2"].positive();
  s.zeta_2 = nan_if_null(j, "zeta_2");
  s.growth_limit = j["growth_limit"].positive();
  s.amplitude_scale = j["amplitude_scale"].positive();
  const JsonField variants = j["variants"];
  for (std::size_t i = 0; i < variants.size(); ++i) {
    s.variants.push_back(read_variant(variants.element(i)));
  }
  return s;
}

StabilityRecord read_stability_record(const std::string& path) {
  return stability_from_json(read_json_file(path), path);
}

}  // namespace modalbench
