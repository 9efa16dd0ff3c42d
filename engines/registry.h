// The registry: every engine adapter compiled in, and lookup by name.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "engines/engine.h"

namespace modalbench {

/// Every engine compiled in, in registration order (engines/CMakeLists.txt).
std::span<const Engine* const> registered_engines();

/// Every variant of every registered engine.
std::vector<EngineVariant> all_variants();

/// Looks up "engine:variant" (or "engine" when it has one variant). Throws
/// InputError naming the nearest valid name for an unknown one.
EngineVariant find_variant(std::string_view name);

}  // namespace modalbench
