// bullet:multibody: btMultiBody (Featherstone, reduced coordinates) in a
// btMultiBodyDynamicsWorld, the spring, damping and forcing as joint torques.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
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

class MultibodySimulation;
using MultibodyBase =
    BulletSimulation<MultibodySimulation, btMultiBodyDynamicsWorld, btMultiBodyConstraintSolver>;

class MultibodySimulation final : public MultibodyBase {
 public:
  MultibodySimulation(const Scenario& s, double dt)
      : MultibodyBase(s, dt), ball_(s.parameters.joint == Joint::kBall) {
    world_->setGravity(btVector3(0, 0, -p_.g));

    // A fixed base at the pivot (the world origin); it cannot sleep.
    body_ = std::make_unique<btMultiBody>(2, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                          /*canSleep=*/false);
    body_->setBasePos(btVector3(0, 0, 0));
    body_->setWorldToBaseRot(btQuaternion::getIdentity());
    // Link 0, the pendulum: a revolute joint at the pivot.
    // Trap (sign, docs/engine-traps.md): a hinge about +y swings the bob
    // towards -x; about (0, -1, 0) positive theta swings it towards +x
    // (checked below).
    // Trap (inertia, docs/engine-traps.md): the bob's inertia about its own
    // centre, which is L below the pivot; Bullet adds m1 L^2 itself. The rod is
    // massless. Trap (zero inertia, docs/engine-traps.md): bob_radius = 0
    // gives a zero inertia, which btMultiBody handles right (its joint-space
    // inertia is m1 L^2 > 0).
    const double icm = bob_inertia_cm(p_);
    if (ball_) {
      // The spherical system (README, "Ball joint"): a spherical link at
      // the pivot instead, its joint position the link's orientation (a
      // quaternion), its joint velocity the link's angular velocity in its
      // own frame (three dofs), the bob's centre L below the pivot along the
      // link's -z.
      body_->setupSpherical(kPendulum, p_.m1, btVector3(icm, icm, icm), -1,
                            btQuaternion::getIdentity(), btVector3(0, 0, 0), btVector3(0, 0, -p_.L),
                            true);
    } else {
      body_->setupRevolute(kPendulum, p_.m1, btVector3(icm, icm, icm), -1,
                           btQuaternion::getIdentity(), btVector3(0, -1, 0), btVector3(0, 0, 0),
                           btVector3(0, 0, -p_.L), true);
    }
    // Link 1, the cart: a prismatic joint along x on the rail at z = -a.
    // Its rotational inertia plays no part (the joint allows no rotation);
    // gravity on it is normal to the joint and does no work.
    body_->setupPrismatic(kCart, p_.m2, btVector3(1, 1, 1), -1, btQuaternion::getIdentity(),
                          btVector3(1, 0, 0), btVector3(0, 0, -p_.a), btVector3(0, 0, 0), true);
    body_->finalizeMultiDof();
    // Trap (btMultiBody's default damping, README): btMultiBody applies
    // linear and angular damping 0.04 by default, which drains the
    // pendulum's energy: off.
    body_->setLinearDamping(0.0);
    body_->setAngularDamping(0.0);
    // Trap (joint speed cap, README): it clamps every joint speed to
    // maxCoordinateVelocity (default 100): the cap is removed (infinity), so no
    // speed is ever clipped, and a diverging run still shows as divergence.
    body_->setMaxCoordinateVelocity(std::numeric_limits<double>::infinity());
    // Trap (btMultiBody's RK4, README): its RK4 re-evaluates gravity at its
    // stages but holds the user joint torques (the spring) through them: first
    // order and worse than its Euler, so it is not offered. Semi-implicit Euler
    // it is.
    body_->useRK4Integration(false);
    body_->setHasSelfCollision(false);
    // No colliders are attached: nothing collides, no broadphase pair.
    world_->addMultiBody(body_.get());

    if (ball_) {
      check_ball_geometry();
    } else {
      check_geometry();
    }
    set_state(s.initial_state());
  }

  ~MultibodySimulation() override { world_->removeMultiBody(body_.get()); }
  MultibodySimulation(const MultibodySimulation&) = delete;
  MultibodySimulation& operator=(const MultibodySimulation&) = delete;

  void set_state(const State& state) override {
    if (ball_) {
      set_ball_state(state);
      return;
    }
    const PlanarState s = planar_state(state);
    // The joint coordinates are theta and x themselves (the axis gives
    // docs/model.md's sign). setJointPos updates the links' cached frames.
    body_->setJointPos(kPendulum, s.theta);
    body_->setJointPos(kCart, s.x);
    body_->setJointVel(kPendulum, s.thetadot);
    body_->setJointVel(kCart, s.xdot);
    body_->clearForcesAndTorques();
    body_->clearConstraintForces();
    world_->forwardKinematics();
    reset_counters();
  }

  State state() const override {
    if (ball_) return ball_state();
    return {body_->getJointPos(kPendulum), body_->getJointPos(kCart), body_->getJointVel(kPendulum),
            body_->getJointVel(kCart)};
  }

 private:
  friend MultibodyBase;
  static constexpr int kPendulum = 0;
  static constexpr int kCart = 1;

  // The loads of a step from time t, before Bullet's step.
  void apply_loads(double t) {
    if (ball_) {
      apply_ball_loads(t);
      return;
    }
    // The spring: a joint torque on theta and a joint force on x, from the
    // state at the start of the step.
    // Trap (forces cleared or kept by the step, docs/engine-traps.md):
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
  }

  // The damping and the forcing (docs/model.md). Trap (joint damping unused,
  // README): btMultibodyLink::m_jointDamping is not used by Bullet 3.24 (its
  // header: "User can apply manual damping"), so the generalised forces
  // -c_theta thetadot + T0 sin(Omega t) and -c_x xdot + F0 sin(Omega t) are
  // joint torques, from the joint velocities at the start of the step and the
  // step's starting time t, held through Bullet's one Euler step like the
  // spring: explicit damping (Variant::damping). Not added for a system with
  // neither, so that its step holds the spring alone.
  void add_damping_and_forcing(double t) {
    const Accelerations f = forcing(p_, t);
    body_->addJointTorque(kPendulum, f.theta - p_.c_theta * body_->getJointVel(kPendulum));
    body_->addJointTorque(kCart, f.x - p_.c_x * body_->getJointVel(kCart));
  }

  // The ball joint's orientation R (the link's, from its frame to the
  // world's) as its joint position holds it.
  btQuaternion ball_rotation() const {
    const btScalar* q = body_->getJointPosMultiDof(kPendulum);
    return {q[0], q[1], q[2], q[3]};
  }

  // The link's angular velocity in its own frame, the joint velocity.
  btVector3 ball_local_omega() const {
    const btScalar* w = body_->getJointVelMultiDof(kPendulum);
    return {w[0], w[1], w[2]};
  }

  // The ball joint's state: the link turned by R = R_y(-theta) R_x(phi),
  // which takes its -z (the pivot to the bob's centre) to u and is the
  // hinge's rotation at phi = 0, turning at u x du/dt (no spin about the
  // rod) given in its own frame, R^T (u x du/dt); the cart as on the hinge.
  void set_ball_state(const State& state) {
    if (state.dof() != 3) {
      throw std::logic_error(
          fmt::format("Bullet adapter (multibody): a ball joint's state has 3 coordinates, not {}",
                      state.dof()));
    }
    const double theta = state.q(spherical::kTheta);
    const double phi = state.q(spherical::kPhi);
    const BallPose pose =
        ball_pose(p_.L, theta, phi, state.qdot(spherical::kTheta), state.qdot(spherical::kPhi));
    const btQuaternion r =
        btQuaternion(btVector3(0, -1, 0), theta) * btQuaternion(btVector3(1, 0, 0), phi);
    const double q[4] = {r.x(), r.y(), r.z(), r.w()};
    const btVector3 local = quatRotate(
        r.inverse(),
        btVector3(pose.angular_velocity[0], pose.angular_velocity[1], pose.angular_velocity[2]));
    const double w[3] = {local.x(), local.y(), local.z()};
    body_->setJointPosMultiDof(kPendulum, q);
    body_->setJointVelMultiDof(kPendulum, w);
    body_->setJointPos(kCart, state.q(spherical::kX));
    body_->setJointVel(kCart, state.qdot(spherical::kX));
    body_->clearForcesAndTorques();
    body_->clearConstraintForces();
    world_->forwardKinematics();
    ball_branch_ = theta;
    reset_counters();
  }

  // (theta, phi) and their rates from the bob's centre b = R (0, 0, -L) and
  // its velocity omega x b, omega = R omega_local (read_spherical_pendulum);
  // x and xdot the prismatic joint's.
  State ball_state() const {
    const btQuaternion r = ball_rotation();
    const btVector3 c = quatRotate(r, btVector3(0, 0, -p_.L));
    const btVector3 v = quatRotate(r, ball_local_omega()).cross(c);
    const double b[3] = {c.x(), c.y(), c.z()};
    const double bv[3] = {v.x(), v.y(), v.z()};
    State s(3);
    s.q(spherical::kTheta) = ball_branch_;
    read_spherical_pendulum(b, bv, s);
    s.q(spherical::kX) = body_->getJointPos(kCart);
    s.qdot(spherical::kX) = body_->getJointVel(kCart);
    ball_branch_ = s.q(spherical::kTheta);
    return s;
  }

 public:
  // The spin, omega . u: in the link's frame u is (0, 0, -1), so it is
  // minus the joint velocity's z.
  double spin() const override { return ball_ ? -ball_local_omega().z() : 0.0; }

 private:
  // The ball joint's loads of a step from time t: the spring's moment about
  // the pivot, (a u) x (k e, 0, 0) with e = x - a u_x, and the damper's
  // -c_theta omega, as the spherical joint's generalised force (the torque
  // in the link's frame, dual to its joint velocity); the spring's and the
  // forcing's force and the cart's damping on the prismatic joint, as on
  // the hinge. All from the step's starting state. T0 is refused at build.
  void apply_ball_loads(double t) {
    const btQuaternion r = ball_rotation();
    const btVector3 u = quatRotate(r, btVector3(0, 0, -1));
    const double elongation = body_->getJointPos(kCart) - p_.a * u.x();
    btVector3 torque =
        quatRotate(r.inverse(), (p_.a * u).cross(btVector3(p_.k * elongation, 0, 0)));
    double cart = -p_.k * elongation;
    if (damped_or_forced_) {
      torque -= p_.c_theta * ball_local_omega();
      cart += forcing(p_, t).x - p_.c_x * body_->getJointVel(kCart);
    }
    for (int i = 0; i < 3; ++i) body_->addJointTorqueMultiDof(kPendulum, i, torque[i]);
    body_->addJointTorque(kCart, cart);
  }

  // Trap (sign, docs/engine-traps.md), for the ball joint: on a test pose
  // out of the x-z plane, Bullet's own kinematics (localPosToWorld,
  // compTreeLinkVelocities) must put the bob's centre at L u moving at L
  // du/dt, turning with no spin, the cart at (x, 0, -a) moving at xdot; and
  // the state must read back.
  void check_ball_geometry() {
    const State test{0.3, -0.2, 0.05, 0.7, 0.4, -0.2};
    set_state(test);
    const BallPose pose = ball_pose(p_.L, test.q(0), test.q(1), test.qdot(0), test.qdot(1));
    const btVector3 u(pose.u[0], pose.u[1], pose.u[2]);
    const btVector3 bob = body_->localPosToWorld(kPendulum, btVector3(0, 0, 0));
    const btVector3 cart = body_->localPosToWorld(kCart, btVector3(0, 0, 0));
    btVector3 omega[3];
    btVector3 vel[3];
    body_->compTreeLinkVelocities(omega, vel);  // [1 + link], in each link's frame
    const btVector3 bob_velocity = body_->localDirToWorld(kPendulum, vel[1 + kPendulum]);
    const btVector3 bob_omega = body_->localDirToWorld(kPendulum, omega[1 + kPendulum]);
    const btVector3 cart_velocity = body_->localDirToWorld(kCart, vel[1 + kCart]);
    const State q = state();
    const double tol = 1e-12 * (1.0 + p_.L);
    bool ok =
        near(bob, p_.L * u, tol) && near(cart, btVector3(test.q(2), 0, -p_.a), tol) &&
        near(bob_velocity, btVector3(pose.velocity[0], pose.velocity[1], pose.velocity[2]), tol) &&
        near(
            bob_omega,
            btVector3(pose.angular_velocity[0], pose.angular_velocity[1], pose.angular_velocity[2]),
            1e-12) &&
        near(cart_velocity, btVector3(test.qdot(2), 0, 0), 1e-12) && std::abs(spin()) <= 1e-12;
    for (std::size_t i = 0; i < test.values().size(); ++i) {
      ok = ok && std::abs(q[i] - test[i]) <= 1e-12;
    }
    if (!ok) {
      throw sign_convention_error(
          "Bullet adapter (multibody, ball joint)", test.q(0), test.q(2),
          fmt::format("the bob is at {} moving at {} turning at {}, the cart at {}, the spin {} "
                      "rad/s, and the state reads ({}, {}, {}, {}, {}, {})",
                      vector_text(bob), vector_text(bob_velocity), vector_text(bob_omega),
                      vector_text(cart), spin(), q[0], q[1], q[2], q[3], q[4], q[5]));
    }
  }

  // Trap (sign, docs/engine-traps.md): on a test pose, the bob's centre
  // must be at (L sin theta, 0, -L cos theta) and the cart at (x, 0, -a).
  void check_geometry() {
    body_->setJointPos(kPendulum, kTestPose.theta);
    body_->setJointPos(kCart, kTestPose.x);
    const btVector3 bob = body_->localPosToWorld(kPendulum, btVector3(0, 0, 0));
    const btVector3 cart = body_->localPosToWorld(kCart, btVector3(0, 0, 0));
    const double tol = 1e-12 * (1.0 + p_.L);
    if (!near(bob, bob_centre(p_, kTestPose.theta), tol) ||
        !near(cart, btVector3(kTestPose.x, 0, -p_.a), tol)) {
      throw sign_convention_error(
          "Bullet adapter (multibody)", kTestPose.theta, kTestPose.x,
          fmt::format("the bob is at {} and the cart at {}", vector_text(bob), vector_text(cart)));
    }
  }

  bool ball_;  // the spherical system: a spherical link instead of the revolute
  // The branch theta is unwrapped onto: the last read's (state() is const).
  mutable double ball_branch_ = 0.0;
  // Destroyed after the destructor has taken it out of the world, and
  // before the base's world.
  std::unique_ptr<btMultiBody> body_;
};

}  // namespace

BuildResult build_multibody(const Scenario& s, double dt) {
  if (std::string refusal = check_dt(dt); !refusal.empty()) return {nullptr, refusal, {}};
  const bool ball = s.parameters.joint == Joint::kBall;
  if (std::string why = ball_torque_refusal(s, "Bullet's spherical link"); !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  auto sim = std::make_unique<MultibodySimulation>(s, dt);
  EngineInfo info = common_info(dt);
  if (ball) info.emplace_back("joint", "spherical link (setupSpherical), quaternion position");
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

}  // namespace modalbench::engines::bullet
