#include "scenarios/scenario.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/modal.h"
#include "core/parse.h"

namespace modalbench {

namespace {

enum class Kind { kNumber, kMode };

/// One field of a scenario file, where it lives and what it accepts:
/// [min, max] (and 0 as well when `zero_too`); the rules between fields
/// (a <= L, bob_radius < L, dt <= duration, the step count, the reference's
/// work) are checked after every field.
struct Field {
  std::string_view section;
  std::string_view key;
  Kind kind;
  double min;
  double max;
  bool zero_too;
  bool required;
  std::string_view meaning;
  std::string_view unit;
  double& (*ref)(Scenario&, double& scratch);
};

#define MODALBENCH_FIELD(expr) [](Scenario& s, double&) -> double& { return s.expr; }

using namespace limits;

const std::array<Field, 19> kFields = {{
    {"parameters", "m1", Kind::kNumber, kMinMass, kMaxMass, false, true, "bob mass", "kg",
     MODALBENCH_FIELD(parameters.m1)},
    {"parameters", "m2", Kind::kNumber, kMinMass, kMaxMass, false, true, "cart mass", "kg",
     MODALBENCH_FIELD(parameters.m2)},
    {"parameters", "k", Kind::kNumber, 0.0, kMaxStiffness, false, true, "spring stiffness", "N/m",
     MODALBENCH_FIELD(parameters.k)},
    {"parameters", "L", Kind::kNumber, kMinLength, kMaxLength, false, true, "pendulum length", "m",
     MODALBENCH_FIELD(parameters.L)},
    {"parameters", "a", Kind::kNumber, kMinLength, kMaxLength, false, true,
     "pivot to spring attachment, at most L", "m", MODALBENCH_FIELD(parameters.a)},
    {"parameters", "g", Kind::kNumber, 0.0, kMaxGravity, false, true, "gravity", "m/s^2",
     MODALBENCH_FIELD(parameters.g)},
    {"parameters", "bob_radius", Kind::kNumber, kMinBobRadius, kMaxLength, true, true,
     "bob sphere radius, 0 for a point mass, less than L", "m",
     MODALBENCH_FIELD(parameters.bob_radius)},
    // Damping and forcing (docs/model.md, section 8): 0 unless given.
    {"parameters", "c_theta", Kind::kNumber, 0.0, kMaxDamping, false, false,
     "hinge damping, -c_theta thetadot", "N m s/rad", MODALBENCH_FIELD(parameters.c_theta)},
    {"parameters", "c_x", Kind::kNumber, 0.0, kMaxDamping, false, false, "cart damping, -c_x xdot",
     "N s/m", MODALBENCH_FIELD(parameters.c_x)},
    {"parameters", "F0", Kind::kNumber, -kMaxForcing, kMaxForcing, false, false,
     "force on the cart, F0 sin(Omega t)", "N", MODALBENCH_FIELD(parameters.F0)},
    {"parameters", "T0", Kind::kNumber, -kMaxForcing, kMaxForcing, false, false,
     "torque on the pendulum, T0 sin(Omega t)", "N m", MODALBENCH_FIELD(parameters.T0)},
    {"parameters", "Omega", Kind::kNumber, kMinForcingFrequency, kMaxForcingFrequency, true, false,
     "forcing frequency, more than 0 when F0 or T0 is not 0", "rad/s",
     MODALBENCH_FIELD(parameters.Omega)},
    {"initial", "theta0_deg", Kind::kNumber, -kMaxAngleDeg, kMaxAngleDeg, false, true,
     "initial angle", "degrees", MODALBENCH_FIELD(initial.theta0_deg)},
    {"initial", "x0", Kind::kNumber, -kMaxDisplacement, kMaxDisplacement, false, false,
     "initial cart displacement", "m", MODALBENCH_FIELD(initial.x0)},
    {"initial", "thetadot0", Kind::kNumber, -kMaxAngularVelocity, kMaxAngularVelocity, false, false,
     "initial angular velocity", "rad/s", MODALBENCH_FIELD(initial.thetadot0)},
    {"initial", "xdot0", Kind::kNumber, -kMaxVelocity, kMaxVelocity, false, false,
     "initial cart velocity", "m/s", MODALBENCH_FIELD(initial.xdot0)},
    // excite_mode is an int in the scenario: it goes through a scratch double.
    {"initial", "excite_mode", Kind::kMode, 0.0, 2.0, false, false,
     "mode to excite alone: 0 (none), 1 or 2", "",
     [](Scenario&, double& scratch) -> double& { return scratch; }},
    {"simulation", "duration", Kind::kNumber, kMinDt, kMaxDuration, false, true, "simulated time",
     "s", MODALBENCH_FIELD(duration)},
    {"simulation", "dt", Kind::kNumber, kMinDt, kMaxDt, false, true,
     "time step, at most the duration", "s", MODALBENCH_FIELD(dt)},
}};

#undef MODALBENCH_FIELD

constexpr std::array<std::string_view, 2> kTopLevelStrings = {"name", "description"};

const Field* find_field(std::string_view section, std::string_view key) {
  for (const Field& f : kFields) {
    if (f.key == key && (section.empty() || f.section == section)) return &f;
  }
  return nullptr;
}

std::vector<std::string> keys_of(std::string_view section) {
  std::vector<std::string> keys;
  for (const Field& f : kFields) {
    if (f.section == section) keys.emplace_back(f.key);
  }
  return keys;
}

std::string suggestion(std::string_view word, std::span<const std::string> candidates) {
  const std::string best = closest_match(word, candidates);
  return best.empty() ? std::string() : fmt::format("; did you mean '{}'?", best);
}

std::string format_value(double v) { return fmt::format("{}", v); }

/// A limit as docs/model.md writes it: 0.001, 100, 1e4, 1e-7.
std::string limit_text(double v) {
  std::string text = fmt::format("{:.4g}", v);
  const auto e = text.find('e');
  if (e == std::string::npos) return text;
  std::string mantissa = text.substr(0, e);
  std::string exponent = text.substr(e + 1);
  const bool negative = exponent[0] == '-';
  exponent.erase(0, 1);  // the sign
  exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
  return fmt::format("{}e{}{}", mantissa, negative ? "-" : "", exponent);
}

/// "from 0.001 to 10000 kg" (or "0 or from ...").
std::string range_text(const Field& f) {
  if (f.kind == Kind::kMode) return "0, 1 or 2";
  const std::string unit = f.unit.empty() ? "" : fmt::format(" {}", f.unit);
  return fmt::format("{}from {} to {}{}", f.zero_too ? "0 or " : "", limit_text(f.min),
                     limit_text(f.max), unit);
}

/// A field's value, as the user wrote it, and where it came from
/// ("file.toml: [parameters] k").
struct Value {
  double number;
  std::string text;
  std::string origin;
};

void check_rule(const Field& f, const Value& v) {
  const double x = v.number;
  const bool in_range = std::isfinite(x) && ((x >= f.min && x <= f.max) || (f.zero_too && x == 0));
  const bool whole = f.kind != Kind::kMode || x == std::floor(x);
  if (!in_range || !whole) {
    throw InputError(fmt::format("{} = {}: must be {}{} ({})", v.origin, v.text,
                                 std::isfinite(x) ? "" : "a finite number ", range_text(f),
                                 f.meaning));
  }
}

/// The text of a TOML value, for a message: one line, at most 80 bytes (a
/// table written as an inline one).
std::string node_text(const toml::node& node) {
  std::ostringstream out;
  if (const auto* table = node.as_table(); table != nullptr && !table->is_inline()) {
    toml::table copy = *table;
    copy.is_inline(true);
    out << copy;
  } else {
    node.visit([&out](const auto& n) { out << n; });
  }
  return printable(out.str(), 80);
}

/// A value as the file spells it (1e300, not 1.0000000000000001e+300),
/// from its source region; node_text() for one that spans lines or a table
/// given by a header.
std::string given_text(std::string_view toml_text, const toml::node& node) {
  const toml::source_region& r = node.source();
  const auto* table = node.as_table();
  if ((table != nullptr && !table->is_inline()) || r.begin.line == 0 ||
      r.begin.line != r.end.line || r.end.column <= r.begin.column) {
    return node_text(node);
  }
  std::size_t at = 0;
  for (toml::source_index line = 1; line < r.begin.line; ++line) {
    at = toml_text.find('\n', at);
    if (at == std::string_view::npos) return node_text(node);
    ++at;
  }
  // Columns count code points: step over UTF-8 continuation bytes.
  auto advance = [&](std::size_t from, toml::source_index points) {
    while (points > 0 && from < toml_text.size()) {
      ++from;
      while (from < toml_text.size() &&
             (static_cast<unsigned char>(toml_text[from]) & 0xC0) == 0x80)
        ++from;
      --points;
    }
    return from;
  };
  const std::size_t begin = advance(at, r.begin.column - 1);
  const std::size_t end = advance(begin, r.end.column - r.begin.column);
  if (begin >= toml_text.size()) return node_text(node);
  return printable(toml_text.substr(begin, end - begin), 80);
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time:
      return "a date or time";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "not a value";
  }
}

bool valid_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

std::string join(std::span<const std::string> items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

/// The number a TOML value holds, or nullopt if it holds none: integers are
/// converted as they are (value<double>() refuses one a double does not hold
/// exactly, which would read as "not a number").
std::optional<double> number_of(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

}  // namespace

double rate_bound(const Parameters& p, const State& s0) {
  const double inertia = pivot_inertia(p);
  const double e = energy(p, s0);  // >= 0: every term of T and U is
  const double e_max = p.k > 0.0 ? std::sqrt(2.0 * e / p.k) : 0.0;
  const double pendulum = (p.m1 * p.g * p.L + p.k * p.a * (2.0 * p.a + e_max)) / inertia;
  const double cart = 2.0 * p.k / p.m2;
  // Damping decays at up to c / m per second, and the forcing drives the
  // motion at Omega.
  const double decay = std::max(p.c_theta / inertia, p.c_x / p.m2);
  const double drive = is_forced(p) ? p.Omega : 0.0;
  return std::max(
      {std::sqrt(pendulum), std::sqrt(cart), std::sqrt(2.0 * e / inertia), decay, drive});
}

State Scenario::initial_state() const {
  return {initial.theta0_deg * std::numbers::pi / 180.0, initial.x0, initial.thetadot0,
          initial.xdot0};
}

std::int64_t Scenario::steps(double step) const {
  // 2^63 is exactly a double; any ratio at or above it does not fit.
  constexpr double kTooMany = 9223372036854775808.0;
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  if (!(step > 0.0)) return kMax;  // 0, negative or not a number: no step at all
  const double ratio = duration / step;
  if (std::isnan(ratio) || ratio >= kTooMany) return kMax;
  if (ratio <= 0.0) return 0;
  const double nearest = std::round(ratio);
  const double whole =
      std::abs(ratio - nearest) <= 1e-9 * std::max(1.0, ratio) ? nearest : std::floor(ratio);
  return whole >= kTooMany ? kMax : static_cast<std::int64_t>(whole);  // in range: checked
}

Override parse_override(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == text.size()) {
    throw InputError(
        fmt::format("--set {}: expected name=value, e.g. --set k=200", printable(text)));
  }
  return {std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

Scenario parse_scenario(std::string_view toml_text, std::string_view source_text,
                        std::span<const Override> overrides) {
  const std::string source = printable(source_text);
  toml::table table;
  try {
    table = toml::parse(toml_text, source_text);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, where.line, where.column,
                                 printable(e.description())));
  }

  Scenario s;
  s.source = std::string(source_text);
  std::map<std::string_view, Value> values;  // keyed by field key
  bool name_given = false;

  std::vector<std::string> top_level(kTopLevelStrings.begin(), kTopLevelStrings.end());
  for (std::string_view section : {"parameters", "initial", "simulation"}) {
    top_level.emplace_back(section);
  }

  for (const auto& [key_node, node] : table) {
    const std::string_view key = key_node.str();
    if (key == "name" || key == "description") {
      const auto* str = node.as_string();
      if (str == nullptr) {
        throw InputError(fmt::format("{}: {} = {}: must be a string, not {}", source, key,
                                     given_text(toml_text, node), type_name(node)));
      }
      const std::string& text = str->get();
      if (key == "description") {
        if (std::any_of(text.begin(), text.end(),
                        [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
          throw InputError(
              fmt::format("{}: description = \"{}\": must be one line, without control characters",
                          source, printable(text, 80)));
        }
        if (text.size() > kMaxDescriptionLength) {
          throw InputError(
              fmt::format("{}: description = \"{}\": must be at most {} bytes (it "
                          "is {})",
                          source, printable(text, 80), kMaxDescriptionLength, text.size()));
        }
      }
      (key == "name" ? s.name : s.description) = text;
      name_given = name_given || key == "name";
      continue;
    }
    if (key == "parameters" || key == "initial" || key == "simulation") {
      const auto* section = node.as_table();
      if (section == nullptr) {
        throw InputError(fmt::format("{}: {} = {}: must be a table ([{}]), not {}", source, key,
                                     node_text(node), key, type_name(node)));
      }
      for (const auto& [field_key, value_node] : *section) {
        const Field* f = find_field(key, field_key.str());
        if (f == nullptr) {
          const auto allowed = keys_of(key);
          const Field* elsewhere = find_field("", field_key.str());
          if (elsewhere != nullptr) {
            throw InputError(fmt::format("{}: [{}] {}: belongs in the [{}] table", source, key,
                                         elsewhere->key, elsewhere->section));
          }
          throw InputError(fmt::format("{}: unknown key '{}' in [{}]{} (allowed: {})", source,
                                       printable(field_key.str(), 80), key,
                                       suggestion(field_key.str(), allowed), join(allowed)));
        }
        std::string origin = fmt::format("{}: [{}] {}", source, key, f->key);
        const std::optional<double> number = number_of(value_node);
        if (!number) {
          throw InputError(fmt::format("{} = {}: must be a number, not {} ({}: {})", origin,
                                       given_text(toml_text, value_node), type_name(value_node),
                                       f->meaning, range_text(*f)));
        }
        if (f->kind == Kind::kMode && !value_node.is_integer()) {
          throw InputError(fmt::format("{} = {}: must be an integer, not {} ({})", origin,
                                       given_text(toml_text, value_node), type_name(value_node),
                                       f->meaning));
        }
        values[f->key] = {*number, given_text(toml_text, value_node), std::move(origin)};
      }
      continue;
    }
    if (const Field* f = find_field("", key)) {
      throw InputError(fmt::format("{}: '{}' belongs in the [{}] table", source, key, f->section));
    }
    throw InputError(fmt::format("{}: unknown key '{}'{} (allowed: {})", source, printable(key, 80),
                                 suggestion(key, top_level), join(top_level)));
  }

  for (const Override& o : overrides) {
    std::string_view name = o.name;
    std::string_view section;
    bool bad_section = false;
    if (const auto dot = name.find('.'); dot != std::string_view::npos) {
      section = name.substr(0, dot);
      name = name.substr(dot + 1);
      bad_section = section.empty();  // ".k": a table name is missing
    }
    const Field* f = bad_section ? nullptr : find_field(section, name);
    if (f == nullptr) {
      std::vector<std::string> bare;
      for (const Field& field : kFields) bare.emplace_back(field.key);
      throw InputError(fmt::format("--set {}={}: unknown field '{}'{} (allowed: {})",
                                   printable(o.name, 80), printable(o.value, 80),
                                   printable(o.name, 80), suggestion(o.name, bare), join(bare)));
    }
    const std::string given = o.option == "--set" ? fmt::format("--set {}", f->key) : o.option;
    const std::optional<double> number = parse_number(o.value);
    if (!number) {
      throw InputError(fmt::format("{} with {} = {}: not a number within a double's range ({}: {})",
                                   source, given, printable(o.value, 80), f->meaning,
                                   range_text(*f)));
    }
    values[f->key] = {*number, printable(o.value, 80), fmt::format("{} with {}", source, given)};
  }

  // Every field: present if required, and within its range.
  double mode = 0.0;
  for (const Field& f : kFields) {
    const auto it = values.find(f.key);
    if (it == values.end()) {
      if (f.required) {
        throw InputError(fmt::format("{}: missing [{}] {} ({}: {})", source, f.section, f.key,
                                     f.meaning, range_text(f)));
      }
      continue;
    }
    check_rule(f, it->second);
    f.ref(s, mode) = it->second.number;
  }
  s.initial.excite_mode = static_cast<int>(mode);

  // Rules between fields.
  const Parameters& p = s.parameters;
  if (p.a > p.L) {
    throw InputError(fmt::format("{} = {}: must satisfy a <= L (L = {} m)", values.at("a").origin,
                                 values.at("a").text, format_value(p.L)));
  }
  if (!(p.bob_radius < p.L)) {
    throw InputError(fmt::format(
        "{} = {}: must be less than L (L = {} m), or the bob holds the "
        "pivot",
        values.at("bob_radius").origin, values.at("bob_radius").text, format_value(p.L)));
  }
  if (is_forced(p) && !(p.Omega > 0.0)) {
    const std::string force = p.F0 != 0.0 ? "F0" : "T0";
    if (const auto it = values.find("Omega"); it != values.end()) {
      throw InputError(fmt::format(
          "{} = {}: must be more than 0 when {} is not 0 (forcing frequency: from {} to {} rad/s)",
          it->second.origin, it->second.text, force, limit_text(kMinForcingFrequency),
          limit_text(kMaxForcingFrequency)));
    }
    throw InputError(fmt::format(
        "{} = {}: needs [parameters] Omega, the forcing frequency (from {} to {} rad/s)",
        values.at(force).origin, values.at(force).text, limit_text(kMinForcingFrequency),
        limit_text(kMaxForcingFrequency)));
  }
  if (s.dt > s.duration) {
    throw InputError(fmt::format("{} = {}: must satisfy dt <= duration (duration = {} s)",
                                 values.at("dt").origin, values.at("dt").text,
                                 format_value(s.duration)));
  }
  // The step count: the ratio as a double, compared with the limit before
  // any conversion to an integer (steps() rounds a ratio within 1e-9 of a
  // whole number, so a ratio just below kMaxSteps + 1 may round up to it).
  if (const double ratio = s.duration / s.dt;
      !(ratio < static_cast<double>(kMaxSteps) + 1.0) || s.steps(s.dt) > kMaxSteps) {
    throw InputError(fmt::format(
        "{} = {}: duration / dt = {} s / {} s = {:.4g} steps, more than the {} a run keeps in "
        "memory (the trajectory and both references at every step); use a larger dt or a "
        "shorter duration",
        values.at("dt").origin, values.at("dt").text, format_value(s.duration), format_value(s.dt),
        ratio, kMaxSteps));
  }
  if (s.initial.excite_mode != 0) {
    for (std::string_view derived : {"x0", "xdot0"}) {
      if (const auto it = values.find(derived); it != values.end()) {
        throw InputError(fmt::format(
            "{} = {}: not allowed with excite_mode = {}, which derives it from the mode shape",
            it->second.origin, it->second.text, s.initial.excite_mode));
      }
    }
    const ModalSolution modes = solve_modes(p);
    const int i = s.initial.excite_mode - 1;
    const std::string& origin = values.at("excite_mode").origin;
    if (modes.shapes(0, i) == 0.0 || !std::isfinite(modes.ratio(i))) {
      throw InputError(fmt::format(
          "{} = {}: mode {} does not move the pendulum (k = {} N/m), so theta0 cannot set it",
          origin, s.initial.excite_mode, s.initial.excite_mode, format_value(p.k)));
    }
    s.initial.x0 = modes.ratio(i) * s.initial.theta0_deg * std::numbers::pi / 180.0;
    s.initial.xdot0 = modes.ratio(i) * s.initial.thetadot0;
    // The derived values obey the limits the given ones would.
    for (std::string_view derived : {"x0", "xdot0"}) {
      const Field& f = *find_field("initial", derived);
      const double v = derived == "x0" ? s.initial.x0 : s.initial.xdot0;
      if (!(v >= f.min && v <= f.max)) {
        throw InputError(fmt::format(
            "{} = {}: derives {} = {} {} (mode {}'s x/theta = {} m/rad times {}), outside {} "
            "{}; use a smaller {}",
            origin, s.initial.excite_mode, derived, format_value(v), f.unit, s.initial.excite_mode,
            format_value(modes.ratio(i)), derived == "x0" ? "theta0" : "thetadot0", f.meaning,
            range_text(f), derived == "x0" ? "theta0_deg" : "thetadot0"));
      }
    }
  }
  if (values.find("x0") == values.end() && s.initial.excite_mode == 0) {
    throw InputError(
        fmt::format("{}: missing [initial] x0 (initial cart displacement, m; or "
                    "excite_mode = 1 or 2 to derive it)",
                    source));
  }
  // The nonlinear reference's work, which grows with how fast the system can
  // move times how long it is followed.
  const double rate = rate_bound(p, s.initial_state());
  if (const double radians = rate * s.duration; !(radians <= kMaxReferenceRadians)) {
    throw InputError(fmt::format(
        "{} = {}: the nonlinear reference would follow {:.3g} rad of the fastest motion (its "
        "rate bound is {:.4g} rad/s with these parameters and initial state, docs/model.md), "
        "more than the {} it is allowed; use a duration of at most {:.4g} s",
        values.at("duration").origin, values.at("duration").text, radians, rate,
        limit_text(kMaxReferenceRadians), kMaxReferenceRadians / rate));
  }

  if (name_given && s.name.empty()) {
    throw InputError(fmt::format(
        "{}: name = \"\": must not be empty (leave it out to use the file name)", source));
  }
  if (s.name.empty()) {
    s.name = std::filesystem::path(std::string(source_text)).stem().string();
  }
  if (!valid_name(s.name)) {
    throw InputError(fmt::format(
        "{}: name = \"{}\": must be letters, digits, '.', '_' or '-' (it names result folders)",
        source, printable(s.name, 80)));
  }
  if (s.name.size() > kMaxNameLength) {
    throw InputError(fmt::format(
        "{}: name = \"{}\": must be at most {} characters (it names result folders; it is {})",
        source, printable(s.name, 80), kMaxNameLength, s.name.size()));
  }
  return s;
}

Scenario load_scenario_file(const std::string& path, std::span<const Override> overrides) {
  const std::string shown = printable(path);
  // What the path is, from stat alone: a FIFO is never opened (it would
  // block), a folder or a device never read (they hang or never end).
  if (const std::string kind = non_regular_file_kind(path); !kind.empty()) {
    throw InputError(
        fmt::format("{}: is {}, not a scenario file (a regular .toml file)", shown, kind));
  }
  // O_NONBLOCK: should the path have become a FIFO since, open does not wait.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    throw InputError(
        fmt::format("{}: cannot read scenario file ({})", shown, std::strerror(errno)));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    throw InputError(fmt::format("{}: is not a regular file, not a scenario file", shown));
  }
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxFileBytes) {
    throw InputError(fmt::format("{}: is {} bytes, more than the {} a scenario file may hold",
                                 shown, st.st_size, kMaxFileBytes));
  }
  // Read at most one byte past the limit (a file that grows, or one whose
  // size stat does not tell, such as those of /proc).
  std::string text;
  char buffer[1 << 14];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(
          fmt::format("{}: cannot read scenario file ({})", shown, std::strerror(errno)));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > kMaxFileBytes) {
      throw InputError(fmt::format("{}: holds more than the {} bytes a scenario file may hold",
                                   shown, kMaxFileBytes));
    }
  }
  return parse_scenario(text, path, overrides);
}

Scenario find_scenario(const std::string& name_or_path, std::span<const Override> overrides) {
  std::vector<std::string> names;
  for (const BuiltinScenario& b : builtin_scenarios()) names.emplace_back(b.name);
  if (name_or_path.empty()) {
    throw InputError(
        fmt::format("--scenario '': empty; give a built-in scenario ({}) or a path to a .toml file",
                    join(names)));
  }
  for (const BuiltinScenario& b : builtin_scenarios()) {
    if (b.name == name_or_path) {
      Scenario s = parse_scenario(b.toml, fmt::format("built-in scenario '{}'", b.name), overrides);
      s.source = "built-in";
      return s;
    }
  }
  std::error_code ec;  // a path too long to look up is not an error here
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               name_or_path.ends_with(".toml") ||
                               std::filesystem::exists(name_or_path, ec);
  if (looks_like_path) return load_scenario_file(name_or_path, overrides);
  throw InputError(
      fmt::format("--scenario {}: unknown scenario{} (built-in: {}; or a path to a "
                  ".toml file)",
                  printable(name_or_path), suggestion(name_or_path, names), join(names)));
}

std::vector<std::string> scenario_field_names() {
  std::vector<std::string> names(kTopLevelStrings.begin(), kTopLevelStrings.end());
  for (const Field& f : kFields) names.push_back(fmt::format("{}.{}", f.section, f.key));
  return names;
}

std::string closest_match(std::string_view word, std::span<const std::string> candidates) {
  // Levenshtein distance, ignoring case.
  auto distance = [](std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                          std::tolower(static_cast<unsigned char>(b[j - 1]));
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
        diagonal = up;
      }
    }
    return row[b.size()];
  };
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = distance(word, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace modalbench
