#include "strider/motion/joint_limits.h"

#include <cmath>
#include <numbers>

#include <glm/mat3x3.hpp>

namespace strider::motion {
namespace {

constexpr double pi = std::numbers::pi;

glm::dquat axis_rotation(double angle, const glm::dvec3& axis) {
  const double half = 0.5 * angle;
  const glm::dvec3 v = axis * std::sin(half);
  return {std::cos(half), v.x, v.y, v.z};
}

double wrap_angle(double angle) {
  double wrapped = std::remainder(angle, 2.0 * pi);
  return wrapped <= -pi ? wrapped + 2.0 * pi : wrapped;
}

// Whether angle + 2*pi*k lies in [lower - tolerance, upper + tolerance] for some integer k.
bool angle_in_range(double angle, const AngleRange& range, double tolerance) {
  const double lowest = range.lower - tolerance;
  const double k = std::ceil((lowest - angle) / (2.0 * pi));
  return angle + 2.0 * pi * k <= range.upper + tolerance;
}

bool euler_within(const JointLimits& limits, const glm::dvec3& euler, double tolerance) {
  for (int axis = 0; axis < 3; ++axis) {
    const auto& range = limits.per_axis[axis];
    if (range && !angle_in_range(euler[axis], *range, tolerance)) return false;
  }
  return true;
}

// At gimbal lock, y = +-pi/2, a rotation fixes only x + z (y > 0) or z - x (y < 0): whether some x
// and z within their ranges make it.
bool locked_within(const JointLimits& limits, const glm::dvec3& euler, double tolerance) {
  const auto& x = limits[Axis::x];
  const auto& z = limits[Axis::z];
  if (!x || !z) return true;
  const bool up = euler.y > 0.0;
  const double fixed = up ? euler.x + euler.z : euler.z - euler.x;
  const AngleRange sums = up ? AngleRange{x->lower + z->lower, x->upper + z->upper}
                             : AngleRange{z->lower - x->upper, z->upper - x->lower};
  return sums.upper - sums.lower >= 2.0 * pi || angle_in_range(fixed, sums, tolerance);
}

}  // namespace

glm::dquat rotation_from_euler(const glm::dvec3& euler_xyz) {
  return axis_rotation(euler_xyz.x, {1, 0, 0}) * axis_rotation(euler_xyz.y, {0, 1, 0}) *
         axis_rotation(euler_xyz.z, {0, 0, 1});
}

glm::dvec3 euler_from_rotation(const glm::dquat& rotation) {
  const glm::dmat3 m = glm::mat3_cast(rotation);  // column-major: m[column][row]
  const auto r = [&m](int row, int column) { return m[column][row]; };
  const double cos_y = std::sqrt(r(0, 0) * r(0, 0) + r(0, 1) * r(0, 1));
  const double y = std::atan2(r(0, 2), cos_y);
  if (cos_y < 1e-12) return {std::atan2(r(2, 1), r(1, 1)), y, 0.0};  // gimbal lock: put all of x+z in x
  return {std::atan2(-r(1, 2), r(2, 2)), y, std::atan2(-r(0, 1), r(0, 0))};
}

glm::dvec3 alternate_euler(const glm::dvec3& euler_xyz) {
  return {wrap_angle(euler_xyz.x + pi), wrap_angle(pi - euler_xyz.y), wrap_angle(euler_xyz.z + pi)};
}

bool within_limits(const JointLimits& limits, const glm::dquat& rotation, double tolerance) {
  if (!limits.any()) return true;
  const glm::dvec3 euler = euler_from_rotation(rotation);
  if (euler_within(limits, euler, tolerance)) return true;
  const auto& y = limits[Axis::y];
  const bool locked = std::abs(std::abs(euler.y) - pi / 2) <= tolerance;
  if (locked && (!y || angle_in_range(euler.y, *y, tolerance)) && locked_within(limits, euler, tolerance)) return true;
  // The other branch only where y's own range reaches past +-pi/2; with y free it would let the free
  // axes undo any limit on x or z (Rx(-a) = Rx(pi - a) Ry(pi) Rz(pi)).
  const bool y_reaches_past_lock = y && (y->lower < -pi / 2 || y->upper > pi / 2);
  return y_reaches_past_lock && euler_within(limits, alternate_euler(euler), tolerance);
}

}  // namespace strider::motion
