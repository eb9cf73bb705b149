#pragma once
// The in-limit pose of a limb (limb_ik.h) nearest a goal when the root joint's limits keep the limb
// from pointing at it. Frames and units are limb_ik.h's; vectors here are in the root's parent frame
// from the root's centre, or in the root's own frame where said.
//
// The end joint's centre is R q(theta): R the root's rotation, anywhere in its box of Euler angles,
// and q(theta) the end's centre in the root's frame, on a circle as the hinge turns. Seen from the
// root's frame the goal g is t = R^T g, which sweeps a region T of the sphere |t| = |g|. A nearest
// pose either points the limb at the goal (t along q(theta), which the swivel arcs of limb_ik.cpp
// decide) or has t on the boundary of T. That boundary is made of circle arcs, each the path of t as
// one Euler angle turns while the other two stay put: with both at limits (an edge of the box), or
// with one at a limit and the other where the path folds back (where t's height along the turning
// axis is extreme). So the nearest boundary pose is the nearest pair of points of the end's circle and
// one of at most 24 arcs, or of the circle and one of the box's 8 corners.

#include <array>
#include <cstddef>
#include <optional>

#include <glm/vec3.hpp>

#include "strider/motion/detail/circle_constraints.h"
#include "strider/motion/joint_limits.h"

namespace strider::motion::detail {

// [lower, upper] radians, with the ends' directions; or the whole circle.
struct AngleInterval {
  double lower = 0.0;
  double upper = 0.0;
  Direction lower_end;
  Direction upper_end;
  Direction middle;  // the direction halfway
  bool whole = true;

  static AngleInterval whole_circle();
  // The whole circle when upper - lower >= 2 pi.
  static AngleInterval between(double lower, double upper);
  // Whether the direction of (c, s), of any length, lies within; 1e-12 of slack.
  bool contains(const Direction& d) const;
};

// A joint's limits as the solvers read them: each Euler angle of joint_limits.h within its range, y on
// the branch [-pi/2, pi/2] that euler_from_rotation returns (a y range reaching past it is cut there,
// a free y is all of it), a free x or z anywhere.
struct EulerBox {
  std::array<AngleInterval, 3> angles;
  static EulerBox of(const JointLimits& limits);
};

// The end joint's centre as the hinge turns through the angles its limits allow, in the root's frame:
// centre + radius (cos theta first + sin theta second).
struct EndCircle {
  glm::dvec3 centre{0.0};
  glm::dvec3 first{1.0, 0.0, 0.0};
  glm::dvec3 second{0.0, 1.0, 0.0};
  double radius = 0.0;
  std::array<AngleInterval, max_arcs> hinges{};  // the allowed hinge angles
  std::size_t hinge_count = 0;

  // upper + Rot(axis, theta) lower, with axis the unit hinge axis and theta within `hinges`.
  static EndCircle of(const glm::dvec3& upper, const glm::dvec3& lower, const glm::dvec3& axis, const ArcSet& hinges);
};

struct BoundaryPose {
  glm::dvec3 root_euler{0.0};  // radians, within the box
  double hinge_angle = 0.0;    // radians, within the end circle's hinges
  double distance = 0.0;       // from the end joint's centre to the goal, model units
};

// The pose with R^T goal on the boundary of T, or at a corner of the box, whose end is nearest
// `goal` (parent frame, from the root's centre); nothing when none is nearer than `upper_bound` or
// no hinge angle is allowed. Allocates nothing.
std::optional<BoundaryPose> nearest_boundary_pose(const EulerBox& root, const EndCircle& end, const glm::dvec3& goal,
                                                  double upper_bound);

}  // namespace strider::motion::detail
