#pragma once
// Joint world positions of a BVH frame by the BVH rules alone, for the tests to check readers and
// writers against: each joint's rotation channels compose left to right, in degrees, and the root's
// position channels are taken as a reader takes them. File frame, file units.

#include <cstddef>
#include <numbers>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/bvh.h"

namespace strider::motion::testing {

// How a reader takes the root's position channels: as its position (PyMO, read_bvh), or added to its
// OFFSET (three.js's BVHLoader).
enum class RootPosition { replaces_offset, adds_to_offset };

inline std::vector<glm::dvec3> bvh_positions(const BvhAnimation& animation, std::size_t frame,
                                             RootPosition reading = RootPosition::replaces_offset) {
  const std::span<const double> values = animation.frame(frame);
  std::vector<glm::dvec3> positions(animation.joints.size());
  std::vector<glm::dquat> orientations(animation.joints.size());
  for (std::size_t j = 0; j < animation.joints.size(); ++j) {
    const BvhJoint& joint = animation.joints[j];
    glm::dvec3 position = joint.offset;
    glm::dquat rotation(1.0, 0.0, 0.0, 0.0);
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      const double value = values[joint.first_channel + c];
      const int channel = static_cast<int>(joint.channels[c]);
      glm::dvec3 axis(0.0);
      axis[channel % 3] = 1.0;
      if (channel < 3) {
        position[channel] = (reading == RootPosition::adds_to_offset ? joint.offset[channel] : 0.0) + value;
      } else {
        rotation = rotation * glm::angleAxis(value * std::numbers::pi / 180.0, axis);
      }
    }
    if (joint.parent == no_parent) {
      positions[j] = position;
      orientations[j] = rotation;
    } else {
      const auto parent = static_cast<std::size_t>(joint.parent);
      positions[j] = positions[parent] + orientations[parent] * joint.offset;
      orientations[j] = orientations[parent] * rotation;
    }
  }
  return positions;
}

}  // namespace strider::motion::testing
