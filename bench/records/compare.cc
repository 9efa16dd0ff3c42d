#include "bench/records/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace modalbench {

namespace compare {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kSame:
      return "same";
    case Verdict::kBetter:
      return "better";
    case Verdict::kWorse:
      return "worse";
    case Verdict::kChanged:
      return "changed";
  }
  return "?";
}

std::string JobId::label() const {
  if (std::isnan(dt)) return fmt::format("{}:{} {}", engine, variant, scenario);
  return fmt::format("{}:{} {} dt {}", engine, variant, scenario, dt);
}

std::size_t Comparison::count(Verdict v) const {
  std::size_t n = 0;
  for (const MetricChange& m : metrics)
    if (m.verdict == v) ++n;
  for (const StatusChange& s : statuses)
    if (s.verdict == v) ++n;
  return n;
}

}  // namespace compare

namespace {

using namespace compare;

constexpr double kInf = std::numeric_limits<double>::infinity();

Json number_json(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

Json job_json(const JobId& j) {
  return {{"engine", j.engine},
          {"variant", j.variant},
          {"scenario", j.scenario},
          {"dt", number_json(j.dt)}};
}

Json side_json(const std::vector<SideBySide>& rows) {
  Json out = Json::array();
  for (const SideBySide& s : rows) {
    out.push_back(
        {{"what", s.what}, {"before", s.before}, {"after", s.after}, {"differs", s.differs()}});
  }
  return out;
}

std::size_t only_in(const Comparison& c, const char* run) {
  return static_cast<std::size_t>(std::count_if(c.only.begin(), c.only.end(),
                                                [run](const OnlyJob& o) { return o.run == run; }));
}

}  // namespace

Json to_json(const Comparison& c) {
  Json metrics = Json::array();
  for (const MetricChange& m : c.metrics) {
    Json j = job_json(m.job);
    j.update({{"metric", m.metric},
              {"unit", m.unit},
              {"before", number_json(m.before)},
              {"after", number_json(m.after)},
              {"change", number_json(m.change)},
              {"relative_change", number_json(m.relative)},
              {"decades", number_json(m.decades)},
              {"verdict", verdict_name(m.verdict)}});
    metrics.push_back(j);
  }
  Json statuses = Json::array();
  for (const StatusChange& s : c.statuses) {
    Json j = job_json(s.job);
    j.update({{"before", s.before}, {"after", s.after}, {"verdict", verdict_name(s.verdict)}});
    statuses.push_back(j);
  }
  Json only = Json::array();
  for (const OnlyJob& o : c.only) {
    Json j = job_json(o.job);
    j.update({{"run", o.run}, {"status", o.status}, {"why", o.why}});
    only.push_back(j);
  }
  Json timing = Json::array();
  for (const TimingChange& t : c.timing) {
    timing.push_back({{"benchmark", t.name},
                      {"before_ns", number_json(t.before_ns)},
                      {"after_ns", number_json(t.after_ns)},
                      {"change_ns", number_json(t.change_ns)},
                      {"relative_change", number_json(t.relative)},
                      {"error", t.error}});
  }
  return {{"format", "modalbench-compare"},
          {"format_version", kCompareFormatVersion},
          {"before", c.before_dir},
          {"after", c.after_dir},
          {"bench_before", text_or_null(c.bench_before)},
          {"bench_after", text_or_null(c.bench_after)},
          {"variants", c.variant_before.empty()
                           ? Json(nullptr)
                           : Json{{"before", c.variant_before}, {"after", c.variant_after}}},
          {"tolerance", c.tolerance},
          {"worse", c.worse()},
          {"counts",
           {{"matched_jobs", c.matched},
            {"only_before", only_in(c, "before")},
            {"only_after", only_in(c, "after")},
            {"status_changes", c.statuses.size()},
            {"metrics", c.metrics.size()},
            {"worse", c.count(Verdict::kWorse)},
            {"better", c.count(Verdict::kBetter)},
            {"same", c.count(Verdict::kSame)},
            {"changed", c.count(Verdict::kChanged)}}},
          {"versions", side_json(c.versions)},
          {"settings", side_json(c.settings)},
          {"status_changes", statuses},
          {"only", only},
          {"metrics", metrics},
          {"timing", timing},
          {"notes", c.notes},
          {"problems", c.problems}};
}

namespace {

// A number as number_json writes it: null (NaN), a number, "inf", "-inf".
double read_number(const JsonField& f) {
  const Json& v = f.json();
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (v.is_number()) return v.get<double>();
  if (v == "inf") return kInf;
  if (v == "-inf") return -kInf;
  f.fail("a number, null (none), \"inf\" or \"-inf\"");
}

Verdict read_verdict(const JsonField& f) {
  const std::string name = f.string();
  for (Verdict v : {Verdict::kSame, Verdict::kBetter, Verdict::kWorse, Verdict::kChanged}) {
    if (name == verdict_name(v)) return v;
  }
  f.fail("one of same, better, worse, changed");
}

JobId read_job(const JsonField& j) {
  JobId id{j["engine"].string(), j["variant"].string(), j["scenario"].string(),
           read_number(j["dt"])};
  if (!std::isnan(id.dt) && !(id.dt > 0.0 && std::isfinite(id.dt))) {
    j["dt"].fail("a positive number, or null for an observed order");
  }
  return id;
}

std::vector<SideBySide> read_sides(const JsonField& list) {
  std::vector<SideBySide> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const JsonField s = list.element(i);
    SideBySide side{s["what"].string(), s["before"].string(), s["after"].string()};
    if (s["differs"].boolean() != side.differs()) {
      s["differs"].fail(side.differs() ? "true: before and after differ"
                                       : "false: before and after are the same");
    }
    out.push_back(std::move(side));
  }
  return out;
}

void read_metrics(const JsonField& list, Comparison& c) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    const JsonField j = list.element(i);
    MetricChange m;
    m.job = read_job(j);
    m.metric = j["metric"].string();
    m.unit = j["unit"].string();
    m.before = read_number(j["before"]);
    m.after = read_number(j["after"]);
    m.change = read_number(j["change"]);
    m.relative = read_number(j["relative_change"]);
    m.decades = read_number(j["decades"]);
    if (!(m.decades >= 0.0)) j["decades"].fail("a number >= 0 or \"inf\"");
    m.verdict = read_verdict(j["verdict"]);
    c.metrics.push_back(std::move(m));
  }
}

void read_jobs(const JsonField& statuses, const JsonField& only, Comparison& c) {
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    const JsonField j = statuses.element(i);
    c.statuses.push_back(
        {read_job(j), j["before"].string(), j["after"].string(), read_verdict(j["verdict"])});
  }
  for (std::size_t i = 0; i < only.size(); ++i) {
    const JsonField j = only.element(i);
    OnlyJob o{read_job(j), j["run"].string(), j["status"].string(), j["why"].string()};
    if (o.run != "before" && o.run != "after") j["run"].fail("\"before\" or \"after\"");
    c.only.push_back(std::move(o));
  }
}

void read_timing(const JsonField& list, Comparison& c) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    const JsonField j = list.element(i);
    c.timing.push_back({j["benchmark"].string(), read_number(j["before_ns"]),
                        read_number(j["after_ns"]), read_number(j["change_ns"]),
                        read_number(j["relative_change"]), j["error"].string()});
  }
}

// The counts and `worse` are what the lists give: a file whose lists were
// edited without them is damaged.
void check_derived(const JsonField& j, const Comparison& c) {
  const JsonField counts = j["counts"];
  const std::pair<const char*, std::size_t> derived[] = {
      {"only_before", only_in(c, "before")}, {"only_after", only_in(c, "after")},
      {"status_changes", c.statuses.size()}, {"metrics", c.metrics.size()},
      {"worse", c.count(Verdict::kWorse)},   {"better", c.count(Verdict::kBetter)},
      {"same", c.count(Verdict::kSame)},     {"changed", c.count(Verdict::kChanged)}};
  for (const auto& [key, n] : derived) {
    const JsonField f = counts[key];
    if (!f.json().is_number_integer() ||
        f.json().get<std::int64_t>() != static_cast<std::int64_t>(n)) {
      f.fail(fmt::format("{}, as the lists give", n));
    }
  }
  if (j["worse"].boolean() != c.worse()) {
    j["worse"].fail(c.worse() ? "true: a metric or status is worse"
                              : "false: no metric or status is worse");
  }
}

}  // namespace

Comparison comparison_from_json(const Json& json, const std::string& file) {
  const JsonField j(json, file);
  if (j["format"].string() != "modalbench-compare") j["format"].fail("\"modalbench-compare\"");
  j["format_version"].integer(kCompareFormatVersion, kCompareFormatVersion);
  Comparison c;
  c.before_dir = j["before"].string();
  c.after_dir = j["after"].string();
  c.bench_before = j.string_or_empty("bench_before");
  c.bench_after = j.string_or_empty("bench_after");
  if (c.bench_before.empty() != c.bench_after.empty()) {
    j[c.bench_before.empty() ? "bench_before" : "bench_after"].fail(
        "a benchmark JSON when the other is given (both or neither)");
  }
  if (j.has("variants")) {
    c.variant_before = j["variants"]["before"].string();
    c.variant_after = j["variants"]["after"].string();
    if (c.variant_before.empty() || c.variant_after.empty()) {
      j["variants"].fail("both variants named, or null");
    }
  }
  c.tolerance = j["tolerance"].number();
  if (!(c.tolerance >= 0.0) || !std::isfinite(c.tolerance)) j["tolerance"].fail("a number >= 0");
  c.matched = static_cast<std::size_t>(
      j["counts"]["matched_jobs"].integer(0, std::numeric_limits<std::int64_t>::max()));
  c.versions = read_sides(j["versions"]);
  c.settings = read_sides(j["settings"]);
  read_jobs(j["status_changes"], j["only"], c);
  read_metrics(j["metrics"], c);
  read_timing(j["timing"], c);
  c.notes = j["notes"].strings(false);
  c.problems = j["problems"].strings(false);
  check_derived(j, c);
  return c;
}

Comparison read_comparison(const std::string& path) {
  return comparison_from_json(read_json_file(path), path);
}

}  // namespace modalbench
