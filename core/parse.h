// Reading what users type (command-line values, --set overrides, paths) and
// showing it back in a one-line error message.
#pragma once

#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace modalbench {

/// The number the whole of `text` spells (strtod's syntax: 1e-3, inf, nan),
/// or nullopt for anything else, trailing characters and values beyond a
/// double's range included. Every byte counts: a NUL inside the text (which
/// strtod would take for its end) makes it no number. Range rules are the
/// caller's.
inline std::optional<double> parse_number(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || end != text.c_str() + text.size() || errno == ERANGE) {
    return std::nullopt;
  }
  return value;
}

/// `text` without its leading and trailing spaces and tabs.
inline std::string trim(std::string_view text) {
  const auto b = text.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  const auto e = text.find_last_not_of(" \t");
  return std::string(text.substr(b, e - b + 1));
}

/// `text` as it may appear inside a one-line message: control characters
/// (line breaks, tabs, escape codes) spelled as \n, \r, \t or \xNN, and text
/// longer than `max_length` bytes cut there and ended with "...".
inline std::string printable(std::string_view text, std::size_t max_length = 200) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_length) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

/// What the file at `path` is when it is not a regular file ("a folder", "a
/// FIFO (named pipe)", "a character device", ...), "" for a regular file (or
/// a link to one) and for a path that does not exist. Uses stat(2) only: it
/// opens nothing, so a FIFO is not blocked on.
inline std::string non_regular_file_kind(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "";
  if (S_ISREG(st.st_mode)) return "";
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISFIFO(st.st_mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(st.st_mode)) return "a character device";
  if (S_ISBLK(st.st_mode)) return "a block device";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "a special file";
}

}  // namespace modalbench
