#pragma once
// Analytical inverse kinematics of a human-arm-like limb, after IKAN's SRS method (Tolani, Goswami
// and Badler, "Real-time inverse kinematics techniques for anthropomorphic limbs", 2000).
//
// A limb is three joints of a skeleton, each the parent of the next: a 3-DOF root (shoulder, hip),
// a 1-DOF middle joint (elbow, knee) turning about one hinge axis, and a 3-DOF end (wrist, ankle).
// Frames and units are those of skeleton.h. Goals are given in world (the humanoid frame of the
// pose's root) or in the limb root's parent frame (the frame the root's local rotation is in).
//
// The hinge axis. A middle joint bent at rest by straight_rest_bend (5 degrees) or more turns about
// its rest bend axis (upper x lower), and flexes the way it bends at rest. A smaller rest bend says
// nothing of the hinge: a limb modelled straight is a fraction of a degree off straight in any
// direction (JinLOA1's knees: 0.9 degrees hyperextended and 0.8 knock-kneed, a bend axis 41 degrees
// off the lateral axis). Such a limb turns about the middle joint's limited axis where exactly one
// is limited, else about the axis across the limb's rest direction (root to end) and the humanoid's
// forward axis, signed so that flexion takes a knee's lower segment back (the shank) and any other
// middle joint's forward (an elbow's forearm forward and up): +X for a hanging leg, -X for a
// hanging arm, -Y for a left arm held out level. A knee is a middle joint named l_knee or r_knee
// (hanim_names.h). A limb straight at rest flexes by positive turns about its axis. Of the two hinge
// angles that reach a distance, either side of full extension, the flexing one is taken unless the
// limits rule it out: a limb without limits always bends the one way, through full extension too.
//
// The hinge angle follows from the root-to-goal distance in closed form. What is left is the
// swivel angle psi of the middle joint about the line from the root to the end joint (to the goal,
// where it is reached). psi = 0 where the hinge axis lies in the plane of that line and the hinge
// axis's rest direction (the limb root unturned, in its parent's frame), on the rest direction's side:
// the hinge axis as near its rest direction as the line allows, so that the bent limb lies in the
// plane it bends in at rest (a knee points forward, an elbow back). Where the rest hinge axis lies
// along the line, the limb's rest direction (root to end at rest) stands in for it. psi grows by the
// right-hand rule about root->end. psi = 0 depends on the limb's geometry and the line alone, not on
// limits or on the input pose.
// Joint limits (joint_limits.h) become feasible psi arcs, found in closed form: every limit boundary
// is an equation a*cos(psi) + b*sin(psi) + c = 0. The solver reads each limit on the Euler branch
// y in [-pi/2, pi/2] (reach_boundary.h's EulerBox). A goal that no in-limit pose reaches gets the
// in-limit pose whose end is nearest it (reach_boundary.h), and, for pose and aim goals, its end
// frame as the goal's where the end's limits allow.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/detail/circle_constraints.h"
#include "strider/motion/detail/reach_boundary.h"
#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"

namespace strider::motion {

enum class Limb { left_arm, right_arm, left_leg, right_leg };

// Below this rest bend (radians, 5 degrees) a limb counts as straight at rest: its hinge axis comes
// from its limits or from the humanoid's axes, not from the bend (the header's comment).
inline constexpr double straight_rest_bend = 0.087266462599716478;

enum class GoalFrame {
  world,         // the humanoid frame of the pose (root translation and all ancestors applied)
  chain_parent,  // the frame of the limb root's parent joint
};

enum class GoalKind {
  position,  // the end joint's centre at `position`; the end joint keeps its local rotation
  pose,      // and the end joint's frame at `orientation`
  aim,       // and the end joint's `aim_axis` pointing at `aim_target`, turning the end frame as
             // little as possible from the input pose's
};

struct LimbGoal {
  GoalKind kind = GoalKind::position;
  GoalFrame frame = GoalFrame::world;
  glm::dvec3 position{0.0};                      // end joint centre, model units
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};    // pose: end joint frame to the goal frame, unit
  glm::dvec3 aim_axis{0.0, 0.0, 1.0};            // aim: a direction in the end joint's local frame
  glm::dvec3 aim_target{0.0};                    // aim: a point in the goal frame
};

enum class SwivelMode {
  angle,      // psi = `angle`, or the feasible psi nearest it
  pole,       // the limb bends toward `pole` (a point in the goal frame), or as near as limits let: the middle
              // joint stands off the root-to-end line on the pole's side (for a hinge axis square to the
              // limb's segments; else nearly), and the limb flexes that way from full extension too
  automatic,  // the middle of the largest feasible psi arc (the thesis's rule); 0 when all psi are feasible
  closest,    // the feasible psi nearest `angle`, the previous frame's psi: no flips between frames
};

struct SwivelChoice {
  SwivelMode mode = SwivelMode::automatic;
  double angle = 0.0;       // radians: the wanted psi (angle) or the previous psi (closest)
  glm::dvec3 pole{0.0};     // pole: model units, goal frame
};

struct LimbOptions {
  SwivelChoice swivel;
  bool enforce_limits = true;
  double soften = 0.0;       // model units; > 0 eases the end toward full extension over this distance
  double weight = 1.0;       // in [0, 1]: 0 keeps the input pose, 1 the solution, between them a slerp
  double tolerance = 1e-9;   // fraction of the limb's reach within which a goal counts as reached
  // Keep what LimbSolution::feasible_arcs needs. A solve that can take the wanted swivel then still
  // builds the limit boundaries along the swivel, which it otherwise skips.
  bool report_feasible_arcs = false;
};

// An arc of the swivel circle, counterclockwise from start to end, radians.
struct SwivelArc {
  double start = 0.0;
  double end = 0.0;  // start <= end <= start + 2*pi
};

struct SwivelArcs {
  std::array<SwivelArc, detail::max_arcs> arcs{};
  std::size_t count = 0;
};

enum class LimbStatus {
  solved,        // a pose was written; see reached and limits_met
  invalid_goal,  // a non-finite or zero-length input; the pose was left as it was
};

struct LimbSolution {
  LimbStatus status = LimbStatus::solved;
  bool reached = false;      // the goal is met within tolerance, within limits where enforced
  bool limits_met = true;    // the pose respects every limit of the three joints (when enforced)
  double residual = 0.0;     // distance from the end joint to the goal position, model units
  double orientation_residual = 0.0;  // radians between the end frame and a pose or aim goal's
  double swivel = 0.0;       // the psi of the pose written, radians in (-pi, pi]
  double hinge_angle = 0.0;  // the middle joint's rotation about its hinge axis, radians
  bool swivel_feasible = false;  // enforced limits hold at `swivel`, about the constraints' line
  bool has_swivel_constraints = false;  // with report_feasible_arcs
  detail::ConstraintSet swivel_constraints;  // then: the limits along psi

  // The psi arcs, about the root-to-end line of the pose written (the root-to-goal line where the goal
  // is reached), at its hinge angle, where all enforced limits hold, in closed form: none when the
  // limits cannot be met, one of 2*pi when every psi is feasible; nothing unless the solve had
  // report_feasible_arcs. A pose within its limits has its swivel on one.
  std::optional<SwivelArcs> feasible_arcs() const;
};

// The three joints' local rotations, as a batch solve returns them.
struct LimbRotations {
  glm::dquat root{1.0, 0.0, 0.0, 0.0};
  glm::dquat middle{1.0, 0.0, 0.0, 0.0};
  glm::dquat end{1.0, 0.0, 0.0, 0.0};
};

class LimbChain {
 public:
  // The l/r arm or leg by H-Anim names (shoulder/elbow/wrist or radiocarpal; hip/knee/ankle or talocrural).
  static Result<LimbChain, std::string> build(SharedSkeleton skeleton, Limb limb);
  // Any three joints, each the parent of the next.
  static Result<LimbChain, std::string> build(SharedSkeleton skeleton, std::string_view root,
                                              std::string_view middle, std::string_view end);

  // Solves `goal` from `pose` (which supplies the ancestors' rotations for world goals, the end joint's
  // rotation for position goals, and the start for `weight`) and writes the three joints' local
  // rotations into `pose`. Allocates nothing.
  LimbSolution solve(const LimbGoal& goal, const LimbOptions& options, Pose& pose) const;

  // Solves each goal from the same input pose, writing rotations[i] and solutions[i]; in `closest`
  // mode each goal starts from the previous goal's psi, as along a trajectory. Allocates nothing.
  // Returns false, writing nothing, when the spans' sizes differ.
  bool solve_batch(std::span<const LimbGoal> goals, const LimbOptions& options, const Pose& pose,
                   std::span<LimbRotations> rotations, std::span<LimbSolution> solutions) const;

  // The swivel angle of the limb in `pose`, as a solve reports it: of the middle joint's hinge axis
  // about the line from the root to the end joint, from psi = 0 (the header's comment).
  double swivel(const Pose& pose) const;

  const Skeleton& skeleton() const { return *skeleton_; }
  int root_joint() const { return root_; }
  int middle_joint() const { return middle_; }
  int end_joint() const { return end_; }
  // The middle joint's hinge axis in its local frame, unit (the header's comment): the rest bend
  // axis, or for a limb straight at rest its one limited axis or the axis across the limb and forward.
  const glm::dvec3& hinge_axis() const { return hinge_axis_; }
  // Longest and shortest root-to-end distances the hinge (within its limits) allows, model units.
  double max_reach() const { return max_reach_; }
  // The heap bytes the chain holds (its ancestors' indices), not the object nor the shared skeleton.
  std::size_t memory_bytes() const { return ancestors_.capacity() * sizeof(int); }
  double min_reach() const { return min_reach_; }
  // Root centre to middle centre, and middle centre to end centre, model units.
  double upper_length() const { return glm::length(upper_); }
  double lower_length() const { return glm::length(lower_); }
  // The limits as the solver reads them: the root's and the end's Euler angles on the branch
  // y in [-pi/2, pi/2] (reach_boundary.h), and the hinge angles the middle joint's limits allow,
  // radians about hinge_axis().
  const detail::EulerBox& root_limits() const { return root_box_; }
  const detail::EulerBox& end_limits() const { return end_box_; }
  std::span<const detail::AngleInterval> hinge_ranges() const {
    return std::span(end_circle_.hinges).first(end_circle_.hinge_count);
  }

 private:
  struct HingeChoices;
  struct ParentFrame;
  struct Placement;
  struct Reach;
  struct SwivelSetup;
  struct Target;

  LimbChain() = default;
  ParentFrame parent_frame(GoalFrame frame, const Pose& pose) const;
  HingeChoices choose_hinge(double distance, bool enforce_limits) const;
  double softened(double distance, const LimbOptions& options) const;
  double reach_at(const detail::Direction& hinge_angle) const;
  glm::dvec3 swivel_reference(const glm::dvec3& axis) const;
  double swivel_of(const glm::dquat& root, const glm::dquat& middle) const;
  Reach nearest_in_limits(const glm::dvec3& goal, const glm::dvec3& goal_axis, const detail::Direction& wanted_swivel,
                          bool reaching_tried) const;
  void set_up_frame(const detail::Direction& hinge_angle, const glm::dvec3& goal_axis, SwivelSetup& setup) const;
  void add_swivel_limits(const glm::dvec3& goal_axis, GoalKind kind, const glm::dmat3& end_goal, SwivelSetup& setup,
                         detail::ConstraintSet& constraints) const;
  bool wanted_within_limits(const glm::dmat3& root, const glm::dquat& middle, GoalKind kind,
                            const glm::dquat& end_goal) const;
  Target target_of(const LimbGoal& goal, const LimbOptions& options, const Pose& pose) const;
  glm::dquat aimed_from(const Target& target, const glm::dvec3& end) const;
  Placement place_at_reach(const Target& target, const HingeChoices& hinge, const LimbOptions& options) const;
  detail::Direction swivel_toward(const Target& target, const SwivelSetup& setup, double side) const;
  void place_nearest(Target& target, const HingeChoices& hinge, Placement& placed) const;
  void measure(const Target& target, const LimbRotations& rotations, LimbSolution& solution) const;
  LimbSolution solve_rotations(const LimbGoal& goal, const LimbOptions& options, const Pose& pose,
                               LimbRotations& rotations) const;

  SharedSkeleton skeleton_;
  int root_ = 0;
  int middle_ = 0;
  int end_ = 0;
  std::vector<int> ancestors_;     // the skeleton root .. the limb root's parent, in that order
  glm::dvec3 root_offset_{0.0};   // the root's centre in its parent's frame
  glm::dvec3 upper_{0.0};         // root centre to middle centre, root local frame
  glm::dvec3 lower_{0.0};         // middle centre to end centre, middle local frame
  glm::dvec3 hinge_axis_{1.0, 0.0, 0.0};
  // |upper + R_hinge(theta) lower|^2 = distance_a + distance_b cos(theta) + distance_c sin(theta)
  double distance_a_ = 0.0;
  double distance_b_ = 0.0;
  double distance_c_ = 0.0;
  double distance_amplitude_ = 0.0;  // sqrt(b^2 + c^2)
  detail::Direction longest_hinge_;  // the hinge angle of the longest reach, atan2(c, b)
  double longest_hinge_angle_ = 0.0;
  double flexion_side_ = 1.0;     // which of the two hinge solutions flexes (the header's comment): +1 or -1
  double bend_sign_ = 1.0;        // flexed, the middle joint stands off the line along bend_sign_ (end x hinge)
  detail::EulerBox root_box_;         // the root's limits, as nearest_in_limits reads them
  detail::EulerBox end_box_;
  detail::EndCircle end_circle_;      // the end's centre along the allowed hinge angles, root frame
  detail::LimitBounds root_bounds_;
  detail::LimitBounds end_bounds_;
  detail::ConstraintSet hinge_constraints_;  // the middle joint's limits along its hinge angle
  detail::ArcSet hinge_arcs_;
  double max_reach_ = 0.0;
  double min_reach_ = 0.0;
  double reach_ = 0.0;            // |upper| + |lower|
};

}  // namespace strider::motion
