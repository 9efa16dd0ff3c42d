// Tests the spherical scenarios (docs/model.md, section 10): the joint
// switch, phi0_deg and phidot0, the built-ins, and what the ball joint
// refuses, each error one line naming the field, the value and what is
// allowed.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "scenarios/scenario.h"
#include "tests/scenarios/scenario_support.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using scenario_testing::builtin_text;
using scenario_testing::error_of;
using scenario_testing::expect_error;
using scenario_testing::replace;
using testing::kDeg;

std::string error_with(std::initializer_list<Override> set, const char* scenario) {
  const std::vector<Override> v(set);
  return error_of([&] { find_scenario(scenario, v); });
}

TEST(SphericalScenarioTest, SphericalIsThePapersSystemOnABallJoint) {
  const Scenario s = find_scenario("spherical");
  const Scenario paper = find_scenario("paper");
  EXPECT_EQ(s.parameters.joint, Joint::kBall);
  Parameters hinged = s.parameters;
  hinged.joint = Joint::kHinge;
  EXPECT_EQ(hinged, paper.parameters);
  EXPECT_EQ(s.duration, 10.0);
  EXPECT_EQ(s.dt, 1e-3);
  const State q = s.initial_state();
  ASSERT_EQ(q.dof(), 3u);
  EXPECT_DOUBLE_EQ(q.q(0), 5 * kDeg);
  EXPECT_DOUBLE_EQ(q.q(1), 3 * kDeg);
  EXPECT_EQ(q.q(2), 0.02);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(q.qdot(i), 0.0);
  EXPECT_EQ(coordinate_names(s.parameters).size(), 3u);
  EXPECT_EQ(coordinate_names(s.parameters)[1], "phi");
}

TEST(SphericalScenarioTest, TheOtherSphericalBuiltins) {
  const Scenario large = find_scenario("spherical-large");
  EXPECT_EQ(large.parameters.joint, Joint::kBall);
  EXPECT_EQ(large.initial.theta0_deg, 30.0);
  EXPECT_EQ(large.initial.phi0_deg, 20.0);
  const Scenario damped = find_scenario("spherical-damped");
  const Scenario planar_damped = find_scenario("damped");
  EXPECT_EQ(damped.parameters.joint, Joint::kBall);
  EXPECT_EQ(damped.parameters.c_theta, planar_damped.parameters.c_theta);
  EXPECT_EQ(damped.parameters.c_x, planar_damped.parameters.c_x);
  EXPECT_EQ(damped.initial.phi0_deg, 3.0);
  EXPECT_EQ(damped.duration, planar_damped.duration);
}

// A planar scenario never changes meaning: its state is (theta, x), and
// joint = "hinge" given explicitly is the same scenario.
TEST(SphericalScenarioTest, APlanarScenarioKeepsItsTwoCoordinates) {
  const Scenario paper = find_scenario("paper");
  EXPECT_EQ(paper.parameters.joint, Joint::kHinge);
  EXPECT_EQ(paper.initial_state().dof(), 2u);
  const Override hinge[] = {{"joint", "hinge"}};
  EXPECT_EQ(find_scenario("paper", hinge).parameters, paper.parameters);
  const Override ball[] = {{"joint", "ball"}, {"phi0_deg", "2"}};
  const Scenario swung = find_scenario("paper", ball);
  EXPECT_EQ(swung.parameters.joint, Joint::kBall);
  EXPECT_DOUBLE_EQ(swung.initial_state().q(1), 2 * kDeg);
}

TEST(SphericalScenarioTest, TheJointIsHingeOrBall) {
  EXPECT_EQ(error_with({{"joint", "universal"}}, "paper"),
            "built-in scenario 'paper' with --set joint = universal: must be \"hinge\" or "
            "\"ball\" (the pivot's joint: a hinge about y (the planar system) or a ball joint "
            "(the spherical one))");
  const std::string text = replace(builtin_text("spherical"), "joint = \"ball\"", "joint = 1");
  const std::string message = error_of([&] { parse_scenario(text, "my.toml"); });
  expect_error(message, {"my.toml: [parameters] joint = 1", "must be \"hinge\" or \"ball\""},
               "joint = 1");
  const std::string upper =
      replace(builtin_text("spherical"), "joint = \"ball\"", "joint = \"Ball\"");
  expect_error(error_of([&] { parse_scenario(upper, "my.toml"); }),
               {"joint = \"Ball\"", "must be \"hinge\" or \"ball\""}, "joint = \"Ball\"");
}

TEST(SphericalScenarioTest, PhiNeedsTheBallJoint) {
  EXPECT_EQ(error_with({{"phi0_deg", "3"}}, "paper"),
            "built-in scenario 'paper' with --set phi0_deg = 3: needs [parameters] joint = "
            "\"ball\" (a hinge keeps the pendulum in the x-z plane)");
  expect_error(error_with({{"phidot0", "0.1"}}, "paper"),
               {"--set phidot0 = 0.1", "needs [parameters] joint = \"ball\""}, "phidot0");
  // 0 is no swing out of the plane: allowed on the hinge.
  EXPECT_EQ(error_with({{"phi0_deg", "0"}}, "paper"), "");
}

TEST(SphericalScenarioTest, PhiStaysFarFromItsSingularity) {
  expect_error(error_with({{"phi0_deg", "61"}}, "spherical"),
               {"--set phi0_deg = 61", "from -60 to 60 degrees"}, "phi0_deg = 61");
  expect_error(error_with({{"phi0_deg", "-90"}}, "spherical"), {"from -60 to 60 degrees"},
               "phi0_deg = -90");
  expect_error(error_with({{"phi0_deg", "nan"}}, "spherical"), {"phi0_deg = nan"}, "nan");
  expect_error(error_with({{"phidot0", "1e4"}}, "spherical"), {"from -1000 to 1000 rad/s"},
               "phidot0 = 1e4");
  EXPECT_EQ(error_with({{"phi0_deg", "60"}}, "spherical"), "");
}

TEST(SphericalScenarioTest, TheBallJointRefusesATorqueAndAModeToExcite) {
  EXPECT_EQ(error_with({{"T0", "0.5"}, {"Omega", "3"}}, "spherical"),
            "built-in scenario 'spherical' with --set T0 = 0.5: must be 0 with joint = \"ball\" "
            "(a torque about a fixed axis would drive the bob's spin about the rod, which the "
            "spherical system holds at 0)");
  expect_error(error_with({{"joint", "ball"}}, "mode1"),
               {"excite_mode = 1", "not available with joint = \"ball\""}, "mode1 on a ball");
  // The cart's forcing is the planar system's.
  const Override forced[] = {{"F0", "1"}, {"Omega", "4.5"}};
  EXPECT_EQ(find_scenario("spherical", forced).parameters.F0, 1.0);
}

}  // namespace
}  // namespace modalbench
