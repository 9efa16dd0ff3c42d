#include "bench/records/trajectory_header.h"

#include <algorithm>
#include <iterator>

#include <fmt/format.h>
#include <fmt/ranges.h>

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

// The header's precision, scheme and nominal order, each one of the values
// allowed, and the order one that the scheme can have.
void check_scheme_fields(TrajectoryHeader& h, const std::string& where) {
  if (const auto& p = h.precision; p && p->value != "double" && p->value != "float") {
    throw InputError(fmt::format(
        "{}: line {}: header precision '{}': must be double or float (the type the tool "
        "computes in)",
        where, p->line, printable(p->value, 40)));
  }
  if (const auto& s = h.scheme;
      s && std::find(std::begin(kTrajectorySchemes), std::end(kTrajectorySchemes), s->value) ==
               std::end(kTrajectorySchemes)) {
    throw InputError(fmt::format("{}: line {}: header scheme '{}': must be one of {}", where,
                                 s->line, printable(s->value, 40),
                                 fmt::join(kTrajectorySchemes, ", ")));
  }
  if (const auto& o = h.nominal_order) {
    const std::string& v = o->value;
    // Digits only: "4.0", "+4" and "4 (RK4)" are not whole numbers as given.
    const bool digits = !v.empty() && v.size() <= 2 && std::all_of(v.begin(), v.end(), [](char c) {
      return c >= '0' && c <= '9';
    });
    const int n = digits ? std::stoi(v) : 0;
    if (!digits || v[0] == '0' || n < kMinNominalOrder || n > kMaxNominalOrder) {
      throw InputError(fmt::format(
          "{}: line {}: header nominal_order '{}': must be a whole number from {} to {} (the "
          "order in dt of the tool's fixed-step scheme)",
          where, o->line, printable(v, 40), kMinNominalOrder, kMaxNominalOrder));
    }
    h.order = n;
  }
  if (!h.scheme || !h.order) return;
  const std::string& scheme = h.scheme->value;
  const bool euler = scheme.starts_with("semi-implicit-euler");
  const bool runge_kutta = scheme == "explicit-runge-kutta";
  if ((euler && *h.order != 1) || (runge_kutta && *h.order > 4)) {
    throw InputError(fmt::format(
        "{}: line {}: header nominal_order {} contradicts scheme '{}' (line {}): {}", where,
        h.nominal_order->line, *h.order, scheme, h.scheme->line,
        euler ? "a semi-implicit Euler step is first order"
              : "an explicit Runge-Kutta scheme of as many stages as its order is of order 1 to "
                "4"));
  }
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
                                   {"dt", &TrajectoryHeader::dt},
                                   {"precision", &TrajectoryHeader::precision},
                                   {"scheme", &TrajectoryHeader::scheme},
                                   {"nominal_order", &TrajectoryHeader::nominal_order}}) {
    if (const HeaderEntry* e = find_entry(h.entries, key)) h.*field = *e;
  }
  check_scheme_fields(h, where);
  return h;
}

std::string trajectory_header_text(const TrajectoryHeader& h) {
  std::string out;
  for (const HeaderEntry& e : h.entries) out += fmt::format("# {}: {}\n", e.key, e.value);
  return out;
}

}  // namespace modalbench
