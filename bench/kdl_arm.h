// A strider::motion::LimbChain (an arm) as an Orocos KDL chain, for the benchmarks and the KDL
// cross-checks (tests/motion/limb_ik_kdl_test.cpp).

#pragma once

#include <glm/vec3.hpp>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>

#include "strider/motion/limb_ik.h"

namespace strider::bench {

inline KDL::Vector kdl_vector(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// The arm as KDL sees it, from the chain parent's frame (KDL's base): the shoulder's centre, the
// shoulder's R = Rx * Ry * Rz as three joints, the upper arm, the hinge, the forearm, the wrist as
// three joints.
inline KDL::Chain kdl_arm(const motion::LimbChain& chain) {
  const auto offsets = chain.skeleton().rest_offsets();
  const KDL::Joint hinge(KDL::Vector::Zero(), kdl_vector(chain.hinge_axis()), KDL::Joint::RotAxis);
  KDL::Chain arm;
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), KDL::Frame(kdl_vector(offsets[chain.root_joint()]))));
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotX)));
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotY)));
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame(kdl_vector(offsets[chain.middle_joint()]))));
  arm.addSegment(KDL::Segment(hinge, KDL::Frame(kdl_vector(offsets[chain.end_joint()]))));
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotX)));
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotY)));
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ)));
  return arm;
}

}  // namespace strider::bench
