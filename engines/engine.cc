#include "engines/engine.h"

#include <fmt/format.h>

#include "core/error.h"

namespace modalbench {

std::string EngineVariant::full_name() const {
  return fmt::format("{}:{}", engine->name, variant->name);
}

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

EngineOptions parse_engine_options(std::span<const std::string> items) {
  EngineOptions options;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw InputError(
          fmt::format("--engine-opt {}: expected name=value, e.g. --engine-opt erp=0.2", item));
    }
    options[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return options;
}

void check_engine_options(std::string_view engine, const EngineOptions& options,
                          std::span<const std::string_view> known) {
  for (const auto& [name, value] : options) {
    bool found = false;
    for (std::string_view k : known) found = found || k == name;
    if (!found) {
      throw InputError(
          fmt::format("--engine-opt {}={}: {} has no option '{}' ({})", name, value, engine, name,
                      known.empty() ? std::string("it takes none")
                                    : fmt::format("options: {}", fmt::join(known, ", "))));
    }
  }
}

}  // namespace modalbench
