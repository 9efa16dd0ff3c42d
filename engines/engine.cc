#include "engines/engine.h"

#include "engines/geometry_check.h"

#include <cmath>
#include <cstdlib>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.h"
#include "core/parse.h"

namespace modalbench {

std::string EngineVariant::full_name() const {
  return fmt::format("{}:{}", engine->name, variant->name);
}

EngineOptions parse_engine_options(std::span<const std::string> items) {
  EngineOptions options;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw InputError(
          fmt::format("--engine-opt {}: expected name=value, e.g. --engine-opt erp=0.2", item));
    }
    options[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return options;
}

std::string engine_option_problem(std::string_view engine, const std::string& name,
                                  const std::string& value, std::span<const OptionSpec> known) {
  const OptionSpec* spec = nullptr;
  for (const OptionSpec& k : known) {
    if (k.name == name) spec = &k;
  }
  if (spec == nullptr) {
    std::vector<std::string_view> names;
    for (const OptionSpec& k : known) names.push_back(k.name);
    return fmt::format("{} has no option '{}' ({})", engine, name,
                       names.empty() ? std::string("it takes none")
                                     : fmt::format("options: {}", fmt::join(names, ", ")));
  }
  const double v = parse_number(value).value_or(std::nan(""));
  if (!std::isfinite(v) || v < spec->min || v > spec->max || (spec->whole && v != std::floor(v))) {
    return fmt::format("{} takes a {} in [{}, {}] for {}", engine,
                       spec->whole ? "whole number" : "number", spec->min, spec->max, name);
  }
  return "";
}

void check_engine_options(std::string_view engine, const EngineOptions& options,
                          std::span<const OptionSpec> known) {
  for (const auto& [name, value] : options) {
    if (const std::string problem = engine_option_problem(engine, name, value, known);
        !problem.empty()) {
      throw InputError(fmt::format("--engine-opt {}={}: {}", name, value, problem));
    }
  }
}

std::runtime_error sign_convention_error(std::string_view adapter, double theta, double x,
                                         std::string_view found) {
  return std::runtime_error(fmt::format(
      "{}: at theta = {}, x = {} {}: the model's sign convention is not docs/model.md's", adapter,
      theta, x, found));
}

std::string zero_inertia_refusal(const Scenario& s, std::string_view why) {
  if (bob_inertia_cm(s.parameters) > 0.0) return "";
  return fmt::format(
      "bob_radius = {} m gives the bob no rotational inertia, and {} (use bob_radius > 0, e.g. "
      "the 'paper' scenario)",
      s.parameters.bob_radius, why);
}

std::string ball_torque_refusal(const Scenario& s, std::string_view joint) {
  if (s.parameters.joint != Joint::kBall || s.parameters.T0 == 0.0) return "";
  return fmt::format(
      "{} takes no torque T0: a torque about a fixed axis would drive the spin about the rod, "
      "which the spherical system holds at 0 (docs/model.md, section 10)",
      joint);
}

double number_option(std::string_view engine, const EngineOptions& options, std::string_view name,
                     double fallback, double min, double max) {
  const auto it = options.find(std::string(name));
  if (it == options.end()) return fallback;
  const std::string& text = it->second;
  const std::optional<double> number = parse_number(text);
  const double value = number.value_or(std::nan(""));
  if (!std::isfinite(value) || value < min || value > max) {
    throw InputError(fmt::format("--engine-opt {}={}: {} takes a number in [{}, {}] for {}", name,
                                 text, engine, min, max, name));
  }
  return value;
}

long long integer_option(std::string_view engine, const EngineOptions& options,
                         std::string_view name, long long fallback, long long min, long long max) {
  const double value = number_option(engine, options, name, static_cast<double>(fallback),
                                     static_cast<double>(min), static_cast<double>(max));
  if (value != std::floor(value)) {
    throw InputError(fmt::format("--engine-opt {}={}: {} takes a whole number in [{}, {}] for {}",
                                 name, options.at(std::string(name)), engine, min, max, name));
  }
  return static_cast<long long>(value);
}

}  // namespace modalbench
