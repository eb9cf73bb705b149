#pragma once
// A stream's character: what it was asked to walk, the walk built from that, and its workspaces.

#include <string>
#include <utility>

#include "strider/motion/pose.h"
#include "strider/motion/walk.h"
#include "strider/protocol/stream.h"
#include "walk_fields.h"

namespace strider::protocol {

struct WalkStream::Character {
  Character(std::string humanoid_name, motion::GroundPlacement where, std::string key, WalkSpec walk_spec,
            motion::Walk built)
      : humanoid(std::move(humanoid_name)),
        placement(where),
        walk_key(std::move(key)),
        spec(std::move(walk_spec)),
        walk(std::move(built)),
        sampled(walk.skeleton()),
        pose(walk.skeleton()),
        world(walk.skeleton()) {}

  std::string humanoid;
  motion::GroundPlacement placement;  // where the walk is put
  std::string walk_key;  // the same for characters of the same walk, which is built once for them
  WalkSpec spec;         // the walk is built from it, gait changes and all
  motion::Walk walk;
  motion::Pose sampled;  // the walk's pose, before it is placed
  motion::FootContacts contacts;  // which of the feet's contact points are down, sampled with it
  // Of the first character of a walk: the frame's rotations of every joint but the root, encoded
  // once for every character of the walk (placing a walk turns its root only).
  std::string encoded_rotations;
  motion::Pose pose;     // placed
  motion::WorldPose world;
};

}  // namespace strider::protocol
