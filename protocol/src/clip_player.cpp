#include "clip_player.h"

#include <string>
#include <utility>

#include "fault.h"

namespace strider::protocol {

ClipPlayer::ClipPlayer(std::shared_ptr<const motion::Clip> clip, const motion::SharedSkeleton& skeleton, const Field& field)
    : clip_(std::move(clip)) {
  if (&clip_->skeleton() == skeleton.get()) return;
  auto retarget = motion::Retarget::build(clip_->shared_skeleton(), skeleton, clip_->frame(0));
  if (!retarget) field.reject(joined("cannot retarget the clip onto the humanoid: ", retarget.error()));
  retarget_.emplace(std::move(retarget).value());
  source_pose_.emplace(clip_->skeleton());
}

void ClipPlayer::sample(double time, bool loop, motion::Pose& pose) {
  if (!retarget_) return clip_->sample(time, loop, pose);
  clip_->sample(time, loop, *source_pose_);
  retarget_->apply(*source_pose_, pose);
}

std::shared_ptr<const motion::Clip> clip_of(const Field& field, const HumanoidRegistry& humanoids) {
  const std::string& name = field.string();
  if (!humanoids.find(name)) field.not_found(joined("no humanoid named ", Json(name).dump()));
  auto clip = humanoids.find_clip(name);
  if (!clip) field.not_found(joined("the humanoid ", Json(name).dump(), " has no clip: load a BVH file for one"));
  return clip;
}

}  // namespace strider::protocol
