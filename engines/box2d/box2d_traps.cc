// Box2D without the adapter's safeguards: see box2d_traps.h.
#include "engines/box2d/box2d_traps.h"

#include <cmath>
#include <initializer_list>

#include <box2d/box2d.h>

namespace modalbench::engines::box2d::traps {

namespace {

struct Pendulum {
  b2Body* bob = nullptr;
  b2Body* ground = nullptr;
};

// A 0.4 m pendulum of 4 kg (a 1 cm bob's inertia, or `inertia`) on a
// revolute joint at the origin, at angle `theta` with rate `rate`.
Pendulum add_pendulum(b2World& w, float theta, float rate, float inertia, bool allow_sleep) {
  b2BodyDef ground_def;
  Pendulum p;
  p.ground = w.CreateBody(&ground_def);
  b2BodyDef d;
  d.type = b2_dynamicBody;
  d.allowSleep = allow_sleep;
  d.position.Set(0.4f * std::sin(theta), -0.4f * std::cos(theta));
  d.angle = theta;
  d.linearVelocity.Set(rate * 0.4f * std::cos(theta), rate * 0.4f * std::sin(theta));
  d.angularVelocity = rate;
  p.bob = w.CreateBody(&d);
  b2MassData m;
  m.mass = 4.0f;
  m.center.SetZero();
  m.I = inertia;
  p.bob->SetMassData(&m);
  b2RevoluteJointDef j;
  j.bodyA = p.ground;
  j.bodyB = p.bob;
  j.localAnchorA.SetZero();
  j.localAnchorB.Set(0.0f, 0.4f);
  w.CreateJoint(&j);
  return p;
}

// A second 0.4 m pendulum of 1 kg hanging from the bob's centre, hanging
// straight down: two joints on one body, which Box2D's solver iterates on.
b2Body* add_second_link(b2World& w, b2Body* bob) {
  b2BodyDef d;
  d.type = b2_dynamicBody;
  d.allowSleep = false;
  d.position = bob->GetPosition() + b2Vec2(0.0f, -0.4f);
  b2Body* link = w.CreateBody(&d);
  b2MassData m;
  m.mass = 1.0f;
  m.center.SetZero();
  m.I = 1e-3f;
  link->SetMassData(&m);
  b2RevoluteJointDef j;
  j.bodyA = bob;
  j.bodyB = link;
  j.localAnchorA.SetZero();
  j.localAnchorB.Set(0.0f, 0.4f);
  w.CreateJoint(&j);
  return link;
}

constexpr float kBobInertia = 1.6e-4f;  // 2/5 m r^2, r = 1 cm

}  // namespace

double seconds_until_asleep(bool allow_sleep, double seconds) {
  b2World w(b2Vec2(0.0f, -9.81f));
  // 0.0125 rad/s at the bottom: the bob's centre at 0.005 m/s.
  const Pendulum p = add_pendulum(w, 0.0f, 0.0125f, kBobInertia, allow_sleep);
  const int steps = static_cast<int>(std::lround(seconds / 1e-3));
  for (int i = 1; i <= steps; ++i) {
    w.Step(1e-3f, 8, 3);
    if (!p.bob->IsAwake()) return i * 1e-3;
  }
  return -1.0;
}

OneStep one_step_of_a_free_body(double speed, double spin, double dt) {
  b2World w(b2Vec2(0.0f, 0.0f));
  b2BodyDef d;
  d.type = b2_dynamicBody;
  d.linearVelocity.Set(static_cast<float>(speed), 0.0f);
  d.angularVelocity = static_cast<float>(spin);
  b2Body* b = w.CreateBody(&d);
  b2MassData m;
  m.mass = 1.0f;
  m.center.SetZero();
  m.I = 1.0f;
  b->SetMassData(&m);
  w.Step(static_cast<float>(dt), 8, 3);
  return {static_cast<double>(b->GetPosition().x), static_cast<double>(b->GetAngle())};
}

ResetDifferences reset_by_moving_bodies_difference(int steps) {
  const float theta = 0.3f;
  const b2Vec2 start(0.4f * std::sin(theta), -0.4f * std::cos(theta));
  ResetDifferences out;
  for (const bool chain : {false, true}) {
    b2World reused(b2Vec2(0.0f, -9.81f));
    const Pendulum a = add_pendulum(reused, theta, 0.0f, kBobInertia, false);
    b2Body* a_link = chain ? add_second_link(reused, a.bob) : nullptr;
    for (int i = 0; i < steps; ++i) reused.Step(1e-3f, 8, 3);
    // Back to the start, as a user resetting a simulation would.
    a.bob->SetTransform(start, theta);
    a.bob->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
    a.bob->SetAngularVelocity(0.0f);
    if (a_link != nullptr) {
      a_link->SetTransform(start + b2Vec2(0.0f, -0.4f), 0.0f);
      a_link->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
      a_link->SetAngularVelocity(0.0f);
    }
    b2World fresh(b2Vec2(0.0f, -9.81f));
    const Pendulum b = add_pendulum(fresh, theta, 0.0f, kBobInertia, false);
    if (chain) add_second_link(fresh, b.bob);
    double worst = 0.0;
    for (int i = 0; i < steps; ++i) {
      reused.Step(1e-3f, 8, 3);
      fresh.Step(1e-3f, 8, 3);
      const b2Vec2 d = a.bob->GetPosition() - b.bob->GetPosition();
      worst = std::fmax(worst, static_cast<double>(d.Length()));
    }
    (chain ? out.chain : out.pendulum) = worst;
  }
  return out;
}

double zero_inertia_pendulum_swing() {
  b2World w(b2Vec2(0.0f, -9.81f));
  const Pendulum p = add_pendulum(w, 0.3f, 0.0f, 0.0f, false);
  for (int i = 0; i < 1000; ++i) w.Step(1e-3f, 8, 3);
  const b2Vec2 c = p.bob->GetPosition();
  return std::abs(std::atan2(static_cast<double>(c.x), -static_cast<double>(c.y)) - 0.3);
}

}  // namespace modalbench::engines::box2d::traps
