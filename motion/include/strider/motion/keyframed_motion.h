#pragma once
// Low-level motion (thesis 4.1): position curves for the pelvis, ankles and wrists, each moved along
// by a distance-over-time curve (the double interpolant), keyframed angles for the joints inverse
// kinematics does not solve, and the limbs solved by the SRS solver to reach their end effectors.
//
// A KeyframedMotionSpec holds the inputs (knots, times, values, tensions, interpolation kinds), so
// that it can be edited and saved again; KeyframedMotion::build checks it against a skeleton and
// makes the curves. The pose at a time is a function of the skeleton, the spec and that time alone.
// Frames and units: skeleton.h; times in seconds; Euler angles as joint_limits.h.

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/curve.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"
#include "strider/motion/timed_curve.h"

namespace strider::motion {

// A Cardinal-spline path through knots (Curve::cardinal), humanoid frame, model units.
struct PathSpec {
  std::vector<glm::dvec3> knots;
  double tension = 0.0;
  bool operator==(const PathSpec&) const = default;
};

// How far along its path a point is over time (DistanceCurve): distance keys S(t) as a Cardinal
// spline (TimedCurve::cardinal with `tension`), or velocity keys V(t) linear between them and
// integrated from S = 0 at the first key (`tension` unused, and must be 0).
struct DistanceSpec {
  enum class Kind { distance, velocity };
  Kind kind = Kind::distance;
  std::vector<double> times;
  std::vector<double> values;  // model units, or model units per second
  double tension = 0.0;
  bool operator==(const DistanceSpec&) const = default;
};

// Unit quaternions over time (RotationTrack).
struct RotationTrackSpec {
  std::vector<double> times;
  std::vector<glm::dquat> rotations;
  RotationTrack::Interpolation interpolation = RotationTrack::Interpolation::squad;
  bool operator==(const RotationTrackSpec&) const = default;
};

// Euler angles (x, y, z) over time as a Cardinal spline (TimedCurve::cardinal), radians; each
// sample is turned into rotation_from_euler of the interpolated angles.
struct EulerTrackSpec {
  std::vector<double> times;
  std::vector<glm::dvec3> angles;
  double tension = 0.0;
  bool operator==(const EulerTrackSpec&) const = default;
};

// A joint centre moving along `path` by `distance`, in world; with `orientation`, the joint's frame
// in world too.
struct TrajectorySpec {
  PathSpec path;
  DistanceSpec distance;
  std::optional<RotationTrackSpec> orientation;
  bool operator==(const TrajectorySpec&) const = default;
};

// How an effector's limb chooses its swivel (limb_ik.h): automatic, pole (a point in world) or
// angle. `closest` depends on the previous frame, which a function of time alone has not.
struct SwivelSpec {
  SwivelMode mode = SwivelMode::automatic;
  glm::dvec3 pole{0.0};
  double angle = 0.0;
  bool operator==(const SwivelSpec&) const = default;
};

// The limb's end joint (ankle or wrist) follows `trajectory`; with an orientation the goal is a
// pose goal, else a position goal and the end joint keeps its rest rotation.
struct EffectorSpec {
  TrajectorySpec trajectory;
  SwivelSpec swivel;
  bool operator==(const EffectorSpec&) const = default;
};

using JointChannelSpec = std::variant<EulerTrackSpec, RotationTrackSpec>;

struct KeyframedMotionSpec {
  double duration = 0.0;  // seconds, > 0
  // The root joint's (HumanoidRoot's) centre and orientation in world; without it the root stays at
  // rest, without its orientation the root's rotation is identity (or its joint channel's).
  std::optional<TrajectorySpec> pelvis;
  std::map<Limb, EffectorSpec> effectors;
  // Local rotations of joints by name; none on a joint an effector's limb solves.
  std::map<std::string, JointChannelSpec> joints;
  bool operator==(const KeyframedMotionSpec&) const = default;
};

class KeyframedMotion {
 public:
  // Errors: no skeleton; a duration not finite and positive; a limb the skeleton lacks; an unknown
  // joint; a channel on a joint a limb solves, or on the root when the pelvis has an orientation; a
  // swivel mode of `closest` or a non-finite pole or angle; a tension on velocity keys; a curve its
  // factory rejects. Each message names the part of the spec at fault.
  static Result<KeyframedMotion, std::string> build(SharedSkeleton skeleton, KeyframedMotionSpec spec);

  // Writes the pose at `time`, clamped to [0, duration] (NaN to 0), into `pose`: every joint at rest
  // but for the root from the pelvis (root_translation = pelvis point - the root's rest centre), the
  // joint channels, then each effector's limb solved for its world goal. Allocates nothing. Throws
  // std::invalid_argument when `pose` is not sized for the skeleton.
  void sample(double time, Pose& pose) const;

  double duration() const { return spec_.duration; }
  const KeyframedMotionSpec& spec() const { return spec_; }
  const Skeleton& skeleton() const { return *skeleton_; }

 private:
  struct Trajectory {
    DoubleInterpolant centre;
    std::optional<RotationTrack> orientation;
  };
  struct Effector {
    LimbChain chain;
    Trajectory trajectory;
    LimbOptions options;
  };
  struct Channel {
    int joint = 0;
    std::variant<TimedCurve<3>, RotationTrack> curve;
  };

  KeyframedMotion() = default;
  static Result<Trajectory, std::string> make_trajectory(const TrajectorySpec& spec);

  SharedSkeleton skeleton_;
  KeyframedMotionSpec spec_;
  std::optional<Trajectory> pelvis_;
  std::vector<Effector> effectors_;
  std::vector<Channel> channels_;
};

}  // namespace strider::motion
