// The ODE adapter: the pendulum and the cart as two rigid bodies in maximal
// coordinates, held by a hinge and a slider to the static environment; the
// spring as forces at its attachment points, added before every step.
#include "engines/ode/ode_adapter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <ode/ode.h>

#include "core/error.h"
#include "core/spherical.h"
#include "engines/geometry_check.h"
#include "engines/maximal_coordinates.h"

namespace modalbench::engines::ode {

namespace {

// Trap (float builds, docs/engine-traps.md): the headers this adapter is
// compiled against must be double precision; the library it is linked with is
// checked at build() (dCheckConfiguration).
static_assert(sizeof(dReal) == 8, "modalbench needs ODE's double-precision headers (dDOUBLE)");

// The cart's body sits at x + kCartOffset on the rail. Zero: the cart's x is
// its body's x. Kept named so that reading x back is explicit.
constexpr double kCartOffset = 0.0;

// The cart's box, for its inertia only: the slider removes every rotation,
// so any positive inertia gives the same motion.
constexpr double kCartSide = 0.1;  // m

// Trap (threading, README): ODE's process-wide and per-thread set-up. dInitODE2
// may be called once per process (again only after dCloseODE, which is never
// called here); dAllocateODEDataForThread is required in every thread that
// calls ODE, and runs may build and step in parallel threads. Called by
// build(), set_state() and step(): after a thread's first call it is one
// thread-local test. With dInitODE2(0), ODE frees a thread's data itself when
// the thread exits.
void prepare_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (dInitODE2(0) == 0) throw std::runtime_error("ODE: dInitODE2 failed");
  });
  thread_local bool allocated = false;
  if (!allocated) {
    if (dAllocateODEDataForThread(dAllocateFlagBasicData) == 0) {
      throw std::runtime_error("ODE: dAllocateODEDataForThread failed");
    }
    allocated = true;
  }
}

// Trap (QuickStep's random generator, README): dWorldQuickStep shuffles its
// constraint rows with ODE's one global random generator (dRand), a plain
// variable shared by every world in the process. Each quickstep simulation
// keeps its own generator state: under this mutex it loads it (dRandSetSeed),
// steps, and saves it back (dRandGetSeed). A run is then bit-identical for its
// seed whatever else runs in parallel threads, at the price of QuickStep steps
// of different runs never overlapping in time.
std::mutex& random_generator_mutex() {
  static std::mutex mutex;
  return mutex;
}

bool is_quickstep(const Variant& v) { return v.name == "quickstep"; }

// Settings of a run that change its result.
struct Settings {
  double erp = 0.0;
  double cfm = 0.0;
  int iterations = 0;      // QuickStep only
  unsigned long seed = 0;  // QuickStep only
};

struct ThreadingDeleter {
  void operator()(dxThreadingImplementation* t) const { dThreadingFreeImplementation(t); }
};

struct WorldDeleter {
  // Destroys the world with its bodies and joints.
  void operator()(dxWorld* w) const { dWorldDestroy(w); }
};

class OdeSimulation final : public Simulation {
 public:
  OdeSimulation(const Scenario& s, const Variant& variant, double dt, const EngineOptions& options)
      : p_(s.parameters),
        dt_(dt),
        damped_or_forced_(is_damped(s.parameters) || is_forced(s.parameters)),
        quickstep_(is_quickstep(variant)),
        ball_(s.parameters.joint == Joint::kBall),
        threading_(dThreadingAllocateSelfThreadedImplementation()),
        world_(dWorldCreate()) {
    if (!threading_ || !world_) throw std::runtime_error("ODE: could not create a world");
    dWorldID w = world_.get();
    // Trap (threading, README): a world without a threading implementation of
    // its own steps through ODE's one built-in default, shared by every world
    // in the process: worlds stepped in parallel threads then corrupt its job
    // list and ODE aborts ("assertion current_job->m_prev_job_next_ptr == NULL
    // failed in ReleaseAJob()"). Each world gets its own single-threaded
    // implementation, freed after the world (member order).
    dWorldSetStepThreadingImplementation(w, dThreadingImplementationGetFunctions(threading_.get()),
                                         threading_.get());
    read_settings(variant, options);

    dWorldSetGravity(w, 0.0, 0.0, -p_.g);
    // Trap (defaults said explicitly, README): ODE's defaults, said
    // explicitly: no damping (ODE's linear and angular damping default to 0),
    // no auto-disable (a resting body would freeze).
    dWorldSetLinearDamping(w, 0.0);
    dWorldSetAngularDamping(w, 0.0);
    dWorldSetAutoDisableFlag(w, 0);
    dWorldSetERP(w, settings_.erp);
    dWorldSetCFM(w, settings_.cfm);
    if (quickstep_) dWorldSetQuickStepNumIterations(w, settings_.iterations);
    // No collision geometry and no space: nothing here collides.

    // The pendulum: one body whose position is its centre of mass, the bob's
    // centre (ODE bodies carry the centre of mass at the body's position); the
    // rod is massless. Trap (inertia, docs/engine-traps.md):
    // dMassSetSphereTotal gives the inertia about the bob's own centre,
    // 2/5 m1 r^2; ODE's hinge adds m1 L^2 through the joint. Built hanging
    // straight down (theta = 0), the pose the hinge's own angle counts
    // from (Trap (hinge angle from the attach pose, README)).
    pendulum_ = dBodyCreate(w);
    dMass bob;
    dMassSetSphereTotal(&bob, p_.m1, p_.bob_radius);
    dBodySetMass(pendulum_, &bob);
    dBodySetPosition(pendulum_, 0.0, 0.0, -p_.L);
    configure_body(pendulum_);
    if (ball_) {
      // The spherical system (README, "Ball joint"): ODE's own ball joint,
      // three rows holding the bob's pivot point at the pivot, no axis.
      ball_joint_ = dJointCreateBall(w, nullptr);
      dJointAttach(ball_joint_, pendulum_, nullptr);  // to the static environment
      dJointSetBallAnchor(ball_joint_, 0.0, 0.0, 0.0);
    } else {
      hinge_ = dJointCreateHinge(w, nullptr);
      dJointAttach(hinge_, pendulum_, nullptr);  // to the static environment
      dJointSetHingeAnchor(hinge_, 0.0, 0.0, 0.0);
      // Trap (sign, docs/engine-traps.md): a hinge about +y swings the bob
      // towards -x; about -y, positive theta swings it towards +x.
      // check_geometry() verifies it.
      dJointSetHingeAxis(hinge_, 0.0, -1.0, 0.0);
    }

    // The cart on its rail at z = -a, along x; built at x = 0, where the
    // slider's position is 0.
    cart_ = dBodyCreate(w);
    dMass cart;
    dMassSetBoxTotal(&cart, p_.m2, kCartSide, kCartSide, kCartSide);
    dBodySetMass(cart_, &cart);
    dBodySetPosition(cart_, kCartOffset, 0.0, -p_.a);
    configure_body(cart_);
    slider_ = dJointCreateSlider(w, nullptr);
    dJointAttach(slider_, cart_, nullptr);
    dJointSetSliderAxis(slider_, 1.0, 0.0, 0.0);

    if (ball_) {
      check_ball_geometry();
    } else {
      check_geometry();
    }
    set_state(s.initial_state());
  }

  void set_state(const State& state) override {
    prepare_thread();
    if (ball_) {
      set_ball_state(state);
      restart_clock();
      return;
    }
    const PlanarState s = planar_state(state);
    // The pendulum turned by theta about the hinge axis (0, -1, 0) about the
    // pivot: its centre at (L sin theta, 0, -L cos theta), its angular
    // velocity thetadot about (0, -1, 0), i.e. omega_y = -thetadot, and its
    // centre's velocity omega x r = thetadot L (cos theta, 0, sin theta).
    const double st = std::sin(s.theta);
    const double ct = std::cos(s.theta);
    dBodySetPosition(pendulum_, p_.L * st, 0.0, -p_.L * ct);
    dMatrix3 r;
    dRFromAxisAndAngle(r, 0.0, -1.0, 0.0, s.theta);
    dBodySetRotation(pendulum_, r);
    dBodySetLinearVel(pendulum_, s.thetadot * p_.L * ct, 0.0, s.thetadot * p_.L * st);
    dBodySetAngularVel(pendulum_, 0.0, -s.thetadot, 0.0);
    dBodySetPosition(cart_, s.x + kCartOffset, 0.0, -p_.a);
    dRSetIdentity(r);
    dBodySetRotation(cart_, r);
    dBodySetLinearVel(cart_, s.xdot, 0.0, 0.0);
    dBodySetAngularVel(cart_, 0.0, 0.0, 0.0);
    // No force left over from before (ODE zeroes them at each step anyway).
    for (dBodyID b : {pendulum_, cart_}) {
      dBodySetForce(b, 0.0, 0.0, 0.0);
      dBodySetTorque(b, 0.0, 0.0, 0.0);
    }
    restart_clock();
    state_.theta = s.theta;  // the branch read_state() unwraps theta onto
    read_state();
  }

  // The seed and the step count back to their start.
  void restart_clock() {
    // Trap (QuickStep's random generator, README): without a fixed seed
    // QuickStep differs from run to run. The seed restarts with the state; see
    // random_generator_mutex().
    if (quickstep_) {
      const std::lock_guard<std::mutex> lock(random_generator_mutex());
      dRandSetSeed(settings_.seed);
      random_state_ = dRandGetSeed();
    }
    // Trap (time, docs/engine-traps.md): ODE keeps no time of its own:
    // steps are counted and time is steps * dt.
    steps_ = 0;
    max_spin_mismatch_ = 0.0;
    max_spin_ = 0.0;
  }

  void step() override {
    prepare_thread();
    if (quickstep_) {
      const std::lock_guard<std::mutex> lock(random_generator_mutex());
      dRandSetSeed(random_state_);
      spring_and_step(time());
      random_state_ = dRandGetSeed();
    } else {
      spring_and_step(time());
    }
    ++steps_;
  }

  // Read from the bodies when asked, not in step(), so that the step is ODE's
  // and nothing more. The spin mismatch is tracked over the states read
  // (run() reads every step).
  State state() const override {
    if (ball_) {
      read_ball_state();
      max_spin_ = std::max(max_spin_, std::abs(spin()));
      return ball_state_;
    }
    read_state();
    max_spin_mismatch_ = std::max(max_spin_mismatch_, std::abs(spin_mismatch()));
    return state_;
  }

  // ODE's stepper with the spring, damping and forcing forces alone (the
  // forcing's time counted on from the last step() or set_state()); QuickStep
  // draws from the global generator unseeded, as a direct user of ODE would
  // leave it.
  void engine_steps(std::int64_t n) override {
    prepare_thread();
    for (std::int64_t i = 0; i < n; ++i) spring_and_step(static_cast<double>(steps_ + i) * dt_);
  }

  // Multiplied, not accumulated: no round-off grows with the step count.
  double time() const override { return static_cast<double>(steps_) * dt_; }

  // The hinge and the slider hold only as well as ODE's solver and its ERP
  // correction make them: the bob's distance from the pivot (the anchor, at
  // the origin) minus L, and the cart's distance from its rail.
  std::optional<ConstraintDrift> constraint_drift() const override {
    const dReal* b = dBodyGetPosition(pendulum_);
    const dReal* c = dBodyGetPosition(cart_);
    return ConstraintDrift{std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]) - p_.L,
                           std::hypot(c[1], c[2] + p_.a)};
  }

  // The bob's angular velocity about the rod, omega . u, as ODE holds it.
  double spin() const override {
    if (!ball_) return 0.0;
    return spin_about(dBodyGetPosition(pendulum_), dBodyGetAngularVel(pendulum_));
  }

  std::vector<std::pair<std::string, double>> statistics() const override {
    // Trap (counting evaluations, README): ODE counts nothing of its own;
    // each step is one call of its stepper, one solve of the constrained
    // dynamics, counted here.
    if (ball_) {
      return {{"spin_max_abs", max_spin_}, {"dynamics_evaluations", static_cast<double>(steps_)}};
    }
    return {{"thetadot_spin_mismatch_max_abs", max_spin_mismatch_},
            {"dynamics_evaluations", static_cast<double>(steps_)}};
  }

  const Settings& settings() const { return settings_; }
  dWorldID world() const { return world_.get(); }

 private:
  // Every body: no damping (ODE's default, inherited from the world at
  // creation, set again here) and never disabled.
  static void configure_body(dBodyID b) {
    dBodySetLinearDamping(b, 0.0);
    dBodySetAngularDamping(b, 0.0);
    dBodySetAutoDisableFlag(b, 0);
  }

  // ERP and CFM default to the world's own (ODE's defaults: 0.2 and 1e-10 in
  // double precision), read from it rather than written here; QuickStep's
  // iteration count likewise (20). Each can be set per run.
  void read_settings(const Variant& variant, const EngineOptions& options) {
    const std::string name = fmt::format("ode:{}", variant.name);
    dWorldID w = world_.get();
    settings_.erp = number_option(name, options, "erp", dWorldGetERP(w), 0.0, 1.0);
    settings_.cfm = number_option(name, options, "cfm", dWorldGetCFM(w), 0.0, 1.0);
    if (quickstep_) {
      settings_.iterations = static_cast<int>(integer_option(
          name, options, "iterations", dWorldGetQuickStepNumIterations(w), 1, 1'000'000));
      settings_.seed =
          static_cast<unsigned long>(integer_option(name, options, "seed", 0, 0, 4'294'967'295));
    }
  }

  // The spring (docs/model.md): horizontal, elongation e = x - a sin(theta); -k e
  // along x on the cart, +k e along x on the pendulum at P, the rod's point
  // at a from the pivot (taken on the body as it is, at L - a above its
  // centre in its own frame). ODE has no spring element, and its steppers
  // are first order: the force is computed from the state at the start of
  // the step and held through it, the way ODE users apply springs.
  // Trap (forces consumed by the step, README): ODE consumes and zeroes the
  // forces added with dBodyAddForce* at each step, so they are added afresh
  // before every step, never accumulated.
  void add_spring_forces() {
    dVector3 attachment;
    dBodyGetRelPointPos(pendulum_, 0.0, 0.0, p_.L - p_.a, attachment);
    const double x = dBodyGetPosition(cart_)[0] - kCartOffset;
    const double force = p_.k * (x - attachment[0]);
    dBodyAddForce(cart_, -force, 0.0, 0.0);
    dBodyAddForceAtPos(pendulum_, force, 0.0, 0.0, attachment[0], attachment[1], attachment[2]);
  }

  // The damping and the forcing (docs/model.md): ODE has no joint damper and
  // no time-dependent force, so the generalised forces -c_theta thetadot +
  // T0 sin(Omega t) on the hinge and -c_x xdot + F0 sin(Omega t) on the
  // slider are added as a joint torque and a joint force, from the joints'
  // own rates at the start of the step and from the step's starting time t,
  // and held through the step like the spring: explicit damping (Variant::
  // damping). Trap (sign, docs/engine-traps.md): dJointAddHingeTorque
  // turns body 1 (the pendulum) about the hinge's axis, (0, -1, 0), which is
  // the +theta sense, and dJointAddSliderForce pushes body 1 (the cart)
  // along the slider's axis, +x; the hinge's and the slider's rates are
  // thetadot and xdot (check_geometry() verifies both). Trap (forces
  // consumed by the step, README): added afresh before every step. Not
  // called for a system with neither, so that its step is ODE's own alone.
  void add_damping_and_forcing(double t) {
    const Accelerations f = forcing(p_, t);
    if (ball_) {
      add_ball_damping_and_forcing(f.x);
      return;
    }
    dJointAddHingeTorque(hinge_, f.theta - p_.c_theta * dJointGetHingeAngleRate(hinge_));
    dJointAddSliderForce(slider_, f.x - p_.c_x * dJointGetSliderPositionRate(slider_));
  }

  // One step of the world from time t with the spring, the damping and the
  // forcing.
  void spring_and_step(double t) {
    add_spring_forces();
    if (damped_or_forced_) add_damping_and_forcing(t);
    const int ok = quickstep_ ? dWorldQuickStep(world_.get(), dt_) : dWorldStep(world_.get(), dt_);
    // ODE returns 0 only when it cannot allocate its working memory.
    if (ok == 0) throw std::runtime_error("ODE: the step could not allocate its working memory");
  }

  // The generalised coordinates from the bodies, in the model's (x, z)
  // plane. Trap (hinge angle from the attach pose, README): theta from the
  // bob's position, not the hinge's own angle. Trap (thetadot from the
  // orbit, README): thetadot the rate of that theta; the body's own spin,
  // which only an exactly held hinge keeps equal to it, is compared in
  // spin_mismatch().
  void read_state() const {
    const dReal* b = dBodyGetPosition(pendulum_);
    const dReal* v = dBodyGetLinearVel(pendulum_);
    read_pendulum(b[0], b[2], v[0], v[2], state_);
    state_.x = dBodyGetPosition(cart_)[0] - kCartOffset;
    state_.xdot = dBodyGetLinearVel(cart_)[0];
  }

  // How far the pendulum's spin, -omega_y about the hinge axis (0, -1, 0),
  // disagrees with the rate of theta. A hinge that holds makes them equal;
  // an unconverged one (QuickStep at its default iterations) lets the light
  // bob spin about its own centre out of step with its swing.
  double spin_mismatch() const { return -dBodyGetAngularVel(pendulum_)[1] - state_.thetadot; }

  // The ball joint's state (the spherical system, README "Ball joint"): the
  // bob's centre at L u(theta, phi) with the velocity L du/dt, its angular
  // velocity u x du/dt (no spin about the rod), its orientation R_y(-theta)
  // R_x(phi), which takes the body's +z (its centre to P and the pivot) to
  // -u and is the hinge's R_y(-theta) at phi = 0; the cart as on the hinge.
  void set_ball_state(const State& state) {
    if (state.dof() != 3) {
      throw std::logic_error(
          fmt::format("ODE adapter: a ball joint's state has 3 coordinates, not {}", state.dof()));
    }
    const double theta = state.q(spherical::kTheta);
    const double phi = state.q(spherical::kPhi);
    const BallPose pose =
        ball_pose(p_.L, theta, phi, state.qdot(spherical::kTheta), state.qdot(spherical::kPhi));
    dBodySetPosition(pendulum_, p_.L * pose.u[0], p_.L * pose.u[1], p_.L * pose.u[2]);
    dMatrix3 swing;
    dMatrix3 tilt;
    dMatrix3 r;
    dRFromAxisAndAngle(swing, 0.0, -1.0, 0.0, theta);
    dRFromAxisAndAngle(tilt, 1.0, 0.0, 0.0, phi);
    dMultiply0_333(r, swing, tilt);
    dBodySetRotation(pendulum_, r);
    dBodySetLinearVel(pendulum_, pose.velocity[0], pose.velocity[1], pose.velocity[2]);
    dBodySetAngularVel(pendulum_, pose.angular_velocity[0], pose.angular_velocity[1],
                       pose.angular_velocity[2]);
    const double x = state.q(spherical::kX);
    dBodySetPosition(cart_, x + kCartOffset, 0.0, -p_.a);
    dRSetIdentity(r);
    dBodySetRotation(cart_, r);
    dBodySetLinearVel(cart_, state.qdot(spherical::kX), 0.0, 0.0);
    dBodySetAngularVel(cart_, 0.0, 0.0, 0.0);
    for (dBodyID b : {pendulum_, cart_}) {
      dBodySetForce(b, 0.0, 0.0, 0.0);
      dBodySetTorque(b, 0.0, 0.0, 0.0);
    }
    ball_state_.q(spherical::kTheta) = theta;  // the branch theta is unwrapped onto
    read_ball_state();
  }

  // (theta, phi) and their rates from the bob's centre and velocity
  // (read_spherical_pendulum), x and xdot from the cart.
  void read_ball_state() const {
    read_spherical_pendulum(dBodyGetPosition(pendulum_), dBodyGetLinearVel(pendulum_), ball_state_);
    ball_state_.q(spherical::kX) = dBodyGetPosition(cart_)[0] - kCartOffset;
    ball_state_.qdot(spherical::kX) = dBodyGetLinearVel(cart_)[0];
  }

  // The ball joint's damper and the cart's (docs/model.md, section 10):
  // ODE's ball joint has no damper, so the torque -c_theta omega on the
  // pendulum, from its angular velocity at the start of the step (the bob's
  // relative to the fixed pivot, all three components), and the slider's
  // force -c_x xdot + F0 sin(Omega t) (`cart_forcing`), held through the
  // step like the spring: explicit damping. T0 is refused at build().
  void add_ball_damping_and_forcing(double cart_forcing) {
    const dReal* w = dBodyGetAngularVel(pendulum_);
    dBodyAddTorque(pendulum_, -p_.c_theta * w[0], -p_.c_theta * w[1], -p_.c_theta * w[2]);
    dJointAddSliderForce(slider_, cart_forcing - p_.c_x * dJointGetSliderPositionRate(slider_));
  }

  // Trap (sign, docs/engine-traps.md), for the ball joint: on a test pose
  // out of the x-z plane, the bob must be at L u(theta, phi), P (the body's
  // point L - a above its centre) at a u, the joint's anchors at the pivot,
  // the pivot point of the body at rest, no spin, and the state must read
  // back. A wrong rotation or velocity fails here, before any run.
  void check_ball_geometry() {
    const State test{0.3, -0.2, 0.05, 0.7, 0.4, -0.2};
    set_state(test);
    const BallPose pose = ball_pose(p_.L, test.q(0), test.q(1), test.qdot(0), test.qdot(1));
    const dReal* b = dBodyGetPosition(pendulum_);
    dVector3 p;
    dBodyGetRelPointPos(pendulum_, 0.0, 0.0, p_.L - p_.a, p);
    dVector3 anchor;
    dVector3 anchor2;
    dJointGetBallAnchor(ball_joint_, anchor);
    dJointGetBallAnchor2(ball_joint_, anchor2);
    dVector3 pivot_velocity;
    dBodyGetPointVel(pendulum_, 0.0, 0.0, 0.0, pivot_velocity);
    const State q = state();
    const double tol = 1e-12 * (1.0 + p_.L);
    bool ok = std::hypot(anchor[0], anchor[1], anchor[2]) < tol &&
              std::hypot(anchor2[0], anchor2[1], anchor2[2]) < tol &&
              std::hypot(pivot_velocity[0], pivot_velocity[1], pivot_velocity[2]) < tol &&
              std::abs(spin()) < 1e-12;
    for (int i = 0; i < 3; ++i) {
      ok = ok && std::abs(b[i] - p_.L * pose.u[i]) < tol && std::abs(p[i] - p_.a * pose.u[i]) < tol;
    }
    for (std::size_t i = 0; i < test.values().size(); ++i) {
      ok = ok && std::abs(q[i] - test[i]) < 1e-12;
    }
    if (!ok) {
      throw sign_convention_error(
          "ODE adapter (ball joint)", test.q(0), test.q(2),
          fmt::format("the bob is at ({}, {}, {}), P at ({}, {}, {}), the spin {} rad/s, the "
                      "state reads back as ({}, {}, {}, {}, {}, {})",
                      b[0], b[1], b[2], p[0], p[1], p[2], spin(), q[0], q[1], q[2], q[3], q[4],
                      q[5]));
    }
  }

  // Trap (sign, docs/engine-traps.md): on a test pose, the bob must be at
  // (L sin theta, 0, -L cos theta) and the joints must measure what the
  // state says: the hinge's angle and rate (counted from the attach pose,
  // theta = 0, about its axis) equal theta and thetadot, its anchor on the
  // pendulum sits at the pivot, and the slider's position and rate equal x
  // and xdot. A wrong axis sign or rotation fails here, before any run.
  void check_geometry() {
    const PlanarState test{0.3, 0.05, 0.7, -0.2};
    set_state(test);
    const dReal* b = dBodyGetPosition(pendulum_);
    dVector3 anchor;
    dJointGetHingeAnchor(hinge_, anchor);
    const PlanarState q = state();
    const double tol = 1e-12 * (1.0 + p_.L);
    const bool ok = std::abs(b[0] - p_.L * std::sin(test.theta)) < tol && std::abs(b[1]) < tol &&
                    std::abs(b[2] + p_.L * std::cos(test.theta)) < tol &&
                    std::abs(dJointGetHingeAngle(hinge_) - test.theta) < 1e-12 &&
                    std::abs(dJointGetHingeAngleRate(hinge_) - test.thetadot) < 1e-12 &&
                    std::hypot(anchor[0], anchor[1], anchor[2]) < tol &&
                    std::abs(dJointGetSliderPosition(slider_) - test.x) < 1e-12 &&
                    std::abs(dJointGetSliderPositionRate(slider_) - test.xdot) < 1e-12 &&
                    std::abs(q.theta - test.theta) < 1e-12 && std::abs(q.x - test.x) < 1e-12 &&
                    std::abs(q.thetadot - test.thetadot) < 1e-12 &&
                    std::abs(q.xdot - test.xdot) < 1e-12;
    if (!ok) {
      throw sign_convention_error(
          "ODE adapter", test.theta, test.x,
          fmt::format("the bob is at ({}, {}, {}), the hinge reads {} rad and {} rad/s, the "
                      "slider {} m",
                      b[0], b[1], b[2], dJointGetHingeAngle(hinge_),
                      dJointGetHingeAngleRate(hinge_), dJointGetSliderPosition(slider_)));
    }
  }

  Parameters p_;
  double dt_;
  bool damped_or_forced_;
  bool quickstep_;
  bool ball_;  // the spherical system: a dBallJoint instead of the hinge
  Settings settings_;
  // Declared before the world, so destroyed after it.
  std::unique_ptr<dxThreadingImplementation, ThreadingDeleter> threading_;
  std::unique_ptr<dxWorld, WorldDeleter> world_;
  dBodyID pendulum_ = nullptr;  // bodies and joints belong to the world
  dBodyID cart_ = nullptr;
  dJointID hinge_ = nullptr;       // the planar system's
  dJointID ball_joint_ = nullptr;  // the spherical system's
  dJointID slider_ = nullptr;
  unsigned long random_state_ = 0;  // QuickStep's generator, between steps
  std::int64_t steps_ = 0;
  // The last state read, and the largest spin mismatch over the reads since
  // set_state (rad/s): bookkeeping of state(), hence mutable.
  mutable double max_spin_mismatch_ = 0.0;
  mutable PlanarState state_;
  // The ball joint's: its last state read and the largest |spin| over the
  // reads since set_state (rad/s).
  mutable State ball_state_ = State(3);  // not State{3}: one value, 3
  mutable double max_spin_ = 0.0;
};

std::string version() { return dODE_VERSION; }

BuildResult build(const Scenario& s, const Variant& variant, double dt,
                  const EngineOptions& options) {
  check_engine_options(fmt::format("ode:{}", variant.name), options, variant.options);
  // Trap (zero inertia, docs/engine-traps.md): given a body without
  // rotational inertia, dBodySetMass prints "inertia must be positive
  // definite" and aborts the whole process. Refuse first, saying why.
  if (std::string why = zero_inertia_refusal(
          s, "ODE aborts the process on a body without it ('inertia must be positive definite')");
      !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  if (std::string why = ball_torque_refusal(s, "ODE's ball joint"); !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  prepare_thread();
  // Trap (float builds, docs/engine-traps.md): the library linked in must
  // be the double-precision build the headers promise (static_assert above);
  // a mismatch would break the ABI silently.
  if (dCheckConfiguration("ODE_double_precision") == 0) {
    throw std::runtime_error(
        fmt::format("ODE adapter: the ODE library is not double precision (its configuration: {})",
                    dGetConfiguration()));
  }
  auto sim = std::make_unique<OdeSimulation>(s, variant, dt, options);
  const Settings& set = sim->settings();
  dWorldID w = sim->world();
  EngineInfo info = {
      {"engine_version", version()},
      {"precision", fmt::format("double (dReal, {} bytes)", sizeof(dReal))},
      {"configuration", dGetConfiguration()},
      {"integrator", is_quickstep(variant) ? "dWorldQuickStep" : "dWorldStep"},
      {"timestep", fmt::format("{}", dt)},
      {"erp", fmt::format("{}", dWorldGetERP(w))},
      {"cfm", fmt::format("{}", dWorldGetCFM(w))},
  };
  if (is_quickstep(variant)) {
    info.emplace_back("iterations", fmt::format("{}", dWorldGetQuickStepNumIterations(w)));
    info.emplace_back("sor_w", fmt::format("{}", dWorldGetQuickStepW(w)));
    info.emplace_back("seed", fmt::format("{}", set.seed));
  }
  if (s.parameters.joint == Joint::kBall) info.emplace_back("joint", "dBallJoint at the pivot");
  info.emplace_back("spring", "dBodyAddForceAtPos before each step, from its starting state");
  info.emplace_back("damping", "0 (linear and angular)");
  if (s.parameters.joint == Joint::kBall && (is_damped(s.parameters) || is_forced(s.parameters))) {
    info.emplace_back("joint_damping_and_forcing",
                      "dBodyAddTorque -c_theta omega on the pendulum and dJointAddSliderForce "
                      "before each step, from the starting velocities and the step's starting "
                      "time (explicit)");
  } else if (is_damped(s.parameters) || is_forced(s.parameters)) {
    info.emplace_back("joint_damping_and_forcing",
                      "dJointAddHingeTorque and dJointAddSliderForce before each step, from the "
                      "joints' starting rates and the step's starting time (explicit)");
  }
  info.emplace_back("dynamics_evaluations",
                    is_quickstep(variant)
                        ? "dWorldQuickStep calls, counted by the adapter; each runs the "
                          "iterations setting, every one (ODE 0.16 counts none)"
                        : "dWorldStep calls, counted by the adapter; each a direct (Dantzig "
                          "LCP) solve, no iterations");
  info.emplace_back("auto_disable", "off");
  info.emplace_back("collision", "none (no geometry, no space)");
  return {std::move(sim), "", std::move(info)};
}

// The options each variant takes (their ranges are read_settings' own).
constexpr OptionSpec kStepOptions[] = {{"erp", 0.0, 1.0, false}, {"cfm", 0.0, 1.0, false}};
constexpr OptionSpec kQuickStepOptions[] = {{"erp", 0.0, 1.0, false},
                                            {"cfm", 0.0, 1.0, false},
                                            {"iterations", 1.0, 1'000'000.0, true},
                                            {"seed", 0.0, 4'294'967'295.0, true}};

constexpr Variant kVariants[] = {
    {
        .name = "step",
        .description = "ODE's dWorldStep: the joints solved exactly (Dantzig LCP)",
        .order = 1,
        .scheme = Scheme::kSemiImplicitEuler,
        // The joint torque and force of the step's start (add_damping_and_forcing).
        .damping = DampingScheme::kExplicit,
        .options = kStepOptions,
        // Trap (ERP position correction, README): the ERP's partial correction
        // of each step's drift off the circle sets how far it is from core's
        // step; an adapter bug (sign, inertia, force timing) is far beyond it.
        .checks = {.scheme_tolerance = 1e-6},
    },
    {
        .name = "quickstep",
        .description = "ODE's dWorldQuickStep: the joints solved iteratively (SOR; 20 iterations)",
        .order = 1,
        // Trap (QuickStep unconverged, README): at its default iterations it is
        // not one semi-implicit Euler step, so it claims no core scheme; its
        // damping is explicit like dWorldStep's.
        .scheme = Scheme::kOther,
        .damping = DampingScheme::kExplicit,
        .unconverged_solver = true,
        .options = kQuickStepOptions,
        .checks = {.no_core_scheme =
                       "its SOR stops at 20 iterations, short of convergence: 1.7e-3 rad from "
                       "core's semi-implicit Euler over 10 s of paper at dt 1e-3 (dWorldStep's "
                       "3.9e-7 from 200 iterations on)"},
    },
};

}  // namespace

const Engine& engine() {
  static const Engine kEngine{
      .name = "ode",
      .description = "ODE 0.16 (double): two bodies in maximal coordinates, a hinge and a slider",
      .variants = kVariants,
      .build = &build,
      .version = &version,
  };
  return kEngine;
}

}  // namespace modalbench::engines::ode
