// The Chipmunk adapter: the model's plane is Chipmunk's (x, y) with y up. The
// pendulum is one body (the bob, its centre of gravity at the bob's centre)
// on a pivot joint to the space's static body at the origin; the cart is a
// body on a groove joint along the rail y = -a. The spring, the damping and
// the forcing are applied inside each body's velocity update
// (cpBodySetVelocityUpdateFunc), after cpSpaceStep has moved the positions,
// so that the step is one positions-first symplectic Euler step.
#include "engines/chipmunk/chipmunk_adapter.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <chipmunk/chipmunk.h>
#include <fmt/format.h>

#include "core/error.h"
#include "engines/geometry_check.h"
#include "engines/maximal_coordinates.h"

namespace modalbench::engines::chipmunk {

namespace {

// Trap (float builds, docs/engine-traps.md): cpFloat must be double in
// the headers compiled here; the library linked is checked in build()
// (library_computes_in_double), since Chipmunk cannot say how it was built.
static_assert(sizeof(cpFloat) == 8,
              "modalbench needs Chipmunk with CP_USE_DOUBLES (cpFloat double)");

// The rail's ends: the groove joint holds the cart's anchor on the segment
// y = -a, |x| <= kRailHalfLength, and clamps it at the ends. Far beyond the
// harness's divergence limit (|x| = 1e3 m), so that the ends never act.
constexpr double kRailHalfLength = 1e4;  // m

// Trap (diverging bodies abort the process, README): Debian's Chipmunk is a
// debug build whose sanity checks abort() on a non-finite position,
// velocity, angle or spin. The adapter never hands Chipmunk a state beyond
// this bound: a step from such a state, or one with a value not finite, is
// not taken and the simulation reads back NaN (the harness's divergence).
// From 1e100, one step of any scenario the limits allow stays finite.
constexpr double kStateBound = 1e100;

bool sane(double v) { return std::isfinite(v) && std::abs(v) < kStateBound; }
bool sane(cpVect v) { return sane(v.x) && sane(v.y); }

// Trap (debug banner on stdout, README): the first cpSpaceNew of the process
// prints two lines on stdout ("Initializing cpSpace - Chipmunk v7.0.3 (Debug
// Enabled)" and a hint about NDEBUG), which would corrupt `modalbench run
// --json` and the like, guarded by a plain static that threads building
// their first spaces at the same time race on. The first space of the
// process is made here once, with stdout sent to a temporary file; what it
// printed says whether the library is a debug build. Run from a static
// initialiser (before main, before any thread) and again, as a no-op, from
// every build().
struct Banner {
  bool printed = false;
  std::string text;
};

const Banner& first_space_banner() {
  static const Banner banner = [] {
    Banner b;
    std::fflush(stdout);
    std::FILE* capture = std::tmpfile();
    const int saved = ::dup(STDOUT_FILENO);
    if (capture == nullptr || saved < 0) {
      // Never throw before main: without a temporary file the banner is
      // printed, and recorded as unknown.
      if (capture != nullptr) std::fclose(capture);
      if (saved >= 0) ::close(saved);
      cpSpaceFree(cpSpaceNew());
      b.text = "(not captured: no temporary file)";
      b.printed = true;
      return b;
    }
    ::dup2(::fileno(capture), STDOUT_FILENO);
    cpSpaceFree(cpSpaceNew());
    std::fflush(stdout);
    ::dup2(saved, STDOUT_FILENO);
    ::close(saved);
    std::rewind(capture);
    char buffer[512];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, capture)) > 0) b.text.append(buffer, n);
    std::fclose(capture);
    b.printed = !b.text.empty();
    return b;
  }();
  return banner;
}

[[maybe_unused]] const bool kBannerCapturedAtStartUp = first_space_banner().printed;

// Trap (float builds, docs/engine-traps.md): Chipmunk reports neither
// its precision nor its build. A moment sent through the library,
// cpMomentForCircle(1, 0, 1, (0, 1e-5)) = 0.5 + 1e-10, comes back exact only
// from a double build (a float one rounds it to 0.5, and its cpVect would
// not even share this ABI).
bool library_computes_in_double() {
  return cpMomentForCircle(1.0, 0.0, 1.0, cpv(0.0, 1e-5)) == 0.5 + 1e-10;
}

// Settings of a run that change its result, read from the space and the
// joints Chipmunk made (its defaults) unless an option sets them.
struct Settings {
  int iterations = 0;
  double error_bias = 0.0;  // the fraction of a joint's error left after 1 s
  double max_bias = 0.0;    // the largest correction speed, m/s
};

struct SpaceDeleter {
  void operator()(cpSpace* s) const { cpSpaceFree(s); }
};
struct BodyDeleter {
  void operator()(cpBody* b) const { cpBodyFree(b); }
};
struct ConstraintDeleter {
  void operator()(cpConstraint* c) const { cpConstraintFree(c); }
};

// The corrected variant removes each joint's whole error at the next step
// (error bias 0: a bias of 1 - 0^dt = 1 of the error per step), as ODE's
// erp = 1 does, where Chipmunk's default corrects only a small part of it
// per step (README, Variants).
bool is_corrected(const Variant& v) { return v.name == "corrected"; }

class ChipmunkSimulation final : public Simulation {
 public:
  ChipmunkSimulation(const Scenario& s, const Variant& variant, double dt,
                     const EngineOptions& options)
      : p_(s.parameters),
        dt_(dt),
        damped_or_forced_(is_damped(s.parameters) || is_forced(s.parameters)),
        space_(cpSpaceNew()) {
    if (!space_) throw std::runtime_error("Chipmunk: could not create a space");
    cpSpace* space = space_.get();
    read_settings(variant, options);
    cpSpaceSetIterations(space, settings_.iterations);
    cpSpaceSetGravity(space, cpv(0.0, -p_.g));
    // Trap (space damping is a fraction kept, README): Chipmunk's damping is
    // the fraction of every body's velocity kept per second (v *= damping^dt
    // at each step): off is 1, not 0 (0 would stop every body at once). 1
    // is its default, set again here.
    cpSpaceSetDamping(space, 1.0);
    // Trap (sleeping, README): a sleeping body skips its velocity update,
    // where the spring and the forcing are applied, so it would never wake.
    // Sleeping is off by default (threshold infinite), set again here.
    cpSpaceSetSleepTimeThreshold(space, std::numeric_limits<double>::infinity());
    cpSpaceSetIdleSpeedThreshold(space, 0.0);
    // No shapes: nothing collides.

    // The pendulum: the bob's body, its centre of gravity at its origin, the
    // bob's centre; the rod is massless. Trap (inertia, docs/adding-an-
    // engine.md): Chipmunk's moment is about the centre of gravity, so the
    // bob's own 2/5 m1 r^2 (a sphere: cpMomentForCircle would give a disc's
    // 1/2 m1 r^2); the pivot joint adds m1 L^2. At angle 0 it hangs straight
    // down, the pivot L above its centre.
    pendulum_.reset(cpBodyNew(p_.m1, bob_inertia_cm(p_)));
    cart_.reset(cpBodyNew(p_.m2, std::numeric_limits<double>::infinity()));
    for (cpBody* b : {pendulum_.get(), cart_.get()}) {
      cpSpaceAddBody(space, b);
      cpBodySetUserData(b, this);
    }
    // Trap (forces set before the step are explicit Euler here, README):
    // the spring, damping and forcing inside the velocity updates.
    cpBodySetVelocityUpdateFunc(pendulum_.get(), &pendulum_velocity);
    cpBodySetVelocityUpdateFunc(cart_.get(), &cart_velocity);
    // The cart: a point on its rail; its moment is infinite (it cannot
    // turn: nothing turns it, and the groove allows it).
    make_joints();
    check_geometry();
    set_state(s.initial_state());
  }

  ChipmunkSimulation(const ChipmunkSimulation&) = delete;
  ChipmunkSimulation& operator=(const ChipmunkSimulation&) = delete;

  ~ChipmunkSimulation() override {
    // The space first (it wakes its bodies when freed), then its joints and
    // bodies (member order would free them first).
    cpSpace* space = space_.get();
    for (auto* c : {pivot_.get(), groove_.get()}) {
      if (c != nullptr) cpSpaceRemoveConstraint(space, c);
    }
    for (cpBody* b : {pendulum_.get(), cart_.get()}) cpSpaceRemoveBody(space, b);
    space_.reset();
  }

  void set_state(const State& state) override {
    const PlanarState s = planar_state(state);
    steps_ = 0;
    stopped_ = !(sane(s.theta) && sane(s.x) && sane(s.thetadot) && sane(s.xdot));
    if (stopped_) return;  // Trap (diverging bodies abort the process, README)
    // The bob turned by theta about the pivot (Chipmunk's angles are
    // counter-clockwise, the +theta sense: Trap (sign, docs/adding-an-
    // engine.md)): its centre at (L sin theta, -L cos theta), its velocity
    // thetadot x r = thetadot L (cos theta, sin theta), its spin thetadot.
    const double st = std::sin(s.theta);
    const double ct = std::cos(s.theta);
    cpBodySetAngle(pendulum_.get(), s.theta);
    cpBodySetPosition(pendulum_.get(), cpv(p_.L * st, -p_.L * ct));
    cpBodySetVelocity(pendulum_.get(), cpv(s.thetadot * p_.L * ct, s.thetadot * p_.L * st));
    cpBodySetAngularVelocity(pendulum_.get(), s.thetadot);
    cpBodySetAngle(cart_.get(), 0.0);
    cpBodySetPosition(cart_.get(), cpv(s.x, -p_.a));
    cpBodySetVelocity(cart_.get(), cpv(s.xdot, 0.0));
    cpBodySetAngularVelocity(cart_.get(), 0.0);
    for (cpBody* b : {pendulum_.get(), cart_.get()}) {
      cpBodySetForce(b, cpvzero);
      cpBodySetTorque(b, 0.0);
    }
    // Trap (warm-started joints remember impulses, README): each joint keeps
    // the impulse it applied last step and applies it again at the start of
    // the next (scaled by dt / the previous dt). Across set_state that
    // impulse belongs to another state: the joints are made anew, with no
    // impulse, as in a new simulation.
    make_joints();
    max_spin_mismatch_ = 0.0;
    state_.theta = s.theta;  // the branch read_state() unwraps theta onto
    read_state();
  }

  void step() override {
    if (stopped_ || !bodies_sane()) {
      stopped_ = true;  // Trap (diverging bodies abort the process, README)
      return;
    }
    kick_time_ = static_cast<double>(steps_ + 1) * dt_;
    cpSpaceStep(space_.get(), dt_);
    ++steps_;
  }

  // Read from the bodies when asked, not in step(), so that the step is
  // Chipmunk's and nothing more.
  State state() const override {
    if (stopped_) return diverged_state(2);
    read_state();
    max_spin_mismatch_ = std::max(max_spin_mismatch_, std::abs(spin_mismatch()));
    return state_;
  }

  // cpSpaceStep n times: the spring, damping and forcing are in the bodies'
  // velocity updates, part of Chipmunk's step as a Chipmunk user would set
  // them (the forcing's time counted on from the last step()).
  void engine_steps(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) {
      kick_time_ = static_cast<double>(steps_ + i + 1) * dt_;
      cpSpaceStep(space_.get(), dt_);
    }
  }

  // Trap (time, docs/engine-traps.md): multiplied, not accumulated.
  double time() const override { return static_cast<double>(steps_) * dt_; }

  // The pivot and the groove hold only as well as the error bias pulls the
  // bodies back: the bob's distance from the pivot minus L, the cart's from
  // its rail.
  std::optional<ConstraintDrift> constraint_drift() const override {
    const cpVect b = cpBodyGetPosition(pendulum_.get());
    const cpVect c = cpBodyGetPosition(cart_.get());
    return ConstraintDrift{std::hypot(b.x, b.y) - p_.L, std::abs(c.y + p_.a)};
  }

  std::vector<std::pair<std::string, double>> statistics() const override {
    // Chipmunk counts nothing; one cpSpaceStep is one velocity update of
    // each body, one evaluation of the forces.
    return {{"thetadot_spin_mismatch_max_abs", max_spin_mismatch_},
            {"dynamics_evaluations", static_cast<double>(steps_)}};
  }

  const Settings& settings() const { return settings_; }
  const cpSpace* space() const { return space_.get(); }
  const cpConstraint* pivot() const { return pivot_.get(); }

 private:
  // Options default to what Chipmunk itself sets: the space's iterations
  // (10) and each joint's error bias ((1 - 0.1)^60: a joint left with 0.18 %
  // of its error after 1 s) and max bias (infinite), read from the objects
  // Chipmunk made.
  void read_settings(const Variant& variant, const EngineOptions& options) {
    const std::string name = fmt::format("chipmunk:{}", variant.name);
    settings_.iterations = static_cast<int>(integer_option(
        name, options, "iterations", cpSpaceGetIterations(space_.get()), 1, 1'000'000));
    const std::unique_ptr<cpConstraint, ConstraintDeleter> probe(cpPivotJointNew(
        cpSpaceGetStaticBody(space_.get()), cpSpaceGetStaticBody(space_.get()), cpvzero));
    settings_.error_bias = number_option(
        name, options, "error_bias",
        is_corrected(variant) ? 0.0 : cpConstraintGetErrorBias(probe.get()), 0.0, 1.0);
    settings_.max_bias = cpConstraintGetMaxBias(probe.get());
  }

  // The pivot at the origin, the pendulum's point L above its centre (in its
  // own frame); the groove along y = -a, holding the cart's centre. Made at
  // build and again at every set_state (warm starting), and added to the
  // space in the same order each time.
  void make_joints() {
    cpSpace* space = space_.get();
    for (auto* c : {pivot_.get(), groove_.get()}) {
      if (c != nullptr) cpSpaceRemoveConstraint(space, c);
    }
    cpBody* ground = cpSpaceGetStaticBody(space);
    pivot_.reset(cpPivotJointNew2(ground, pendulum_.get(), cpvzero, cpv(0.0, p_.L)));
    groove_.reset(cpGrooveJointNew(ground, cart_.get(), cpv(-kRailHalfLength, -p_.a),
                                   cpv(kRailHalfLength, -p_.a), cpvzero));
    for (cpConstraint* c : {pivot_.get(), groove_.get()}) {
      // Trap (error bias and max bias, README): the joints' position
      // correction, a bias velocity of (1 - error_bias^dt) of the error per
      // step, uncapped.
      cpConstraintSetErrorBias(c, settings_.error_bias);
      cpConstraintSetMaxBias(c, settings_.max_bias);
      cpConstraintSetCollideBodies(c, cpFalse);
      cpSpaceAddConstraint(space, c);
    }
  }

  bool bodies_sane() const {
    for (const cpBody* b : {pendulum_.get(), cart_.get()}) {
      if (!sane(cpBodyGetPosition(b)) || !sane(cpBodyGetVelocity(b)) || !sane(cpBodyGetAngle(b)) ||
          !sane(cpBodyGetAngularVelocity(b))) {
        return false;
      }
    }
    return true;
  }

  // The spring's elongation e = x - P_x, P the pendulum's point at a from
  // the pivot (L - a above the bob's centre in its own frame), taken on the
  // bodies as they are.
  cpVect spring_point() const { return cpBodyLocalToWorld(pendulum_.get(), cpv(0.0, p_.L - p_.a)); }
  double elongation(cpVect point) const { return cpBodyGetPosition(cart_.get()).x - point.x; }

  // Trap (forces set before the step are explicit Euler here, README):
  // cpSpaceStep moves every body by its velocity first, then updates the
  // velocities from the forces: a force set before the step (from the old
  // positions) makes the spring explicit Euler (its energy grows). Applied
  // here, in the velocity update, it is the force of the positions just
  // moved: positions-first symplectic Euler.
  // The spring +k e along x at P on the pendulum; the damping of the spin
  // the step started with (explicit), -c_theta w; the torque T0 sin(Omega
  // t) at the time of the new positions (core's
  // semi_implicit_euler_positions_first_step). Then Chipmunk's own update,
  // which adds gravity, applies the space's damping (1) and clears the
  // forces.
  static void pendulum_velocity(cpBody* body, cpVect gravity, cpFloat damping, cpFloat dt) {
    const auto& sim = *static_cast<const ChipmunkSimulation*>(cpBodyGetUserData(body));
    const cpVect point = sim.spring_point();
    cpBodyApplyForceAtWorldPoint(body, cpv(sim.p_.k * sim.elongation(point), 0.0), point);
    if (sim.damped_or_forced_) {
      const double torque =
          forcing(sim.p_, sim.kick_time_).theta - sim.p_.c_theta * cpBodyGetAngularVelocity(body);
      cpBodySetTorque(body, cpBodyGetTorque(body) + torque);
    }
    cpBodyUpdateVelocity(body, gravity, damping, dt);
  }

  // The cart: -k e along x, -c_x xdot of the step's starting velocity and
  // F0 sin(Omega t) at the new positions' time.
  static void cart_velocity(cpBody* body, cpVect gravity, cpFloat damping, cpFloat dt) {
    const auto& sim = *static_cast<const ChipmunkSimulation*>(cpBodyGetUserData(body));
    double force = -sim.p_.k * sim.elongation(sim.spring_point());
    if (sim.damped_or_forced_) {
      force += forcing(sim.p_, sim.kick_time_).x - sim.p_.c_x * cpBodyGetVelocity(body).x;
    }
    cpBodySetForce(body, cpv(force, 0.0));
    cpBodyUpdateVelocity(body, gravity, damping, dt);
  }

  // Trap (thetadot from the orbit, ODE's README): theta and its rate from
  // the bob's centre in Chipmunk's (x, y), y up; the body's own spin is
  // compared in spin_mismatch().
  void read_state() const {
    const cpVect b = cpBodyGetPosition(pendulum_.get());
    const cpVect v = cpBodyGetVelocity(pendulum_.get());
    read_pendulum(b.x, b.y, v.x, v.y, state_);
    state_.x = cpBodyGetPosition(cart_.get()).x;
    state_.xdot = cpBodyGetVelocity(cart_.get()).x;
  }

  double spin_mismatch() const {
    return cpBodyGetAngularVelocity(pendulum_.get()) - state_.thetadot;
  }

  // Trap (sign, docs/engine-traps.md): on a test pose the bob's centre
  // is at (L sin theta, -L cos theta), the spring's point at (a sin theta,
  // -a cos theta), the pendulum's pivot point at the origin, the cart at
  // (x, -a), and the state reads back.
  void check_geometry() {
    const PlanarState test{0.3, 0.05, 0.7, -0.2};
    set_state(test);
    const cpVect b = cpBodyGetPosition(pendulum_.get());
    const cpVect pt = spring_point();
    const cpVect pivot = cpBodyLocalToWorld(pendulum_.get(), cpv(0.0, p_.L));
    const cpVect c = cpBodyGetPosition(cart_.get());
    const PlanarState q = state();
    const double tol = 1e-12 * (1.0 + p_.L);
    const double st = std::sin(test.theta);
    const double ct = std::cos(test.theta);
    const bool ok = std::abs(b.x - p_.L * st) < tol && std::abs(b.y + p_.L * ct) < tol &&
                    std::abs(pt.x - p_.a * st) < tol && std::abs(pt.y + p_.a * ct) < tol &&
                    std::hypot(pivot.x, pivot.y) < tol && std::abs(c.x - test.x) < tol &&
                    std::abs(c.y + p_.a) < tol && std::abs(q.theta - test.theta) < 1e-12 &&
                    std::abs(q.x - test.x) < 1e-12 &&
                    std::abs(q.thetadot - test.thetadot) < 1e-12 &&
                    std::abs(q.xdot - test.xdot) < 1e-12 && std::abs(spin_mismatch()) < 1e-12;
    if (!ok) {
      throw sign_convention_error(
          "Chipmunk adapter", test.theta, test.x,
          fmt::format(
              "the bob is at ({}, {}), the spring's point at ({}, {}), the cart at ({}, {})", b.x,
              b.y, pt.x, pt.y, c.x, c.y));
    }
  }

  Parameters p_;
  double dt_;
  bool damped_or_forced_;
  Settings settings_;
  std::unique_ptr<cpSpace, SpaceDeleter> space_;
  std::unique_ptr<cpBody, BodyDeleter> pendulum_;
  std::unique_ptr<cpBody, BodyDeleter> cart_;
  std::unique_ptr<cpConstraint, ConstraintDeleter> pivot_;
  std::unique_ptr<cpConstraint, ConstraintDeleter> groove_;
  double kick_time_ = 0.0;  // the forcing's time in the velocity updates: the step's end
  std::int64_t steps_ = 0;
  bool stopped_ = false;  // a state Chipmunk must not be given: reads back NaN
  mutable double max_spin_mismatch_ = 0.0;
  mutable PlanarState state_;
};

std::string version() { return cpVersionString; }

BuildResult build(const Scenario& s, const Variant& variant, double dt,
                  const EngineOptions& options) {
  const std::string name = fmt::format("chipmunk:{}", variant.name);
  check_engine_options(name, options, variant.options);
  // The spherical system (README, "Ball joint"): refused, in one line.
  if (s.parameters.joint == Joint::kBall) {
    return {nullptr,
            "Chipmunk is a 2D engine: it has no ball joint and no motion out of the x-z plane "
            "(phi), so it cannot build the spherical system",
            {}};
  }
  // Trap (zero inertia, docs/engine-traps.md): Chipmunk's velocity
  // update asserts a positive moment about the body's centre of gravity,
  // and Debian's debug build aborts the process on it. The bob is the
  // pendulum's body, so a point mass has none: refused (building the
  // pendulum about its pivot instead would be another formulation).
  if (std::string why = zero_inertia_refusal(
          s,
          "Chipmunk aborts the process on a body without a moment about its centre of gravity "
          "('Body's mass and moment must be positive to simulate')");
      !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  const Banner& banner = first_space_banner();
  if (!library_computes_in_double()) {
    throw std::runtime_error(
        "Chipmunk adapter: the Chipmunk library linked computes in single precision, but its "
        "headers here say cpFloat is double");
  }
  auto sim = std::make_unique<ChipmunkSimulation>(s, variant, dt, options);
  const Settings& set = sim->settings();
  const cpSpace* space = sim->space();
  EngineInfo info = {
      {"engine_version", version()},
      {"precision", fmt::format("double (cpFloat, {} bytes; the library's arithmetic checked)",
                                sizeof(cpFloat))},
      {"build", banner.printed ? "debug (assertions abort the process; its start-up banner "
                                 "captured, not shown)"
                               : "release (no start-up banner)"},
      {"integrator", "cpSpaceStep: positions from the starting velocities, then velocities"},
      {"timestep", fmt::format("{}", dt)},
      {"iterations", fmt::format("{}", cpSpaceGetIterations(space))},
      {"error_bias", fmt::format("{}", cpConstraintGetErrorBias(sim->pivot()))},
      {"max_bias", fmt::format("{}", cpConstraintGetMaxBias(sim->pivot()))},
      {"bias_per_step", fmt::format("{}", 1.0 - std::pow(set.error_bias, dt))},
      {"spring",
       "in each body's velocity update (cpBodySetVelocityUpdateFunc), from the "
       "positions the step has just moved"},
      {"damping", fmt::format("{} (space damping, fraction of velocity kept per second: off)",
                              cpSpaceGetDamping(space))},
      {"sleep_time_threshold",
       fmt::format("{} (sleeping off)", cpSpaceGetSleepTimeThreshold(space))},
      {"cart", "infinite moment, on a groove joint along the rail"},
      {"collision", "none (no shapes)"},
  };
  if (is_damped(s.parameters) || is_forced(s.parameters)) {
    info.emplace_back("joint_damping_and_forcing",
                      "in the velocity updates: damping of the step's starting velocities "
                      "(explicit), forcing at the step's end (the new positions' time)");
  }
  info.emplace_back("dynamics_evaluations",
                    "cpSpaceStep calls, counted by the adapter; each one velocity update");
  return {std::move(sim), "", std::move(info)};
}

constexpr OptionSpec kOptions[] = {{"iterations", 1.0, 1'000'000.0, true},
                                   {"error_bias", 0.0, 1.0, false}};

constexpr Variant kVariants[] = {
    {
        .name = "step",
        .description =
            "cpSpaceStep at Chipmunk's defaults (10 iterations, error bias 0.9^60 per s)",
        .order = 1,
        .scheme = Scheme::kSemiImplicitEulerPositionsFirst,
        .damping = DampingScheme::kExplicit,
        .options = kOptions,
        // Trap (error bias per second, README): the default error bias corrects
        // only a small part of each step's drift off the circle, so the bob
        // rides outside it by a drift proportional to dt, which the tolerance
        // allows; the iterations do not matter, since each joint acts on its
        // own body and one iteration solves it.
        .checks = {.scheme_tolerance = 1e-5},
    },
    {
        .name = "corrected",
        .description =
            "cpSpaceStep with each joint's error corrected in full every step (error bias 0)",
        .order = 1,
        .scheme = Scheme::kSemiImplicitEulerPositionsFirst,
        .damping = DampingScheme::kExplicit,
        .options = kOptions,
        // Corrected in full, the drift left is of second order in dt.
        .checks = {.scheme_tolerance = 1e-6},
    },
};

}  // namespace

const Engine& engine() {
  static const Engine kEngine{
      .name = "chipmunk",
      .description =
          "Chipmunk 7.0.3 (double): two bodies in the plane, a pivot and a groove "
          "joint, sequential impulses",
      .variants = kVariants,
      .build = &build,
      .version = &version,
  };
  return kEngine;
}

}  // namespace modalbench::engines::chipmunk
