#pragma once
// H-Anim joint names across versions: H-Anim 1.1 (and 2001), which the library's rules and the
// thesis's Little use, and H-Anim 2.0 (ISO/IEC 19774-1:2019), which later X3D files use.
//
// The table holds the joints the library finds by name: the root, the spine, the legs and the arms.
// Most are spelled alike in both versions (sacroiliac, l_hip, l_knee, l_shoulder, l_elbow, the
// vertebrae vl5 … vc1, skullbase); those renamed are
//   HumanoidRoot → humanoid_root, l_ankle → l_talocrural, l_wrist → l_radiocarpal,
//   l_midtarsal → l_talocalcaneonavicular (the ankle's child joint in 2.0's hierarchy),
// and the same for r_. A skeleton keeps the names its file spells; find_hanim_joint finds a joint
// by either spelling.

#include <optional>
#include <span>
#include <string_view>

#include "strider/motion/skeleton.h"

namespace strider::motion {

struct HAnimJointName {
  std::string_view hanim_1_1;  // also H-Anim 2001's
  std::string_view hanim_2_0;
};

// Every entry of the table, the root first.
std::span<const HAnimJointName> hanim_joint_names();

// The other version's spelling of `name`: its 2.0 name for a 1.1 name, its 1.1 name for a 2.0 name
// (the same name where both versions spell it alike); nothing for a name not in the table.
std::optional<std::string_view> hanim_2_0_name(std::string_view hanim_1_1_name);
std::optional<std::string_view> hanim_1_1_name(std::string_view hanim_2_0_name);

// The joint named `name` in either version's spelling: `name` itself first, then its other spelling.
std::optional<int> find_hanim_joint(const Skeleton& skeleton, std::string_view name);

}  // namespace strider::motion
