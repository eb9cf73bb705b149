// Cross-checks of the analytical limb solver (limb_ik.h) against Orocos KDL, with the Little
// humanoid's left arm as a 7-joint KDL chain based in the shoulder's parent frame.

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/joint_limits.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"

#include "kdl_arm.h"  // bench/

namespace {

namespace motion = strider::motion;
using strider::bench::kdl_arm;
using strider::bench::kdl_vector;
constexpr double pi = std::numbers::pi;

motion::LimbChain left_arm() {
  return motion::LimbChain::build(motion::little_humanoid(), motion::Limb::left_arm).value();
}

glm::dvec3 glm_vector(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

glm::dquat glm_rotation(const KDL::Rotation& rotation) {
  glm::dquat q;
  rotation.GetQuaternion(q.x, q.y, q.z, q.w);
  return q;
}

double uniform(std::mt19937& random, double lower, double upper) {
  return std::uniform_real_distribution<double>(lower, upper)(random);
}

glm::dvec3 random_direction(std::mt19937& random) {
  std::normal_distribution<double> normal;
  return glm::normalize(glm::dvec3(normal(random), normal(random), normal(random)));
}

glm::dquat random_rotation(std::mt19937& random) {
  std::normal_distribution<double> normal;
  return glm::normalize(glm::dquat(normal(random), normal(random), normal(random), normal(random)));
}

double angle_between(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat difference = glm::conjugate(a) * b;
  return 2.0 * std::atan2(glm::length(glm::dvec3(difference.x, difference.y, difference.z)), std::abs(difference.w));
}

// The body moved and its spine and shoulder girdle turned, so that the chain parent's frame is not world.
motion::Pose leaning_body(const motion::LimbChain& chain, std::mt19937& random) {
  const motion::Skeleton& skeleton = chain.skeleton();
  motion::Pose body(skeleton);
  body.root_translation = {0.3, -0.2, 0.5};
  for (int joint = skeleton.parents()[chain.root_joint()]; joint != motion::no_parent;
       joint = skeleton.parents()[joint]) {
    body.local_rotations[joint] = motion::rotation_from_euler(
        {uniform(random, -0.3, 0.3), uniform(random, -0.3, 0.3), uniform(random, -0.3, 0.3)});
  }
  return body;
}

// A goal of any kind in the chain parent's frame, some beyond reach, solved with or without limits
// and any swivel mode.
struct Problem {
  motion::LimbGoal goal;
  motion::LimbOptions options;
};

Problem random_problem(const motion::LimbChain& chain, std::mt19937& random) {
  const glm::dvec3 shoulder = chain.skeleton().rest_offsets()[chain.root_joint()];
  const glm::dvec3 position = shoulder + random_direction(random) * uniform(random, 0.0, 1.2 * chain.max_reach());
  Problem problem;
  problem.goal.kind = std::array{motion::GoalKind::position, motion::GoalKind::pose, motion::GoalKind::aim}[random() % 3];
  problem.goal.frame = motion::GoalFrame::chain_parent;
  problem.goal.position = position;
  problem.goal.orientation = random_rotation(random);
  problem.goal.aim_axis = random_direction(random);
  problem.goal.aim_target = position + random_direction(random);
  problem.options.enforce_limits = random() % 2 == 0;
  problem.options.swivel.mode =
      std::array{motion::SwivelMode::angle, motion::SwivelMode::automatic, motion::SwivelMode::closest}[random() % 3];
  problem.options.swivel.angle = uniform(random, -pi, pi);
  return problem;
}

// KDL's joint angles for the limb's rotations in `pose`: the shoulder's and wrist's Euler angles and
// the hinge angle.
KDL::JntArray kdl_angles(const motion::LimbChain& chain, const motion::Pose& pose, double hinge_angle) {
  const glm::dvec3 shoulder = motion::euler_from_rotation(pose.local_rotations[chain.root_joint()]);
  const glm::dvec3 wrist = motion::euler_from_rotation(pose.local_rotations[chain.end_joint()]);
  KDL::JntArray angles(7);
  for (int axis = 0; axis < 3; ++axis) {
    angles(axis) = shoulder[axis];
    angles(4 + axis) = wrist[axis];
  }
  angles(3) = hinge_angle;
  return angles;
}

struct WristFrame {
  glm::dvec3 position{0.0};
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};
};

// Our forward kinematics of `pose`, the wrist's frame taken into the chain parent's.
WristFrame our_wrist(const motion::LimbChain& chain, const motion::Pose& pose) {
  const motion::Skeleton& skeleton = chain.skeleton();
  motion::WorldPose world(skeleton);
  motion::forward_kinematics(skeleton, pose, world);
  const int parent = skeleton.parents()[chain.root_joint()];
  const glm::dquat to_parent = glm::conjugate(world.orientations[parent]);
  return {to_parent * (world.positions[chain.end_joint()] - world.positions[parent]),
          to_parent * world.orientations[chain.end_joint()]};
}

// The shell of wrist distances from the shoulder the arm reaches with a free hinge: the hinge turns
// the forearm's part across its axis around the upper arm's; the parts along it add up.
struct ReachShell {
  double inner = 0.0;
  double outer = 0.0;
};

ReachShell free_reach_shell(const motion::LimbChain& chain) {
  const auto offsets = chain.skeleton().rest_offsets();
  const glm::dvec3 upper = offsets[chain.middle_joint()];
  const glm::dvec3 lower = offsets[chain.end_joint()];
  const glm::dvec3& axis = chain.hinge_axis();
  const double along = glm::dot(upper, axis) + glm::dot(lower, axis);
  const double upper_across = glm::length(upper - glm::dot(upper, axis) * axis);
  const double lower_across = glm::length(lower - glm::dot(lower, axis) * axis);
  return {std::hypot(along, upper_across - lower_across), std::hypot(along, upper_across + lower_across)};
}

// A wrist distance inside the inner shell, within the shell or beyond it, at least `margin` from
// either boundary.
double random_distance(const ReachShell& shell, double margin, std::mt19937& random) {
  switch (random() % 3) {
    case 0: return uniform(random, 0.0, shell.inner - margin);
    case 1: return uniform(random, shell.inner + margin, shell.outer - margin);
    default: return uniform(random, shell.outer + margin, 1.5 * shell.outer);
  }
}

// Whether KDL's LMA, weighing position only, brings the wrist to `goal` from zero angles or from any
// of a few random restarts.
bool kdl_reaches(const KDL::Chain& arm, const KDL::Vector& goal, double tolerance, std::mt19937& random) {
  constexpr int restarts = 4;
  Eigen::Matrix<double, 6, 1> position_only;
  position_only << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0;
  KDL::ChainIkSolverPos_LMA solver(arm, position_only);
  KDL::ChainFkSolverPos_recursive fk(arm);
  KDL::JntArray seed(arm.getNrOfJoints());
  KDL::JntArray angles(arm.getNrOfJoints());
  KDL::Frame wrist;
  for (int attempt = 0; attempt <= restarts; ++attempt) {
    const int status = solver.CartToJnt(seed, KDL::Frame(goal), angles);
    fk.JntToCart(angles, wrist);
    if (status >= 0 && (wrist.p - goal).Norm() < tolerance) return true;
    for (unsigned joint = 0; joint < seed.rows(); ++joint) seed(joint) = uniform(random, -pi, pi);
  }
  return false;
}

}  // namespace

TEST_CASE("our forward kinematics of limb solutions agrees with KDL's of the same joint angles") {
  const motion::LimbChain chain = left_arm();
  const KDL::Chain arm = kdl_arm(chain);
  KDL::ChainFkSolverPos_recursive kdl_fk(arm);
  std::mt19937 random(7001);
  motion::Pose pose = leaning_body(chain, random);
  const double scale = glm::length(chain.skeleton().rest_offsets()[chain.root_joint()]) + chain.max_reach();

  for (int trial = 0; trial < 2000; ++trial) {
    const Problem problem = random_problem(chain, random);
    pose.local_rotations[chain.end_joint()] = random_rotation(random);
    const motion::LimbSolution solution = chain.solve(problem.goal, problem.options, pose);
    REQUIRE(solution.status == motion::LimbStatus::solved);

    KDL::Frame kdl_wrist;
    REQUIRE(kdl_fk.JntToCart(kdl_angles(chain, pose, solution.hinge_angle), kdl_wrist) >= 0);
    const WristFrame ours = our_wrist(chain, pose);
    INFO("trial " << trial);
    CHECK(glm::length(ours.position - glm_vector(kdl_wrist.p)) <= 1e-12 * scale);
    CHECK(angle_between(ours.orientation, glm_rotation(kdl_wrist.M)) <= 1e-12);
  }
}

TEST_CASE("our solver and KDL's LMA agree on which position goals the arm reaches without limits") {
  const motion::LimbChain chain = left_arm();
  const KDL::Chain arm = kdl_arm(chain);
  const glm::dvec3 shoulder = chain.skeleton().rest_offsets()[chain.root_joint()];
  const ReachShell shell = free_reach_shell(chain);
  const double margin = 0.02 * shell.outer;
  const double kdl_tolerance = 1e-5 * chain.skeleton().body_height();
  REQUIRE(shell.inner > 2 * margin);
  motion::LimbOptions free;
  free.enforce_limits = false;
  std::mt19937 random(7002);
  motion::Pose pose(chain.skeleton());

  for (int trial = 0; trial < 600; ++trial) {
    const double distance = random_distance(shell, margin, random);
    const glm::dvec3 position = shoulder + random_direction(random) * distance;
    motion::LimbGoal goal;
    goal.frame = motion::GoalFrame::chain_parent;
    goal.position = position;
    const bool within_shell = distance > shell.inner && distance < shell.outer;
    INFO("trial " << trial << ": distance " << distance << " from the shoulder, shell " << shell.inner << ".."
                  << shell.outer);
    CHECK(chain.solve(goal, free, pose).reached == within_shell);
    CHECK(kdl_reaches(arm, kdl_vector(position), kdl_tolerance, random) == within_shell);
  }
}
