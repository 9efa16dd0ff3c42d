#include "scenarios/scenario.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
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

enum class Rule { kFinite, kPositive, kNonNegative, kMode };

/// One field of a scenario file, where it lives and what it accepts.
struct Field {
  std::string_view section;
  std::string_view key;
  Rule rule;
  bool required;
  std::string_view meaning;
  double& (*ref)(Scenario&, double& scratch);
};

#define MODALBENCH_FIELD(expr) [](Scenario& s, double&) -> double& { return s.expr; }

const std::array<Field, 14> kFields = {{
    {"parameters", "m1", Rule::kPositive, true, "bob mass, kg", MODALBENCH_FIELD(parameters.m1)},
    {"parameters", "m2", Rule::kPositive, true, "cart mass, kg", MODALBENCH_FIELD(parameters.m2)},
    {"parameters", "k", Rule::kNonNegative, true, "spring stiffness, N/m",
     MODALBENCH_FIELD(parameters.k)},
    {"parameters", "L", Rule::kPositive, true, "pendulum length, m",
     MODALBENCH_FIELD(parameters.L)},
    {"parameters", "a", Rule::kPositive, true, "pivot to spring attachment, m, at most L",
     MODALBENCH_FIELD(parameters.a)},
    {"parameters", "g", Rule::kNonNegative, true, "gravity, m/s^2", MODALBENCH_FIELD(parameters.g)},
    {"parameters", "bob_radius", Rule::kNonNegative, true, "bob sphere radius, m",
     MODALBENCH_FIELD(parameters.bob_radius)},
    {"initial", "theta0_deg", Rule::kFinite, true, "initial angle, degrees",
     MODALBENCH_FIELD(initial.theta0_deg)},
    {"initial", "x0", Rule::kFinite, false, "initial cart displacement, m",
     MODALBENCH_FIELD(initial.x0)},
    {"initial", "thetadot0", Rule::kFinite, false, "initial angular velocity, rad/s",
     MODALBENCH_FIELD(initial.thetadot0)},
    {"initial", "xdot0", Rule::kFinite, false, "initial cart velocity, m/s",
     MODALBENCH_FIELD(initial.xdot0)},
    // excite_mode is an int in the scenario: it goes through a scratch double.
    {"initial", "excite_mode", Rule::kMode, false, "mode to excite alone: 0 (none), 1 or 2",
     [](Scenario&, double& scratch) -> double& { return scratch; }},
    {"simulation", "duration", Rule::kPositive, true, "simulated time, s",
     MODALBENCH_FIELD(duration)},
    {"simulation", "dt", Rule::kPositive, true, "time step, s, at most the duration",
     MODALBENCH_FIELD(dt)},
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

/// A field's value and where it came from ("file.toml: [parameters] k").
struct Value {
  double number;
  std::string origin;
};

void check_rule(const Field& f, const Value& v) {
  const double x = v.number;
  const char* problem = nullptr;
  if (!std::isfinite(x)) {
    problem = "must be a finite number";
  } else if (f.rule == Rule::kPositive && !(x > 0.0)) {
    problem = "must be > 0";
  } else if (f.rule == Rule::kNonNegative && !(x >= 0.0)) {
    problem = "must be >= 0";
  } else if (f.rule == Rule::kMode && !(x == 0.0 || x == 1.0 || x == 2.0)) {
    problem = "must be 0, 1 or 2";
  }
  if (problem != nullptr) {
    throw InputError(
        fmt::format("{} = {}: {} ({})", v.origin, format_value(x), problem, f.meaning));
  }
}

bool valid_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

std::string node_text(const toml::node& node) {
  std::ostringstream out;
  node.visit([&out](const auto& n) { out << n; });
  return out.str();
}

std::string join(std::span<const std::string> items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

State Scenario::initial_state() const {
  return {initial.theta0_deg * std::numbers::pi / 180.0, initial.x0, initial.thetadot0,
          initial.xdot0};
}

std::int64_t Scenario::steps(double step) const {
  const double ratio = duration / step;
  const double nearest = std::round(ratio);
  const double whole =
      std::abs(ratio - nearest) <= 1e-9 * std::max(1.0, ratio) ? nearest : std::floor(ratio);
  return static_cast<std::int64_t>(whole);
}

Override parse_override(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == text.size()) {
    throw InputError(fmt::format("--set {}: expected name=value, e.g. --set k=200", text));
  }
  return {std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

Scenario parse_scenario(std::string_view toml_text, std::string_view source,
                        std::span<const Override> overrides) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, where.line, where.column,
                                 e.description()));
  }

  Scenario s;
  s.source = std::string(source);
  std::map<std::string_view, Value> values;  // keyed by field key

  std::vector<std::string> top_level(kTopLevelStrings.begin(), kTopLevelStrings.end());
  for (std::string_view section : {"parameters", "initial", "simulation"}) {
    top_level.emplace_back(section);
  }

  for (const auto& [key_node, node] : table) {
    const std::string_view key = key_node.str();
    if (key == "name" || key == "description") {
      const auto* str = node.as_string();
      if (str == nullptr) {
        throw InputError(
            fmt::format("{}: {} = {}: must be a string", source, key, node_text(node)));
      }
      (key == "name" ? s.name : s.description) = str->get();
      continue;
    }
    if (key == "parameters" || key == "initial" || key == "simulation") {
      const auto* section = node.as_table();
      if (section == nullptr) {
        throw InputError(fmt::format("{}: '{}' must be a table ([{}])", source, key, key));
      }
      for (const auto& [field_key, value_node] : *section) {
        const Field* f = find_field(key, field_key.str());
        if (f == nullptr) {
          const auto allowed = keys_of(key);
          throw InputError(fmt::format("{}: unknown key '{}' in [{}]{} (allowed: {})", source,
                                       field_key.str(), key, suggestion(field_key.str(), allowed),
                                       join(allowed)));
        }
        std::string origin = fmt::format("{}: [{}] {}", source, key, f->key);
        std::optional<double> number;
        if (value_node.is_floating_point() || value_node.is_integer()) {
          number = value_node.value<double>();
        }
        if (!number) {
          throw InputError(fmt::format("{} = {}: must be a number ({})", origin,
                                       node_text(value_node), f->meaning));
        }
        values[f->key] = {*number, std::move(origin)};
      }
      continue;
    }
    if (const Field* f = find_field("", key)) {
      throw InputError(fmt::format("{}: '{}' belongs in the [{}] table", source, key, f->section));
    }
    throw InputError(fmt::format("{}: unknown key '{}'{} (allowed: {})", source, key,
                                 suggestion(key, top_level), join(top_level)));
  }

  for (const Override& o : overrides) {
    std::string_view name = o.name;
    std::string_view section;
    if (const auto dot = name.find('.'); dot != std::string_view::npos) {
      section = name.substr(0, dot);
      name = name.substr(dot + 1);
    }
    const Field* f = find_field(section, name);
    if (f == nullptr) {
      std::vector<std::string> bare;
      for (const Field& field : kFields) bare.emplace_back(field.key);
      throw InputError(fmt::format("--set {}={}: unknown field '{}'{} (allowed: {})", o.name,
                                   o.value, o.name, suggestion(o.name, bare), join(bare)));
    }
    const std::string given = o.option == "--set" ? fmt::format("--set {}", f->key) : o.option;
    const std::string text = o.value;
    const std::optional<double> number = parse_number(text);
    if (!number) {
      throw InputError(
          fmt::format("{} with {} = {}: not a number ({})", source, given, text, f->meaning));
    }
    values[f->key] = {*number, fmt::format("{} with {}", source, given)};
  }

  // Every field: present if required, and within its range.
  double mode = 0.0;
  for (const Field& f : kFields) {
    const auto it = values.find(f.key);
    if (it == values.end()) {
      if (f.required) {
        throw InputError(
            fmt::format("{}: missing [{}] {} ({})", source, f.section, f.key, f.meaning));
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
    throw InputError(fmt::format("{} = {}: must satisfy 0 < a <= L (L = {} m)",
                                 values.at("a").origin, format_value(p.a), format_value(p.L)));
  }
  if (s.dt > s.duration) {
    throw InputError(fmt::format("{} = {}: must satisfy 0 < dt <= duration (duration = {} s)",
                                 values.at("dt").origin, format_value(s.dt),
                                 format_value(s.duration)));
  }
  if (s.initial.excite_mode != 0) {
    for (std::string_view derived : {"x0", "xdot0"}) {
      if (const auto it = values.find(derived); it != values.end()) {
        throw InputError(fmt::format(
            "{} = {}: not allowed with excite_mode = {}, which derives it from the mode shape",
            it->second.origin, format_value(it->second.number), s.initial.excite_mode));
      }
    }
    const ModalSolution modes = solve_modes(p);
    const int i = s.initial.excite_mode - 1;
    if (modes.shapes(0, i) == 0.0) {
      throw InputError(fmt::format(
          "{} = {}: mode {} does not move the pendulum (k = 0), so theta0 cannot set it",
          values.at("excite_mode").origin, s.initial.excite_mode, s.initial.excite_mode));
    }
    s.initial.x0 = modes.ratio(i) * s.initial.theta0_deg * std::numbers::pi / 180.0;
    s.initial.xdot0 = modes.ratio(i) * s.initial.thetadot0;
  }
  if (values.find("x0") == values.end() && s.initial.excite_mode == 0) {
    throw InputError(
        fmt::format("{}: missing [initial] x0 (initial cart displacement, m; or "
                    "excite_mode = 1 or 2 to derive it)",
                    source));
  }

  if (s.name.empty()) {
    s.name = std::filesystem::path(std::string(source)).stem().string();
  }
  if (!valid_name(s.name)) {
    throw InputError(fmt::format(
        "{}: name = \"{}\": must be letters, digits, '.', '_' or '-' (it names result folders)",
        source, s.name));
  }
  return s;
}

Scenario load_scenario_file(const std::string& path, std::span<const Override> overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot read scenario file ({})", path, std::strerror(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), path, overrides);
}

Scenario find_scenario(const std::string& name_or_path, std::span<const Override> overrides) {
  std::vector<std::string> names;
  for (const BuiltinScenario& b : builtin_scenarios()) {
    if (b.name == name_or_path) {
      Scenario s = parse_scenario(b.toml, fmt::format("built-in scenario '{}'", b.name), overrides);
      s.source = "built-in";
      return s;
    }
    names.emplace_back(b.name);
  }
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               name_or_path.ends_with(".toml") ||
                               std::filesystem::exists(name_or_path);
  if (looks_like_path) return load_scenario_file(name_or_path, overrides);
  throw InputError(
      fmt::format("--scenario {}: unknown scenario{} (built-in: {}; or a path to a "
                  ".toml file)",
                  name_or_path, suggestion(name_or_path, names), join(names)));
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
