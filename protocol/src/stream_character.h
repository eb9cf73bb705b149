#pragma once
// A stream's character: what it was asked to do (walk, or play a clip looped), what was built from
// that, and its workspaces.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "clip_player.h"
#include "frame_coding.h"
#include "strider/motion/foot.h"
#include "strider/motion/pose.h"
#include "strider/motion/walk.h"
#include "strider/protocol/stream.h"
#include "walk_fields.h"

namespace strider::protocol {

struct WalkStream::Character {
  // A walking character.
  Character(std::string humanoid_name, motion::GroundPlacement where, std::string key, WalkSpec walk_spec,
            motion::Walk built)
      : humanoid(std::move(humanoid_name)),
        placement(where),
        walk_key(std::move(key)),
        spec(std::move(walk_spec)),
        walk(std::make_shared<const motion::Walk>(std::move(built))),
        skeleton(walk->shared_skeleton()),
        feet{walk->foot(0), walk->foot(1)},
        sampled(*skeleton),
        pose(*skeleton),
        world(*skeleton) {}

  // A character playing a clip, looped; `clip_feet` are its humanoid's, for the contact points.
  Character(std::string humanoid_name, motion::GroundPlacement where, std::string key, std::string clip_name,
            motion::ClipPlayer player, motion::SharedSkeleton humanoid_skeleton, std::array<motion::FootPoints, 2> clip_feet)
      : humanoid(std::move(humanoid_name)),
        placement(where),
        walk_key(std::move(key)),
        clip_humanoid(std::move(clip_name)),
        clip(std::move(player)),
        skeleton(std::move(humanoid_skeleton)),
        feet(clip_feet),
        sampled(*skeleton),
        pose(*skeleton),
        world(*skeleton) {}

  // The pose at `time` seconds, before it is placed, into `sampled` and `contacts` (a clip's: none
  // down, a capture does not say which points bear weight).
  void sample(double time) {
    if (walk) return walk->sample(time, sampled, contacts);
    clip->sample(time, true, sampled);
  }

  // The heap bytes the character holds, as WalkStream::memory_bytes counts them, but for its walk.
  std::size_t memory_bytes() const;

  std::string humanoid;
  motion::GroundPlacement placement;  // where the walk or clip is put
  std::string walk_key;  // the same for characters of the same walk or clip, which is sampled once for them
  WalkSpec spec;         // a walking character's: the walk is built from it, gait changes and all
  // A walking character's; characters of the same walk share it.
  std::shared_ptr<const motion::Walk> walk;
  std::string clip_humanoid;         // a clip character's: the humanoid whose clip it plays
  std::optional<motion::ClipPlayer> clip;    // a clip character's
  motion::SharedSkeleton skeleton;
  std::array<motion::FootPoints, 2> feet;
  motion::Pose sampled;  // the walk's or clip's pose, before it is placed
  motion::FootContacts contacts;  // which of the feet's contact points are down, sampled with it
  // Of the first character of a walk: the frame's rotations of every joint but the root, encoded
  // once for every character of the walk (placing a walk turns its root only).
  std::string encoded_rotations;
  // Delta frames: the tracks of the character's root translation and rotation, and of the first
  // character of a walk, those of the other joints and its workspace for their segment.
  coding::RootTrack root_track;
  coding::JointTrack root_rotation_track;
  std::vector<coding::JointTrack> rotation_tracks;
  std::vector<std::uint32_t> rotation_residuals;
  std::vector<std::uint8_t> rotations_whole;
  motion::Pose pose;     // placed
  motion::WorldPose world;
};

}  // namespace strider::protocol
