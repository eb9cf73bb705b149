#include "strider/motion/skeleton.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>

namespace strider::motion {
namespace {

std::string describe(std::string_view element, std::string_view name) {
  return std::string("<").append(element).append(" name=\"").append(name).append("\">");
}

ModelError located_error(ModelErrorKind kind, const std::string& source, SourceLocation location,
                         const std::string& element, const std::string& what) {
  std::string where = source.empty() ? std::string("<input>") : source;
  if (location.line > 0) where.append(":").append(std::to_string(location.line));
  return {kind, where + ": " + element + ": " + what};
}

bool is_finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool is_within_model_bounds(const glm::dvec3& v) {
  return std::abs(v.x) <= max_model_coordinate && std::abs(v.y) <= max_model_coordinate &&
         std::abs(v.z) <= max_model_coordinate;
}

// Why `position` cannot be a rest position, or nothing.
std::optional<std::pair<ModelErrorKind, std::string>> position_defect(const glm::dvec3& position, const std::string& what) {
  if (!is_finite(position)) return std::pair{ModelErrorKind::bad_number, what + " is not finite"};
  if (is_within_model_bounds(position)) return std::nullopt;
  char coordinates[96];
  std::snprintf(coordinates, sizeof coordinates, "%g %g %g", position.x, position.y, position.z);
  return std::pair{ModelErrorKind::bad_value, what + " (" + coordinates + ") is beyond +-1e9 model units"};
}

// Where `name` has a control character (bytes 0x00 to 0x1f and 0x7f): XML cannot hold one, so a
// name with one would not survive write_humanoid_xml and a reading back.
std::optional<std::size_t> control_character_at(std::string_view name) {
  const auto found = std::find_if(name.begin(), name.end(), [](char c) { return std::iscntrl(static_cast<unsigned char>(c)); });
  if (found == name.end()) return std::nullopt;
  return static_cast<std::size_t>(found - name.begin());
}

// `name` with each control character written as \xNN, for a message.
std::string printable(std::string_view name) {
  std::string out;
  for (const char c : name) {
    if (!std::iscntrl(static_cast<unsigned char>(c))) {
      out += c;
      continue;
    }
    char escape[5];
    std::snprintf(escape, sizeof escape, "\\x%02x", static_cast<unsigned char>(c));
    out += escape;
  }
  return out;
}

// The skeleton's tables, filled depth-first.
struct FlatSkeleton {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<glm::dvec3> centres;
  std::vector<JointLimits> limits;
  std::vector<Segment> segments;
  std::vector<Site> sites;
};

// Flattens the raw tree depth-first while checking each node; the first defect wins.
class Flattener {
 public:
  explicit Flattener(const std::string& source) : source_(source) {}

  std::optional<ModelError> add(const RawJoint& joint, int parent, FlatSkeleton& out) {
    const std::string element = describe("Joint", joint.name);
    if (auto error = check_name("Joint", joint.name, joint.location)) return error;
    if (out.names.size() == max_joints) {
      return located_error(ModelErrorKind::too_many_joints, source_, joint.location, element,
                           "more than " + std::to_string(max_joints) + " joints");
    }
    if (const auto defect = position_defect(joint.centre, "centre")) {
      return located_error(defect->first, source_, joint.location, element, defect->second);
    }
    if (auto error = check_limits(joint, element)) return error;
    const int index = static_cast<int>(out.names.size());
    out.names.push_back(joint.name);
    out.parents.push_back(parent);
    out.centres.push_back(joint.centre);
    out.limits.push_back(joint.limits);
    for (const RawSegment& segment : joint.segments) {
      if (auto error = check_name("Segment", segment.name, segment.location)) return error;
      if (segment.mass && !(std::isfinite(*segment.mass) && *segment.mass >= 0.0)) {
        return located_error(ModelErrorKind::bad_value, source_, segment.location,
                             describe("Segment", segment.name), "mass must be finite and not negative");
      }
      out.segments.push_back({segment.name, index, segment.mass});
    }
    for (const RawSite& site : joint.sites) {
      if (auto error = check_name("Site", site.name, site.location)) return error;
      if (const auto defect = position_defect(site.centre, "centre")) {
        return located_error(defect->first, source_, site.location, describe("Site", site.name), defect->second);
      }
      out.sites.push_back({site.name, index, site.centre - joint.centre, site.centre});
    }
    for (const RawJoint& child : joint.children) {
      if (auto error = add(child, index, out)) return error;
    }
    return std::nullopt;
  }

 private:
  std::optional<ModelError> check_name(std::string_view element, const std::string& name, SourceLocation location) {
    if (name.empty()) {
      return located_error(ModelErrorKind::empty_name, source_, location, std::string("<").append(element).append(">"),
                           "name is empty");
    }
    if (const auto at = control_character_at(name)) {
      return located_error(ModelErrorKind::bad_value, source_, location, describe(element, printable(name)),
                           "name has a control character at byte " + std::to_string(*at) + "; names are printable text");
    }
    const auto [first, inserted] = seen_.emplace(name, location);
    if (!inserted) {
      std::string what = "duplicate name \"" + name + "\"";
      if (first->second.line > 0) what += " (first used at line " + std::to_string(first->second.line) + ")";
      return located_error(ModelErrorKind::duplicate_name, source_, location, describe(element, name), what);
    }
    return std::nullopt;
  }

  std::optional<ModelError> check_limits(const RawJoint& joint, const std::string& element) const {
    static constexpr const char* axis_names[] = {"x", "y", "z"};
    for (int axis = 0; axis < 3; ++axis) {
      const auto& range = joint.limits.per_axis[axis];
      if (!range) continue;
      const std::string what = std::string("limit about ") + axis_names[axis] + " ";
      if (!std::isfinite(range->lower) || !std::isfinite(range->upper)) {
        return located_error(ModelErrorKind::bad_number, source_, joint.location, element, what + "is not finite");
      }
      if (range->lower > range->upper) {
        return located_error(ModelErrorKind::bad_limit, source_, joint.location, element,
                             what + "has lower " + std::to_string(range->lower) + " above upper " +
                                 std::to_string(range->upper));
      }
    }
    return std::nullopt;
  }

  const std::string& source_;
  std::map<std::string, SourceLocation, std::less<>> seen_;  // every node name: one namespace
};

}  // namespace

Result<Skeleton, ModelError> Skeleton::build(const RawHumanoid& raw) {
  if (raw.roots.size() != 1) {
    return located_error(ModelErrorKind::bad_structure, raw.source, {}, "<Humanoid>",
                         "expected exactly one root Joint, found " + std::to_string(raw.roots.size()));
  }
  if (const auto defect = position_defect(raw.centre, "value")) {
    return located_error(defect->first, raw.source, {}, "<center>", defect->second);
  }
  FlatSkeleton flat;
  if (auto error = Flattener(raw.source).add(raw.roots.front(), no_parent, flat)) return *error;

  Skeleton skeleton;
  skeleton.name_ = raw.name;
  skeleton.author_ = raw.author;
  skeleton.centre_ = raw.centre;
  skeleton.names_ = std::move(flat.names);
  skeleton.parents_ = std::move(flat.parents);
  skeleton.rest_centres_ = std::move(flat.centres);
  skeleton.limits_ = std::move(flat.limits);
  skeleton.segments_ = std::move(flat.segments);
  skeleton.sites_ = std::move(flat.sites);

  const std::size_t count = skeleton.names_.size();
  skeleton.rest_offsets_.resize(count);
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  for (std::size_t i = 0; i < count; ++i) {
    const int parent = skeleton.parents_[i];
    const glm::dvec3& centre = skeleton.rest_centres_[i];
    skeleton.rest_offsets_[i] = parent == no_parent ? centre : centre - skeleton.rest_centres_[parent];
    lowest = std::min(lowest, centre.y);
    highest = std::max(highest, centre.y);
  }
  for (const Site& site : skeleton.sites_) {
    lowest = std::min(lowest, site.rest_centre.y);
    highest = std::max(highest, site.rest_centre.y);
  }
  skeleton.body_height_ = highest - lowest;

  skeleton.index_by_name_.reserve(count);
  for (std::size_t i = 0; i < count; ++i) skeleton.index_by_name_.emplace_back(skeleton.names_[i], static_cast<int>(i));
  std::sort(skeleton.index_by_name_.begin(), skeleton.index_by_name_.end());
  return skeleton;
}

std::optional<int> Skeleton::find_joint(std::string_view name) const {
  const auto it = std::lower_bound(index_by_name_.begin(), index_by_name_.end(), name,
                                   [](const auto& entry, std::string_view key) { return entry.first < key; });
  if (it == index_by_name_.end() || it->first != name) return std::nullopt;
  return it->second;
}

RawHumanoid Skeleton::to_raw() const {
  std::vector<std::vector<int>> children(joint_count());
  for (std::size_t i = 1; i < joint_count(); ++i) children[parents_[i]].push_back(static_cast<int>(i));
  const std::function<RawJoint(int)> raw_joint = [&](int index) {
    RawJoint joint;
    joint.name = names_[index];
    joint.centre = rest_centres_[index];
    joint.limits = limits_[index];
    for (const Segment& segment : segments_) {
      if (segment.joint == index) joint.segments.push_back({segment.name, segment.mass, {}});
    }
    for (const Site& site : sites_) {
      if (site.joint == index) joint.sites.push_back({site.name, site.rest_centre, {}});
    }
    for (int child : children[index]) joint.children.push_back(raw_joint(child));
    return joint;
  };
  RawHumanoid raw;
  raw.name = name_;
  raw.author = author_;
  raw.centre = centre_;
  raw.roots.push_back(raw_joint(0));
  return raw;
}

}  // namespace strider::motion
