// The report's section on the system, for a reader who has only the report
// folder: what is simulated, its equations, the focus scenario's numbers,
// what each metric means, and the specification itself beside the page.
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "bench/common/build_info.h"
#include "bench/report/sections.h"

namespace modalbench::report {

namespace {

constexpr const char* kSketch = R"(             pivot (origin), revolute joint
               o
               |\          theta > 0 swings the bob towards +x
               | \
             a |  \ P ----/\/\/\/\---- [ cart m2 ] --> x
               |   \        spring k    ==========  rail at z = -a
               |    \
             L |     O  bob m1 (solid sphere of radius r)
                                                    z up, gravity -z)";

constexpr const char* kEquations =
    R"(Energy:      T = 1/2 I thetadot^2 + 1/2 m2 xdot^2
             U = m1 g L (1 - cos theta) + 1/2 k (x - a sin theta)^2
             I = m1 L^2 + 2/5 m1 r^2   (the bob's inertia about the pivot)

Nonlinear:   I thetaddot + m1 g L sin theta - k a cos theta (x - a sin theta) = 0
             m2 xddot + k (x - a sin theta) = 0

Linearised:  M q'' + K q = 0,  q = (theta, x)
             M = [ I  0 ; 0  m2 ],   K = [ m1 g L + k a^2   -k a ; -k a   k ]
Modes:       det(K - omega^2 M) = 0: natural frequencies omega_1 < omega_2 (rad/s),
             mode shapes (1, x/theta); the eigen-solution is the sum of both modes.)";

}  // namespace

void system_section(Document& doc, const Report& r) {
  doc.heading(2, "The system", "system");
  doc.paragraph(
      "A pendulum hangs from a pivot; a horizontal spring joins a point on it, at a from the "
      "pivot, to a cart on a frictionless rail. Two degrees of freedom: the pendulum's angle "
      "theta (0 hanging straight down) and the cart's displacement x (0 where the spring is "
      "relaxed at theta = 0). No friction, no damping, no contact. Every engine builds this "
      "same system from the scenario and is compared at its own step times with two "
      "references: the eigen-solution of the linearised equations (the paper's analysis) and "
      "the nonlinear equations integrated to a tolerance far below any engine's error "
      "(Runge-Kutta-Fehlberg 7(8) at 1e-13 with an 8th-order dense output).");
  doc.preformatted(kSketch);
  doc.preformatted(kEquations);
  if (r.have_parameters) {
    const Parameters& p = r.parameters;
    const PlanarState& s = r.initial;
    Table t{{"parameter", "value", "meaning"}, {}};
    auto row = [&](const char* name, double v, const char* unit, const char* meaning) {
      t.rows.push_back({name, number(fmt::format("{:.6g} {}", v, unit)), meaning});
    };
    row("m1", p.m1, "kg", "bob mass");
    row("m2", p.m2, "kg", "cart mass");
    row("k", p.k, "N/m", "spring stiffness");
    row("L", p.L, "m", "pendulum length, pivot to bob centre");
    row("a", p.a, "m", "pivot to the spring's attachment");
    row("g", p.g, "m/s^2", "gravity");
    row("bob_radius", p.bob_radius, "m", "the bob's radius r (0: a point mass)");
    if (is_damped(p) || is_forced(p)) {
      row("c_theta", p.c_theta, "N m s/rad", "hinge damping");
      row("c_x", p.c_x, "N s/m", "cart damping");
      row("F0", p.F0, "N", "force on the cart, F0 sin(Omega t)");
      row("T0", p.T0, "N m", "torque on the pendulum, T0 sin(Omega t)");
      row("Omega", p.Omega, "rad/s", "forcing frequency");
    }
    row("theta0", s.theta * 180.0 / std::numbers::pi, "deg", "initial angle");
    row("x0", s.x, "m", "initial cart displacement");
    row("thetadot0", s.thetadot, "rad/s", "initial angular velocity");
    row("xdot0", s.xdot, "m/s", "initial cart velocity");
    row("dt", r.dt, "s", "the time step of the per-variant figures and tables");
    doc.table(fmt::format("The scenario {}, as its jobs recorded it", r.scenario), std::move(t));
  }
  doc.paragraph("What each number of this report means (exact definitions in the specification):");
  doc.list({
      "RMS / max error: of theta, x, thetadot or xdot at the engine's own step times, against "
      "the nonlinear reference (the engine's integration error alone) or the eigen-solution "
      "(plus the linearisation error); normalised: divided by the reference's peak |value|.",
      "Energy drift: (E(t) - E(0)) / E(0) of the engine's own states, final and largest "
      "magnitude; the system conserves energy, so any drift is the integrator's.",
      "Constraint drift: how far a maximal-coordinate engine's joints come apart (bob from its "
      "circle, cart from its rail), in m; none for reduced coordinates.",
      "Measured frequencies: each mode's frequency from a least-squares fit of damped sinusoids "
      "to the trajectory projected on the mode shapes, beside the eigen-solution's and the same "
      "fit of the nonlinear reference.",
      "Numerical damping: the same fit's damping ratio per mode, the engine's minus the "
      "reference's; positive where the engine damps more than the reference, \"below "
      "resolution\" where it is within the estimator's own error on the reference.",
      "Diverged: the state became non-finite or |theta| or |x| passed 1e3.",
      "Observed order: the least-squares slope of log RMS theta error on log dt over the time "
      "steps in the asymptotic range (error below a tenth of the peak, above the round-off "
      "floor); step control 'accuracy' means the variant picks its own steps, so it has none.",
      "ns per step: CPU time of one step from Google Benchmark, the model built outside the "
      "timed loop; the cost floor is the same equations stepped by plain code, no engine.",
      "Work-precision cost: CPU seconds per simulated second, ns per step x 1e-9 / dt.",
  });
  doc.paragraph(fmt::format("The whole specification (geometry, signs, equations, reference "
                            "numbers, the paper's errata, every metric), docs/model.md of "
                            "modalbench commit {}, is beside this page:",
                            build_info::kGitCommit),
                "model.html", "model.html");
}

std::string model_specification_file() {
  return fmt::format(
      "<!-- docs/model.md of modalbench commit {}, written beside the report that cites it; "
      "its links to source files name that commit's tree. -->\n\n{}",
      build_info::kGitCommit, model_specification());
}

}  // namespace modalbench::report
