#include "bench/records/trajectory_header.h"

#include <algorithm>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parse.h"

namespace modalbench {

namespace {

// The entry of `key`, if the header has one.
const HeaderEntry* find_entry(const std::vector<HeaderEntry>& entries, const std::string& key) {
  const auto it = std::find_if(entries.begin(), entries.end(),
                               [&key](const HeaderEntry& e) { return e.key == key; });
  return it == entries.end() ? nullptr : &*it;
}

}  // namespace

TextFields TrajectoryHeader::fields() const {
  TextFields out;
  for (const HeaderEntry& e : entries) out.emplace_back(e.key, e.value);
  return out;
}

bool valid_header_key(const std::string& key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

TrajectoryHeader read_trajectory_header(
    const std::vector<std::pair<std::size_t, std::string>>& lines, const std::string& where) {
  TrajectoryHeader h;
  for (const auto& [number, line] : lines) {
    if (line.empty() || line[0] != '#') continue;
    const std::string body = trim(line.substr(1));
    const auto colon = body.find(':');
    if (colon == std::string::npos) continue;  // a comment
    const std::string key = trim(body.substr(0, colon));
    if (!valid_header_key(key)) continue;  // prose with a colon: a comment
    if (const HeaderEntry* first = find_entry(h.entries, key)) {
      throw InputError(fmt::format("{}: line {}: header key '{}' given twice (first on line {})",
                                   where, number, key, first->line));
    }
    h.entries.push_back({key, trim(body.substr(colon + 1)), number});
  }
  if (const HeaderEntry* v = find_entry(h.entries, "format_version")) {
    if (v->value != std::to_string(kTrajectoryFormatVersion)) {
      throw InputError(
          fmt::format("{}: line {}: format_version '{}': this modalbench reads format {}", where,
                      v->line, printable(v->value), kTrajectoryFormatVersion));
    }
  }
  for (const auto& [key, field] : {std::pair{"tool", &TrajectoryHeader::tool},
                                   {"variant", &TrajectoryHeader::variant},
                                   {"version", &TrajectoryHeader::version},
                                   {"scenario", &TrajectoryHeader::scenario},
                                   {"dt", &TrajectoryHeader::dt}}) {
    if (const HeaderEntry* e = find_entry(h.entries, key)) h.*field = *e;
  }
  return h;
}

std::string trajectory_header_text(const TrajectoryHeader& h) {
  std::string out;
  for (const HeaderEntry& e : h.entries) out += fmt::format("# {}: {}\n", e.key, e.value);
  return out;
}

}  // namespace modalbench
