// Goals no in-limit pose reaches: the solver's answer against a dense search of the limb's joint space.

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/raw_humanoid.h"
#include "strider/motion/skeleton.h"
#include "../sanitized.h"

using namespace strider::motion;

namespace {

constexpr double pi = std::numbers::pi;

double uniform(std::mt19937_64& random, double lower, double upper) {
  return std::uniform_real_distribution<double>(lower, upper)(random);
}

// The limb's joint space as the search walks it: the root's Euler angles within its limits (y on
// joint_limits.h's branch) and the hinge angle within the middle joint's, found by within_limits.
struct JointSpace {
  std::array<double, 4> lower{};
  std::array<double, 4> upper{};
  glm::dvec3 upper_segment{0.0};
  glm::dvec3 lower_segment{0.0};
  glm::dvec3 hinge_axis{0.0};

  explicit JointSpace(const LimbChain& chain) {
    const Skeleton& skeleton = chain.skeleton();
    const JointLimits& root = skeleton.limits()[chain.root_joint()];
    for (int axis = 0; axis < 3; ++axis) {
      const double reach = axis == 1 ? pi / 2 : pi;
      lower[axis] = root.per_axis[axis] ? std::max(root.per_axis[axis]->lower, -reach) : -reach;
      upper[axis] = root.per_axis[axis] ? std::min(root.per_axis[axis]->upper, reach) : reach;
    }
    upper_segment = skeleton.rest_offsets()[chain.middle_joint()];
    lower_segment = skeleton.rest_offsets()[chain.end_joint()];
    hinge_axis = chain.hinge_axis();
    // The Little's knees and elbows allow one interval of hinge angles; its ends to 1e-12 rad.
    const JointLimits& middle = skeleton.limits()[chain.middle_joint()];
    const auto allowed = [&](double angle) { return within_limits(middle, glm::angleAxis(angle, hinge_axis), 0.0); };
    double first = 10.0;
    double last = -10.0;
    for (int i = 0; i <= 3600; ++i) {
      const double angle = -pi + 2 * pi * i / 3600;
      if (allowed(angle)) first = std::min(first, angle), last = std::max(last, angle);
    }
    REQUIRE(first < last);
    lower[3] = end_of_range(allowed, first, first - 2 * pi / 3600);
    upper[3] = end_of_range(allowed, last, last + 2 * pi / 3600);
  }

  template <class Allowed>
  static double end_of_range(const Allowed& allowed, double inside, double outside) {
    for (int step = 0; step < 60; ++step) {
      const double middle = 0.5 * (inside + outside);
      (allowed(middle) ? inside : outside) = middle;
    }
    return inside;
  }

  // The end joint's centre from the root's, in the root's parent frame.
  glm::dvec3 end(const std::array<double, 4>& q) const {
    const glm::dmat3 root = glm::mat3_cast(rotation_from_euler({q[0], q[1], q[2]}));
    return root * (upper_segment + glm::angleAxis(q[3], hinge_axis) * lower_segment);
  }
};

double square_miss(const JointSpace& space, const std::array<double, 4>& q, const glm::dvec3& goal) {
  const glm::dvec3 miss = space.end(q) - goal;
  return glm::dot(miss, miss);
}

// Moves one coordinate to its best value within its range: along one angle the squared distance is
// a + b cos + c sin, read from three angles.
double best_along(const JointSpace& space, std::array<double, 4>& q, int k, const glm::dvec3& goal) {
  const double kept = q[k];
  const auto at = [&](double angle) {
    q[k] = angle;
    return square_miss(space, q, goal);
  };
  const double zero = at(0.0);
  const double quarter = at(pi / 2);
  const double half = at(pi);
  const double a = 0.5 * (zero + half);
  const double b = 0.5 * (zero - half);
  const double c = quarter - a;
  const auto value = [&](double angle) { return a + b * std::cos(angle) + c * std::sin(angle); };
  double best = kept;
  std::array<double, 7> tried = {kept, space.lower[k], space.upper[k]};
  const double lowest = std::atan2(-c, -b);
  for (int turn = -2; turn <= 2; ++turn) tried[static_cast<std::size_t>(turn + 4)] = lowest + 2 * pi * turn;
  for (double angle : tried) {
    if (angle >= space.lower[k] && angle <= space.upper[k] && value(angle) < value(best)) best = angle;
  }
  q[k] = best;
  return square_miss(space, q, goal);
}

// The least distance from the end to the goal over the joint space: a grid of 10 x 10 x 10 root
// angles by 11 hinge angles, each of the 8 best grid points then improved one coordinate at a time.
double dense_search(const JointSpace& space, const glm::dvec3& goal) {
  static std::vector<std::pair<double, std::array<double, 4>>> points;  // kept, so as not to allocate per goal
  points.clear();
  constexpr int root_steps = 10;
  constexpr int hinge_steps = 11;
  const auto grid = [&](int k, int i, int steps) {
    return space.lower[k] + (space.upper[k] - space.lower[k]) * i / (steps - 1);
  };
  std::vector<glm::dvec3> ends(hinge_steps);
  for (int m = 0; m < hinge_steps; ++m) {
    ends[m] = space.upper_segment + glm::angleAxis(grid(3, m, hinge_steps), space.hinge_axis) * space.lower_segment;
  }
  for (int i = 0; i < root_steps; ++i) {
    for (int j = 0; j < root_steps; ++j) {
      for (int k = 0; k < root_steps; ++k) {
        const std::array<double, 3> euler = {grid(0, i, root_steps), grid(1, j, root_steps), grid(2, k, root_steps)};
        const glm::dmat3 root = glm::mat3_cast(rotation_from_euler({euler[0], euler[1], euler[2]}));
        for (int m = 0; m < hinge_steps; ++m) {
          const glm::dvec3 miss = root * ends[m] - goal;
          points.push_back({glm::dot(miss, miss), {euler[0], euler[1], euler[2], grid(3, m, hinge_steps)}});
        }
      }
    }
  }
  constexpr std::size_t starts = 8;
  std::partial_sort(points.begin(), points.begin() + starts, points.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  double best = points[0].first;
  for (std::size_t s = 0; s < starts; ++s) {
    std::array<double, 4> q = points[s].second;
    double value = points[s].first;
    for (int sweep = 0; sweep < 500; ++sweep) {
      const double before = value;
      for (int k = 0; k < 4; ++k) value = best_along(space, q, k, goal);
      if (before - value < 1e-16) break;
    }
    best = std::min(best, value);
  }
  return std::sqrt(best);
}

bool limb_within_limits(const LimbChain& chain, const Pose& pose) {
  const Skeleton& skeleton = chain.skeleton();
  for (int joint : {chain.root_joint(), chain.middle_joint(), chain.end_joint()}) {
    if (!within_limits(skeleton.limits()[joint], pose.local_rotations[joint])) return false;
  }
  return true;
}

glm::dvec3 end_in_world(const LimbChain& chain, const Pose& pose) {
  WorldPose world(chain.skeleton());
  forward_kinematics(chain.skeleton(), pose, world);
  return world.positions[chain.end_joint()];
}

enum class Unreachable { beyond_reach, inside_minimum_reach, where_limits_bind };

// A goal from the root's rest centre in a random direction: beyond the longest reach, inside the
// shortest, or between them, where it is unreachable only when the limits keep the limb from it.
glm::dvec3 goal_of(Unreachable kind, const LimbChain& chain, std::mt19937_64& random) {
  const glm::dvec3 direction =
      glm::normalize(glm::dvec3(uniform(random, -1, 1), uniform(random, -1, 1), uniform(random, -1, 1)));
  double distance = 0.0;
  switch (kind) {
    case Unreachable::beyond_reach: distance = uniform(random, 1.0, 2.0) * chain.max_reach(); break;
    case Unreachable::inside_minimum_reach: distance = uniform(random, 0.0, 1.0) * chain.min_reach(); break;
    case Unreachable::where_limits_bind: distance = uniform(random, chain.min_reach(), chain.max_reach()); break;
  }
  return chain.skeleton().rest_centres()[chain.root_joint()] + distance * direction;
}

// An arm whose shoulder is limited on some Euler axes only, and whose elbow bends on x.
SharedSkeleton partly_limited_arm(const JointLimits& shoulder) {
  RawJoint wrist;
  wrist.name = "l_wrist";
  wrist.centre = {0.3, 3.0, 0.1};
  RawJoint elbow;
  elbow.name = "l_elbow";
  elbow.centre = {0.3, 4.0, -0.1};
  elbow.limits[Axis::x] = AngleRange{0.0, 2.6};
  elbow.children.push_back(wrist);
  RawJoint joint;
  joint.name = "l_shoulder";
  joint.centre = {0.3, 5.0, 0.0};
  joint.limits = shoulder;
  joint.children.push_back(elbow);
  RawJoint root;
  root.name = "HumanoidRoot";
  root.centre = {0.0, 3.0, 0.0};
  root.children.push_back(joint);
  RawHumanoid raw;
  raw.name = "PartlyLimited";
  raw.roots.push_back(root);
  return std::make_shared<const Skeleton>(Skeleton::build(raw).value());
}

}  // namespace

TEST_CASE("an unreachable goal gets the in-limit pose nearest it, as a dense search finds", "[limb][unreachable]") {
  constexpr int goals_per_kind = strider::testing::sanitized ? 50 : 350;  // the search takes minutes sanitized
  const double height = little_humanoid()->body_height();
  std::mt19937_64 random(12);
  for (Limb limb : {Limb::left_arm, Limb::right_arm, Limb::left_leg, Limb::right_leg}) {
    const LimbChain chain = LimbChain::build(little_humanoid(), limb).value();
    const Skeleton& skeleton = chain.skeleton();
    const JointSpace space(chain);
    const glm::dvec3 root = skeleton.rest_centres()[chain.root_joint()];
    const glm::dvec3 rest_end = skeleton.rest_centres()[chain.end_joint()];
    int farther = 0;
    for (Unreachable kind : {Unreachable::beyond_reach, Unreachable::inside_minimum_reach, Unreachable::where_limits_bind}) {
      for (int found = 0; found < goals_per_kind;) {
        LimbGoal goal;
        goal.position = goal_of(kind, chain, random);
        LimbOptions options;
        options.report_feasible_arcs = true;
        Pose pose(skeleton);
        const LimbSolution solution = chain.solve(goal, options, pose);
        if (solution.reached) continue;
        ++found;
        INFO("limb " << static_cast<int>(limb) << " kind " << static_cast<int>(kind) << " goal " << goal.position.x << " "
                     << goal.position.y << " " << goal.position.z);
        const double residual = glm::length(end_in_world(chain, pose) - goal.position);
        CHECK(solution.residual == Approx(residual).margin(1e-12 * height));
        CHECK(solution.limits_met);
        CHECK(limb_within_limits(chain, pose));
        // Never farther than the search's best, nor than the nearest pose on the way to the goal.
        const double searched = dense_search(space, goal.position - root);
        if (residual > searched + 1e-6 * height) ++farther;
        CHECK(residual <= searched + 1e-6 * height);
        double on_the_way = glm::length(rest_end - goal.position);
        for (int step = 1; step <= 20; ++step) {
          LimbGoal nearer = goal;
          nearer.position = rest_end + (goal.position - rest_end) * (step / 20.0);
          Pose nearer_pose(skeleton);
          if (chain.solve(nearer, LimbOptions{}, nearer_pose).reached) {
            on_the_way = std::min(on_the_way, glm::length(end_in_world(chain, nearer_pose) - goal.position));
          }
        }
        CHECK(residual <= on_the_way + 1e-9 * height);
        // The swivel and the arcs describe the pose given: it is on one of its own arcs.
        CHECK(solution.swivel == Approx(chain.swivel(pose)).margin(1e-9));
        const SwivelArcs arcs = solution.feasible_arcs().value();
        bool on_an_arc = false;
        for (const SwivelArc& arc : std::span(arcs.arcs).first(arcs.count)) {
          const double past_start = std::remainder(solution.swivel - arc.start, 2 * pi);
          on_an_arc |= (past_start >= -1e-9 ? past_start : past_start + 2 * pi) <= arc.end - arc.start + 1e-9;
        }
        CHECK(on_an_arc);
      }
    }
    CHECK(farther == 0);
  }
}

TEST_CASE("an unreachable pose or aim goal is answered at the nearest position, its orientation met", "[limb][unreachable]") {
  // The Little's wrists and ankles are free, so the end can take any orientation wherever it is.
  std::mt19937_64 random(13);
  for (Limb limb : {Limb::left_arm, Limb::right_leg}) {
    const LimbChain chain = LimbChain::build(little_humanoid(), limb).value();
    const Skeleton& skeleton = chain.skeleton();
    for (int trial = 0; trial < 300; ++trial) {
      const glm::dvec3 at = goal_of(Unreachable::where_limits_bind, chain, random);
      LimbGoal position;
      position.position = at;
      Pose position_pose(skeleton);
      const LimbSolution nearest = chain.solve(position, LimbOptions{}, position_pose);
      if (nearest.reached) continue;
      LimbGoal pose_goal = position;
      pose_goal.kind = GoalKind::pose;
      pose_goal.orientation = rotation_from_euler({uniform(random, -pi, pi), uniform(random, -1.5, 1.5), uniform(random, -pi, pi)});
      LimbGoal aim_goal = position;
      aim_goal.kind = GoalKind::aim;
      aim_goal.aim_axis = {0.0, 0.0, 1.0};
      aim_goal.aim_target = at + glm::dvec3(uniform(random, -3, 3), uniform(random, -3, 3), uniform(random, -3, 3));
      for (const LimbGoal& goal : {pose_goal, aim_goal}) {
        Pose pose(skeleton);
        const LimbSolution solution = chain.solve(goal, LimbOptions{}, pose);
        CHECK_FALSE(solution.reached);
        CHECK(solution.residual == Approx(nearest.residual).margin(1e-12));
        CHECK(solution.orientation_residual < 1e-9);
        CHECK(limb_within_limits(chain, pose));
      }
    }
  }
}

TEST_CASE("a root limited on some axes only, the others free, gets the nearest pose too", "[limb][unreachable]") {
  JointLimits x_only;
  x_only[Axis::x] = AngleRange{-0.5, 1.0};
  JointLimits z_and_y;
  z_and_y[Axis::y] = AngleRange{-0.4, 0.6};
  z_and_y[Axis::z] = AngleRange{-2.0, 0.3};
  std::mt19937_64 random(14);
  for (const JointLimits& shoulder : {x_only, z_and_y}) {
    const SharedSkeleton skeleton = partly_limited_arm(shoulder);
    const LimbChain chain = LimbChain::build(skeleton, Limb::left_arm).value();
    const JointSpace space(chain);
    const glm::dvec3 root = skeleton->rest_centres()[chain.root_joint()];
    int goals = 0;
    while (goals < 200) {
      LimbGoal goal;
      goal.position = goal_of(goals % 2 == 0 ? Unreachable::where_limits_bind : Unreachable::beyond_reach, chain, random);
      Pose pose(*skeleton);
      const LimbSolution solution = chain.solve(goal, LimbOptions{}, pose);
      if (solution.reached) continue;
      ++goals;
      INFO("goal " << goal.position.x << " " << goal.position.y << " " << goal.position.z);
      CHECK(limb_within_limits(chain, pose));
      CHECK(solution.residual <= dense_search(space, goal.position - root) + 1e-6 * skeleton->body_height());
    }
  }
}
