// bench_ik: the cost of one analytical solve of the Little humanoid's left arm (LimbChain::solve) for
// position, pose and aim goals and for goals no in-limit pose reaches, the rate of solve_batch, and
// Orocos KDL's ChainIkSolverPos_LMA on the same 7-joint arm and pose goals, with both solvers' success
// rates. Method: bench/README.md.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <string_view>
#include <vector>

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

#include "kdl_arm.h"
#include "timing.h"

namespace {

namespace bench = strider::bench;
namespace motion = strider::motion;
constexpr double pi = std::numbers::pi;

constexpr std::size_t goal_count = 1024;  // cycled through, so no solve repeats the previous one's work
constexpr double position_tolerance = 1e-5;     // of body height: a solve ending nearer has succeeded
constexpr double orientation_tolerance = 1e-5;  // radians
const glm::dvec3 aim_axis(0.0, 0.0, 1.0);       // the wrist's forward axis, pointed by aim goals

std::mt19937 random_engine(20240612);
double uniform(double lower, double upper) {
  return std::uniform_real_distribution<double>(lower, upper)(random_engine);
}

// Euler angles uniform within each limited axis's range, and over (-pi, pi] on the free ones.
glm::dquat random_rotation_within(const motion::JointLimits& limits) {
  glm::dvec3 euler;
  for (int axis = 0; axis < 3; ++axis) {
    const auto& range = limits.per_axis[axis];
    euler[axis] = range ? uniform(range->lower, range->upper) : uniform(-pi, pi);
  }
  return motion::rotation_from_euler(euler);
}

// A hinge angle uniform among those the middle joint's limits allow.
glm::dquat random_hinge_rotation(const motion::LimbChain& chain) {
  const motion::JointLimits& limits = chain.skeleton().limits()[chain.middle_joint()];
  for (;;) {
    const glm::dquat rotation = glm::angleAxis(uniform(-pi, pi), chain.hinge_axis());
    if (motion::within_limits(limits, rotation)) return rotation;
  }
}

// The body moved and its spine and shoulder girdle turned, so world goals are not chain-parent goals.
motion::Pose leaning_body(const motion::LimbChain& chain) {
  const motion::Skeleton& skeleton = chain.skeleton();
  motion::Pose body(skeleton);
  body.root_translation = {0.3, -0.2, 0.5};
  for (int joint = skeleton.parents()[chain.root_joint()]; joint != motion::no_parent;
       joint = skeleton.parents()[joint]) {
    body.local_rotations[joint] = motion::rotation_from_euler({uniform(-0.2, 0.2), uniform(-0.2, 0.2), uniform(-0.2, 0.2)});
  }
  return body;
}

KDL::Frame kdl_frame(const glm::dvec3& position, const glm::dquat& orientation) {
  return {KDL::Rotation::Quaternion(orientation.x, orientation.y, orientation.z, orientation.w),
          bench::kdl_vector(position)};
}

// Goals the wrist reaches in random arm configurations within the limits, in the chain-parent frame
// (the shoulder's parent's, KDL's base) for ours and KDL's alike.
struct Goals {
  std::vector<motion::LimbGoal> position;
  std::vector<motion::LimbGoal> pose;
  std::vector<motion::LimbGoal> aim;
  std::vector<KDL::Frame> kdl_pose;
};

Goals reachable_goals(const motion::LimbChain& chain, const motion::Pose& body) {
  const motion::Skeleton& skeleton = chain.skeleton();
  const int wrist = chain.end_joint();
  const int parent = skeleton.parents()[chain.root_joint()];
  motion::Pose pose = body;
  motion::WorldPose world(skeleton);
  Goals goals;
  for (std::size_t i = 0; i < goal_count; ++i) {
    pose.local_rotations[chain.root_joint()] = random_rotation_within(skeleton.limits()[chain.root_joint()]);
    pose.local_rotations[chain.middle_joint()] = random_hinge_rotation(chain);
    pose.local_rotations[wrist] = random_rotation_within(skeleton.limits()[wrist]);
    motion::forward_kinematics(skeleton, pose, world);
    const glm::dquat to_parent = glm::conjugate(world.orientations[parent]);
    const glm::dvec3 centre = to_parent * (world.positions[wrist] - world.positions[parent]);
    const glm::dquat hand = to_parent * world.orientations[wrist];
    using motion::GoalFrame, motion::GoalKind;
    goals.position.push_back({.kind = GoalKind::position, .frame = GoalFrame::chain_parent, .position = centre});
    goals.pose.push_back({.kind = GoalKind::pose, .frame = GoalFrame::chain_parent, .position = centre, .orientation = hand});
    goals.aim.push_back({.kind = GoalKind::aim, .frame = GoalFrame::chain_parent, .position = centre,
                         .aim_axis = aim_axis, .aim_target = centre + hand * aim_axis});
    goals.kdl_pose.push_back(kdl_frame(centre, hand));
  }
  return goals;
}

// Goals no in-limit pose of the arm reaches, in the chain-parent frame, a third of each kind: beyond
// the longest reach, inside the shortest, and between them where the shoulder's limits keep the arm
// from them (across the chest, behind the back).
std::vector<motion::LimbGoal> unreachable_goals(const motion::LimbChain& chain, const motion::Pose& body) {
  const glm::dvec3 root = chain.skeleton().rest_offsets()[chain.root_joint()];
  std::vector<motion::LimbGoal> goals;
  for (std::size_t i = 0; goals.size() < goal_count; ++i) {
    const glm::dvec3 direction = glm::normalize(glm::dvec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)));
    const std::array<double, 3> distances = {uniform(1.0, 2.0) * chain.max_reach(), uniform(0.0, 1.0) * chain.min_reach(),
                                             uniform(chain.min_reach(), chain.max_reach())};
    motion::LimbGoal goal{.kind = motion::GoalKind::position, .frame = motion::GoalFrame::chain_parent,
                          .position = root + distances[goals.size() % 3] * direction};
    motion::Pose pose = body;
    if (!chain.solve(goal, motion::LimbOptions{}, pose).reached) goals.push_back(goal);
  }
  return goals;
}

// The game case: each frame's swivel nearest the previous frame's.
motion::LimbOptions game_options(bool enforce_limits) {
  motion::LimbOptions options;
  options.swivel.mode = motion::SwivelMode::closest;
  options.enforce_limits = enforce_limits;
  return options;
}

// Ours, one goal per call, from the pose the previous call left. The checksum reads every result.
struct OurSolve {
  const motion::LimbChain& chain;
  const std::vector<motion::LimbGoal>& goals;
  motion::LimbOptions options;
  motion::Pose pose;
  double checksum = 0.0;

  void operator()(std::size_t call) {
    const motion::LimbSolution solution = chain.solve(goals[call % goals.size()], options, pose);
    options.swivel.angle = solution.swivel;
    checksum += solution.residual + pose.local_rotations[chain.root_joint()].x;
  }
};

// Ours, all goals per call.
struct OurBatch {
  const motion::LimbChain& chain;
  const std::vector<motion::LimbGoal>& goals;
  motion::LimbOptions options;
  motion::Pose pose;
  std::vector<motion::LimbRotations> rotations{goals.size()};
  std::vector<motion::LimbSolution> solutions{goals.size()};
  double checksum = 0.0;

  void operator()(std::size_t) {
    chain.solve_batch(goals, options, pose, rotations, solutions);
    checksum += solutions.back().residual + rotations.back().root.x;
  }
};

// KDL's LMA with its default tolerance and iteration limit; position and rotation weighed alike.
// Every solve is seeded from zeros. The solver keeps a reference to `arm`, so this never moves.
struct KdlSolve {
  KDL::Chain arm;
  KDL::ChainIkSolverPos_LMA solver{arm, Eigen::Matrix<double, 6, 1>::Ones()};
  const std::vector<KDL::Frame>& goals;
  KDL::JntArray seed{arm.getNrOfJoints()};
  KDL::JntArray angles{arm.getNrOfJoints()};
  double checksum = 0.0;

  KdlSolve(const motion::LimbChain& chain, const std::vector<KDL::Frame>& goals)
      : arm(bench::kdl_arm(chain)), goals(goals) {}
  KdlSolve(const KdlSolve&) = delete;
  KdlSolve& operator=(const KdlSolve&) = delete;

  int solve(std::size_t goal) { return solver.CartToJnt(seed, goals[goal], angles); }
  void operator()(std::size_t call) {
    checksum += solve(call % goals.size()) + angles(0);
  }
};

double angle_between(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat difference = glm::conjugate(a) * b;
  return 2.0 * std::atan2(glm::length(glm::dvec3(difference.x, difference.y, difference.z)), std::abs(difference.w));
}

bool arm_within_limits(const motion::LimbChain& chain, const motion::Pose& pose) {
  const auto limits = chain.skeleton().limits();
  return std::ranges::all_of(std::array{chain.root_joint(), chain.middle_joint(), chain.end_joint()},
                             [&](int joint) { return motion::within_limits(limits[joint], pose.local_rotations[joint]); });
}

// The pose goals ours meets within the tolerances and the limits, checked by our FK.
std::size_t our_successes(OurSolve& ours) {
  const motion::Skeleton& skeleton = ours.chain.skeleton();
  const int wrist = ours.chain.end_joint();
  const int parent = skeleton.parents()[ours.chain.root_joint()];
  motion::WorldPose world(skeleton);
  std::size_t successes = 0;
  for (std::size_t goal = 0; goal < ours.goals.size(); ++goal) {
    ours(goal);
    motion::forward_kinematics(skeleton, ours.pose, world);
    const glm::dquat to_parent = glm::conjugate(world.orientations[parent]);
    const glm::dvec3 centre = to_parent * (world.positions[wrist] - world.positions[parent]);
    const glm::dquat hand = to_parent * world.orientations[wrist];
    const motion::LimbGoal& wanted = ours.goals[goal];
    successes += glm::length(centre - wanted.position) < position_tolerance * skeleton.body_height() &&
                 angle_between(hand, wanted.orientation) < orientation_tolerance &&
                 arm_within_limits(ours.chain, ours.pose);
  }
  return successes;
}

// The pose goals KDL reports solved and meets within the tolerances, checked by its FK, and its
// iterations per solve.
struct KdlOutcome {
  std::size_t met = 0;
  double mean_iterations = 0.0;
};

KdlOutcome kdl_outcome(KdlSolve& kdl, double body_height) {
  KDL::ChainFkSolverPos_recursive fk(kdl.arm);
  KDL::Frame wrist;
  KdlOutcome outcome;
  for (std::size_t goal = 0; goal < kdl.goals.size(); ++goal) {
    const int status = kdl.solve(goal);
    fk.JntToCart(kdl.angles, wrist);
    outcome.met += status >= 0 && (wrist.p - kdl.goals[goal].p).Norm() < position_tolerance * body_height &&
                   KDL::diff(wrist.M, kdl.goals[goal].M).Norm() < orientation_tolerance;
    outcome.mean_iterations += kdl.solver.lastNrOfIter;
  }
  outcome.mean_iterations /= static_cast<double>(kdl.goals.size());
  return outcome;
}

struct Variant {
  const char* name;  // the figure's name
  const char* what;
  std::function<double(std::size_t)> run;  // ns per call over that many calls
  std::size_t calls = 0;
  std::vector<double> ns_per_call;

  double median_ns() const { return bench::median(ns_per_call); }
};

template <class Solve>
Variant variant(const char* name, const char* what, Solve& solve) {
  return {name, what, [&solve](std::size_t calls) { return bench::time_run(solve, calls); },
          bench::calls_per_run(solve), {}};
}

// Every variant once per round, each round starting at the next variant, so that machine noise and
// any order effect fall on all alike.
void time_interleaved(std::vector<Variant>& variants) {
  for (int round = 0; round < bench::run_count; ++round) {
    for (std::size_t i = 0; i < variants.size(); ++i) {
      Variant& v = variants[(static_cast<std::size_t>(round) + i) % variants.size()];
      v.ns_per_call.push_back(v.run(v.calls));
    }
  }
}

void report(const Variant& v) {
  const auto [fastest, slowest] = std::minmax_element(v.ns_per_call.begin(), v.ns_per_call.end());
  std::printf("%s %.1f ns: %s (median of %d runs of %zu calls; runs %.1f..%.1f)\n", v.name, v.median_ns(), v.what,
              bench::run_count, v.calls, *fastest, *slowest);
}

double median_ns(const std::vector<Variant>& variants, std::string_view name) {
  return std::ranges::find(variants, name, &Variant::name)->median_ns();
}

double fraction(std::size_t part) { return static_cast<double>(part) / static_cast<double>(goal_count); }

}  // namespace

int main() {
  const motion::LimbChain chain = motion::LimbChain::build(motion::little_humanoid(), motion::Limb::left_arm).value();
  const motion::Pose body = leaning_body(chain);
  const Goals goals = reachable_goals(chain, body);
  const std::vector<motion::LimbGoal> unreachable = unreachable_goals(chain, body);

  OurSolve position{chain, goals.position, game_options(true), body};
  OurSolve pose{chain, goals.pose, game_options(true), body};
  OurSolve aim{chain, goals.aim, game_options(true), body};
  OurSolve position_free{chain, goals.position, game_options(false), body};
  OurSolve pose_free{chain, goals.pose, game_options(false), body};
  OurSolve aim_free{chain, goals.aim, game_options(false), body};
  OurSolve beyond{chain, unreachable, game_options(true), body};
  OurBatch batch{chain, goals.pose, game_options(true), body};
  KdlSolve kdl(chain, goals.kdl_pose);

  const std::size_t our_solved = our_successes(pose);
  const KdlOutcome kdl_solved = kdl_outcome(kdl, chain.skeleton().body_height());

  std::vector<Variant> variants;
  variants.push_back(variant("ik_position_ns", "LimbChain::solve, position goals, limits on", position));
  variants.push_back(variant("ik_pose_ns", "LimbChain::solve, pose goals, limits on", pose));
  variants.push_back(variant("ik_aim_ns", "LimbChain::solve, aim goals, limits on", aim));
  variants.push_back(variant("ik_position_nolimits_ns", "LimbChain::solve, position goals, limits off", position_free));
  variants.push_back(variant("ik_pose_nolimits_ns", "LimbChain::solve, pose goals, limits off", pose_free));
  variants.push_back(variant("ik_aim_nolimits_ns", "LimbChain::solve, aim goals, limits off", aim_free));
  variants.push_back(variant("ik_unreachable_ns", "LimbChain::solve, unreachable position goals, limits on", beyond));
  variants.push_back(variant("ik_batch_ns", "LimbChain::solve_batch of 1024 pose goals, limits on", batch));
  variants.push_back(variant("kdl_lma_pose_ns", "KDL ChainIkSolverPos_LMA::CartToJnt, pose goals, from zeros", kdl));
  time_interleaved(variants);

  for (const Variant& v : variants) report(v);
  std::printf("pose goals met: ours %zu of %zu, KDL %zu of %zu (%.1f iterations per solve)\n", our_solved, goal_count,
              kdl_solved.met, goal_count, kdl_solved.mean_iterations);
  std::printf("checksum %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g\n", position.checksum, pose.checksum, aim.checksum,
              position_free.checksum, pose_free.checksum, aim_free.checksum, beyond.checksum, batch.checksum, kdl.checksum);

  const double pose_ns = median_ns(variants, "ik_pose_ns");
  const double kdl_ns = median_ns(variants, "kdl_lma_pose_ns");
  std::printf("figure ik_position_ns %.1f ns\n", median_ns(variants, "ik_position_ns"));
  std::printf("figure ik_pose_ns %.1f ns\n", pose_ns);
  std::printf("figure ik_aim_ns %.1f ns\n", median_ns(variants, "ik_aim_ns"));
  std::printf("figure ik_unreachable_ns %.1f ns\n", median_ns(variants, "ik_unreachable_ns"));
  std::printf("figure ik_batch_solves_per_s %.4g solves/s\n",
              static_cast<double>(goal_count) * 1e9 / median_ns(variants, "ik_batch_ns"));
  std::printf("figure kdl_lma_pose_ns %.0f ns\n", kdl_ns);
  std::printf("figure ik_pose_vs_kdl %.0f x\n", kdl_ns / pose_ns);
  std::printf("figure ik_success_rate %.4f fraction\n", fraction(our_solved));
  std::printf("figure kdl_success_rate %.4f fraction\n", fraction(kdl_solved.met));
}
