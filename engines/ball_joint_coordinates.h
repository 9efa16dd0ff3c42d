// The spherical system's coordinates (docs/model.md, section 10) and a ball
// joint's rotation, for adapters that build the pendulum on their engine's
// own ball joint: the rotation and the angular velocity (spin 0) of a state
// (theta, phi and their rates), and the state read back from the bob's
// direction and the angular velocity. Plain C++17 and Eigen, so that
// Simbody's C++17 part includes it too.
//
// u, the unit vector from the pivot to the bob, is (sin theta cos phi,
// sin phi, -cos theta cos phi); theta = atan2(u_x, -u_z), phi = asin(u_y).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace modalbench::engines::ball {

/// The pendulum's part of the spherical state: its two angles and their rates.
struct Swing {
  double theta = 0.0;
  double phi = 0.0;
  double thetadot = 0.0;
  double phidot = 0.0;
};

/// u, the unit vector from the pivot to the bob.
inline Eigen::Vector3d direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(phi), -std::cos(theta) * std::cos(phi)};
}

/// A rotation of the pendulum's body (whose rest frame has the bob at -z)
/// that puts its bob along u(theta, phi): a turn by phi about x, then by
/// theta about -y (the hinge's axis). Any turn about the rod after it is as
/// good (the bob is a sphere); this one is the hinge's at phi = 0.
inline Eigen::Quaterniond orientation(double theta, double phi) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(theta, -Eigen::Vector3d::UnitY())) *
         Eigen::Quaterniond(Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()));
}

/// The world angular velocity of a swing with no spin about the rod:
/// u x du/dt, which is normal to u.
inline Eigen::Vector3d angular_velocity(const Swing& s) {
  const double st = std::sin(s.theta);
  const double ct = std::cos(s.theta);
  const double sp = std::sin(s.phi);
  const double cp = std::cos(s.phi);
  const Eigen::Vector3d u(st * cp, sp, -ct * cp);
  const Eigen::Vector3d du = s.thetadot * Eigen::Vector3d(ct * cp, 0.0, st * cp) +
                             s.phidot * Eigen::Vector3d(-st * sp, cp, ct * sp);
  return u.cross(du);
}

/// The swing of a pendulum whose bob lies along the unit vector `u` and
/// whose body turns at the world angular velocity `omega`: the angles from
/// u, the rates from du/dt = omega x u (the spin about the rod moves no
/// coordinate).
inline Swing swing(const Eigen::Vector3d& u, const Eigen::Vector3d& omega) {
  const Eigen::Vector3d du = omega.cross(u);
  const double planar = u.x() * u.x() + u.z() * u.z();  // cos^2 phi
  Swing s;
  s.theta = std::atan2(u.x(), -u.z());
  s.phi = std::atan2(u.y(), std::sqrt(planar));  // asin(u_y), exact at |u| != 1 too
  s.thetadot = (-u.z() * du.x() + u.x() * du.z()) / planar;
  s.phidot = (du.y() * planar - u.y() * (u.x() * du.x() + u.z() * du.z())) /
             (std::sqrt(planar) * (planar + u.y() * u.y()));
  return s;
}

}  // namespace modalbench::engines::ball
