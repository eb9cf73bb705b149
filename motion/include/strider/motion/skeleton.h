#pragma once
// The immutable skeleton every pose, solver and stream of a humanoid shares.
//
// Frame (the humanoid frame, H-Anim's): right-handed, +Y up, +Z forward (the way the humanoid
// faces at rest), +X the humanoid's left. All public positions are in this frame, or in a joint's
// local frame where a name says so; local frames are parallel to the humanoid frame at rest.
// Units: lengths in model units, the file's units times the reader's scale (the Little humanoid is
// about 7.4 units tall); angles in radians; rotations are unit quaternions.
//
// Joints are stored depth-first (pre-order): a parent's index is always below its children's, so
// local-to-world is one forward loop. Once built a Skeleton never changes and may be read by any
// number of threads at once.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "strider/motion/joint_limits.h"
#include "strider/motion/model_error.h"
#include "strider/motion/raw_humanoid.h"
#include "strider/motion/result.h"

namespace strider::motion {

inline constexpr std::size_t max_joints = 1024;
inline constexpr int no_parent = -1;
// Rest positions (joints, sites, the humanoid's centre) lie within +-this many model units in every
// coordinate, as the protocol's coordinates do; so a body height is always finite.
inline constexpr double max_model_coordinate = 1e9;

struct Segment {
  std::string name;
  int joint = 0;               // the joint the segment hangs from
  std::optional<double> mass;  // model mass units
};

struct Site {
  std::string name;
  int joint = 0;                  // the joint the site moves with
  glm::dvec3 offset_local{0.0};   // from the joint's centre, in the joint's local frame
  glm::dvec3 rest_centre{0.0};    // rest position, humanoid frame, as the source gave it
};

class Skeleton {
 public:
  // Validates `raw` (names, limits, structure, joint count, rest positions finite and within
  // max_model_coordinate) and freezes it.
  static Result<Skeleton, ModelError> build(const RawHumanoid& raw);

  const std::string& name() const { return name_; }
  const std::string& author() const { return author_; }
  const glm::dvec3& centre() const { return centre_; }

  std::size_t joint_count() const { return names_.size(); }
  std::span<const std::string> joint_names() const { return names_; }
  // no_parent for the root (joint 0).
  std::span<const int> parents() const { return parents_; }
  // From the parent's centre to the joint's, in the parent's local frame; the root's is its rest
  // centre in the humanoid frame.
  std::span<const glm::dvec3> rest_offsets() const { return rest_offsets_; }
  // Rest centres in the humanoid frame, as the source gave them.
  std::span<const glm::dvec3> rest_centres() const { return rest_centres_; }
  std::span<const JointLimits> limits() const { return limits_; }
  std::span<const Segment> segments() const { return segments_; }
  std::span<const Site> sites() const { return sites_; }

  std::optional<int> find_joint(std::string_view name) const;
  // Highest minus lowest rest Y over joint centres and sites, model units.
  double body_height() const { return body_height_; }

  // The editable description this skeleton was built from (without source locations).
  RawHumanoid to_raw() const;

 private:
  Skeleton() = default;

  std::string name_;
  std::string author_;
  glm::dvec3 centre_{0.0};
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<glm::dvec3> rest_offsets_;
  std::vector<glm::dvec3> rest_centres_;
  std::vector<JointLimits> limits_;
  std::vector<Segment> segments_;
  std::vector<Site> sites_;
  std::vector<std::pair<std::string_view, int>> index_by_name_;  // sorted by name
  double body_height_ = 0.0;
};

using SharedSkeleton = std::shared_ptr<const Skeleton>;

}  // namespace strider::motion
