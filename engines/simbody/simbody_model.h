// The Simbody side of the adapter, behind a C++17 interface.
// Trap (headers not C++20, README): Simbody 3.7's headers do not compile as
// C++20 (their comparison operators become ambiguous under C++20's rewritten
// candidates), so simbody_model.cc is built as C++17 and only this header is
// shared with the C++20 adapter.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace modalbench::engines::simbody {

enum class Method {
  kMerson,
  kFeldberg,
  kRk3,
  kRk2,
  kSemiExplicitEuler,
  kSemiExplicitEuler2,
  kVerlet,
  kExplicitEuler,
  kMersonAdaptive,
};

/// Accuracy of Method::kMersonAdaptive.
inline constexpr double kAdaptiveAccuracy = 1e-8;

/// The system in docs/model.md's names and units.
struct ModelParameters {
  double m1, m2, k, L, a, g;
  double bob_inertia_cm;  ///< 2/5 m1 r^2
  // Damping and forcing (docs/model.md); all 0: the paper's system, built
  // without them.
  double c_theta = 0.0;  ///< hinge damping, N m s/rad
  double c_x = 0.0;      ///< cart damping, N s/m
  double T0 = 0.0;       ///< torque on the pendulum, T0 sin(Omega t), N m
  double F0 = 0.0;       ///< force on the cart, F0 sin(Omega t), N
  double Omega = 0.0;    ///< rad/s
  /// The spherical system (docs/model.md, section 10): the pendulum on a
  /// MobilizedBody::Ball instead of the Pin; T0 must be 0.
  bool ball = false;
  /// For the ball: its rotation as Simbody's body-fixed 1-2-3 Euler angles
  /// (State::setUseEulerAngles) instead of its unit quaternion.
  bool euler_angles = false;
};

/// The state in docs/model.md's coordinates; phi and phidot only for the
/// ball (0 for the Pin).
struct ModelState {
  double theta, x, thetadot, xdot;
  double phi = 0.0, phidot = 0.0;
};

/// The pendulum-spring-cart built in Simbody, with its integrator.
class Model {
 public:
  /// Builds the system and checks its sign convention on a test pose
  /// (throws std::runtime_error if it is not docs/model.md's).
  Model(const ModelParameters& p, Method method, double dt);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  /// Sets the state at t = 0 and (re)initialises the integrator.
  void set_state(const ModelState& s);
  /// One step (fixed) or on to the next report time (adaptive). A step that
  /// Simbody fails marks the model diverged.
  void step();
  /// `n` calls of the integrator's stepTo() alone (see
  /// Simulation::engine_steps); a failed step throws.
  void engine_steps(std::int64_t n);
  ModelState state() const;
  /// The bob's angular velocity about the rod, rad/s (0 for the Pin).
  double spin() const;
  double time() const;
  bool diverged() const;
  std::vector<std::pair<std::string, double>> statistics() const;

  /// For tests: while `times` is not null, the forcing's calcForce appends
  /// the time of every state it is evaluated at (every integrator stage);
  /// nothing when the system is unforced (it has no forcing element).
  void record_forcing_times(std::vector<double>* times);

  /// "major.minor.build" of the Simbody library.
  static std::string version();
  /// sizeof(SimTK::Real).
  static int real_bytes();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace modalbench::engines::simbody
