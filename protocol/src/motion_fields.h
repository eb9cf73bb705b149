#pragma once
// Reading and writing the protocol's kinematic values: vectors [x, y, z], quaternions [w, x, y, z],
// joints by name and poses; and finding the humanoid a request names.

#include <array>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "fields.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"
#include "strider/motion/skeleton.h"
#include "strider/protocol/humanoid_registry.h"

namespace strider::protocol {

// The protocol's names of the limbs.
inline constexpr std::array<std::pair<const char*, motion::Limb>, 4> limb_names = {{
    {"left_arm", motion::Limb::left_arm},
    {"right_arm", motion::Limb::right_arm},
    {"left_leg", motion::Limb::left_leg},
    {"right_leg", motion::Limb::right_leg},
}};

// The humanoid of the request's "humanoid" field; not_found at that field when none has the name.
motion::SharedSkeleton humanoid_of(const Object& request, const HumanoidRegistry& humanoids);
// That fault: no humanoid is named `name`, which the field at `path` gave.
[[noreturn]] void missing_humanoid(std::string_view name, std::string_view path);

// Coordinates, and Euler angles, are at most this large: sums and squares of them stay finite, so
// every number of a reply does. PROTOCOL.md says so for `vec3`.
inline constexpr double max_coordinate = 1e9;

glm::dvec3 vector_of(const Field& field);
// A unit quaternion within 1e-6, normalised.
glm::dquat rotation_of(const Field& field);
// The joint named `name`; not_found when the skeleton has none, naming the field.
int joint_of(const motion::Skeleton& skeleton, std::string_view name, const Field& field);

// Sets the local rotations of {"joint": [w, x, y, z], ...}; returns which joints it set.
std::vector<bool> read_rotations(const Field& rotations, const motion::Skeleton& skeleton, motion::Pose& pose);

Json json_of(const glm::dvec3& vector);
Json json_of(const glm::dquat& rotation);

}  // namespace strider::protocol
