#include "strider/motion/hanim_x3d.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <tinyxml2.h>

#include "strider/motion/humanoid_file.h"

namespace strider::motion {
namespace {

using tinyxml2::XMLElement;

// How far off a humanoid axis a limit axis may lie and still be taken as along it: X3D's rotations
// are single precision.
constexpr double axis_tolerance = 1e-6;
constexpr std::string_view separators = " \t\r\n,";

std::string quoted(std::string_view text) { return std::string("\"").append(text).append("\""); }

std::string_view attribute(const XMLElement& element, const char* name) {
  const char* value = element.Attribute(name);
  return value == nullptr ? std::string_view() : std::string_view(value);
}

bool is_grouping(std::string_view tag) {
  return tag == "Group" || tag == "Transform" || tag == "StaticGroup" || tag == "Switch" || tag == "Anchor" ||
         tag == "Collision" || tag == "LOD" || tag == "Billboard";
}

bool is_statement(std::string_view tag) {
  return tag == "ROUTE" || tag == "IMPORT" || tag == "EXPORT" || tag == "ProtoDeclare" || tag == "ExternProtoDeclare";
}

// Why a node the reader leaves out is not part of the skeleton, for its note.
std::string why_ignored(const XMLElement& element) {
  const std::string_view tag = element.Name();
  const std::string_view field = attribute(element, "containerField");
  if (field.starts_with("skin")) return "the humanoid's skin";
  if (field == "viewpoints" || tag == "Viewpoint") return "viewpoints";
  if (tag == "Shape" || field == "coord") return "geometry";
  if (tag == "HAnimDisplacer") return "displacers";
  if (tag == "HAnimMotion") return "motions";
  if (tag.starts_with("Metadata")) return "metadata";
  if (tag == "Script") return "scripts";
  if (tag == "ROUTE") return "routes";
  if (tag == "TimeSensor") return "timing";
  if (tag.ends_with("Interpolator") || tag.ends_with("Sequencer")) return "animation";
  if (tag.find("Proto") != std::string_view::npos) return "prototypes";
  if (tag.starts_with("HAnim")) return "outside the skeleton";
  return "not part of the humanoid";
}

// The strings of an MFString ("a" "b", with \" and \\ escaped); unquoted text is one string.
std::vector<std::string> strings_of(std::string_view text) {
  std::vector<std::string> strings;
  if (text.find('"') == std::string_view::npos) {
    if (text.find_first_not_of(separators) != std::string_view::npos) strings.emplace_back(text);
    return strings;
  }
  for (std::size_t at = text.find('"'); at != std::string_view::npos;) {
    std::string value;
    std::size_t i = at + 1;
    for (; i < text.size() && text[i] != '"'; ++i) {
      if (text[i] == '\\' && i + 1 < text.size()) ++i;
      value += text[i];
    }
    strings.push_back(std::move(value));
    at = i < text.size() ? text.find('"', i + 1) : std::string_view::npos;
  }
  return strings;
}

// The author an H-Anim info field names: its first "authorName=…" or "author=…" string.
std::string author_in(std::string_view info) {
  for (const std::string& entry : strings_of(info)) {
    for (std::string_view key : {"authorName=", "author="}) {
      if (entry.starts_with(key)) return entry.substr(key.size());
    }
  }
  return {};
}

std::optional<std::string> parse_number(std::string_view token, double& value) {
  std::string_view digits = token;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  const auto [end, status] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (status == std::errc::result_out_of_range) return quoted(token) + " is not finite";
  if (status != std::errc() || end != digits.data() + digits.size() || digits.empty()) {
    return quoted(token) + " is not a number";
  }
  if (!std::isfinite(value)) return quoted(token) + " is not finite";
  return std::nullopt;
}

// Where a node's coordinates lie in the humanoid frame: x -> linear * x + offset.
struct Placement {
  glm::dmat3 linear{1.0};
  glm::dvec3 offset{0.0};

  glm::dvec3 operator()(const glm::dvec3& point) const { return linear * point + offset; }
  // The placement of a child's coordinates, `inner` placing them in this node's.
  Placement of(const Placement& inner) const { return {linear * inner.linear, linear * inner.offset + offset}; }
};

// The file frame as a placement: humanoid coordinate k is the scene vector along the humanoid's
// axis k (left = up x forward, up, forward), times the scale.
Placement file_placement(const FileFrame& frame) {
  const glm::dvec3 up = unit_vector(frame.up);
  const glm::dvec3 forward = unit_vector(frame.forward);
  return {glm::transpose(glm::dmat3(glm::cross(up, forward), up, forward)) * frame.scale, glm::dvec3(0.0)};
}

// The fields X3D's Transform, HAnimHumanoid, HAnimJoint and HAnimSite place their children by.
struct TransformFields {
  glm::dvec3 translation{0.0};
  glm::dmat3 rotation{1.0};
  glm::dvec3 scale{1.0};
  glm::dmat3 scale_orientation{1.0};
  glm::dvec3 center{0.0};

  // p -> T + C + R * SR * S * SR^-1 * (p - C)
  Placement placement() const {
    glm::dmat3 scaling(1.0);
    for (int k = 0; k < 3; ++k) scaling[k][k] = scale[k];
    const glm::dmat3 linear = rotation * scale_orientation * scaling * glm::transpose(scale_orientation);
    return {linear, translation + center - linear * center};
  }
  bool is_identity_pose() const {
    return translation == glm::dvec3(0.0) && rotation == glm::dmat3(1.0) && scale == glm::dvec3(1.0);
  }
};

struct AxisImage {
  int axis;     // of the humanoid frame
  double sign;  // +1 or -1
};

// The humanoid axis `direction` lies along, within axis_tolerance; nothing when it lies along none.
std::optional<AxisImage> axis_along(const glm::dvec3& direction) {
  int largest = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(direction[k]) > std::abs(direction[largest])) largest = k;
  }
  const double length = glm::length(direction);
  for (int k = 0; k < 3; ++k) {
    if (k != largest && std::abs(direction[k]) > axis_tolerance * length) return std::nullopt;
  }
  return AxisImage{largest, direction[largest] > 0.0 ? 1.0 : -1.0};
}

// A kind of node left out: its element name and why.
struct Ignored {
  std::string tag;
  std::string reason;
  int count = 0;
};

std::string plural(int count, const std::string& noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

// Visits an element's children in order; the first problem ends the visit.
template <class Visit>
std::optional<ModelError> visit_children(const tinyxml2::XMLElement& element, Visit visit) {
  for (const tinyxml2::XMLElement* child = element.FirstChildElement(); child; child = child->NextSiblingElement()) {
    if (auto problem = visit(*child)) return problem;
  }
  return std::nullopt;
}

class Reader {
 public:
  Reader(std::string label, const FileFrame& frame) : label_(std::move(label)), file_frame_(file_placement(frame)) {}

  std::optional<ModelError> read(const tinyxml2::XMLDocument& document, RawHumanoid& out) {
    out_ = &out;
    out.source = label_;
    const XMLElement* root = document.FirstChildElement();
    if (root == nullptr) return ModelError{ModelErrorKind::missing_attribute, label_ + ": no <X3D> element"};
    if (const XMLElement* second = root->NextSiblingElement()) {
      return error(ModelErrorKind::unknown_element, *second, "a second top-level element");
    }
    const std::string_view tag = root->Name();
    std::optional<ModelError> problem;
    if (tag == "HAnimHumanoid") {
      problem = visit_scene_node(*root, file_frame_);
    } else if (tag == "X3D") {
      problem = read_x3d(*root);
    } else {
      return error(ModelErrorKind::unknown_element, *root, "the top-level element must be <X3D> or <HAnimHumanoid>");
    }
    if (problem) return problem;
    if (humanoid_line_ == 0) {
      return ModelError{ModelErrorKind::missing_attribute, label_ + ": no <HAnimHumanoid> in the scene"};
    }
    if (out.author.empty()) out.author = creator_;
    write_notes(out);
    return std::nullopt;
  }

 private:
  std::optional<ModelError> read_x3d(const XMLElement& x3d) {
    if (const XMLElement* head = x3d.FirstChildElement("head")) {
      for (const XMLElement* meta = head->FirstChildElement("meta"); meta; meta = meta->NextSiblingElement("meta")) {
        if (attribute(*meta, "name") == "creator" && creator_.empty()) creator_ = attribute(*meta, "content");
      }
    }
    const XMLElement* scene = x3d.FirstChildElement("Scene");
    if (scene == nullptr) return error(ModelErrorKind::missing_attribute, x3d, "no <Scene>");
    for (const XMLElement* node = scene->FirstChildElement(); node; node = node->NextSiblingElement()) {
      if (auto problem = visit_scene_node(*node, file_frame_)) return problem;
    }
    return std::nullopt;
  }

  // A node of the scene outside the humanoid.
  std::optional<ModelError> visit_scene_node(const XMLElement& node, const Placement& place) {
    const std::string_view tag = node.Name();
    if (tag == "HAnimHumanoid") return read_humanoid(node, place);
    if (is_grouping(tag)) {
      return visit_group(node, place, [this](const XMLElement& child, const Placement& inner) {
        return visit_scene_node(child, inner);
      });
    }
    ignore(node);
    return std::nullopt;
  }

  template <class Visit>
  std::optional<ModelError> visit_group(const XMLElement& group, const Placement& place, Visit visit) {
    define(group);
    Placement inner = place;
    if (std::string_view(group.Name()) == "Transform") {
      TransformFields fields;
      if (auto problem = read_transform(group, fields)) return problem;
      inner = place.of(fields.placement());
    }
    return visit_children(group, [&](const XMLElement& child) { return visit(child, inner); });
  }

  std::optional<ModelError> read_humanoid(const XMLElement& element, const Placement& place) {
    if (!attribute(element, "USE").empty()) return check_reference(element);
    if (humanoid_line_ != 0) {
      return error(ModelErrorKind::bad_structure, element,
                   "a second humanoid (the first at line " + std::to_string(humanoid_line_) + "); a file holds one");
    }
    humanoid_line_ = element.GetLineNum();
    define(element);
    TransformFields fields;
    if (auto problem = read_transform(element, fields)) return problem;
    const Placement inner = place.of(fields.placement());
    out_->name = attribute(element, "name");
    out_->author = author_in(attribute(element, "info"));
    out_->centre = inner(fields.center);
    return visit_children(element, [&](const XMLElement& child) { return visit_humanoid_child(child, inner); });
  }

  // A node in one of the humanoid's fields: the skeleton, the lists of references, the skin, ...
  std::optional<ModelError> visit_humanoid_child(const XMLElement& node, const Placement& place) {
    const std::string_view tag = node.Name();
    if (tag == "HAnimHumanoid") return read_humanoid(node, place);
    const bool hanim_node = tag == "HAnimJoint" || tag == "HAnimSegment" || tag == "HAnimSite";
    if (hanim_node && !attribute(node, "USE").empty()) return check_reference(node);
    if (tag == "HAnimJoint") {
      out_->roots.emplace_back();
      return read_joint(node, place, out_->roots.back());
    }
    ignore(node);
    return std::nullopt;
  }

  // A node below a joint: its child joints, segments and sites, and their geometry.
  std::optional<ModelError> visit_skeleton_node(const XMLElement& node, const Placement& place, RawJoint& joint) {
    const std::string_view tag = node.Name();
    if (tag == "HAnimHumanoid") return read_humanoid(node, place);
    const bool hanim_node = tag == "HAnimJoint" || tag == "HAnimSegment" || tag == "HAnimSite";
    if (hanim_node && !attribute(node, "USE").empty()) return use_in_skeleton(node);
    if (tag == "HAnimJoint") {
      joint.children.emplace_back();
      return read_joint(node, place, joint.children.back());
    }
    if (tag == "HAnimSegment") return read_segment(node, place, joint);
    if (tag == "HAnimSite") return read_site(node, place, joint);
    if (is_grouping(tag)) {
      return visit_group(node, place, [this, &joint](const XMLElement& child, const Placement& inner) {
        return visit_skeleton_node(child, inner, joint);
      });
    }
    ignore(node);
    return std::nullopt;
  }

  std::optional<ModelError> read_joint(const XMLElement& element, const Placement& place, RawJoint& out) {
    define(element);
    out.location.line = element.GetLineNum();
    if (auto problem = read_name(element, out.name)) return problem;
    TransformFields fields;
    if (auto problem = read_transform(element, fields)) return problem;
    out.centre = place(fields.center);
    if (!fields.is_identity_pose()) ++posed_joints_;
    if (auto problem = read_limits(element, place.linear, out.limits)) return problem;
    return visit_children(element, [&](const XMLElement& child) { return visit_skeleton_node(child, place, out); });
  }

  std::optional<ModelError> read_segment(const XMLElement& element, const Placement& place, RawJoint& joint) {
    define(element);
    RawSegment segment;
    segment.location.line = element.GetLineNum();
    if (auto problem = read_name(element, segment.name)) return problem;
    if (element.Attribute("mass") != nullptr) {
      std::array<double, 1> mass{};
      if (auto problem = read_numbers(element, "mass", mass)) return problem;
      segment.mass = mass[0];
    }
    joint.segments.push_back(std::move(segment));
    return visit_children(element, [&](const XMLElement& child) { return visit_skeleton_node(child, place, joint); });
  }

  std::optional<ModelError> read_site(const XMLElement& element, const Placement& place, RawJoint& joint) {
    define(element);
    RawSite site;
    site.location.line = element.GetLineNum();
    if (auto problem = read_name(element, site.name)) return problem;
    TransformFields fields;
    if (auto problem = read_transform(element, fields)) return problem;
    site.centre = place(fields.placement()(glm::dvec3(0.0)));
    joint.sites.push_back(std::move(site));
    for (const XMLElement* child = element.FirstChildElement(); child; child = child->NextSiblingElement()) {
      ignore(*child);
    }
    return std::nullopt;
  }

  // llimit and ulimit about the limit frame's axes, as ranges about the humanoid axes they lie along.
  std::optional<ModelError> read_limits(const XMLElement& element, const glm::dmat3& to_humanoid,
                                        JointLimits& limits) const {
    std::vector<double> lower;
    std::vector<double> upper;
    if (auto problem = read_list(element, "llimit", lower)) return problem;
    if (auto problem = read_list(element, "ulimit", upper)) return problem;
    if (lower.empty() && upper.empty()) return std::nullopt;
    for (const auto& [name, values] : {std::pair{"llimit", &lower}, std::pair{"ulimit", &upper}}) {
      if (values->size() != 3) return count_error(element, name, 3, values->size());
    }
    glm::dmat3 orientation(1.0);
    if (auto problem = read_rotation(element, "limitOrientation", orientation)) return problem;
    const glm::dmat3 limit_axes = to_humanoid * orientation;  // columns: the limit frame's axes, humanoid frame
    for (int axis = 0; axis < 3; ++axis) {
      const std::string label = std::string("llimit/ulimit ") + "xyz"[axis];
      if (lower[axis] > upper[axis]) {
        return error(ModelErrorKind::bad_limit, element, label + ": lower limit " + number_text(lower[axis]) +
                                                              " is above upper limit " + number_text(upper[axis]));
      }
      const auto image = axis_along(limit_axes[axis]);
      if (!image) {
        return error(ModelErrorKind::bad_limit, element,
                     std::string("limitOrientation: the limit frame's ") + "xyz"[axis] +
                         " axis does not lie along an axis of the humanoid frame, so its limits are not ranges "
                         "about the joint's axes; only whole signed-axis permutations are taken");
      }
      limits.per_axis[image->axis] = image->sign > 0.0 ? AngleRange{lower[axis], upper[axis]}
                                                       : AngleRange{0.0 - upper[axis], 0.0 - lower[axis]};
    }
    return std::nullopt;
  }

  std::optional<ModelError> read_transform(const XMLElement& element, TransformFields& fields) const {
    if (auto problem = read_vector(element, "translation", fields.translation)) return problem;
    if (auto problem = read_rotation(element, "rotation", fields.rotation)) return problem;
    if (auto problem = read_vector(element, "scale", fields.scale)) return problem;
    for (int k = 0; k < 3; ++k) {
      if (!(fields.scale[k] > 0.0)) {
        return error(ModelErrorKind::bad_value, element,
                     "scale: " + number_text(fields.scale[k]) +
                         " is not positive (a humanoid cannot be mirrored or flattened)");
      }
    }
    if (auto problem = read_rotation(element, "scaleOrientation", fields.scale_orientation)) return problem;
    return read_vector(element, "center", fields.center);
  }

  // An SFRotation "x y z angle" (radians) as a matrix; absent, `out` is left as it is.
  std::optional<ModelError> read_rotation(const XMLElement& element, const char* name, glm::dmat3& out) const {
    std::array<double, 4> rotation{};
    if (element.Attribute(name) == nullptr) return std::nullopt;
    if (auto problem = read_numbers(element, name, rotation)) return problem;
    const glm::dvec3 axis(rotation[0], rotation[1], rotation[2]);
    if (rotation[3] == 0.0) {
      out = glm::dmat3(1.0);
    } else if (glm::length(axis) == 0.0) {
      return error(ModelErrorKind::bad_value, element, std::string(name) + ": a turn about a zero axis");
    } else {
      out = glm::mat3_cast(glm::angleAxis(rotation[3], glm::normalize(axis)));
    }
    return std::nullopt;
  }

  // Three numbers; absent, `out` is left as it is.
  std::optional<ModelError> read_vector(const XMLElement& element, const char* name, glm::dvec3& out) const {
    std::array<double, 3> numbers{};
    if (element.Attribute(name) == nullptr) return std::nullopt;
    if (auto problem = read_numbers(element, name, numbers)) return problem;
    out = {numbers[0], numbers[1], numbers[2]};
    return std::nullopt;
  }

  template <std::size_t N>
  std::optional<ModelError> read_numbers(const XMLElement& element, const char* name,
                                         std::array<double, N>& out) const {
    std::vector<double> numbers;
    if (auto problem = read_list(element, name, numbers)) return problem;
    if (numbers.size() != N) return count_error(element, name, N, numbers.size());
    std::copy(numbers.begin(), numbers.end(), out.begin());
    return std::nullopt;
  }

  // Every number of an attribute, separated by whitespace or commas; none when it is absent.
  std::optional<ModelError> read_list(const XMLElement& element, const char* name, std::vector<double>& out) const {
    const std::string_view text = attribute(element, name);
    for (std::size_t at = text.find_first_not_of(separators); at != std::string_view::npos;
         at = text.find_first_not_of(separators, at)) {
      const std::size_t end = std::min(text.find_first_of(separators, at), text.size());
      double value = 0.0;
      if (auto problem = parse_number(text.substr(at, end - at), value)) {
        return error(ModelErrorKind::bad_number, element, std::string(name) + ": " + *problem);
      }
      out.push_back(value);
      at = end;
    }
    return std::nullopt;
  }

  ModelError count_error(const XMLElement& element, const char* name, std::size_t expected, std::size_t count) const {
    return error(ModelErrorKind::bad_number, element,
                 std::string(name) + ": expected " + std::to_string(expected) + " numbers, got " +
                     std::to_string(count) + " in " + quoted(attribute(element, name)));
  }

  static std::string number_text(double value) {
    std::array<char, 32> buffer{};
    const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    return std::string(buffer.data(), result.ptr);
  }

  // Joints, segments and sites share one namespace, as in Skeleton::build.
  std::optional<ModelError> read_name(const XMLElement& element, std::string& out) {
    out = attribute(element, "name");
    if (out.empty()) return error(ModelErrorKind::empty_name, element, "name is empty");
    const auto [first, inserted] = names_.emplace(out, element.GetLineNum());
    if (inserted) return std::nullopt;
    return error(ModelErrorKind::duplicate_name, element,
                 "duplicate name " + quoted(out) + " (first used at line " + std::to_string(first->second) + ")");
  }

  void define(const XMLElement& element) {
    const std::string_view name = attribute(element, "DEF");
    if (!name.empty()) definitions_[std::string(name)] = &element;
  }

  // The DEFs of a subtree the reader leaves out, which later USEs may name; a prototype's are its own.
  void define_all(const XMLElement& element) {
    define(element);
    if (std::string_view(element.Name()).find("ProtoDeclare") != std::string_view::npos) return;
    for (const XMLElement* child = element.FirstChildElement(); child; child = child->NextSiblingElement()) {
      define_all(*child);
    }
  }

  // A USE outside the skeleton: a reference to a node of its kind defined before it.
  std::optional<ModelError> check_reference(const XMLElement& use) const {
    const std::string_view name = attribute(use, "USE");
    const auto found = definitions_.find(name);
    if (found == definitions_.end()) {
      return error(ModelErrorKind::bad_structure, use, "USE of " + quoted(name) + ", which no DEF before it defines");
    }
    const XMLElement& defined = *found->second;
    if (std::string_view(defined.Name()) != use.Name()) {
      return error(ModelErrorKind::bad_structure, use,
                   "USE of " + quoted(name) + ", which is " + describe(defined) + " at line " +
                       std::to_string(defined.GetLineNum()));
    }
    return std::nullopt;
  }

  std::optional<ModelError> use_in_skeleton(const XMLElement& use) const {
    if (auto problem = check_reference(use)) return problem;
    const XMLElement& defined = *definitions_.find(attribute(use, "USE"))->second;
    return error(ModelErrorKind::bad_structure, use,
                 "a second place in the skeleton for " + describe(defined) + " of line " +
                     std::to_string(defined.GetLineNum()) + ": a joint, segment or site has one");
  }

  void ignore(const XMLElement& element) {
    define_all(element);
    const std::string tag = element.Name();
    const std::string reason = why_ignored(element);
    const auto kind = std::find_if(ignored_.begin(), ignored_.end(),
                                   [&](const Ignored& known) { return known.tag == tag && known.reason == reason; });
    if (kind != ignored_.end()) {
      ++kind->count;
    } else {
      ignored_.push_back({tag, reason, 1});
    }
  }

  void write_notes(RawHumanoid& out) const {
    for (const Ignored& kind : ignored_) {
      const std::string noun = kind.tag + (is_statement(kind.tag) ? " statement" : " node");
      out.notes.push_back(label_ + ": ignored " + plural(kind.count, noun) + " (" + kind.reason + ")");
    }
    if (posed_joints_ > 0) {
      out.notes.push_back(label_ + ": ignored the rotation, translation and scale of " +
                          plural(posed_joints_, "HAnimJoint node") +
                          ": a pose; the skeleton is read in its default pose");
    }
  }

  static std::string describe(const XMLElement& element) {
    std::string text = std::string("<").append(element.Name());
    for (const char* key : {"name", "DEF", "USE"}) {
      if (const std::string_view value = attribute(element, key); !value.empty()) {
        return text.append(" ").append(key).append("=").append(quoted(value)).append(">");
      }
    }
    return text + ">";
  }

  ModelError error(ModelErrorKind kind, const XMLElement& element, const std::string& what) const {
    return {kind, label_ + ":" + std::to_string(element.GetLineNum()) + ": " + describe(element) + ": " + what};
  }

  std::string label_;
  Placement file_frame_;
  RawHumanoid* out_ = nullptr;
  int humanoid_line_ = 0;  // of the humanoid read, 0 before it
  std::string creator_;    // the head's creator meta
  std::map<std::string, const XMLElement*, std::less<>> definitions_;  // DEF names, as far as read
  std::map<std::string, int, std::less<>> names_;  // joint, segment and site names, with their lines
  std::vector<Ignored> ignored_;                   // in the order first met
  int posed_joints_ = 0;
};

}  // namespace

Result<RawHumanoid, ModelError> read_hanim_x3d(std::string_view text, std::string_view source,
                                               const FileFrame& frame) {
  const std::string label(source.empty() ? std::string_view("<input>") : source);
  if (!is_valid(frame)) {
    return ModelError{ModelErrorKind::bad_value, label + ": the file frame's up and forward axes must be "
                                                         "perpendicular and its scale finite and positive"};
  }
  if (text.size() > max_humanoid_bytes) {
    return ModelError{ModelErrorKind::too_large, label + ": input is " + std::to_string(text.size()) +
                                                     " bytes, over the limit of " + std::to_string(max_humanoid_bytes) +
                                                     " bytes"};
  }
  tinyxml2::XMLDocument document;
  if (document.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    return ModelError{ModelErrorKind::malformed_xml, label + ":" + std::to_string(document.ErrorLineNum()) +
                                                         ": malformed XML: " + document.ErrorStr()};
  }
  RawHumanoid humanoid;
  if (auto problem = Reader(label, frame).read(document, humanoid)) return *problem;
  return humanoid;
}

Result<RawHumanoid, ModelError> read_hanim_x3d_file(const std::string& path, const FileFrame& frame) {
  auto text = read_humanoid_file_text(path);
  if (!text) return text.error();
  return read_hanim_x3d(text.value(), path, frame);
}

}  // namespace strider::motion
