// What the Bullet adapter's two simulations share (bullet_multibody.cc,
// bullet_rigidbody.cc): the collision machinery every Bullet world needs, the
// checks of Bullet's build and of dt, and a base class holding the world, the
// clock, the counters and the step around each simulation's own loads.
#pragma once

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engines/engine.h"

namespace modalbench::engines::bullet {

inline constexpr std::string_view kEngineName = "bullet";

/// The test pose of the build-time geometry checks (rad, m, rad/s, m/s).
inline constexpr PlanarState kTestPose{0.3, 0.05, 0.7, -0.2};

/// Throws std::runtime_error unless btScalar is double in our headers and in
/// the library linked.
void check_double_precision();

/// "3.24": Bullet's version, from the library linked.
std::string bullet_version();

/// Why Bullet cannot take a step of dt; "" when it can.
std::string check_dt(double dt);

/// What engine_info says of both variants.
EngineInfo common_info(double dt);

/// "(x, y, z)" with every digit.
std::string vector_text(const btVector3& v);

/// |a - b| <= tol.
bool near(const btVector3& a, const btVector3& b, double tol);

/// The bob's centre for theta, docs/model.md: (L sin theta, 0, -L cos theta).
btVector3 bob_centre(const Parameters& p, double theta);

/// The two variants' factories (options already checked against the variant).
BuildResult build_multibody(const Scenario& s, double dt);
BuildResult build_rigidbody(const Scenario& s, double dt, const EngineOptions& options);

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
inline int step_once(btDiscreteDynamicsWorld& world, double dt) {
  return world.stepSimulation(dt, 0);
}

// The solver's iterations of a step, from its own analytics: each call of
// the sequential-impulse solver records the iterations it used (it stops
// early once its residual falls to the threshold). `calls_before` is its
// call count before the step; a step with no call adds nothing.
inline void count_solver_iterations(const btSolverAnalyticsData& a, int calls_before,
                                    std::int64_t& calls, std::int64_t& iterations) {
  const int new_calls = a.m_numSolverCalls - calls_before;
  if (new_calls <= 0) return;
  calls += new_calls;
  // Only the last call's count is kept: one call per step here (every
  // constraint in one batch), which the solver_calls statistic shows.
  iterations += static_cast<std::int64_t>(new_calls) * std::max(a.m_numIterationsUsed, 0);
}

/// A Bullet simulation: a World (btDiscreteDynamicsWorld or one derived from
/// it) stepped by its Solver, exactly one step of dt at a time. `Derived`
/// adds its loads before every step, in `apply_loads(t)` (t the step's
/// starting time); the base counts the steps and the solver's work.
template <class Derived, class World, class Solver>
class BulletSimulation : public Simulation {
 public:
  void step() final {
    const int calls = solver_->m_analyticsData.m_numSolverCalls;
    bullet_steps_ += loads_and_step(time());
    count_solver_iterations(solver_->m_analyticsData, calls, solver_calls_, solver_iterations_);
    ++steps_;
  }

  // The forcing's time counted on from the last step() or set_state().
  void engine_steps(std::int64_t n) final {
    for (std::int64_t i = 0; i < n; ++i) loads_and_step(static_cast<double>(steps_ + i) * dt_);
  }

  // Counted, not accumulated: steps * dt has no round-off drift.
  double time() const final { return static_cast<double>(steps_) * dt_; }

  std::vector<std::pair<std::string, double>> statistics() const final {
    // Trap (counting evaluations, README): one forward dynamics per internal
    // step (Bullet's own count); the solver's iterations from its own
    // analytics, where it was called.
    return {{"bullet_steps", static_cast<double>(bullet_steps_)},
            {"dynamics_evaluations", static_cast<double>(bullet_steps_)},
            {"solver_calls", static_cast<double>(solver_calls_)},
            {"solver_iterations", static_cast<double>(solver_iterations_)}};
  }

 protected:
  BulletSimulation(const Scenario& s, double dt)
      : p_(s.parameters),
        dt_(dt),
        damped_or_forced_(is_damped(s.parameters) || is_forced(s.parameters)),
        collision_(std::make_unique<Collision>()),
        solver_(std::make_unique<Solver>()),
        world_(std::make_unique<World>(&collision_->dispatcher, &collision_->broadphase,
                                       solver_.get(), &collision_->configuration)) {}

  /// For set_state(): the clock and the counters back to 0.
  void reset_counters() {
    steps_ = 0;
    bullet_steps_ = 0;
    solver_calls_ = 0;
    solver_iterations_ = 0;
  }

  Parameters p_;
  double dt_;
  bool damped_or_forced_;
  // Destroyed after the derived class's members (its bodies and joints,
  // which its destructor has taken out of the world): the world, the
  // solver, the collision parts.
  std::unique_ptr<Collision> collision_;
  std::unique_ptr<Solver> solver_;
  std::unique_ptr<World> world_;

 private:
  // One step of the world from time t, returning Bullet's count of the
  // steps it took.
  int loads_and_step(double t) {
    static_cast<Derived&>(*this).apply_loads(t);
    return step_once(*world_, dt_);
  }

  std::int64_t steps_ = 0;
  std::int64_t bullet_steps_ = 0;
  std::int64_t solver_calls_ = 0;
  std::int64_t solver_iterations_ = 0;
};

}  // namespace modalbench::engines::bullet
