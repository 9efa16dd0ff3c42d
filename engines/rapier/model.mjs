// The pendulum-spring-cart in Rapier (npm @dimforge/rapier3d-compat, f32):
// the bob and the cart as two dynamic bodies, held to a fixed body by a
// revolute joint at the pivot and a prismatic joint along the rail, either
// as impulse joints (constraints solved by Rapier's solver) or as multibody
// joints (reduced coordinates). The spring, the damping and the forcing are
// forces the driver adds before each step. README.md says why each choice.
import RAPIER from "@dimforge/rapier3d-compat";

export { RAPIER };

// Rapier's default angular damping on every free angular axis of a
// multibody joint (MultibodyJoint::default_damping), which its JS API can
// neither read nor set.
export const kMultibodyHingeDamping = 0.1;

// The refresh step (Trap (stale multibody velocities, README)): so short
// that nothing it integrates reaches an f32 digit of the state.
const kRefreshDt = 1e-30;

// The velocity step (Trap (multibody velocities cannot be set, README)):
// the length of the step that brings a multibody at rest to the state's
// velocities.
const kLaunchDt = 1e-7;

// The cart's rotational inertia: the rail removes every rotation, so any
// positive value gives the same motion.
const kCartInertia = 1e-3;

const kIdentity = { x: 0, y: 0, z: 0, w: 1 };
const kOrigin = { x: 0, y: 0, z: 0 };

// The hinge's axis: positive theta swings the bob towards +x
// (docs/model.md).
const kHingeAxis = { x: 0, y: -1, z: 0 };

export function pivotInertia(p) {
  return p.m1 * p.L * p.L + 0.4 * p.m1 * p.bob_radius * p.bob_radius;
}

// v rotated by the unit quaternion q.
function rotate(q, v) {
  const tx = 2 * (q.y * v.z - q.z * v.y);
  const ty = 2 * (q.z * v.x - q.x * v.z);
  const tz = 2 * (q.x * v.y - q.y * v.x);
  return {
    x: v.x + q.w * tx + (q.y * tz - q.z * ty),
    y: v.y + q.w * ty + (q.z * tx - q.x * tz),
    z: v.z + q.w * tz + (q.x * ty - q.y * tx),
  };
}

// settings: { joints: "impulse" | "multibody", iterations, pgsIterations,
// cancelHingeDamping }.
export class RapierSimulation {
  constructor(p, dt, settings) {
    this.p = p;
    this.dt = dt;
    this.s = settings;
    this.multibody = settings.joints === "multibody";
    this.damped = p.c_theta !== 0 || p.c_x !== 0;
    this.forced = p.F0 !== 0 || p.T0 !== 0;
    // Whether a step needs the velocities at its start: the multibody's
    // refresh step is then taken after every step, else only when read.
    this.needsVelocities = this.damped || this.forced || settings.cancelHingeDamping;
    this.fresh = true;
    this.world = null;
    this.steps = 0;
    this.theta = 0;
    this.thetadot = 0;
    this.xdot = 0;
  }

  // Trap (multibody joints snap to coordinate 0, README): the joints are
  // made anew for every state, at its pose, so that their coordinate 0 is
  // where the bodies are; the bob's frame keeps the world's orientation
  // (its inertia is a sphere's, the same about every axis), so the hinge's
  // frames agree at that pose.
  setState(state) {
    const [theta, x, thetadot, xdot] = state;
    const launch = this.multibody && (thetadot !== 0 || xdot !== 0);
    // A multibody starts at rest, a launch step before the state's pose.
    const th = launch ? theta - kLaunchDt * thetadot : theta;
    const x0 = launch ? x - kLaunchDt * xdot : x;
    this.build(th, x0, this.multibody ? 0 : thetadot, this.multibody ? 0 : xdot);
    if (launch) this.launch(thetadot, xdot);
    this.steps = 0;
    this.theta = theta;
    this.fresh = !this.multibody;
    this.refresh();
  }

  build(theta, x, thetadot, xdot) {
    const p = this.p;
    if (this.world) this.world.free();
    const world = new RAPIER.World({ x: 0, y: 0, z: -p.g });
    this.world = world;
    const ip = world.integrationParameters;
    ip.dt = this.dt;
    ip.numSolverIterations = this.s.iterations;
    ip.numInternalPgsIterations = this.s.pgsIterations;
    const st = Math.sin(theta);
    const ct = Math.cos(theta);
    const icm = 0.4 * p.m1 * p.bob_radius * p.bob_radius;
    // No colliders: nothing collides, and each body's mass is set directly
    // (its centre of mass at its origin).
    const ground = world.createRigidBody(RAPIER.RigidBodyDesc.fixed());
    this.bob = world.createRigidBody(
      RAPIER.RigidBodyDesc.dynamic()
        .setTranslation(p.L * st, 0, -p.L * ct)
        .setAdditionalMassProperties(p.m1, kOrigin, { x: icm, y: icm, z: icm }, kIdentity)
        .setLinvel(thetadot * p.L * ct, 0, thetadot * p.L * st)
        .setAngvel({ x: 0, y: -thetadot, z: 0 })
        .setLinearDamping(0)
        .setAngularDamping(0)
        .setCanSleep(false),
    );
    this.cart = world.createRigidBody(
      RAPIER.RigidBodyDesc.dynamic()
        .setTranslation(x, 0, -p.a)
        .setAdditionalMassProperties(
          p.m2,
          kOrigin,
          { x: kCartInertia, y: kCartInertia, z: kCartInertia },
          kIdentity,
        )
        .setLinvel(xdot, 0, 0)
        .setLinearDamping(0)
        .setAngularDamping(0)
        .setCanSleep(false),
    );
    // The pivot in the bob's frame, and the spring's point P on the rod, a
    // from the pivot.
    this.pivotOnBob = { x: -p.L * st, y: 0, z: p.L * ct };
    const toP = (p.L - p.a) / p.L;
    this.attachmentOnBob = { x: toP * this.pivotOnBob.x, y: 0, z: toP * this.pivotOnBob.z };
    const hinge = RAPIER.JointData.revolute(kOrigin, this.pivotOnBob, kHingeAxis);
    const rail = RAPIER.JointData.prismatic({ x, y: 0, z: -p.a }, kOrigin, { x: 1, y: 0, z: 0 });
    if (this.multibody) {
      world.createMultibodyJoint(hinge, ground, this.bob, true);
      world.createMultibodyJoint(rail, ground, this.cart, true);
    } else {
      world.createImpulseJoint(hinge, ground, this.bob, true);
      world.createImpulseJoint(rail, ground, this.cart, true);
    }
  }

  // Trap (multibody velocities cannot be set, README): one step of
  // kLaunchDt from rest under the generalised forces that reach the state's
  // velocities at its end, gravity's and the hidden damping's included (no
  // spring: the step is not part of the motion).
  launch(thetadot, xdot) {
    const p = this.p;
    const ip = this.world.integrationParameters;
    ip.dt = kLaunchDt;
    ip.numSolverIterations = 1;
    const inertia = pivotInertia(p);
    const theta = Math.atan2(this.bob.translation().x, -this.bob.translation().z);
    const gravity = -p.m1 * p.g * p.L * Math.sin(theta);
    const held = (inertia + kMultibodyHingeDamping * kLaunchDt) * thetadot;
    const torque = held / kLaunchDt - gravity;
    this.bob.addTorque({ x: 0, y: -torque, z: 0 }, true);
    this.cart.addForce({ x: (p.m2 * xdot) / kLaunchDt, y: 0, z: 0 }, true);
    this.world.step();
    this.bob.resetTorques(true);
    this.cart.resetForces(true);
    ip.dt = this.dt;
    ip.numSolverIterations = this.s.iterations;
  }

  // Trap (stale multibody velocities, README): a multibody's links carry
  // the velocities of the step's start until the next step begins; a step
  // of kRefreshDt brings them up to date and moves nothing.
  refresh() {
    if (this.multibody && !this.fresh) {
      const ip = this.world.integrationParameters;
      ip.dt = kRefreshDt;
      this.world.step();
      ip.dt = this.dt;
    }
    this.fresh = true;
    this.readBodies();
  }

  readBodies() {
    const b = this.bob.translation();
    const v = this.bob.linvel();
    // engines/maximal_coordinates.h's read_pendulum: theta from the bob's
    // centre, unwrapped onto the last branch; thetadot the rate of that
    // theta.
    const wrapped = Math.atan2(b.x, -b.z);
    const turn = 2 * Math.PI;
    this.theta = wrapped + turn * Math.round((this.theta - wrapped) / turn);
    this.thetadot = (b.x * v.z - b.z * v.x) / (b.x * b.x + b.z * b.z);
    this.bobAt = b;
    this.x = this.cart.translation().x;
    this.xdot = this.cart.linvel().x;
  }

  // The forces of one step, from the state at its start and its starting
  // time t, held through it (Trap (forces held through the substeps,
  // README)).
  applyForces(t) {
    const p = this.p;
    const bob = this.bob;
    const cart = this.cart;
    bob.resetForces(true);
    bob.resetTorques(true);
    cart.resetForces(true);
    // The spring (docs/model.md): horizontal, elongation e = x - x_P; +k e
    // along x on the rod at P (the body's point, as the body is), -k e on
    // the cart.
    const r = rotate(bob.rotation(), this.attachmentOnBob);
    const at = { x: this.bobAt.x + r.x, y: this.bobAt.y + r.y, z: this.bobAt.z + r.z };
    const spring = p.k * (this.x - at.x);
    bob.addForceAtPoint({ x: spring, y: 0, z: 0 }, at, true);
    let torque = 0;
    let force = -spring;
    if (this.damped || this.forced) {
      const wave = this.forced ? Math.sin(p.Omega * t) : 0;
      torque = p.T0 * wave - p.c_theta * this.thetadot;
      force += p.F0 * wave - p.c_x * this.xdot;
    }
    if (this.s.cancelHingeDamping) torque += this.cancellation(spring, torque);
    // A torque about the hinge's axis (0, -1, 0) turns the bob by +theta.
    if (torque !== 0) bob.addTorque({ x: 0, y: -torque, z: 0 }, true);
    cart.addForce({ x: force, y: 0, z: 0 }, true);
  }

  // Trap (hidden multibody hinge damping, README): Rapier solves the
  // multibody's velocity with the damping d implicit, (M + d h) v' = M v +
  // h Q, Q the generalised forces; the added torque d v + (d h / M) Q
  // makes that M v' = M v + h Q, the step without d, exactly in exact
  // arithmetic (one substep, h = dt).
  cancellation(spring, torque) {
    const p = this.p;
    const d = kMultibodyHingeDamping;
    const gravity = -p.m1 * p.g * p.L * Math.sin(this.theta);
    const springTorque = spring * p.a * Math.cos(this.theta);
    const q = gravity + springTorque + torque;
    return d * this.thetadot + ((d * this.dt) / pivotInertia(p)) * q;
  }

  step() {
    this.applyForces(this.steps * this.dt);
    this.world.step();
    ++this.steps;
    this.fresh = !this.multibody;
    if (this.needsVelocities) {
      this.refresh();
    } else {
      this.readBodies();
    }
  }

  // The pivot's drift (the bob's distance from the pivot minus L) and the
  // rail's (the cart's distance from its rail).
  drift() {
    const b = this.bobAt;
    const c = this.cart.translation();
    return [Math.hypot(b.x, b.y, b.z) - this.p.L, Math.hypot(c.y, c.z + this.p.a)];
  }

  // The build says "drift": true, so every row has the drift's columns.
  read(row, offset) {
    this.refresh();
    row[offset] = this.steps * this.dt;
    row[offset + 1] = this.theta;
    row[offset + 2] = this.x;
    row[offset + 3] = this.thetadot;
    row[offset + 4] = this.xdot;
    const [pivot, rail] = this.drift();
    row[offset + 5] = pivot;
    row[offset + 6] = rail;
  }
}
