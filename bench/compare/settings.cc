// What may differ between the runs besides their results, side by side: the
// versions of the build and engines, the engine options, the engine settings.
#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/compare/internal.h"

namespace modalbench::compare::detail {

namespace {

std::string options_text(const EngineOptions& options) {
  if (options.empty()) return "none";
  std::vector<std::string> items;
  for (const auto& [name, value] : options) items.push_back(fmt::format("{}={}", name, value));
  return fmt::format("{}", fmt::join(items, " "));
}

// The engine options a run's manifest records for `variant`: none for a
// variant its sweep did not run.
EngineOptions options_of(const Run& r, const std::string& variant) {
  if (!r.manifest) return {};
  const std::vector<std::string>& engines = r.manifest->inputs.engines;
  if (std::find(engines.begin(), engines.end(), variant) == engines.end()) return {};
  return options_for(r.manifest->inputs, variant);
}

// A provenance field of a run's manifest, "-" when it has none or does not say.
std::string provenance_text(const Run& r, std::string Provenance::*field) {
  if (!r.manifest) return "-";
  const std::string& v = r.manifest->provenance.*field;
  return v.empty() ? "-" : v;
}

}  // namespace

// The manifests' versions, then each engine's version as its jobs recorded it.
void compare_versions(Comparison& c, const Run& before, const Run& after) {
  for (const auto& [key, field] : {std::pair{"modalbench_version", &Provenance::modalbench_version},
                                   {"git_commit", &Provenance::git_commit},
                                   {"compiler", &Provenance::compiler},
                                   {"build_type", &Provenance::build_type},
                                   {"cxx_flags", &Provenance::cxx_flags},
                                   {"cpu", &Provenance::cpu},
                                   {"date", &Provenance::date}}) {
    c.versions.push_back({key, provenance_text(before, field), provenance_text(after, field)});
  }
  if (!before.variant.empty()) {
    c.versions.push_back({"variant", before.variant, after.variant});
  }
  // Each engine's versions as its jobs recorded them.
  auto engine_versions = [](const Run& r) {
    std::map<std::string, std::set<std::string>> out;
    for (const auto& [folder, m] : r.metrics) {
      if (const auto v = info_of(m, "engine_version")) out[m.engine].insert(*v);
    }
    return out;
  };
  const auto vb = engine_versions(before), va = engine_versions(after);
  std::set<std::string> engines;
  for (const auto& [e, v] : vb) engines.insert(e);
  for (const auto& [e, v] : va) engines.insert(e);
  auto joined = [](const std::map<std::string, std::set<std::string>>& m, const std::string& e) {
    const auto it = m.find(e);
    return it == m.end() ? std::string("-") : fmt::format("{}", fmt::join(it->second, ", "));
  };
  if (!before.variant.empty()) {
    // Each run holds one variant's rows: its engine's version against the other's.
    auto engine_of = [](const std::string& v) { return v.substr(0, v.find(':')); };
    c.versions.push_back({"engine_version", joined(vb, engine_of(before.variant)),
                          joined(va, engine_of(after.variant))});
    return;
  }
  for (const std::string& e : engines)
    c.versions.push_back({e + " engine_version", joined(vb, e), joined(va, e)});
}

void compare_engine_info(Comparison& c, const JobId& id, const JobMetrics& before,
                         const JobMetrics& after, SeenSettings& seen) {
  std::set<std::string> keys;
  for (const auto& [k, v] : before.engine_info) keys.insert(k);
  for (const auto& [k, v] : after.engine_info) keys.insert(k);
  for (const std::string& k : keys) {
    if (k == "timestep") continue;  // the jobs' own dt, the same in matched jobs
    const std::string vb = text_of(info_of(before, k));
    const std::string va = text_of(info_of(after, k));
    if (vb == va) continue;
    if (seen.insert({variant_of(id), k, vb, va}).second) {
      c.settings.push_back({fmt::format("{} engine_info.{}", variant_of(id), k), vb, va});
    }
  }
}

void compare_engine_options(Comparison& c, const Run& before, const Run& after,
                            const std::vector<JobPair>& pairs) {
  std::set<std::string> variants;
  for (const auto& [rb, ra] : pairs) variants.insert(variant_of(job_id(*rb)));
  std::vector<SideBySide> options;
  for (const std::string& v : variants) {
    const std::string tb = options_text(options_of(before, v));
    const std::string ta = options_text(options_of(after, after_variant(after, v)));
    const std::string what =
        after.variant.empty() ? v : fmt::format("{} / {}", v, after_variant(after, v));
    if (tb != "none" || ta != "none") options.push_back({what + " engine options", tb, ta});
  }
  c.settings.insert(c.settings.begin(), options.begin(), options.end());
}

}  // namespace modalbench::compare::detail
