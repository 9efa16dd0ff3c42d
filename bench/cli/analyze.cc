// modalbench analyze: the eigen-solution of a scenario, laid out like the
// paper's section 4, with the paper's printed values and errata beside it
// when the scenario is the paper's configuration.
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include "bench/cli/commands.h"
#include "bench/common/json.h"
#include "core/modal.h"
#include "core/paper.h"

namespace modalbench::cli {

namespace {

constexpr const char* kUnits[4] = {"rad", "m", "rad/s", "m/s"};

Json matrix_json(const Eigen::Matrix2d& m) {
  return Json::array({Json::array({m(0, 0), m(0, 1)}), Json::array({m(1, 0), m(1, 1)})});
}

Json analysis_json(const Scenario& s, const ModalResponse& r) {
  const ModalSolution& m = r.modes;
  Json shapes = Json::array();
  for (int i = 0; i < 2; ++i) shapes.push_back(Json::array({m.shapes(0, i), m.shapes(1, i)}));
  const ModalResponse::Terms terms = r.terms();
  Json response = Json::object();
  for (int row = 0; row < 4; ++row) {
    response[kCoordinateNames[static_cast<std::size_t>(row)]] = {
        {"cos", Json::array({terms.cos(row, 0), terms.cos(row, 1)})},
        {"sin", Json::array({terms.sin(row, 0), terms.sin(row, 1)})}};
  }
  Json out = {
      {"scenario", s.name},
      {"description", s.description},
      {"source", s.source},
      {"parameters", parameters_json(s)},
      {"excite_mode", s.initial.excite_mode},
      {"duration", s.duration},
      {"dt", s.dt},
      {"pivot_inertia", pivot_inertia(s.parameters)},
      {"bob_inertia_cm", bob_inertia_cm(s.parameters)},
      {"mass_matrix", matrix_json(m.mass)},
      {"stiffness_matrix", matrix_json(m.stiffness)},
      {"characteristic_polynomial", m.characteristic_polynomial},
      {"eigenvalues", pair_json(m.eigenvalues)},
      {"omega_rad_s", pair_json(m.omega)},
      {"frequency_hz", pair_json(m.frequency_hz)},
      {"mode_shapes", shapes},
      {"modal_amplitudes", pair_json(r.amplitude)},  // NaN (a drifting mode) -> null
      {"modal_phases", pair_json(r.phase)},
      {"modal_coefficients",
       {{"cos", pair_json(r.cos_coefficient)}, {"sin", pair_json(r.sin_coefficient)}}},
      {"response", response},
  };
  if (is_paper_configuration(s.parameters, s.initial_state())) {
    Json rows = Json::array();
    for (const PrintedValue& v : compare_with_paper(r)) {
      rows.push_back({{"quantity", v.quantity},
                      {"where", v.where},
                      {"unit", v.unit},
                      {"printed", v.printed},
                      {"computed", v.computed},
                      {"agrees", v.agrees()},
                      {"erratum", v.erratum == 0 ? Json(nullptr) : Json(v.erratum)},
                      {"note", v.note}});
    }
    out["paper_comparison"] = rows;
    Json errata = Json::array();
    for (const Erratum& e : paper_errata()) {
      errata.push_back({{"number", e.number}, {"text", e.text}});
    }
    out["errata"] = errata;
  }
  return out;
}

// "+ 0.044012 cos(3.363638 t)" with the sign folded in; "" for a zero term.
std::string term(double coefficient, const char* function, double omega, bool first) {
  if (coefficient == 0.0) return "";
  const char* sign = coefficient < 0 ? (first ? "-" : " - ") : (first ? "" : " + ");
  if (omega == 0.0) {  // a drifting mode: cos -> 1, sin -> t
    return fmt::format("{}{:.6g}{}", sign, std::abs(coefficient), function[0] == 's' ? " t" : "");
  }
  return fmt::format("{}{:.6g} {}({:.6g} t)", sign, std::abs(coefficient), function, omega);
}

void print_text(const Scenario& s, const ModalResponse& r) {
  const Parameters& p = s.parameters;
  const ModalSolution& m = r.modes;
  const State s0 = s.initial_state();
  fmt::print("Scenario '{}' ({}): {}\n\n", s.name, s.source, s.description);

  fmt::print("Parameters\n");
  fmt::print(
      "  m1 = {} kg, m2 = {} kg, k = {} N/m, L = {} m, a = {} m, g = {} m/s^2, "
      "bob_radius = {} m\n",
      p.m1, p.m2, p.k, p.L, p.a, p.g, p.bob_radius);
  fmt::print("  I = m1 L^2 + 2/5 m1 r^2 = {:.8g} kg m^2 (Icm = {:.6g} kg m^2)\n", pivot_inertia(p),
             bob_inertia_cm(p));
  fmt::print("Initial conditions\n");
  fmt::print(
      "  theta0 = {} deg ({:.8g} rad), x0 = {:.8g} m, thetadot0 = {} rad/s, xdot0 = {:.8g} "
      "m/s{}\n\n",
      s.initial.theta0_deg, s0.theta, s0.x, s0.thetadot, s0.xdot,
      s.initial.excite_mode != 0 ? fmt::format(" (on mode {}'s shape)", s.initial.excite_mode)
                                 : "");

  fmt::print("Linearised equations (paper eq. 7): M q'' + K q = 0, q = (theta, x)\n");
  fmt::print("  M = [ {:>10.6g} {:>10.6g} ]    K = [ {:>10.6g} {:>10.6g} ]\n", m.mass(0, 0),
             m.mass(0, 1), m.stiffness(0, 0), m.stiffness(0, 1));
  fmt::print("      [ {:>10.6g} {:>10.6g} ]        [ {:>10.6g} {:>10.6g} ]\n\n", m.mass(1, 0),
             m.mass(1, 1), m.stiffness(1, 0), m.stiffness(1, 1));

  const auto& c = m.characteristic_polynomial;
  fmt::print("Characteristic equation (eq. 11): det(K - lambda M) = 0\n");
  fmt::print("  {:.8g} lambda^2 {} {:.8g} lambda {} {:.8g} = 0\n\n", c[0], c[1] < 0 ? '-' : '+',
             std::abs(c[1]), c[2] < 0 ? '-' : '+', std::abs(c[2]));

  fmt::print("Natural frequencies (section 4.1)\n");
  fmt::print("  mode  lambda (rad^2/s^2)  omega (rad/s)  f (Hz)\n");
  for (int i = 0; i < 2; ++i) {
    fmt::print("  {:<4}  {:<18.8g}  {:<13.8g}  {:.8g}\n", i + 1, m.eigenvalues(i), m.omega(i),
               m.frequency_hz(i));
  }
  fmt::print("\nMode shapes (section 4.2): phi_i = (1, x/theta)\n");
  for (int i = 0; i < 2; ++i) {
    if (m.shapes(0, i) == 0.0) {
      fmt::print("  mode {}: the cart alone, theta = 0\n", i + 1);
    } else {
      fmt::print("  mode {}: x = {:.8g} theta (m/rad)\n", i + 1, m.ratio(i));
    }
  }
  fmt::print(
      "\nModal amplitudes and phases (section 4.3): q(t) = sum_i phi_i R_i cos(omega_i t "
      "+ psi_i)\n");
  for (int i = 0; i < 2; ++i) {
    if (std::isnan(r.amplitude(i))) {
      fmt::print("  mode {}: omega = 0, eta = {:.8g} + {:.8g} t (drifts)\n", i + 1,
                 r.cos_coefficient(i), r.sin_coefficient(i));
    } else {
      fmt::print("  mode {}: R = {:.8g} rad, psi = {:.8g} rad\n", i + 1, r.amplitude(i),
                 r.phase(i));
    }
  }

  fmt::print("\nResponse (eq. 16, with correct coefficients)\n");
  const ModalResponse::Terms terms = r.terms();
  for (int row = 0; row < 4; ++row) {
    std::string line;
    for (int i = 0; i < 2; ++i) {
      line += term(terms.cos(row, i), "cos", m.omega(i), line.empty());
      line += term(terms.sin(row, i), "sin", m.omega(i), line.empty());
    }
    fmt::print("  {:<11} = {} {}\n",
               fmt::format("{}(t)", kCoordinateNames[static_cast<std::size_t>(row)]),
               line.empty() ? "0" : line, kUnits[row]);
  }

  if (!is_paper_configuration(p, s0)) return;
  fmt::print("\nAgainst the paper's printed values{}\n",
             p.bob_radius == 0.0
                 ? " (same configuration: a point-mass bob)"
                 : fmt::format(" (the paper's bob is a point mass; here bob_radius = {} m)",
                               p.bob_radius));
  fmt::print("  {:<26} {:<28} {:>10} {:>12}  {}\n", "quantity", "where", "printed", "computed", "");
  // With a finite bob, also compare the point mass, to tell a difference the
  // bob's inertia makes from one in the paper.
  Parameters point_mass = p;
  point_mass.bob_radius = 0.0;
  const std::vector<PrintedValue> values = compare_with_paper(r);
  const std::vector<PrintedValue> point_values =
      compare_with_paper(linear_response(point_mass, s0));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const PrintedValue& v = values[i];
    std::string verdict;
    if (v.agrees()) {
      verdict =
          v.erratum == 0 ? "ok" : fmt::format("ok (erratum {} expected a mismatch)", v.erratum);
    } else if (v.erratum != 0) {
      verdict = fmt::format("ERRATUM {}: {}", v.erratum, v.note);
    } else if (point_values[i].agrees()) {
      verdict = "differs by the bob's inertia (the point mass agrees)";
    } else {
      verdict = "DIFFERS (at the printed precision)";
    }
    fmt::print("  {:<26} {:<28} {:>10.{}f} {:>12.{}f}  {} {}\n", v.quantity, v.where, v.printed,
               v.decimals, v.computed, v.decimals + 2, v.unit, verdict);
  }
  fmt::print("\nErrata in the paper (docs/model.md)\n");
  for (const Erratum& e : paper_errata()) fmt::print("  {}. {}\n", e.number, e.text);
}

}  // namespace

int run_analyze(const AnalyzeOptions& options) {
  const Scenario s = options.scenario.resolve();
  const ModalResponse r = linear_response(s.parameters, s.initial_state());
  if (options.json) {
    fmt::print("{}\n", analysis_json(s, r).dump(2));
  } else {
    print_text(s, r);
  }
  return 0;
}

}  // namespace modalbench::cli
