// Reading a scenario file's TOML and the --set overrides into values of the
// right type, each with the text and origin a message quotes.
#include <algorithm>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/parse.h"
#include "scenarios/fields.h"

namespace modalbench::scenario_fields {

using namespace limits;

#define MODALBENCH_FIELD(expr) [](Scenario& s, double&) -> double& { return s.expr; }

const std::array<Field, 22> kFields = {{
    // The joint goes through a scratch double, as excite_mode does.
    {"parameters", "joint", Kind::kJoint, 0.0, 1.0, false, false,
     "the pivot's joint: a hinge about y (the planar system) or a ball joint (the spherical one)",
     "", [](Scenario&, double& scratch) -> double& { return scratch; }},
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
    {"initial", "phi0_deg", Kind::kNumber, -kMaxSwingOutDeg, kMaxSwingOutDeg, false, false,
     "initial swing out of the x-z plane, with joint = \"ball\"", "degrees",
     MODALBENCH_FIELD(initial.phi0_deg)},
    {"initial", "phidot0", Kind::kNumber, -kMaxAngularVelocity, kMaxAngularVelocity, false, false,
     "initial rate of that swing, with joint = \"ball\"", "rad/s",
     MODALBENCH_FIELD(initial.phidot0)},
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

namespace {

std::vector<std::string> keys_of(std::string_view section) {
  std::vector<std::string> keys;
  for (const Field& f : kFields) {
    if (f.section == section) keys.emplace_back(f.key);
  }
  return keys;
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

/// The number a TOML value holds, or nullopt if it holds none: integers are
/// converted as they are (value<double>() refuses one a double does not hold
/// exactly, which would read as "not a number").
std::optional<double> number_of(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

/// 0 for "hinge", 1 for "ball", nullopt for anything else.
std::optional<double> joint_number(std::string_view name) {
  for (std::size_t i = 0; i < kJointNames.size(); ++i) {
    if (name == kJointNames[i]) return static_cast<double>(i);
  }
  return std::nullopt;
}

// A top-level name or description: a string, and a description one line.
std::string read_string(std::string_view toml_text, const std::string& source, std::string_view key,
                        const toml::node& node) {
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
  return text;
}

// One of the [parameters], [initial] and [simulation] tables: every key a
// field of that table, every value a number (an integer for excite_mode).
void read_section(std::string_view toml_text, const std::string& source, std::string_view key,
                  const toml::node& node, Values& values) {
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
    if (f->kind == Kind::kJoint) {
      const auto* name = value_node.as_string();
      const std::optional<double> joint = name ? joint_number(name->get()) : std::nullopt;
      if (!joint) {
        throw InputError(fmt::format("{} = {}: must be {} ({})", origin,
                                     given_text(toml_text, value_node), range_text(*f),
                                     f->meaning));
      }
      values[f->key] = {*joint, given_text(toml_text, value_node), std::move(origin)};
      continue;
    }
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
}

}  // namespace

const Field* find_field(std::string_view section, std::string_view key) {
  for (const Field& f : kFields) {
    if (f.key == key && (section.empty() || f.section == section)) return &f;
  }
  return nullptr;
}

std::string suggestion(std::string_view word, std::span<const std::string> candidates) {
  const std::string best = closest_match(word, candidates);
  return best.empty() ? std::string() : fmt::format("; did you mean '{}'?", best);
}

std::string format_value(double v) { return fmt::format("{}", v); }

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

std::string range_text(const Field& f) {
  if (f.kind == Kind::kMode) return "0, 1 or 2";
  if (f.kind == Kind::kJoint) return "\"hinge\" or \"ball\"";
  const std::string unit = f.unit.empty() ? "" : fmt::format(" {}", f.unit);
  return fmt::format("{}from {} to {}{}", f.zero_too ? "0 or " : "", limit_text(f.min),
                     limit_text(f.max), unit);
}

std::string join(std::span<const std::string> items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

FileContents read_scenario_toml(std::string_view toml_text, std::string_view source_text,
                                const std::string& source) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source_text);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, where.line, where.column,
                                 printable(e.description())));
  }
  FileContents file;
  std::vector<std::string> top_level(kTopLevelStrings.begin(), kTopLevelStrings.end());
  for (std::string_view section : {"parameters", "initial", "simulation"}) {
    top_level.emplace_back(section);
  }
  for (const auto& [key_node, node] : table) {
    const std::string_view key = key_node.str();
    if (key == "name" || key == "description") {
      (key == "name" ? file.name : file.description) = read_string(toml_text, source, key, node);
      file.name_given = file.name_given || key == "name";
      continue;
    }
    if (key == "parameters" || key == "initial" || key == "simulation") {
      read_section(toml_text, source, key, node, file.values);
      continue;
    }
    if (const Field* f = find_field("", key)) {
      throw InputError(fmt::format("{}: '{}' belongs in the [{}] table", source, key, f->section));
    }
    throw InputError(fmt::format("{}: unknown key '{}'{} (allowed: {})", source, printable(key, 80),
                                 suggestion(key, top_level), join(top_level)));
  }
  return file;
}

void read_overrides(std::span<const Override> overrides, const std::string& source,
                    Values& values) {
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
    const std::optional<double> number =
        f->kind == Kind::kJoint ? joint_number(o.value) : parse_number(o.value);
    if (!number && f->kind == Kind::kJoint) {
      throw InputError(fmt::format("{} with {} = {}: must be {} ({})", source, given,
                                   printable(o.value, 80), range_text(*f), f->meaning));
    }
    if (!number) {
      throw InputError(fmt::format("{} with {} = {}: not a number within a double's range ({}: {})",
                                   source, given, printable(o.value, 80), f->meaning,
                                   range_text(*f)));
    }
    values[f->key] = {*number, printable(o.value, 80), fmt::format("{} with {}", source, given)};
  }
}

}  // namespace modalbench::scenario_fields
