// The scenario loader's checks of the values read.cc reads (each field's
// range, the rules between fields, the name), and where a scenario comes
// from: a built-in or a file.
#include "scenarios/scenario.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>

#include <fmt/format.h>

#include "core/error.h"
#include "core/input_file.h"
#include "core/modal.h"
#include "core/names.h"
#include "core/parse.h"
#include "scenarios/fields.h"

namespace modalbench {

namespace {

using namespace limits;
using namespace scenario_fields;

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

// Every field: present if required, and within its range.
void set_fields(const Values& values, const std::string& source, Scenario& s) {
  double mode = 0.0;
  double joint = 0.0;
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
    f.ref(s, f.kind == Kind::kJoint ? joint : mode) = it->second.number;
  }
  s.initial.excite_mode = static_cast<int>(mode);
  s.parameters.joint = joint != 0.0 ? Joint::kBall : Joint::kHinge;
}

// The rules between fields, and the step count.
void check_relations(const Scenario& s, const Values& values) {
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
  if (p.joint == Joint::kHinge) {
    // The hinge holds the pendulum in the x-z plane: it has no phi.
    for (std::string_view key : {"phi0_deg", "phidot0"}) {
      if (const auto it = values.find(key); it != values.end() && it->second.number != 0.0) {
        throw InputError(fmt::format(
            "{} = {}: needs [parameters] joint = \"ball\" (a hinge keeps the pendulum in the "
            "x-z plane)",
            it->second.origin, it->second.text));
      }
    }
  } else {
    if (p.T0 != 0.0) {
      throw InputError(fmt::format(
          "{} = {}: must be 0 with joint = \"ball\" (a torque about a fixed axis would drive "
          "the bob's spin about the rod, which the spherical system holds at 0)",
          values.at("T0").origin, values.at("T0").text));
    }
    if (s.initial.excite_mode != 0) {
      throw InputError(
          fmt::format("{} = {}: not available with joint = \"ball\" (excite_mode names the planar "
                      "system's two modes); give theta0_deg, phi0_deg and x0 instead",
                      values.at("excite_mode").origin, values.at("excite_mode").text));
    }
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
}

// With excite_mode, x0 and xdot0 come from the mode shape, within the limits
// the given ones would obey.
void derive_mode_state(const Values& values, Scenario& s) {
  for (std::string_view derived : {"x0", "xdot0"}) {
    if (const auto it = values.find(derived); it != values.end()) {
      throw InputError(fmt::format(
          "{} = {}: not allowed with excite_mode = {}, which derives it from the mode shape",
          it->second.origin, it->second.text, s.initial.excite_mode));
    }
  }
  const ModalSolution modes = solve_modes(s.parameters);
  const int i = s.initial.excite_mode - 1;
  const std::string& origin = values.at("excite_mode").origin;
  if (modes.shapes(0, i) == 0.0 || !std::isfinite(modes.ratio(i))) {
    throw InputError(fmt::format(
        "{} = {}: mode {} does not move the pendulum (k = {} N/m), so theta0 cannot set it", origin,
        s.initial.excite_mode, s.initial.excite_mode, format_value(s.parameters.k)));
  }
  s.initial.x0 = modes.ratio(i) * s.initial.theta0_deg * std::numbers::pi / 180.0;
  s.initial.xdot0 = modes.ratio(i) * s.initial.thetadot0;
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

// The nonlinear reference's work, which grows with how fast the system can
// move times how long it is followed.
void check_reference_work(const Scenario& s, const Values& values) {
  const double rate = rate_bound(s.parameters, s.initial_state());
  if (const double radians = rate * s.duration; !(radians <= kMaxReferenceRadians)) {
    throw InputError(fmt::format(
        "{} = {}: the nonlinear reference would follow {:.3g} rad of the fastest motion (its "
        "rate bound is {:.4g} rad/s with these parameters and initial state, docs/model.md), "
        "more than the {} it is allowed; use a duration of at most {:.4g} s",
        values.at("duration").origin, values.at("duration").text, radians, rate,
        limit_text(kMaxReferenceRadians), kMaxReferenceRadians / rate));
  }
}

// The name, the file's stem when not given: it names result folders.
void set_name(bool name_given, const std::string& source, std::string_view source_text,
              Scenario& s) {
  if (name_given && s.name.empty()) {
    throw InputError(fmt::format(
        "{}: name = \"\": must not be empty (leave it out to use the file name)", source));
  }
  // A file "...toml" has the stem "..": refused below like a name "..".
  const bool from_file = s.name.empty();
  if (from_file) s.name = std::filesystem::path(std::string(source_text)).stem().string();
  if (!is_name(s.name)) {
    throw InputError(
        fmt::format("{}: {} \"{}\": must be {} (it names result folders){}", source,
                    from_file ? "the file's name gives the name" : "name =", printable(s.name, 80),
                    kNameRule, from_file ? "; give a name = line" : ""));
  }
  if (s.name.size() > kMaxNameLength) {
    throw InputError(fmt::format(
        "{}: name = \"{}\": must be at most {} characters (it names result folders; it is {})",
        source, printable(s.name, 80), kMaxNameLength, s.name.size()));
  }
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
  constexpr double kRadian = std::numbers::pi / 180.0;
  if (parameters.joint == Joint::kBall) {
    return {initial.theta0_deg * kRadian,
            initial.phi0_deg * kRadian,
            initial.x0,
            initial.thetadot0,
            initial.phidot0,
            initial.xdot0};
  }
  return {initial.theta0_deg * kRadian, initial.x0, initial.thetadot0, initial.xdot0};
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
  FileContents file = read_scenario_toml(toml_text, source_text, source);
  read_overrides(overrides, source, file.values);
  const Values& values = file.values;

  Scenario s;
  s.source = std::string(source_text);
  s.name = std::move(file.name);
  s.description = std::move(file.description);
  set_fields(values, source, s);
  check_relations(s, values);
  if (s.initial.excite_mode != 0) derive_mode_state(values, s);
  if (values.find("x0") == values.end() && s.initial.excite_mode == 0) {
    throw InputError(
        fmt::format("{}: missing [initial] x0 (initial cart displacement, m; or "
                    "excite_mode = 1 or 2 to derive it)",
                    source));
  }
  check_reference_work(s, values);
  set_name(file.name_given, source, source_text, s);
  return s;
}

Scenario load_scenario_file(const std::string& path, std::span<const Override> overrides) {
  const std::string text = read_input_file(path, input_kinds::kScenario);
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
