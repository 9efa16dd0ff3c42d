// Reading numbers that users type (command-line values, --set overrides).
#pragma once

#include <cerrno>
#include <cstdlib>
#include <optional>
#include <string>

namespace modalbench {

/// The number the whole of `text` spells (strtod's syntax: 1e-3, inf, nan),
/// or nullopt for anything else, trailing characters and values beyond a
/// double's range included. Range rules are the caller's.
inline std::optional<double> parse_number(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE) return std::nullopt;
  return value;
}

}  // namespace modalbench
