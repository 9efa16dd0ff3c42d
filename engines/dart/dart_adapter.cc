// The DART adapter: one skeleton of two trees hanging from the world, the
// pendulum on a revolute joint and the cart on a prismatic joint, in reduced
// (joint) coordinates; the spring as generalised forces on the two joints.
// It steps with World::step, DART's own (and only) stepping: semi-implicit
// Euler. Each trap is handled where a comment names it: Trap (<name>, README)
// for DART's own, listed in engines/dart/README.md, and
// Trap (<name>, docs/engine-traps.md) for those every engine sets.
#include "engines/dart/dart_adapter.h"

#include <dart/config.hpp>
#include <dart/constraint/ConstraintSolver.hpp>
#include <dart/dynamics/BallJoint.hpp>
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/Inertia.hpp>
#include <dart/dynamics/PrismaticJoint.hpp>
#include <dart/dynamics/RevoluteJoint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/simulation/World.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engines/ball_joint_coordinates.h"
#include "engines/geometry_check.h"

namespace modalbench::engines::dart {

namespace {

namespace dd = ::dart::dynamics;
namespace ds = ::dart::simulation;

constexpr std::string_view kEngineName = "dart";

// The test pose of the build-time geometry checks (rad, m, rad/s, m/s).
constexpr PlanarState kTestPose{0.3, 0.05, 0.7, -0.2};

std::string vector_text(const Eigen::Vector3d& v) {
  return fmt::format("({:.17g}, {:.17g}, {:.17g})", v.x(), v.y(), v.z());
}

/// The pendulum-spring-cart as one DART skeleton.
class Model {
 public:
  explicit Model(const Parameters& p) : p_(p), skeleton_(dd::Skeleton::create("modalbench")) {
    // The pendulum: a revolute joint from the world at the pivot (the world
    // origin). Its body's frame is the pivot; the bob's centre of mass is L
    // below it in that frame. Trap (sign, docs/engine-traps.md): a hinge
    // about +y swings the bob towards -x; about (0, -1, 0) positive theta
    // swings it towards +x (checked below).
    dd::RevoluteJoint::Properties pendulum_joint;
    pendulum_joint.mAxis = Eigen::Vector3d(0.0, -1.0, 0.0);
    dd::BodyNode::Properties pendulum_body;
    pendulum_body.mIsCollidable = false;
    // Trap (inertia, docs/engine-traps.md): DART's Inertia takes the
    // moment about the centre of mass, here the bob's own 2/5 m1 r^2; DART
    // adds m1 L^2 through the offset of the centre.
    // Trap (default inertia, README): a BodyNode's default inertia is 1 kg
    // with a moment of identity (1 kg m^2, far above this bob's), so every
    // field is set.
    // Trap (zero-moment warnings, README): bob_radius = 0 gives a zero
    // moment, for which DART prints warnings to stderr ("Results might not
    // by physically accurate") and then models it right: its articulated-
    // body algorithm needs only the joint's inertia, m1 L^2 > 0. Built, not
    // refused.
    const double icm = bob_inertia_cm(p_);
    pendulum_body.mInertia =
        dd::Inertia(p_.m1, Eigen::Vector3d(0.0, 0.0, -p_.L), icm * Eigen::Matrix3d::Identity());
    if (p_.joint == Joint::kBall) {
      // The spherical system: DART's BallJoint (three positions, the
      // exponential map of the body's rotation from its parent, here the
      // world at the pivot; three velocities, the body's angular velocity
      // in its own frame), never two revolute joints. Trap (the BallJoint's
      // approximate exponential, README): World::step turns it by
      // R exp(omega dt), whose exponential is a truncated series for a small
      // turn, h + h^3 / 6 at 1e-4 rad.
      dd::BallJoint::Properties ball_joint;
      auto pendulum =
          skeleton_->createJointAndBodyNodePair<dd::BallJoint>(nullptr, ball_joint, pendulum_body);
      ball_joint_ = pendulum.first;
      pendulum_ = pendulum.second;
      ball_joint_->setName(std::string("swing"));
    } else {
      auto pendulum = skeleton_->createJointAndBodyNodePair<dd::RevoluteJoint>(
          nullptr, pendulum_joint, pendulum_body);
      pendulum_joint_ = pendulum.first;
      pendulum_ = pendulum.second;
      // Trap (headers and GCC 12, README): named here, not in the properties:
      // GCC 12 reports a false -Wrestrict on assigning a short literal to their
      // std::string members.
      pendulum_joint_->setName(std::string("theta"));
    }
    pendulum_->setName(std::string("pendulum"));

    // The cart: a prismatic joint from the world along x, its frame on the
    // rail at z = -a. Its rotational inertia plays no part (the joint allows
    // no rotation); gravity on it is normal to the joint and does no work.
    dd::PrismaticJoint::Properties cart_joint;
    cart_joint.mAxis = Eigen::Vector3d(1.0, 0.0, 0.0);
    cart_joint.mT_ParentBodyToJoint = Eigen::Isometry3d::Identity();
    cart_joint.mT_ParentBodyToJoint.translation() = Eigen::Vector3d(0.0, 0.0, -p_.a);
    dd::BodyNode::Properties cart_body;
    cart_body.mIsCollidable = false;
    cart_body.mInertia = dd::Inertia(p_.m2, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
    auto cart =
        skeleton_->createJointAndBodyNodePair<dd::PrismaticJoint>(nullptr, cart_joint, cart_body);
    cart_joint_ = cart.first;
    cart_ = cart.second;
    cart_joint_->setName(std::string("x"));
    cart_->setName(std::string("cart"));

    // DART's joint defaults, set explicitly so that they are said: no joint
    // spring or Coulomb friction, no position limit enforced, the force
    // actuator (the spring's generalised forces are applied as they are).
    // The damping is DART's own joint damping (native): c_theta on the
    // revolute joint, c_x on the prismatic (0, DART's default, when
    // undamped). Trap (implicit joint damping, README): DART integrates it
    // implicitly, the force of the step's new velocities.
    if (ball_joint_ != nullptr) {
      // The ball's damper: DART's joint damping on each of its three
      // velocities, the body-frame angular velocity: -c_theta omega, the
      // ball-joint damper of docs/model.md (isotropic, spin included).
      for (std::size_t i = 0; i < 3; ++i) {
        ball_joint_->setSpringStiffness(i, 0.0);
        ball_joint_->setCoulombFriction(i, 0.0);
        ball_joint_->setDampingCoefficient(i, p_.c_theta);
      }
      ball_joint_->setLimitEnforcement(false);
      ball_joint_->setActuatorType(dd::Joint::FORCE);
      cart_joint_->setSpringStiffness(0, 0.0);
      cart_joint_->setCoulombFriction(0, 0.0);
      cart_joint_->setLimitEnforcement(false);
      cart_joint_->setActuatorType(dd::Joint::FORCE);
    } else {
      for (dd::Joint* j :
           {static_cast<dd::Joint*>(pendulum_joint_), static_cast<dd::Joint*>(cart_joint_)}) {
        j->setSpringStiffness(0, 0.0);
        j->setCoulombFriction(0, 0.0);
        j->setLimitEnforcement(false);
        j->setActuatorType(dd::Joint::FORCE);
      }
      pendulum_joint_->setDampingCoefficient(0, p_.c_theta);
    }
    cart_joint_->setDampingCoefficient(0, p_.c_x);
    // No collision shapes at all: nothing here can collide, with anything
    // or itself (self-collision checking is off, DART's default, too).
    skeleton_->setSelfCollisionCheck(false);
    // Trap (gravity defaults to 9.81, README): a skeleton's gravity, and a
    // world's, default to (0, 0, -9.81), the paper's g, whatever the scenario
    // says: a forgotten setGravity passes every scenario but those with
    // another g. Set on both (World::addSkeleton gives the skeleton the
    // world's).
    skeleton_->setGravity(Eigen::Vector3d(0.0, 0.0, -p_.g));
    skeleton_->setMobile(true);
  }

  const Parameters& parameters() const { return p_; }
  const std::shared_ptr<dd::Skeleton>& skeleton() const { return skeleton_; }

  bool ball() const { return ball_joint_ != nullptr; }

  // The spherical state (theta, phi, x and rates, spin 0): the exponential
  // map of ball::orientation, its zero-spin angular velocity in the body's
  // frame.
  void set_ball_state(const State& s) {
    const ball::Swing w{s.q(0), s.q(1), s.qdot(0), s.qdot(1)};
    const Eigen::Quaterniond q = ball::orientation(w.theta, w.phi);
    ball_joint_->setPositions(dd::BallJoint::convertToPositions(q.toRotationMatrix()));
    ball_joint_->setVelocities(q.conjugate() * ball::angular_velocity(w));
    cart_joint_->setPosition(0, s.q(2));
    cart_joint_->setVelocity(0, s.qdot(2));
    skeleton_->clearInternalForces();
    skeleton_->clearExternalForces();
    skeleton_->resetCommands();
  }

  // u (pivot to bob) and the body's world angular velocity.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> ball_readback() const {
    return {pendulum_->getWorldTransform().linear() * Eigen::Vector3d(0.0, 0.0, -1.0),
            pendulum_->getAngularVelocity()};
  }

  State ball_state() const {
    const auto [u, omega] = ball_readback();
    const ball::Swing w = ball::swing(u, omega);
    return {w.theta,    w.phi,    cart_joint_->getPosition(0),
            w.thetadot, w.phidot, cart_joint_->getVelocity(0)};
  }

  double spin() const {
    const auto [u, omega] = ball_readback();
    return omega.dot(u);
  }

  // The ball joint's spring (docs/model.md, section 10): the horizontal
  // force k e along +x on the rod's point P (a from the pivot along the
  // rod), e = x - x_P, as an external force on the pendulum's body at P
  // (DART takes its moment through the body's Jacobian), and -k e on the
  // cart's joint, with F0 sin(Omega t) on the cart when forced: from the
  // step's starting state, as set_spring_forces. World::step clears both
  // after the step.
  void set_ball_spring_forces(double t) {
    const Eigen::Vector3d station(0.0, 0.0, -p_.a);
    const double px = (pendulum_->getWorldTransform() * station).x();
    const double elongation = cart_joint_->getPosition(0) - px;
    pendulum_->addExtForce(Eigen::Vector3d(p_.k * elongation, 0.0, 0.0), station,
                           /*isForceLocal=*/false, /*isOffsetLocal=*/true);
    double force = -p_.k * elongation;
    if (p_.F0 != 0.0) force += p_.F0 * std::sin(p_.Omega * t);
    cart_joint_->setForce(0, force);
  }

  // Trap (sign, docs/engine-traps.md), for the ball: on a test pose out of
  // the x-z plane the bob's centre must be at L u(theta, phi) moving at
  // L du/dt, P at a u, the cart at (x, 0, -a), and the state must read back
  // with spin 0.
  void check_ball_geometry() {
    const State pose{0.3, -0.2, 0.05, 0.7, -0.4, -0.2};
    set_ball_state(pose);
    const ball::Swing w{pose.q(0), pose.q(1), pose.qdot(0), pose.qdot(1)};
    const Eigen::Vector3d u = ball::direction(w.theta, w.phi);
    const Eigen::Vector3d du = ball::angular_velocity(w).cross(u);
    const Eigen::Vector3d bob = pendulum_->getCOM();
    const Eigen::Vector3d bob_velocity = pendulum_->getCOMLinearVelocity();
    const Eigen::Vector3d p = pendulum_->getWorldTransform() * Eigen::Vector3d(0.0, 0.0, -p_.a);
    const Eigen::Vector3d cart = cart_->getWorldTransform().translation();
    const double tol = 1e-12 * (1.0 + p_.L);
    const State back = ball_state();
    bool reads_back = true;
    for (std::size_t i = 0; i < 6; ++i)
      reads_back = reads_back && std::abs(back[i] - pose[i]) <= tol;
    const bool ok = (bob - p_.L * u).norm() <= tol && (bob_velocity - p_.L * du).norm() <= tol &&
                    (p - p_.a * u).norm() <= tol &&
                    (cart - Eigen::Vector3d(pose.q(2), 0.0, -p_.a)).norm() <= tol && reads_back &&
                    std::abs(spin()) <= tol;
    if (!ok) {
      throw sign_convention_error(
          "DART adapter (ball joint)", pose.q(0), pose.q(2),
          fmt::format("at phi = {} the bob is at {} moving at {}, P at {}, the cart at {}",
                      pose.q(1), vector_text(bob), vector_text(bob_velocity), vector_text(p),
                      vector_text(cart)));
    }
  }

  void set_state(const PlanarState& s) {
    pendulum_joint_->setPosition(0, s.theta);
    cart_joint_->setPosition(0, s.x);
    pendulum_joint_->setVelocity(0, s.thetadot);
    cart_joint_->setVelocity(0, s.xdot);
    skeleton_->clearInternalForces();
    skeleton_->clearExternalForces();
    skeleton_->resetCommands();
  }

  PlanarState state() const {
    return {pendulum_joint_->getPosition(0), cart_joint_->getPosition(0),
            pendulum_joint_->getVelocity(0), cart_joint_->getVelocity(0)};
  }

  // The spring (docs/model.md): horizontal, elongation e = x - a sin(theta); its
  // generalised forces k a cos(theta) e on theta and -k e on x, set (not
  // added) from the skeleton's current positions; with the forcing at time
  // t, the step's start (T0 sin(Omega t) on theta, F0 sin(Omega t) on x),
  // when the scenario is forced. Trap (forcing at the step's start, README):
  // DART has no stages, so the forcing of the step's start is the scheme's.
  void set_spring_forces(double t) {
    const double theta = pendulum_joint_->getPosition(0);
    const double elongation = spring_elongation(p_, theta, cart_joint_->getPosition(0));
    double torque = p_.k * p_.a * std::cos(theta) * elongation;
    double force = -p_.k * elongation;
    if (is_forced(p_)) {
      const Accelerations f = forcing(p_, t);
      torque += f.theta;
      force += f.x;
    }
    pendulum_joint_->setForce(0, torque);
    cart_joint_->setForce(0, force);
  }

  // Trap (sign, docs/engine-traps.md): on a test pose, the bob's centre
  // must be at (L sin theta, 0, -L cos theta) moving at L thetadot
  // (cos theta, 0, sin theta), the spring's point P (a from the pivot along
  // the rod) at (a sin theta, 0, -a cos theta), and the cart at (x, 0, -a)
  // moving at (xdot, 0, 0); the state must read back.
  void check_geometry() {
    set_state(kTestPose);
    const double th = kTestPose.theta;
    const Eigen::Vector3d bob = pendulum_->getCOM();
    const Eigen::Vector3d bob_velocity = pendulum_->getCOMLinearVelocity();
    const Eigen::Vector3d p = pendulum_->getWorldTransform() * Eigen::Vector3d(0.0, 0.0, -p_.a);
    const Eigen::Vector3d cart = cart_->getWorldTransform().translation();
    const Eigen::Vector3d cart_velocity = cart_->getCOMLinearVelocity();
    const double tol = 1e-12 * (1.0 + p_.L);
    const PlanarState q = state();
    const bool ok =
        (bob - Eigen::Vector3d(p_.L * std::sin(th), 0.0, -p_.L * std::cos(th))).norm() <= tol &&
        (bob_velocity -
         kTestPose.thetadot * p_.L * Eigen::Vector3d(std::cos(th), 0.0, std::sin(th)))
                .norm() <= tol &&
        (p - Eigen::Vector3d(p_.a * std::sin(th), 0.0, -p_.a * std::cos(th))).norm() <= tol &&
        (cart - Eigen::Vector3d(kTestPose.x, 0.0, -p_.a)).norm() <= tol &&
        (cart_velocity - Eigen::Vector3d(kTestPose.xdot, 0.0, 0.0)).norm() <= tol && q == kTestPose;
    if (!ok) {
      throw sign_convention_error(
          "DART adapter", kTestPose.theta, kTestPose.x,
          fmt::format("the bob is at {} moving at {}, P at {}, the cart at {} moving at {}",
                      vector_text(bob), vector_text(bob_velocity), vector_text(p),
                      vector_text(cart), vector_text(cart_velocity)));
    }
  }

 private:
  Parameters p_;
  std::shared_ptr<dd::Skeleton> skeleton_;
  // Owned by the skeleton.
  dd::RevoluteJoint* pendulum_joint_ = nullptr;  // null for the ball
  dd::BallJoint* ball_joint_ = nullptr;          // the spherical system's; null for the hinge
  dd::BodyNode* pendulum_ = nullptr;
  dd::PrismaticJoint* cart_joint_ = nullptr;
  dd::BodyNode* cart_ = nullptr;
};

class WorldSimulation final : public Simulation {
 public:
  WorldSimulation(const Scenario& s, double dt)
      : model_(s.parameters), dt_(dt), world_(ds::World::create("modalbench")) {
    world_->setGravity(Eigen::Vector3d(0.0, 0.0, -model_.parameters().g));
    // setTimeStep also gives the skeletons the step (DART uses it for its
    // implicit joint springs and damping, both 0 here).
    world_->setTimeStep(dt_);
    world_->addSkeleton(model_.skeleton());
    // Contacts off: the skeleton has no collision shapes, so the constraint
    // solver's collision group is empty and the (default FCL) detector
    // never reports a contact; no joint limit is enforced, so the solver
    // has no constraint to solve. statistics() reports the contacts of the
    // last step, which dart_test checks stay none.
    if (model_.ball()) {
      model_.check_ball_geometry();
    } else {
      model_.check_geometry();
    }
    set_state(s.initial_state());
  }

  void set_state(const State& state) override {
    if (model_.ball()) {
      if (state.dof() != 3)
        throw std::logic_error(fmt::format(
            "DART adapter: a ball joint's state has 3 coordinates, not {}", state.dof()));
      model_.set_ball_state(state);
      world_->reset();
      steps_ = 0;
      return;
    }
    const PlanarState s = planar_state(state);
    model_.set_state(s);
    world_->reset();  // its time and frame count to 0
    steps_ = 0;
  }

  void step() override {
    spring_and_step(time());
    ++steps_;
  }

  // The forcing at DART's own clock here (time() is not kept up by
  // engine_steps); the same to round-off.
  void engine_steps(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) spring_and_step(world_->getTime());
  }

  State state() const override {
    if (model_.ball()) return model_.ball_state();
    return model_.state();
  }

  double spin() const override { return model_.ball() ? model_.spin() : 0.0; }

  // Counted, not accumulated. Trap (DART's clock, README): its own clock
  // (World::getTime) adds dt at every step and drifts by round-off.
  double time() const override { return static_cast<double>(steps_) * dt_; }

  std::vector<std::pair<std::string, double>> statistics() const override {
    // Trap (counting evaluations, README): World::step runs the forward
    // dynamics once; DART's own frame count since reset() counts them.
    return {{"dart_frames", static_cast<double>(world_->getSimFrames())},
            {"dart_contacts", static_cast<double>(contacts())},
            {"dynamics_evaluations", static_cast<double>(world_->getSimFrames())}};
  }

  /// Contacts the constraint solver found in the last step.
  std::size_t contacts() const {
    return world_->getConstraintSolver()->getLastCollisionResult().getNumContacts();
  }

 private:
  // One World::step. It integrates semi-implicit Euler: the forward
  // dynamics at the step's starting state (with the spring forces set
  // here), the velocities from them, the constraint solver (nothing to
  // solve), then the positions from the new velocities.
  // Trap (World::step clears the joint forces, README): with its default
  // resetCommand = true, step() clears the joint forces after each step;
  // step(false) would keep them, and a force set once would be held stale
  // through every later step. They are set fresh before every step, from its
  // starting state.
  void spring_and_step(double t) {
    if (model_.ball()) {
      model_.set_ball_spring_forces(t);
    } else {
      model_.set_spring_forces(t);
    }
    world_->step();
  }

  Model model_;
  double dt_;
  std::shared_ptr<ds::World> world_;
  std::int64_t steps_ = 0;
};

// ---------------------------------------------------------------------------
// The factory
// ---------------------------------------------------------------------------

std::string version() { return DART_VERSION; }

BuildResult build(const Scenario& s, const Variant& /*variant*/, double dt,
                  const EngineOptions& options) {
  check_engine_options(kEngineName, options, {});
  const bool ball = s.parameters.joint == Joint::kBall;
  if (std::string why = ball_torque_refusal(s, "DART's BallJoint"); !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  // Trap (zero inertia on a BallJoint, README): a point-mass bob has no
  // inertia about the rod, so the BallJoint's articulated inertia is
  // singular there (the revolute joint never sees that axis).
  if (ball) {
    if (std::string why = zero_inertia_refusal(
            s, "a BallJoint's spin about the rod needs the bob's own rotational inertia");
        !why.empty()) {
      return {nullptr, std::move(why), {}};
    }
  }
  auto sim = std::make_unique<WorldSimulation>(s, dt);
  EngineInfo info = {
      {"engine_version", version()},
      {"precision", fmt::format("double ({} bytes)", sizeof(double))},
      {"timestep", fmt::format("{}", dt)},
      {"coordinates", "reduced: a RevoluteJoint and a PrismaticJoint from the world"},
      {"integrator", "World::step: semi-implicit Euler"},
      {"stepping", "World::step(): one step of dt; it resets the joint forces after it"},
      {"constraint_solver", "BoxedLcpConstraintSolver, Dantzig (DART's default; nothing to solve)"},
      {"spring", "joint forces (Joint::setForce) of the step's starting state"},
      {"contacts", "none (no collision shapes)"},
      {"dynamics_evaluations", "World::step calls (DART's frame count), one forward dynamics each"},
      {"joint_damping",
       is_damped(s.parameters)
           ? fmt::format("revolute {}, prismatic {} (Joint::setDampingCoefficient; implicit); "
                         "joint spring stiffness and friction: 0",
                         s.parameters.c_theta, s.parameters.c_x)
           : "0 (joint spring stiffness, damping and friction: 0)"},
      {"forcing", is_forced(s.parameters)
                      ? "joint forces (Joint::setForce) at the step's start time, steps * dt"
                      : "none"},
  };
  if (ball) {
    for (auto& [name, value] : info) {
      if (name == "coordinates")
        value = "reduced: a BallJoint (exponential map) and a PrismaticJoint from the world";
      if (name == "spring")
        value =
            "an external force at the rod's point P (BodyNode::addExtForce) and a joint "
            "force on the cart, of the step's starting state";
      if (name == "joint_damping" && is_damped(s.parameters))
        value = fmt::format(
            "ball {} on each of its 3 velocities, prismatic {} "
            "(Joint::setDampingCoefficient; implicit); joint spring stiffness "
            "and friction: 0",
            s.parameters.c_theta, s.parameters.c_x);
    }
    info.emplace_back("joint", "BallJoint: exponential-map positions, body-frame angular velocity");
  }
  return {std::move(sim), "", std::move(info)};
}

constexpr Variant kVariants[] = {
    {
        .name = "step",
        .description = "World::step: DART's own stepping, semi-implicit Euler",
        .order = 1,
        .scheme = Scheme::kSemiImplicitEuler,
        // Trap (implicit joint damping, README).
        .damping = DampingScheme::kImplicit,
        // Reduced coordinates and the same scheme as core's: round-off only,
        // where an adapter bug (sign, inertia, gravity, force timing) is
        // orders of magnitude beyond it.
        .checks = {.scheme_tolerance = 1e-13},
    },
};

}  // namespace

const Engine& engine() {
  static const Engine kEngine{
      .name = "dart",
      .description =
          "DART 6.12: a skeleton in joint coordinates (revolute and prismatic), World::step",
      .variants = kVariants,
      .build = &build,
      .version = &version,
  };
  return kEngine;
}

}  // namespace modalbench::engines::dart
