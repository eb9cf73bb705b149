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
  Character(std::string humanoid_name, WalkSpec walk_spec, motion::Walk built)
      : humanoid(std::move(humanoid_name)),
        spec(std::move(walk_spec)),
        walk(std::move(built)),
        pose(walk.skeleton()),
        world(walk.skeleton()) {}

  std::string humanoid;
  WalkSpec spec;  // the walk is built from it, gait changes and all
  motion::Walk walk;
  motion::Pose pose;
  motion::WorldPose world;
};

}  // namespace strider::protocol
