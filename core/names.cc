#include "core/names.h"

#include <algorithm>
#include <string>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parse.h"

namespace modalbench {

bool is_name(std::string_view name) {
  const auto allowed = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_' || c == '.';
  };
  return !name.empty() && std::all_of(name.begin(), name.end(), allowed) &&
         name.find_first_not_of('.') != std::string_view::npos;
}

std::filesystem::path child_path(const std::filesystem::path& parent, std::string_view name,
                                 std::string_view what) {
  if (!is_name(name)) {
    throw InputError(fmt::format("{} '{}': not a name ({}): it would name a path outside {}", what,
                                 printable(name, 80), kNameRule, printable(parent.string())));
  }
  return parent / std::string(name);
}

}  // namespace modalbench
