#pragma once
// Procedural walking (thesis 4.2): from resolved locomotion parameters, the ankle and pelvis paths
// of a walk, the gait determinants on the pelvis, legs solved by the SRS limb solver, arms swinging
// against the legs and the spine turning against the pelvis.
//
// The walk starts with the left heel striking at time 0 and goes on at constant parameters along a
// ground path (or straight ahead along +Z from the origin). The pose at a time is a function of the
// humanoid, the parameters, the path and that time alone: frames may be taken at any time, in any
// order, on any machine. Frames and units: skeleton.h; times in seconds.
//
// Each foot lands flat, stays planted, then rolls over its toe (heel rise) until toe-off, and swings
// to its next plant along a Cardinal-spline ankle path traversed by the double interpolant: an
// ease-in, ease-out velocity curve integrated to a distance curve (thesis figures 4.8 and 4.9). The
// pelvis height is a periodic Cardinal spline through heights at which the leading stance knee has
// its flexion for heel strike, loading response and mid-stance (compass gait flattened by stance-leg
// flexion) while the trailing leg still reaches its foot; on it ride the lateral displacement, pelvic
// rotation and pelvic tilt.

#include <optional>
#include <string>

#include "strider/motion/curve.h"
#include "strider/motion/gait_parameters.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"
#include "strider/motion/timed_curve.h"

namespace strider::motion {

// The knee flexions (radians, the angle between thigh and shank) the stance leg is given.
struct StanceKnee {
  double heel_strike = 0.0;
  double loading_response = 0.0;
  double mid_stance = 0.0;
};

class Walk {
 public:
  // `ground_path` is a curve in the ground plane, its points (x, z) in the humanoid frame; the walk
  // follows it from its start, and straight on along its end tangent past its end. The humanoid
  // needs H-Anim legs (l/r hip, knee, ankle) and a HumanoidRoot; arms and spine are used if present.
  static Result<Walk, std::string> build(SharedSkeleton skeleton, const ResolvedGait& gait,
                                         std::optional<Curve<2>> ground_path = std::nullopt);

  // Writes the pose at `time` (s, >= 0) into `pose`, which must be sized for the skeleton. Allocates
  // nothing.
  void sample(double time, Pose& pose) const;

  const ResolvedGait& gait() const { return gait_; }
  const Skeleton& skeleton() const { return *skeleton_; }
  const StanceKnee& stance_knee() const { return stance_knee_; }
  // The left ankle's highest rise above its plant in swing, model units.
  double swing_lift() const { return swing_lift_[0]; }

 private:
  struct Side;  // one leg and its arm
  struct Ground {
    glm::dvec3 point{0.0};    // on the ground, y = 0
    glm::dvec3 forward{0.0, 0.0, 1.0};
    glm::dvec3 left{1.0, 0.0, 0.0};
    double heading = 0.0;     // radians about +Y from +Z
  };

  Walk() = default;
  std::optional<std::string> fit_pelvis_height(bool swing_legs_reach);
  std::optional<std::string> build_swing(int side, double lift);
  std::optional<std::string> fit_swing(int side);
  Ground ground_at(double distance) const;
  double lateral_at(double time) const;
  double pelvic_rotation_at(double time) const;
  double pelvic_tilt_at(double time) const;
  glm::dquat pelvis_orientation(double heading, double time) const;
  glm::dvec3 hip_position(int side, double time) const;
  double stance_hip_height(int side, double time, double knee_flexion) const;
  double heel_rise(double since_strike) const;
  void planted_foot(int side, double strike_time, double rise, glm::dvec3& ankle, glm::dquat& orientation) const;
  void place_foot(int side, double time, glm::dvec3& ankle, glm::dquat& orientation) const;

  SharedSkeleton skeleton_;
  ResolvedGait gait_;
  std::optional<Curve<2>> ground_path_;
  // Per side: the ankle's swing path as (forward from the toe-off ankle, rise above the plant), model
  // units, and the distance along it over the swing phase.
  std::optional<Curve<2>> swing_path_[2];
  std::optional<DistanceCurve> swing_distance_[2];
  std::optional<TimedCurve<1>> pelvis_height_;   // hip midpoint height over one cycle
  std::optional<LimbChain> legs_[2];
  StanceKnee stance_knee_;
  double swing_lift_[2]{};
  double plant_lead_ = 0.0;  // how far ahead of the hips a heel strikes, model units
  double heel_off_ = 0.0;    // time after heel strike when the heel starts to rise, s
  double toe_off_rise_ = 0.0;  // the foot's pitch about its toe at toe-off, radians
  double swing_span_[2]{};   // horizontal distance from the toe-off ankle to the next plant
  double reaching_knee_flexion_ = 0.0;  // the least knee flexion a leg keeps: a margin of reach
  double swing_start_rise_[2]{};  // the toe-off ankle's height above the plant
  int toe_[2]{-1, -1};
  double thigh_[2]{};
  double shank_[2]{};
  int root_ = 0;
  glm::dvec3 hips_to_root_{0.0};     // rest, humanoid frame
  glm::dvec3 hip_offset_[2]{};       // each hip from the hip midpoint, rest
  double foot_side_[2]{};            // each ankle's rest x: its lateral offset from the path
  double ankle_height_[2]{};         // each ankle's rest y: its height when planted
  int spine_[2]{-1, -1};             // vl5, vt6
  int shoulder_[2]{-1, -1};
  int elbow_[2]{-1, -1};
  glm::dquat arm_hang_[2]{};         // turns each rest upper arm to hang down
  glm::dquat elbow_bend_[2]{};       // each elbow's relaxed flexion
};

}  // namespace strider::motion
