// The pendulum-spring-cart of docs/model.md in Jolt Physics: the bob a
// dynamic body on a hinge to the fixed world at the pivot, the cart a
// dynamic body on a slider along x at z = -a, the spring, damping and
// forcing as body loads applied before each step. Each trap is handled where
// a comment names it: Trap (<name>, README) for Jolt's own, listed in
// engines/jolt/README.md, and Trap (<name>, docs/engine-traps.md) for those
// every engine sets.

// Jolt's own settings a variant or option may change; the rest stay at
// Jolt's defaults.
export const kDefaults = {
  velocity_steps: 10, // PhysicsSettings::mNumVelocitySteps
  position_steps: 2, // PhysicsSettings::mNumPositionSteps
  body_damping: 0, // linear and angular damping of both bodies (Jolt's own is 0.05)
};

// The one object layer: its bodies never collide with each other.
const kLayer = 0;

// A velocity bound far above any motion the input limits allow, squared
// still finite in float.
const kNoVelocityClamp = 1e15;

export class JoltSystem {
  constructor(Jolt, p, dt, settings) {
    this.J = Jolt;
    this.p = p;
    // Trap (float time step, README): Jolt's Update takes the step as a
    // float; Jolt keeps no clock, so the clock and the forcing's time count
    // steps of dt, as the protocol says.
    this.dt = dt;
    this.h = Math.fround(dt);
    this.damped = p.c_theta !== 0 || p.c_x !== 0;
    this.forced = p.F0 !== 0 || p.T0 !== 0;
    this.steps = 0;
    this.theta = 0;
    this.makeWorld(settings);
  }

  makeWorld(settings) {
    const J = this.J;
    const p = this.p;
    // No contacts: one object layer that does not collide with itself, one
    // broad-phase layer.
    const pairs = new J.ObjectLayerPairFilterTable(1);
    pairs.DisableCollision(kLayer, kLayer);
    const broad = new J.BroadPhaseLayerInterfaceTable(1, 1);
    broad.MapObjectToBroadPhaseLayer(kLayer, new J.BroadPhaseLayer(0));
    const js = new J.JoltSettings();
    js.mMaxBodies = 4;
    js.mMaxBodyPairs = 4;
    js.mMaxContactConstraints = 4;
    js.mObjectLayerPairFilter = pairs;
    js.mBroadPhaseLayerInterface = broad;
    js.mObjectVsBroadPhaseLayerFilter = new J.ObjectVsBroadPhaseLayerFilterTable(
      broad,
      1,
      pairs,
      1,
    );
    this.jolt = new J.JoltInterface(js);
    J.destroy(js);
    this.system = this.jolt.GetPhysicsSystem();
    this.bodies = this.system.GetBodyInterface();
    this.system.SetGravity(new J.Vec3(0, 0, -p.g));
    const ps = this.system.GetPhysicsSettings();
    ps.mNumVelocitySteps = settings.velocity_steps;
    ps.mNumPositionSteps = settings.position_steps;
    this.system.SetPhysicsSettings(ps);

    // The bodies are made in the reference pose (theta = 0, x = 0), where
    // the joints' frames are set; setState then places them.
    // Trap (inertia, docs/engine-traps.md): the bob's inertia about its own
    // centre, 2/5 m1 r^2 (zero inertia is refused before this point).
    const icm = 0.4 * p.m1 * p.bob_radius * p.bob_radius;
    this.bob = this.makeBody(p.m1, icm, p.bob_radius, new J.RVec3(0, 0, -p.L), settings);
    // The cart's rotational inertia plays no part: the slider locks it.
    this.cart = this.makeBody(p.m2, 1, 0.05, new J.RVec3(0, 0, -p.a), settings);

    const fixed = J.JoltInterface.prototype.sGetFixedToWorldBody();
    // The hinge at the pivot (the world origin), L above the bob's centre.
    // Trap (sign, docs/engine-traps.md): about (0, -1, 0), so that positive
    // theta swings the bob towards +x.
    const hinge = new J.HingeConstraintSettings();
    hinge.mSpace = J.EConstraintSpace_WorldSpace;
    hinge.mPoint1 = new J.RVec3(0, 0, 0);
    hinge.mPoint2 = new J.RVec3(0, 0, 0);
    hinge.mHingeAxis1 = new J.Vec3(0, -1, 0);
    hinge.mHingeAxis2 = new J.Vec3(0, -1, 0);
    hinge.mNormalAxis1 = new J.Vec3(1, 0, 0);
    hinge.mNormalAxis2 = new J.Vec3(1, 0, 0);
    this.hinge = hinge.Create(fixed, this.bob);
    // The rail: a slider along x through (0, 0, -a), free along it (no
    // limits), every other degree of freedom of the cart locked.
    const slider = new J.SliderConstraintSettings();
    slider.mSpace = J.EConstraintSpace_WorldSpace;
    slider.mAutoDetectPoint = false;
    slider.mPoint1 = new J.RVec3(0, 0, -p.a);
    slider.mPoint2 = new J.RVec3(0, 0, -p.a);
    slider.mSliderAxis1 = new J.Vec3(1, 0, 0);
    slider.mSliderAxis2 = new J.Vec3(1, 0, 0);
    slider.mNormalAxis1 = new J.Vec3(0, 1, 0);
    slider.mNormalAxis2 = new J.Vec3(0, 1, 0);
    this.slider = slider.Create(fixed, this.cart);
    this.system.AddConstraint(this.hinge);
    this.system.AddConstraint(this.slider);
    J.destroy(hinge);
    J.destroy(slider);

    // Scratch vectors for the loads: a `new` in the wasm heap is never
    // collected, so the step allocates none.
    this.force = new J.Vec3(0, 0, 0);
    this.point = new J.RVec3(0, 0, 0);
    this.spin = new J.Vec3(0, 0, 0);
    this.rotation = new J.Quat(0, 0, 0, 1);
  }

  makeBody(mass, inertia, radius, centre, settings) {
    const J = this.J;
    const shape = new J.SphereShape(radius > 0 ? radius : 0.01);
    const bcs = new J.BodyCreationSettings(
      shape,
      centre,
      new J.Quat(0, 0, 0, 1),
      J.EMotionType_Dynamic,
      kLayer,
    );
    // Trap (mass from density, README): Jolt computes mass and inertia from
    // the shape's density (1000 kg/m^3); the model's are given instead.
    const mp = new J.MassProperties();
    mp.mMass = mass;
    mp.mInertia = J.Mat44.prototype.sScale(inertia);
    bcs.mOverrideMassProperties = J.EOverrideMassProperties_MassAndInertiaProvided;
    bcs.mMassPropertiesOverride = mp;
    // Trap (body damping, README): Jolt damps every body's velocities by
    // default; off unless the body_damping option puts it back.
    bcs.mLinearDamping = settings.body_damping;
    bcs.mAngularDamping = settings.body_damping;
    // Trap (sleeping, README): a slow body falls asleep and freezes.
    bcs.mAllowSleeping = false;
    // Trap (velocity clamps, README): Jolt caps every body's speeds.
    bcs.mMaxLinearVelocity = kNoVelocityClamp;
    bcs.mMaxAngularVelocity = kNoVelocityClamp;
    bcs.mGravityFactor = 1;
    const body = this.bodies.CreateBody(bcs);
    this.bodies.AddBody(body.GetID(), J.EActivation_Activate);
    J.destroy(bcs);
    J.destroy(mp);
    return body;
  }

  // The state of docs/model.md (the scratch vectors hold each body's
  // position, velocity and rotation in turn): the bob rotated by theta about (0, -1, 0),
  // its centre on the circle moving along it at L thetadot, turning at
  // thetadot; the cart on the rail, unrotated.
  setState([theta, x, thetadot, xdot]) {
    const p = this.p;
    const half = 0.5 * theta;
    this.rotation.Set(0, -Math.sin(half), 0, Math.cos(half));
    this.point.Set(p.L * Math.sin(theta), 0, -p.L * Math.cos(theta));
    this.force.Set(p.L * thetadot * Math.cos(theta), 0, p.L * thetadot * Math.sin(theta));
    this.spin.Set(0, -thetadot, 0);
    this.bodies.SetPositionRotationAndVelocity(
      this.bob.GetID(),
      this.point,
      this.rotation,
      this.force,
      this.spin,
    );
    this.rotation.Set(0, 0, 0, 1);
    this.point.Set(x, 0, -p.a);
    this.force.Set(xdot, 0, 0);
    this.spin.Set(0, 0, 0);
    this.bodies.SetPositionRotationAndVelocity(
      this.cart.GetID(),
      this.point,
      this.rotation,
      this.force,
      this.spin,
    );
    // Nothing left from before: no forces, no warm start from the
    // constraints' last impulses.
    this.bob.ResetForce();
    this.bob.ResetTorque();
    this.cart.ResetForce();
    this.cart.ResetTorque();
    this.hinge.ResetWarmStart();
    this.slider.ResetWarmStart();
    this.steps = 0;
    this.theta = theta;
  }

  // One step of dt: the loads of the step's start, then Jolt's Update with
  // one collision step.
  step() {
    this.applyLoads(this.steps * this.dt);
    // Trap (collision steps, README): one; more would split dt into
    // substeps, each a step of its own.
    this.jolt.Step(this.h, 1);
    this.steps += 1;
  }

  // The spring between its attachment points, P on the bob (a from the
  // pivot along the rod, L - a above the bob's centre in its own frame) and
  // the cart's centre; horizontal, so its elongation is the difference of
  // their x. Trap (forces cleared or kept by the step,
  // docs/engine-traps.md): Jolt clears the accumulated forces after each
  // step, and setState clears them: they are applied fresh every step.
  applyLoads(t) {
    const p = this.p;
    const c = this.bob.GetCenterOfMassPosition();
    const cx = c.GetX();
    const cy = c.GetY();
    const cz = c.GetZ();
    const up = this.bob.GetRotation().RotateAxisZ();
    const arm = p.L - p.a;
    const px = cx + arm * up.GetX();
    this.point.Set(px, cy + arm * up.GetY(), cz + arm * up.GetZ());
    const force = p.k * (this.cart.GetCenterOfMassPosition().GetX() - px);
    this.force.Set(force, 0, 0);
    this.bob.AddForce(this.force, this.point);
    this.force.Set(-force, 0, 0);
    this.cart.AddForce(this.force);
    if (this.damped || this.forced) this.addDampingAndForcing(t);
  }

  // The damping and the forcing (docs/model.md) as the body loads whose
  // virtual work is that of Q_theta = -c_theta thetadot + T0 sin(Omega t)
  // and Q_x = -c_x xdot + F0 sin(Omega t): a torque about the hinge's axis
  // (0, -1, 0) on the bob and a force along x on the cart, from the step's
  // starting velocities at the step's starting time (explicit).
  addDampingAndForcing(t) {
    const p = this.p;
    const s = p.Omega !== 0 ? Math.sin(p.Omega * t) : 0;
    const thetadot = -this.bob.GetAngularVelocity().GetY();
    const xdot = this.cart.GetLinearVelocity().GetX();
    const torque = p.T0 * s - p.c_theta * thetadot;
    this.force.Set(0, -torque, 0);
    this.bob.AddTorque(this.force);
    this.force.Set(p.F0 * s - p.c_x * xdot, 0, 0);
    this.cart.AddForce(this.force);
  }

  // t, theta, x, thetadot, xdot, and the pivot's and the rail's drift.
  // theta and thetadot from the bob's centre relative to the pivot, as
  // engines/maximal_coordinates.h's read_pendulum does: atan2 unwrapped onto
  // the branch of the last theta, and the rate of that angle.
  read(row, offset) {
    const p = this.p;
    const c = this.bob.GetCenterOfMassPosition();
    const v = this.bob.GetLinearVelocity();
    const x = c.GetX();
    const z = c.GetZ();
    const wrapped = Math.atan2(x, -z);
    const turn = 2 * Math.PI;
    this.theta = wrapped + turn * Math.round((this.theta - wrapped) / turn);
    const cart = this.cart.GetCenterOfMassPosition();
    row[offset] = this.steps * this.dt;
    row[offset + 1] = this.theta;
    row[offset + 2] = cart.GetX();
    row[offset + 3] = (x * v.GetZ() - z * v.GetX()) / (x * x + z * z);
    row[offset + 4] = this.cart.GetLinearVelocity().GetX();
    row[offset + 5] = Math.hypot(x, c.GetY(), z) - p.L;
    row[offset + 6] = Math.hypot(cart.GetY(), cart.GetZ() + p.a);
  }
}
