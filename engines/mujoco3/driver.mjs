// modalbench's driver for MuJoCo 3 (the official WebAssembly module, npm
// mujoco-js): the model of engines/mujoco/ in MJCF, the damping the joints'
// own, the spring and the forcing a generalised force in qfrc_applied that
// the driver sets from the state and time each dynamics evaluation sees.
import loadMujoco from "mujoco-js";

import { serve } from "../external/node/protocol.mjs";
import {
  bobInertiaCm,
  checkGeometry,
  checkLayout,
  kIntegrators,
  loadModel,
  makeMjcf,
} from "./model.mjs";

// Loaded once: compiling the module costs far more than any build.
const mujoco = await loadMujoco();

// MuJoCo's own bound on a sane number (mjMAXVAL), as mj_checkPos,
// mj_checkVel and mj_checkAcc apply it.
const kMaxVal = 1e10;

function isBad(v) {
  return !(v >= -kMaxVal && v <= kMaxVal);
}

// The classical RK4 tableau as MuJoCo's mj_RungeKutta holds it: the stages'
// weights of the previous stage (RK4_A's diagonal, its other entries 0), the
// stages' time fractions (row sums of RK4_A) and the final weights (RK4_B).
const kStageWeight = [0.5, 0.5, 1];
const kStageTime = [0.5, 0.5, 1];
const kFinal = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];

class MujocoSimulation {
  constructor(model, data, p, variant) {
    this.model = model;
    this.data = data;
    this.h = model.opt.timestep;
    this.k = p.k;
    this.a = p.a;
    this.torque = p.T0;
    this.force = p.F0;
    this.omega = p.Omega;
    this.forced = p.T0 !== 0 || p.F0 !== 0;
    this.rk4 = variant === "rk4";
    this.t = 0;
    this.diverged = false;
    // RK4's stage states X[i] and accelerations F[i], kept between steps.
    this.xq = new Float64Array(4);
    this.xx = new Float64Array(4);
    this.vq = new Float64Array(4);
    this.vx = new Float64Array(4);
    this.aq = new Float64Array(4);
    this.ax = new Float64Array(4);
    this.views();
  }

  // Trap (views of the module's memory, README): each property read of an
  // mjData array makes a new view, costing a fraction of a step; the views
  // are kept, and made again if the module's memory grows (which detaches
  // them, their length then 0).
  views() {
    const d = this.data;
    this.qpos = d.qpos;
    this.qvel = d.qvel;
    this.qacc = d.qacc;
    this.applied = d.qfrc_applied;
  }

  // The spring (docs/model.md: horizontal, exact) and the forcing at time t,
  // as the native adapter's mjcb_passive computes them, into qfrc_applied.
  applySpring(theta, x, t) {
    const e = x - this.a * Math.sin(theta);
    let f0 = this.k * this.a * Math.cos(theta) * e;
    let f1 = -(this.k * e);
    if (this.forced) {
      const s = Math.sin(this.omega * t);
      f0 += this.torque * s;
      f1 += this.force * s;
    }
    this.applied[0] = f0;
    this.applied[1] = f1;
  }

  setState(state) {
    const m = this.model;
    const d = this.data;
    mujoco.mj_resetData(m, d);
    if (this.qpos.length === 0) this.views();
    this.qpos[0] = state[0];
    this.qpos[1] = state[1];
    this.qvel[0] = state[2];
    this.qvel[1] = state[3];
    d.time = 0;
    this.t = 0;
    mujoco.mj_forward(m, d);
    this.diverged = false;
  }

  step() {
    if (this.qpos.length === 0) this.views();
    // Both return whether the accelerations at the step's start were bad.
    const badAcceleration = this.rk4 ? this.stepRk4() : this.stepMujoco();
    const q = this.qpos;
    const v = this.qvel;
    // Trap (bad numbers reset the state, README): with autoreset off MuJoCo
    // keeps a bad number; one in the state or in the step's first
    // accelerations (what mj_checkPos, mj_checkVel and mj_checkAcc test) is a
    // divergence, as their warning is in the native adapter.
    this.diverged =
      this.diverged || badAcceleration || isBad(q[0]) || isBad(q[1]) || isBad(v[0]) || isBad(v[1]);
  }

  // Euler, implicit and implicitfast evaluate the forces once, at the step's
  // start, in mj_step's own mj_forward: the spring set from that state and
  // the forcing at that time are what the native callback computes there.
  stepMujoco() {
    const q = this.qpos;
    this.applySpring(q[0], q[1], this.t);
    mujoco.mj_step(this.model, this.data);
    // mj_step's clock, kept here by the same sum (time += timestep).
    this.t += this.h;
    return isBad(this.qacc[0]) || isBad(this.qacc[1]);
  }

  // Trap (RK4 stages, README): mjINT_RK4 would hold qfrc_applied through its
  // stages. The step is mj_RungeKutta's, operation for operation, with each
  // stage's mj_forward seeing the spring of its own state and the forcing
  // of its own time.
  stepRk4() {
    const m = this.model;
    const d = this.data;
    const h = this.h;
    const t = this.t;
    const q = this.qpos;
    const v = this.qvel;
    const acc = this.qacc;
    const q0 = q[0];
    const q1 = q[1];
    const { xq, xx, vq, vx, aq, ax } = this;
    xq[0] = q0;
    xx[0] = q1;
    vq[0] = v[0];
    vx[0] = v[1];
    // mj_step's own evaluation, at the step's start.
    this.applySpring(q0, q1, t);
    mujoco.mj_forward(m, d);
    aq[0] = acc[0];
    ax[0] = acc[1];
    for (let i = 1; i < 4; ++i) {
      const w = kStageWeight[i - 1];
      // X[i] = X[0] '+' h dX, dX = w F[i-1] (mj_integratePos, mju_addToScl).
      xq[i] = q0 + h * (vq[i - 1] * w);
      xx[i] = q1 + h * (vx[i - 1] * w);
      vq[i] = vq[0] + aq[i - 1] * w * h;
      vx[i] = vx[0] + ax[i - 1] * w * h;
      q[0] = xq[i];
      q[1] = xx[i];
      v[0] = vq[i];
      v[1] = vx[i];
      this.applySpring(xq[i], xx[i], t + kStageTime[i - 1] * h);
      // As mj_RungeKutta: sensors and energy skipped.
      mujoco.mj_forwardSkip(m, d, 0, 1);
      aq[i] = acc[0];
      ax[i] = acc[1];
    }
    // mj_advance with dX = sum_j B[j] F[j], summed from zero as mju_addToScl.
    let dq = 0;
    let dx = 0;
    let dvq = 0;
    let dvx = 0;
    for (let j = 0; j < 4; ++j) {
      dq += vq[j] * kFinal[j];
      dx += vx[j] * kFinal[j];
      dvq += aq[j] * kFinal[j];
      dvx += ax[j] * kFinal[j];
    }
    v[0] = vq[0] + dvq * h;
    v[1] = vx[0] + dvx * h;
    q[0] = q0 + h * dq;
    q[1] = q1 + h * dx;
    this.t = t + h;
    return isBad(aq[0]) || isBad(ax[0]);
  }

  read(row, offset) {
    row[offset] = this.t;
    if (this.diverged) {
      row.fill(NaN, offset + 1, offset + 5);
      return;
    }
    row[offset + 1] = this.qpos[0];
    row[offset + 2] = this.qpos[1];
    row[offset + 3] = this.qvel[0];
    row[offset + 4] = this.qvel[1];
  }
}

// MuJoCo's own count of its forward dynamics (mjData timer[mjTIMER_FORWARD],
// kept without a timer callback), as the native adapter's statistics() reads.
function forwardCalls(data) {
  const timers = data.timer;
  const timer = timers.get(mujoco.mjtTimer.mjTIMER_FORWARD.value);
  const n = timer.number;
  timer.delete();
  timers.delete();
  return n;
}

function describeDamping(p) {
  if (p.c_theta === 0 && p.c_x === 0) return "0";
  return `hinge ${p.c_theta}, slide ${p.c_x} (the joints' damping attribute)`;
}

function build(request) {
  const { variant, dt, parameters: p, state } = request;
  if (!(variant in kIntegrators)) throw new Error(`build: no variant '${variant}'`);
  // Trap (zero inertia, docs/engine-traps.md): MuJoCo refuses a body without
  // rotational inertia; refused here first, with the native adapter's reason.
  if (!(bobInertiaCm(p) > 0)) {
    return {
      refusal: `bob_radius = ${p.bob_radius} m gives the bob no rotational inertia, and MuJoCo ` +
        "needs positive rotational inertia (use bob_radius > 0, e.g. the 'paper' scenario)",
    };
  }
  const model = loadModel(mujoco, makeMjcf(p, variant, dt));
  checkLayout(model);
  const data = new mujoco.MjData(model);
  checkGeometry(mujoco, model, data, p);
  const simulation = new MujocoSimulation(model, data, p, variant);
  // Counted over one step from the initial state, then the state set afresh:
  // what a step costs in mj_forward calls, by MuJoCo's own counter.
  simulation.setState(state);
  const before = forwardCalls(data);
  simulation.step();
  const evaluations = forwardCalls(data) - before;
  simulation.setState(state);
  const rk4 = variant === "rk4";
  const forced = p.T0 !== 0 || p.F0 !== 0;
  let forcing = "none";
  if (forced) {
    forcing = rk4 ? "qfrc_applied at each RK4 stage's time" : "qfrc_applied at the step's start";
  }
  return {
    simulation,
    info: {
      precision: "double (mjtNum, 8 bytes)",
      integrator: rk4
        ? "RK4 (mj_RungeKutta's tableau, stages driven by the driver)"
        : kIntegrators[variant],
      timestep: String(dt),
      spring: rk4
        ? "qfrc_applied from each stage's state, every RK4 stage"
        : "qfrc_applied from the step's start state (the step's one evaluation)",
      contacts: "disabled",
      joint_damping: describeDamping(p),
      forcing,
      armature: "0",
      autoreset: "disabled (a bad number is divergence, not a reset)",
      dynamics_evaluations: "mj_forward calls (mjData timer[mjTIMER_FORWARD].number)",
    },
    drift: false,
    statisticsPerStep: { dynamics_evaluations: evaluations },
  };
}

serve({ engine: "mujoco3", version: mujoco.mj_versionString(), build });
