#pragma once
// Motion clips: a BVH capture read as a humanoid and its poses, sampled at any time, and retargeted
// onto another humanoid.
//
// Frames and units. Everything here is in the humanoid frame of skeleton.h (+Y up, +Z forward, +X
// the humanoid's left), lengths in model units, times in seconds, rotations unit quaternions. A BVH
// file is read through a FileFrame (humanoid_xml.h): which file axis points up, which forward, and
// the model units per file unit. With P the signed axis permutation it names (a rotation, since
// the file frame is right-handed), a file vector f becomes scale * P f, and a file rotation R
// becomes P R P^-1: the quaternion (w, v) becomes (w, P v), the same turn about the mapped axis.
//
// A BVH file as a humanoid (read_bvh, bvh.h, reads the text):
//   - rest centres are the summed OFFSETs, the root's rest centre its OFFSET; joint frames are
//     parallel to the file's axes at rest, as the humanoid frame requires;
//   - an End Site becomes a site named "<joint>_end" (the joint's humanoid name) on its joint;
//   - a joint's local rotation is its rotation channels composed left to right, in degrees;
//   - the root's position channels are its position in place of its OFFSET (an axis without a
//     channel keeps the OFFSET's value), so the root translation is that position minus the rest
//     centre; position channels on any other joint are refused (a pose cannot move a joint).
// Joint names are mapped to H-Anim 1.1 names where the file uses the CMU / MotionBuilder names
// (the CMU database in Bruce Hahne's BVH conversion), by where each joint sits and what it turns:
//   Hips HumanoidRoot      LowerBack vl5 (lumbar spine on the pelvis)
//   Spine vt12 (thorax on the lumbar spine)   Spine1 vt1 (the clavicles hang from it, as from vt1)
//   Neck vc7   Neck1 vc4   Head skullbase
//   LeftUpLeg l_hip   LeftLeg l_knee   LeftFoot l_ankle   LeftToeBase l_metatarsal (the ball of the
//     foot, where the toes bend: H-Anim 1.1's most distal foot joint; foot.h takes it as the ball)
//   LeftShoulder l_sternoclavicular   LeftArm l_shoulder   LeftForeArm l_elbow   LeftHand l_wrist
//   and the same for Right / r_.
// Every other name is kept as it is: names that already are H-Anim's, the pelvis's side bones
// (LHipJoint, RHipJoint: no H-Anim joint turns one side of the pelvis) and CMU's two-bone hands
// (LeftFingerBase, LeftHandIndex1, LThumb: not finger joints).
//
// The CMU files (as tests/data/cmu_07_04_walk.bvh): +Y up, the figure facing +Z with its left at
// +X at rest, so FileFrame::hanim()'s axes; lengths in CMU's unit of 1/0.45 inch (subject 7's leg,
// hip to knee to ankle, is 14.3 units: 0.81 m), so FileFrame{SignedAxis::plus_y,
// SignedAxis::plus_z, 0.0254 / 0.45} reads them in metres. Hahne's conversions begin with a
// standing reference frame (every rotation zero but the thighs', neck's, head's and arms', which
// stand it straight), not part of the motion: drop frame 0 before looping a clip. Their floor is only near y = 0: in
// 07_04 the toe bases stand at -0.4 units in frame 0 and the stance feet rise 1.7 units (9.6 cm)
// over the 61-unit walk, a floor sloping 1.6 degrees up along +Z.
//
// A clip samples its frames at any time (Clip::sample):
//   - between frames, rotations are slerped (the short way) and the root translation lerped; a
//     time within clip_frame_snap frames of a frame's time gives that frame exactly;
//   - not looped, time is clamped to [0, duration];
//   - looped, time is taken modulo the duration, and each whole loop adds the loop's travel to the
//     root translation: the last frame's root translation minus the first's, its horizontal (x, z)
//     part only, so a looped walk goes on forward at its own height. A clip that does not end as
//     it begins jumps at the loop in everything but the root's horizontal position.
//
// Retargeting maps poses of a source humanoid onto a target by joint name (H-Anim names on both):
//   - a target joint without a source joint of its name keeps its rest rotation;
//   - each mapped target joint's world rotation is the source joint's world rotation times a fixed
//     rest alignment A, and is then made local to the target's nearest mapped ancestor (the joints
//     between them keep their rest rotations). A is
//       the identity for the root, the skull base and the ankles (skullbase, l_/r_ankle or
//       talocrural): both humanoids face +Z upright and stand flat-footed at rest, so the pelvis,
//       head and feet mean the same at rest whatever the build (a CMU ankle is 3 cm above its ball,
//       the Little's 4% of its height);
//       else the shortest arc turning the target's rest bone onto the source's, the bone running
//       from the joint to its first mapped joint below it (depth first) that is below it in the
//       source too, or, with none, to its first site that the source joint has by the same name;
//       else, with no bone (a hand without fingers), its nearest mapped ancestor's A: a hand
//       continues its forearm.
//     So every target bone between mapped joints points where the source's does: a T-posed
//     capture's arms, hanging as it walks, hang at an arms-down model's sides.
//   - the root translation is ratio * the source's plus (0, height_offset, 0). ratio is the legs'
//     length, target / source, over the legs both humanoids have, a leg being hip to knee plus
//     knee to ankle (the l_/r_ hip, knee, ankle or talocrural rest centres); or the body heights'
//     ratio where they share no leg. height_offset is fixed when the retarget is built, from a
//     reference pose of the source (pass the clip's first frame; the source's rest pose where none
//     is given): it puts the target's lowest foot point in the reference pose at ratio * the
//     source's lowest foot point's height, the ground being y = 0 on both sides. A foot point is the heel or the ball
//     (foot.h) of either foot; where either humanoid lacks feet, its lowest joint centre. Onto
//     itself a humanoid has A the identity, ratio 1 and height_offset 0: its poses come back.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/bvh.h"
#include "strider/motion/humanoid_xml.h"
#include "strider/motion/model_error.h"
#include "strider/motion/pose.h"
#include "strider/motion/raw_humanoid.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"

namespace strider::motion {

// A BVH clip's frames as poses of the humanoid read from it.
struct BvhClipFrames {
  double frame_time = 0.0;                         // seconds
  std::vector<glm::dvec3> root_translations;       // per frame: root position - rest centre, humanoid frame, model units
  std::vector<std::vector<glm::dquat>> rotations;  // per frame, per joint in RawHumanoid depth-first order: local rotations

  std::size_t frame_count() const { return rotations.size(); }
  // Drops the frames before `first` (< frame_count()), as for a capture's reference pose.
  void start_at(std::size_t first);
};

struct BvhHumanoid {
  RawHumanoid humanoid;  // its name the file stem of `source`, its source `source`
  BvhClipFrames frames;
};

// The humanoid and frames of `animation`, by the rules above. Errors (message "source: ..."): an
// invalid `frame` (bad_value), no joints or position channels on a joint other than the root
// (bad_structure). Names are not checked here: Skeleton::build does that (a duplicate after mapping).
Result<BvhHumanoid, ModelError> humanoid_from_bvh(const BvhAnimation& animation, std::string_view source,
                                                  const FileFrame& frame);

// How close to a frame's time (in frames) a sample time is taken as the frame itself.
inline constexpr double clip_frame_snap = 1e-9;

// A clip: poses of one skeleton at a fixed frame time, sampled at any time. Immutable once built;
// any number of threads may sample one clip at once.
class Clip {
 public:
  // Frames must be poses of `skeleton` (validate_pose); at least one; frame_time finite > 0.
  static Result<Clip, std::string> build(SharedSkeleton skeleton, double frame_time, std::vector<Pose> frames);
  // Rotations by joint order; as many root translations as frames.
  static Result<Clip, std::string> build(SharedSkeleton skeleton, const BvhClipFrames& frames);

  const Skeleton& skeleton() const { return *skeleton_; }
  SharedSkeleton shared_skeleton() const { return skeleton_; }
  double frame_time() const { return frame_time_; }
  std::size_t frame_count() const { return frames_.size(); }
  double duration() const;  // (frame_count - 1) * frame_time, seconds
  const Pose& frame(std::size_t index) const { return frames_[index]; }  // index < frame_count()
  // The horizontal root travel of one loop: last frame's root translation - first's, y = 0.
  const glm::dvec3& loop_travel() const { return loop_travel_; }

  // The pose at `time` seconds (the rules above), into `pose`. Throws std::invalid_argument when
  // `pose` is not sized for the skeleton or `time` is not finite. Allocates nothing.
  void sample(double time, bool loop, Pose& pose) const;

 private:
  Clip() = default;
  void interpolate(double frame_position, Pose& pose) const;

  SharedSkeleton skeleton_;
  double frame_time_ = 0.0;
  std::vector<Pose> frames_;
  glm::dvec3 loop_travel_{0.0};
};

// The fewest joints a retarget maps, the root among them: with fewer hardly a limb follows.
inline constexpr std::size_t min_retarget_joints = 6;

// Poses of one humanoid as poses of another (the rules above). Immutable once built; any number of
// threads may apply one retarget at once.
class Retarget {
 public:
  // Errors: no skeleton; the target's root not the source's root by name; fewer than
  // min_retarget_joints target joints with a source joint of their name; a reference pose that is
  // not a pose of the source (validate_pose).
  static Result<Retarget, std::string> build(SharedSkeleton source, SharedSkeleton target);
  static Result<Retarget, std::string> build(SharedSkeleton source, SharedSkeleton target, const Pose& reference);

  // Writes the target pose of `source_pose`. Throws std::invalid_argument when a pose is not sized
  // for its skeleton. Allocates nothing.
  void apply(const Pose& source_pose, Pose& target_pose) const;

  const Skeleton& source() const { return *source_; }
  const Skeleton& target() const { return *target_; }
  std::size_t mapped_joint_count() const;
  double ratio() const { return ratio_; }                  // target leg length / source leg length
  double height_offset() const { return height_offset_; }  // model units of the target

 private:
  // How one target joint's local rotation follows the source.
  struct Link {
    int source = no_parent;        // the source joint of the same name, or no_parent: keeps its rest rotation
    glm::dquat alignment{1.0, 0.0, 0.0, 0.0};          // A
    glm::dquat ancestor_unalignment{1.0, 0.0, 0.0, 0.0};  // the nearest mapped ancestor's A^-1
    // Source joints from the source of the nearest mapped ancestor up to (not including) the common
    // ancestor, and from there down to this joint's source, as ranges of path_.
    std::size_t up_begin = 0, up_end = 0, down_begin = 0, down_end = 0;
  };

  Retarget() = default;
  // Fills links_ from each target joint's source joint (`mapped`, no_parent where none).
  void link(std::span<const int> mapped);
  // Appends to path_ the source joints between `from` (the nearest mapped ancestor's source joint, or
  // no_parent for the root) and link.source, and sets link's ranges.
  void add_path(int from, Link& link);
  // height_offset for `reference`, with ratio_ set and height_offset_ still 0.
  double ground_offset(const Pose& reference) const;

  SharedSkeleton source_;
  SharedSkeleton target_;
  std::vector<Link> links_;  // per target joint
  std::vector<int> path_;
  double ratio_ = 1.0;
  double height_offset_ = 0.0;
};

// A clip played on a humanoid: as it is on its own humanoid, else retargeted onto the other (the
// clip's first frame the retarget's reference pose). Holds the clip's own pose as a workspace, so
// one player serves one caller at a time; sample allocates nothing.
class ClipPlayer {
 public:
  static Result<ClipPlayer, std::string> build(std::shared_ptr<const Clip> clip, const SharedSkeleton& target);

  const Clip& clip() const { return *clip_; }
  // The pose at `time` seconds (Clip::sample's rules) on the target humanoid, into `pose`.
  void sample(double time, bool loop, Pose& pose);

 private:
  explicit ClipPlayer(std::shared_ptr<const Clip> clip) : clip_(std::move(clip)) {}

  std::shared_ptr<const Clip> clip_;
  std::optional<Retarget> retarget_;
  std::optional<Pose> source_pose_;  // the clip's own pose, before it is retargeted
};

}  // namespace strider::motion
