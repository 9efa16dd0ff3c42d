// modalbench's external engine `jolt`: Jolt Physics from the npm package
// jolt-physics (JoltPhysics.js), its single-precision, single-threaded
// WebAssembly build, serving the protocol of engines/external/README.md.
// The system itself is jolt_system.mjs's.
import initJolt from "jolt-physics/wasm-compat";

import { serve } from "../external/node/protocol.mjs";
import { JoltSystem, kDefaults } from "./jolt_system.mjs";

// Jolt's own version. The module does not report it: this is the release
// JoltPhysics.js builds (README, Version).
const kJoltVersion = "5.6.0";

// Each variant's solver settings (the options may change each).
const kVariants = {
  default: { velocity_steps: kDefaults.velocity_steps, position_steps: kDefaults.position_steps },
  converged: { velocity_steps: 30, position_steps: 30 },
};

const Jolt = await initJolt();

// Trap (precision, README): this build's positions (RVec3) and everything
// else are float; the package's double build would keep 1 + 2^-30.
function positionsAreFloat() {
  const v = new Jolt.RVec3(1 + 2 ** -30, 0, 0);
  const float = v.GetX() === 1;
  Jolt.destroy(v);
  return float;
}

// Jolt's default body damping, from a fresh BodyCreationSettings.
function defaultBodyDamping() {
  const bcs = new Jolt.BodyCreationSettings();
  const damping = [bcs.mLinearDamping, bcs.mAngularDamping];
  Jolt.destroy(bcs);
  return damping;
}

function build(request) {
  const base = kVariants[request.variant];
  if (!base) throw new Error(`unknown variant '${request.variant}'`);
  const settings = { ...kDefaults, ...base, ...(request.options ?? {}) };
  const p = { c_theta: 0, c_x: 0, F0: 0, T0: 0, Omega: 0, ...request.parameters };
  // Trap (zero inertia, docs/engine-traps.md): a dynamic body needs a
  // positive inertia (Jolt inverts it); the point mass is another system.
  if (!(p.bob_radius > 0)) {
    return {
      refusal:
        "Jolt needs a positive rotational inertia of the bob (bob_radius > 0): it inverts " +
        "the inertia it is given",
    };
  }
  if (!positionsAreFloat()) throw new Error("this jolt-physics build is not single precision");
  const system = new JoltSystem(Jolt, p, request.dt, settings);
  system.setState(request.state);
  const [linear, angular] = defaultBodyDamping();
  return {
    simulation: system,
    drift: true,
    info: {
      precision: "float (jolt-physics/wasm-compat: single precision, single thread)",
      integrator: "PhysicsSystem::Update: semi-implicit Euler, velocity then position constraints",
      joints: "HingeConstraint, SliderConstraint to the fixed world body",
      time_step: `${Math.fround(request.dt)} s (float), one collision step`,
      velocity_steps: settings.velocity_steps,
      position_steps: settings.position_steps,
      body_damping:
        `${settings.body_damping} linear and angular ` +
        `(Jolt's default ${linear}, ${angular})`,
      sleeping: "disabled (mAllowSleeping false)",
      velocity_clamps: "lifted (mMaxLinearVelocity, mMaxAngularVelocity 1e15)",
      mass_properties: "given (MassAndInertiaProvided): m1, 2/5 m1 r^2; m2",
      spring: "forces at the attachment points, of the step's starting state",
      damping_and_forcing: "AddTorque on the bob, AddForce on the cart, from the step's start",
    },
    statisticsPerStep: {
      jolt_steps: 1,
      dynamics_evaluations: 1,
      velocity_steps: settings.velocity_steps,
      position_steps: settings.position_steps,
    },
  };
}

serve({ engine: "jolt", version: kJoltVersion, build });
