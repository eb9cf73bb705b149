#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/humanoid_xml.h"
#include "strider/motion/pose.h"

using namespace strider::motion;

namespace {

constexpr double pi = std::numbers::pi;

double distance(const glm::dvec3& a, const glm::dvec3& b) { return glm::length(a - b); }

int index_of(const Skeleton& skeleton, std::string_view name) {
  const auto index = skeleton.find_joint(name);
  REQUIRE(index.has_value());
  return *index;
}

Pose random_pose(const Skeleton& skeleton, std::mt19937_64& random) {
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  Pose pose(skeleton);
  pose.root_translation = {angle(random), angle(random), angle(random)};
  for (auto& rotation : pose.local_rotations) rotation = rotation_from_euler({angle(random), angle(random), angle(random)});
  return pose;
}

// Whether joint `joint` is `ancestor` or below it.
bool in_subtree(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = joint; j != no_parent; j = skeleton.parents()[j]) {
    if (j == ancestor) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("the rest pose reproduces the file's joint centres") {
  const Skeleton& little = *little_humanoid();
  WorldPose world(little);
  forward_kinematics(little, Pose(little), world);
  for (std::size_t i = 0; i < little.joint_count(); ++i) {
    CHECK(distance(world.positions[i], little.rest_centres()[i]) < 1e-12);
    CHECK(world.orientations[i] == glm::dquat(1, 0, 0, 0));
  }
}

TEST_CASE("hip flexion swings the leg forward, by hand") {
  const Skeleton& little = *little_humanoid();
  const int hip = index_of(little, "l_hip");
  const int knee = index_of(little, "l_knee");
  const int ankle = index_of(little, "l_ankle");
  Pose pose(little);
  pose.local_rotations[hip] = rotation_from_euler({-pi / 2, 0, 0});
  WorldPose world(little);
  forward_kinematics(little, pose, world);
  // Rx(-pi/2) maps a local (x, y, z) to (x, z, -y): the thigh, pointing down, now points forward.
  const glm::dvec3 hip_centre(0.4446, 4.2920, -0.0005);
  const glm::dvec3 thigh(0.0, 2.2778 - 4.2920, 0.1441 + 0.0005);
  CHECK(distance(world.positions[knee], hip_centre + glm::dvec3(thigh.x, thigh.z, -thigh.y)) < 1e-12);
  const glm::dvec3 shank(0.0, 0.3070 - 2.2778, -0.3444 - 0.1441);
  const glm::dvec3 knee_expected = hip_centre + glm::dvec3(thigh.x, thigh.z, -thigh.y);
  CHECK(distance(world.positions[ankle], knee_expected + glm::dvec3(shank.x, shank.z, -shank.y)) < 1e-12);
}

TEST_CASE("rotations at two joints compose down the chain, by hand") {
  const Skeleton& little = *little_humanoid();
  const int hip = index_of(little, "l_hip");
  const int knee = index_of(little, "l_knee");
  const int ankle = index_of(little, "l_ankle");
  Pose pose(little);
  pose.local_rotations[hip] = rotation_from_euler({0, 0, pi / 2});   // (x, y, z) -> (-y, x, z)
  pose.local_rotations[knee] = rotation_from_euler({pi / 2, 0, 0});  // (x, y, z) -> (x, -z, y)
  WorldPose world(little);
  forward_kinematics(little, pose, world);
  const glm::dvec3 shank = little.rest_offsets()[ankle];
  const glm::dvec3 after_knee(shank.x, -shank.z, shank.y);
  const glm::dvec3 after_hip(-after_knee.y, after_knee.x, after_knee.z);
  CHECK(distance(world.positions[ankle], world.positions[knee] + after_hip) < 1e-12);
}

TEST_CASE("the root translation moves every joint by it") {
  const Skeleton& little = *little_humanoid();
  Pose pose(little);
  pose.root_translation = {0.5, -1.0, 2.0};
  WorldPose world(little);
  forward_kinematics(little, pose, world);
  for (std::size_t i = 0; i < little.joint_count(); ++i) {
    CHECK(distance(world.positions[i], little.rest_centres()[i] + pose.root_translation) < 1e-12);
  }
}

TEST_CASE("a rotation about each axis turns the joint's subtree about its centre, and nothing else") {
  const Skeleton& little = *little_humanoid();
  const int shoulder = index_of(little, "l_shoulder");
  const glm::dvec3 centre = little.rest_centres()[shoulder];
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 euler(0.0);
    euler[axis] = 0.4;
    Pose pose(little);
    pose.local_rotations[shoulder] = rotation_from_euler(euler);
    WorldPose world(little);
    forward_kinematics(little, pose, world);
    glm::dvec3 unit_axis(0.0);
    unit_axis[axis] = 1.0;
    const glm::dquat turn = glm::angleAxis(0.4, unit_axis);
    for (std::size_t i = 0; i < little.joint_count(); ++i) {
      const glm::dvec3 rest = little.rest_centres()[i];
      const glm::dvec3 expected = in_subtree(little, static_cast<int>(i), shoulder) ? centre + turn * (rest - centre) : rest;
      CHECK(distance(world.positions[i], expected) < 1e-12);
    }
  }
}

TEST_CASE("rotations about each axis move children the way the frame says") {
  const Skeleton& little = *little_humanoid();
  const auto moved = [&](std::string_view joint, glm::dvec3 euler, std::string_view child) {
    Pose pose(little);
    pose.local_rotations[index_of(little, joint)] = rotation_from_euler(euler);
    WorldPose world(little);
    forward_kinematics(little, pose, world);
    const int c = index_of(little, child);
    return world.positions[c] - little.rest_centres()[c];
  };
  CHECK(moved("l_knee", {0.5, 0, 0}, "l_ankle").z < -0.5);    // +x at the knee: the shank swings back
  CHECK(moved("l_hip", {-0.5, 0, 0}, "l_ankle").z > 1.0);     // -x at the hip: the leg swings forward
  CHECK(moved("l_hip", {0, 0, 0.5}, "l_ankle").x > 1.0);      // +z at the left hip: out to the left
  CHECK(moved("r_hip", {0, 0, -0.5}, "r_ankle").x < -1.0);    // -z at the right hip: out to the right
  CHECK(moved("l_ankle", {0, 0.5, 0}, "l_midtarsal").x > 0.2); // +y turns forward toward the left
  CHECK(moved("l_elbow", {-0.5, 0, 0}, "l_wrist").z > 0.5);   // -x at the elbow: the forearm comes forward
}

TEST_CASE("every joint's orientation is its parent's times its local rotation") {
  const Skeleton& little = *little_humanoid();
  std::mt19937_64 random(5);
  const Pose pose = random_pose(little, random);
  WorldPose world(little);
  forward_kinematics(little, pose, world);
  for (std::size_t i = 1; i < little.joint_count(); ++i) {
    const glm::dquat expected = world.orientations[little.parents()[i]] * pose.local_rotations[i];
    CHECK(glm::length(glm::dvec4(expected.x - world.orientations[i].x, expected.y - world.orientations[i].y,
                                 expected.z - world.orientations[i].z, expected.w - world.orientations[i].w)) < 1e-15);
  }
}

TEST_CASE("forward kinematics agrees with finite differences") {
  // Turning joint j by a small angle about its local axis k moves every joint p below it by
  // w x (p - p_j), where w is that axis in the world: the rigid-body velocity.
  const Skeleton& little = *little_humanoid();
  std::mt19937_64 random(7);
  const double step = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Pose pose = random_pose(little, random);
    WorldPose world(little);
    forward_kinematics(little, pose, world);
    const int joint = static_cast<int>(random() % little.joint_count());
    for (int axis = 0; axis < 3; ++axis) {
      glm::dvec3 unit_axis(0.0);
      unit_axis[axis] = 1.0;
      Pose ahead = pose;
      Pose behind = pose;
      ahead.local_rotations[joint] = pose.local_rotations[joint] * glm::angleAxis(step, unit_axis);
      behind.local_rotations[joint] = pose.local_rotations[joint] * glm::angleAxis(-step, unit_axis);
      WorldPose world_ahead(little);
      WorldPose world_behind(little);
      forward_kinematics(little, ahead, world_ahead);
      forward_kinematics(little, behind, world_behind);
      const glm::dvec3 world_axis = world.orientations[joint] * unit_axis;
      for (std::size_t i = 0; i < little.joint_count(); ++i) {
        const glm::dvec3 numeric = (world_ahead.positions[i] - world_behind.positions[i]) / (2 * step);
        const glm::dvec3 analytic = in_subtree(little, static_cast<int>(i), joint)
                                        ? glm::cross(world_axis, world.positions[i] - world.positions[joint])
                                        : glm::dvec3(0.0);
        CHECK(distance(numeric, analytic) < 1e-7);
      }
    }
  }
}

TEST_CASE("a pose sized for another skeleton is refused") {
  const Skeleton& little = *little_humanoid();
  Pose pose(little);
  pose.local_rotations.pop_back();
  WorldPose world(little);
  CHECK_THROWS_AS(forward_kinematics(little, pose, world), std::invalid_argument);
  CHECK(validate_pose(little, pose) == "expected 25 joint rotations, got 24");
}

TEST_CASE("pose validation names non-finite and non-unit values") {
  const Skeleton& little = *little_humanoid();
  Pose pose(little);
  CHECK_FALSE(validate_pose(little, pose).has_value());
  pose.local_rotations[3] = glm::dquat(2, 0, 0, 0);
  CHECK(validate_pose(little, pose) == "rotation of joint \"l_knee\" is not a unit quaternion");
  pose.local_rotations[3] = glm::dquat(std::nan(""), 0, 0, 0);
  CHECK(validate_pose(little, pose) == "rotation of joint \"l_knee\" is not finite");
  pose.local_rotations[3] = glm::dquat(1, 0, 0, 0);
  pose.root_translation.x = INFINITY;
  CHECK(validate_pose(little, pose) == "root translation is not finite");
}

TEST_CASE("sites move with their joint") {
  auto raw = read_humanoid_xml("<Humanoid><Joint name=\"root\" center=\"0 1 0\"><Site name=\"tip\" center=\"0 2 0\"/></Joint></Humanoid>",
                               "test.xml", FileFrame::hanim());
  REQUIRE(raw.ok());
  auto skeleton = Skeleton::build(raw.value());
  REQUIRE(skeleton.ok());
  Pose pose(skeleton.value());
  pose.local_rotations[0] = rotation_from_euler({0, 0, pi / 2});
  WorldPose world(skeleton.value());
  forward_kinematics(skeleton.value(), pose, world);
  CHECK(distance(site_position(skeleton.value(), world, 0), glm::dvec3(-1, 1, 0)) < 1e-15);
}

TEST_CASE("a pose names its first joint outside its limits") {
  const Skeleton& little = *little_humanoid();
  Pose pose(little);
  CHECK_FALSE(first_limit_violation(little, pose).has_value());
  const int knee = index_of(little, "l_knee");
  pose.local_rotations[knee] = rotation_from_euler({-0.2, 0, 0});  // hyperextended: the knee's x is in [0, 3]
  CHECK(first_limit_violation(little, pose) == knee);
  pose.local_rotations[knee] = rotation_from_euler({1.2, 0, 0});
  CHECK_FALSE(first_limit_violation(little, pose).has_value());
}

TEST_CASE("a pose placed on the ground is turned about +Y and shifted, every joint alike") {
  const SharedSkeleton little = little_humanoid();
  Pose pose(*little);
  pose.root_translation = {0.2, -0.3, 1.5};
  pose.local_rotations[3] = glm::angleAxis(0.4, glm::normalize(glm::dvec3(1.0, 0.2, 0.0)));
  WorldPose before(*little);
  forward_kinematics(*little, pose, before);
  const GroundPlacement placement{{4.0, 0.0, -2.0}, std::numbers::pi / 2};
  place_on_ground(*little, placement, pose);
  WorldPose after(*little);
  forward_kinematics(*little, pose, after);
  for (std::size_t j = 0; j < little->joint_count(); ++j) {
    // A quarter turn takes +Z to +X and +X to -Z.
    const glm::dvec3 expected(before.positions[j].z + 4.0, before.positions[j].y, -before.positions[j].x - 2.0);
    CHECK(glm::length(after.positions[j] - expected) < 1e-12);
  }
}
