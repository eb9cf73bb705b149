#include "strider/motion/joint_limits.h"

#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

using namespace strider::motion;

namespace {

constexpr double pi = std::numbers::pi;

// The largest component difference, up to sign (q and -q are one rotation).
double rotation_distance(const glm::dquat& a, const glm::dquat& b) {
  const double same = std::max({std::abs(a.w - b.w), std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
  const double flipped = std::max({std::abs(a.w + b.w), std::abs(a.x + b.x), std::abs(a.y + b.y), std::abs(a.z + b.z)});
  return std::min(same, flipped);
}

}  // namespace

TEST_CASE("Euler rotations compose as Rx * Ry * Rz") {
  const glm::dvec3 euler(0.3, -0.7, 1.1);
  const glm::dquat expected = glm::angleAxis(0.3, glm::dvec3(1, 0, 0)) * glm::angleAxis(-0.7, glm::dvec3(0, 1, 0)) *
                              glm::angleAxis(1.1, glm::dvec3(0, 0, 1));
  CHECK(rotation_distance(rotation_from_euler(euler), expected) < 1e-15);
}

TEST_CASE("Euler angles of a rotation give that rotation back") {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> outer(-pi, pi);
  std::uniform_real_distribution<double> middle(-pi / 2, pi / 2);
  for (int i = 0; i < 10000; ++i) {
    const glm::dvec3 euler(outer(random), middle(random), outer(random));
    const glm::dquat rotation = rotation_from_euler(euler);
    const glm::dvec3 back = euler_from_rotation(rotation);
    CHECK(rotation_distance(rotation_from_euler(back), rotation) < 1e-12);
    CHECK(std::abs(back.y) <= pi / 2);
  }
}

TEST_CASE("Euler angles away from gimbal lock are recovered exactly") {
  const glm::dvec3 euler(0.3, -0.7, 1.1);
  const glm::dvec3 back = euler_from_rotation(rotation_from_euler(euler));
  CHECK(back.x == Approx(0.3).margin(1e-14));
  CHECK(back.y == Approx(-0.7).margin(1e-14));
  CHECK(back.z == Approx(1.1).margin(1e-14));
}

TEST_CASE("Euler angles at gimbal lock still reproduce the rotation") {
  const glm::dquat rotation = rotation_from_euler({0.4, pi / 2, -0.2});
  const glm::dvec3 back = euler_from_rotation(rotation);
  CHECK(back.y == Approx(pi / 2).margin(1e-7));
  CHECK(rotation_distance(rotation_from_euler(back), rotation) < 1e-12);
}

TEST_CASE("the alternate Euler triple is the same rotation") {
  const glm::dvec3 euler(0.3, -0.7, 1.1);
  const glm::dvec3 other = alternate_euler(euler);
  CHECK(rotation_distance(rotation_from_euler(other), rotation_from_euler(euler)) < 1e-14);
  CHECK(other.y == Approx(pi + 0.7 - 2 * pi).margin(1e-14));
}

TEST_CASE("a rotation within every limited axis is within limits") {
  JointLimits limits;
  limits[Axis::x] = AngleRange{0.0, 3.0};
  CHECK(within_limits(limits, rotation_from_euler({1.0, 0, 0})));
  CHECK(within_limits(limits, rotation_from_euler({0.0, 0, 0})));
  CHECK_FALSE(within_limits(limits, rotation_from_euler({-0.1, 0, 0})));
  CHECK(within_limits(limits, rotation_from_euler({-0.1, 0, 0}), 0.2));
  CHECK(within_limits(JointLimits{}, rotation_from_euler({2.0, 1.0, -3.0})));
}

TEST_CASE("limits check each axis independently") {
  JointLimits limits;
  limits[Axis::x] = AngleRange{-0.5, 0.5};
  limits[Axis::z] = AngleRange{-0.2, 0.2};
  CHECK(within_limits(limits, rotation_from_euler({0.4, 1.2, 0.1})));
  CHECK_FALSE(within_limits(limits, rotation_from_euler({0.4, 0.0, 0.3})));
  CHECK_FALSE(within_limits(limits, rotation_from_euler({0.6, 0.0, 0.0})));
}

TEST_CASE("limits accept a rotation whose alternate Euler triple fits") {
  // A twist beyond pi/2 decomposes with y folded back and x, z turned by pi.
  JointLimits limits;
  limits[Axis::y] = AngleRange{1.8, 2.2};
  const glm::dquat twist = rotation_from_euler({0, 2.0, 0});
  CHECK(std::abs(euler_from_rotation(twist).y) <= pi / 2);
  CHECK(within_limits(limits, twist));
}

TEST_CASE("limits beyond pi wrap around the circle") {
  JointLimits limits;
  limits[Axis::x] = AngleRange{2.5, 3.5};
  CHECK(within_limits(limits, rotation_from_euler({3.3, 0, 0})));
  CHECK_FALSE(within_limits(limits, rotation_from_euler({2.0, 0, 0})));
}

TEST_CASE("free axes do not excuse a limited one") {
  // Rx(-0.2) is also Rx(pi - 0.2) Ry(pi) Rz(pi); with y and z free that must not pass a knee's x limit.
  JointLimits knee;
  knee[Axis::x] = AngleRange{0.0, 3.0};
  CHECK_FALSE(within_limits(knee, rotation_from_euler({-0.2, 0, 0})));
}

TEST_CASE("at gimbal lock a rotation is within limits when some split of x and z fits") {
  JointLimits x_only;
  x_only[Axis::x] = AngleRange{-0.5, 1.0};
  // Rx(0.8) Ry(pi/2) Rz(0.9) is Rx(1.7) Ry(pi/2): x = 0.8 fits, with the free z taking the rest.
  CHECK(within_limits(x_only, rotation_from_euler({0.8, pi / 2, 0.9})));
  CHECK(within_limits(x_only, rotation_from_euler({0.8, -pi / 2, -2.9})));
  JointLimits both;
  both[Axis::x] = AngleRange{-0.5, 1.0};
  both[Axis::z] = AngleRange{0.0, 0.5};
  CHECK(within_limits(both, rotation_from_euler({0.9, pi / 2, 0.4})));         // x + z = 1.3 <= 1.5
  CHECK_FALSE(within_limits(both, rotation_from_euler({1.2, pi / 2, 0.4})));  // x + z = 1.6: no split fits
  CHECK(within_limits(both, rotation_from_euler({-0.5, -pi / 2, 0.5})));       // z - x = 1.0 <= 1.0
  CHECK_FALSE(within_limits(both, rotation_from_euler({-0.5, -pi / 2, 0.6})));
}
