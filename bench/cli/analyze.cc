// modalbench analyze: the eigen-solution of a scenario, laid out like the
// paper's section 4, with the paper's printed values and errata beside it
// when the scenario is the paper's configuration; for a damped or forced
// scenario also the state-space solution of docs/model.md's section 8. Any
// system: the planar one's two modes, the spherical one's three.
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <fmt/format.h>
#include "bench/cli/commands.h"
#include "bench/records/json.h"
#include "core/metrics.h"
#include "core/modal.h"
#include "core/paper.h"
#include "core/spherical.h"

namespace modalbench::cli {

namespace {

bool is_ball(const Parameters& p) { return p.joint == Joint::kBall; }

// The unit of value `row` of a State (positions, then rates): x is the last
// coordinate, in m; the angles in rad.
const char* unit(const Parameters& p, int row) {
  const int n = static_cast<int>(coordinate_count(p));
  const bool rate = row >= n;
  const bool cart = row % n == n - 1;
  if (cart) return rate ? "m/s" : "m";
  return rate ? "rad/s" : "rad";
}

Json matrix_json(const Eigen::MatrixXd& m) {
  Json out = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

// [v(0), v(1), ...]; NaN becomes null.
Json list_json(const Eigen::VectorXd& v) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

// "(theta, x)" or "(theta, phi, x)".
std::string coordinate_list(const Parameters& p) {
  std::string out;
  for (std::string_view c : coordinate_names(p)) out += (out.empty() ? "" : ", ") + std::string(c);
  return "(" + out + ")";
}

// Prints "  M = [ a b ]    K = [ c d ]" and the further rows.
void print_matrices(const char* left, const Eigen::MatrixXd& a, const char* right,
                    const Eigen::MatrixXd& b) {
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    std::string line = r == 0 ? fmt::format("  {} = [", left) : std::string("      [");
    for (Eigen::Index c = 0; c < a.cols(); ++c) line += fmt::format(" {:>10.6g}", a(r, c));
    line += r == 0 ? fmt::format(" ]    {} = [", right) : std::string(" ]        [");
    for (Eigen::Index c = 0; c < b.cols(); ++c) line += fmt::format(" {:>10.6g}", b(r, c));
    fmt::print("{} ]\n", line);
  }
}

// The state-space modes: of the damped, forced response when there is one,
// else of the undamped system (zeta 0, omega_d = omega).
DampedModes state_space_modes(const Scenario& s, const ModalResponse& r) {
  return r.damped ? r.damped->modes : solve_damped_modes(s.parameters);
}

Json analysis_json(const Scenario& s, const ModalResponse& r) {
  const ModalSolution& m = r.modes;
  const int n = m.count();
  const DampedModes d = state_space_modes(s, r);
  Json shapes = Json::array();
  for (int i = 0; i < n; ++i) shapes.push_back(list_json(m.shapes.col(i)));
  const ModalResponse::Terms terms = r.terms();
  const std::vector<std::string> names = value_names(s.parameters);
  Json response = Json::object();
  for (int row = 0; row < 2 * n; ++row) {
    response[names[static_cast<std::size_t>(row)]] = {
        {"cos", list_json(terms.cos.row(row).transpose())},
        {"sin", list_json(terms.sin.row(row).transpose())}};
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
      {"eigenvalues", list_json(m.eigenvalues)},
      {"omega_rad_s", list_json(m.omega)},
      {"frequency_hz", list_json(m.frequency_hz)},
      {"mode_shapes", shapes},
      {"modal_amplitudes", list_json(r.amplitude)},  // NaN (a drifting mode) -> null
      {"modal_phases", list_json(r.phase)},
      {"modal_coefficients",
       {{"cos", list_json(r.cos_coefficient)}, {"sin", list_json(r.sin_coefficient)}}},
      {"response", response},
      {"damping_matrix", matrix_json(d.damping)},
      {"damping_ratio", list_json(d.damping_ratio)},  // NaN (omega = 0) -> null
      {"damped_omega_rad_s", list_json(d.damped_omega)},
      {"natural_omega_rad_s", list_json(d.omega)},
  };
  if (is_ball(s.parameters)) {
    // The spherical system's coordinates, and which mode is phi's.
    Json coordinates = Json::array();
    for (std::string_view c : coordinate_names(s.parameters)) coordinates.push_back(c);
    out["coordinates"] = coordinates;
    for (int i = 0; i < n; ++i) {
      if (m.shapes(0, i) == 0.0 && m.shapes(1, i) == 1.0) out["phi_mode"] = i + 1;
    }
    out["omega_phi_rad_s"] = phi_omega(s.parameters);
  }
  Json eigenvalues = Json::array();
  for (int k = 0; k < 2 * n; ++k) {
    eigenvalues.push_back(Json::array({d.eigenvalues(k).real(), d.eigenvalues(k).imag()}));
  }
  out["state_eigenvalues"] = eigenvalues;
  const Parameters& p = s.parameters;
  if (is_damped(p) || is_forced(p)) {
    Json& params = out["parameters"];
    params["c_theta"] = p.c_theta;
    params["c_x"] = p.c_x;
    params["F0"] = p.F0;
    params["T0"] = p.T0;
    params["Omega"] = p.Omega;
    Json shapes_c = Json::array();
    for (int i = 0; i < n; ++i) {
      Json shape = Json::array();
      for (int row = 0; row < n; ++row) {
        shape.push_back(Json::array({d.shapes(row, i).real(), d.shapes(row, i).imag()}));
      }
      shapes_c.push_back(shape);
    }
    out["complex_mode_shapes"] = shapes_c;
  }
  if (is_forced(p)) {
    const SteadyState ss = steady_state(p, p.Omega);
    Json steady = {{"omega_rad_s", p.Omega}};
    for (std::size_t c = 0; c < ss.coordinates.size(); ++c) {
      const std::string name(coordinate_names(p)[c]);
      steady[name + "_amp"] = ss.coordinates[c].amplitude;
      steady[name + "_phase"] = ss.coordinates[c].phase;
    }
    out["steady_state"] = steady;
  }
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

// "e^(-0.0822 t) (0.01 cos(3.36 t) - 0.02 sin(3.36 t))" for mode j's part of
// the transient in row `row` of z; "" when it is 0.
std::string transient_term(const DampedResponse& d, int row, int j) {
  const DampedModes& m = d.modes;
  const std::complex<double> la = m.eigenvalues(2 * j);
  if (m.overdamped.at(static_cast<std::size_t>(j))) {
    const std::complex<double> lb = m.eigenvalues(2 * j + 1);
    const double ca = d.transient(row, 2 * j).real();
    const double cb = d.transient(row, 2 * j + 1).real();
    if (ca == 0.0 && cb == 0.0) return "";
    return fmt::format("({:.6g} e^({:.6g} t) + {:.6g} e^({:.6g} t))", ca, la.real(), cb, lb.real());
  }
  const std::complex<double> w = 2.0 * d.transient(row, 2 * j);
  if (w == 0.0) return "";
  std::string inner =
      term(w.real(), "cos", la.imag(), true) + term(-w.imag(), "sin", la.imag(), w.real() == 0.0);
  return fmt::format("e^({:.6g} t) ({})", la.real(), inner);
}

void print_damped(const Scenario& s, const ModalResponse& r) {
  const Parameters& p = s.parameters;
  const DampedModes d = state_space_modes(s, r);
  const int n = d.count();
  fmt::print(
      "\nDamping and forcing (docs/model.md, section 8): M q'' + C q' + K q = f sin(Omega t)\n");
  for (int row = 0; row < n; ++row) {
    std::string line = row == 0 ? "  C = [" : "      [";
    for (int c = 0; c < n; ++c) line += fmt::format(" {:>10.6g}", d.damping(row, c));
    line += " ]";
    if (row == 0) {
      line += is_ball(p) ? fmt::format("    f = (0, 0, F0) = (0, 0, {} N), Omega = {} rad/s", p.F0,
                                       p.Omega)
                         : fmt::format("    f = (T0, F0) = ({} N m, {} N), Omega = {} rad/s", p.T0,
                                       p.F0, p.Omega);
    }
    fmt::print("{}\n", line);
  }
  fmt::print("\n");
  fmt::print("State-space eigenvalues of A = [[0, I], [-M^-1 K, -M^-1 C]]\n");
  fmt::print(
      "  mode  lambda (1/s)                          omega = |lambda| (rad/s)  zeta          "
      "omega_d (rad/s)\n");
  for (int j = 0; j < n; ++j) {
    const std::complex<double> la = d.eigenvalues(2 * j);
    const std::complex<double> lb = d.eigenvalues(2 * j + 1);
    const std::string lambda =
        d.overdamped.at(static_cast<std::size_t>(j))
            ? fmt::format("{:.10g}, {:.10g} (overdamped)", la.real(), lb.real())
            : fmt::format("{:.10g} +- {:.10g} i", la.real(), la.imag());
    fmt::print("  {:<4}  {:<36}  {:<24.10g}  {:<12.8g}  {:.10g}\n", j + 1, lambda, d.omega(j),
               d.damping_ratio(j), d.damped_omega(j));
  }
  fmt::print("Complex mode shapes: phi_j = {}\n",
             is_ball(p) ? "(1, 0, x/theta) or (0, 1, 0)" : "(1, x/theta)");
  for (int j = 0; j < n; ++j) {
    const std::complex<double> ratio = d.shapes(n - 1, j);
    if (is_ball(p) && d.shapes(0, j) == 0.0 && d.shapes(1, j) == 1.0) {
      fmt::print("  mode {}: phi alone, theta = x = 0\n", j + 1);
    } else if (d.shapes(0, j) == 0.0) {
      fmt::print("  mode {}: the cart alone, theta = 0\n", j + 1);
    } else {
      fmt::print(
          "  mode {}: x/theta = {:.8g} {} {:.8g} i (m/rad; |.| = {:.8g}, arg = {:.8g} rad)\n",
          j + 1, ratio.real(), ratio.imag() < 0 ? '-' : '+', std::abs(ratio.imag()),
          std::abs(ratio), std::arg(ratio));
    }
  }
  if (is_forced(p)) {
    const SteadyState ss = steady_state(p, p.Omega);
    fmt::print("\nSteady state at Omega = {} rad/s (amplitude sin(Omega t + phase))\n", p.Omega);
    for (std::size_t c = 0; c < ss.coordinates.size(); ++c) {
      fmt::print("  {:<6} amplitude {:.10g} {}, phase {:.10g} rad\n",
                 std::string(coordinate_names(p)[c]) + ":", ss.coordinates[c].amplitude,
                 unit(p, static_cast<int>(c)), ss.coordinates[c].phase);
    }
  }
  if (!r.damped) return;
  fmt::print("\nResponse: z(t) = exp(A t) (z0 - z_ss(0)) + z_ss(t)\n");
  if (!d.diagonalisable) {
    fmt::print("  A has a repeated eigenvalue without a basis of eigenvectors: exp(A t) itself\n");
    return;
  }
  const SteadyState ss = is_forced(p) ? steady_state(p, p.Omega) : SteadyState{};
  for (int row = 0; row < n; ++row) {
    std::string line;
    for (int j = 0; j < n; ++j) {
      const std::string t = transient_term(*r.damped, row, j);
      if (t.empty()) continue;
      line += (line.empty() ? "" : " + ") + t;
    }
    const Harmonic h =
        ss.coordinates.empty() ? Harmonic{} : ss.coordinates[static_cast<std::size_t>(row)];
    if (h.amplitude != 0.0) {
      line += fmt::format("{}{:.6g} sin({:.6g} t {} {:.6g})", line.empty() ? "" : " + ",
                          h.amplitude, p.Omega, h.phase < 0 ? '-' : '+', std::abs(h.phase));
    }
    fmt::print("  {:<8} = {} {}\n",
               fmt::format("{}(t)", coordinate_names(p)[static_cast<std::size_t>(row)]),
               line.empty() ? "0" : line, unit(p, row));
  }
}

void print_text(const Scenario& s, const ModalResponse& r) {
  const Parameters& p = s.parameters;
  const ModalSolution& m = r.modes;
  const int n = m.count();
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
      "m/s{}\n",
      s.initial.theta0_deg, s0.theta(), s0.x(), s0.thetadot(), s0.xdot(),
      s.initial.excite_mode != 0 ? fmt::format(" (on mode {}'s shape)", s.initial.excite_mode)
                                 : "");
  if (is_ball(p)) {
    fmt::print("  phi0 = {} deg ({:.8g} rad), phidot0 = {} rad/s\n", s.initial.phi0_deg, s0.q(1),
               s0.qdot(1));
  }
  fmt::print("\n");

  fmt::print("Linearised equations (paper eq. 7): M q'' + K q = 0, q = {}\n", coordinate_list(p));
  print_matrices("M", m.mass, "K", m.stiffness);
  fmt::print("\n");

  const std::vector<double>& c = m.characteristic_polynomial;
  fmt::print("Characteristic equation (eq. 11): det(K - lambda M) = 0\n");
  {
    // c_n lambda^n - |c_(n-1)| lambda^(n-1) ... + |c_0| = 0
    const std::size_t degree = c.size() - 1;
    std::string line = fmt::format("{:.8g}", c[0]);
    for (std::size_t j = 0; j <= degree; ++j) {
      if (j > 0) line += fmt::format(" {} {:.8g}", c[j] < 0 ? '-' : '+', std::abs(c[j]));
      const std::size_t power = degree - j;
      if (power > 1) line += fmt::format(" lambda^{}", power);
      if (power == 1) line += " lambda";
    }
    fmt::print("  {} = 0\n\n", line);
  }

  fmt::print("Natural frequencies (section 4.1)\n");
  fmt::print("  mode  lambda (rad^2/s^2)  omega (rad/s)  f (Hz)\n");
  for (int i = 0; i < n; ++i) {
    fmt::print("  {:<4}  {:<18.8g}  {:<13.8g}  {:.8g}\n", i + 1, m.eigenvalues(i), m.omega(i),
               m.frequency_hz(i));
  }
  fmt::print("\nMode shapes (section 4.2): phi_i = {}\n",
             is_ball(p) ? "(1, 0, x/theta), or (0, 1, 0) for phi's (omega_phi^2 = m1 g L / I)"
                        : "(1, x/theta)");
  for (int i = 0; i < n; ++i) {
    if (is_ball(p) && m.shapes(0, i) == 0.0 && m.shapes(1, i) == 1.0) {
      fmt::print("  mode {}: phi alone, theta = x = 0 (out of the x-z plane)\n", i + 1);
    } else if (m.shapes(0, i) == 0.0) {
      fmt::print("  mode {}: the cart alone, theta = 0\n", i + 1);
    } else {
      fmt::print("  mode {}: x = {:.8g} theta (m/rad)\n", i + 1, m.ratio(i));
    }
  }
  fmt::print(
      "\nModal amplitudes and phases (section 4.3): q(t) = sum_i phi_i R_i cos(omega_i t "
      "+ psi_i)\n");
  for (int i = 0; i < n; ++i) {
    if (std::isnan(r.amplitude(i))) {
      fmt::print("  mode {}: omega = 0, eta = {:.8g} + {:.8g} t (drifts)\n", i + 1,
                 r.cos_coefficient(i), r.sin_coefficient(i));
    } else {
      fmt::print("  mode {}: R = {:.8g} rad, psi = {:.8g} rad\n", i + 1, r.amplitude(i),
                 r.phase(i));
    }
  }

  if (r.damped) {
    fmt::print("\nResponse of the undamped, unforced system (eq. 16, with correct coefficients)\n");
  } else {
    fmt::print("\nResponse (eq. 16, with correct coefficients)\n");
  }
  const ModalResponse::Terms terms = r.terms();
  const std::vector<std::string> names = value_names(p);
  for (int row = 0; row < 2 * n; ++row) {
    std::string line;
    for (int i = 0; i < n; ++i) {
      line += term(terms.cos(row, i), "cos", m.omega(i), line.empty());
      line += term(terms.sin(row, i), "sin", m.omega(i), line.empty());
    }
    fmt::print("  {:<11} = {} {}\n", fmt::format("{}(t)", names[static_cast<std::size_t>(row)]),
               line.empty() ? "0" : line, unit(p, row));
  }

  if (is_damped(p) || is_forced(p)) print_damped(s, r);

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

Command add_analyze_command(CLI::App& app) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* analyze =
      app.add_subcommand("analyze", "The eigen-solution of a scenario, like the paper's section 4");
  add_scenario_options(analyze, o->scenario);
  analyze->add_flag("--json", o->json, "Print one JSON object instead of text");
  return {analyze, [o] { return run_analyze(*o); }};
}

}  // namespace modalbench::cli
