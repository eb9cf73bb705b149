#include "clip_player.h"

#include <string>
#include <utility>

#include "fault.h"

namespace strider::protocol {

std::shared_ptr<const motion::Clip> clip_of(const Field& field, const HumanoidRegistry& humanoids) {
  const std::string& name = field.string();
  if (!humanoids.find(name)) field.not_found(joined("no humanoid named ", quote(name)));
  auto clip = humanoids.find_clip(name);
  if (!clip) field.not_found(joined("the humanoid ", quote(name), " has no clip: load a BVH file for one"));
  return clip;
}

motion::ClipPlayer player_of(std::shared_ptr<const motion::Clip> clip, const motion::SharedSkeleton& skeleton,
                             const Field& field) {
  auto player = motion::ClipPlayer::build(std::move(clip), skeleton);
  if (!player) field.reject(joined("cannot retarget the clip onto the humanoid: ", player.error()));
  return std::move(player).value();
}

}  // namespace strider::protocol
