#pragma once
// Procedural walking (thesis 4.2): from resolved locomotion parameters, the feet and pelvis of a
// walk, the gait determinants on the pelvis, legs solved by the SRS limb solver, arms swinging
// against the legs and the spine turning against the pelvis.
//
// The walk starts with the left heel striking at time 0 and goes on at constant parameters along a
// ground path (or straight ahead along +Z from the origin). The pose at a time is a function of the
// humanoid, the parameters, the path and that time alone: frames may be taken at any time, in any
// order, on any machine. Frames and units: skeleton.h; times in seconds; phases are fractions of the
// gait cycle from the foot's heel strike.
//
// A stance goes over Perry's three rockers (foot.h has the heel and ball points): the heel strikes
// with the foot pitched toes-up and the foot rolls about the heel to flat (heel rocker, to foot
// flat at 16% of the stance); the shank rolls over the flat foot (ankle rocker); from heel-off (52%
// of the stance) the heel rises about the ball until toe-off (forefoot rocker). The swing carries
// the ankle along a Cardinal-spline path, traversed by the double interpolant (thesis figures 4.8
// and 4.9), from the toe-off ankle to the next heel strike, leaving and arriving at the speed and in
// the direction of the rocker it joins, while the foot's pitch turns from its toe-off pitch to its
// strike pitch; its lift is fitted so that the swing knee peaks at its normal flexion.
//
// That fit (each swing's lift, and the stance knee's flexion at the strike that leaves the swing
// room) is a property of the humanoid and the gait: it is found on the gait's walk straight ahead,
// and the gait's walks along every path take it. A process-wide cache keeps the fits of the last
// 1,024 (humanoid, gait) pairs built (direct-mapped: a new pair may displace an older one), so that
// walks of one gait on many paths cost a fraction of the first. What it holds never changes a walk.
// Likewise the walks of one humanoid share what they read of it (its limb chains, feet and rest
// geometry), read once while any of them lives.
//
// The pelvis rides on the leading leg, the one whose heel struck last: its height is where that leg
// reaches its foot with the knee at the stance flexion curve (flexing to `stance_knee_flexion` in
// loading response, nearly straight in terminal stance). The trailing leg's heel rises (terminal
// stance) at the rate that brings the pelvis, at the other heel's strike, to the height that leg
// takes over at, in value and rate; in pre-swing the trailing heel rises as far as the leg needs to
// reach its foot with the knee flexing towards toe-off. So every joint angle is continuous in value
// and rate through contact, foot flat, heel-off, toe-off and the swing.
//
// That needs a forefoot long enough for the step: at toe-off the hip must be nearer the planted ball
// than the leg's longest reach plus the ankle-to-ball distance, by some 3% for the knee to flex into
// toe-off (the Little: 0.971 of it, LongLegs 0.928, at the default step). A ball some 8% of body
// height ahead of the ankle, a human's, gives that. Where the forefoot is shorter (BoxMan's 5.2%:
// 1.033 of the reach; JinLOA1's 2.7%: 1.080), the trailing leg is short of its foot through
// pre-swing: it keeps its knee's least flexion there, as a swinging leg does, so that the knee is
// continuous through toe-off, and the reported ball leaves its place.
//
// Knee flexions here are measured from the rest pose: on a humanoid whose knees rest bent (the
// Little's, 18 degrees) the curve has the shape it has from straight, offset by that bend.

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "strider/motion/curve.h"
#include "strider/motion/foot.h"
#include "strider/motion/gait_parameters.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"
#include "strider/motion/timed_curve.h"

namespace strider::motion {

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

// Which of a foot's contact points are on the ground.
struct FootContact {
  bool heel = false;
  bool ball = false;
};
using FootContacts = std::array<FootContact, 2>;  // left, right

class Walk {
 public:
  // `ground_path` is a curve in the ground plane, its points (x, z) in the humanoid frame; the walk
  // follows it from its start, and straight on along its end tangent past its end. The humanoid
  // needs H-Anim legs (l/r hip, knee, ankle, a joint or site for the ball of each foot) and a
  // HumanoidRoot; arms and spine are used if present.
  static Result<Walk, std::string> build(SharedSkeleton skeleton, const ResolvedGait& gait,
                                         std::optional<Curve<2>> ground_path = std::nullopt, WalkEnds ends = {},
                                         std::span<const GaitChange> changes = {});

  // This walk with a further gait change after its own: sample for sample the walk that build makes
  // with `change` after the changes this one was built with, its stop planned anew after it, at the
  // cost of one gait's build. The walks of the gaits before are shared with this one, not copied.
  // Errors: build's for a change.
  Result<Walk, std::string> with_change(const GaitChange& change) const;

  // Writes the pose at `time` (s) into `pose`, which must be sized for the skeleton, and which of
  // the feet's contact points are on the ground. Allocates nothing. Without WalkEnds::from_standing
  // the walk is under way at time 0 (the left heel strikes); with it the humanoid stands until 0 and
  // has its first heel strike at start_duration().
  void sample(double time, Pose& pose, FootContacts& contacts) const;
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
  // The heel and ball of each foot (0 left, 1 right).
  const FootPoints& foot(int side) const { return rig_->feet[side]; }
  // The times of a stance's events after its heel strike, s (the left foot's; the right's are the
  // same): foot flat, heel-off, and toe-off (the stance time).
  double foot_flat_time() const { return foot_flat_; }
  double heel_off_time() const { return strides_[0].heel_off; }

  // The heap bytes the walk holds: its curves (ground path, strides, swings) and the walks in the
  // gaits of its changes (which walks made by with_change from one another share); not the Walk
  // object itself, nor the shared skeleton, nor what the walks of that skeleton share of it (its
  // limb chains, feet and rest geometry).
  std::size_t memory_bytes() const;

 private:
  struct Ground {
    glm::dvec3 point{0.0};    // on the ground, y = 0
    glm::dvec3 forward{0.0, 0.0, 1.0};
    glm::dvec3 left{1.0, 0.0, 0.0};
    double heading = 0.0;     // radians about +Y from +Z
    glm::dquat turn{1.0, 0.0, 0.0, 0.0};  // the heading's turn about +Y
  };
  // A foot flat on the ground: its ankle, and the turn of its heading.
  struct Plant {
    glm::dvec3 ankle{0.0};
    glm::dquat heading{1.0, 0.0, 0.0, 0.0};
  };
  // A foot's place and how it moves, as a swing leaves or meets it.
  struct FootMotion {
    glm::dvec3 ankle{0.0};
    glm::dvec3 velocity{0.0};      // model units/s
    glm::dquat heading{1.0, 0.0, 0.0, 0.0};
    double pitch = 0.0;            // radians about the foot's lateral axis, > 0 toes down, < 0 toes up
    double ankle_angle = 0.0;      // dorsiflexion from rest: the shank's forward lean less the pitch, radians
    double ankle_rate = 0.0;       // radians/s
  };
  // Where the body is at one time: the hips, the pelvis's turns, the arm swing and both feet.
  struct Body {
    Ground ground;          // under the hips
    glm::dvec3 hips{0.0};   // the hip midpoint
    double rotation = 0.0;  // pelvic rotation and tilt, radians
    double tilt = 0.0;
    glm::dquat pelvis{1.0, 0.0, 0.0, 0.0};  // the heading, rotation and tilt as one turn
    double arm_swing = 0.0;
    glm::dvec3 ankle[2]{};
    glm::dquat foot[2]{};
    double pitch[2]{};
    FootContacts contacts{};
  };
  // A swing of one foot from one FootMotion to another: the ankle's path, in (forward from the
  // start, rise above the landing's flat ankle), the distance along it over time, and the ankle's
  // dorsiflexion, from which the foot's pitch follows the shank.
  struct Swing {
    std::optional<Curve<2>> path;
    std::optional<DistanceCurve> distance;
    std::optional<TimedCurve<1>> ankle;
    double span = 0.0;      // the path's forward extent
    double lift = 0.0;      // its highest rise
    double duration = 0.0;  // s
    bool leaves_flat = false;  // from standing
    bool lands_flat = false;   // to standing
  };
  // One side's steady stride: its stance knee, its foot's pitch over the stance, and its swing.
  struct Stride {
    std::optional<TimedCurve<1>> knee;   // flexion from rest, s from the heel strike to the other's
    std::optional<TimedCurve<1>> pitch;  // s from the heel strike to toe-off
    Swing swing;
    double heel_off = 0.0;      // s after the strike
    bool swing_straightens = false;  // its knee, before the strike, however fast the swing is made
    FootMotion toe_off;         // of the first cycle
    FootMotion strike;          // the next heel strike's, of the first cycle
    glm::dvec3 lift_offset{0.0};    // rolled_offset at toe-off and at the strike
    glm::dvec3 strike_offset{0.0};
  };

  // What a steady walk fits to its gait: the knee's flexion at the heel strike, and each swing's
  // lift and the fraction of it at which the ankle is fastest.
  struct SwingFit {
    double strike_flexion = 0.0;
    double lift[2]{};
    double fastest[2]{};
    bool straightens[2]{};  // Stride::swing_straightens
    int lowest_at[2]{};     // the sample of each loading response where the pelvis is lowest (plan_strides)
  };
  class SwingFits;  // walk.cpp: the cache of the fits of (humanoid, gait) pairs
  // What a walk reads from its skeleton: the legs, feet, arms and spine and their rest geometry.
  struct SolePoint {  // for clear_of_ground: a heel or ball as r cos(pitch + phase) above the ankle
    double radius = 0.0;
    double phase = 0.0;
    double rest_height = 0.0;  // above the ground at rest
  };
  struct Rig {
    SharedSkeleton skeleton;
    std::optional<LimbChain> legs[2];
    FootPoints feet[2];
    int root = 0;
    glm::dvec3 hips_to_root{0.0};     // rest, humanoid frame
    glm::dvec3 hip_offset[2]{};       // each hip from the hip midpoint, rest
    double thigh[2]{};
    double shank[2]{};
    double rest_flexion[2]{};         // the angle between thigh and shank at rest, radians
    double rest_lean[2]{};            // the shank's forward lean at rest, radians
    double least_flexion = 0.0;       // from rest: what every knee keeps, away from full extension
    double straightening_reach[2]{};  // beyond this hip-to-ankle distance within_reach pulls the ankle in
    SolePoint sole_points[2][2]{};    // per side: heel, ball
    int spine[2]{-1, -1};             // vl5, vt6
    int shoulder[2]{-1, -1};
    int elbow[2]{-1, -1};
    glm::dquat arm_hang[2]{};         // turns each rest upper arm to hang down
    glm::dquat elbow_bend[2]{};       // each elbow's relaxed flexion
  };
  class Rigs;       // walk.cpp: the cache of the rigs of the skeletons walking

  Walk() = default;
  static Result<Walk, std::string> build_steady(SharedSkeleton skeleton, const ResolvedGait& gait,
                                                const std::optional<Curve<2>>& ground_path);
  static Result<Walk, std::string> steady_walk(SharedSkeleton skeleton, const ResolvedGait& gait,
                                               const std::optional<Curve<2>>& ground_path, const SwingFit* fit);
  std::optional<std::string> read_skeleton();
  static Result<std::shared_ptr<const Rig>, std::string> rig_of(const SharedSkeleton& skeleton);
  std::optional<std::string> plan_strides(double strike_flexion, const SwingFit* fit);
  std::optional<std::string> plan_start();
  std::optional<std::string> plan_stop();
  std::optional<std::string> change_gait(const GaitChange& change);
  std::optional<std::string> hand_over(double time, Walk& next);
  std::optional<std::string> stop_at_or_after(double asked);
  void forget_stop();
  std::optional<std::string> fit_swing(int side, double& lift, double& fastest);
  std::optional<std::string> make_swing(int side, double lift, double fastest);
  static std::optional<std::string> build_swing(Swing& swing, const FootMotion& from, double base, const FootMotion& to,
                                                double duration, double lift, double fastest);

  double steady_time(double time) const;
  Body steady_body(double time) const;
  Body start_body(double time) const;
  Body stop_body(double since_stop) const;
  const Walk& last_gait() const { return changed_.empty() ? *this : *changed_.back(); }
  Body gait_body(double time) const;
  double hand_over_progress(double since, const Walk& next) const;
  Body hand_over_body(double since, const Walk& next) const;
  void pose_body(const Body& body, Pose& pose) const;

  Ground ground_at(double steady_distance) const;
  double lateral_at(double time) const;
  double pelvic_rotation_at(double time) const;
  double pelvic_tilt_at(double time) const;
  double arm_swing_at(double time) const;
  static glm::dquat pelvis_turn(double heading, double rotation, double tilt);
  glm::dvec3 hip_of(int side, const glm::dvec3& hips, const glm::dquat& pelvis) const;

  struct FootPhase {
    double strike;        // the steady time of the side's last heel strike
    double since_strike;  // how long ago it was, >= 0
  };
  FootPhase foot_phase(int side, double time) const;
  int leading_side(double time) const;
  Plant plant_of(int side, double strike) const;
  glm::dvec3 rolled_ankle(int side, const Plant& plant, double pitch) const;
  glm::dvec3 rolled_offset(int side, double pitch) const;
  glm::dvec3 rolled_velocity(int side, const Plant& plant, double pitch, double pitch_rate) const;
  double knee_reach(int side, double flexion) const;
  double reaching_height(int side, const glm::dvec3& hips, const glm::dquat& pelvis, const glm::dvec3& ankle,
                         double reach) const;
  double riding_height(int side, const glm::dvec3& hips, const glm::dquat& pelvis, const glm::dvec3& ankle,
                       double flexion) const;
  double pitch_to_reach(int side, const Plant& plant, const glm::dvec3& hip, double reach) const;
  double shank_lean(int side, const glm::dvec3& hip, const glm::dvec3& ankle, const glm::dvec3& forward) const;
  double leading_height(int side, double time, double pitch) const;
  // The leading leg of `side` at a steady time, its foot's pitch aside: the hips (height aside), the
  // pelvis's turn, the foot's plant and the stance knee's flexion.
  struct LeadingLeg {
    int side;
    glm::dvec3 hips;
    glm::dvec3 forward;  // the ground's, under the hips
    glm::dquat pelvis;
    Plant plant;
    double flexion;
  };
  LeadingLeg leading_leg(int side, double time) const;
  LeadingLeg leading_leg(int side, double time, const Plant& plant) const;  // the foot's plant known
  double leading_height(const LeadingLeg& leg, double pitch) const;
  // The hip of `side` at steady `time`, the pelvis riding on the leading leg, and the ground's
  // forward direction under the hips.
  struct SteadyHip {
    glm::dvec3 hip;
    glm::dvec3 forward;
  };
  SteadyHip steady_hip(int side, double time) const;
  FootMotion stance_motion(int side, double time) const;
  FootMotion strike_at(int side, double strike) const;
  FootMotion strike_on(int side, const Plant& plant) const;
  template <class BodyAt>
  FootMotion lift_off(BodyAt body_at, int side, double at, const glm::dquat& heading) const;
  glm::dvec3 swing_ankle(const Swing& swing, double since_lift, const FootMotion& from, const FootMotion& to,
                         double base) const;
  double clear_of_ground(int side, double height, double pitch) const;
  glm::dvec3 within_reach(int side, const glm::dvec3& hip, const glm::dvec3& ankle) const;
  void place_rolled(int side, const Plant& plant, double pitch, Body& body) const;
  void place_swinging(int side, const Swing& swing, double since_lift, const FootMotion& from, const FootMotion& to,
                      double base, Body& body) const;
  void pitch_swinging(int side, const Swing& swing, double since_lift, const glm::dvec3& hip, const glm::dvec3& forward,
                      Body& body, double correction = 0.0) const;

  SharedSkeleton skeleton_;
  ResolvedGait gait_;
  std::optional<Curve<2>> ground_path_;
  WalkEnds ends_;

  // The skeleton's legs, feet, arms and spine, as every walk of it reads them: built once per
  // skeleton and shared by its walks (Rigs, walk.cpp).
  std::shared_ptr<const Rig> rig_;

  // The steady gait.
  double foot_side_[2]{};       // each ankle's lateral offset from the path: half the step width
  double plant_lead_ = 0.0;     // how far ahead of the hips a flat foot's ankle is at its heel strike
  double foot_flat_ = 0.0;      // s after the heel strike
  double strike_pitch_ = 0.0;   // radians toes up at the heel strike
  double strike_pitch_rate_ = 0.0;  // radians/s towards flat
  double pelvis_ceiling_ = 0.0;     // the highest the hip midpoint rises, model units
  Stride strides_[2];
  SwingFit swing_fit_;              // as found or as taken from the gait's straight walk

  // Starts, stops and gait changes.
  double start_duration_ = 0.0;
  double start_travel_ = 0.0;     // how far the hips go during the first step
  double distance_offset_ = 0.0;  // steady distance minus distance along the ground path
  Swing start_swing_;             // the right foot's first step, from standing
  FootMotion start_stand_;        // where it stands before
  int stop_side_ = 0;             // the foot whose heel strike begins the stop
  double stop_strike_ = 0.0;      // its steady time
  double stop_begin_ = 0.0;       // the same, as a time of the walk
  double stop_duration_ = 0.0;
  Swing stop_swing_;              // the other foot, from its toe-off to beside it
  FootMotion stop_lift_off_;
  FootMotion stop_beside_;
  double steady_shift_ = 0.0;     // steady time minus the walk's time
  double steady_begin_ = 0.0;     // the steady time from which this gait walks
  // Gait changes, in a walk as build or with_change make it: the walks in the gaits of its changes,
  // in order, each taking over from the one before (this one the first), immutable and shared with
  // the walks made from this one. Their own lists are empty. The last gait's walk has the stop.
  std::vector<std::shared_ptr<const Walk>> changed_;
  // The step over which the next gait's walk takes over from this one.
  int hand_over_side_ = 0;        // the foot whose heel strike begins it
  double hand_over_strike_ = 0.0;       // that strike, in this gait's steady time
  double hand_over_next_strike_ = 0.0;  // and in the next's
  double hand_over_begin_ = 0.0;  // s, walk time
  double hand_over_duration_ = 0.0;
  double hand_over_toe_off_ = 0.0;  // the fraction of the step at which the other foot lifts
  Swing hand_over_swing_;
  FootMotion hand_over_lift_off_;
};

}  // namespace strider::motion
