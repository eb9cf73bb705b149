#include "strider/motion/limb_ik.h"

#include <cmath>
#include <numbers>
#include <random>
#include <span>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"

using namespace strider::motion;

namespace {

constexpr double pi = std::numbers::pi;
constexpr Limb all_limbs[] = {Limb::left_arm, Limb::right_arm, Limb::left_leg, Limb::right_leg};

LimbChain chain_of(Limb limb) {
  auto chain = LimbChain::build(little_humanoid(), limb);
  REQUIRE(chain.ok());
  return std::move(chain).value();
}

double uniform(std::mt19937_64& random, double lower, double upper) {
  return std::uniform_real_distribution<double>(lower, upper)(random);
}

// A rotation whose every limited axis is uniform within its limits, free axes uniform in (-pi, pi).
glm::dquat random_rotation_within(const JointLimits& limits, std::mt19937_64& random) {
  glm::dvec3 euler;
  for (int axis = 0; axis < 3; ++axis) {
    const auto& range = limits.per_axis[axis];
    euler[axis] = range ? uniform(random, range->lower, range->upper) : uniform(random, -pi, pi);
  }
  return rotation_from_euler(euler);
}

// A random in-limit configuration of the limb, with the rest of the body posed at random too.
Pose random_limb_pose(const LimbChain& chain, std::mt19937_64& random) {
  const Skeleton& skeleton = chain.skeleton();
  Pose pose(skeleton);
  pose.root_translation = {uniform(random, -1, 1), uniform(random, -1, 1), uniform(random, -1, 1)};
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    pose.local_rotations[i] = random_rotation_within(skeleton.limits()[i], random);
  }
  glm::dquat hinge;
  do {
    hinge = glm::angleAxis(uniform(random, -pi, pi), chain.hinge_axis());
  } while (!within_limits(skeleton.limits()[chain.middle_joint()], hinge));
  pose.local_rotations[chain.middle_joint()] = hinge;
  return pose;
}

WorldPose world_of(const Skeleton& skeleton, const Pose& pose) {
  WorldPose world(skeleton);
  forward_kinematics(skeleton, pose, world);
  return world;
}

// Where the middle joint sits off the root->end line, as a unit vector.
glm::dvec3 middle_side(const LimbChain& chain, const WorldPose& world) {
  const glm::dvec3 root = world.positions[chain.root_joint()];
  const glm::dvec3 axis = glm::normalize(world.positions[chain.end_joint()] - root);
  const glm::dvec3 middle = world.positions[chain.middle_joint()] - root;
  return glm::normalize(middle - glm::dot(middle, axis) * axis);
}

bool limb_within_limits(const LimbChain& chain, const Pose& pose) {
  const Skeleton& skeleton = chain.skeleton();
  for (int joint : {chain.root_joint(), chain.middle_joint(), chain.end_joint()}) {
    if (!within_limits(skeleton.limits()[joint], pose.local_rotations[joint])) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("limbs are found by their H-Anim names", "[limb]") {
  const Skeleton& little = *little_humanoid();
  const LimbChain arm = chain_of(Limb::right_arm);
  CHECK(little.joint_names()[arm.root_joint()] == "r_shoulder");
  CHECK(little.joint_names()[arm.middle_joint()] == "r_elbow");
  CHECK(little.joint_names()[arm.end_joint()] == "r_wrist");
  const LimbChain leg = chain_of(Limb::left_leg);
  CHECK(little.joint_names()[leg.end_joint()] == "l_ankle");
}

TEST_CASE("a limb of three joints that are not parent and child is refused", "[limb]") {
  auto chain = LimbChain::build(little_humanoid(), "l_hip", "l_ankle", "l_midtarsal");
  REQUIRE_FALSE(chain.ok());
  CHECK(chain.error() == "\"l_ankle\" is not a child of \"l_hip\"");
  chain = LimbChain::build(little_humanoid(), "l_hip", "l_knee", "l_toe");
  REQUIRE_FALSE(chain.ok());
  CHECK(chain.error() == "no joint \"l_toe\" in humanoid \"Little\"");
}

TEST_CASE("the hinge axis is the rest bend axis", "[limb]") {
  // The Little's knees bend about +x (the shank swings back) and its left elbow about -x.
  CHECK(chain_of(Limb::left_leg).hinge_axis().x == Approx(1.0).margin(1e-9));
  CHECK(chain_of(Limb::left_arm).hinge_axis().x < -0.99);
}

TEST_CASE("random in-limit limb poses are reached within 1e-9 of body height, within limits", "[limb]") {
  const double tolerance = 1e-9 * little_humanoid()->body_height();
  std::mt19937_64 random(2024);
  for (Limb limb : all_limbs) {
    const LimbChain chain = chain_of(limb);
    const Skeleton& skeleton = chain.skeleton();
    for (GoalKind kind : {GoalKind::position, GoalKind::pose}) {
      int failures = 0;
      for (int trial = 0; trial < 12500; ++trial) {
        const Pose target = random_limb_pose(chain, random);
        const WorldPose target_world = world_of(skeleton, target);
        LimbGoal goal;
        goal.kind = kind;
        goal.position = target_world.positions[chain.end_joint()];
        goal.orientation = target_world.orientations[chain.end_joint()];
        Pose pose = target;  // same ancestors, the limb solved from scratch
        for (int joint : {chain.root_joint(), chain.middle_joint(), chain.end_joint()}) {
          pose.local_rotations[joint] = glm::dquat(1, 0, 0, 0);
        }
        pose.local_rotations[chain.end_joint()] = target.local_rotations[chain.end_joint()];
        const LimbSolution solution = chain.solve(goal, LimbOptions{}, pose);
        const WorldPose world = world_of(skeleton, pose);
        const double miss = glm::length(world.positions[chain.end_joint()] - goal.position);
        const bool orientation_met =
            kind == GoalKind::position ||
            glm::length(glm::dvec4(glm::abs(glm::dot(world.orientations[chain.end_joint()], goal.orientation)) - 1.0)) < 1e-12;
        if (!(solution.reached && miss < tolerance && orientation_met && limb_within_limits(chain, pose))) ++failures;
      }
      INFO("limb " << static_cast<int>(limb) << " kind " << static_cast<int>(kind));
      CHECK(failures == 0);
    }
  }
}

TEST_CASE("closest keeps the swivel continuous along a smoothly moving goal", "[limb]") {
  for (Limb limb : {Limb::left_arm, Limb::left_leg}) {
    const LimbChain chain = chain_of(limb);
    const Skeleton& skeleton = chain.skeleton();
    Pose pose(skeleton);
    const glm::dvec3 root = skeleton.rest_centres()[chain.root_joint()];
    const double radius = 0.8 * chain.max_reach();
    LimbOptions options;
    options.swivel.mode = SwivelMode::closest;
    double previous = 0.0;
    double largest_jump = 0.0;
    for (int step = 0; step <= 1000; ++step) {
      const double t = step / 1000.0;
      // A loop in front of and below the root: down, forward and sideways.
      LimbGoal goal;
      goal.position = root + radius * glm::normalize(glm::dvec3(0.4 * std::sin(2 * pi * t), -1.0, 0.6 * std::sin(pi * t)));
      options.swivel.angle = previous;
      const LimbSolution solution = chain.solve(goal, options, pose);
      REQUIRE(solution.reached);
      if (step > 0) largest_jump = std::max(largest_jump, std::abs(std::remainder(solution.swivel - previous, 2 * pi)));
      previous = solution.swivel;
    }
    CHECK(largest_jump <= 0.05);
  }
}

TEST_CASE("a pole target puts the elbow or knee on the pole's side", "[limb]") {
  std::mt19937_64 random(77);
  for (Limb limb : all_limbs) {
    const LimbChain chain = chain_of(limb);
    const Skeleton& skeleton = chain.skeleton();
    for (int trial = 0; trial < 200; ++trial) {
      const Pose target = random_limb_pose(chain, random);
      const WorldPose target_world = world_of(skeleton, target);
      const glm::dvec3 root = target_world.positions[chain.root_joint()];
      const glm::dvec3 end = target_world.positions[chain.end_joint()];
      const glm::dvec3 pole = root + glm::dvec3(uniform(random, -3, 3), uniform(random, -3, 3), uniform(random, -3, 3));
      const glm::dvec3 axis = glm::normalize(end - root);
      const glm::dvec3 pole_side = glm::normalize((pole - root) - glm::dot(pole - root, axis) * axis);
      LimbGoal goal;
      goal.position = end;
      LimbOptions options;
      options.enforce_limits = false;
      options.swivel.mode = SwivelMode::pole;
      options.swivel.pole = pole;
      Pose pose = target;
      const LimbSolution solution = chain.solve(goal, options, pose);
      REQUIRE(solution.reached);
      if (std::abs(solution.hinge_angle) < 0.05) continue;  // nearly straight: no side to speak of
      CHECK(glm::dot(middle_side(chain, world_of(skeleton, pose)), pole_side) > 1.0 - 1e-9);
    }
  }
}

TEST_CASE("swivel 0 bends the limb the way it bends at rest", "[limb]") {
  const LimbChain leg = chain_of(Limb::left_leg);
  const Skeleton& skeleton = leg.skeleton();
  LimbGoal goal;
  goal.position = skeleton.rest_centres()[leg.root_joint()] + glm::dvec3(0, -3.0, 0);  // crouched
  LimbOptions options;
  options.enforce_limits = false;
  options.swivel.mode = SwivelMode::angle;
  Pose pose(skeleton);
  const LimbSolution solution = leg.solve(goal, options, pose);
  REQUIRE(solution.reached);
  CHECK(solution.swivel == Approx(0.0).margin(1e-12));
  CHECK(middle_side(leg, world_of(skeleton, pose)).z > 0.99);  // the knee points forward
}

TEST_CASE("psi = 0 puts the hinge axis in the plane of the root-to-goal line and its rest direction", "[limb]") {
  std::mt19937_64 random(41);
  for (Limb limb : all_limbs) {
    const LimbChain chain = chain_of(limb);
    const Skeleton& skeleton = chain.skeleton();
    const glm::dvec3 root = skeleton.rest_centres()[chain.root_joint()];
    for (bool limits : {false, true}) {
      for (int trial = 0; trial < 500; ++trial) {
        LimbGoal goal;
        goal.position = world_of(skeleton, random_limb_pose(chain, random)).positions[chain.end_joint()] -
                        random_limb_pose(chain, random).root_translation;
        Pose pose(skeleton);
        goal.position = world_of(skeleton, pose).positions[chain.root_joint()] +
                        (goal.position - root) * uniform(random, 0.2, 1.0);
        LimbOptions options;
        options.enforce_limits = limits;
        options.swivel.mode = SwivelMode::angle;
        options.swivel.angle = 0.0;
        const LimbSolution solution = chain.solve(goal, options, pose);
        if (!solution.reached || solution.swivel != 0.0) continue;
        // The hinge axis in the root's parent frame, against the rest hinge axis less its part along root->goal.
        const glm::dvec3 axis = glm::normalize(goal.position - root);
        const glm::dvec3 hinge = pose.local_rotations[chain.root_joint()] * chain.hinge_axis();
        const glm::dvec3 rest = glm::normalize(chain.hinge_axis() - glm::dot(chain.hinge_axis(), axis) * axis);
        CHECK(glm::dot(glm::cross(rest, hinge), axis) == Approx(0.0).margin(1e-9));
        CHECK(glm::dot(rest, hinge) > 0.0);
      }
    }
  }
}

TEST_CASE("a swivel angle puts the middle joint in one place, with limits or without", "[limb]") {
  std::mt19937_64 random(42);
  for (Limb limb : all_limbs) {
    const LimbChain chain = chain_of(limb);
    const Skeleton& skeleton = chain.skeleton();
    int compared = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      LimbGoal goal;
      goal.frame = GoalFrame::chain_parent;
      goal.position = skeleton.rest_offsets()[chain.root_joint()] +
                      glm::dvec3(uniform(random, -1, 1), uniform(random, -1, 1), uniform(random, -1, 1)) * chain.max_reach();
      LimbOptions options;
      options.swivel.mode = SwivelMode::angle;
      options.swivel.angle = uniform(random, -pi, pi);
      Pose free_pose(skeleton);
      Pose limited_pose(skeleton);
      options.enforce_limits = false;
      const LimbSolution free = chain.solve(goal, options, free_pose);
      options.enforce_limits = true;
      const LimbSolution limited = chain.solve(goal, options, limited_pose);
      // Each reports the swivel its pose has.
      CHECK(free.swivel == Approx(chain.swivel(free_pose)).margin(1e-9));
      CHECK(limited.swivel == Approx(chain.swivel(limited_pose)).margin(1e-9));
      if (!free.reached || !limited.reached || limited.swivel != free.swivel || limited.hinge_angle != free.hinge_angle) continue;
      const glm::dvec3 free_middle = world_of(skeleton, free_pose).positions[chain.middle_joint()];
      const glm::dvec3 limited_middle = world_of(skeleton, limited_pose).positions[chain.middle_joint()];
      CHECK(glm::length(free_middle - limited_middle) < 1e-9 * skeleton.body_height());
      ++compared;
    }
    CHECK(compared > 200);
  }
}

TEST_CASE("an explicit swivel angle is kept when feasible and reported", "[limb]") {
  const LimbChain arm = chain_of(Limb::left_arm);
  const Skeleton& skeleton = arm.skeleton();
  LimbGoal goal;
  goal.position = skeleton.rest_centres()[arm.root_joint()] + glm::dvec3(0.3, -1.5, 1.2);
  LimbOptions options;
  options.enforce_limits = false;
  options.swivel.mode = SwivelMode::angle;
  for (double angle : {-2.0, -0.5, 0.0, 0.7, 3.0}) {
    options.swivel.angle = angle;
    Pose pose(skeleton);
    const LimbSolution solution = arm.solve(goal, options, pose);
    CHECK(solution.reached);
    CHECK(solution.swivel == Approx(angle).margin(1e-12));
  }
}

TEST_CASE("automatic swivel is the middle of the largest feasible arc", "[limb]") {
  const LimbChain arm = chain_of(Limb::left_arm);
  const Skeleton& skeleton = arm.skeleton();
  LimbGoal goal;
  goal.position = skeleton.rest_centres()[arm.root_joint()] + glm::dvec3(0.2, -1.2, 1.6);
  Pose pose(skeleton);
  LimbOptions options;
  options.report_feasible_arcs = true;
  const LimbSolution solution = arm.solve(goal, options, pose);
  REQUIRE(solution.reached);
  const SwivelArcs arcs = solution.feasible_arcs().value();
  REQUIRE(arcs.count >= 1);
  SwivelArc largest = arcs.arcs[0];
  for (std::size_t i = 1; i < arcs.count; ++i) {
    const SwivelArc& arc = arcs.arcs[i];
    if (arc.end - arc.start > largest.end - largest.start) largest = arc;
  }
  REQUIRE(largest.end - largest.start < 2 * pi);
  CHECK(std::remainder(solution.swivel - 0.5 * (largest.start + largest.end), 2 * pi) == Approx(0.0).margin(1e-9));
}

TEST_CASE("feasible swivel arcs are exactly where the limits hold", "[limb]") {
  // The arcs come in closed form; here every swivel on a fine circle is tried against them.
  const LimbChain arm = chain_of(Limb::left_arm);
  const Skeleton& skeleton = arm.skeleton();
  std::mt19937_64 random(9);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Pose target = random_limb_pose(arm, random);
    LimbGoal goal;
    goal.kind = GoalKind::position;
    goal.position = world_of(skeleton, target).positions[arm.end_joint()];
    Pose probe = target;
    LimbOptions reporting;
    reporting.report_feasible_arcs = true;
    const LimbSolution solution = arm.solve(goal, reporting, probe);
    const SwivelArcs arcs = solution.feasible_arcs().value();
    REQUIRE(arcs.count > 0);
    for (int i = 0; i < 720; ++i) {
      const double swivel = -pi + (i + 0.5) * (2 * pi / 720);
      bool inside = false;
      double margin = pi;
      for (std::size_t a = 0; a < arcs.count; ++a) {
        const SwivelArc& arc = arcs.arcs[a];
        const double from_start = std::remainder(swivel - arc.start, 2 * pi);
        const double lifted = from_start < 0 ? from_start + 2 * pi : from_start;
        inside = inside || lifted <= arc.end - arc.start;
        margin = std::min({margin, std::abs(std::remainder(swivel - arc.start, 2 * pi)),
                           std::abs(std::remainder(swivel - arc.end, 2 * pi))});
      }
      if (margin < 1e-6) continue;  // on a boundary
      LimbOptions options;
      options.enforce_limits = false;
      options.swivel.mode = SwivelMode::angle;
      options.swivel.angle = swivel;
      Pose pose = target;
      arm.solve(goal, options, pose);
      CHECK(limb_within_limits(arm, pose) == inside);
      // With limits enforced, a wanted swivel is kept exactly where it is inside an arc.
      options.enforce_limits = true;
      Pose enforced = target;
      const double kept = arm.solve(goal, options, enforced).swivel;
      CHECK((std::abs(std::remainder(kept - swivel, 2 * pi)) < 1e-12) == inside);
      ++checked;
    }
  }
  CHECK(checked > 20000);
}

TEST_CASE("a goal beyond reach gives the nearest reachable pose", "[limb]") {
  for (Limb limb : all_limbs) {
    const LimbChain chain = chain_of(limb);
    const Skeleton& skeleton = chain.skeleton();
    const glm::dvec3 root = skeleton.rest_centres()[chain.root_joint()];
    const glm::dvec3 direction = glm::normalize(glm::dvec3(0.2, -1.0, 0.5));
    LimbGoal goal;
    goal.position = root + 3.0 * chain.max_reach() * direction;
    Pose pose(skeleton);
    const LimbSolution solution = chain.solve(goal, LimbOptions{}, pose);
    CHECK(solution.status == LimbStatus::solved);
    CHECK_FALSE(solution.reached);
    const glm::dvec3 end = world_of(skeleton, pose).positions[chain.end_joint()];
    CHECK(glm::length(end - root) == Approx(chain.max_reach()).epsilon(1e-9));
    CHECK(glm::dot(glm::normalize(end - root), direction) > 1.0 - 1e-9);
    CHECK(solution.residual == Approx(2.0 * chain.max_reach()).epsilon(1e-9));
    CHECK(limb_within_limits(chain, pose));
  }
}

TEST_CASE("a goal too close to the root clamps to the shortest reach", "[limb]") {
  const LimbChain leg = chain_of(Limb::left_leg);
  const Skeleton& skeleton = leg.skeleton();
  const glm::dvec3 root = skeleton.rest_centres()[leg.root_joint()];
  for (double distance : {0.0, 0.5 * leg.min_reach()}) {
    LimbGoal goal;
    goal.position = root + glm::dvec3(0, -distance, 0);
    Pose pose(skeleton);
    const LimbSolution solution = leg.solve(goal, LimbOptions{}, pose);
    CHECK(solution.status == LimbStatus::solved);
    CHECK_FALSE(solution.reached);
    const glm::dvec3 end = world_of(skeleton, pose).positions[leg.end_joint()];
    CHECK(glm::length(end - root) == Approx(leg.min_reach()).epsilon(1e-9));
    CHECK(std::isfinite(solution.residual));
    CHECK(limb_within_limits(leg, pose));
  }
}

TEST_CASE("a goal the limits cannot meet is not reached and the pose stays within limits", "[limb]") {
  // Straight across the chest to the right: the left shoulder's z limit allows no swivel for it.
  const LimbChain arm = chain_of(Limb::left_arm);
  const Skeleton& skeleton = arm.skeleton();
  LimbGoal goal;
  goal.position = skeleton.rest_centres()[arm.root_joint()] + glm::dvec3(-2.0, 0.0, 0.0);
  Pose pose(skeleton);
  LimbOptions options;
  options.report_feasible_arcs = true;
  const LimbSolution solution = arm.solve(goal, options, pose);
  CHECK(solution.status == LimbStatus::solved);
  CHECK_FALSE(solution.reached);
  CHECK(solution.limits_met);
  CHECK(limb_within_limits(arm, pose));
  CHECK(solution.residual == Approx(glm::length(world_of(skeleton, pose).positions[arm.end_joint()] - goal.position)));
  // The arcs are those of the limb as it is, about its own root-to-end line: its swivel is on one.
  const SwivelArcs arcs = solution.feasible_arcs().value();
  REQUIRE(arcs.count >= 1);
  bool on_an_arc = false;
  for (const SwivelArc& arc : std::span(arcs.arcs).first(arcs.count)) {
    const double past_start = std::remainder(solution.swivel - arc.start, 2 * pi);
    on_an_arc |= (past_start >= -1e-9 ? past_start : past_start + 2 * pi) <= arc.end - arc.start + 1e-9;
  }
  CHECK(on_an_arc);
}

TEST_CASE("aim goals point the axis at the target", "[limb]") {
  std::mt19937_64 random(31);
  const LimbChain arm = chain_of(Limb::right_arm);
  const Skeleton& skeleton = arm.skeleton();
  for (int trial = 0; trial < 1000; ++trial) {
    const Pose target = random_limb_pose(arm, random);
    LimbGoal goal;
    goal.kind = GoalKind::aim;
    goal.position = world_of(skeleton, target).positions[arm.end_joint()];
    goal.aim_axis = glm::normalize(glm::dvec3(uniform(random, -1, 1), uniform(random, -1, 1), uniform(random, -1, 1)));
    goal.aim_target = goal.position + glm::dvec3(uniform(random, -5, 5), uniform(random, -5, 5), uniform(random, -5, 5));
    Pose pose = target;
    LimbOptions options;
    options.enforce_limits = false;
    const LimbSolution solution = arm.solve(goal, options, pose);
    REQUIRE(solution.reached);
    const WorldPose world = world_of(skeleton, pose);
    const glm::dvec3 axis = world.orientations[arm.end_joint()] * goal.aim_axis;
    const glm::dvec3 to_target = goal.aim_target - world.positions[arm.end_joint()];
    CHECK(std::atan2(glm::length(glm::cross(axis, to_target)), glm::dot(axis, to_target)) < 1e-9);
  }
}

TEST_CASE("goals in the chain's parent frame equal the same goals in world", "[limb]") {
  std::mt19937_64 random(5);
  const LimbChain arm = chain_of(Limb::left_arm);
  const Skeleton& skeleton = arm.skeleton();
  const Pose body = random_limb_pose(arm, random);
  const WorldPose world = world_of(skeleton, body);
  const int parent = skeleton.parents()[arm.root_joint()];
  LimbGoal in_world;
  in_world.position = world.positions[arm.root_joint()] + glm::dvec3(0.3, -1.0, 1.1);
  LimbGoal in_parent = in_world;
  in_parent.frame = GoalFrame::chain_parent;
  in_parent.position = glm::conjugate(world.orientations[parent]) * (in_world.position - world.positions[parent]);
  Pose a = body;
  Pose b = body;
  CHECK(arm.solve(in_world, LimbOptions{}, a).reached);
  CHECK(arm.solve(in_parent, LimbOptions{}, b).reached);
  for (int joint : {arm.root_joint(), arm.middle_joint(), arm.end_joint()}) {
    CHECK(glm::length(glm::dvec4(a.local_rotations[joint].x - b.local_rotations[joint].x,
                                 a.local_rotations[joint].y - b.local_rotations[joint].y,
                                 a.local_rotations[joint].z - b.local_rotations[joint].z,
                                 a.local_rotations[joint].w - b.local_rotations[joint].w)) < 1e-9);
  }
}

TEST_CASE("non-finite input is rejected and the pose is left alone", "[limb]") {
  const LimbChain arm = chain_of(Limb::left_arm);
  Pose pose(arm.skeleton());
  pose.local_rotations[arm.root_joint()] = rotation_from_euler({0.1, 0.2, 0.3});
  const Pose before = pose;
  LimbGoal goal;
  goal.position = glm::dvec3(0, NAN, 0);
  CHECK(arm.solve(goal, LimbOptions{}, pose).status == LimbStatus::invalid_goal);
  goal.position = glm::dvec3(0, 5, 1);
  goal.kind = GoalKind::pose;
  goal.orientation = glm::dquat(INFINITY, 0, 0, 0);
  CHECK(arm.solve(goal, LimbOptions{}, pose).status == LimbStatus::invalid_goal);
  goal.kind = GoalKind::position;
  LimbOptions options;
  options.weight = 1.5;
  CHECK(arm.solve(goal, options, pose).status == LimbStatus::invalid_goal);
  options = {};
  options.swivel.angle = NAN;
  CHECK(arm.solve(goal, options, pose).status == LimbStatus::invalid_goal);
  CHECK(pose.local_rotations == before.local_rotations);
}

TEST_CASE("soften eases the end toward full extension without a snap", "[limb]") {
  const LimbChain leg = chain_of(Limb::left_leg);
  const Skeleton& skeleton = leg.skeleton();
  const glm::dvec3 root = skeleton.rest_centres()[leg.root_joint()];
  const double softness = 0.2;
  LimbOptions options;
  options.soften = softness;
  double previous = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const double distance = 0.5 * leg.max_reach() + i * (leg.max_reach() / 200.0);  // to 2.5 x reach
    LimbGoal goal;
    goal.position = root + glm::dvec3(0, -distance, 0);
    Pose pose(skeleton);
    leg.solve(goal, options, pose);
    const double reached = glm::length(world_of(skeleton, pose).positions[leg.end_joint()] - root);
    if (distance <= leg.max_reach() - softness) CHECK(reached == Approx(distance).epsilon(1e-9));
    CHECK(reached <= leg.max_reach());
    if (distance <= leg.max_reach() + softness) CHECK(reached < leg.max_reach() - 1e-4);
    if (i > 0) CHECK(reached - previous <= leg.max_reach() / 200.0 + 1e-9);  // never faster than the goal
    if (i > 0) CHECK(reached >= previous - 1e-12);
    previous = reached;
  }
}

TEST_CASE("weight blends the solution with the input pose", "[limb]") {
  const LimbChain arm = chain_of(Limb::left_arm);
  const Skeleton& skeleton = arm.skeleton();
  LimbGoal goal;
  goal.position = skeleton.rest_centres()[arm.root_joint()] + glm::dvec3(0.3, -1.0, 1.1);
  LimbOptions options;
  options.weight = 0.0;
  Pose untouched(skeleton);
  arm.solve(goal, options, untouched);
  CHECK(untouched.local_rotations == Pose(skeleton).local_rotations);
  options.weight = 1.0;
  Pose full(skeleton);
  arm.solve(goal, options, full);
  options.weight = 0.5;
  Pose half(skeleton);
  const LimbSolution solution = arm.solve(goal, options, half);
  CHECK_FALSE(solution.reached);
  const int root = arm.root_joint();
  const double to_full = 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(half.local_rotations[root], full.local_rotations[root]))));
  const double to_rest = 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(half.local_rotations[root], glm::dquat(1, 0, 0, 0)))));
  CHECK(to_full == Approx(to_rest).epsilon(1e-9));
}

TEST_CASE("a batch solve equals one solve per goal, closest following the previous goal", "[limb]") {
  const LimbChain arm = chain_of(Limb::left_arm);
  const Skeleton& skeleton = arm.skeleton();
  std::mt19937_64 random(3);
  std::vector<LimbGoal> goals(64);
  for (auto& goal : goals) {
    goal.position = world_of(skeleton, random_limb_pose(arm, random)).positions[arm.end_joint()];
  }
  LimbOptions options;
  options.swivel.mode = SwivelMode::closest;
  const Pose input(skeleton);
  std::vector<LimbRotations> rotations(goals.size());
  std::vector<LimbSolution> solutions(goals.size());
  REQUIRE(arm.solve_batch(goals, options, input, rotations, solutions));
  for (std::size_t i = 0; i < goals.size(); ++i) {
    Pose pose = input;
    const LimbSolution one = arm.solve(goals[i], options, pose);
    CHECK(one.swivel == solutions[i].swivel);
    CHECK(pose.local_rotations[arm.root_joint()] == rotations[i].root);
    options.swivel.angle = one.swivel;
  }
  CHECK_FALSE(arm.solve_batch(goals, options, input, std::span(rotations).first(3), solutions));
}

TEST_CASE("feasible arcs are reported only when asked for", "[limb]") {
  const LimbChain arm = chain_of(Limb::left_arm);
  LimbGoal goal;
  goal.position = arm.skeleton().rest_centres()[arm.root_joint()] + glm::dvec3(0.3, -1.5, 1.2);
  Pose pose(arm.skeleton());
  LimbOptions options;
  options.swivel.mode = SwivelMode::closest;
  CHECK_FALSE(arm.solve(goal, options, pose).feasible_arcs().has_value());
  options.report_feasible_arcs = true;
  const auto arcs = arm.solve(goal, options, pose).feasible_arcs();
  REQUIRE(arcs.has_value());
  CHECK(arcs->count >= 1);
}

namespace {

RawJoint raw_joint(std::string name, glm::dvec3 centre, std::vector<RawJoint> children = {}) {
  RawJoint joint;
  joint.name = std::move(name);
  joint.centre = centre;
  joint.children = std::move(children);
  return joint;
}

// A humanoid without limits, 1.5 tall: legs whose knees rest `knee_bend` radians off straight about
// `knee_axis` (knee to ankle turned from straight down, the right leg mirrored), a left arm hanging
// straight and a right arm held out level to the side.
SharedSkeleton straight_limbed(double knee_bend = 0.0, glm::dvec3 knee_axis = glm::dvec3(1.0, 0.0, 0.0)) {
  const auto leg = [&](const std::string& side, double x) {
    const double mirror = x > 0.0 ? 1.0 : -1.0;
    const glm::dvec3 axis = glm::normalize(glm::dvec3(knee_axis.x, mirror * knee_axis.y, mirror * knee_axis.z));
    const glm::dvec3 shank = glm::angleAxis(knee_bend, axis) * glm::dvec3(0.0, -0.45, 0.0);
    const glm::dvec3 knee(x, 0.55, 0.0);
    return raw_joint(side + "hip", {x, 1.0, 0.0}, {raw_joint(side + "knee", knee, {raw_joint(side + "ankle", knee + shank)})});
  };
  RawHumanoid raw;
  raw.name = "Straight";
  raw.roots.push_back(raw_joint(
      "HumanoidRoot", {0.0, 1.0, 0.0},
      {leg("l_", 0.1), leg("r_", -0.1),
       raw_joint("vl5", {0.0, 1.1, 0.0},
                 {raw_joint("l_shoulder", {0.2, 1.45, 0.0}, {raw_joint("l_elbow", {0.2, 1.15, 0.0}, {raw_joint("l_wrist", {0.2, 0.9, 0.0})})}),
                  raw_joint("r_shoulder", {-0.2, 1.45, 0.0},
                            {raw_joint("r_elbow", {-0.5, 1.45, 0.0}, {raw_joint("r_wrist", {-0.75, 1.45, 0.0})})}),
                  raw_joint("skullbase", {0.0, 1.5, 0.0})})}));
  auto built = Skeleton::build(raw);
  REQUIRE(built.ok());
  return std::make_shared<const Skeleton>(std::move(built).value());
}

LimbChain chain_of(const SharedSkeleton& skeleton, Limb limb) {
  auto chain = LimbChain::build(skeleton, limb);
  REQUIRE(chain.ok());
  return std::move(chain).value();
}

glm::dvec3 rest_bend_axis(const LimbChain& chain) {
  const Skeleton& skeleton = chain.skeleton();
  return glm::normalize(glm::cross(skeleton.rest_offsets()[chain.middle_joint()], skeleton.rest_offsets()[chain.end_joint()]));
}

// The limb solved, without limits, to a goal `fraction` of its reach from its root along `direction`,
// at swivel 0: where its middle joint stands off the root-to-end line.
glm::dvec3 bent_side(const LimbChain& chain, const glm::dvec3& direction, double fraction, LimbSolution& solution) {
  const Skeleton& skeleton = chain.skeleton();
  LimbGoal goal;
  goal.position = skeleton.rest_centres()[chain.root_joint()] + fraction * chain.max_reach() * glm::normalize(direction);
  LimbOptions options;
  options.enforce_limits = false;
  options.swivel.mode = SwivelMode::angle;
  Pose pose(skeleton);
  solution = chain.solve(goal, options, pose);
  return middle_side(chain, world_of(skeleton, pose));
}

}  // namespace

TEST_CASE("a limb straight at rest hinges about the lateral axis: a knee flexes back, an elbow forward", "[limb]") {
  // Knees 0.9 degrees hyperextended and 0.8 knock-kneed, as JinLOA1's: a rest bend axis 41 degrees
  // off the lateral axis.
  const glm::dvec3 jin_knee = glm::normalize(glm::dvec3(-0.9, 0.0, 0.8));
  const SharedSkeleton skeleton = straight_limbed(std::hypot(0.9, 0.8) * pi / 180.0, jin_knee);
  for (Limb limb : {Limb::left_leg, Limb::right_leg}) {
    const LimbChain leg = chain_of(skeleton, limb);
    INFO("leg " << static_cast<int>(limb));
    CHECK(std::abs(rest_bend_axis(leg).x) < 0.8);
    CHECK(leg.hinge_axis().x > 0.9999);  // the shank turns back about +x
    CHECK(glm::dot(leg.hinge_axis(), glm::normalize(leg.skeleton().rest_offsets()[leg.middle_joint()] +
                                                    leg.skeleton().rest_offsets()[leg.end_joint()])) == Approx(0.0).margin(1e-12));
    LimbSolution solution;
    CHECK(bent_side(leg, {0.0, -1.0, 0.0}, 0.7, solution).z > 0.99);  // the knee forward, the shank back
    CHECK(solution.reached);
    CHECK(solution.hinge_angle > 0.5);  // flexion is the positive turn from full extension
  }
  // The hanging left arm turns its forearm forward about -x; the right arm held out level (along -x)
  // turns it forward about +y. Either way the elbow goes back.
  const LimbChain hanging = chain_of(skeleton, Limb::left_arm);
  const LimbChain level = chain_of(skeleton, Limb::right_arm);
  CHECK(glm::length(hanging.hinge_axis() - glm::dvec3(-1.0, 0.0, 0.0)) < 1e-12);
  CHECK(glm::length(level.hinge_axis() - glm::dvec3(0.0, 1.0, 0.0)) < 1e-12);
  LimbSolution solution;
  CHECK(bent_side(hanging, {0.0, -1.0, 0.0}, 0.6, solution).z < -0.99);
  CHECK(solution.hinge_angle > 0.5);
  CHECK(bent_side(level, {-1.0, 0.0, 0.0}, 0.6, solution).z < -0.99);
  CHECK(solution.hinge_angle > 0.5);
}

TEST_CASE("the rest bend is the hinge from straight_rest_bend on; the Little's are its rest bends", "[limb]") {
  const glm::dvec3 diagonal = glm::normalize(glm::dvec3(1.0, 0.0, 1.0));
  const double degree = pi / 180.0;
  const LimbChain bent = chain_of(straight_limbed(straight_rest_bend + 1.0 * degree, diagonal), Limb::left_leg);
  CHECK(glm::length(bent.hinge_axis() - rest_bend_axis(bent)) < 1e-12);
  CHECK(bent.hinge_axis().z == Approx(diagonal.z).margin(1e-9));
  const LimbChain nearly = chain_of(straight_limbed(straight_rest_bend - 1.0 * degree, diagonal), Limb::left_leg);
  // Across the limb's rest direction (root to end) and the forward axis: +x as nearly as the leg's
  // lean to the side lets it.
  const glm::dvec3 rest_direction = nearly.skeleton().rest_offsets()[nearly.middle_joint()] + nearly.skeleton().rest_offsets()[nearly.end_joint()];
  CHECK(nearly.hinge_axis().z == 0.0);
  CHECK(glm::dot(nearly.hinge_axis(), rest_direction) == Approx(0.0).margin(1e-15));
  CHECK(nearly.hinge_axis().x > 0.999);
  // An exactly straight limb with one limited axis turns about that axis (the walk tests' LongLegs).
  RawHumanoid raw = straight_limbed()->to_raw();
  raw.roots[0].children[0].children[0].limits[Axis::z] = AngleRange{-2.0, 0.0};
  const LimbChain limited = chain_of(std::make_shared<const Skeleton>(Skeleton::build(raw).value()), Limb::left_leg);
  CHECK(limited.hinge_axis() == glm::dvec3(0.0, 0.0, 1.0));
  // The Little's limbs all bend 7 degrees or more at rest: their hinges, which humanoid.describe
  // reports, are their rest bend axes.
  for (Limb limb : all_limbs) {
    const LimbChain chain = chain_of(limb);
    INFO("limb " << static_cast<int>(limb));
    CHECK(glm::length(chain.hinge_axis() - rest_bend_axis(chain)) < 1e-15);
  }
}

TEST_CASE("a pole swivel bends a limb without limits one way, continuously, through full extension and beyond", "[limb]") {
  // Knees straight at rest, and JinLOA1's, whose hinge axis is not square to thigh and shank.
  const double degree = pi / 180.0;
  for (const SharedSkeleton& skeleton : {straight_limbed(), straight_limbed(1.2 * degree, glm::normalize(glm::dvec3(-0.9, 0.0, 0.8)))}) {
    for (Limb limb : {Limb::left_leg, Limb::right_leg}) {
      const LimbChain leg = chain_of(skeleton, limb);
      INFO("knee rest bend " << std::acos(glm::dot(glm::normalize(skeleton->rest_offsets()[leg.middle_joint()]),
                                                   glm::normalize(skeleton->rest_offsets()[leg.end_joint()]))) << ", leg "
                             << static_cast<int>(limb));
      const glm::dvec3 hip = skeleton->rest_centres()[leg.root_joint()];
      LimbOptions options;
      options.swivel.mode = SwivelMode::pole;
      Pose pose(*skeleton);
      glm::dquat previous_root(1.0, 0.0, 0.0, 0.0);
      double largest_turn = 0.0;
      double least_hinge = pi;
      int bent = 0;
      // The ankle goal sweeps, a little ahead and to the side, from 70% of the leg's reach to 120% and
      // back, the walk's pole far ahead of it.
      for (int step = 0; step <= 2000; ++step) {
        const double fraction = 0.7 + 0.5 * std::sin(pi * step / 2000.0);
        LimbGoal goal;
        goal.position = hip + fraction * leg.max_reach() * glm::normalize(glm::dvec3(0.05, -1.0, 0.15));
        options.swivel.pole = goal.position + glm::dvec3(0.0, 1.5, 15.0);
        least_hinge = std::min(least_hinge, leg.solve(goal, options, pose).hinge_angle);
        const glm::dquat& root = pose.local_rotations[leg.root_joint()];
        if (step > 0) largest_turn = std::max(largest_turn, 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(root, previous_root)))));
        previous_root = root;
        if (fraction < 0.99) {  // bent: the knee forward, on the pole's side
          CHECK(middle_side(leg, world_of(*skeleton, pose)).z > 0.98);
          ++bent;
        }
      }
      CHECK(bent > 500);
      // Radians between goals at most 0.0008 of the reach apart: the hip turns by about half what the
      // knee does as it straightens, and never flips about the leg.
      CHECK(largest_turn < 0.05);
      CHECK(least_hinge > -0.03);  // never hyperextended beyond the rest pose's 1.2 degrees
    }
  }
}
