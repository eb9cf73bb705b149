#include "strider/motion/foot.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "strider/motion/hanim_names.h"

namespace strider::motion {
namespace {

bool moves_with(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = joint; j != no_parent; j = skeleton.parents()[static_cast<std::size_t>(j)]) {
    if (j == ancestor) return true;
  }
  return false;
}

// The first of `names` (after the side's prefix) that is a site moving with the ankle.
std::optional<int> site_of(const Skeleton& skeleton, int ankle, const std::string& prefix,
                           std::initializer_list<std::string_view> names) {
  for (std::string_view name : names) {
    for (std::size_t i = 0; i < skeleton.sites().size(); ++i) {
      const Site& site = skeleton.sites()[i];
      if (site.name.size() == prefix.size() + name.size() && site.name.starts_with(prefix) && site.name.ends_with(name) &&
          moves_with(skeleton, site.joint, ankle)) {
        return static_cast<int>(i);
      }
    }
  }
  return std::nullopt;
}

}  // namespace

Result<FootPoints, std::string> foot_points(const Skeleton& skeleton, FootSide side) {
  const std::string prefix = side == FootSide::left ? "l_" : "r_";
  const auto ankle = find_hanim_joint(skeleton, prefix + "ankle");
  if (!ankle) return "no joint \"" + prefix + "ankle\" in humanoid \"" + skeleton.name() + "\"";
  FootPoints foot;
  foot.ankle = *ankle;
  const glm::dvec3 ankle_centre = skeleton.rest_centres()[foot.ankle];
  const auto from_ankle = [&](int site) { return skeleton.sites()[static_cast<std::size_t>(site)].rest_centre - ankle_centre; };

  const auto first_metatarsal = site_of(skeleton, foot.ankle, prefix, {"metatarsal_phalanx_1_pt"});
  const auto fifth_metatarsal = site_of(skeleton, foot.ankle, prefix, {"metatarsal_phalanx_5_pt"});
  if (first_metatarsal && fifth_metatarsal) {
    foot.ball = 0.5 * (from_ankle(*first_metatarsal) + from_ankle(*fifth_metatarsal));
    foot.ball_site = first_metatarsal;
  } else if ((foot.ball_site = first_metatarsal ? first_metatarsal : fifth_metatarsal ? fifth_metatarsal
                                                                   : site_of(skeleton, foot.ankle, prefix, {"ball"}))) {
    foot.ball = from_ankle(*foot.ball_site);
  } else if (const auto tip = site_of(skeleton, foot.ankle, prefix, {"forefoot_tip", "middistal_tip"})) {
    const glm::dvec3 to_tip = from_ankle(*tip);
    foot.ball = {ball_toward_tip * to_tip.x, to_tip.y, ball_toward_tip * to_tip.z};
  } else {
    std::optional<int> child;
    for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
      if (skeleton.parents()[j] == foot.ankle) {
        child = static_cast<int>(j);
        break;
      }
    }
    if (!child) {
      return "the " + prefix + "ankle of humanoid \"" + skeleton.name() +
             "\" has no joint below it and no site for the ball of the foot";
    }
    foot.ball = skeleton.rest_centres()[*child] - ankle_centre;
    const double ahead = std::hypot(foot.ball.x, foot.ball.z);
    const double height = skeleton.body_height();
    if (ahead > 0.0 && ahead < shortest_forefoot * height) {
      const double stretch = human_forefoot * height / ahead;
      foot.ball = {stretch * foot.ball.x, std::min(foot.ball.y, -human_ankle_height * height), stretch * foot.ball.z};
    }
  }
  if (!(foot.ball.z > 0.0)) return "the ball of the " + prefix + "foot is not ahead of its ankle";

  foot.heel_site = site_of(skeleton, foot.ankle, prefix,
                           {"calcaneus_posterior_pt", "calcaneous_posterior_pt", "calcaneous_post", "heel"});
  if (foot.heel_site) {
    foot.heel = from_ankle(*foot.heel_site);
  } else {
    foot.heel = {0.0, foot.ball.y, -heel_behind_ankle * std::hypot(foot.ball.x, foot.ball.z)};
  }
  if (!(foot.heel.z < foot.ball.z)) return "the heel of the " + prefix + "foot is not behind its ball";
  return foot;
}

ContactPoints contact_points(const FootPoints& foot, const WorldPose& world) {
  const glm::dvec3& ankle = world.positions[static_cast<std::size_t>(foot.ankle)];
  const glm::dquat& turn = world.orientations[static_cast<std::size_t>(foot.ankle)];
  return {ankle + turn * foot.heel, ankle + turn * foot.ball};
}

}  // namespace strider::motion
