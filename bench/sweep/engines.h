// What a sweep asks of the engines compiled in: its engine patterns
// expanded to variants, its engine options checked against what each
// variant takes, and the engines and variants its manifest records.
#pragma once

#include <string>
#include <vector>

#include "bench/records/json.h"
#include "bench/records/variant_info.h"
#include "bench/sweep/spec.h"

namespace modalbench::sweep {

/// Checks the engine options against what each variant takes
/// (Variant::options, the list its factory checks), before any job runs:
/// a scope that names no engine or variant, an option a variant of its
/// scope does not know, a value outside its range. A scope with no variant
/// in the sweep is checked against the registry's variants of it. Throws
/// InputError naming where the option was given.
void check_engine_options(const Spec& spec);

/// Every engine:variant that one of `patterns` (fnmatch globs) matches, in
/// the patterns' order, each once. Throws InputError for a pattern that
/// matches nothing, naming the nearest variant.
std::vector<std::string> expand_engines(const std::vector<std::string>& patterns);

/// The registered engines, name and description, for the manifest.
std::vector<EngineEntry> engine_list();

/// Each variant of the sweep (spec.engines) as the results record it.
std::vector<VariantInfo> variant_list(const Spec& spec);

}  // namespace modalbench::sweep
