// The MuJoCo adapter: the scenario as MJCF, loaded from memory; the spring
// and the forcing as a passive force evaluated at every integrator stage, the
// damping as the joints' own (native) dof damping.
#include "engines/mujoco/mujoco_adapter.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "engines/ball_joint_coordinates.h"
#include "engines/geometry_check.h"

namespace modalbench::engines::mujoco {

namespace {

// The spring's and the forcing's parameters travel inside each model, as the
// custom numeric field below, so that one process-wide callback serves every
// model. Its numbers: k, a, T0, F0, Omega, and a tag that tag_spring() writes
// once the model is compiled: the model's own address, so that the callback
// recognises modalbench's models by one comparison, with no name looked up
// per call.
constexpr const char* kSpringField = "modalbench_spring";
constexpr int kSpringSize = 6;  // k, a, T0, F0, Omega, tag
constexpr int kTag = kSpringSize - 1;
// The ball joint's (Joint::kBall) own field, of another name and size, so
// that the callback tells the two layouts apart by the size alone: k, a,
// F0, Omega, tag (no T0: refused for the ball joint).
constexpr const char* kBallSpringField = "modalbench_ball_spring";
constexpr int kBallSpringSize = 5;
constexpr int kBallTag = kBallSpringSize - 1;
static_assert(sizeof(mjtNum) == sizeof(std::uint64_t) &&
                  sizeof(std::uintptr_t) <= sizeof(std::uint64_t),
              "the spring's tag is a model address held in one mjtNum");

// The tag of model `m` is its address, held as the bits of one mjtNum and
// compared as bits, never as a number (an address read as a double is a
// subnormal, which a flush-to-zero mode would compare equal to 0).
std::uint64_t address_of(const mjModel* m) {
  return static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(m));
}

// Trap (RK4 stages, README): the spring must be evaluated at every stage of
// RK4. mjcb_passive runs inside every mj_forward, so RK4's four stages each
// see the spring of their own state (qfrc_applied would be held through them,
// making RK4 first order). Trap (one passive-force callback, README): it is
// one pointer for the whole process: it is set once and reads everything from
// the model it is called with, so it is correct for any number of models in
// any number of threads. Models not built here get no force: only a model
// whose numeric field 0 has three numbers, the last its own address (written
// by tag_spring()), is one of modalbench's. Trap (cost per call, README): the
// test is a few loads and one comparison, not a name compared on every call
// (four calls a step under RK4).
// The ball joint's spring (docs/model.md, section 10): the horizontal force
// k e along +x on the rod's point P, a from the pivot along u, where e = x -
// a u_x. Its generalised force on the ball's three dofs is its moment about
// the pivot, a u x (k e, 0, 0), in the body's frame (the ball's qvel is the
// body's angular velocity in its own frame); -k e on the cart. u is the
// body's -z axis from d->xmat, which mj_kinematics has just computed from
// this stage's (normalised) quaternion. Joint 0 is the ball (qpos 0-3, dofs
// 0-2), joint 1 the slide (qpos 4, dof 3): checked by tag_spring().
void ball_spring_passive_force(mjData* d, const mjtNum* spring) {
  const mjtNum k = spring[0];
  const mjtNum a = spring[1];
  const mjtNum* r = d->xmat + 9 * 1;  // body 1, the pendulum; row-major
  const mjtNum u[3] = {-r[2], -r[5], -r[8]};
  const mjtNum elongation = d->qpos[4] - a * u[0];
  const mjtNum f = k * elongation;
  // a u x (f, 0, 0) = a f (0, u_z, -u_y), in the world frame.
  const mjtNum torque[3] = {0.0, a * f * u[2], -a * f * u[1]};
  mjtNum local[3];
  mju_mulMatTVec(local, r, torque, 3, 3);
  d->qfrc_passive[0] += local[0];
  d->qfrc_passive[1] += local[1];
  d->qfrc_passive[2] += local[2];
  d->qfrc_passive[3] -= f;
  const mjtNum force = spring[2];
  if (force != 0.0) d->qfrc_passive[3] += force * std::sin(spring[3] * d->time);
}

void spring_passive_force(const mjModel* m, mjData* d) {
  if (m->nnumeric >= 1 && m->numeric_size[0] == kBallSpringSize) {
    const mjtNum* spring = m->numeric_data + m->numeric_adr[0];
    if (std::bit_cast<std::uint64_t>(spring[kBallTag]) == address_of(m)) {
      ball_spring_passive_force(d, spring);
    }
    return;
  }
  if (m->nnumeric < 1 || m->numeric_size[0] != kSpringSize) return;
  const mjtNum* spring = m->numeric_data + m->numeric_adr[0];
  if (std::bit_cast<std::uint64_t>(spring[kTag]) != address_of(m)) return;
  const mjtNum k = spring[0];
  const mjtNum a = spring[1];
  // Joint 0 is the hinge (theta), joint 1 the slide (x), each with one qpos
  // and one dof at index 0 and 1 (make_mjcf; checked by tag_spring()).
  const mjtNum theta = d->qpos[0];
  // docs/model.md: the horizontal spring, exact (not linearised).
  const mjtNum elongation = d->qpos[1] - a * std::sin(theta);
  d->qfrc_passive[0] += k * a * std::cos(theta) * elongation;
  d->qfrc_passive[1] -= k * elongation;
  // Trap (forcing at the stage's time, README): the forcing T0 sin(Omega t)
  // on theta and F0 sin(Omega t) on x (docs/model.md), from d->time, which
  // RK4 sets to each stage's own time before the stage's mj_forward (the
  // step's start under Euler and implicit). Skipped when unforced, so that
  // an unforced model's passive force is the spring's alone.
  const mjtNum torque = spring[2];
  const mjtNum force = spring[3];
  if (torque != 0.0 || force != 0.0) {
    const mjtNum s = std::sin(spring[4] * d->time);
    d->qfrc_passive[0] += torque * s;
    d->qfrc_passive[1] += force * s;
  }
}

// Resolves the spring once per model, after it is compiled: checks that the
// model is laid out as the callback reads it (field 0 is the spring, with
// its three numbers; theta and x are qpos and dof 0 and 1) and writes the
// tag that makes the callback act on it.
void tag_ball_spring(mjModel* m) {
  const bool ok =
      m->nnumeric == 1 && std::strcmp(m->names + m->name_numericadr[0], kBallSpringField) == 0 &&
      m->numeric_size[0] == kBallSpringSize && m->njnt == 2 && m->nq == 5 && m->nv == 4 &&
      m->jnt_type[0] == mjJNT_BALL && m->jnt_qposadr[0] == 0 && m->jnt_qposadr[1] == 4 &&
      m->jnt_dofadr[0] == 0 && m->jnt_dofadr[1] == 3 && m->nbody == 3 && m->jnt_bodyid[0] == 1;
  if (!ok)
    throw std::logic_error(
        "MuJoCo adapter: the compiled model is not laid out as make_ball_mjcf writes it");
  m->numeric_data[m->numeric_adr[0] + kBallTag] = std::bit_cast<mjtNum>(address_of(m));
}

void tag_spring(mjModel* m) {
  const bool ok = m->nnumeric == 1 &&
                  std::strcmp(m->names + m->name_numericadr[0], kSpringField) == 0 &&
                  m->numeric_size[0] == kSpringSize && m->njnt == 2 && m->nq == 2 && m->nv == 2 &&
                  m->jnt_qposadr[0] == 0 && m->jnt_qposadr[1] == 1 && m->jnt_dofadr[0] == 0 &&
                  m->jnt_dofadr[1] == 1;
  if (!ok)
    throw std::logic_error(
        "MuJoCo adapter: the compiled model is not laid out as make_mjcf writes it");
  m->numeric_data[m->numeric_adr[0] + kTag] = std::bit_cast<mjtNum>(address_of(m));
}

// Trap (warnings on stdout, README): MuJoCo's default warning handler prints
// to stdout, where `run --json` writes its JSON, and appends to MUJOCO_LOG.TXT
// in the working directory: warnings go to stderr instead, as one line each.
void warning_to_stderr(const char* message) {
  std::fprintf(stderr, "modalbench: MuJoCo warning: %s\n", message);
}

void install_callbacks() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (mjcb_passive != nullptr && mjcb_passive != &spring_passive_force) {
      throw std::runtime_error("mjcb_passive is already set by other code in this process");
    }
    mjcb_passive = &spring_passive_force;
    mju_user_warning = &warning_to_stderr;
  });
}

const char* integrator_name(std::string_view variant) {
  if (variant == "euler") return "Euler";
  if (variant == "rk4") return "RK4";
  return "implicit";
}

// MJCF of the scenario. Every number with 17 significant digits, so the
// model holds exactly the scenario's doubles. Trap (default gravity,
// docs/adding-an-engine.md): g is the scenario's, in <option>; MuJoCo's
// default is 9.81. Trap (geoms cost every step, README): no geom at all:
// nothing collides and nothing is drawn, and mj_step would still place every
// geom at every stage; the inertial elements give the bodies their mass, not
// geoms. The damping is the
// joints' own `damping` attribute (0, MuJoCo's default, when undamped: the
// model is then the one without it).
std::string make_mjcf(const Scenario& s, std::string_view variant, double dt) {
  const Parameters& p = s.parameters;
  const double icm = bob_inertia_cm(p);
  return fmt::format(
      R"(<mujoco model="modalbench {name}">
  <compiler angle="radian" inertiafromgeom="false"/>
  <!-- Trap (default sizes, README): no constraint rows and no contacts. The
       defaults (njmax 500, nconmax 100) make mj_makeData allocate and clear
       megabytes for every model. -->
  <size njmax="0" nconmax="0"/>
  <option timestep="{dt:.17g}" gravity="0 0 {minus_g:.17g}" integrator="{integrator}">
    <flag contact="disable"/>
  </option>
  <custom>
    <!-- k, a, T0, F0, Omega, and the tag that tag_spring() writes after
         compiling. -->
    <numeric name="{field}" data="{k:.17g} {a:.17g} {T0:.17g} {F0:.17g} {Omega:.17g} 0"/>
  </custom>
  <worldbody>
    <body name="pendulum">
      <!-- Trap (sign, docs/engine-traps.md): a hinge about +y swings the
           bob towards -x; about -y, positive theta swings it towards +x. -->
      <joint name="theta" type="hinge" axis="0 -1 0" damping="{c_theta:.17g}"/>
      <!-- Trap (inertia, docs/engine-traps.md): the bob's inertia about
           its own centre, which sits at L below the pivot; MuJoCo adds m1 L^2
           itself. The rod is massless. -->
      <inertial pos="0 0 {minus_L:.17g}" mass="{m1:.17g}" diaginertia="{icm:.17g} {icm:.17g} {icm:.17g}"/>
    </body>
    <!-- The cart on its rail at z = -a; its rotational inertia plays no part. -->
    <body name="cart" pos="0 0 {minus_a:.17g}">
      <joint name="x" type="slide" axis="1 0 0" damping="{c_x:.17g}"/>
      <inertial pos="0 0 0" mass="{m2:.17g}" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
)",
      fmt::arg("name", s.name), fmt::arg("dt", dt), fmt::arg("minus_g", -p.g),
      fmt::arg("integrator", integrator_name(variant)), fmt::arg("field", kSpringField),
      fmt::arg("k", p.k), fmt::arg("a", p.a), fmt::arg("minus_L", -p.L), fmt::arg("m1", p.m1),
      fmt::arg("icm", icm), fmt::arg("minus_a", -p.a), fmt::arg("m2", p.m2), fmt::arg("T0", p.T0),
      fmt::arg("F0", p.F0), fmt::arg("Omega", p.Omega), fmt::arg("c_theta", p.c_theta),
      fmt::arg("c_x", p.c_x));
}

// The spherical system's MJCF (parameters.joint == Joint::kBall): the
// pendulum on MuJoCo's `ball` joint (a unit quaternion in qpos, the body's
// angular velocity in its own frame in qvel: three dofs), never two hinges.
// Its `damping` acts on each of the three dofs, -c_theta omega (the body
// frame's components of the angular velocity): the ball joint's damper of
// docs/model.md, isotropic, so the frame does not matter. Everything else is
// make_mjcf's.
std::string make_ball_mjcf(const Scenario& s, std::string_view variant, double dt) {
  const Parameters& p = s.parameters;
  const double icm = bob_inertia_cm(p);
  return fmt::format(
      R"(<mujoco model="modalbench {name}">
  <compiler angle="radian" inertiafromgeom="false"/>
  <size njmax="0" nconmax="0"/>
  <option timestep="{dt:.17g}" gravity="0 0 {minus_g:.17g}" integrator="{integrator}">
    <flag contact="disable"/>
  </option>
  <custom>
    <!-- k, a, F0, Omega, and the tag that tag_ball_spring() writes. -->
    <numeric name="{field}" data="{k:.17g} {a:.17g} {F0:.17g} {Omega:.17g} 0"/>
  </custom>
  <worldbody>
    <body name="pendulum">
      <joint name="swing" type="ball" damping="{c_theta:.17g}"/>
      <inertial pos="0 0 {minus_L:.17g}" mass="{m1:.17g}" diaginertia="{icm:.17g} {icm:.17g} {icm:.17g}"/>
    </body>
    <body name="cart" pos="0 0 {minus_a:.17g}">
      <joint name="x" type="slide" axis="1 0 0" damping="{c_x:.17g}"/>
      <inertial pos="0 0 0" mass="{m2:.17g}" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
)",
      fmt::arg("name", s.name), fmt::arg("dt", dt), fmt::arg("minus_g", -p.g),
      fmt::arg("integrator", integrator_name(variant)), fmt::arg("field", kBallSpringField),
      fmt::arg("k", p.k), fmt::arg("a", p.a), fmt::arg("minus_L", -p.L), fmt::arg("m1", p.m1),
      fmt::arg("icm", icm), fmt::arg("minus_a", -p.a), fmt::arg("m2", p.m2), fmt::arg("F0", p.F0),
      fmt::arg("Omega", p.Omega), fmt::arg("c_theta", p.c_theta), fmt::arg("c_x", p.c_x));
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

mjModel* load_model(const std::string& xml) {
  // Trap (no model-building API, README): MJCF through a VFS, whose struct
  // is about 2 MB: on the heap, not the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  constexpr const char* kFile = "modalbench.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kFile, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo: could not make the in-memory MJCF file");
  }
  const int index = mj_findFileVFS(vfs.get(), kFile);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  std::array<char, 1024> error{};
  mjModel* m = nullptr;
  {
    // Trap (model compilation and threads, README): the compiler is not
    // documented as thread-safe in 2.2: one at a time.
    static std::mutex mutex;
    const std::lock_guard<std::mutex> lock(mutex);
    m = mj_loadXML(kFile, vfs.get(), error.data(), static_cast<int>(error.size()));
  }
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw std::runtime_error(fmt::format("MuJoCo: {}", error.data()));
  return m;
}

class MujocoSimulation final : public Simulation {
 public:
  MujocoSimulation(mjModel* m, const Scenario& s)
      : model_(m), data_(mj_makeData(m)), ball_(s.parameters.joint == Joint::kBall) {
    if (!data_) throw std::runtime_error("MuJoCo: mj_makeData failed");
    if (ball_) {
      check_ball_geometry(s.parameters);
    } else {
      check_geometry(s.parameters);
    }
    set_state(s.initial_state());
  }

  void set_state(const State& state) override {
    if (ball_) {
      set_ball_state(state);
      return;
    }
    const PlanarState s = planar_state(state);
    mjData* d = data_.get();
    mj_resetData(model_.get(), d);
    d->qpos[0] = s.theta;
    d->qpos[1] = s.x;
    d->qvel[0] = s.thetadot;
    d->qvel[1] = s.xdot;
    d->time = 0.0;
    mj_forward(model_.get(), d);
    diverged_ = false;
    forward_calls_at_start_ = d->timer[mjTIMER_FORWARD].number;
  }

  void step() override {
    mjData* d = data_.get();
    // Trap (mj_step only, README): mj_step, not mj_step1/mj_step2: the split
    // form always integrates with Euler, whatever the model's integrator (RK4
    // silently lost).
    mj_step(model_.get(), d);
    // Trap (state reset on bad numbers, README): MuJoCo resets the whole
    // state, with a warning, when it meets a bad number in qpos, qvel or qacc:
    // that hides a divergence as a fresh start. Any such warning marks the run
    // diverged instead.
    diverged_ = diverged_ || d->warning[mjWARN_BADQPOS].number > 0 ||
                d->warning[mjWARN_BADQVEL].number > 0 || d->warning[mjWARN_BADQACC].number > 0;
  }

  State state() const override {
    if (ball_) {
      if (diverged_) return diverged_state(3);
      const BallReadback b = ball_readback();
      const ball::Swing w = ball::swing(b.u, b.omega);
      const mjData* d = data_.get();
      return {w.theta, w.phi, d->qpos[4], w.thetadot, w.phidot, d->qvel[3]};
    }
    if (diverged_) return diverged_state(2);
    const mjData* d = data_.get();
    return {d->qpos[0], d->qpos[1], d->qvel[0], d->qvel[1]};
  }

  double spin() const override {
    if (!ball_) return 0.0;
    const BallReadback b = ball_readback();
    return b.omega.dot(b.u);
  }

  double time() const override { return data_->time; }

  // Trap (counting evaluations, README): MuJoCo's own count of its forward
  // dynamics, mjData's timer[mjTIMER_FORWARD].number (kept whether or not a
  // timer callback is set): one mj_forward per step under Euler and
  // implicit, four under RK4 (mj_step's own and RK4's three further
  // stages), each with the spring's mjcb_passive. Counted since set_state(),
  // whose own mj_forward is left out.
  std::vector<std::pair<std::string, double>> statistics() const override {
    return {{"dynamics_evaluations",
             static_cast<double>(data_->timer[mjTIMER_FORWARD].number - forward_calls_at_start_)}};
  }

  void engine_steps(std::int64_t n) override {
    // The spring is MuJoCo's own passive force (mjcb_passive), inside mj_step.
    for (std::int64_t i = 0; i < n; ++i) mj_step(model_.get(), data_.get());
  }

 private:
  // The ball joint's state from qpos and qvel (not from xmat, which mj_step
  // leaves at the step's start): the quaternion, normalised (MuJoCo keeps
  // it near unit length, not at it), gives the body's rotation R, u = R
  // (0, 0, -1) and the world angular velocity R qvel.
  struct BallReadback {
    Eigen::Vector3d u;
    Eigen::Vector3d omega;
  };
  BallReadback ball_readback() const {
    const mjData* d = data_.get();
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(d->qpos[0], d->qpos[1], d->qpos[2], d->qpos[3]).normalized();
    return {q * Eigen::Vector3d(0.0, 0.0, -1.0),
            q * Eigen::Vector3d(d->qvel[0], d->qvel[1], d->qvel[2])};
  }

  // The spherical state (theta, phi, x and rates, spin 0): the quaternion
  // of ball::orientation, the zero-spin angular velocity in the body's frame.
  void set_ball_state(const State& state) {
    if (state.dof() != 3)
      throw std::logic_error(fmt::format(
          "MuJoCo adapter: a ball joint's state has 3 coordinates, not {}", state.dof()));
    const ball::Swing w{state.q(0), state.q(1), state.qdot(0), state.qdot(1)};
    const Eigen::Quaterniond q = ball::orientation(w.theta, w.phi);
    const Eigen::Vector3d omega = q.conjugate() * ball::angular_velocity(w);
    mjData* d = data_.get();
    mj_resetData(model_.get(), d);
    d->qpos[0] = q.w();
    d->qpos[1] = q.x();
    d->qpos[2] = q.y();
    d->qpos[3] = q.z();
    d->qpos[4] = state.q(2);
    d->qvel[0] = omega.x();
    d->qvel[1] = omega.y();
    d->qvel[2] = omega.z();
    d->qvel[3] = state.qdot(2);
    d->time = 0.0;
    mj_forward(model_.get(), d);
    diverged_ = false;
    forward_calls_at_start_ = d->timer[mjTIMER_FORWARD].number;
  }

  // Trap (sign, docs/engine-traps.md), for the ball joint: on a test pose
  // out of the x-z plane the bob's centre must be at L u(theta, phi), the
  // cart at (x, 0, -a), and the state must read back.
  void check_ball_geometry(const Parameters& p) {
    constexpr double kTheta = 0.3;
    constexpr double kPhi = -0.2;
    constexpr double kX = 0.05;
    set_ball_state(State{kTheta, kPhi, kX, 0.7, -0.4, 0.1});
    const mjData* d = data_.get();
    const int bob = mj_name2id(model_.get(), mjOBJ_BODY, "pendulum");
    const int cart = mj_name2id(model_.get(), mjOBJ_BODY, "cart");
    const Eigen::Vector3d c(d->xipos[3 * bob], d->xipos[3 * bob + 1], d->xipos[3 * bob + 2]);
    const double tol = 1e-12 * (1.0 + p.L);
    const State back = state();
    const State want{kTheta, kPhi, kX, 0.7, -0.4, 0.1};
    bool reads_back = true;
    for (std::size_t i = 0; i < 6; ++i)
      reads_back = reads_back && std::abs(back[i] - want[i]) <= tol;
    if ((c - p.L * ball::direction(kTheta, kPhi)).norm() > tol ||
        std::abs(d->xipos[3 * cart] - kX) > tol || std::abs(d->xipos[3 * cart + 2] + p.a) > tol ||
        !reads_back || std::abs(spin()) > tol) {
      throw sign_convention_error(
          "MuJoCo adapter (ball joint)", kTheta, kX,
          fmt::format("at phi = {} the bob is at ({}, {}, {}) and the cart at x = {}", kPhi, c[0],
                      c[1], c[2], d->xipos[3 * cart]));
    }
  }

  // Trap (sign, docs/engine-traps.md): the bob's world position must be
  // (L sin theta, ., -L cos theta) and the cart's x must move with x; checked
  // on a test pose before anything runs.
  void check_geometry(const Parameters& p) {
    constexpr double kTheta = 0.3;
    constexpr double kX = 0.05;
    mjData* d = data_.get();
    d->qpos[0] = kTheta;
    d->qpos[1] = kX;
    mj_kinematics(model_.get(), d);
    const int bob = mj_name2id(model_.get(), mjOBJ_BODY, "pendulum");
    const int cart = mj_name2id(model_.get(), mjOBJ_BODY, "cart");
    const mjtNum* c = d->xipos + 3 * bob;  // the bob's centre of mass
    const double tol = 1e-12 * (1.0 + p.L);
    if (std::abs(c[0] - p.L * std::sin(kTheta)) > tol || std::abs(c[1]) > tol ||
        std::abs(c[2] + p.L * std::cos(kTheta)) > tol || std::abs(d->xipos[3 * cart] - kX) > tol ||
        std::abs(d->xipos[3 * cart + 2] + p.a) > tol) {
      throw sign_convention_error("MuJoCo adapter", kTheta, kX,
                                  fmt::format("the bob is at ({}, {}, {}) and the cart at x = {}",
                                              c[0], c[1], c[2], d->xipos[3 * cart]));
    }
  }

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  bool ball_ = false;  // the spherical system (Joint::kBall)
  bool diverged_ = false;
  int forward_calls_at_start_ = 0;
};

std::string version() { return mj_versionString(); }

BuildResult build(const Scenario& s, const Variant& variant, double dt,
                  const EngineOptions& options) {
  check_engine_options("mujoco", options, {});
  // Trap (zero inertia, docs/engine-traps.md): MuJoCo refuses to compile a
  // body without rotational inertia; say why before calling it.
  if (std::string why = zero_inertia_refusal(s, "MuJoCo needs positive rotational inertia");
      !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  const bool ball = s.parameters.joint == Joint::kBall;
  if (std::string why = ball_torque_refusal(s, "MuJoCo's ball joint"); !why.empty()) {
    return {nullptr, std::move(why), {}};
  }
  install_callbacks();
  std::unique_ptr<mjModel, ModelDeleter> model(
      load_model(ball ? make_ball_mjcf(s, variant.name, dt) : make_mjcf(s, variant.name, dt)));
  if (ball) {
    tag_ball_spring(model.get());
  } else {
    tag_spring(model.get());
  }
  auto sim = std::make_unique<MujocoSimulation>(model.release(), s);
  EngineInfo info = {
      {"engine_version", version()},
      {"precision", fmt::format("double (mjtNum, {} bytes)", sizeof(mjtNum))},
      {"integrator", integrator_name(variant.name)},
      {"timestep", fmt::format("{}", dt)},
      {"spring", "mjcb_passive, every integrator stage"},
      {"contacts", "disabled"},
      {"joint_damping", is_damped(s.parameters)
                            ? fmt::format("hinge {}, slide {} (the joints' damping attribute)",
                                          s.parameters.c_theta, s.parameters.c_x)
                            : "0"},
      {"forcing",
       is_forced(s.parameters) ? "mjcb_passive from d->time, every integrator stage" : "none"},
      {"armature", "0"},
      {"dynamics_evaluations", "mj_forward calls (mjData timer[mjTIMER_FORWARD].number)"},
  };
  if (ball) {
    for (auto& [name, value] : info) {
      if (name == "spring")
        value =
            "mjcb_passive, the force on the rod's point P as its moment, "
            "every integrator stage";
      if (name == "joint_damping" && is_damped(s.parameters))
        value =
            fmt::format("ball {} on each of its 3 dofs, slide {} (the joints' damping attribute)",
                        s.parameters.c_theta, s.parameters.c_x);
    }
    info.emplace_back("joint", "ball (unit quaternion qpos, body-frame angular velocity qvel)");
  }
  return {std::move(sim), "", std::move(info)};
}

// Trap (implicit is Euler here, README): without damping, implicit equals
// Euler; both are core's semi-implicit Euler to round-off, and both take the
// joints' damping of the step's new velocities.
constexpr Variant kVariants[] = {
    {
        .name = "euler",
        .description = "MuJoCo's semi-implicit Euler (mjINT_EULER)",
        .order = 1,
        .scheme = Scheme::kSemiImplicitEuler,
        .damping = DampingScheme::kImplicit,
        .checks = {.scheme_tolerance = 1e-14},
    },
    {
        .name = "rk4",
        .description = "MuJoCo's classical fourth-order Runge-Kutta (mjINT_RK4)",
        .order = 4,
        .scheme = Scheme::kExplicitRungeKutta,
    },
    {
        .name = "implicit",
        .description = "MuJoCo's implicit-in-velocity Euler (mjINT_IMPLICIT)",
        .order = 1,
        .scheme = Scheme::kSemiImplicitEuler,
        .damping = DampingScheme::kImplicit,
        .checks = {.scheme_tolerance = 1e-14},
    },
};

}  // namespace

const Engine& engine() {
  static const Engine kEngine{
      .name = "mujoco",
      .description = "MuJoCo 2.2: generalised coordinates, MJCF from memory",
      .variants = kVariants,
      .build = &build,
      .version = &version,
  };
  return kEngine;
}

}  // namespace modalbench::engines::mujoco
