#include "bench/sweep/engines.h"

#include <fnmatch.h>

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/run/run.h"
#include "core/error.h"
#include "core/parse.h"
#include "engines/registry.h"

namespace modalbench::sweep {

void check_engine_options(const Spec& spec) {
  const std::vector<EngineVariant> all = all_variants();
  std::vector<std::string> names, engines;
  for (const EngineVariant& ev : all) {
    names.push_back(ev.full_name());
    const std::string engine(ev.engine->name);
    if (std::find(engines.begin(), engines.end(), engine) == engines.end()) {
      engines.push_back(engine);
    }
  }
  for (const EngineOption& o : spec.engine_options) {
    const bool engine_scope = std::find(engines.begin(), engines.end(), o.scope) != engines.end();
    const bool variant_scope = std::find(names.begin(), names.end(), o.scope) != names.end();
    if (!o.scope.empty() && !engine_scope && !variant_scope) {
      std::vector<std::string> scopes = engines;
      scopes.insert(scopes.end(), names.begin(), names.end());
      const std::string near = closest_match(o.scope, scopes);
      throw InputError(fmt::format(
          "{}: '{}' is no engine or engine:variant{} (engines: {})", o.source, o.scope,
          near.empty() ? "" : fmt::format("; did you mean '{}'?", near), fmt::join(engines, ", ")));
    }
    // The variants it applies to: the sweep's in its scope, or else the
    // registry's (an option for a variant the sweep leaves out is still
    // checked).
    std::vector<EngineVariant> targets;
    for (const EngineVariant& ev : all) {
      if (scope_rank(o.scope, ev.full_name()) >= 0 &&
          std::find(spec.engines.begin(), spec.engines.end(), ev.full_name()) !=
              spec.engines.end()) {
        targets.push_back(ev);
      }
    }
    if (targets.empty()) {
      for (const EngineVariant& ev : all) {
        if (scope_rank(o.scope, ev.full_name()) >= 0) targets.push_back(ev);
      }
    }
    std::vector<std::string> takers;  // the variants in scope that take it
    for (const EngineVariant& ev : targets) {
      if (engine_option_problem(ev.full_name(), o.name, o.value, ev.variant->options).empty()) {
        takers.push_back(ev.full_name());
      }
    }
    for (const EngineVariant& ev : targets) {
      const std::string problem =
          engine_option_problem(ev.full_name(), o.name, o.value, ev.variant->options);
      if (problem.empty()) continue;
      std::string hint;
      if (o.scope != ev.full_name() && !takers.empty()) {
        std::vector<std::string> ways;
        for (const std::string& t : takers)
          ways.push_back(fmt::format("{}:{}={}", t, o.name, o.value));
        hint = fmt::format(
            " (it applies to every variant of {}; give it to those that take it: --engine-opt {}, "
            "or a table [engine_options.\"{}\"])",
            o.scope.empty() ? std::string("the sweep") : o.scope, fmt::join(ways, ", "),
            takers.front());
      }
      throw InputError(fmt::format("{}: {}{}", o.source, problem, hint));
    }
  }
}

std::vector<std::string> expand_engines(const std::vector<std::string>& patterns) {
  std::vector<std::string> all;
  for (const EngineVariant& ev : all_variants()) all.push_back(ev.full_name());
  std::vector<std::string> out;
  for (const std::string& p : patterns) {
    bool matched = false;
    for (const std::string& name : all) {
      if (fnmatch(p.c_str(), name.c_str(), 0) == 0) {
        matched = true;
        if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
      }
    }
    if (!matched) {
      const std::string near = closest_match(p, all);
      throw InputError(fmt::format("--engines {}: matches no engine variant{} (available: {})", p,
                                   near.empty() ? "" : fmt::format("; did you mean '{}'?", near),
                                   fmt::join(all, ", ")));
    }
  }
  return out;
}

std::vector<EngineEntry> engine_list() {
  std::vector<EngineEntry> out;
  for (const Engine* e : registered_engines())
    out.push_back({std::string(e->name), std::string(e->description)});
  return out;
}

std::vector<VariantInfo> variant_list(const Spec& spec) {
  std::vector<VariantInfo> out;
  for (const std::string& name : spec.engines) out.push_back(describe(find_variant(name)));
  return out;
}

}  // namespace modalbench::sweep
