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
#include <span>
#include <string>
#include <vector>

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

// A new gait from a time on: it takes over at the next heel strike, blending over one step.
struct GaitChange {
  double time = 0.0;  // s
  ResolvedGait gait;
};

// How a walk begins and ends.
struct WalkEnds {
  bool from_standing = false;        // stand until time 0, then start with the right foot
  std::optional<double> stop_after;  // s: stop with the first heel strike at or after this time, then stand
};

class Walk {
 public:
  // `ground_path` is a curve in the ground plane, its points (x, z) in the humanoid frame; the walk
  // follows it from its start, and straight on along its end tangent past its end. The humanoid
  // needs H-Anim legs (l/r hip, knee, ankle) and a HumanoidRoot; arms and spine are used if present.
  static Result<Walk, std::string> build(SharedSkeleton skeleton, const ResolvedGait& gait,
                                         std::optional<Curve<2>> ground_path = std::nullopt, WalkEnds ends = {},
                                         std::span<const GaitChange> changes = {});

  // Writes the pose at `time` (s) into `pose`, which must be sized for the skeleton. Allocates
  // nothing. Without WalkEnds::from_standing the walk is under way at time 0 (the left heel strikes);
  // with it the humanoid stands until 0 and has its first heel strike at start_duration().
  void sample(double time, Pose& pose) const;

  double start_duration() const { return start_duration_; }  // s; 0 unless from standing
  // The earliest time at which a further gait change may be given, s: the walk's start, or the end
  // of the step over which its last gait change takes over.
  double changes_from() const;
  // When the humanoid stands still again, s; nothing for a walk that does not stop.
  std::optional<double> stop_time() const;

  const ResolvedGait& gait() const { return gait_; }
  const Skeleton& skeleton() const { return *skeleton_; }
  const SharedSkeleton& shared_skeleton() const { return skeleton_; }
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

  // Where the body is at one time: the hips, the pelvis's turns, the arm swing and both feet.
  struct Body {
    Ground ground;          // under the hips
    glm::dvec3 hips{0.0};   // the hip midpoint
    double rotation = 0.0;  // pelvic rotation and tilt, radians
    double tilt = 0.0;
    double arm_swing = 0.0;
    glm::dvec3 ankle[2]{};
    glm::dquat foot[2]{};
  };
  // A swing of one foot: its path, the distance along it over time, and its ends.
  struct Swing {
    std::optional<Curve<2>> path;  // (forward from the start, rise above the landing), model units
    std::optional<DistanceCurve> distance;
    double span = 0.0;             // the path's forward extent
  };

  Walk() = default;
  static Result<Walk, std::string> build_steady(SharedSkeleton skeleton, const ResolvedGait& gait,
                                                const std::optional<Curve<2>>& ground_path);
  void plan_start();
  std::optional<std::string> plan_stop();
  std::optional<std::string> hand_over(double time, Walk next);
  Body hand_over_body(double since) const;
  static std::optional<std::string> build_swing_of(Swing& swing, double span, double rise, double lift, double duration,
                                                   double fastest_at);
  double steady_time(double time) const;
  Body steady_body(double time) const;
  Body start_body(double time) const;
  Body stop_body(double since_stop) const;
  void pose_body(const Body& body, Pose& pose) const;
  void swing_foot(const Swing& swing, double since_lift, const glm::dvec3& from, const glm::dquat& from_foot,
                  const glm::dvec3& to, const glm::dquat& to_foot, glm::dvec3& ankle, glm::dquat& orientation) const;
  double pelvis_height_at(double time) const;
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
  double reaching_height(int side, const glm::dvec3& hips, const glm::dquat& pelvis, const glm::dvec3& ankle,
                         double knee_flexion) const;
  double heel_rise(double since_strike) const;
  void planted_foot(int side, double strike_time, double rise, glm::dvec3& ankle, glm::dquat& orientation) const;
  struct FootPhase {
    long cycle;           // of the side's gait cycles, from 0 at its first heel strike
    double strike;        // the time of that cycle's heel strike
    double since_strike;  // how long ago it was, ≥ 0
  };
  FootPhase foot_phase(int side, double time) const;
  // The plants a swing goes between: lifting off (heel risen) from the strike at `strike`, landing
  // flat a cycle later.
  struct SwingPlants {
    glm::dvec3 from;
    glm::dquat from_foot;
    glm::dvec3 to;
    glm::dquat to_foot;
  };
  SwingPlants swing_plants(int side, double strike) const;
  void place_foot(int side, double time, glm::dvec3& ankle, glm::dquat& orientation) const;

  SharedSkeleton skeleton_;
  ResolvedGait gait_;
  std::optional<Curve<2>> ground_path_;
  Swing swing_[2];           // per side, from the toe-off ankle to the next plant
  WalkEnds ends_;
  double start_duration_ = 0.0;
  double start_travel_ = 0.0;   // how far the hips go during the first step
  double distance_offset_ = 0.0;  // steady distance minus distance along the ground path
  double standing_height_ = 0.0;  // of the hip midpoint when standing
  Swing start_swing_;           // the right foot's first step, from standing
  int stop_side_ = 0;           // the foot whose heel strike begins the stop
  double stop_strike_ = 0.0;    // its steady time
  double stop_begin_ = 0.0;     // the same, as a time of the walk
  double stop_duration_ = 0.0;
  Swing stop_swing_;            // the other foot, to beside it
  double steady_shift_ = 0.0;   // steady time minus the walk's time
  double steady_begin_ = 0.0;   // the steady time from which this gait walks
  // A gait change: the walk in the next gait, and the step over which it takes over.
  std::vector<Walk> following_;  // none or one
  int hand_over_side_ = 0;       // the foot whose heel strike begins it
  double hand_over_strike_ = 0.0;  // that strike, in this gait's steady time
  double hand_over_next_strike_ = 0.0;  // and in the next's
  double hand_over_begin_ = 0.0;   // s, walk time
  double hand_over_duration_ = 0.0;
  double hand_over_toe_off_ = 0.0;  // the fraction of the step at which the other foot lifts
  Swing hand_over_swing_;
  std::optional<TimedCurve<1>> pelvis_height_;   // hip midpoint height over one cycle
  std::optional<LimbChain> legs_[2];
  StanceKnee stance_knee_;
  double swing_lift_[2]{};
  double plant_lead_ = 0.0;  // how far ahead of the hips a heel strikes, model units
  double heel_off_ = 0.0;    // time after heel strike when the heel starts to rise, s
  double toe_off_rise_ = 0.0;  // the foot's pitch about its toe at toe-off, radians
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
