// Built as C++17: see simbody_model.h.
#include "engines/simbody/simbody_model.h"

#include <cmath>
#include <exception>
#include <stdexcept>

#include <Simbody.h>
#include <fmt/format.h>

#include "engines/ball_joint_coordinates.h"
#include "engines/geometry_check.h"

namespace modalbench::engines::simbody {

namespace {

// The horizontal spring of docs/model.md as generalised forces on the two
// mobilisers. Trap (spring at every stage, README): calcForce runs at every
// stage of every integrator, so the spring is exact at any order; it adds into
// the arrays.
class Spring : public SimTK::Force::Custom::Implementation {
 public:
  Spring(const SimTK::MobilizedBody::Pin& pin, const SimTK::MobilizedBody::Slider& cart, double k,
         double a)
      : pin_(pin), cart_(cart), k_(k), a_(a) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& /*body_forces*/,
                 SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                 SimTK::Vector& mobility_forces) const override {
    const double theta = pin_.getOneQ(s, 0);
    const double e = elongation(s);
    pin_.applyOneMobilityForce(s, 0, k_ * a_ * std::cos(theta) * e, mobility_forces);
    cart_.applyOneMobilityForce(s, 0, -k_ * e, mobility_forces);
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    const double e = elongation(s);
    return 0.5 * k_ * e * e;
  }

 private:
  double elongation(const SimTK::State& s) const {
    return cart_.getOneQ(s, 0) - a_ * std::sin(pin_.getOneQ(s, 0));
  }

  const SimTK::MobilizedBody::Pin& pin_;
  const SimTK::MobilizedBody::Slider& cart_;
  double k_;
  double a_;
};

// The harmonic forcing of docs/model.md, T0 sin(Omega t) on theta and F0
// sin(Omega t) on x, as generalised forces on the two mobilisers. Trap
// (forcing from the state's time, README): t is the time of the state
// calcForce is given, which each integrator stage sets to its own
// (Force::MobilityDiscreteForce would hold one value through the step).
class Forcing : public SimTK::Force::Custom::Implementation {
 public:
  Forcing(const SimTK::MobilizedBody::Pin& pin, const SimTK::MobilizedBody::Slider& cart,
          double torque, double force, double omega)
      : pin_(pin), cart_(cart), torque_(torque), force_(force), omega_(omega) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& /*body_forces*/,
                 SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                 SimTK::Vector& mobility_forces) const override {
    const double t = s.getTime();
    if (times_ != nullptr) times_->push_back(t);
    const double sine = std::sin(omega_ * t);
    pin_.applyOneMobilityForce(s, 0, torque_ * sine, mobility_forces);
    cart_.applyOneMobilityForce(s, 0, force_ * sine, mobility_forces);
  }

  // Work done from outside: no potential energy.
  SimTK::Real calcPotentialEnergy(const SimTK::State& /*s*/) const override { return 0.0; }

  void record_times(std::vector<double>* times) { times_ = times; }

 private:
  const SimTK::MobilizedBody::Pin& pin_;
  const SimTK::MobilizedBody::Slider& cart_;
  double torque_;
  double force_;
  double omega_;
  std::vector<double>* times_ = nullptr;
};

// The ball joint's spring (docs/model.md, section 10): the horizontal force
// k e along +x on the rod's point P, a from the pivot along the rod, e = x -
// x_P, as a force on the pendulum body at P (Simbody takes its moment about
// the mobiliser itself) and -k e on the cart's mobility; at every stage, as
// the Pin's Spring.
class BallSpring : public SimTK::Force::Custom::Implementation {
 public:
  BallSpring(const SimTK::MobilizedBody::Ball& ball, const SimTK::MobilizedBody::Slider& cart,
             double k, double a)
      : ball_(ball), cart_(cart), k_(k), a_(a) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                 SimTK::Vector& mobility_forces) const override {
    const double e = elongation(s);
    ball_.applyForceToBodyPoint(s, station(), SimTK::Vec3(k_ * e, 0, 0), body_forces);
    cart_.applyOneMobilityForce(s, 0, -k_ * e, mobility_forces);
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    const double e = elongation(s);
    return 0.5 * k_ * e * e;
  }

 private:
  SimTK::Vec3 station() const { return SimTK::Vec3(0, 0, -a_); }
  double elongation(const SimTK::State& s) const {
    return cart_.getOneQ(s, 0) - ball_.findStationLocationInGround(s, station())[0];
  }

  const SimTK::MobilizedBody::Ball& ball_;
  const SimTK::MobilizedBody::Slider& cart_;
  double k_;
  double a_;
};

// The ball joint's forcing: F0 sin(Omega t) on the cart alone (T0 is refused
// for the ball joint), from the state's time, as Forcing.
class CartForcing : public SimTK::Force::Custom::Implementation {
 public:
  CartForcing(const SimTK::MobilizedBody::Slider& cart, double force, double omega)
      : cart_(cart), force_(force), omega_(omega) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& /*body_forces*/,
                 SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                 SimTK::Vector& mobility_forces) const override {
    const double t = s.getTime();
    if (times_ != nullptr) times_->push_back(t);
    cart_.applyOneMobilityForce(s, 0, force_ * std::sin(omega_ * t), mobility_forces);
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& /*s*/) const override { return 0.0; }

  void record_times(std::vector<double>* times) { times_ = times; }

 private:
  const SimTK::MobilizedBody::Slider& cart_;
  double force_;
  double omega_;
  std::vector<double>* times_ = nullptr;
};

// Trap (sign, docs/engine-traps.md): a Pin turns about the common z axis
// of its frames. Turned by +90 deg about x, that axis is world -y, about which
// positive theta swings the bob towards +x.
SimTK::Transform pin_frame() {
  return SimTK::Transform(SimTK::Rotation(SimTK::Pi / 2, SimTK::XAxis));
}

// The pendulum body's origin is the pivot and its mass centre the bob's, L
// below. Trap (MassProperties about the body's origin, README): MassProperties
// takes the inertia about the body's origin, so the sphere's inertia about its
// centre is shifted there.
SimTK::Body::Rigid bob_body(const ModelParameters& p) {
  const SimTK::Vec3 centre(0, 0, -p.L);
  const SimTK::Inertia about_centre(p.bob_inertia_cm);
  return SimTK::Body::Rigid(
      SimTK::MassProperties(p.m1, centre, about_centre.shiftFromMassCenter(centre, p.m1)));
}

// The cart slides along the Slider's common x axis; its rotational inertia
// plays no part.
SimTK::Body::Rigid cart_body(const ModelParameters& p) {
  return SimTK::Body::Rigid(SimTK::MassProperties(p.m2, SimTK::Vec3(0), SimTK::Inertia(1.0)));
}

std::unique_ptr<SimTK::Integrator> make_integrator(Method m, const SimTK::MultibodySystem& sys,
                                                   double dt) {
  std::unique_ptr<SimTK::Integrator> integ;
  switch (m) {
    case Method::kMerson:
    case Method::kMersonAdaptive:
      integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(sys);
      break;
    case Method::kFeldberg:
      integ = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(sys);
      break;
    case Method::kRk3:
      integ = std::make_unique<SimTK::RungeKutta3Integrator>(sys);
      break;
    case Method::kRk2:
      integ = std::make_unique<SimTK::RungeKutta2Integrator>(sys);
      break;
    case Method::kSemiExplicitEuler:
      integ = std::make_unique<SimTK::SemiExplicitEulerIntegrator>(sys, dt);
      break;
    case Method::kSemiExplicitEuler2:
      integ = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(sys);
      break;
    case Method::kVerlet:
      integ = std::make_unique<SimTK::VerletIntegrator>(sys);
      break;
    case Method::kExplicitEuler:
      integ = std::make_unique<SimTK::ExplicitEulerIntegrator>(sys);
      break;
  }
  if (m == Method::kMersonAdaptive) {
    // How Simbody is meant to be run: its own step size under accuracy
    // control, the state at each report time interpolated when a step
    // passes it (Simbody's default).
    integ->setAccuracy(kAdaptiveAccuracy);
  } else {
    integ->setFixedStepSize(dt);
    // Trap (a stepTo per step, README): a stepTo(t_i) per step costs as much
    // report bookkeeping as the step itself; returning after every internal
    // step at a fixed size is the fast way to take exactly one step per call.
    integ->setReturnEveryInternalStep(true);
  }
  return integ;
}

}  // namespace

struct Model::Impl {
  Impl(const ModelParameters& p, Method m, double step)
      : method(m),
        dt(step),
        matter(system),
        forces(system),
        gravity(forces, matter, SimTK::Vec3(0, 0, -p.g)),
        // One of the two, the other an empty handle: the Pin for the planar
        // system, the Ball for the spherical one (never two Pins: a
        // universal joint is another system), made first as before.
        pin(p.ball ? SimTK::MobilizedBody::Pin()
                   : SimTK::MobilizedBody::Pin(matter.Ground(), pin_frame(), bob_body(p),
                                               pin_frame())),
        // Trap (the Ball's frames, README): F and M are the pivot with the
        // world's axes, so that the Ball's rotation R_FM is the body's in
        // the world, identity when hanging.
        ball(p.ball ? SimTK::MobilizedBody::Ball(matter.Ground(), SimTK::Transform(), bob_body(p),
                                                 SimTK::Transform())
                    : SimTK::MobilizedBody::Ball()),
        cart(matter.Ground(), SimTK::Transform(SimTK::Vec3(0, 0, -p.a)), cart_body(p),
             SimTK::Transform()),
        spring(p.ball ? SimTK::Force::Custom(forces, new BallSpring(ball, cart, p.k, p.a))
                      : SimTK::Force::Custom(forces, new Spring(pin, cart, p.k, p.a))),
        is_ball(p.ball) {
    if (p.ball) {
      // The Ball's damper: Simbody's linear damper on each of its three
      // mobilities. Its u are the angular velocity's components (in F, in
      // quaternion and Euler-angle form alike), so the three make -c_theta
      // omega: docs/model.md's ball-joint damper, spin included.
      if (p.c_theta != 0.0) {
        for (int i = 0; i < 3; ++i) {
          SimTK::Force::MobilityLinearDamper(forces, ball, SimTK::MobilizerUIndex(i), p.c_theta);
        }
      }
      if (p.c_x != 0.0) SimTK::Force::MobilityLinearDamper(forces, cart, 0, p.c_x);
      if (p.F0 != 0.0) {
        cart_forcing = new CartForcing(cart, p.F0, p.Omega);
        SimTK::Force::Custom(forces, cart_forcing);  // the subsystem owns it
      }
      default_state = system.realizeTopology();
      // The Euler-angle form (README, Ball joint): the Ball holds a
      // quaternion unless the State says otherwise; the choice is a Model
      // stage variable, realised again after it.
      if (p.euler_angles) {
        matter.setUseEulerAngles(default_state, true);
        system.realizeModel(default_state);
      }
      integrator = make_integrator(m, system, step);
      return;
    }
    // The damping: Simbody's own linear damper on each mobility (-c u, of
    // the state's velocity at every stage). Trap (only what the scenario
    // has, README): a damper or forcing element is added only when its
    // coefficient is not 0, so that an undamped, unforced system holds the
    // spring and gravity alone.
    if (p.c_theta != 0.0) SimTK::Force::MobilityLinearDamper(forces, pin, 0, p.c_theta);
    if (p.c_x != 0.0) SimTK::Force::MobilityLinearDamper(forces, cart, 0, p.c_x);
    if (p.T0 != 0.0 || p.F0 != 0.0) {
      forcing = new Forcing(pin, cart, p.T0, p.F0, p.Omega);
      SimTK::Force::Custom(forces, forcing);  // the subsystem owns it
    }
    default_state = system.realizeTopology();
    integrator = make_integrator(m, system, step);
  }

  bool adaptive() const { return method == Method::kMersonAdaptive; }

  Method method;
  double dt;
  long long steps = 0;
  bool diverged = false;
  // Realisations done by initialize() and the first stepTo() of
  // set_state(), before any step.
  long long realizations_at_start = 0;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::Force::UniformGravity gravity;
  SimTK::MobilizedBody::Pin pin;    // empty for the ball
  SimTK::MobilizedBody::Ball ball;  // empty for the Pin
  SimTK::MobilizedBody::Slider cart;
  SimTK::Force::Custom spring;
  bool is_ball;
  Forcing* forcing = nullptr;           // owned by `forces`; null when unforced
  CartForcing* cart_forcing = nullptr;  // the ball's; owned by `forces`
  SimTK::State default_state;
  std::unique_ptr<SimTK::Integrator> integrator;
};

namespace {

// The ball's rotation and world angular velocity for a swing (spin 0).
void set_ball_swing(const SimTK::MultibodySystem& system, const SimTK::MobilizedBody::Ball& mobod,
                    SimTK::State& state, const ball::Swing& w) {
  const Eigen::Quaterniond q = ball::orientation(w.theta, w.phi);
  const Eigen::Vector3d omega = ball::angular_velocity(w);
  mobod.setQToFitRotation(state, SimTK::Rotation(SimTK::Quaternion(q.w(), q.x(), q.y(), q.z())));
  // The angular velocity of M in F, F being the world's axes at the pivot.
  system.realize(state, SimTK::Stage::Position);
  mobod.setUToFitAngularVelocity(state, SimTK::Vec3(omega.x(), omega.y(), omega.z()));
}

// u (pivot to bob) and the body's world angular velocity, from a state
// realised through Velocity.
struct BallReadback {
  Eigen::Vector3d u;
  Eigen::Vector3d omega;
};

BallReadback ball_readback(const SimTK::MobilizedBody::Ball& mobod, const SimTK::State& s) {
  if (s.getSystemStage() < SimTK::Stage::Velocity) {
    throw std::logic_error("Simbody adapter: the ball's state is not realised through Velocity");
  }
  const SimTK::Vec3 u = mobod.getBodyRotation(s) * SimTK::Vec3(0, 0, -1);
  const SimTK::Vec3 w = mobod.getBodyAngularVelocity(s);
  return {Eigen::Vector3d(u[0], u[1], u[2]), Eigen::Vector3d(w[0], w[1], w[2])};
}

}  // namespace

Model::Model(const ModelParameters& p, Method method, double dt)
    : impl_(std::make_unique<Impl>(p, method, dt)) {
  if (p.ball) {
    // Trap (sign, docs/engine-traps.md), for the ball: on a test pose out of
    // the x-z plane the bob's centre must be at L u(theta, phi), P at a u,
    // the cart at (x, 0, -a), and the state must read back, spin 0.
    constexpr ball::Swing kPose{0.3, -0.2, 0.7, -0.4};
    constexpr double kX = 0.05;
    Impl& m = *impl_;
    SimTK::State state = m.default_state;
    m.cart.setOneQ(state, 0, kX);
    set_ball_swing(m.system, m.ball, state, kPose);
    m.system.realize(state, SimTK::Stage::Velocity);
    const SimTK::Vec3 bob = m.ball.findStationLocationInGround(state, SimTK::Vec3(0, 0, -p.L));
    const SimTK::Vec3 cart = m.cart.getBodyOriginLocation(state);
    const Eigen::Vector3d want = p.L * ball::direction(kPose.theta, kPose.phi);
    const BallReadback b = ball_readback(m.ball, state);
    const ball::Swing back = ball::swing(b.u, b.omega);
    const double tol = 1e-12 * (1.0 + p.L);
    if ((Eigen::Vector3d(bob[0], bob[1], bob[2]) - want).norm() > tol ||
        std::abs(cart[0] - kX) > tol || std::abs(cart[2] + p.a) > tol ||
        std::abs(back.theta - kPose.theta) > tol || std::abs(back.phi - kPose.phi) > tol ||
        std::abs(back.thetadot - kPose.thetadot) > tol ||
        std::abs(back.phidot - kPose.phidot) > tol || std::abs(b.omega.dot(b.u)) > tol) {
      throw sign_convention_error(
          "Simbody adapter (ball)", kPose.theta, kX,
          fmt::format("at phi = {} the bob is at ({}, {}, {}) and the cart at x = {}", kPose.phi,
                      bob[0], bob[1], bob[2], cart[0]));
    }
    return;
  }
  // Trap (sign, docs/engine-traps.md): on a test pose the bob's centre
  // must be at (L sin theta, 0, -L cos theta) and the cart at (x, 0, -a).
  constexpr double kTheta = 0.3;
  constexpr double kX = 0.05;
  Impl& m = *impl_;
  SimTK::State state = m.default_state;
  m.pin.setOneQ(state, 0, kTheta);
  m.cart.setOneQ(state, 0, kX);
  m.system.realize(state, SimTK::Stage::Position);
  const SimTK::Vec3 bob = m.pin.findStationLocationInGround(state, SimTK::Vec3(0, 0, -p.L));
  const SimTK::Vec3 cart = m.cart.getBodyOriginLocation(state);
  const double tol = 1e-12 * (1.0 + p.L);
  if (std::abs(bob[0] - p.L * std::sin(kTheta)) > tol || std::abs(bob[1]) > tol ||
      std::abs(bob[2] + p.L * std::cos(kTheta)) > tol || std::abs(cart[0] - kX) > tol ||
      std::abs(cart[2] + p.a) > tol) {
    throw sign_convention_error("Simbody adapter", kTheta, kX,
                                fmt::format("the bob is at ({}, {}, {}) and the cart at x = {}",
                                            bob[0], bob[1], bob[2], cart[0]));
  }
}

Model::~Model() = default;

void Model::set_state(const ModelState& s) {
  Impl& m = *impl_;
  SimTK::State state = m.default_state;
  if (m.is_ball) {
    m.cart.setOneQ(state, 0, s.x);
    m.cart.setOneU(state, 0, s.xdot);
    set_ball_swing(m.system, m.ball, state, {s.theta, s.phi, s.thetadot, s.phidot});
  } else {
    m.pin.setOneQ(state, 0, s.theta);
    m.pin.setOneU(state, 0, s.thetadot);
    m.cart.setOneQ(state, 0, s.x);
    m.cart.setOneU(state, 0, s.xdot);
  }
  state.setTime(0.0);
  m.integrator->initialize(state);
  m.steps = 0;
  m.diverged = false;
  // Trap (first stepTo takes no step, README): the first stepTo() after
  // initialize() returns StartOfContinuousInterval without taking a step; take
  // that return here, so that every step() advances by exactly one step.
  const auto status = m.integrator->stepTo(m.adaptive() ? m.dt : SimTK::Infinity);
  if (status != SimTK::Integrator::StartOfContinuousInterval || m.integrator->getTime() != 0.0) {
    throw std::runtime_error(fmt::format(
        "Simbody: the first stepTo() returned '{}' at t = {} s, not the start of the interval",
        SimTK::Integrator::getSuccessfulStepStatusString(status).c_str(), m.integrator->getTime()));
  }
  m.realizations_at_start = m.integrator->getNumRealizations();
}

void Model::step() {
  Impl& m = *impl_;
  if (m.diverged) return;
  ++m.steps;
  try {
    // Fixed step: one internal step, returned at once. Adaptive: as many
    // internal steps as its accuracy needs to reach the next report time.
    m.integrator->stepTo(m.adaptive() ? static_cast<double>(m.steps) * m.dt : SimTK::Infinity);
  } catch (const std::exception&) {
    // Trap (a failed step throws, README): Simbody throws when a step fails
    // (a non-finite state, a step size underflow): that is divergence, and is
    // reported as such.
    m.diverged = true;
  }
}

void Model::engine_steps(std::int64_t n) {
  Impl& m = *impl_;
  SimTK::Integrator& integrator = *m.integrator;
  if (m.adaptive()) {
    for (std::int64_t i = 0; i < n; ++i) integrator.stepTo(static_cast<double>(++m.steps) * m.dt);
  } else {
    for (std::int64_t i = 0; i < n; ++i) integrator.stepTo(SimTK::Infinity);
  }
}

ModelState Model::state() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.integrator->getState();
  if (m.is_ball) {
    const BallReadback b = ball_readback(m.ball, s);
    const ball::Swing w = ball::swing(b.u, b.omega);
    return {w.theta, m.cart.getOneQ(s, 0), w.thetadot, m.cart.getOneU(s, 0), w.phi, w.phidot};
  }
  return {m.pin.getOneQ(s, 0), m.cart.getOneQ(s, 0), m.pin.getOneU(s, 0), m.cart.getOneU(s, 0)};
}

double Model::spin() const {
  const Impl& m = *impl_;
  if (!m.is_ball) return 0.0;
  const BallReadback b = ball_readback(m.ball, m.integrator->getState());
  return b.omega.dot(b.u);
}

// Trap (accumulated clock, README): at a fixed step Simbody accumulates its
// time by addition, drifting by round-off; this is Simbody's own clock, at
// which the harness evaluates the references.

double Model::time() const { return impl_->integrator->getTime(); }

bool Model::diverged() const { return impl_->diverged; }

std::vector<std::pair<std::string, double>> Model::statistics() const {
  const SimTK::Integrator& i = *impl_->integrator;
  return {{"integrator_steps", i.getNumStepsTaken()},
          {"integrator_steps_attempted", i.getNumStepsAttempted()},
          {"error_test_failures", i.getNumErrorTestFailures()},
          {"realizations", i.getNumRealizations()},
          // Trap (counting evaluations, README): Simbody's own count of the
          // realisations through Acceleration (each an evaluation of the
          // state derivatives) since set_state().
          {"dynamics_evaluations",
           static_cast<double>(i.getNumRealizations() - impl_->realizations_at_start)}};
}

void Model::record_forcing_times(std::vector<double>* times) {
  if (impl_->forcing != nullptr) impl_->forcing->record_times(times);
  if (impl_->cart_forcing != nullptr) impl_->cart_forcing->record_times(times);
}

std::string Model::version() {
  int major = 0, minor = 0, build = 0;
  SimTK_version_simbody(&major, &minor, &build);
  return fmt::format("{}.{}.{}", major, minor, build);
}

int Model::real_bytes() { return static_cast<int>(sizeof(SimTK::Real)); }

}  // namespace modalbench::engines::simbody
