// The one rule for names that become paths: scenario, engine, variant and
// tool names each name a folder, so a name must never step out of its
// parent or hide in it ('.', '..', a '/').
#pragma once

#include <filesystem>
#include <string_view>

namespace modalbench {

/// The rule, as messages state it.
inline constexpr std::string_view kNameRule =
    "letters, digits, '-', '_' and '.', not made of dots only (never '.' or '..'), no '/'";

/// Whether `name` is a non-empty run of ASCII letters, digits, '-', '_' and
/// '.' that is not made of dots only.
bool is_name(std::string_view name);

/// `parent / name`, a direct child of `parent`. Throws InputError naming
/// `what` (e.g. "scenario"), the name and the rule when `name` is no name.
std::filesystem::path child_path(const std::filesystem::path& parent, std::string_view name,
                                 std::string_view what);

}  // namespace modalbench
