// The Simbody adapter: a Pin and a Slider mobiliser from Ground, Simbody's
// uniform gravity, and the spring as a Force::Custom, which every integrator
// stage evaluates. The Simbody calls themselves are in simbody_model.cc.
#include "engines/simbody/simbody_adapter.h"

#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "engines/simbody/simbody_model.h"

namespace modalbench::engines::simbody {

namespace {

struct VariantSpec {
  Variant variant;
  Method method;
};

constexpr VariantSpec kSpecs[] = {
    {.variant = {.name = "rkm",
                 .description = "Runge-Kutta-Merson at a fixed step (Simbody's default integrator)",
                 .order = 4},
     .method = Method::kMerson},
    {.variant = {.name = "rkf", .description = "Runge-Kutta-Feldberg at a fixed step", .order = 4},
     .method = Method::kFeldberg},
    {.variant = {.name = "rk3",
                 .description = "third-order Runge-Kutta at a fixed step",
                 .order = 3,
                 .scheme = Scheme::kExplicitRungeKutta},
     .method = Method::kRk3},
    {.variant = {.name = "rk2",
                 .description = "second-order Runge-Kutta at a fixed step",
                 .order = 2,
                 .scheme = Scheme::kExplicitRungeKutta},
     .method = Method::kRk2},
    // Trap (first-order integrators are one scheme, docs/engine-traps.md):
    // one semi-implicit Euler step of the equations of motion, to the
    // round-off of Simbody's own arithmetic. Trap (damping at the step's
    // start, README): the damper's force is that of the starting velocities,
    // the forcing that of the starting time: core's explicit-damping step.
    {.variant = {.name = "semi-explicit-euler",
                 .description = "semi-explicit (symplectic) Euler at a fixed step",
                 .order = 1,
                 .scheme = Scheme::kSemiImplicitEuler,
                 .damping = DampingScheme::kExplicit,
                 .checks = {.scheme_tolerance = 1e-12}},
     .method = Method::kSemiExplicitEuler},
    {.variant = {.name = "semi-explicit-euler2",
                 .description = "semi-explicit Euler with step doubling at a fixed step",
                 .order = 1,
                 .checks = {.no_core_scheme =
                                "two semi-implicit Euler half steps per step (core's step at dt/2 "
                                "twice: 5.2e-14 rad over 5 s of damped), not one step of a core "
                                "scheme"}},
     .method = Method::kSemiExplicitEuler2},
    {.variant = {.name = "verlet", .description = "velocity Verlet at a fixed step", .order = 2},
     .method = Method::kVerlet},
    // Core's explicit_euler_step to the round-off of Simbody's arithmetic.
    {.variant = {.name = "explicit-euler",
                 .description = "explicit (forward) Euler at a fixed step",
                 .order = 1,
                 .scheme = Scheme::kExplicitRungeKutta,
                 .checks = {.scheme_tolerance = 1e-12}},
     .method = Method::kExplicitEuler},
    {.variant = {.name = "rkm-adaptive",
                 .description =
                     "Runge-Kutta-Merson under accuracy control (1e-8), reporting every dt",
                 .order = 4,
                 .scheme = Scheme::kOther,
                 .accuracy = kAdaptiveAccuracy},
     .method = Method::kMersonAdaptive},
};

constexpr auto make_variants() {
  std::array<Variant, std::size(kSpecs)> out{};
  for (std::size_t i = 0; i < std::size(kSpecs); ++i) out[i] = kSpecs[i].variant;
  return out;
}
constexpr auto kVariants = make_variants();

Method method_of(const Variant& v) {
  for (const VariantSpec& spec : kSpecs) {
    if (spec.variant.name == v.name) return spec.method;
  }
  throw std::logic_error(fmt::format("simbody: no variant '{}'", v.name));
}

class SimbodySimulation final : public Simulation {
 public:
  SimbodySimulation(const Scenario& s, Method method, double dt, bool euler_angles)
      : model_(parameters(s.parameters, euler_angles), method, dt),
        ball_(s.parameters.joint == Joint::kBall) {
    set_state(s.initial_state());
  }

  void set_state(const State& state) override {
    if (ball_) {
      if (state.dof() != 3)
        throw std::logic_error(fmt::format(
            "Simbody adapter: a ball joint's state has 3 coordinates, not {}", state.dof()));
      model_.set_state({.theta = state.q(0),
                        .x = state.q(2),
                        .thetadot = state.qdot(0),
                        .xdot = state.qdot(2),
                        .phi = state.q(1),
                        .phidot = state.qdot(1)});
      return;
    }
    const PlanarState s = planar_state(state);
    model_.set_state({s.theta, s.x, s.thetadot, s.xdot});
  }
  void step() override { model_.step(); }
  void engine_steps(std::int64_t n) override { model_.engine_steps(n); }

  State state() const override {
    if (ball_) {
      if (model_.diverged()) return diverged_state(3);
      const ModelState q = model_.state();
      return {q.theta, q.phi, q.x, q.thetadot, q.phidot, q.xdot};
    }
    if (model_.diverged()) return diverged_state(2);
    const ModelState q = model_.state();
    return {q.theta, q.x, q.thetadot, q.xdot};
  }

  double spin() const override { return ball_ ? model_.spin() : 0.0; }

  double time() const override { return model_.time(); }

  std::vector<std::pair<std::string, double>> statistics() const override {
    return model_.statistics();
  }

 private:
  static ModelParameters parameters(const Parameters& p, bool euler_angles) {
    return {p.m1,
            p.m2,
            p.k,
            p.L,
            p.a,
            p.g,
            bob_inertia_cm(p),
            p.c_theta,
            p.c_x,
            p.T0,
            p.F0,
            p.Omega,
            p.joint == Joint::kBall,
            euler_angles};
  }

  Model model_;
  bool ball_;  // the spherical system (Joint::kBall)
};

BuildResult build(const Scenario& s, const Variant& variant, double dt,
                  const EngineOptions& options) {
  check_engine_options("simbody", options, {});
  const Method method = method_of(variant);
  const bool ball = s.parameters.joint == Joint::kBall;
  // The Ball's quaternion, Simbody's default. Its Euler-angle form is the
  // Model's (ModelParameters::euler_angles, simbody_test) and no option
  // here: a variant's declared options are in every run's record, planar
  // ones too.
  const bool euler_angles = false;
  if (std::string why = ball_torque_refusal(s, "Simbody's Ball mobiliser"); !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  // Trap (zero inertia on a Ball, README): about the rod a point-mass bob
  // has no inertia at all, so a Ball's mass matrix is singular there (the
  // Pin never sees that axis).
  if (ball) {
    if (std::string why = zero_inertia_refusal(
            s, "a Ball mobiliser's spin about the rod needs the bob's own rotational inertia");
        !why.empty()) {
      return {nullptr, std::move(why), {}};
    }
  }
  EngineInfo info = {
      {"engine_version", Model::version()},
      {"precision", fmt::format("double (SimTK::Real, {} bytes)", Model::real_bytes())},
      {"integrator", std::string(variant.description)},
      {"step", method == Method::kMersonAdaptive
                   ? fmt::format("adaptive, accuracy {}, reported every {} s (interpolated)",
                                 kAdaptiveAccuracy, dt)
                   : fmt::format("fixed, {} s", dt)},
      {"spring", "Force::Custom, every integrator stage"},
      {"damping", is_damped(s.parameters)
                      ? fmt::format("Force::MobilityLinearDamper, hinge {}, slider {}",
                                    s.parameters.c_theta, s.parameters.c_x)
                      : "none"},
      {"forcing", is_forced(s.parameters)
                      ? "Force::Custom from the state's time, every integrator stage"
                      : "none"},
      {"gravity", "Force::UniformGravity"},
      {"contacts", "none (no contact geometry)"},
      {"dynamics_evaluations",
       "realisations through Acceleration (Integrator::getNumRealizations)"},
  };
  if (ball) {
    for (auto& [name, value] : info) {
      if (name == "spring") value = "Force::Custom, a body force at the rod's point P, every stage";
      if (name == "damping" && is_damped(s.parameters))
        value = fmt::format(
            "Force::MobilityLinearDamper, ball {} on each of its 3 mobilities, "
            "slider {}",
            s.parameters.c_theta, s.parameters.c_x);
    }
    info.emplace_back("joint", euler_angles
                                   ? "MobilizedBody::Ball, body-fixed 1-2-3 Euler angles "
                                     "(setUseEulerAngles), angular velocity u"
                                   : "MobilizedBody::Ball, unit quaternion q, angular velocity u");
  }
  // Trap (zero inertia, docs/engine-traps.md): a bob without rotational
  // inertia is modelled correctly (the Pin's inertia about the pivot is still
  // m1 L^2): nothing to refuse.
  return {std::make_unique<SimbodySimulation>(s, method, dt, euler_angles), "", std::move(info)};
}

}  // namespace

const Engine& engine() {
  static const Engine kEngine{
      .name = "simbody",
      .description = "Simbody 3.7: Pin and Slider mobilisers, Force::Custom",
      .variants = kVariants,
      .build = &build,
      .version = &Model::version,
  };
  return kEngine;
}

}  // namespace modalbench::engines::simbody
