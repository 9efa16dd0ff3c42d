#include "core/paper.h"

#include <array>
#include <cmath>
#include <numbers>

namespace modalbench {

namespace {

constexpr std::array<Erratum, 5> kErrata = {{
    {1,
     "section 4.1 gives the natural frequencies 3.364 and 6.011 in Hz: they are rad/s "
     "(0.535 Hz and 0.957 Hz)"},
    {2, "section 4.3 gives both modal amplitudes as 0.440: they are 0.0440 and 0.0433 rad"},
    {3, "lambda_1 is printed as 11.316; the root of the printed polynomial is 11.314"},
    {4, "eq. 15 writes phi_2 in the first term, where phi_1 belongs"},
    {5,
     "eq. 16's velocity coefficients use the rounded amplitude 0.044 for both modes: the "
     "thetadot mode-2 coefficient is 0.2600, not 0.2645, and the xdot mode-1 coefficient is "
     "0.0922, not 0.091"},
}};

}  // namespace

std::span<const Erratum> paper_errata() { return kErrata; }

bool PrintedValue::agrees() const {
  // Half a unit in the last printed place, plus a hair for the binary value.
  const double half_ulp = 0.5 * std::pow(10.0, -decimals);
  return std::abs(computed - printed) <= half_ulp * (1.0 + 1e-9);
}

bool is_paper_configuration(const Parameters& p, const State& state) {
  const Parameters paper{};  // the defaults are the paper's values
  if (p.joint != Joint::kHinge || state.dof() != 2) return false;
  const PlanarState s0 = state;
  return p.m1 == paper.m1 && p.m2 == paper.m2 && p.k == paper.k && p.L == paper.L &&
         p.a == paper.a && p.g == paper.g &&
         std::abs(s0.theta - 5.0 * std::numbers::pi / 180.0) < 1e-15 && s0.x == 0.02 &&
         s0.thetadot == 0.0 && s0.xdot == 0.0;
}

std::vector<PrintedValue> compare_with_paper(const ModalResponse& r) {
  const ModalSolution& m = r.modes;
  const auto& c = m.characteristic_polynomial;
  // Eq. 16: the paper starts at rest, so positions have cosine terms only
  // and velocities sine terms only.
  const ModalResponse::Terms terms = r.terms();
  auto pos = [&](int row, int i) { return terms.cos(row, i); };
  auto vel = [&](int row, int i) { return terms.sin(row + 2, i); };
  return {
      {"c2", "eq. 11", "kg^2 m^2", 3.84, 2, c[0], 0, ""},
      {"c1", "eq. 11", "kg^2 m^2/s^2", -182.18, 2, c[1], 0, ""},
      {"c0", "eq. 11", "kg^2 m^2/s^4", 1569.60, 2, c[2], 0, ""},
      {"lambda_1", "section 4.1", "rad^2/s^2", 11.316, 3, m.eigenvalues(0), 3,
       "not a root of the printed polynomial"},
      {"lambda_2", "section 4.1", "rad^2/s^2", 36.128, 3, m.eigenvalues(1), 0, ""},
      {"f_1", "section 4.1", "Hz", 3.364, 3, m.frequency_hz(0), 1, "3.364 is omega_1 in rad/s"},
      {"f_2", "section 4.1", "Hz", 6.011, 3, m.frequency_hz(1), 1, "6.011 is omega_2 in rad/s"},
      {"omega_1", "section 4.1 (read as rad/s)", "rad/s", 3.364, 3, m.omega(0), 0, ""},
      {"omega_2", "section 4.1 (read as rad/s)", "rad/s", 6.011, 3, m.omega(1), 0, ""},
      {"x/theta mode 1", "eq. 13", "m/rad", 0.623, 3, m.ratio(0), 0, ""},
      {"x/theta mode 2", "eq. 14", "m/rad", -0.171, 3, m.ratio(1), 0, ""},
      {"A(1)", "section 4.3", "rad", 0.440, 3, r.cos_coefficient(0), 2, "ten times too large"},
      {"A(2)", "section 4.3", "rad", 0.440, 3, r.cos_coefficient(1), 2, "ten times too large"},
      {"theta: cos(omega_1 t)", "eq. 16", "rad", 0.440, 3, pos(0, 0), 2, "ten times too large"},
      {"theta: cos(omega_2 t)", "eq. 16", "rad", 0.440, 3, pos(0, 1), 2, "ten times too large"},
      {"x: cos(omega_1 t)", "eq. 16", "m", 0.027, 3, pos(1, 0), 0, ""},
      {"x: cos(omega_2 t)", "eq. 16", "m", -0.0074, 4, pos(1, 1), 0, ""},
      {"thetadot: sin(omega_1 t)", "eq. 16", "rad/s", -0.1480, 4, vel(0, 0), 0, ""},
      {"thetadot: sin(omega_2 t)", "eq. 16", "rad/s", -0.2645, 4, vel(0, 1), 5,
       "uses the rounded amplitude 0.044 for mode 2"},
      {"xdot: sin(omega_1 t)", "eq. 16", "m/s", -0.091, 3, vel(1, 0), 5,
       "does not follow from the amplitudes"},
      {"xdot: sin(omega_2 t)", "eq. 16", "m/s", 0.045, 3, vel(1, 1), 0, ""},
  };
}

}  // namespace modalbench
