#include "engines/registry.h"

#include <string>

#include <fmt/format.h>

#include "core/error.h"

namespace modalbench {

std::vector<EngineVariant> all_variants() {
  std::vector<EngineVariant> out;
  for (const Engine* e : registered_engines()) {
    for (const Variant& v : e->variants) out.push_back({e, &v});
  }
  return out;
}

EngineVariant find_variant(std::string_view name) {
  const auto colon = name.find(':');
  const std::string_view engine_name = name.substr(0, colon);
  std::vector<std::string> all;
  for (const EngineVariant& ev : all_variants()) all.push_back(ev.full_name());
  auto unknown = [&](std::string_view what) {
    const std::string near = closest_match(name, all);
    return InputError(fmt::format(
        "--engine {}: unknown {}{} (available: {})", name, what,
        near.empty() ? "" : fmt::format("; did you mean '{}'?", near),
        all.empty() ? "none: no engine was compiled in" : fmt::format("{}", fmt::join(all, ", "))));
  };
  for (const Engine* e : registered_engines()) {
    if (e->name != engine_name) continue;
    if (colon == std::string_view::npos) {
      if (e->variants.size() == 1) return {e, &e->variants[0]};
      throw InputError(fmt::format("--engine {}: name a variant, engine:variant (one of {})", name,
                                   fmt::join(all, ", ")));
    }
    const std::string_view variant_name = name.substr(colon + 1);
    for (const Variant& v : e->variants) {
      if (v.name == variant_name) return {e, &v};
    }
    throw unknown("variant");
  }
  throw unknown("engine");
}

}  // namespace modalbench
