// bullet:rigidbody: btRigidBody's held by a hinge and a slider in a
// btDiscreteDynamicsWorld, the spring, damping and forcing as body loads.
#include <BulletCollision/CollisionShapes/btEmptyShape.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "core/spherical.h"
#include "engines/bullet/bullet_simulation.h"
#include "engines/geometry_check.h"
#include "engines/maximal_coordinates.h"

namespace modalbench::engines::bullet {

namespace {

struct RigidbodySettings {
  int iterations = 10;  // Bullet's default
  double erp = 0.2;     // Bullet's default for joints
};

class RigidbodySimulation;
using RigidbodyBase = BulletSimulation<RigidbodySimulation, btDiscreteDynamicsWorld,
                                       btSequentialImpulseConstraintSolver>;

class RigidbodySimulation final : public RigidbodyBase {
 public:
  RigidbodySimulation(const Scenario& s, double dt, const RigidbodySettings& settings)
      : RigidbodyBase(s, dt),
        ball_(s.parameters.joint == Joint::kBall),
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
    // Trap (inertia, docs/engine-traps.md): the bob's inertia about its
    // own centre (zero inertia is refused before this point: btRigidBody would
    // make it infinite).
    const double icm = bob_inertia_cm(p_);
    bob_ = make_body(p_.m1, btVector3(icm, icm, icm), btVector3(0, 0, -p_.L));
    // The cart's rotational inertia plays no part: the slider locks it.
    cart_ = make_body(p_.m2, btVector3(1, 1, 1), btVector3(0, 0, -p_.a));

    // The hinge at the pivot (the world origin), L above the bob's centre.
    // Trap (sign, docs/engine-traps.md): about (0, -1, 0), so that
    // positive theta swings the bob towards +x (a hinge about +y swings it
    // towards -x).
    // The spherical system (README, "Ball joint"): a btPoint2PointConstraint
    // instead, the same point L above the bob's centre held at the pivot,
    // with no axis.
    if (ball_) {
      ball_joint_ = std::make_unique<btPoint2PointConstraint>(
          *bob_, *ground_, btVector3(0, 0, p_.L), btVector3(0, 0, 0));
    } else {
      hinge_ = std::make_unique<btHingeConstraint>(*bob_, *ground_, btVector3(0, 0, p_.L),
                                                   btVector3(0, 0, 0), btVector3(0, -1, 0),
                                                   btVector3(0, -1, 0));
    }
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
    world_->addConstraint(pivot_joint(), true);
    world_->addConstraint(slider_.get(), true);

    if (ball_) {
      check_ball_geometry();
    } else {
      check_geometry();
    }
    set_state(s.initial_state());
  }

  ~RigidbodySimulation() override {
    // The world's destructor touches the bodies' broadphase proxies: take
    // everything out of it before anything is destroyed.
    world_->removeConstraint(slider_.get());
    world_->removeConstraint(pivot_joint());
    world_->removeRigidBody(cart_.get());
    world_->removeRigidBody(bob_.get());
  }
  RigidbodySimulation(const RigidbodySimulation&) = delete;
  RigidbodySimulation& operator=(const RigidbodySimulation&) = delete;

  void set_state(const State& state) override {
    if (ball_) {
      set_ball_state(state);
      return;
    }
    const PlanarState s = planar_state(state);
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
    reset_counters();
  }

  State state() const override {
    if (ball_) return ball_state();
    // theta from where the bob is, thetadot from its rotation about the
    // hinge axis (0, -1, 0): the joints are constraints here, not
    // coordinates, and the hinge's own angle is relative to the pose at
    // construction.
    const btVector3& c = bob_->getCenterOfMassPosition();
    return {std::atan2(c.x(), -c.z()), cart_->getCenterOfMassPosition().x(),
            -bob_->getAngularVelocity().y(), cart_->getLinearVelocity().x()};
  }

  // The bob's angular velocity about the rod, omega . u, as Bullet holds it.
  double spin() const override {
    if (!ball_) return 0.0;
    const btVector3& c = bob_->getCenterOfMassPosition();
    const btVector3& w = bob_->getAngularVelocity();
    const double b[3] = {c.x(), c.y(), c.z()};
    const double omega[3] = {w.x(), w.y(), w.z()};
    return spin_about(b, omega);
  }

  std::optional<ConstraintDrift> constraint_drift() const override {
    const btVector3& c = bob_->getCenterOfMassPosition();
    const btVector3& cart = cart_->getCenterOfMassPosition();
    return ConstraintDrift{c.length() - p_.L, std::hypot(cart.y(), cart.z() + p_.a)};
  }

 private:
  friend RigidbodyBase;

  // The loads of a step from time t, before Bullet's step.
  void apply_loads(double t) {
    // The spring, between its attachment points: P on the bob, a from the
    // pivot along the rod (L - a above the bob's centre, in the bob's own
    // frame), and the cart's centre; horizontal, so its elongation is the
    // difference of their x. The forces are those of the step's starting
    // state, applied fresh before every step.
    // Trap (forces cleared or kept by the step, docs/engine-traps.md): the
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
  }

  // The damping and the forcing (docs/model.md) as the body loads whose
  // virtual work is that of the generalised forces Q_theta = -c_theta
  // thetadot + T0 sin(Omega t) and Q_x = -c_x xdot + F0 sin(Omega t): a
  // torque Q_theta about the hinge's axis (0, -1, 0) on the bob (the bob
  // turns by theta about it; Trap (sign, docs/engine-traps.md)), and a
  // force Q_x along x at the cart's centre. thetadot and xdot are those of
  // the step's start, read as state() reads them, t the step's starting
  // time; Bullet holds them through its one Euler step like the spring:
  // explicit damping (Variant::damping). Not added for a system with
  // neither, so that its step holds the spring alone.
  void add_damping_and_forcing(double t) {
    const Accelerations f = forcing(p_, t);
    if (ball_) {
      // The ball joint's damper (docs/model.md, section 10): the torque
      // -c_theta omega on the bob, its whole angular velocity relative to
      // the fixed pivot at the step's start; the cart as on the hinge. T0
      // is refused at build.
      bob_->applyTorque(-p_.c_theta * bob_->getAngularVelocity());
      cart_->applyCentralForce(btVector3(f.x - p_.c_x * cart_->getLinearVelocity().x(), 0, 0));
      return;
    }
    const double thetadot = -bob_->getAngularVelocity().y();
    const double xdot = cart_->getLinearVelocity().x();
    bob_->applyTorque(btVector3(0, -(f.theta - p_.c_theta * thetadot), 0));
    cart_->applyCentralForce(btVector3(f.x - p_.c_x * xdot, 0, 0));
  }

  btTypedConstraint* pivot_joint() const {
    return ball_ ? static_cast<btTypedConstraint*>(ball_joint_.get()) : hinge_.get();
  }

  // The ball joint's state: the bob's centre at L u(theta, phi), moving at
  // L du/dt, turning at u x du/dt (no spin about the rod), oriented by
  // R_y(-theta) R_x(phi), which takes its +z (towards P and the pivot) to -u
  // and is the hinge's rotation at phi = 0; the cart as on the hinge.
  void set_ball_state(const State& state) {
    if (state.dof() != 3) {
      throw std::logic_error(
          fmt::format("Bullet adapter (rigidbody): a ball joint's state has 3 coordinates, not {}",
                      state.dof()));
    }
    const double theta = state.q(spherical::kTheta);
    const double phi = state.q(spherical::kPhi);
    const BallPose pose =
        ball_pose(p_.L, theta, phi, state.qdot(spherical::kTheta), state.qdot(spherical::kPhi));
    btTransform bob;
    bob.setIdentity();
    bob.setRotation(btQuaternion(btVector3(0, -1, 0), theta) *
                    btQuaternion(btVector3(1, 0, 0), phi));
    bob.setOrigin(p_.L * btVector3(pose.u[0], pose.u[1], pose.u[2]));
    bob_->setCenterOfMassTransform(bob);
    bob_->setLinearVelocity(btVector3(pose.velocity[0], pose.velocity[1], pose.velocity[2]));
    bob_->setAngularVelocity(
        btVector3(pose.angular_velocity[0], pose.angular_velocity[1], pose.angular_velocity[2]));
    btTransform cart;
    cart.setIdentity();
    cart.setOrigin(btVector3(state.q(spherical::kX), 0, -p_.a));
    cart_->setCenterOfMassTransform(cart);
    cart_->setLinearVelocity(btVector3(state.qdot(spherical::kX), 0, 0));
    cart_->setAngularVelocity(btVector3(0, 0, 0));
    bob_->clearForces();
    cart_->clearForces();
    ball_branch_ = theta;
    reset_counters();
  }

  // (theta, phi) and their rates from the bob's centre and its velocity
  // (read_spherical_pendulum), x and xdot from the cart.
  State ball_state() const {
    const btVector3& c = bob_->getCenterOfMassPosition();
    const btVector3& v = bob_->getLinearVelocity();
    const double b[3] = {c.x(), c.y(), c.z()};
    const double bv[3] = {v.x(), v.y(), v.z()};
    State s(3);
    s.q(spherical::kTheta) = ball_branch_;
    read_spherical_pendulum(b, bv, s);
    s.q(spherical::kX) = cart_->getCenterOfMassPosition().x();
    s.qdot(spherical::kX) = cart_->getLinearVelocity().x();
    ball_branch_ = s.q(spherical::kTheta);
    return s;
  }

  // Trap (sign, docs/engine-traps.md), for the ball joint: on a test pose
  // out of the x-z plane, the bob's centre must be at L u, the joint's pivot
  // on the bob at the world's origin and at rest, P at a u, the cart on its
  // rail, no spin; and the state must read back.
  void check_ball_geometry() {
    const State test{0.3, -0.2, 0.05, 0.7, 0.4, -0.2};
    set_state(test);
    const BallPose pose = ball_pose(p_.L, test.q(0), test.q(1), test.qdot(0), test.qdot(1));
    const btVector3 u(pose.u[0], pose.u[1], pose.u[2]);
    const double tol = 1e-12 * (1.0 + p_.L);
    const btTransform& bob = bob_->getCenterOfMassTransform();
    const btVector3 pivot = bob * ball_joint_->getPivotInA();
    const btVector3 pivot_velocity = bob_->getVelocityInLocalPoint(pivot - bob.getOrigin());
    const btVector3 p = bob.getOrigin() + bob.getBasis() * btVector3(0, 0, p_.L - p_.a);
    const State q = state();
    bool ok = near(bob.getOrigin(), p_.L * u, tol) && near(pivot, btVector3(0, 0, 0), tol) &&
              near(ball_joint_->getPivotInB(), btVector3(0, 0, 0), tol) &&
              pivot_velocity.length() <= tol && near(p, p_.a * u, tol) &&
              near(cart_->getCenterOfMassPosition(), btVector3(test.q(2), 0, -p_.a), tol) &&
              std::abs(spin()) <= 1e-12;
    for (std::size_t i = 0; i < test.values().size(); ++i) {
      ok = ok && std::abs(q[i] - test[i]) <= 1e-12;
    }
    if (!ok) {
      throw sign_convention_error(
          "Bullet adapter (rigidbody, ball joint)", test.q(0), test.q(2),
          fmt::format("the bob is at {}, the joint's pivot at {}, P at {}, the spin {} rad/s, "
                      "and the state reads ({}, {}, {}, {}, {}, {})",
                      vector_text(bob.getOrigin()), vector_text(pivot), vector_text(p), spin(),
                      q[0], q[1], q[2], q[3], q[4], q[5]));
    }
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

  // Trap (sign, docs/engine-traps.md): on a test pose, the bob's centre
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
    const PlanarState q = state();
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
      throw sign_convention_error(
          "Bullet adapter (rigidbody)", kTestPose.theta, kTestPose.x,
          fmt::format("the bob is at {}, the hinge's pivot at {} with axis {}, P at {}, the cart "
                      "at {}, and the state reads ({}, {}, {}, {})",
                      vector_text(bob.getOrigin()), vector_text(pivot), vector_text(axis),
                      vector_text(p), vector_text(cart_->getCenterOfMassPosition()), q.theta, q.x,
                      q.thetadot, q.xdot));
    }
  }

  // Destroyed in reverse order, after the destructor has emptied the world
  // and before the base's world: the joints, the bodies, the shape.
  bool ball_;  // the spherical system: a point-to-point joint
  // The branch theta is unwrapped onto: the last read's (state() is const).
  mutable double ball_branch_ = 0.0;
  std::unique_ptr<btEmptyShape> shape_;
  std::unique_ptr<btRigidBody> ground_;
  std::unique_ptr<btRigidBody> bob_;
  std::unique_ptr<btRigidBody> cart_;
  std::unique_ptr<btHingeConstraint> hinge_;             // the planar system's
  std::unique_ptr<btPoint2PointConstraint> ball_joint_;  // the spherical system's
  std::unique_ptr<btSliderConstraint> slider_;
};

}  // namespace

BuildResult build_rigidbody(const Scenario& s, double dt, const EngineOptions& options) {
  RigidbodySettings settings;
  settings.iterations = static_cast<int>(
      integer_option(kEngineName, options, "iterations", settings.iterations, 1, 100000));
  settings.erp = number_option(kEngineName, options, "erp", settings.erp, 0.0, 1.0);
  if (std::string refusal = check_dt(dt); !refusal.empty()) return {nullptr, refusal, {}};
  // Trap (zero inertia, docs/engine-traps.md): btRigidBody takes a zero
  // principal inertia as infinite (the bob could not turn): a different
  // system, silently. Refused here, before Bullet is called.
  if (std::string why = zero_inertia_refusal(
          s,
          "btRigidBody treats a zero rotational inertia as infinite (bullet:multibody does not)");
      !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  if (std::string why = ball_torque_refusal(s, "Bullet's ball joint"); !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  auto sim = std::make_unique<RigidbodySimulation>(s, dt, settings);
  EngineInfo info = common_info(dt);
  info.insert(
      info.end(),
      {
          {"integrator", "btDiscreteDynamicsWorld: semi-implicit Euler, sequential-impulse joints"},
          {"joints", s.parameters.joint == Joint::kBall
                         ? "btPoint2PointConstraint, btSliderConstraint"
                         : "btHingeConstraint, btSliderConstraint"},
          {"solver_iterations", fmt::format("{}", settings.iterations)},
          {"erp", fmt::format("{}", settings.erp)},
          {"spring", "forces at the attachment points, of the step's starting state"},
          {"sleeping", "disabled (DISABLE_DEACTIVATION)"},
      });
  if (s.parameters.joint == Joint::kBall && (is_damped(s.parameters) || is_forced(s.parameters))) {
    info.emplace_back("joint_damping_and_forcing",
                      "applyTorque -c_theta omega on the bob and applyCentralForce on the cart "
                      "before each step, from the starting velocities and the step's starting "
                      "time (explicit)");
  } else if (is_damped(s.parameters) || is_forced(s.parameters)) {
    info.emplace_back("joint_damping_and_forcing",
                      "applyTorque on the bob about (0, -1, 0) and applyCentralForce on the cart "
                      "before each step, from the starting velocities and the step's starting "
                      "time (explicit)");
  }
  return {std::move(sim), "", std::move(info)};
}

}  // namespace modalbench::engines::bullet
