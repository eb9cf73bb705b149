#pragma once
// Where a foot meets the ground. Frames and units: skeleton.h.
//
// A walking foot touches the ground at two points (Perry's rockers): the heel, which strikes first
// and about which the foot rolls down flat (heel rocker), and the ball of the foot (the
// metatarsophalangeal joints), about which the heel rises until toe-off (forefoot rocker). Both are
// taken as offsets from the ankle's centre in the ankle's local frame, with the foot's own joints
// at rest.
//
// From the skeleton's sites where it has them (a site on the ankle or a joint below it):
//   heel: <side>calcaneus_posterior_pt (H-Anim 2.0), <side>calcaneous_posterior_pt or
//         <side>calcaneous_post (earlier spellings), or <side>heel;
//   ball: the midpoint of <side>metatarsal_phalanx_1_pt and <side>metatarsal_phalanx_5_pt, or one
//         of them, or <side>ball.
// Otherwise derived:
//   ball: where the foot has a toe-tip site (<side>forefoot_tip, or H-Anim 1.x's <side>middistal_tip),
//         on the sole at the tip's height, ball_toward_tip of the way from the ankle to the tip
//         along the ground (a human's metatarsal heads lie some 14 cm ahead of the ankle, the toe
//         tips 20 cm: the mid-foot joint of H-Anim's low levels of articulation lies well short of
//         the ball); else the centre of the ankle's child joint (midtarsal or metatarsophalangeal),
//         but where that lies less than shortest_forefoot of body height ahead of the ankle (a
//         game model's stub of a foot), human_forefoot ahead in the same direction along the
//         ground, and at least human_ankle_height below it: a walk rolls over a forefoot of a
//         human's proportions, or slides;
//   heel: on the sole (the ball's height), behind the ankle by heel_behind_ankle times the ankle's
//         distance to the ball along the ground, in line with the ankle. For a human foot the ankle
//         lies some 14 cm behind the ball and the back of the heel 5 cm behind the ankle.

#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"

namespace strider::motion {

inline constexpr double heel_behind_ankle = 0.35;  // of the ankle-to-ball distance along the ground
inline constexpr double ball_toward_tip = 0.7;     // of the ankle-to-toe-tip distance along the ground
inline constexpr double shortest_forefoot = 0.06;  // of body height: a shorter derived forefoot is a stub
inline constexpr double human_forefoot = 0.08;     // of body height: ankle to metatarsal heads (14 of 175 cm)
inline constexpr double human_ankle_height = 0.04; // of body height: the ankle's centre above the sole (7 of 175 cm)

enum class FootSide { left, right };

struct FootPoints {
  int ankle = 0;               // the ankle joint (ankle or talocrural)
  glm::dvec3 heel{0.0};        // from the ankle's centre, ankle's local frame, model units
  glm::dvec3 ball{0.0};
  std::optional<int> heel_site;  // the sites they came from, or nothing where derived
  std::optional<int> ball_site;
};

// The heel and ball of `foot` in the humanoid frame, for a pose whose forward kinematics `world` holds.
struct ContactPoints {
  glm::dvec3 heel{0.0};
  glm::dvec3 ball{0.0};
};
ContactPoints contact_points(const FootPoints& foot, const WorldPose& world);

// Errors: no ankle; no site for the ball and no joint below the ankle to derive it from; a ball not
// ahead of the ankle (+Z); a heel not behind the ball.
Result<FootPoints, std::string> foot_points(const Skeleton& skeleton, FootSide side);

}  // namespace strider::motion
