#pragma once
// Numeric inverse kinematics for one chain of a skeleton: damped least squares on the chain's
// Jacobian (the thesis' equations 2.3-2.9), with joint limits. Frames and units: skeleton.h.
//
// Every chain joint turns about its own three local axes; a step is
//     delta_theta = J^T (J J^T + lambda^2 I)^-1 e
// where e stacks the position error of the effector (goal minus effector, clamped to 0.3 x body
// height) and, when an orientation is asked for, the weighted rotation error of the end joint. The
// column of joint i about its world axis a is [a x (p - j_i) ; w a], p the effector and j_i the
// joint's centre. lambda^2 = damping^2 + |e|^2 / 2 (Levenberg-Marquardt after Sugihara 2011), so
// steps stay short far from the goal and turn Gauss-Newton near it. With limits enforced, an Euler
// angle a step drives out of its range is clamped to the bound and held there while the step is
// solved again for the rest.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"

namespace strider::motion {

// The most joints one chain may hold; solve keeps its scratch in arrays of this size.
inline constexpr std::size_t max_chain_joints = 32;

struct JacobianGoal {
  glm::dvec3 position{0.0};  // where the effector should be, humanoid frame
  // The end joint's world orientation (joint frame to humanoid frame), a unit quaternion; nothing
  // leaves it free.
  std::optional<glm::dquat> orientation;
  // Model units per radian: how much one radian of orientation error counts against one model unit
  // of position error. Nothing picks 0.1 x body height.
  std::optional<double> orientation_weight;
  glm::dvec3 effector_offset{0.0};  // the effector from the end joint's centre, in its local frame
};

struct JacobianOptions {
  int max_iterations = 64;
  std::optional<double> tolerance;      // position error, model units; nothing picks 1e-6 x body height
  double orientation_tolerance = 1e-6;  // radians, checked only with an orientation goal
  std::optional<double> damping;        // lambda's floor, model units; nothing picks 0.01 x body height
  // Keep every chain joint within its limits (joint_limits.h), the start included.
  bool enforce_limits = true;
};

enum class JacobianStatus {
  converged,       // within both tolerances
  max_iterations,  // still improving when the iterations ran out
  stalled,         // no progress for 8 steps: the goal is out of reach, or limits or a local minimum bar it
  invalid_goal,    // a non-finite goal, a non-unit orientation or a negative weight; the pose is untouched
};

struct JacobianResult {
  JacobianStatus status = JacobianStatus::invalid_goal;
  int iterations = 0;              // steps taken
  double position_error = 0.0;     // model units, of the pose left behind; NaN for invalid_goal
  double orientation_error = 0.0;  // radians; 0 without an orientation goal, NaN for invalid_goal
};

class JacobianChain {
 public:
  // The joints from `root_joint` down to `end_joint`, which must be `root_joint` or below it.
  static Result<JacobianChain, std::string> build(SharedSkeleton skeleton, std::string_view root_joint,
                                                  std::string_view end_joint);

  // Moves the effector toward `goal` from the configuration in `pose`, changing only the chain
  // joints' local rotations. When not converged, `pose` is left at the least error seen, so it is
  // never worse than it came in (once clamped into the limits). Allocates nothing: its scratch,
  // about 13 kB, is on the stack, so one chain may solve on several threads at once. Throws
  // std::invalid_argument when `pose` is not sized for the skeleton or `options` holds a negative or
  // non-finite value; `pose` itself must be valid (validate_pose).
  JacobianResult solve(const JacobianGoal& goal, const JacobianOptions& options, Pose& pose) const;

  const SharedSkeleton& skeleton() const { return skeleton_; }
  // Joint indices from the chain's root to its end.
  std::span<const int> joints() const { return joints_; }

 private:
  JacobianChain() = default;

  SharedSkeleton skeleton_;
  std::vector<int> joints_;
  std::vector<int> ancestors_;  // from the skeleton's root down to the chain root's parent
};

}  // namespace strider::motion
