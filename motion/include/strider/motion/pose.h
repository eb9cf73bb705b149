#pragma once
// A pose of a skeleton and its forward kinematics. Frames and units: skeleton.h.

#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/skeleton.h"

namespace strider::motion {

// Root translation plus one local rotation per joint, in skeleton order. The root's world position
// is its rest centre plus root_translation; each joint's rotation is relative to its parent's frame
// and turns about the joint's centre. The identity everywhere is the rest pose.
struct Pose {
  glm::dvec3 root_translation{0.0};      // humanoid frame, model units
  std::vector<glm::dquat> local_rotations;  // unit quaternions

  explicit Pose(const Skeleton& skeleton);
};

// Every joint's world position and orientation; sized once, reused by every FK call.
struct WorldPose {
  std::vector<glm::dvec3> positions;     // humanoid frame, model units
  std::vector<glm::dquat> orientations;  // joint frame to humanoid frame

  explicit WorldPose(const Skeleton& skeleton);
};

// A rigid move over the ground: a turn of `heading` radians about +Y, then a shift by `offset`.
struct GroundPlacement {
  GroundPlacement() = default;
  // `heading` in radians, counter-clockwise seen from above: +Z turns toward +X.
  GroundPlacement(const glm::dvec3& shift, double heading);

  glm::dvec3 offset{0.0};               // model units, y = 0 keeps the feet on the ground
  glm::dquat turn{1.0, 0.0, 0.0, 0.0};  // the heading's turn about +Y, made once
};

// Moves the whole pose: every joint's world position p becomes turn p + offset.
void place_on_ground(const Skeleton& skeleton, const GroundPlacement& placement, Pose& pose);

// Why `pose` is not a valid pose of `skeleton` (count, non-finite values, non-unit rotations beyond
// 1e-6), or nothing when it is.
std::optional<std::string> validate_pose(const Skeleton& skeleton, const Pose& pose);

// The first joint (skeleton order) whose local rotation is outside its limits by more than
// `tolerance` radians, or nothing when the whole pose is within limits. See joint_limits.h.
std::optional<int> first_limit_violation(const Skeleton& skeleton, const Pose& pose, double tolerance = 1e-9);

// Forward kinematics: fills `world` from `pose`. Allocates nothing. Throws std::invalid_argument when
// `pose` or `world` is not sized for `skeleton`; values are not checked (validate_pose does that).
void forward_kinematics(const Skeleton& skeleton, const Pose& pose, WorldPose& world);

// The world position of site number `site` of skeleton.sites(), after forward_kinematics.
glm::dvec3 site_position(const Skeleton& skeleton, const WorldPose& world, int site);

}  // namespace strider::motion
