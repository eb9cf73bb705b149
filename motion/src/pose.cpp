#include "strider/motion/pose.h"

#include <cmath>
#include <stdexcept>

namespace strider::motion {
namespace {

bool is_finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool is_finite(const glm::dquat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

}  // namespace

Pose::Pose(const Skeleton& skeleton) : local_rotations(skeleton.joint_count(), glm::dquat(1.0, 0.0, 0.0, 0.0)) {}

WorldPose::WorldPose(const Skeleton& skeleton)
    : positions(skeleton.rest_centres().begin(), skeleton.rest_centres().end()),
      orientations(skeleton.joint_count(), glm::dquat(1.0, 0.0, 0.0, 0.0)) {}

std::optional<std::string> validate_pose(const Skeleton& skeleton, const Pose& pose) {
  if (pose.local_rotations.size() != skeleton.joint_count()) {
    return "expected " + std::to_string(skeleton.joint_count()) + " joint rotations, got " +
           std::to_string(pose.local_rotations.size());
  }
  if (!is_finite(pose.root_translation)) return "root translation is not finite";
  for (std::size_t i = 0; i < pose.local_rotations.size(); ++i) {
    const glm::dquat& q = pose.local_rotations[i];
    const std::string& name = skeleton.joint_names()[i];
    if (!is_finite(q)) return "rotation of joint \"" + name + "\" is not finite";
    if (std::abs(glm::length(q) - 1.0) > 1e-6) return "rotation of joint \"" + name + "\" is not a unit quaternion";
  }
  return std::nullopt;
}

std::optional<int> first_limit_violation(const Skeleton& skeleton, const Pose& pose, double tolerance) {
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    if (!within_limits(skeleton.limits()[i], pose.local_rotations[i], tolerance)) return static_cast<int>(i);
  }
  return std::nullopt;
}

void forward_kinematics(const Skeleton& skeleton, const Pose& pose, WorldPose& world) {
  const std::size_t count = skeleton.joint_count();
  if (pose.local_rotations.size() != count || world.positions.size() != count ||
      world.orientations.size() != count) {
    throw std::invalid_argument("forward_kinematics: pose or world pose not sized for the skeleton (" +
                                std::to_string(count) + " joints)");
  }
  const int* parents = skeleton.parents().data();
  const glm::dvec3* offsets = skeleton.rest_offsets().data();
  const glm::dquat* local = pose.local_rotations.data();
  glm::dvec3* position = world.positions.data();
  glm::dquat* orientation = world.orientations.data();

  // Most joints follow their parent directly, so the previous joint's world frame is kept in
  // registers: reading it back from memory right after storing it stalls on store forwarding.
  glm::dvec3 previous_position = offsets[0] + pose.root_translation;
  glm::dquat previous_orientation = local[0];
  position[0] = previous_position;
  orientation[0] = previous_orientation;
  for (std::size_t i = 1; i < count; ++i) {
    const std::size_t parent = static_cast<std::size_t>(parents[i]);
    if (parent != i - 1) {
      previous_position = position[parent];
      previous_orientation = orientation[parent];
    }
    previous_position += previous_orientation * offsets[i];
    previous_orientation = previous_orientation * local[i];
    position[i] = previous_position;
    orientation[i] = previous_orientation;
  }
}

glm::dvec3 site_position(const Skeleton& skeleton, const WorldPose& world, int site) {
  const Site& s = skeleton.sites()[static_cast<std::size_t>(site)];
  return world.positions[s.joint] + world.orientations[s.joint] * s.offset_local;
}

GroundPlacement::GroundPlacement(const glm::dvec3& shift, double heading)
    : offset(shift), turn(glm::angleAxis(heading, glm::dvec3(0.0, 1.0, 0.0))) {}

void place_on_ground(const Skeleton& skeleton, const GroundPlacement& placement, Pose& pose) {
  const glm::dquat& turn = placement.turn;
  const glm::dvec3 rest_root = skeleton.rest_offsets()[0];
  pose.root_translation = turn * (rest_root + pose.root_translation) + placement.offset - rest_root;
  pose.local_rotations[0] = turn * pose.local_rotations[0];
}

}  // namespace strider::motion
