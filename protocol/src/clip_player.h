#pragma once
// A loaded humanoid's clip played on a humanoid: as it is when the clip is the humanoid's own, else
// retargeted onto it (clip.h). Each player has its own workspace, so one player serves one caller.

#include <memory>
#include <optional>

#include "fields.h"
#include "strider/motion/clip.h"
#include "strider/motion/pose.h"
#include "strider/protocol/humanoid_registry.h"

namespace strider::protocol {

class ClipPlayer {
 public:
  // A retarget that cannot be built is blamed on `field`, the request's clip.
  ClipPlayer(std::shared_ptr<const motion::Clip> clip, const motion::SharedSkeleton& skeleton, const Field& field);

  const motion::Clip& clip() const { return *clip_; }
  // The pose at `time` seconds, into `pose` (sized for the humanoid played on). Allocates nothing.
  void sample(double time, bool loop, motion::Pose& pose);

 private:
  std::shared_ptr<const motion::Clip> clip_;
  std::optional<motion::Retarget> retarget_;
  std::optional<motion::Pose> source_pose_;  // the clip's own pose, before it is retargeted
};

// The clip of the humanoid that `field` names: not_found when there is no such humanoid or it has no clip.
std::shared_ptr<const motion::Clip> clip_of(const Field& field, const HumanoidRegistry& humanoids);

}  // namespace strider::protocol
