#include "strider/motion/jacobian_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/pose.h"
#include "strider/motion/raw_humanoid.h"

using namespace strider::motion;

namespace {

JacobianChain chain_of(const SharedSkeleton& skeleton, std::string_view root, std::string_view end) {
  auto chain = JacobianChain::build(skeleton, root, end);
  if (!chain) FAIL(chain.error());
  return std::move(chain).value();
}

int index_of(const Skeleton& skeleton, std::string_view name) {
  const auto index = skeleton.find_joint(name);
  REQUIRE(index.has_value());
  return *index;
}

WorldPose world_of(const Skeleton& skeleton, const Pose& pose) {
  WorldPose world(skeleton);
  forward_kinematics(skeleton, pose, world);
  return world;
}

double angle_between(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat d = a * glm::conjugate(b);
  return 2.0 * std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::abs(d.w));
}

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Random Euler angles for the chain's joints: within their limits on limited axes, else in
// [-spread, spread]; with `ignore_limits`, in [-spread, spread] everywhere.
void randomise_chain(const Skeleton& skeleton, const JacobianChain& chain, std::mt19937_64& random, Pose& pose,
                     double spread = 1.0, bool ignore_limits = false) {
  for (const int joint : chain.joints()) {
    glm::dvec3 euler;
    for (int axis = 0; axis < 3; ++axis) {
      const auto& range = skeleton.limits()[joint].per_axis[axis];
      const bool limited = range && !ignore_limits;
      euler[axis] = std::uniform_real_distribution<double>(limited ? range->lower : -spread,
                                                           limited ? range->upper : spread)(random);
    }
    pose.local_rotations[joint] = rotation_from_euler(euler);
  }
}

// The goal of putting the chain's end where, and as, it is in `pose`.
JacobianGoal goal_from(const Skeleton& skeleton, const JacobianChain& chain, const Pose& pose, bool orientation) {
  const WorldPose world = world_of(skeleton, pose);
  JacobianGoal goal;
  goal.position = world.positions[chain.joints().back()];
  if (orientation) goal.orientation = world.orientations[chain.joints().back()];
  return goal;
}

RawJoint* find_raw_joint(RawJoint& joint, std::string_view name) {
  if (joint.name == name) return &joint;
  for (RawJoint& child : joint.children) {
    if (RawJoint* found = find_raw_joint(child, name)) return found;
  }
  return nullptr;
}

std::string quoted(std::string_view name) { return std::string(1, '"').append(name).append(1, '"'); }

bool is_finite(const Pose& pose) {
  for (const glm::dquat& q : pose.local_rotations) {
    if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("a chain runs from its root joint down to its end joint", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vl5", "skullbase");
  std::vector<std::string> names;
  for (const int joint : chain.joints()) names.push_back(little->joint_names()[joint]);
  CHECK(names == std::vector<std::string>{"vl5", "vt6", "vt1", "vc4", "skullbase"});
  CHECK(chain_of(little, "l_elbow", "l_elbow").joints().size() == 1);
}

TEST_CASE("a chain is not built from unknown joints or from a root above which the end does not hang", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const auto error_of = [&](std::string_view root, std::string_view end) {
    const auto chain = JacobianChain::build(little, root, end);
    REQUIRE_FALSE(chain.ok());
    return chain.error();
  };
  CHECK_THAT(error_of("l_nose", "skullbase"), Catch::Contains(quoted("l_nose")));
  CHECK_THAT(error_of("vl5", "r_toe"), Catch::Contains(quoted("r_toe")));
  for (const auto& [root, end] : {std::pair{"skullbase", "vl5"}, std::pair{"l_shoulder", "r_wrist"}}) {
    const std::string error = error_of(root, end);
    CHECK_THAT(error, Catch::Contains(quoted(root)) && Catch::Contains(quoted(end)) && Catch::Contains("not an ancestor"));
  }
  CHECK_FALSE(JacobianChain::build(nullptr, "vl5", "skullbase").ok());
}

TEST_CASE("a chain of max_chain_joints joints solves, and a longer one is refused", "[jacobian]") {
  const auto name_of = [](std::size_t i) { return std::string("j").append(std::to_string(i)); };
  RawHumanoid raw;
  raw.name = "tower";
  std::vector<RawJoint>* level = &raw.roots;
  for (std::size_t i = 0; i <= max_chain_joints; ++i) {
    RawJoint joint;
    joint.name = name_of(i);
    joint.centre = {0.0, static_cast<double>(max_chain_joints - i), 0.0};
    level->push_back(joint);
    level = &level->back().children;
  }
  const auto built = Skeleton::build(raw);
  REQUIRE(built.ok());
  const auto tower = std::make_shared<const Skeleton>(built.value());
  const std::string last = name_of(max_chain_joints);
  const JacobianChain longest = chain_of(tower, "j1", last);
  CHECK(longest.joints().size() == max_chain_joints);
  std::mt19937_64 random(10);
  Pose target(*tower);
  randomise_chain(*tower, longest, random, target, 0.3);
  Pose pose(*tower);
  CHECK(longest.solve(goal_from(*tower, longest, target, true), {}, pose).status == JacobianStatus::converged);

  const auto too_long = JacobianChain::build(tower, "j0", last);
  REQUIRE_FALSE(too_long.ok());
  CHECK_THAT(too_long.error(), Catch::Contains(std::string("more than ").append(std::to_string(max_chain_joints))));
}

TEST_CASE("a head goal made by forward kinematics of a random spine pose is reached", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vl5", "skullbase");
  const int skullbase = index_of(*little, "skullbase");
  const double tolerance = 1e-6 * little->body_height();
  std::mt19937_64 random(1);
  for (int trial = 0; trial < 50; ++trial) {
    Pose target(*little);
    randomise_chain(*little, chain, random, target);
    const JacobianGoal goal = goal_from(*little, chain, target, false);
    Pose pose(*little);
    const JacobianResult result = chain.solve(goal, {}, pose);
    CHECK(result.status == JacobianStatus::converged);
    CHECK(result.iterations <= 16);
    CHECK(result.position_error <= tolerance);
    CHECK(glm::length(world_of(*little, pose).positions[skullbase] - goal.position) <= tolerance);
  }
}

TEST_CASE("a point ahead of the skull is aimed at a target", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vl5", "skullbase");
  const int skullbase = index_of(*little, "skullbase");
  const glm::dvec3 ahead(0.0, 0.2, 1.5);  // the skullbase's frame: +Z forward
  std::mt19937_64 random(2);
  for (int trial = 0; trial < 20; ++trial) {
    Pose target(*little);
    randomise_chain(*little, chain, random, target);
    const WorldPose target_world = world_of(*little, target);
    JacobianGoal goal;
    goal.position = target_world.positions[skullbase] + target_world.orientations[skullbase] * ahead;
    goal.effector_offset = ahead;
    Pose pose(*little);
    const JacobianResult result = chain.solve(goal, {}, pose);
    CHECK(result.status == JacobianStatus::converged);
    const WorldPose world = world_of(*little, pose);
    CHECK(glm::length(world.positions[skullbase] + world.orientations[skullbase] * ahead - goal.position) <= 1e-5);
  }
}

TEST_CASE("an arm goal made by forward kinematics of a random arm pose is reached from rest, within the limits", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "l_shoulder", "l_wrist");
  const int wrist = index_of(*little, "l_wrist");
  JacobianOptions options;
  options.max_iterations = 256;  // from the nearly straight rest arm a few goals take long
  std::mt19937_64 random(3);
  for (int trial = 0; trial < 50; ++trial) {
    Pose target(*little);
    randomise_chain(*little, chain, random, target);
    const JacobianGoal goal = goal_from(*little, chain, target, false);
    Pose pose(*little);
    const JacobianResult result = chain.solve(goal, options, pose);
    CHECK(result.status == JacobianStatus::converged);
    CHECK(glm::length(world_of(*little, pose).positions[wrist] - goal.position) <= 1e-5);
    CHECK_FALSE(first_limit_violation(*little, pose).has_value());
  }
}

TEST_CASE("an arm goal near the current pose is reached, position and orientation, within the limits", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "l_shoulder", "l_wrist");
  const int wrist = index_of(*little, "l_wrist");
  std::mt19937_64 random(4);
  std::uniform_real_distribution<double> nudge(-0.3, 0.3);
  for (int trial = 0; trial < 50; ++trial) {
    Pose target(*little);
    randomise_chain(*little, chain, random, target);
    const JacobianGoal goal = goal_from(*little, chain, target, true);
    Pose pose = target;
    for (const int joint : chain.joints()) {
      pose.local_rotations[joint] *= rotation_from_euler({nudge(random), nudge(random), nudge(random)});
    }
    const JacobianResult result = chain.solve(goal, {}, pose);
    CHECK(result.status == JacobianStatus::converged);
    const WorldPose world = world_of(*little, pose);
    CHECK(glm::length(world.positions[wrist] - goal.position) <= 1e-5);
    CHECK(angle_between(world.orientations[wrist], *goal.orientation) <= 1e-6);
    CHECK_FALSE(first_limit_violation(*little, pose).has_value());
  }
}

TEST_CASE("an orientation goal for the head is reached along with its position", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vl5", "skullbase");
  const int skullbase = index_of(*little, "skullbase");
  std::mt19937_64 random(5);
  for (int trial = 0; trial < 50; ++trial) {
    Pose target(*little);
    randomise_chain(*little, chain, random, target);
    const JacobianGoal goal = goal_from(*little, chain, target, true);
    Pose pose(*little);
    const JacobianResult result = chain.solve(goal, {}, pose);
    CHECK(result.status == JacobianStatus::converged);
    CHECK(result.orientation_error <= 1e-6);
    const WorldPose world = world_of(*little, pose);
    CHECK(glm::length(world.positions[skullbase] - goal.position) <= 1e-5);
    CHECK(angle_between(world.orientations[skullbase], *goal.orientation) <= 1e-6);
  }
}

TEST_CASE("an orientation goal is the same goal whichever sign its quaternion has", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vl5", "skullbase");
  std::mt19937_64 random(9);
  for (int trial = 0; trial < 10; ++trial) {
    Pose target(*little);
    randomise_chain(*little, chain, random, target);
    const JacobianGoal goal = goal_from(*little, chain, target, true);
    JacobianGoal negated = goal;
    negated.orientation = -*goal.orientation;
    Pose pose(*little);
    Pose negated_pose(*little);
    const JacobianResult result = chain.solve(goal, {}, pose);
    const JacobianResult negated_result = chain.solve(negated, {}, negated_pose);
    CHECK(negated_result.iterations == result.iterations);
    CHECK(negated_pose.local_rotations == pose.local_rotations);
  }
}

TEST_CASE("an out-of-reach goal leaves the arm stretched toward it, finite and not converged", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "l_shoulder", "l_wrist");
  const int shoulder = index_of(*little, "l_shoulder");
  const int wrist = index_of(*little, "l_wrist");
  const auto rest = little->rest_centres();
  // The elbow's limits stop it straightening past its rest bend, so the rest arm reaches furthest.
  const double reach_limit = glm::length(rest[wrist] - rest[shoulder]);
  for (const glm::dvec3 direction : {glm::dvec3(0.3, -0.2, 1.0), glm::dvec3(1.0, 0.5, 0.2), glm::dvec3(0.0, 1.0, 0.3)}) {
    JacobianGoal goal;
    goal.position = rest[shoulder] + 100.0 * glm::normalize(direction);
    Pose pose(*little);
    const JacobianResult result = chain.solve(goal, {}, pose);
    CHECK((result.status == JacobianStatus::stalled || result.status == JacobianStatus::max_iterations));
    REQUIRE(is_finite(pose));
    const WorldPose world = world_of(*little, pose);
    const glm::dvec3 reach = world.positions[wrist] - world.positions[shoulder];
    CHECK(angle_between(reach, goal.position - world.positions[shoulder]) < 0.01);
    CHECK(glm::length(reach) > 0.9999 * reach_limit);
    CHECK(std::abs(result.position_error - glm::length(goal.position - world.positions[wrist])) <= 1e-12);  // the pose left is the one reported
  }
}

TEST_CASE("an out-of-reach goal is given up as stalled long before the iterations run out", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  for (const auto& [root, end] : {std::pair{"l_shoulder", "l_wrist"}, std::pair{"vl5", "skullbase"}}) {
    const JacobianChain chain = chain_of(little, root, end);
    JacobianGoal goal;
    goal.position = {50.0, 20.0, 80.0};
    JacobianOptions options;
    options.max_iterations = 1000;
    options.enforce_limits = false;  // against limits the arm may creep on, twisting, for hundreds of steps
    Pose pose(*little);
    const JacobianResult result = chain.solve(goal, options, pose);
    CHECK(result.status == JacobianStatus::stalled);
    CHECK(result.iterations < 100);
  }
}

TEST_CASE("with limits enforced a goal beyond them leaves the chain within them", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "l_shoulder", "l_wrist");
  std::mt19937_64 random(6);
  int violations_without_limits = 0;
  for (int trial = 0; trial < 30; ++trial) {
    Pose target(*little);
    randomise_chain(*little, chain, random, target, 2.5, true);
    const JacobianGoal goal = goal_from(*little, chain, target, trial % 2 == 0);
    Pose pose(*little);
    JacobianOptions options;
    const JacobianResult result = chain.solve(goal, options, pose);
    CHECK(result.status != JacobianStatus::invalid_goal);
    CHECK_FALSE(first_limit_violation(*little, pose).has_value());

    Pose free_pose(*little);
    options.enforce_limits = false;
    chain.solve(goal, options, free_pose);
    if (first_limit_violation(*little, free_pose)) ++violations_without_limits;
  }
  CHECK(violations_without_limits > 0);  // the goals do call for leaving the limits
}

TEST_CASE("limits whose twist reaches past a right angle are kept on the other Euler triple", "[jacobian]") {
  RawHumanoid raw = little_humanoid()->to_raw();
  RawJoint* shoulder_joint = find_raw_joint(raw.roots.front(), "l_shoulder");
  REQUIRE(shoulder_joint != nullptr);
  // y past pi/2: such rotations are within the limits only as (x + pi, pi - y, z + pi) of the
  // primary triple, whose x and z lie outside theirs.
  shoulder_joint->limits.per_axis = {AngleRange{-1.0, 1.0}, AngleRange{-1.0, 3.0}, AngleRange{-1.0, 1.0}};
  const auto skeleton = std::make_shared<const Skeleton>(Skeleton::build(raw).value());
  const JacobianChain chain = chain_of(skeleton, "l_shoulder", "l_wrist");
  const int shoulder = index_of(*skeleton, "l_shoulder");
  const int elbow = index_of(*skeleton, "l_elbow");
  const int wrist = index_of(*skeleton, "l_wrist");
  std::mt19937_64 random(8);
  std::uniform_real_distribution<double> outer(-1.0, 1.0);
  std::uniform_real_distribution<double> twist(2.0, 2.8);
  std::uniform_real_distribution<double> flexion(-2.5, -0.5);
  std::uniform_real_distribution<double> nudge(-0.4, 0.4);  // often out of the limits: clamped first
  for (int trial = 0; trial < 20; ++trial) {
    Pose target(*skeleton);
    target.local_rotations[shoulder] = rotation_from_euler({outer(random), twist(random), outer(random)});
    target.local_rotations[elbow] = rotation_from_euler({flexion(random), 0.0, 0.0});
    REQUIRE(within_limits(skeleton->limits()[shoulder], target.local_rotations[shoulder]));
    const JacobianGoal goal = goal_from(*skeleton, chain, target, true);
    Pose pose = target;
    pose.local_rotations[shoulder] *= rotation_from_euler({nudge(random), nudge(random), nudge(random)});
    const JacobianResult result = chain.solve(goal, {}, pose);
    CHECK(result.status == JacobianStatus::converged);
    CHECK(glm::length(world_of(*skeleton, pose).positions[wrist] - goal.position) <= 1e-5);
    CHECK_FALSE(first_limit_violation(*skeleton, pose).has_value());
    // Clamping the primary triple instead throws the shoulder 0.5 to 2.7 rad away from it.
    CHECK(angle_between(pose.local_rotations[shoulder], target.local_rotations[shoulder]) < 0.5);
  }
}

TEST_CASE("joints outside the chain keep their rotations and the root its translation", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vt1", "skullbase");  // below HumanoidRoot, vl5 and vt6
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  Pose pose(*little);
  pose.root_translation = {angle(random), angle(random), angle(random)};
  for (auto& rotation : pose.local_rotations) rotation = rotation_from_euler({angle(random), angle(random), angle(random)});
  Pose target = pose;
  randomise_chain(*little, chain, random, target);
  const JacobianGoal goal = goal_from(*little, chain, target, true);
  const Pose before = pose;

  const JacobianResult result = chain.solve(goal, {}, pose);
  CHECK(result.status == JacobianStatus::converged);  // the chain's parent frame was found right
  CHECK(pose.root_translation == before.root_translation);
  const auto joints = chain.joints();
  for (std::size_t joint = 0; joint < little->joint_count(); ++joint) {
    const bool in_chain = std::find(joints.begin(), joints.end(), static_cast<int>(joint)) != joints.end();
    if (!in_chain) CHECK(pose.local_rotations[joint] == before.local_rotations[joint]);
  }
  CHECK(pose.local_rotations[joints.back()] != before.local_rotations[joints.back()]);
}

TEST_CASE("a start outside the limits is brought within them even when it already meets the goal", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "l_shoulder", "l_wrist");
  Pose pose(*little);
  pose.local_rotations[index_of(*little, "l_elbow")] = rotation_from_euler({1.0, 0.0, 0.0});  // bent backwards
  REQUIRE(first_limit_violation(*little, pose).has_value());
  chain.solve(goal_from(*little, chain, pose, false), {}, pose);
  CHECK_FALSE(first_limit_violation(*little, pose).has_value());
}

TEST_CASE("a goal already met takes no step", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "l_shoulder", "l_wrist");
  Pose pose(*little);
  const JacobianResult result = chain.solve(goal_from(*little, chain, pose, true), {}, pose);
  CHECK(result.status == JacobianStatus::converged);
  CHECK(result.iterations == 0);
  CHECK(result.position_error <= 1e-12);
}

TEST_CASE("a goal with a non-finite value or a non-unit orientation is refused and the pose left as it was", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vl5", "skullbase");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Pose pose(*little);
  pose.local_rotations[chain.joints()[1]] = rotation_from_euler({0.2, -0.1, 0.3});
  const Pose before = pose;
  const JacobianGoal reachable = goal_from(*little, chain, Pose(*little), false);

  std::vector<JacobianGoal> goals(6, reachable);
  goals[0].position.x = nan;
  goals[1].position.z = inf;
  goals[2].orientation = glm::dquat(nan, 0.0, 0.0, 0.0);
  goals[3].orientation = glm::dquat(0.9, 0.0, 0.0, 0.0);
  goals[4].effector_offset.y = -inf;
  goals[5].orientation_weight = nan;
  for (const JacobianGoal& goal : goals) {
    const JacobianResult result = chain.solve(goal, {}, pose);
    CHECK(result.status == JacobianStatus::invalid_goal);
    CHECK(result.iterations == 0);
    CHECK(pose.local_rotations == before.local_rotations);
  }
  CHECK(chain.solve(reachable, {}, pose).status == JacobianStatus::converged);  // the goals differ only where made bad
}

TEST_CASE("options out of range and a pose of another size are programming errors", "[jacobian]") {
  const SharedSkeleton little = little_humanoid();
  const JacobianChain chain = chain_of(little, "vl5", "skullbase");
  Pose pose(*little);
  JacobianOptions negative_damping;
  negative_damping.damping = -0.1;
  CHECK_THROWS_AS(chain.solve(JacobianGoal{}, negative_damping, pose), std::invalid_argument);
  pose.local_rotations.pop_back();
  CHECK_THROWS_AS(chain.solve(JacobianGoal{}, {}, pose), std::invalid_argument);
}

TEST_CASE("a chain keeps its skeleton alive after the caller lets go of it", "[jacobian]") {
  auto own = std::make_shared<const Skeleton>(Skeleton::build(little_humanoid()->to_raw()).value());
  const std::weak_ptr<const Skeleton> watch = own;
  const JacobianChain chain = chain_of(own, "vl5", "skullbase");
  const Pose target = [&] {
    Pose p(*own);
    p.local_rotations[chain.joints()[0]] = rotation_from_euler({0.3, 0.2, -0.1});
    return p;
  }();
  const JacobianGoal goal = goal_from(*own, chain, target, false);
  own.reset();
  REQUIRE_FALSE(watch.expired());
  Pose pose(*chain.skeleton());
  CHECK(chain.solve(goal, {}, pose).status == JacobianStatus::converged);
}
