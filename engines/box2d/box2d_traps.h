// Box2D's own behaviour with the adapter's safeguards taken away, for the
// tests that show each trap of engines/box2d/README.md is real (the tests
// see no Box2D header). Each function builds a small world of its own.
#pragma once

namespace modalbench::engines::box2d::traps {

/// Seconds until a pendulum swinging slowly at the bottom (0.005 m/s,
/// below Box2D's 0.01 m/s sleep tolerance) falls asleep, stepping at 1e-3 s
/// for at most `seconds`; a negative value when it is still awake then.
/// `allow_sleep` is b2BodyDef::allowSleep (Box2D's default: true).
double seconds_until_asleep(bool allow_sleep, double seconds);

/// How far one b2World::Step of `dt` moves a free body launched at `speed`
/// (m/s), and how far it turns one spinning at `spin` (rad/s).
struct OneStep {
  double translation = 0.0;  // m
  double rotation = 0.0;     // rad
};
OneStep one_step_of_a_free_body(double speed, double spin, double dt);

/// The largest difference of the bob's position (m) over `steps` steps of
/// dt 1e-3 between a world that was first stepped `steps` times and then
/// moved back to its initial state by b2Body::SetTransform and the velocity
/// setters, and a new world started there: for the pendulum alone (one
/// joint on the bob, solved exactly in one iteration) and for a chain of
/// two (two joints on the bob, solved iteratively, where warm starting
/// carries the first run's joint impulses into the second).
struct ResetDifferences {
  double pendulum = 0.0;
  double chain = 0.0;
};
ResetDifferences reset_by_moving_bodies_difference(int steps);

/// How far (rad) a pendulum built with a zero rotational inertia
/// (b2MassData::I = 0) turns about the pivot in one second from 0.3 rad.
double zero_inertia_pendulum_swing();

}  // namespace modalbench::engines::box2d::traps
