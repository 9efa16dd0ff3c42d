// The Box2D adapter: the pendulum and the cart as two rigid bodies in the
// plane (Box2D's (x, y), y up: docs/model.md's (x, z)), in maximal
// coordinates, held by a revolute joint and a prismatic joint to a static
// body; the spring, the damping and the forcing as forces applied before
// every step. Box2D 2.4 computes in float: see Trap (float, README).
#include "engines/box2d/box2d_adapter.h"

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <box2d/box2d.h>
#include <fmt/format.h>

#include "engines/geometry_check.h"
#include "engines/maximal_coordinates.h"

namespace modalbench::engines::box2d {

namespace {

// Trap (float, README): Box2D 2.4 has no precision setting: every
// quantity is a plain float, in its headers and in the library built from
// the same source. Checked here at build time on the types the adapter
// exchanges with it; engine_info says "float".
static_assert(std::is_same_v<decltype(b2Vec2::x), float> &&
                  std::is_same_v<decltype(b2MassData::I), float> &&
                  std::is_same_v<decltype(b2BodyDef::angle), float>,
              "the Box2D adapter is written for Box2D 2.4, whose reals are float");

// Trap (per-step limits, README): b2Island::Solve scales a body's velocity
// down so that no step moves it more than b2_maxTranslation (2 m) or turns
// it more than b2_maxRotation (pi/2), silently. The values compiled into the
// library are those of its headers (b2_common.h, b2_lengthUnitsPerMeter 1).
constexpr double kMaxTranslation = static_cast<double>(b2_maxTranslation);  // m
constexpr double kMaxRotation = static_cast<double>(b2_maxRotation);        // rad
static_assert(b2_lengthUnitsPerMeter == 1.0f, "Box2D built with another length unit");

// The cart's box, for its inertia only: the prismatic joint removes its
// rotation, so any positive inertia gives the same motion.
constexpr double kCartSide = 0.1;  // m

// Box2D's own recommendation for b2World::Step (its manual and testbed: 8
// velocity and 3 position iterations; Step itself has no default).
constexpr int kDefaultVelocityIterations = 8;
constexpr int kDefaultPositionIterations = 3;
// The converged variant: far past the point where more iterations change
// nothing (README, Variants: 8 and 3 are already converged on this model).
constexpr int kConvergedVelocityIterations = 100;
constexpr int kConvergedPositionIterations = 100;

bool is_converged(const Variant& v) { return v.name == "converged"; }

struct Settings {
  int velocity_iterations = 0;
  int position_iterations = 0;
};

b2Vec2 vec(double x, double y) { return {static_cast<float>(x), static_cast<float>(y)}; }

class Box2dSimulation final : public Simulation {
 public:
  Box2dSimulation(const Scenario& s, double dt, Settings settings)
      : p_(s.parameters),
        // Trap (float, README): b2World::Step takes the step as a float, so
        // every step is float(dt), not dt (1e-3 + 4.7e-11 s): the engine's
        // clock is steps * float(dt).
        step_(static_cast<float>(dt)),
        damped_or_forced_(is_damped(s.parameters) || is_forced(s.parameters)),
        settings_(settings) {
    check_geometry();
    set_state(s.initial_state());
  }

  // Trap (warm starting survives a reset, README): each joint keeps the
  // impulse of its last step and applies it first in the next one (warm
  // starting), and the world keeps the last step's 1/dt to scale it; bodies
  // keep sleep timers. Moving the bodies of a stepped world would start the
  // new run with the old run's impulses. A new world for every state: a
  // reset simulation steps exactly like a new one.
  void set_state(const State& state) override {
    const PlanarState s = planar_state(state);
    world_ = std::make_unique<b2World>(vec(0.0, -p_.g));
    b2World& w = *world_;
    // Trap (sleeping, README): Box2D puts bodies to sleep after 0.5 s below
    // 0.01 m/s and 2 deg/s (b2_timeToSleep): a damped pendulum would freeze.
    // Off for the world and for each body.
    w.SetAllowSleeping(false);
    // Box2D's defaults, said explicitly: forces cleared after each step
    // (Trap (forces cleared by the step, README)), warm starting on, no
    // sub-stepping. Nothing collides: the bodies have no fixtures.
    w.SetAutoClearForces(true);
    w.SetWarmStarting(true);
    w.SetSubStepping(false);

    b2BodyDef ground_def;  // static, at the origin: the pivot and the rail
    ground_ = w.CreateBody(&ground_def);

    // The pendulum: one body whose origin is the bob's centre, turned by
    // theta. Trap (sign, docs/engine-traps.md): Box2D's angles are
    // counter-clockwise in (x, y) with y up, and turning the hanging bob
    // (0, -L) counter-clockwise moves it towards +x: the body's angle is
    // theta itself, with no sign change. Its velocity is that of the
    // bob's centre on the circle, thetadot L (cos theta, sin theta).
    const double st = std::sin(s.theta);
    const double ct = std::cos(s.theta);
    b2BodyDef bob_def = body_def();
    bob_def.position = vec(p_.L * st, -p_.L * ct);
    bob_def.angle = static_cast<float>(s.theta);
    bob_def.linearVelocity = vec(s.thetadot * p_.L * ct, s.thetadot * p_.L * st);
    bob_def.angularVelocity = static_cast<float>(s.thetadot);
    pendulum_ = w.CreateBody(&bob_def);
    // Trap (inertia, docs/engine-traps.md): b2MassData::I is about the
    // body's origin, here the bob's centre: 2/5 m1 r^2; the revolute joint
    // adds m1 L^2 through the motion.
    b2MassData bob_mass;
    bob_mass.mass = static_cast<float>(p_.m1);
    bob_mass.center = vec(0.0, 0.0);
    bob_mass.I = static_cast<float>(bob_inertia_cm(p_));
    pendulum_->SetMassData(&bob_mass);

    // The revolute joint: the pivot is L above the bob's centre in the
    // body's frame, and the joint's angle counts from the body's angle 0
    // (referenceAngle 0), so that it reads theta.
    b2RevoluteJointDef hinge;
    hinge.bodyA = ground_;
    hinge.bodyB = pendulum_;
    hinge.localAnchorA = vec(0.0, 0.0);
    hinge.localAnchorB = vec(0.0, p_.L);
    hinge.referenceAngle = 0.0f;
    // Trap (defaults said explicitly, README): no limit, no motor.
    hinge.enableLimit = false;
    hinge.enableMotor = false;
    hinge.collideConnected = false;
    hinge_ = static_cast<b2RevoluteJoint*>(w.CreateJoint(&hinge));

    // The cart at (x, -a) on a prismatic joint along x.
    b2BodyDef cart_def = body_def();
    cart_def.position = vec(s.x, -p_.a);
    cart_def.angle = 0.0f;
    cart_def.linearVelocity = vec(s.xdot, 0.0);
    cart_def.angularVelocity = 0.0f;
    cart_ = w.CreateBody(&cart_def);
    b2MassData cart_mass;
    cart_mass.mass = static_cast<float>(p_.m2);
    cart_mass.center = vec(0.0, 0.0);
    cart_mass.I = static_cast<float>(p_.m2 * kCartSide * kCartSide / 6.0);
    cart_->SetMassData(&cart_mass);
    b2PrismaticJointDef rail;
    rail.bodyA = ground_;
    rail.bodyB = cart_;
    rail.localAnchorA = vec(0.0, -p_.a);
    rail.localAnchorB = vec(0.0, 0.0);
    rail.localAxisA = vec(1.0, 0.0);
    rail.referenceAngle = 0.0f;
    rail.enableLimit = false;
    rail.enableMotor = false;
    rail.collideConnected = false;
    rail_ = static_cast<b2PrismaticJoint*>(w.CreateJoint(&rail));

    // Trap (time, docs/engine-traps.md): Box2D keeps no clock; steps are
    // counted.
    steps_ = 0;
    clipped_steps_ = 0;
    first_clipped_step_ = -1;
    max_spin_mismatch_ = 0.0;
    state_.theta = s.theta;  // the branch read_state() unwraps theta onto
    read_state();
  }

  void step() override {
    forces_and_step(time());
    ++steps_;
    // Trap (per-step limits, README): a velocity Box2D scaled down leaves
    // the body at the limit exactly (to float round-off); such a step is
    // not the model's.
    if (at_step_limit(pendulum_) || at_step_limit(cart_)) {
      if (clipped_steps_++ == 0) first_clipped_step_ = steps_;
    }
  }

  // Read from the bodies when asked, not in step(). Trap (per-step limits,
  // README): after a step Box2D clipped, the state is reported as not
  // finite: the run is no longer the model's, and run() and the stability
  // search count it as diverged at that step (statistics() says why). Not
  // refused at build time: every variant builds every scenario within the
  // input limits (docs/model.md), and whether a step reaches a limit is
  // known only as the run goes (the energy's bound on the speeds is far
  // above what most runs reach).
  State state() const override {
    if (clipped_steps_ > 0) return diverged_state(2);
    read_state();
    max_spin_mismatch_ = std::max(max_spin_mismatch_, std::abs(spin_mismatch()));
    return state_;
  }

  // b2World::Step with the spring, damping and forcing forces alone (the
  // forcing's time counted on from the last step() or set_state()).
  void engine_steps(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) {
      forces_and_step(static_cast<double>(steps_ + i) * static_cast<double>(step_));
    }
  }

  // Trap (float, README): steps of float(dt), multiplied, not summed.
  double time() const override { return static_cast<double>(steps_) * static_cast<double>(step_); }

  // The joints hold only as well as Box2D's solver and its position
  // correction make them (in float): the bob's distance from the pivot
  // minus L, and the cart's distance from its rail (y = -a).
  std::optional<ConstraintDrift> constraint_drift() const override {
    const b2Vec2 b = pendulum_->GetPosition();
    const b2Vec2 c = cart_->GetPosition();
    return ConstraintDrift{std::hypot(static_cast<double>(b.x), static_cast<double>(b.y)) - p_.L,
                           std::abs(static_cast<double>(c.y) + p_.a)};
  }

  std::vector<std::pair<std::string, double>> statistics() const override {
    // Trap (counting evaluations, README): each step is one b2World::Step,
    // one solve of the constrained dynamics; Box2D counts none of its own.
    return {{"thetadot_spin_mismatch_max_abs", max_spin_mismatch_},
            {"dynamics_evaluations", static_cast<double>(steps_)},
            {"contacts", static_cast<double>(world_->GetContactCount())},
            {"clipped_steps", static_cast<double>(clipped_steps_)},
            {"first_clipped_step", static_cast<double>(first_clipped_step_)}};
  }

  const Settings& settings() const { return settings_; }
  const b2World& world() const { return *world_; }

 private:
  // Trap (damping and sleeping defaults, README): Box2D's body damping
  // defaults to 0 (said here), and a body may sleep unless told not to.
  static b2BodyDef body_def() {
    b2BodyDef d;
    d.type = b2_dynamicBody;
    d.linearDamping = 0.0f;
    d.angularDamping = 0.0f;
    d.gravityScale = 1.0f;
    d.allowSleep = false;
    d.awake = true;
    d.fixedRotation = false;
    d.bullet = false;
    return d;
  }

  // Whether Box2D's per-step limit scaled this body's velocity in the step
  // just taken: its translation or rotation over the step is at the limit
  // to within float round-off (1e-5 relative; a velocity the step left
  // alone that close to the limit is one step from it anyway).
  bool at_step_limit(const b2Body* b) const {
    const b2Vec2 v = b->GetLinearVelocity();
    const double h = static_cast<double>(step_);
    const double translation = h * std::hypot(static_cast<double>(v.x), static_cast<double>(v.y));
    const double rotation = h * std::abs(static_cast<double>(b->GetAngularVelocity()));
    return translation >= kMaxTranslation * (1.0 - 1e-5) || rotation >= kMaxRotation * (1.0 - 1e-5);
  }

  // The spring (docs/model.md): horizontal, elongation e = x - P_x, P the
  // rod's point at a from the pivot (L - a above the bob's centre in the
  // body's frame, taken on the body as it is); -k e along x on the cart,
  // +k e along x on the pendulum at P. Box2D has no spring of this kind, and
  // b2World::Step integrates velocities from the applied forces first, then
  // positions from the new velocities: a force set from the step's starting
  // state before the step makes the step semi-implicit Euler in the spring
  // (README, Variants; box2d_test: StepIsVelocitiesFirstSemiImplicitEuler).
  // Trap (forces cleared by the step, README): Step clears every applied
  // force after it (auto clear), so they are applied afresh before every
  // step, never accumulated.
  //
  // The damping and the forcing (docs/model.md): Box2D has no joint damper
  // (body damping damps the body's own velocity, not the hinge's, and is
  // off), so -c_theta thetadot + T0 sin(Omega t) is a torque on the
  // pendulum (counter-clockwise: +theta) and -c_x xdot + F0 sin(Omega t) a
  // force on the cart along +x, from the step's starting rates and time,
  // held through the step like the spring: explicit damping. Not applied
  // for a system with neither.
  void forces_and_step(double t) {
    const b2Vec2 attachment = pendulum_->GetWorldPoint(vec(0.0, p_.L - p_.a));
    const double x = static_cast<double>(cart_->GetPosition().x);
    const double spring = p_.k * (x - static_cast<double>(attachment.x));
    double cart_force = -spring;
    if (damped_or_forced_) {
      const Accelerations f = forcing(p_, t);
      const double thetadot = static_cast<double>(pendulum_->GetAngularVelocity());
      const double xdot = static_cast<double>(cart_->GetLinearVelocity().x);
      pendulum_->ApplyTorque(static_cast<float>(f.theta - p_.c_theta * thetadot), false);
      cart_force += f.x - p_.c_x * xdot;
    }
    pendulum_->ApplyForce(vec(spring, 0.0), attachment, false);
    cart_->ApplyForceToCenter(vec(cart_force, 0.0), false);
    world_->Step(step_, settings_.velocity_iterations, settings_.position_iterations);
  }

  // The generalised coordinates from the bodies, as ODE's adapter reads
  // them: theta and its rate from the bob's centre in Box2D's (x, y), y up;
  // x and xdot the cart's. In double from Box2D's floats.
  void read_state() const {
    const b2Vec2 b = pendulum_->GetPosition();
    const b2Vec2 v = pendulum_->GetLinearVelocity();
    read_pendulum(static_cast<double>(b.x), static_cast<double>(b.y), static_cast<double>(v.x),
                  static_cast<double>(v.y), state_);
    state_.x = static_cast<double>(cart_->GetPosition().x);
    state_.xdot = static_cast<double>(cart_->GetLinearVelocity().x);
  }

  // How far the pendulum's own spin disagrees with the rate of theta.
  double spin_mismatch() const {
    return static_cast<double>(pendulum_->GetAngularVelocity()) - state_.thetadot;
  }

  // Trap (sign, docs/engine-traps.md): on a test pose, the bob's centre
  // must be at (L sin theta, -L cos theta), P at (a sin theta, -a cos theta),
  // the cart at (x, -a), the joints must read theta, thetadot, x and xdot,
  // and the state must read back, each to float's round-off.
  void check_geometry() {
    const PlanarState test{0.3, 0.05, 0.7, -0.2};
    set_state(test);
    const b2Vec2 b = pendulum_->GetPosition();
    const b2Vec2 pt = pendulum_->GetWorldPoint(vec(0.0, p_.L - p_.a));
    const b2Vec2 c = cart_->GetPosition();
    const PlanarState q = state();
    const double tol = 1e-6 * (1.0 + p_.L);
    const auto near = [](double want, float got, double t) {
      return std::abs(want - static_cast<double>(got)) < t;
    };
    const bool ok = near(p_.L * std::sin(test.theta), b.x, tol) &&
                    near(-p_.L * std::cos(test.theta), b.y, tol) &&
                    near(p_.a * std::sin(test.theta), pt.x, tol) &&
                    near(-p_.a * std::cos(test.theta), pt.y, tol) && near(test.x, c.x, tol) &&
                    near(-p_.a, c.y, tol) && near(test.theta, hinge_->GetJointAngle(), 1e-6) &&
                    near(test.thetadot, hinge_->GetJointSpeed(), 1e-6) &&
                    near(test.x, rail_->GetJointTranslation(), tol) &&
                    near(test.xdot, rail_->GetJointSpeed(), 1e-6) &&
                    std::abs(q.theta - test.theta) < 1e-6 && std::abs(q.x - test.x) < tol &&
                    std::abs(q.thetadot - test.thetadot) < 1e-5 &&
                    std::abs(q.xdot - test.xdot) < 1e-6;
    if (!ok) {
      throw sign_convention_error(
          "Box2D adapter", test.theta, test.x,
          fmt::format("the bob is at ({}, {}), the hinge reads {} rad and {} rad/s, the rail {} m",
                      b.x, b.y, hinge_->GetJointAngle(), hinge_->GetJointSpeed(),
                      rail_->GetJointTranslation()));
    }
  }

  Parameters p_;
  float step_;
  bool damped_or_forced_;
  Settings settings_;
  std::unique_ptr<b2World> world_;
  b2Body* ground_ = nullptr;  // bodies and joints belong to the world
  b2Body* pendulum_ = nullptr;
  b2Body* cart_ = nullptr;
  b2RevoluteJoint* hinge_ = nullptr;
  b2PrismaticJoint* rail_ = nullptr;
  std::int64_t steps_ = 0;
  std::int64_t clipped_steps_ = 0;
  std::int64_t first_clipped_step_ = -1;
  mutable double max_spin_mismatch_ = 0.0;
  mutable PlanarState state_;
};

// Trap (version, README): the CMake package's version, since the library's
// own b2_version is not bumped in every release.
std::string version() { return MODALBENCH_BOX2D_VERSION; }

BuildResult build(const Scenario& s, const Variant& variant, double dt,
                  const EngineOptions& options) {
  const std::string name = fmt::format("box2d:{}", variant.name);
  check_engine_options(name, options, variant.options);
  // The spherical system (README, "Ball joint"): refused, in one line.
  if (s.parameters.joint == Joint::kBall) {
    return {nullptr,
            "Box2D is a 2D engine: it has no ball joint and no motion out of the x-z plane (phi), "
            "so it cannot build the spherical system",
            {}};
  }
  // Trap (zero inertia, docs/engine-traps.md): b2Body::SetMassData
  // takes a zero rotational inertia as infinite (m_invI = 0: the body cannot
  // turn), and a pendulum body that cannot turn cannot swing about the
  // pivot: the bob would hang still. Refuse first, saying why.
  if (std::string why = zero_inertia_refusal(
          s,
          "Box2D takes a body without it as one that cannot turn (b2Body::SetMassData sets "
          "its inverse inertia to 0), which holds the pendulum still");
      !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  const bool converged = is_converged(variant);
  Settings set;
  set.velocity_iterations = static_cast<int>(integer_option(
      name, options, "velocity_iterations",
      converged ? kConvergedVelocityIterations : kDefaultVelocityIterations, 1, 1'000'000));
  set.position_iterations = static_cast<int>(integer_option(
      name, options, "position_iterations",
      converged ? kConvergedPositionIterations : kDefaultPositionIterations, 0, 1'000'000));
  // Trap (version, README): the library's own b2_version says 2.4.0 in
  // Box2D 2.4.1 (upstream's src/common/b2_settings.cpp was not bumped); the
  // version is the CMake package's (MODALBENCH_BOX2D_VERSION), and
  // b2_version is checked for 2.4 and recorded beside it.
  if (b2_version.major != 2 || b2_version.minor != 4) {
    throw std::runtime_error(
        fmt::format("Box2D adapter: written for Box2D 2.4, linked with {}.{}.{}", b2_version.major,
                    b2_version.minor, b2_version.revision));
  }
  auto sim = std::make_unique<Box2dSimulation>(s, dt, set);
  EngineInfo info = {
      {"engine_version", version()},
      {"b2_version",
       fmt::format("{}.{}.{}", b2_version.major, b2_version.minor, b2_version.revision)},
      {"precision", fmt::format("float ({} bytes; Box2D 2.4 has no other)", sizeof(float))},
      {"integrator", "b2World::Step (velocities, then positions, then position correction)"},
      {"timestep", fmt::format("{}", dt)},
      {"step_as_float", fmt::format("{:.17g}", static_cast<double>(static_cast<float>(dt)))},
      {"velocity_iterations", fmt::format("{}", set.velocity_iterations)},
      {"position_iterations", fmt::format("{}", set.position_iterations)},
      {"warm_starting", "on (a new world at every set_state)"},
      {"spring", "b2Body::ApplyForce before each step, from its starting state"},
      {"damping", "0 (body linear and angular damping)"},
      {"sleeping", "off (world and bodies)"},
      {"per_step_limits",
       fmt::format("b2_maxTranslation {} m, b2_maxRotation {:.6g} rad: a step that reaches one "
                   "is counted (clipped_steps) and reported as divergence",
                   kMaxTranslation, kMaxRotation)},
      {"linear_slop", fmt::format("{} m", static_cast<double>(b2_linearSlop))},
      {"collision", "none (no fixtures)"},
  };
  if (is_damped(s.parameters) || is_forced(s.parameters)) {
    info.emplace_back("joint_damping_and_forcing",
                      "b2Body::ApplyTorque on the pendulum and ApplyForceToCenter on the cart "
                      "before each step, from the starting rates and time (explicit)");
  }
  info.emplace_back("dynamics_evaluations",
                    "b2World::Step calls, counted by the adapter (Box2D counts none)");
  return {std::move(sim), "", std::move(info)};
}

constexpr OptionSpec kOptions[] = {{"velocity_iterations", 1.0, 1'000'000.0, true},
                                   {"position_iterations", 0.0, 1'000'000.0, true}};

// Both variants are one semi-implicit Euler step (velocities first) in
// float, differing only in their iterations (README, Variants). Trap
// (numerical damping, README): the tolerance allows the damping of order dt
// that Box2D's drift correction, in positions only, leaves (box2d_test:
// DifferenceFromCoresStepIsADampingOfOrderDtThenRoundOff).
constexpr Variant box2d_variant(std::string_view name, std::string_view description) {
  return {
      .name = name,
      .description = description,
      .order = 1,
      .scheme = Scheme::kSemiImplicitEuler,
      .damping = DampingScheme::kExplicit,
      .precision = Precision::kFloat,
      .options = kOptions,
      .checks = {.scheme_tolerance = 1.2e-5},
  };
}

constexpr Variant kVariants[] = {
    box2d_variant("step",
                  "Box2D's b2World::Step at its recommended 8 velocity and 3 position iterations"),
    box2d_variant("converged", "b2World::Step with 100 velocity and 100 position iterations"),
};

}  // namespace

const Engine& engine() {
  static const Engine kEngine{
      .name = "box2d",
      .description =
          "Box2D 2.4.1 (float): two bodies in the plane, a revolute and a prismatic joint",
      .variants = kVariants,
      .build = &build,
      .version = &version,
  };
  return kEngine;
}

}  // namespace modalbench::engines::box2d
