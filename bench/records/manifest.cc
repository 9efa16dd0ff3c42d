#include "bench/records/manifest.h"

#include <algorithm>
#include <utility>

#include "scenarios/scenario.h"

namespace modalbench {

int scope_rank(const std::string& scope, const std::string& variant) {
  if (scope.empty()) return 0;
  if (scope == variant) return 2;
  if (scope == variant.substr(0, variant.find(':'))) return 1;
  return -1;
}

EngineOptions options_for(const SweepInputs& inputs, const std::string& variant) {
  std::vector<std::pair<int, const EngineOption*>> applying;
  for (const EngineOption& o : inputs.engine_options) {
    const int rank = scope_rank(o.scope, variant);
    if (rank >= 0) applying.emplace_back((o.command_line ? 3 : 0) + rank, &o);
  }
  std::stable_sort(applying.begin(), applying.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  EngineOptions out;
  for (const auto& applied : applying) out[applied.second->name] = applied.second->value;
  return out;
}

namespace {

// The engine options as the manifest records them: each as given, and what
// each variant of the sweep gets.
Json options_json(const SweepInputs& inputs) {
  Json given = Json::array();
  for (const EngineOption& o : inputs.engine_options) {
    given.push_back({{"scope", o.scope},
                     {"name", o.name},
                     {"value", o.value},
                     {"command_line", o.command_line}});
  }
  Json by_variant = Json::object();
  for (const std::string& v : inputs.engines) {
    const EngineOptions options = options_for(inputs, v);
    if (options.empty()) continue;
    Json j = Json::object();
    for (const auto& [name, value] : options) j[name] = value;
    by_variant[v] = j;
  }
  return {{"given", given}, {"by_variant", by_variant}};
}

// The provenance fields, in the manifest's order.
constexpr std::pair<const char*, std::string Provenance::*> kProvenanceFields[] = {
    {"modalbench_version", &Provenance::modalbench_version},
    {"git_commit", &Provenance::git_commit},
    {"compiler", &Provenance::compiler},
    {"build_type", &Provenance::build_type},
    {"cxx_flags", &Provenance::cxx_flags},
    {"cpu", &Provenance::cpu}};

Provenance read_provenance(const JsonField& j) {
  Provenance p;
  for (const auto& [key, field] : kProvenanceFields) p.*field = j.string_or_empty(key);
  p.date = j.string_or_empty("date");
  return p;
}

}  // namespace

Json to_json(const SweepInputs& s) {
  Json scenario_dt = Json::object();
  for (const auto& [scenario, dts] : s.scenario_dts) scenario_dt[scenario] = dts;
  return {{"engines", s.engines},
          {"scenarios", s.scenarios},
          {"dt", s.dts},
          {"scenario_dt", scenario_dt},
          {"duration", optional_json(s.duration)},
          {"trajectory_rows", s.trajectory_rows},
          {"trajectory_digits", s.trajectory_digits},
          {"output_every", s.output_every},
          {"timeout", s.timeout},
          {"engine_options", options_json(s)}};
}

SweepInputs read_sweep_inputs(const JsonField& j) {
  SweepInputs s;
  s.engines = j["engines"].strings();
  s.scenarios = j["scenarios"].strings();
  s.dts = j["dt"].positives();
  if (j.has("scenario_dt")) {  // older manifests have none
    const JsonField own = j["scenario_dt"];
    if (!own.json().is_object()) own.fail("an object of time-step lists");
    for (const auto& [scenario, dts] : own.json().items()) {
      s.scenario_dts[scenario] = own[scenario.c_str()].positives();
    }
  }
  if (j.has("duration")) s.duration = j["duration"].positive();
  s.trajectory_rows = j["trajectory_rows"].integer(2, limits::kMaxSteps);
  s.trajectory_digits = static_cast<int>(j["trajectory_digits"].integer(0, 17));
  s.output_every = j["output_every"].integer(0, limits::kMaxSteps);
  s.timeout = j["timeout"].positive();
  if (j.has("engine_options")) {  // older manifests have none
    const JsonField given = j["engine_options"]["given"];
    for (std::size_t i = 0; i < given.size(); ++i) {
      const JsonField o = given.element(i);
      s.engine_options.push_back({o["scope"].string(), o["name"].string(), o["value"].string(),
                                  o["command_line"].boolean(), "manifest.json"});
    }
  }
  return s;
}

Json to_json(const Manifest& m) {
  Json j = {{"format_version", m.format_version}};
  for (const auto& [key, field] : kProvenanceFields) j[key] = text_or_null(m.provenance.*field);
  j["date"] = text_or_null(m.provenance.date);
  j["inputs"] = to_json(m.inputs);
  j["shard"] = text_or_null(m.shard);
  Json engines = Json::array();
  for (const EngineEntry& e : m.engines) {
    engines.push_back({{"name", e.name}, {"description", e.description}});
  }
  j["engines"] = engines;
  Json variants = Json::array();
  for (const VariantInfo& v : m.variants) variants.push_back(to_json(v));
  j["variants"] = variants;
  if (m.merged_from.empty()) return j;
  j["merged_from"] = m.merged_from;
  if (m.merged_on) {
    j["merged_on"] = {{"date", text_or_null(m.merged_on->date)},
                      {"git_commit", text_or_null(m.merged_on->git_commit)},
                      {"cpu", text_or_null(m.merged_on->cpu)}};
  }
  Json shards = Json::array();
  for (const MergedShard& s : m.shards) {
    Json p = {{"folder", s.folder}};
    for (const auto& [key, field] : kProvenanceFields) p[key] = text_or_null(s.provenance.*field);
    p["shard"] = text_or_null(s.shard);
    p["date"] = text_or_null(s.provenance.date);
    shards.push_back(p);
  }
  j["shards"] = shards;
  return j;
}

Manifest read_manifest(const std::string& path) {
  const Json json = read_json_file(path);
  const JsonField j(json, path);
  Manifest m;
  if (j.has("format_version")) {
    m.format_version =
        static_cast<int>(j["format_version"].integer(kResultsFormatVersion, kResultsFormatVersion));
  }
  m.provenance = read_provenance(j);
  m.inputs = read_sweep_inputs(j["inputs"]);
  m.shard = j.string_or_empty("shard");
  const JsonField engines = j["engines"];
  for (std::size_t i = 0; i < engines.size(); ++i) {
    const JsonField e = engines.element(i);
    m.engines.push_back({e["name"].string(), e.string_or_empty("description")});
  }
  m.variants = manifest_variants(json, path);
  if (j.has("merged_from")) m.merged_from = j["merged_from"].strings();
  if (j.has("merged_on")) m.merged_on = read_provenance(j["merged_on"]);
  if (j.has("shards")) {
    const JsonField shards = j["shards"];
    for (std::size_t i = 0; i < shards.size(); ++i) {
      const JsonField s = shards.element(i);
      m.shards.push_back({s["folder"].string(), read_provenance(s), s.string_or_empty("shard")});
    }
  }
  return m;
}

}  // namespace modalbench
