// Helpers the test suites share.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "core/model.h"
#include "engines/engine.h"
#include "scenarios/scenario.h"

namespace modalbench::testing {

inline constexpr double kDeg = std::numbers::pi / 180.0;

/// The paper's parameters with the `paper` scenario's 1 cm bob.
inline Parameters paper_with_bob() {
  Parameters p;
  p.bob_radius = 0.01;
  return p;
}

/// Steps `sim` and `step(parameters, state, dt)` side by side through the
/// scenario from its initial state; returns the largest |theta| difference.
template <typename Step>
double max_theta_difference(Simulation& sim, const Scenario& s, Step step) {
  State q = s.initial_state();
  double worst = 0.0;
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    sim.step();
    q = step(s.parameters, q, s.dt);
    worst = std::max(worst, std::abs(sim.state().theta - q.theta));
  }
  return worst;
}

/// The whole text of a file ("" if it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace modalbench::testing
