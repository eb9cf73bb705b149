#pragma once
// An editable, format-neutral description of a humanoid, as readers produce it and writers take it.
// Frame and units are those of skeleton.h. Nothing here is validated: Skeleton::build does that.

#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "strider/motion/joint_limits.h"

namespace strider::motion {

// Where a node came from, for error messages; line 0 when unknown.
struct SourceLocation {
  int line = 0;
  bool operator==(const SourceLocation&) const = default;
};

struct RawSegment {
  std::string name;
  std::optional<double> mass;  // model mass units, >= 0
  SourceLocation location;
  bool operator==(const RawSegment&) const = default;
};

struct RawSite {
  std::string name;
  glm::dvec3 centre{0.0};  // rest position, humanoid frame
  SourceLocation location;
  bool operator==(const RawSite&) const = default;
};

struct RawJoint {
  std::string name;
  glm::dvec3 centre{0.0};  // rest position, humanoid frame
  JointLimits limits;
  std::vector<RawSegment> segments;
  std::vector<RawSite> sites;
  std::vector<RawJoint> children;
  SourceLocation location;
  bool operator==(const RawJoint&) const = default;
};

struct RawHumanoid {
  std::string name;
  std::string author;
  glm::dvec3 centre{0.0};  // the humanoid's reference point, humanoid frame
  std::vector<RawJoint> roots;  // a valid humanoid has exactly one
  std::string source;  // file name or other label used in error messages
  std::vector<std::string> notes;  // what the reader left out of the file, one kind a line
  bool operator==(const RawHumanoid&) const = default;
};

}  // namespace strider::motion
