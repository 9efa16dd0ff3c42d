// The pendulum-spring-cart of docs/model.md built in cannon-es: a bob on a
// HingeConstraint to a static body at the pivot, a cart held on its rail by
// its linear and angular factors, the spring, damping and forcing as body
// loads set before every world.step(dt).
import * as CANNON from "cannon-es";

// cannon-es's own settings, which the variants start from.
export const kCannonDefaults = {
  iterations: 10, // GSSolver's
  tolerance: 1e-7, // GSSolver's
  damping: 0.01, // Body's linearDamping and angularDamping
  stiffness: 1e7, // Equation's SPOOK stiffness
  relaxation: 4, // Equation's SPOOK relaxation, in steps
};

// Each variant's settings: `default` is cannon-es as a user gets it;
// `converged` gives the bob its true inertia, no body damping, and a rigid
// hinge solved to convergence: the solver iterates until an iteration
// changes the impulses by less than `tolerance` (the work a step needs
// grows with the swing's amplitude), `iterations` being only a cap.
export const kVariants = {
  default: {
    ...kCannonDefaults,
    spook_at_dt: 0, // 0: the SPOOK parameters of the Equation's own 1/60 s step
    true_inertia: 0,
  },
  converged: {
    iterations: 5000,
    tolerance: 1e-13,
    damping: 0,
    stiffness: 1e30,
    relaxation: kCannonDefaults.relaxation,
    spook_at_dt: 1,
    true_inertia: 1,
  },
};

const kAxis = new CANNON.Vec3(0, -1, 0); // positive theta swings the bob towards +x

function settingsOf(variant, options) {
  const base = kVariants[variant];
  if (!base) throw new Error(`cannon has no variant '${variant}'`);
  const settings = { ...base };
  for (const [name, value] of Object.entries(options ?? {})) {
    if (!(name in settings)) throw new Error(`cannon:${variant} has no option '${name}'`);
    settings[name] = value;
  }
  return settings;
}

// A body that never collides: no pairs in the broadphase, no contact response.
function noContacts(body) {
  body.collisionFilterGroup = 0;
  body.collisionFilterMask = 0;
  body.collisionResponse = false;
}

export class CannonSimulation {
  constructor(p, dt, settings) {
    this.p = p;
    this.dt = dt;
    this.settings = settings;
    const world = new CANNON.World({ allowSleep: false });
    world.gravity.set(0, 0, -p.g);
    world.solver.iterations = settings.iterations;
    world.solver.tolerance = settings.tolerance;
    this.world = world;

    // The pivot: a static body at the origin the hinge holds on to.
    this.pivot = new CANNON.Body({ mass: 0, type: CANNON.Body.STATIC });
    noContacts(this.pivot);

    // The bob: its centre of mass is the sphere's centre; the rod is massless.
    this.bob = new CANNON.Body({
      mass: p.m1,
      shape: new CANNON.Sphere(p.bob_radius),
      position: new CANNON.Vec3(0, 0, -p.L),
      linearDamping: settings.damping,
      angularDamping: settings.damping,
      allowSleep: false,
    });
    noContacts(this.bob);
    this.bobInertiaCm = this.bob.inertia.x;
    if (settings.true_inertia) {
      // Trap (box inertia, README): updateMassProperties gives the body the
      // inertia of its shapes' bounding box; the sphere's own is set after
      // the shape is added (addShape recomputes it), and the world-frame
      // inverse forced, since updateInertiaWorld skips an isotropic body.
      this.bobInertiaCm = 0.4 * p.m1 * p.bob_radius * p.bob_radius;
      this.bob.inertia.set(this.bobInertiaCm, this.bobInertiaCm, this.bobInertiaCm);
      const inv = 1 / this.bobInertiaCm;
      this.bob.invInertia.set(inv, inv, inv);
      this.bob.updateInertiaWorld(true);
    }

    // The cart: on the rail along x at z = -a; its factors let the solver and
    // the integrator move it along x only and never turn it.
    this.cart = new CANNON.Body({
      mass: p.m2,
      position: new CANNON.Vec3(0, 0, -p.a),
      linearDamping: settings.damping,
      angularDamping: settings.damping,
      linearFactor: new CANNON.Vec3(1, 0, 0),
      angularFactor: new CANNON.Vec3(0, 0, 0),
      allowSleep: false,
    });
    noContacts(this.cart);

    world.addBody(this.pivot);
    world.addBody(this.bob);
    world.addBody(this.cart);

    // The hinge at the pivot, L above the bob's centre in the bob's frame.
    this.hinge = new CANNON.HingeConstraint(this.bob, this.pivot, {
      pivotA: new CANNON.Vec3(0, 0, p.L),
      axisA: kAxis,
      pivotB: new CANNON.Vec3(0, 0, 0),
      axisB: kAxis,
      collideConnected: false,
    });
    // Trap (soft hinge, README): every Equation is made with the SPOOK
    // parameters of stiffness 1e7 and relaxation 4 at a step of 1/60 s,
    // whatever the world's step; they are set again only when asked.
    const spookStep = settings.spook_at_dt ? dt : 1 / 60;
    if (
      settings.spook_at_dt ||
      settings.stiffness !== kCannonDefaults.stiffness ||
      settings.relaxation !== kCannonDefaults.relaxation
    ) {
      for (const eq of this.hinge.equations) {
        eq.setSpookParams(settings.stiffness, settings.relaxation, spookStep);
      }
    }
    world.addConstraint(this.hinge);

    this.damped = p.c_theta !== 0 || p.c_x !== 0 || p.F0 !== 0 || p.T0 !== 0;
    this.arm = new CANNON.Vec3();
    this.force = new CANNON.Vec3();
    this.theta = 0;
  }

  setState(s) {
    const [theta, x, thetadot, xdot] = s;
    const { L, a } = this.p;
    const bob = this.bob;
    bob.position.set(L * Math.sin(theta), 0, -L * Math.cos(theta));
    bob.quaternion.setFromAxisAngle(kAxis, theta);
    bob.velocity.set(thetadot * L * Math.cos(theta), 0, thetadot * L * Math.sin(theta));
    bob.angularVelocity.set(0, -thetadot, 0);
    bob.updateInertiaWorld(true);
    bob.previousPosition.copy(bob.position);
    bob.previousQuaternion.copy(bob.quaternion);
    this.cart.position.set(x, 0, -a);
    this.cart.velocity.set(xdot, 0, 0);
    this.cart.angularVelocity.set(0, 0, 0);
    this.cart.quaternion.set(0, 0, 0, 1);
    for (const b of [this.bob, this.cart]) {
      b.force.set(0, 0, 0);
      b.torque.set(0, 0, 0);
      b.vlambda.set(0, 0, 0);
      b.wlambda.set(0, 0, 0);
    }
    this.world.time = 0;
    this.world.stepnumber = 0;
    this.steps = 0;
    this.theta = theta;
  }

  // theta and thetadot from the bob's centre relative to the pivot, theta
  // unwrapped onto the branch of the last one read
  // (engines/maximal_coordinates.h).
  readPendulum() {
    const c = this.bob.position;
    const v = this.bob.velocity;
    const wrapped = Math.atan2(c.x, -c.z);
    const turn = 2 * Math.PI;
    this.theta = wrapped + turn * Math.round((this.theta - wrapped) / turn);
    return [this.theta, (c.x * v.z - c.z * v.x) / (c.x * c.x + c.z * c.z)];
  }

  // The loads of the step from time t, on forces the last step cleared.
  applyLoads(t) {
    const { k, L, a, c_theta, c_x, F0, T0, Omega } = this.p;
    const bob = this.bob;
    // The spring at P, a from the pivot along the rod: L - a above the bob's
    // centre in its own frame; horizontal, its elongation the x distance.
    this.arm.set(0, 0, L - a);
    bob.quaternion.vmult(this.arm, this.arm);
    const e = this.cart.position.x - (bob.position.x + this.arm.x);
    this.force.set(k * e, 0, 0);
    bob.applyForce(this.force, this.arm);
    this.cart.force.x -= k * e;
    if (this.damped) {
      // The generalised forces of the step's starting velocities and time: a
      // torque about the hinge's axis (0, -1, 0) and a force along the rail.
      const thetadot = this.readPendulum()[1];
      const drive = Math.sin(Omega * t);
      bob.torque.y -= T0 * drive - c_theta * thetadot;
      this.cart.force.x += F0 * drive - c_x * this.cart.velocity.x;
    }
  }

  step() {
    this.applyLoads(this.steps * this.dt);
    this.world.step(this.dt);
    this.steps += 1;
  }

  read(row, offset) {
    const [theta, thetadot] = this.readPendulum();
    const c = this.bob.position;
    const cart = this.cart.position;
    row[offset] = this.world.time;
    row[offset + 1] = theta;
    row[offset + 2] = cart.x;
    row[offset + 3] = thetadot;
    row[offset + 4] = this.cart.velocity.x;
    // The drift: the bob's distance from the pivot beyond L, the cart's from its rail.
    row[offset + 5] = Math.hypot(c.x, c.y, c.z) - this.p.L;
    row[offset + 6] = Math.hypot(cart.y, cart.z + this.p.a);
  }
}

export function build(request) {
  const p = request.parameters;
  const settings = settingsOf(request.variant, request.options);
  if (!(p.bob_radius > 0)) {
    return {
      refusal:
        "cannon-es needs a bob of positive rotational inertia (bob_radius > 0): a body of " +
        "zero inertia is given an infinite one",
    };
  }
  const sim = new CannonSimulation(p, request.dt, settings);
  sim.setState(request.state);
  const info = {
    precision: "double (JavaScript numbers)",
    solver:
      `GSSolver, until an iteration's impulse change is below ${settings.tolerance} N s, ` +
      `at most ${settings.iterations} iterations`,
    hinge_spook: `stiffness ${settings.stiffness}, relaxation ${settings.relaxation}, step ${
      settings.spook_at_dt ? "the world's dt" : "1/60 s (cannon-es's)"
    }`,
    bob_inertia_cm: `${1 / sim.bob.invInertiaWorld.elements[4]} kg m^2 (the solver's)`,
    body_damping: `${settings.damping} linear and angular, pow(1 - d, dt) per step`,
    cart: "linearFactor (1, 0, 0), angularFactor (0, 0, 0)",
    stepping: "world.step(dt), fixed, no interpolation; sleeping off; no contacts",
  };
  return {
    simulation: sim,
    info,
    drift: true,
    statisticsPerStep: { dynamics_evaluations: 1 },
  };
}
