// The Bullet adapter, two variants: btMultiBody (Featherstone, reduced
// coordinates) in a btMultiBodyDynamicsWorld, and btRigidBody's held by a
// hinge and a slider in a btDiscreteDynamicsWorld. Each trap is handled where
// a comment names it: Trap (<name>, README) for Bullet's own, listed in
// engines/bullet/README.md, and Trap (<name>, docs/adding-an-engine.md) for
// those every engine sets.
#include "engines/bullet/bullet_adapter.h"

#include <btBulletDynamicsCommon.h>

#include <BulletCollision/CollisionShapes/btEmptyShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "core/error.h"

namespace modalbench::engines::bullet {

namespace {

constexpr std::string_view kEngineName = "bullet";

// The test pose of the build-time geometry checks (rad, m, rad/s, m/s).
constexpr State kTestPose{0.3, 0.05, 0.7, -0.2};

// Trap (float and double builds, README): Debian ships a float and a double
// build of Bullet, and btScalar's size is part of their ABI: headers compiled
// without BT_USE_DOUBLE_PRECISION against the -float64 libraries (or the
// reverse) link, and then read each other's numbers wrongly. Checked at every
// build: our headers' btScalar, then the library's, by sending a double that no
// float holds through one of the library's own (non-inline) functions.
void check_double_precision() {
  constexpr std::size_t kScalarBytes = sizeof(btScalar);
  if (kScalarBytes != sizeof(double)) {
    throw std::runtime_error(
        fmt::format("Bullet adapter: btScalar has {} bytes, not 8: it was compiled without "
                    "BT_USE_DOUBLE_PRECISION (use the bullet-float64 pkg-config module)",
                    kScalarBytes));
  }
  btMultiBody probe(1, 0.0, btVector3(0, 0, 0), true, false);
  probe.setupPrismatic(0, 1.0, btVector3(1, 1, 1), -1, btQuaternion::getIdentity(),
                       btVector3(1, 0, 0), btVector3(0, 0, 0), btVector3(0, 0, 0), true);
  constexpr double kProbe = 0.1;  // not a float
  probe.setJointPos(0, kProbe);
  if (probe.getJointPos(0) != kProbe) {
    throw std::runtime_error(
        "Bullet adapter: the Bullet library linked is not the double-precision build its "
        "headers were compiled for (link the -float64 libraries)");
  }
}

std::string bullet_version() {
  const int v = btGetVersion();  // e.g. 324
  return fmt::format("{}.{:02d}", v / 100, v % 100);
}

// Trap (a dt Bullet deems zero, README): stepSimulation(dt, 0) takes one step
// of exactly dt, and none for a dt Bullet deems zero: refuse such a step
// rather than run a frozen system.
std::string check_dt(double dt) {
  if (!(dt > SIMD_EPSILON)) {
    return fmt::format("Bullet takes no step of dt = {} s (its least step is {} s)", dt,
                       SIMD_EPSILON);
  }
  return "";
}

// The collision machinery every Bullet world needs, although nothing here
// collides (the multibody has no colliders; the rigid bodies have empty
// shapes and collide with nothing). Its pools are made minimal, since no
// contact is ever created.
struct Collision {
  Collision() : configuration(small_pools()), dispatcher(&configuration) {}

  static btDefaultCollisionConstructionInfo small_pools() {
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = 1;
    info.m_defaultMaxCollisionAlgorithmPoolSize = 1;
    return info;
  }

  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher;
  btDbvtBroadphase broadphase;
};

// Trap (stepSimulation's defaults, README): stepSimulation(dt) with its
// defaults (maxSubSteps 1, fixedTimeStep 1/60) accumulates time, steps by
// 1/60 s every 17 calls, interpolates in between and drops the forces of the
// calls that did not step. maxSubSteps = 0 takes exactly one step of dt, with
// no interpolation. Returns the number of steps Bullet took (always 1).
int step_once(btDiscreteDynamicsWorld& world, double dt) { return world.stepSimulation(dt, 0); }

// The solver's iterations of a step, from its own analytics: each call of
// the sequential-impulse solver records the iterations it used (it stops
// early once its residual falls to the threshold). `calls_before` is its
// call count before the step; a step with no call adds nothing.
void count_solver_iterations(const btSolverAnalyticsData& a, int calls_before, std::int64_t& calls,
                             std::int64_t& iterations) {
  const int new_calls = a.m_numSolverCalls - calls_before;
  if (new_calls <= 0) return;
  calls += new_calls;
  // Only the last call's count is kept: one call per step here (every
  // constraint in one batch), which the solver_calls statistic shows.
  iterations += static_cast<std::int64_t>(new_calls) * std::max(a.m_numIterationsUsed, 0);
}

std::string vector_text(const btVector3& v) {
  return fmt::format("({:.17g}, {:.17g}, {:.17g})", v.x(), v.y(), v.z());
}

bool near(const btVector3& a, const btVector3& b, double tol) { return (a - b).length() <= tol; }

/// The bob's centre for theta, docs/model.md: (L sin theta, 0, -L cos theta).
btVector3 bob_centre(const Parameters& p, double theta) {
  return {p.L * std::sin(theta), 0.0, -p.L * std::cos(theta)};
}

// ---------------------------------------------------------------------------
// bullet:multibody
// ---------------------------------------------------------------------------

class MultibodySimulation final : public Simulation {
 public:
  MultibodySimulation(const Scenario& s, double dt)
      : p_(s.parameters),
        dt_(dt),
        damped_or_forced_(is_damped(s.parameters) || is_forced(s.parameters)),
        collision_(std::make_unique<Collision>()),
        solver_(std::make_unique<btMultiBodyConstraintSolver>()),
        world_(std::make_unique<btMultiBodyDynamicsWorld>(&collision_->dispatcher,
                                                          &collision_->broadphase, solver_.get(),
                                                          &collision_->configuration)) {
    world_->setGravity(btVector3(0, 0, -p_.g));

    // A fixed base at the pivot (the world origin); it cannot sleep.
    body_ = std::make_unique<btMultiBody>(2, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                          /*canSleep=*/false);
    body_->setBasePos(btVector3(0, 0, 0));
    body_->setWorldToBaseRot(btQuaternion::getIdentity());
    // Link 0, the pendulum: a revolute joint at the pivot.
    // Trap (sign, docs/adding-an-engine.md): a hinge about +y swings the bob
    // towards -x; about (0, -1, 0) positive theta swings it towards +x
    // (checked below).
    // Trap (inertia, docs/adding-an-engine.md): the bob's inertia about its own
    // centre, which is L below the pivot; Bullet adds m1 L^2 itself. The rod is
    // massless. Trap (zero inertia, docs/adding-an-engine.md): bob_radius = 0
    // gives a zero inertia, which btMultiBody handles right (its joint-space
    // inertia is m1 L^2 > 0).
    const double icm = bob_inertia_cm(p_);
    body_->setupRevolute(kPendulum, p_.m1, btVector3(icm, icm, icm), -1,
                         btQuaternion::getIdentity(), btVector3(0, -1, 0), btVector3(0, 0, 0),
                         btVector3(0, 0, -p_.L), true);
    // Link 1, the cart: a prismatic joint along x on the rail at z = -a.
    // Its rotational inertia plays no part (the joint allows no rotation);
    // gravity on it is normal to the joint and does no work.
    body_->setupPrismatic(kCart, p_.m2, btVector3(1, 1, 1), -1, btQuaternion::getIdentity(),
                          btVector3(1, 0, 0), btVector3(0, 0, -p_.a), btVector3(0, 0, 0), true);
    body_->finalizeMultiDof();
    // Trap (btMultiBody's default damping, README): btMultiBody applies
    // linear and angular damping 0.04 by default (the pendulum loses 36 % of
    // its energy in 10 s): off.
    body_->setLinearDamping(0.0);
    body_->setAngularDamping(0.0);
    // Trap (joint speed cap, README): it clamps every joint speed to
    // maxCoordinateVelocity (default 100): the cap is removed (infinity), so no
    // speed is ever clipped; this model stays below 10 rad/s and 10 m/s in
    // every scenario, and a diverging run still shows as divergence.
    body_->setMaxCoordinateVelocity(std::numeric_limits<double>::infinity());
    // Trap (btMultiBody's RK4, README): its RK4 re-evaluates gravity at its
    // stages but holds the user joint torques (the spring) through them: first
    // order and worse than its Euler, so it is not offered. Semi-implicit Euler
    // it is.
    body_->useRK4Integration(false);
    body_->setHasSelfCollision(false);
    // No colliders are attached: nothing collides, no broadphase pair.
    world_->addMultiBody(body_.get());

    check_geometry();
    set_state(s.initial_state());
  }

  ~MultibodySimulation() override { world_->removeMultiBody(body_.get()); }
  MultibodySimulation(const MultibodySimulation&) = delete;
  MultibodySimulation& operator=(const MultibodySimulation&) = delete;

  void set_state(const State& s) override {
    // The joint coordinates are theta and x themselves (the axis gives
    // docs/model.md's sign). setJointPos updates the links' cached frames.
    body_->setJointPos(kPendulum, s.theta);
    body_->setJointPos(kCart, s.x);
    body_->setJointVel(kPendulum, s.thetadot);
    body_->setJointVel(kCart, s.xdot);
    body_->clearForcesAndTorques();
    body_->clearConstraintForces();
    world_->forwardKinematics();
    steps_ = 0;
    bullet_steps_ = 0;
    solver_calls_ = 0;
    solver_iterations_ = 0;
  }

  void step() override {
    const int calls = solver_->m_analyticsData.m_numSolverCalls;
    bullet_steps_ += spring_and_step(time());
    count_solver_iterations(solver_->m_analyticsData, calls, solver_calls_, solver_iterations_);
    ++steps_;
  }

  // The forcing's time counted on from the last step() or set_state().
  void engine_steps(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) spring_and_step(static_cast<double>(steps_ + i) * dt_);
  }

  State state() const override {
    return {body_->getJointPos(kPendulum), body_->getJointPos(kCart), body_->getJointVel(kPendulum),
            body_->getJointVel(kCart)};
  }

  // Counted, not accumulated: steps * dt has no round-off drift.
  double time() const override { return static_cast<double>(steps_) * dt_; }

  std::vector<std::pair<std::string, double>> statistics() const override {
    // Trap (counting evaluations, README): one forward dynamics per internal
    // step (Bullet's own count); the solver's iterations from its own
    // analytics, where it was called.
    return {{"bullet_steps", static_cast<double>(bullet_steps_)},
            {"dynamics_evaluations", static_cast<double>(bullet_steps_)},
            {"solver_calls", static_cast<double>(solver_calls_)},
            {"solver_iterations", static_cast<double>(solver_iterations_)}};
  }

 private:
  static constexpr int kPendulum = 0;
  static constexpr int kCart = 1;

  // One step of the world from time t, returning Bullet's count of the
  // steps it took.
  int spring_and_step(double t) {
    // The spring: a joint torque on theta and a joint force on x, from the
    // state at the start of the step.
    // Trap (forces cleared or kept by the step, docs/adding-an-engine.md):
    // Bullet holds them through its one Euler step and clears them after it
    // (clearForcesAndTorques in solveExternalForces, and again in the
    // world's clearForces at the end of stepSimulation), and set_state clears
    // them: they are added to zeros, so nothing carries over from one step
    // into the next, and the step clears nothing again.
    const double theta = body_->getJointPos(kPendulum);
    const double elongation = spring_elongation(p_, theta, body_->getJointPos(kCart));
    body_->addJointTorque(kPendulum, p_.k * p_.a * std::cos(theta) * elongation);
    body_->addJointTorque(kCart, -p_.k * elongation);
    if (damped_or_forced_) add_damping_and_forcing(t);
    return step_once(*world_, dt_);
  }

  // The damping and the forcing (docs/model.md). Trap (joint damping unused,
  // README): btMultibodyLink::m_jointDamping is not used by Bullet 3.24 (its
  // header: "User can apply manual damping"), so the generalised forces
  // -c_theta thetadot + T0 sin(Omega t) and -c_x xdot + F0 sin(Omega t) are
  // joint torques, from the joint velocities at the start of the step and the
  // step's starting time t, held through Bullet's one Euler step like the
  // spring: explicit damping (Variant::damping). Not added for a system with
  // neither, which then steps bit for bit as before.
  void add_damping_and_forcing(double t) {
    const Accelerations f = forcing(p_, t);
    body_->addJointTorque(kPendulum, f.theta - p_.c_theta * body_->getJointVel(kPendulum));
    body_->addJointTorque(kCart, f.x - p_.c_x * body_->getJointVel(kCart));
  }

  // Trap (sign, docs/adding-an-engine.md): on a test pose, the bob's centre
  // must be at (L sin theta, 0, -L cos theta) and the cart at (x, 0, -a).
  void check_geometry() {
    body_->setJointPos(kPendulum, kTestPose.theta);
    body_->setJointPos(kCart, kTestPose.x);
    const btVector3 bob = body_->localPosToWorld(kPendulum, btVector3(0, 0, 0));
    const btVector3 cart = body_->localPosToWorld(kCart, btVector3(0, 0, 0));
    const double tol = 1e-12 * (1.0 + p_.L);
    if (!near(bob, bob_centre(p_, kTestPose.theta), tol) ||
        !near(cart, btVector3(kTestPose.x, 0, -p_.a), tol)) {
      throw std::runtime_error(fmt::format(
          "Bullet adapter (multibody): at theta = {}, x = {} the bob is at {} and the cart at "
          "{}: the model's sign convention is not docs/model.md's",
          kTestPose.theta, kTestPose.x, vector_text(bob), vector_text(cart)));
    }
  }

  Parameters p_;
  double dt_;
  bool damped_or_forced_;
  std::int64_t steps_ = 0;
  std::int64_t bullet_steps_ = 0;
  std::int64_t solver_calls_ = 0;
  std::int64_t solver_iterations_ = 0;
  // Destroyed in reverse order: the multibody (after the destructor has
  // taken it out of the world), the world, the solver, the collision parts.
  std::unique_ptr<Collision> collision_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btMultiBody> body_;
};

// ---------------------------------------------------------------------------
// bullet:rigidbody
// ---------------------------------------------------------------------------

struct RigidbodySettings {
  int iterations = 10;  // Bullet's default; 100 gives the same result here
  double erp = 0.2;     // Bullet's default for joints
};

class RigidbodySimulation final : public Simulation {
 public:
  RigidbodySimulation(const Scenario& s, double dt, const RigidbodySettings& settings)
      : p_(s.parameters),
        dt_(dt),
        damped_or_forced_(is_damped(s.parameters) || is_forced(s.parameters)),
        collision_(std::make_unique<Collision>()),
        solver_(std::make_unique<btSequentialImpulseConstraintSolver>()),
        world_(std::make_unique<btDiscreteDynamicsWorld>(&collision_->dispatcher,
                                                         &collision_->broadphase, solver_.get(),
                                                         &collision_->configuration)),
        shape_(std::make_unique<btEmptyShape>()) {
    // Gravity first: addRigidBody gives each body the world's gravity. Both
    // bodies get it; on the cart it is normal to the rail, which holds it.
    world_->setGravity(btVector3(0, 0, -p_.g));
    btContactSolverInfo& solver_info = world_->getSolverInfo();
    solver_info.m_numIterations = settings.iterations;
    solver_info.m_erp = settings.erp;

    // The ground: a static body the joints hold on to, not in the world.
    // Trap (Bullet's shared fixed body, README): Bullet's single-body joint
    // constructors use one process-wide fixed body instead; an own one keeps
    // instances independent.
    ground_ = std::make_unique<btRigidBody>(0.0, nullptr, nullptr, btVector3(0, 0, 0));

    // The bodies are made in the reference pose (theta = 0, x = 0), where
    // the joints' frames are set; set_state then places them.
    // Trap (inertia, docs/adding-an-engine.md): the bob's inertia about its
    // own centre (zero inertia is refused before this point: btRigidBody would
    // make it infinite).
    const double icm = bob_inertia_cm(p_);
    bob_ = make_body(p_.m1, btVector3(icm, icm, icm), btVector3(0, 0, -p_.L));
    // The cart's rotational inertia plays no part: the slider locks it.
    cart_ = make_body(p_.m2, btVector3(1, 1, 1), btVector3(0, 0, -p_.a));

    // The hinge at the pivot (the world origin), L above the bob's centre.
    // Trap (sign, docs/adding-an-engine.md): about (0, -1, 0), so that
    // positive theta swings the bob towards +x (a hinge about +y swings it
    // towards -x).
    hinge_ = std::make_unique<btHingeConstraint>(*bob_, *ground_, btVector3(0, 0, p_.L),
                                                 btVector3(0, 0, 0), btVector3(0, -1, 0),
                                                 btVector3(0, -1, 0));
    // The rail: a slider along its frame's x axis, the world's x at z = -a,
    // in the ground's (world) frame. Its default limits leave x free
    // (lower > upper) and lock the rotation about the rail.
    btTransform rail;
    rail.setIdentity();
    rail.setOrigin(btVector3(0, 0, -p_.a));
    btTransform at_cart;
    at_cart.setIdentity();
    slider_ = std::make_unique<btSliderConstraint>(*ground_, *cart_, rail, at_cart,
                                                   /*useLinearReferenceFrameA=*/true);
    world_->addConstraint(hinge_.get(), true);
    world_->addConstraint(slider_.get(), true);

    check_geometry();
    set_state(s.initial_state());
  }

  ~RigidbodySimulation() override {
    // The world's destructor touches the bodies' broadphase proxies: take
    // everything out of it before anything is destroyed.
    world_->removeConstraint(slider_.get());
    world_->removeConstraint(hinge_.get());
    world_->removeRigidBody(cart_.get());
    world_->removeRigidBody(bob_.get());
  }
  RigidbodySimulation(const RigidbodySimulation&) = delete;
  RigidbodySimulation& operator=(const RigidbodySimulation&) = delete;

  void set_state(const State& s) override {
    // The bob: rotated by theta about (0, -1, 0), its centre on the circle,
    // moving along it at L thetadot, turning at thetadot about the axis.
    btTransform bob;
    bob.setIdentity();
    bob.setRotation(btQuaternion(btVector3(0, -1, 0), s.theta));
    bob.setOrigin(bob_centre(p_, s.theta));
    bob_->setCenterOfMassTransform(bob);
    bob_->setLinearVelocity(s.thetadot * p_.L * btVector3(std::cos(s.theta), 0, std::sin(s.theta)));
    bob_->setAngularVelocity(btVector3(0, -s.thetadot, 0));
    // The cart: on the rail, unrotated.
    btTransform cart;
    cart.setIdentity();
    cart.setOrigin(btVector3(s.x, 0, -p_.a));
    cart_->setCenterOfMassTransform(cart);
    cart_->setLinearVelocity(btVector3(s.xdot, 0, 0));
    cart_->setAngularVelocity(btVector3(0, 0, 0));
    bob_->clearForces();
    cart_->clearForces();
    steps_ = 0;
    bullet_steps_ = 0;
    solver_calls_ = 0;
    solver_iterations_ = 0;
  }

  void step() override {
    const int calls = solver_->m_analyticsData.m_numSolverCalls;
    bullet_steps_ += spring_and_step(time());
    count_solver_iterations(solver_->m_analyticsData, calls, solver_calls_, solver_iterations_);
    ++steps_;
  }

  // The forcing's time counted on from the last step() or set_state().
  void engine_steps(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) spring_and_step(static_cast<double>(steps_ + i) * dt_);
  }

  State state() const override {
    // theta from where the bob is, thetadot from its rotation about the
    // hinge axis (0, -1, 0): the joints are constraints here, not
    // coordinates, and the hinge's own angle is relative to the pose at
    // construction.
    const btVector3& c = bob_->getCenterOfMassPosition();
    return {std::atan2(c.x(), -c.z()), cart_->getCenterOfMassPosition().x(),
            -bob_->getAngularVelocity().y(), cart_->getLinearVelocity().x()};
  }

  double time() const override { return static_cast<double>(steps_) * dt_; }

  std::optional<ConstraintDrift> constraint_drift() const override {
    const btVector3& c = bob_->getCenterOfMassPosition();
    const btVector3& cart = cart_->getCenterOfMassPosition();
    return ConstraintDrift{c.length() - p_.L, std::hypot(cart.y(), cart.z() + p_.a)};
  }

  std::vector<std::pair<std::string, double>> statistics() const override {
    // Trap (counting evaluations, README): one forward dynamics per internal
    // step (Bullet's own count); the solver's iterations from its own
    // analytics, where it was called.
    return {{"bullet_steps", static_cast<double>(bullet_steps_)},
            {"dynamics_evaluations", static_cast<double>(bullet_steps_)},
            {"solver_calls", static_cast<double>(solver_calls_)},
            {"solver_iterations", static_cast<double>(solver_iterations_)}};
  }

 private:
  // One step of the world from time t, returning Bullet's count of the
  // steps it took.
  int spring_and_step(double t) {
    // The spring, between its attachment points: P on the bob, a from the
    // pivot along the rod (L - a above the bob's centre, in the bob's own
    // frame), and the cart's centre; horizontal, so its elongation is the
    // difference of their x. The forces are those of the step's starting
    // state, applied fresh before every step.
    // Trap (forces cleared or kept by the step, docs/adding-an-engine.md): the
    // world clears them at the end of each stepSimulation (clearForces), and
    // set_state clears them: they are applied to zeros, so nothing
    // accumulates, and the step clears nothing again.
    const btTransform& bob = bob_->getCenterOfMassTransform();
    // Trap (applyForce's offset, README): applyForce takes the world-frame
    // offset of the point from the centre of mass.
    const btVector3 bob_to_p = bob.getBasis() * btVector3(0, 0, p_.L - p_.a);
    const double elongation =
        cart_->getCenterOfMassPosition().x() - (bob.getOrigin().x() + bob_to_p.x());
    const double force = p_.k * elongation;
    bob_->applyForce(btVector3(force, 0, 0), bob_to_p);
    cart_->applyCentralForce(btVector3(-force, 0, 0));
    if (damped_or_forced_) add_damping_and_forcing(t);
    return step_once(*world_, dt_);
  }

  // The damping and the forcing (docs/model.md) as the body loads whose
  // virtual work is that of the generalised forces Q_theta = -c_theta
  // thetadot + T0 sin(Omega t) and Q_x = -c_x xdot + F0 sin(Omega t): a
  // torque Q_theta about the hinge's axis (0, -1, 0) on the bob (the bob
  // turns by theta about it; Trap (sign, docs/adding-an-engine.md)), and a
  // force Q_x along x at the cart's centre. thetadot and xdot are those of
  // the step's start, read as state() reads them, t the step's starting
  // time; Bullet holds them through its one Euler step like the spring:
  // explicit damping (Variant::damping). Not added for a system with
  // neither, which then steps bit for bit as before.
  void add_damping_and_forcing(double t) {
    const Accelerations f = forcing(p_, t);
    const double thetadot = -bob_->getAngularVelocity().y();
    const double xdot = cart_->getLinearVelocity().x();
    bob_->applyTorque(btVector3(0, -(f.theta - p_.c_theta * thetadot), 0));
    cart_->applyCentralForce(btVector3(f.x - p_.c_x * xdot, 0, 0));
  }

  std::unique_ptr<btRigidBody> make_body(double mass, const btVector3& inertia,
                                         const btVector3& centre) {
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape_.get(), inertia);
    info.m_startWorldTransform.setIdentity();
    info.m_startWorldTransform.setOrigin(centre);
    // No damping (Bullet's defaults, set here so that it is said).
    info.m_linearDamping = 0.0;
    info.m_angularDamping = 0.0;
    info.m_additionalDamping = false;
    auto body = std::make_unique<btRigidBody>(info);
    // Trap (sleeping, README): bodies fall asleep after 2 s below 0.8 m/s and
    // 1 rad/s and then freeze, whatever force is applied: never.
    body->forceActivationState(DISABLE_DEACTIVATION);
    body->setSleepingThresholds(0.0, 0.0);
    // No contacts: an empty shape, no contact response, and a collision
    // mask of 0, so the broadphase never pairs it with anything.
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
    world_->addRigidBody(body.get(), btBroadphaseProxy::DefaultFilter, 0);
    return body;
  }

  // Trap (sign, docs/adding-an-engine.md): on a test pose, the bob's centre
  // must be at (L sin theta, 0, -L cos theta), the hinge's pivot and axis on
  // the bob at the world's origin and (0, -1, 0), the bob's rotation consistent
  // with its centre's motion (its pivot point at rest), the spring's point P at
  // (a sin theta, 0, -a cos theta), the cart at (x, 0, -a) and the rail on its
  // frame; and the state must read back.
  void check_geometry() {
    set_state(kTestPose);
    const double tol = 1e-12 * (1.0 + p_.L);
    const btTransform& bob = bob_->getCenterOfMassTransform();
    const btVector3 pivot = bob * hinge_->getAFrame().getOrigin();
    const btVector3 axis = bob.getBasis() * hinge_->getAFrame().getBasis().getColumn(2);
    const btVector3 pivot_velocity = bob_->getVelocityInLocalPoint(pivot - bob.getOrigin());
    const btVector3 p = bob.getOrigin() + bob.getBasis() * btVector3(0, 0, p_.L - p_.a);
    const btVector3 rail = slider_->getFrameOffsetA().getOrigin();
    const State q = state();
    const bool ok =
        near(bob.getOrigin(), bob_centre(p_, kTestPose.theta), tol) &&
        near(pivot, btVector3(0, 0, 0), tol) && near(axis, btVector3(0, -1, 0), 1e-12) &&
        near(hinge_->getBFrame().getOrigin(), btVector3(0, 0, 0), tol) &&
        pivot_velocity.length() <= 1e-12 * (1.0 + std::abs(kTestPose.thetadot) * p_.L) &&
        near(p, btVector3(p_.a * std::sin(kTestPose.theta), 0, -p_.a * std::cos(kTestPose.theta)),
             tol) &&
        near(cart_->getCenterOfMassPosition(), btVector3(kTestPose.x, 0, -p_.a), tol) &&
        near(rail, btVector3(0, 0, -p_.a), tol) && std::abs(q.theta - kTestPose.theta) <= 1e-14 &&
        std::abs(q.x - kTestPose.x) <= 1e-14 &&
        std::abs(q.thetadot - kTestPose.thetadot) <= 1e-14 &&
        std::abs(q.xdot - kTestPose.xdot) <= 1e-14;
    if (!ok) {
      throw std::runtime_error(fmt::format(
          "Bullet adapter (rigidbody): at theta = {}, x = {} the bob is at {}, the hinge's pivot "
          "at {} with axis {}, P at {}, the cart at {}, and the state reads ({}, {}, {}, {}): "
          "the model's sign convention is not docs/model.md's",
          kTestPose.theta, kTestPose.x, vector_text(bob.getOrigin()), vector_text(pivot),
          vector_text(axis), vector_text(p), vector_text(cart_->getCenterOfMassPosition()), q.theta,
          q.x, q.thetadot, q.xdot));
    }
  }

  Parameters p_;
  double dt_;
  bool damped_or_forced_;
  std::int64_t steps_ = 0;
  std::int64_t bullet_steps_ = 0;
  std::int64_t solver_calls_ = 0;
  std::int64_t solver_iterations_ = 0;
  // Destroyed in reverse order, after the destructor has emptied the world:
  // the joints, the bodies, the shape, the world, the solver, the collision
  // parts.
  std::unique_ptr<Collision> collision_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::unique_ptr<btEmptyShape> shape_;
  std::unique_ptr<btRigidBody> ground_;
  std::unique_ptr<btRigidBody> bob_;
  std::unique_ptr<btRigidBody> cart_;
  std::unique_ptr<btHingeConstraint> hinge_;
  std::unique_ptr<btSliderConstraint> slider_;
};

// ---------------------------------------------------------------------------
// The factory
// ---------------------------------------------------------------------------

EngineInfo common_info(double dt) {
  return {
      {"engine_version", bullet_version()},
      {"precision", fmt::format("double (btScalar, {} bytes; library checked)", sizeof(btScalar))},
      {"timestep", fmt::format("{}", dt)},
      {"stepping", "stepSimulation(dt, 0): exactly one step of dt, no interpolation"},
      {"contacts", "none (no shapes in any pair)"},
      {"damping", "0 (linear and angular)"},
      {"dynamics_evaluations",
       "Bullet's internal steps (stepSimulation's count), one forward dynamics each"},
  };
}

BuildResult build_multibody(const Scenario& s, double dt) {
  if (std::string refusal = check_dt(dt); !refusal.empty()) return {nullptr, refusal, {}};
  auto sim = std::make_unique<MultibodySimulation>(s, dt);
  EngineInfo info = common_info(dt);
  info.insert(info.end(),
              {
                  {"integrator", "btMultiBody: Featherstone ABA, semi-implicit Euler (no RK4)"},
                  {"spring", "joint torque and force of the step's starting state"},
                  {"max_coordinate_velocity", "inf (no cap)"},
                  {"sleeping", "disabled"},
              });
  if (is_damped(s.parameters) || is_forced(s.parameters)) {
    info.emplace_back("joint_damping_and_forcing",
                      "addJointTorque before each step, from the joints' starting velocities and "
                      "the step's starting time (explicit)");
  }
  return {std::move(sim), "", std::move(info)};
}

BuildResult build_rigidbody(const Scenario& s, double dt, const EngineOptions& options) {
  RigidbodySettings settings;
  settings.iterations = static_cast<int>(
      integer_option(kEngineName, options, "iterations", settings.iterations, 1, 100000));
  settings.erp = number_option(kEngineName, options, "erp", settings.erp, 0.0, 1.0);
  if (std::string refusal = check_dt(dt); !refusal.empty()) return {nullptr, refusal, {}};
  // Trap (zero inertia, docs/adding-an-engine.md): btRigidBody takes a zero
  // principal inertia as infinite (the bob could not turn): a different
  // system, silently. Refused here, before Bullet is called.
  if (std::string why = zero_inertia_refusal(
          s,
          "btRigidBody treats a zero rotational inertia as infinite (bullet:multibody does not)");
      !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  auto sim = std::make_unique<RigidbodySimulation>(s, dt, settings);
  EngineInfo info = common_info(dt);
  info.insert(
      info.end(),
      {
          {"integrator", "btDiscreteDynamicsWorld: semi-implicit Euler, sequential-impulse joints"},
          {"joints", "btHingeConstraint, btSliderConstraint"},
          {"solver_iterations", fmt::format("{}", settings.iterations)},
          {"erp", fmt::format("{}", settings.erp)},
          {"spring", "forces at the attachment points, of the step's starting state"},
          {"sleeping", "disabled (DISABLE_DEACTIVATION)"},
      });
  if (is_damped(s.parameters) || is_forced(s.parameters)) {
    info.emplace_back("joint_damping_and_forcing",
                      "applyTorque on the bob about (0, -1, 0) and applyCentralForce on the cart "
                      "before each step, from the starting velocities and the step's starting "
                      "time (explicit)");
  }
  return {std::move(sim), "", std::move(info)};
}

BuildResult build(const Scenario& s, const Variant& variant, double dt,
                  const EngineOptions& options) {
  check_engine_options(kEngineName, options, variant.options);
  check_double_precision();
  if (variant.name == "multibody")
    return build_multibody(s, dt);  // options checked above: it takes none
  return build_rigidbody(s, dt, options);
}

// The options btRigidBody takes (their ranges are build_rigidbody's own).
constexpr OptionSpec kRigidbodyOptions[] = {{"iterations", 1.0, 100000.0, true},
                                            {"erp", 0.0, 1.0, false}};

constexpr Variant kVariants[] = {
    // Against core's semi-implicit Euler over 10 s of `paper` at dt 1e-3:
    // 4.4e-16 rad (3.0e-15 on large-amplitude): round-off.
    {"multibody",
     "btMultiBody (Featherstone, reduced coordinates): fixed base, revolute and prismatic links", 1,
     // Damping explicit (joint torques of the step's start): over 20 s of
     // `damped` at dt 1e-3, 1.2e-16 rad from core's step with explicit
     // damping, 1.5e-4 from the one with implicit damping.
     Scheme::kSemiImplicitEuler, 1e-13, 0.0, false, DampingScheme::kExplicit},
    // Trap (ERP position correction, README). Against core's semi-implicit
    // Euler over 10 s of `paper` at dt 1e-3: 3.9e-7 rad. Each step moves the
    // bob's centre along the tangent, off the circle by L (thetadot dt)^2 / 2;
    // the ERP (0.2) pulls it back over the next steps, so the pendulum runs
    // about 1.7e-7 m long (the pivot drift reported), and theta differs by
    // about that over L. It scales as dt^2 (3.9e-9 rad at dt 1e-4) and falls
    // with the ERP (6.5e-8 at ERP 1); solver iterations (10 or 100) do not
    // change it. An adapter bug (sign, inertia, force timing) gives 1e-4 rad or
    // more.
    {"rigidbody",
     "btRigidBody's held by a btHingeConstraint and a btSliderConstraint (sequential impulses)", 1,
     // Damping explicit (body loads of the step's start): over 20 s of
     // `damped` at dt 1e-3, 9.7e-8 rad from core's step with explicit
     // damping (the ERP correction), 1.5e-4 from the one with implicit damping.
     Scheme::kSemiImplicitEuler, 1e-6, 0.0, false, DampingScheme::kExplicit, kRigidbodyOptions},
};

}  // namespace

const Engine& engine() {
  static const Engine kEngine{
      "bullet", "Bullet 3.24 in double precision: btMultiBody and btRigidBody", kVariants, &build};
  return kEngine;
}

}  // namespace modalbench::engines::bullet
