#include "motion_fields.h"

#include <array>
#include <cmath>

#include <glm/geometric.hpp>

#include "fault.h"

namespace strider::protocol {

motion::SharedSkeleton humanoid_of(const Object& request, const HumanoidRegistry& humanoids) {
  const Field field = request.required("humanoid");
  motion::SharedSkeleton skeleton = humanoids.find(field.string());
  if (!skeleton) missing_humanoid(field.string(), field.path());
  return skeleton;
}

void missing_humanoid(std::string_view name, std::string_view path) {
  throw Fault{ErrorCode::not_found, joined("no humanoid named ", quote(name)), std::string(path)};
}

glm::dvec3 vector_of(const Field& field) {
  std::array<double, 3> v{};
  field.numbers(v);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(std::abs(v[i]) <= max_coordinate)) {
      Field(field.value()[i], element_path(field.path(), i)).reject("expected a coordinate within +-1e9");
    }
  }
  return {v[0], v[1], v[2]};
}

glm::dquat rotation_of(const Field& field) {
  std::array<double, 4> q{};
  field.numbers(q);
  const glm::dquat rotation(q[0], q[1], q[2], q[3]);
  const double length = glm::length(rotation);
  if (!(std::abs(length - 1.0) <= 1e-6)) {
    field.reject("expected a unit quaternion [w, x, y, z]: of length 1 within 1e-6");
  }
  return rotation / length;
}

int joint_of(const motion::Skeleton& skeleton, std::string_view name, const Field& field) {
  const auto joint = skeleton.find_joint(name);
  if (!joint) field.not_found(joined("no joint ", quote(name), " in the humanoid"));
  return *joint;
}

std::vector<bool> read_rotations(const Field& rotations, const motion::Skeleton& skeleton, motion::Pose& pose) {
  std::vector<bool> set(skeleton.joint_count(), false);
  for (const auto& [name, rotation] : rotations.members()) {
    const int joint = joint_of(skeleton, name, rotation);
    pose.local_rotations[joint] = rotation_of(rotation);
    set[joint] = true;
  }
  return set;
}

namespace {

// Without an initializer list, which would copy each number twice over.
template <std::size_t N>
Json numbers_json(const std::array<double, N>& numbers) {
  Json array = Json::array();
  array.get_ref<Json::array_t&>().reserve(N);
  for (double number : numbers) array.push_back(number);
  return array;
}

}  // namespace

Json json_of(const glm::dvec3& vector) { return numbers_json<3>({vector.x, vector.y, vector.z}); }

Json json_of(const glm::dquat& rotation) { return numbers_json<4>({rotation.w, rotation.x, rotation.y, rotation.z}); }

}  // namespace strider::protocol
