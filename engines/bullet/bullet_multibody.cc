// bullet:multibody: btMultiBody (Featherstone, reduced coordinates) in a
// btMultiBodyDynamicsWorld, the spring, damping and forcing as joint torques.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "engines/bullet/bullet_simulation.h"
#include "engines/geometry_check.h"

namespace modalbench::engines::bullet {

namespace {

class MultibodySimulation;
using MultibodyBase =
    BulletSimulation<MultibodySimulation, btMultiBodyDynamicsWorld, btMultiBodyConstraintSolver>;

class MultibodySimulation final : public MultibodyBase {
 public:
  MultibodySimulation(const Scenario& s, double dt) : MultibodyBase(s, dt) {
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

    check_geometry();
    set_state(s.initial_state());
  }

  ~MultibodySimulation() override { world_->removeMultiBody(body_.get()); }
  MultibodySimulation(const MultibodySimulation&) = delete;
  MultibodySimulation& operator=(const MultibodySimulation&) = delete;

  void set_state(const State& state) override {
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
    return {body_->getJointPos(kPendulum), body_->getJointPos(kCart), body_->getJointVel(kPendulum),
            body_->getJointVel(kCart)};
  }

 private:
  friend MultibodyBase;
  static constexpr int kPendulum = 0;
  static constexpr int kCart = 1;

  // The loads of a step from time t, before Bullet's step.
  void apply_loads(double t) {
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

  // Destroyed after the destructor has taken it out of the world, and
  // before the base's world.
  std::unique_ptr<btMultiBody> body_;
};

}  // namespace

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

}  // namespace modalbench::engines::bullet
