// The scenario as MJCF for MuJoCo 3, the model of engines/mujoco/ (MuJoCo
// 2.2) without its spring callback: the same bodies, joints, inertials and
// dof damping, loaded from the module's in-memory file system.

// MJCF's name for each variant's integrator.
export const kIntegrators = {
  euler: "Euler",
  rk4: "RK4",
  implicit: "implicit",
  implicitfast: "implicitfast",
};

// docs/model.md: the bob's inertia about its own centre, 2/5 m1 r^2.
export function bobInertiaCm(p) {
  return 0.4 * p.m1 * p.bob_radius * p.bob_radius;
}

// Every number as JavaScript's shortest round-trip text, which MuJoCo's
// parser reads back as the same double.
function num(value) {
  return String(value);
}

// MJCF of the scenario. Trap (default gravity, docs/adding-an-engine.md): g
// is the scenario's. Trap (geoms cost every step, engines/mujoco/README.md):
// no geom; the inertials give the masses. Trap (bad numbers reset the state,
// README): autoreset is disabled so that a blow-up stays a blow-up.
export function makeMjcf(p, variant, dt) {
  const icm = num(bobInertiaCm(p));
  return `<mujoco model="modalbench">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="${num(dt)}" gravity="0 0 ${num(-p.g)}" integrator="${kIntegrators[variant]}">
    <flag contact="disable" autoreset="disable"/>
  </option>
  <worldbody>
    <body name="pendulum">
      <!-- Trap (sign, docs/engine-traps.md): about -y, positive theta swings the
           bob towards +x. -->
      <joint name="theta" type="hinge" axis="0 -1 0" damping="${num(p.c_theta)}"/>
      <!-- Trap (inertia, docs/engine-traps.md): the inertia about the bob's own
           centre; MuJoCo adds m1 L^2. The rod is massless. -->
      <inertial pos="0 0 ${num(-p.L)}" mass="${num(p.m1)}" diaginertia="${icm} ${icm} ${icm}"/>
    </body>
    <body name="cart" pos="0 0 ${num(-p.a)}">
      <joint name="x" type="slide" axis="1 0 0" damping="${num(p.c_x)}"/>
      <inertial pos="0 0 0" mass="${num(p.m2)}" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
`;
}

// Loads MJCF text through the module's in-memory file system.
export function loadModel(mujoco, xml) {
  const file = "/modalbench.xml";
  mujoco.FS.writeFile(file, xml);
  try {
    return mujoco.MjModel.loadFromXML(file);
  } finally {
    mujoco.FS.unlink(file);
  }
}

// Throws unless the compiled model is laid out as the driver reads it: theta
// and x are qpos and dof 0 and 1, the spring of the driver being the model's
// only force besides gravity and damping.
export function checkLayout(model) {
  const ok = model.njnt === 2 && model.nq === 2 && model.nv === 2 && model.nu === 0 &&
    model.nbody === 3;
  if (!ok) throw new Error("the compiled model is not laid out as makeMjcf writes it");
}

// Trap (sign, docs/adding-an-engine.md): the bob's centre must be at
// (L sin theta, 0, -L cos theta) and the cart at (x, 0, -a), checked on a
// test pose before anything runs.
export function checkGeometry(mujoco, model, data, p) {
  const theta = 0.3;
  const x = 0.05;
  const qpos = data.qpos;
  qpos[0] = theta;
  qpos[1] = x;
  mujoco.mj_kinematics(model, data);
  const body = mujoco.mjtObj.mjOBJ_BODY.value;
  const bob = mujoco.mj_name2id(model, body, "pendulum");
  const cart = mujoco.mj_name2id(model, body, "cart");
  const c = data.xipos;
  const tol = 1e-12 * (1 + p.L);
  const bad = Math.abs(c[3 * bob] - p.L * Math.sin(theta)) > tol ||
    Math.abs(c[3 * bob + 1]) > tol ||
    Math.abs(c[3 * bob + 2] + p.L * Math.cos(theta)) > tol ||
    Math.abs(c[3 * cart] - x) > tol || Math.abs(c[3 * cart + 2] + p.a) > tol;
  if (bad) {
    throw new Error(
      `sign convention: at theta = ${theta}, x = ${x} the bob is at (${c[3 * bob]}, ` +
        `${c[3 * bob + 1]}, ${c[3 * bob + 2]}) and the cart at x = ${c[3 * cart]}`,
    );
  }
}
