#pragma once
// A loaded humanoid's clip, named by a request's field, and its player on a humanoid (clip.h).

#include <memory>

#include "fields.h"
#include "strider/motion/clip.h"
#include "strider/protocol/humanoid_registry.h"

namespace strider::protocol {

// The clip of the humanoid that `field` names: not_found when there is no such humanoid or it has no clip.
std::shared_ptr<const motion::Clip> clip_of(const Field& field, const HumanoidRegistry& humanoids);

// `clip` played on `skeleton`; a retarget that cannot be built is blamed on `field`, the request's clip.
motion::ClipPlayer player_of(std::shared_ptr<const motion::Clip> clip, const motion::SharedSkeleton& skeleton,
                             const Field& field);

}  // namespace strider::protocol
