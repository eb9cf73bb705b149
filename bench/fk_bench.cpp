// bench_fk: the cost per joint of our forward kinematics of the Little humanoid against Orocos KDL's
// ChainFkSolverPos_recursive on a 7-joint human arm of the same proportions. Method: bench/README.md.

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <random>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/joint_limits.h"
#include "strider/motion/pose.h"

#include "timing.h"

namespace {

namespace bench = strider::bench;
namespace motion = strider::motion;

constexpr std::size_t pose_count = 16;  // cycled through so that no call repeats the previous one's work
constexpr double max_angle = 0.5;       // radians, either way about each axis

std::mt19937 random_engine(20240611);
double random_angle() { return std::uniform_real_distribution<double>(-max_angle, max_angle)(random_engine); }

// Ours: the whole Little humanoid. The checksum reads every call's result so none can be dropped.
struct OurFk {
  motion::SharedSkeleton skeleton = motion::little_humanoid();
  std::vector<motion::Pose> poses;
  motion::WorldPose world{*skeleton};
  double checksum = 0.0;

  OurFk() {
    for (std::size_t p = 0; p < pose_count; ++p) {
      motion::Pose& pose = poses.emplace_back(*skeleton);
      for (glm::dquat& rotation : pose.local_rotations) {
        rotation = motion::rotation_from_euler({random_angle(), random_angle(), random_angle()});
      }
    }
  }
  std::size_t joint_count() const { return skeleton->joint_count(); }
  void operator()(std::size_t call) {
    motion::forward_kinematics(*skeleton, poses[call % pose_count], world);
    checksum += world.positions.back().x;
  }
};

KDL::Vector kdl_vector(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// A human arm sized as the Little humanoid's left arm: 3-axis shoulder, upper arm, elbow, forearm,
// 3-axis wrist.
KDL::Chain arm_chain(const motion::Skeleton& skeleton) {
  const auto centre = [&](const char* joint) { return skeleton.rest_centres()[skeleton.find_joint(joint).value()]; };
  const KDL::Frame upper_arm(kdl_vector(centre("l_elbow") - centre("l_shoulder")));
  const KDL::Frame forearm(kdl_vector(centre("l_wrist") - centre("l_elbow")));
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotX)));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotY)));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), upper_arm));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotX), forearm));  // the elbow
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotX)));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotY)));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ)));
  return chain;
}

struct KdlFk {
  KDL::Chain chain = arm_chain(*motion::little_humanoid());
  KDL::ChainFkSolverPos_recursive solver{chain};
  std::vector<KDL::JntArray> angles;
  KDL::Frame hand;
  double checksum = 0.0;

  KdlFk() {
    for (std::size_t p = 0; p < pose_count; ++p) {
      KDL::JntArray& q = angles.emplace_back(chain.getNrOfJoints());
      for (unsigned j = 0; j < q.rows(); ++j) q(j) = random_angle();
    }
  }
  std::size_t joint_count() const { return chain.getNrOfJoints(); }
  void operator()(std::size_t call) {
    solver.JntToCart(angles[call % pose_count], hand);
    checksum += hand.p.x();
  }
};

void report(const char* what, std::size_t joints, const bench::Timing& timing) {
  const auto [fastest, slowest] = std::minmax_element(timing.ns_per_call.begin(), timing.ns_per_call.end());
  std::printf("%s, %zu joints: %.1f ns per call (median of %d runs of %zu calls; runs %.1f..%.1f)\n", what, joints,
              bench::median(timing.ns_per_call), bench::run_count, timing.calls, *fastest, *slowest);
}

}  // namespace

int main() {
  OurFk ours;
  KdlFk kdl;
  // Interleaved, alternating which goes first, so that machine noise falls on both alike.
  const auto [our_timing, kdl_timing] = bench::time_pair(ours, kdl);

  report("strider forward_kinematics, Little humanoid", ours.joint_count(), our_timing);
  report("KDL ChainFkSolverPos_recursive::JntToCart, arm chain", kdl.joint_count(), kdl_timing);
  std::printf("checksum %.6g %.6g\n", ours.checksum, kdl.checksum);

  const double our_per_joint = bench::median(our_timing.ns_per_call) / static_cast<double>(ours.joint_count());
  const double kdl_per_joint = bench::median(kdl_timing.ns_per_call) / static_cast<double>(kdl.joint_count());
  std::printf("figure fk_ns_per_joint %.3f ns\n", our_per_joint);
  std::printf("figure kdl_fk_ns_per_joint %.3f ns\n", kdl_per_joint);
  std::printf("figure fk_vs_kdl %.2f x\n", kdl_per_joint / our_per_joint);
}
