// modalbench's driver for Rapier (npm @dimforge/rapier3d-compat, its
// single-precision WebAssembly build): model.mjs builds the system with
// impulse joints or multibody joints; this file maps the variants onto
// Rapier's settings and answers the protocol (engines/external/README.md).
import { serve } from "../external/node/protocol.mjs";
import { RAPIER, RapierSimulation, kMultibodyHingeDamping } from "./model.mjs";

await RAPIER.init();

// Rapier's defaults, read from a fresh world rather than written here.
const defaults = (() => {
  const world = new RAPIER.World({ x: 0, y: 0, z: 0 });
  const ip = world.integrationParameters;
  const d = { iterations: ip.numSolverIterations, pgsIterations: ip.numInternalPgsIterations };
  world.free();
  return d;
})();

// Each variant: its joints, its settings (null: the option's value, else
// Rapier's default) and whether the multibody's hidden hinge damping is
// cancelled.
const kVariants = {
  impulse: { joints: "impulse", iterations: null, cancel: false },
  "impulse-single-substep": { joints: "impulse", iterations: 1, cancel: false },
  multibody: { joints: "multibody", iterations: null, cancel: false },
  "multibody-sie": { joints: "multibody", iterations: 1, cancel: true },
};

function build(request) {
  const variant = kVariants[request.variant];
  if (!variant) throw new Error(`unknown variant '${request.variant}'`);
  const p = request.parameters;
  const o = request.options ?? {};
  // Trap (zero inertia, README): a body whose inertia is 0 has its rotation
  // locked by Rapier, so an impulse-jointed point-mass bob cannot swing.
  if (variant.joints === "impulse" && p.bob_radius === 0) {
    return {
      refusal:
        "Rapier locks the rotation of a body with zero inertia, so a point-mass bob held by an " +
        "impulse joint could not swing: give bob_radius > 0",
    };
  }
  const settings = {
    joints: variant.joints,
    iterations: variant.iterations ?? o.iterations ?? defaults.iterations,
    pgsIterations: o.pgs_iterations ?? defaults.pgsIterations,
    cancelHingeDamping: variant.cancel,
  };
  const sim = new RapierSimulation(p, request.dt, settings);
  sim.setState(request.state);
  const info = {
    precision: "float (f32: Rapier's WebAssembly build)",
    joints:
      variant.joints === "impulse"
        ? "impulse joints (revolute, prismatic), solved by Rapier's constraint solver"
        : "multibody joints (revolute, prismatic): reduced coordinates",
    solver_iterations: `${settings.iterations} (numSolverIterations: the substeps of a step)`,
    pgs_iterations: `${settings.pgsIterations} (numInternalPgsIterations)`,
    spring_and_loads:
      "forces from the state and time at the step's start, held through its substeps",
  };
  if (variant.joints === "multibody") {
    info.hinge_damping = variant.cancel
      ? `Rapier's hidden ${kMultibodyHingeDamping} N m s/rad cancelled by a torque`
      : `Rapier's hidden ${kMultibodyHingeDamping} N m s/rad, kept`;
  }
  return {
    simulation: sim,
    info,
    drift: true,
    // Each substep is one solve of the velocities (the multibody's refresh
    // step, a read-back device, is not counted).
    statisticsPerStep: {
      dynamics_evaluations: settings.iterations,
      pgs_iterations: settings.iterations * settings.pgsIterations,
    },
  };
}

serve({ engine: "rapier", version: RAPIER.version(), build });
