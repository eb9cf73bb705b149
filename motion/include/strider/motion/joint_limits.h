#pragma once
// Joint rotations as Euler angles, and per-axis joint limits.
//
// Euler order: a joint's local rotation R is decomposed as
//     R = Rx(x) * Ry(y) * Rz(z)
// about the joint's own (parent-aligned, rest-pose) axes, so a point is turned about z first, then y,
// then x. y is the middle angle, in [-pi/2, pi/2]; x and z are in (-pi, pi]. On humanoid limbs y is the
// twist about the bone, whose range stays clear of the +-pi/2 singularity. All angles are radians.

#include <array>
#include <optional>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace strider::motion {

enum class Axis { x = 0, y = 1, z = 2 };

// A closed range of one Euler angle, radians, lower <= upper.
struct AngleRange {
  double lower = 0.0;
  double upper = 0.0;
  bool operator==(const AngleRange&) const = default;
};

// The limits of one joint; an axis without a range is free.
struct JointLimits {
  std::array<std::optional<AngleRange>, 3> per_axis;

  const std::optional<AngleRange>& operator[](Axis axis) const { return per_axis[static_cast<int>(axis)]; }
  std::optional<AngleRange>& operator[](Axis axis) { return per_axis[static_cast<int>(axis)]; }
  bool any() const { return per_axis[0] || per_axis[1] || per_axis[2]; }
  bool operator==(const JointLimits&) const = default;
};

// The rotation Rx(x) * Ry(y) * Rz(z), angles in radians.
glm::dquat rotation_from_euler(const glm::dvec3& euler_xyz);

// The Euler angles of a unit quaternion in the order above; y in [-pi/2, pi/2].
glm::dvec3 euler_from_rotation(const glm::dquat& rotation);

// The other Euler triple of the same rotation: (x + pi, pi - y, z + pi), wrapped to (-pi, pi].
glm::dvec3 alternate_euler(const glm::dvec3& euler_xyz);

// Whether the Euler angles of `rotation` lie within every limited axis, each range widened by
// `tolerance` radians and each angle taken modulo 2*pi. The angles are those of euler_from_rotation;
// where y's range reaches past +-pi/2, the alternate triple may fit instead; at gimbal lock (y at
// +-pi/2, where only x + z or z - x is fixed), any x and z that make the rotation.
bool within_limits(const JointLimits& limits, const glm::dquat& rotation, double tolerance = 1e-9);

}  // namespace strider::motion
