// The engine adapter interface. An adapter builds the scenario's system in
// its engine, sets its state, steps it by a fixed dt and reads the state back
// in the generalised coordinates of docs/model.md. Everything else (the
// references, the metrics, the output) is the harness's and the same for
// every engine.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/model.h"
#include "scenarios/scenario.h"

namespace modalbench {

/// How far a maximal-coordinate engine's joints have drifted.
struct ConstraintDrift {
  double pivot = 0.0;  ///< bob centre's distance from the pivot minus L, m
  double rail = 0.0;   ///< cart's distance from its rail (y and z), m
};

/// One built system in one engine: owns the engine's model and mutable
/// state. Not thread-safe; distinct instances may run in parallel threads.
class Simulation {
 public:
  virtual ~Simulation() = default;

  /// Sets the state (in the scenario's coordinates, angles in rad) and the
  /// time to 0.
  virtual void set_state(const State& s) = 0;

  /// Advances by exactly one step of the dt it was built with. Adds no heap
  /// allocation of the adapter's own.
  virtual void step() = 0;

  /// The state in the scenario's coordinates (coordinate_names()).
  virtual State state() const = 0;

  /// For timing what the adapter adds (modalbench-bench's engine_step/
  /// benchmarks): `n` calls of the engine's own step function in a plain
  /// loop, with only what the engine needs between calls to model this
  /// system (a spring force applied by hand where it has no spring) and none
  /// of the adapter's work around them: no read-back, divergence check,
  /// counters or statistics. state() still reads the engine's state after
  /// it; time() and statistics() are unspecified until the next set_state().
  virtual void engine_steps(std::int64_t n) = 0;

  /// Simulated time, s, as the engine keeps it.
  virtual double time() const = 0;

  /// For engines in maximal coordinates, how far the joints have drifted
  /// from what they model; nullopt for engines whose joints hold exactly.
  virtual std::optional<ConstraintDrift> constraint_drift() const { return std::nullopt; }

  /// The bob's angular velocity about the rod (its spin, rad/s), as the
  /// engine holds it: the spherical system conserves it at 0 (docs/model.md,
  /// section 10), so that it measures how well a ball joint's integration
  /// keeps it. 0 for a hinge, which has no spin.
  virtual double spin() const { return 0.0; }

  /// The engine's own counters over the run so far (an adaptive
  /// integrator's steps, its realisations, ...), for metrics.json.
  virtual std::vector<std::pair<std::string, double>> statistics() const { return {}; }

  /// A hint from a caller about to take `n` steps from here (run() before
  /// its loop): an engine in another process fetches them in blocks of that
  /// size instead of guessing. Changes no result.
  virtual void expect_steps(std::int64_t /*n*/) {}

  /// For engines whose steps cannot be timed in the harness's process (an
  /// external engine's driver): `n` steps in the engine's own loop, reading
  /// the state back after each when `readback`, as timed where they ran, in
  /// ns; nullopt for engines the harness times itself. state() reads the
  /// state after them.
  virtual std::optional<double> timed_loop(std::int64_t /*n*/, bool /*readback*/) {
    return std::nullopt;
  }
};

/// Settings of a run that change the engine's result: name and value as
/// text, in a stable order (for metrics.json).
using EngineInfo = std::vector<std::pair<std::string, std::string>>;

/// Options given on the command line (`--engine-opt name=value`).
using EngineOptions = std::map<std::string, std::string>;

/// What a factory returns: a simulation, or the reason it cannot build the
/// scenario as specified (a refusal, never a different system).
struct BuildResult {
  std::unique_ptr<Simulation> simulation;  ///< null when refused
  std::string refusal;                     ///< why, in one line; empty on success
  EngineInfo info;                         ///< version, precision, integrator, settings
};

/// One engine option a variant takes (`--engine-opt name=value`): a number
/// in [min, max], a whole number when `whole`.
struct OptionSpec {
  std::string_view name;
  double min = 0.0;
  double max = 0.0;
  bool whole = false;
};

/// How a variant integrates: lets tests ask what to expect of it.
enum class Scheme {
  kSemiImplicitEuler,  ///< one symplectic Euler step of the equations of motion
  /// One positions-first symplectic Euler step (core's
  /// semi_implicit_euler_positions_first_step): the positions moved by the
  /// starting velocities, then the velocities from the forces of the new
  /// positions, the damping of the starting velocities (explicit) and the
  /// forcing at the step's end; what an engine that moves its bodies before
  /// solving their velocities takes (Chipmunk's cpSpaceStep).
  kSemiImplicitEulerPositionsFirst,
  /// An explicit Runge-Kutta scheme of as many stages as its order (1 to 4:
  /// forward Euler, RK2, RK3, classical RK4), whose stability function on a
  /// linear system is the Taylor polynomial of e^z of that degree.
  kExplicitRungeKutta,
  kOther,
};

/// How a first-order variant integrates viscous damping: core's
/// semi_implicit_euler_step (explicit) or
/// semi_implicit_euler_implicit_damping_step (implicit).
enum class DampingScheme {
  kExplicit,
  kImplicit,
};

/// The floating-point type an engine computes in, in one variant.
enum class Precision { kDouble, kFloat };

/// How the conformance suite checks a variant: its test oracles, read only
/// by tests, kept apart from what the variant is.
struct VariantChecks {
  /// Largest |theta| difference (rad) from its core scheme its formulation allows.
  double scheme_tolerance = 0.0;
  /// Why a first-order fixed-step variant is none of core's schemes (Scheme::kOther).
  std::string_view no_core_scheme = {};
  /// For a variant that keeps an engine default which changes the system
  /// or how its forces act (a damping the engine adds and cannot be told
  /// not to, an inertia it computes its own way, a solver left so far from
  /// convergence that its error is not dt's, forces it holds through
  /// substeps that it re-evaluates its joints in): what it changes, in one
  /// line. The suite's accuracy
  /// checks (order, fine step, frequencies, energy) are skipped for it with
  /// this reason; the engine's own tests measure the deviation itself.
  std::string_view model_deviation = {};
};

/// What a variant is. Adapters declare it with designated initialisers, so
/// that no field is set by its position.
struct Variant {
  /// "rk4"; the full name is "engine:variant".
  std::string_view name;
  /// One line.
  std::string_view description;
  /// Nominal order of accuracy in dt.
  int order;
  /// The core scheme the conformance suite identifies it with.
  Scheme scheme = Scheme::kOther;
  /// For kSemiImplicitEuler: the damping of the step's starting or new velocities.
  DampingScheme damping = DampingScheme::kExplicit;
  /// The type the engine computes in; engine_info's "precision" names the same.
  Precision precision = Precision::kDouble;
  /// > 0: it chooses its own steps to this accuracy (dt is its report interval).
  double accuracy = 0.0;
  /// Its joint solver stops short of convergence, so its error is not all dt^order.
  bool unconverged_solver = false;
  /// The options it takes, for checking them before any model is built.
  std::span<const OptionSpec> options = {};
  /// How the conformance suite tests it.
  VariantChecks checks = {};
};

/// An engine adapter: what it is, its variants, and its factory.
struct Engine {
  std::string_view name;         ///< "mujoco"
  std::string_view description;  ///< one line
  std::span<const Variant> variants;
  /// Builds `scenario` at its initial state, to step by `dt`, with the
  /// variant's integrator. Throws InputError for an unknown option.
  std::function<BuildResult(const Scenario& scenario, const Variant& variant, double dt,
                            const EngineOptions& options)>
      build;
  /// The engine library's version, the same text a built model reports as
  /// engine_info's "engine_version", without building a model.
  std::function<std::string()> version;
  /// The engine this one is another version of, when both are registered
  /// ("mujoco" for mujoco3, MuJoCo 3 beside Debian's MuJoCo 2.2); empty: its
  /// own name. The report compares the variants of one family that share a
  /// name.
  std::string_view family = {};
  /// Where it runs: empty for an adapter linked in; for an external engine
  /// (engines/external/README.md), the folder its driver runs in. Its
  /// variants' timings are then its driver's (Simulation::timed_loop).
  std::string_view external_folder = {};
};

/// An engine with one of its variants.
struct EngineVariant {
  const Engine* engine;
  const Variant* variant;
  std::string full_name() const;  ///< "engine:variant"
};

/// Parses "name=value" engine options. Throws InputError.
EngineOptions parse_engine_options(std::span<const std::string> items);

/// Why option `name` = `value` is not one `known` allows ("ode:step has no
/// option 'iterations' (options: erp, cfm)", "ode:quickstep takes a whole
/// number in [1, 1000000] for iterations"); "" when it is. `engine` names
/// the variant in the sentence.
std::string engine_option_problem(std::string_view engine, const std::string& name,
                                  const std::string& value, std::span<const OptionSpec> known);

/// For adapters: throws InputError ("--engine-opt name=value: <problem>") for
/// any option that is not in `known` or whose value is outside its range.
void check_engine_options(std::string_view engine, const EngineOptions& options,
                          std::span<const OptionSpec> known);

/// For adapters whose engine cannot model a bob without rotational inertia:
/// the refusal of a scenario whose bob has none (bob_radius = 0), saying
/// `why` the engine cannot; empty when the bob has inertia.
std::string zero_inertia_refusal(const Scenario& s, std::string_view why);

/// For adapters of a ball joint: the refusal of a scenario that puts the
/// torque T0 on it (about a fixed axis it would drive the spin the
/// spherical system holds at 0), naming `joint`, the engine's joint
/// ("Bullet's spherical link"); empty otherwise. The scenario loader
/// refuses such a file; this holds for a Scenario built in code.
std::string ball_torque_refusal(const Scenario& s, std::string_view joint);

/// For adapters: the state of `dof` coordinates a simulation reports once
/// its run has left the model (every value NaN), which the harness counts as
/// divergence.
inline State diverged_state(std::size_t dof) {
  State s(dof);
  for (double& v : s.values()) v = std::numeric_limits<double>::quiet_NaN();
  return s;
}

/// For adapters: the number option `name`, or `fallback` when it is not
/// given; throws InputError unless it is a number in [min, max].
double number_option(std::string_view engine, const EngineOptions& options, std::string_view name,
                     double fallback, double min, double max);

/// For adapters: number_option, for a whole number in [min, max].
long long integer_option(std::string_view engine, const EngineOptions& options,
                         std::string_view name, long long fallback, long long min, long long max);

}  // namespace modalbench
