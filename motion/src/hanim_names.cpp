#include "strider/motion/hanim_names.h"

#include <algorithm>
#include <iterator>

namespace strider::motion {
namespace {

constexpr HAnimJointName table[] = {
    {"HumanoidRoot", "humanoid_root"},
    {"sacroiliac", "sacroiliac"},
    {"l_hip", "l_hip"},
    {"l_knee", "l_knee"},
    {"l_ankle", "l_talocrural"},
    {"l_midtarsal", "l_talocalcaneonavicular"},
    {"r_hip", "r_hip"},
    {"r_knee", "r_knee"},
    {"r_ankle", "r_talocrural"},
    {"r_midtarsal", "r_talocalcaneonavicular"},
    {"vl5", "vl5"},
    {"vl4", "vl4"},
    {"vl3", "vl3"},
    {"vl2", "vl2"},
    {"vl1", "vl1"},
    {"vt12", "vt12"},
    {"vt11", "vt11"},
    {"vt10", "vt10"},
    {"vt9", "vt9"},
    {"vt8", "vt8"},
    {"vt7", "vt7"},
    {"vt6", "vt6"},
    {"vt5", "vt5"},
    {"vt4", "vt4"},
    {"vt3", "vt3"},
    {"vt2", "vt2"},
    {"vt1", "vt1"},
    {"vc7", "vc7"},
    {"vc6", "vc6"},
    {"vc5", "vc5"},
    {"vc4", "vc4"},
    {"vc3", "vc3"},
    {"vc2", "vc2"},
    {"vc1", "vc1"},
    {"skullbase", "skullbase"},
    {"l_sternoclavicular", "l_sternoclavicular"},
    {"l_acromioclavicular", "l_acromioclavicular"},
    {"l_shoulder", "l_shoulder"},
    {"l_elbow", "l_elbow"},
    {"l_wrist", "l_radiocarpal"},
    {"r_sternoclavicular", "r_sternoclavicular"},
    {"r_acromioclavicular", "r_acromioclavicular"},
    {"r_shoulder", "r_shoulder"},
    {"r_elbow", "r_elbow"},
    {"r_wrist", "r_radiocarpal"},
};

}  // namespace

std::span<const HAnimJointName> hanim_joint_names() { return table; }

std::optional<std::string_view> hanim_2_0_name(std::string_view hanim_1_1_name) {
  const auto entry = std::find_if(std::begin(table), std::end(table),
                                  [&](const HAnimJointName& names) { return names.hanim_1_1 == hanim_1_1_name; });
  if (entry == std::end(table)) return std::nullopt;
  return entry->hanim_2_0;
}

std::optional<std::string_view> hanim_1_1_name(std::string_view hanim_2_0_name) {
  const auto entry = std::find_if(std::begin(table), std::end(table),
                                  [&](const HAnimJointName& names) { return names.hanim_2_0 == hanim_2_0_name; });
  if (entry == std::end(table)) return std::nullopt;
  return entry->hanim_1_1;
}

std::optional<int> find_hanim_joint(const Skeleton& skeleton, std::string_view name) {
  if (const auto joint = skeleton.find_joint(name)) return joint;
  for (const auto other : {hanim_2_0_name(name), hanim_1_1_name(name)}) {
    if (!other || *other == name) continue;
    if (const auto joint = skeleton.find_joint(*other)) return joint;
  }
  return std::nullopt;
}

}  // namespace strider::motion
