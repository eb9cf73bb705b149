#pragma once
// The humanoids the walking tests (and bench/run gait) run on besides the thesis's Little
// (default_humanoid.h): one of other proportions with knees that straighten, in metres and H-Anim's
// frame, with or without H-Anim sites for the heel and the ball of each foot.

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/skeleton.h"

namespace strider::motion::testing {

// Straight legs at rest, a short trunk, narrow hips, 1.6 m tall.
inline SharedSkeleton long_legged(bool foot_sites = false) {
  const auto node = [](std::string name, glm::dvec3 centre, std::vector<RawJoint> children = {}) {
    RawJoint joint;
    joint.name = std::move(name);
    joint.centre = centre;
    joint.children = std::move(children);
    return joint;
  };
  const auto site = [](std::string name, glm::dvec3 centre) {
    RawSite s;
    s.name = std::move(name);
    s.centre = centre;
    return s;
  };
  const auto leg = [&](const std::string& side, double x) {
    RawJoint ankle = node(side + "ankle", {x, 0.08, 0.0}, {node(side + "midtarsal", {x, 0.0, 0.16})});
    if (foot_sites) {
      // The heel further back than the derived one, the ball between the metatarsal heads.
      ankle.sites.push_back(site(side + "calcaneus_posterior_pt", {x, 0.0, -0.07}));
      ankle.sites.push_back(site(side + "metatarsal_phalanx_1_pt", {x - 0.02, 0.0, 0.15}));
      ankle.sites.push_back(site(side + "metatarsal_phalanx_5_pt", {x + 0.02, 0.0, 0.13}));
    }
    RawJoint knee = node(side + "knee", {x, 0.52, 0.0}, {std::move(ankle)});
    knee.limits[Axis::x] = AngleRange{0.0, 2.6};
    return node(side + "hip", {x, 1.0, 0.0}, {knee});
  };
  RawHumanoid raw;
  raw.name = foot_sites ? "LongLegsWithFootSites" : "LongLegs";
  raw.roots.push_back(node("HumanoidRoot", {0.0, 1.02, 0.0},
                           {node("sacroiliac", {0.0, 1.0, 0.0}, {leg("l_", 0.09), leg("r_", -0.09)}),
                            node("vl5", {0.0, 1.1, 0.0}, {node("vt6", {0.0, 1.3, 0.0}, {node("skullbase", {0.0, 1.6, 0.0})})})}));
  auto built = Skeleton::build(raw);
  if (!built) throw std::logic_error("LongLegs: " + built.error().message);
  return std::make_shared<const Skeleton>(std::move(built).value());
}

// Every humanoid the project ships or tests walking with.
inline std::vector<SharedSkeleton> walking_humanoids() { return {little_humanoid(), long_legged(), long_legged(true)}; }

}  // namespace strider::motion::testing
