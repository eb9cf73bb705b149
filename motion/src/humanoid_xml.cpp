#include "strider/motion/humanoid_xml.h"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

#include <tinyxml2.h>

namespace strider::motion {
namespace {

using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

glm::dvec3 to_humanoid(const FileAxes& axes, const std::array<double, 3>& file) {
  return axes.position({file[0], file[1], file[2]});
}

// A rotation range about file axis `file_axis`, as a range about the matching humanoid axis.
void set_file_limit(const FileAxes& map, int file_axis, AngleRange range, JointLimits& limits) {
  for (int k = 0; k < 3; ++k) {
    if (map.file_axis[k] != file_axis) continue;
    limits.per_axis[k] = map.sign[k] > 0 ? range : AngleRange{0.0 - range.upper, 0.0 - range.lower};
  }
}

std::optional<AngleRange> file_limit(const FileAxes& map, int file_axis, const JointLimits& limits) {
  for (int k = 0; k < 3; ++k) {
    if (map.file_axis[k] != file_axis || !limits.per_axis[k]) continue;
    const AngleRange& range = *limits.per_axis[k];
    return map.sign[k] > 0 ? range : AngleRange{-range.upper, -range.lower};
  }
  return std::nullopt;
}

std::string quoted(std::string_view text) { return std::string("\"").append(text).append("\""); }

class Reader {
 public:
  Reader(std::string_view source, const FileFrame& frame) : source_(source), map_(FileAxes::of(frame)) {}

  std::optional<ModelError> read_humanoid(const XMLElement& element, RawHumanoid& out) {
    out.source = source_;
    if (auto error = check_attributes(element, {})) return error;
    for (const XMLNode* node = element.FirstChild(); node != nullptr; node = node->NextSibling()) {
      if (auto error = check_text(*node, element)) return error;
      const XMLElement* child = node->ToElement();
      if (child == nullptr) continue;
      const std::string_view tag = child->Name();
      std::optional<ModelError> error;
      if (tag != "Joint" && !seen_header_.insert(std::string(tag)).second) {
        error = this->error(ModelErrorKind::unknown_element, *child, "given twice");
      } else if (tag == "author") {
        error = read_text(*child, out.author);
      } else if (tag == "name") {
        error = read_text(*child, out.name);
      } else if (tag == "center") {
        error = read_humanoid_center(*child, out.centre);
      } else if (tag == "Joint") {
        out.roots.emplace_back();
        error = read_joint(*child, out.roots.back());
      } else {
        error = unknown_element(*child, element);
      }
      if (error) return error;
    }
    return std::nullopt;
  }

  ModelError error(ModelErrorKind kind, const XMLElement& element, const std::string& what) const {
    return {kind, source_ + ":" + std::to_string(element.GetLineNum()) + ": " + describe(element) + ": " + what};
  }

 private:
  static std::string describe(const XMLElement& element) {
    const char* name = element.Attribute("name");
    std::string text = std::string("<").append(element.Name());
    if (name != nullptr) text += " name=\"" + std::string(name) + "\"";
    return text + ">";
  }

  std::optional<ModelError> check_attributes(const XMLElement& element,
                                             std::initializer_list<std::string_view> allowed) const {
    for (const auto* attribute = element.FirstAttribute(); attribute != nullptr; attribute = attribute->Next()) {
      bool known = false;
      for (std::string_view name : allowed) known = known || name == attribute->Name();
      if (!known) {
        return error(ModelErrorKind::unknown_element, element,
                     "unknown attribute \"" + std::string(attribute->Name()) + "\"");
      }
    }
    return std::nullopt;
  }

  std::optional<ModelError> check_text(const XMLNode& node, const XMLElement& parent) const {
    const auto* text = node.ToText();
    if (text == nullptr) return std::nullopt;
    for (const char* c = text->Value(); *c != '\0'; ++c) {
      if (!std::isspace(static_cast<unsigned char>(*c))) {
        return error(ModelErrorKind::unknown_element, parent, "unexpected text \"" + std::string(text->Value()) + "\"");
      }
    }
    return std::nullopt;
  }

  std::optional<ModelError> unknown_element(const XMLElement& child, const XMLElement& parent) const {
    return error(ModelErrorKind::unknown_element, child,
                 "unknown element inside " + describe(parent));
  }

  std::optional<ModelError> check_empty(const XMLElement& element) const {
    for (const XMLNode* node = element.FirstChild(); node != nullptr; node = node->NextSibling()) {
      if (auto error = check_text(*node, element)) return error;
      if (const XMLElement* child = node->ToElement()) return unknown_element(*child, element);
    }
    return std::nullopt;
  }

  std::optional<ModelError> read_text(const XMLElement& element, std::string& out) const {
    if (auto error = check_attributes(element, {})) return error;
    for (const XMLNode* node = element.FirstChild(); node != nullptr; node = node->NextSibling()) {
      if (const XMLElement* child = node->ToElement()) return unknown_element(*child, element);
    }
    const char* text = element.GetText();
    out = text == nullptr ? "" : text;
    return std::nullopt;
  }

  // Parses exactly out.size() numbers from attribute `attribute`, which must be present.
  template <std::size_t N>
  std::optional<ModelError> read_numbers(const XMLElement& element, const char* attribute,
                                         std::array<double, N>& out) const {
    const char* text = element.Attribute(attribute);
    if (text == nullptr) {
      return error(ModelErrorKind::missing_attribute, element, "missing attribute \"" + std::string(attribute) + "\"");
    }
    const std::string_view all(text);
    std::size_t count = 0;
    std::size_t at = 0;
    while (true) {
      while (at < all.size() && std::isspace(static_cast<unsigned char>(all[at]))) ++at;
      if (at == all.size()) break;
      std::size_t end = at;
      while (end < all.size() && !std::isspace(static_cast<unsigned char>(all[end]))) ++end;
      std::string_view token = all.substr(at, end - at);
      at = end;
      if (count >= N) {  // only counted, for the message
        ++count;
        continue;
      }
      if (auto problem = parse_number(token, out[count])) {
        return error(ModelErrorKind::bad_number, element, std::string(attribute) + ": " + *problem);
      }
      ++count;
    }
    if (count != N) {
      return error(ModelErrorKind::bad_number, element,
                   std::string(attribute) + ": expected " + std::to_string(N) + " numbers, got " +
                       std::to_string(count) + " in \"" + std::string(all) + "\"");
    }
    return std::nullopt;
  }

  static std::optional<std::string> parse_number(std::string_view token, double& value) {
    std::string_view digits = token;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    const auto [end, status] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (status != std::errc() || end != digits.data() + digits.size() || digits.empty()) {
      if (status == std::errc::result_out_of_range) return quoted(token) + " is not finite";
      return quoted(token) + " is not a number";
    }
    if (!std::isfinite(value)) return quoted(token) + " is not finite";
    return std::nullopt;
  }

  std::optional<ModelError> read_humanoid_center(const XMLElement& element, glm::dvec3& out) const {
    if (auto error = check_attributes(element, {"value"})) return error;
    if (auto error = check_empty(element)) return error;
    std::array<double, 3> file{};
    if (auto error = read_numbers(element, "value", file)) return error;
    out = to_humanoid(map_, file);
    return std::nullopt;
  }

  std::optional<ModelError> read_centre(const XMLElement& element, glm::dvec3& out) const {
    std::array<double, 3> file{};
    if (auto error = read_numbers(element, "center", file)) return error;
    out = to_humanoid(map_, file);
    return std::nullopt;
  }

  std::optional<ModelError> read_range(const XMLElement& element, const char* attribute, int file_axis,
                                       JointLimits& limits) const {
    std::array<double, 2> range{};
    if (auto error = read_numbers(element, attribute, range)) return error;
    if (auto error = check_order(element, attribute, range[0], range[1])) return error;
    set_file_limit(map_, file_axis, {range[0], range[1]}, limits);
    return std::nullopt;
  }

  std::optional<ModelError> check_order(const XMLElement& element, const std::string& attribute, double lower,
                                        double upper) const {
    if (lower <= upper) return std::nullopt;
    std::ostringstream what;
    what << attribute << ": lower limit " << lower << " is above upper limit " << upper;
    return error(ModelErrorKind::bad_limit, element, what.str());
  }

  std::optional<ModelError> read_limits(const XMLElement& element, JointLimits& limits) const {
    static constexpr std::array<const char*, 3> per_axis = {"limitx", "limity", "limitz"};
    const bool has_triples = element.Attribute("llimit") != nullptr || element.Attribute("ulimit") != nullptr;
    for (int axis = 0; axis < 3; ++axis) {
      if (element.Attribute(per_axis[axis]) == nullptr) continue;
      if (has_triples) {
        return error(ModelErrorKind::bad_limit, element,
                     std::string("both llimit/ulimit and ") + per_axis[axis] + " given; use one form");
      }
      if (auto error = read_range(element, per_axis[axis], axis, limits)) return error;
    }
    if (!has_triples) return std::nullopt;
    std::array<double, 3> lower{};
    std::array<double, 3> upper{};
    if (auto error = read_numbers(element, "llimit", lower)) return error;
    if (auto error = read_numbers(element, "ulimit", upper)) return error;
    for (int axis = 0; axis < 3; ++axis) {
      const std::string label = std::string("llimit/ulimit ") + "xyz"[axis];
      if (auto error = check_order(element, label, lower[axis], upper[axis])) return error;
      set_file_limit(map_, axis, {lower[axis], upper[axis]}, limits);
    }
    return std::nullopt;
  }

  std::optional<ModelError> read_joint(const XMLElement& element, RawJoint& out) const {
    out.location.line = element.GetLineNum();
    if (auto error = check_attributes(element, {"name", "center", "limitx", "limity", "limitz", "llimit", "ulimit"})) {
      return error;
    }
    if (auto error = read_name(element, out.name)) return error;
    if (auto error = read_centre(element, out.centre)) return error;
    if (auto error = read_limits(element, out.limits)) return error;
    for (const XMLNode* node = element.FirstChild(); node != nullptr; node = node->NextSibling()) {
      if (auto error = check_text(*node, element)) return error;
      const XMLElement* child = node->ToElement();
      if (child == nullptr) continue;
      const std::string_view tag = child->Name();
      std::optional<ModelError> error;
      if (tag == "Joint") {
        out.children.emplace_back();
        error = read_joint(*child, out.children.back());
      } else if (tag == "Segment") {
        out.segments.emplace_back();
        error = read_segment(*child, out.segments.back());
      } else if (tag == "Site") {
        out.sites.emplace_back();
        error = read_site(*child, out.sites.back());
      } else {
        error = unknown_element(*child, element);
      }
      if (error) return error;
    }
    return std::nullopt;
  }

  std::optional<ModelError> read_name(const XMLElement& element, std::string& out) const {
    const char* name = element.Attribute("name");
    if (name == nullptr) return error(ModelErrorKind::missing_attribute, element, "missing attribute \"name\"");
    out = name;
    return std::nullopt;
  }

  std::optional<ModelError> read_segment(const XMLElement& element, RawSegment& out) const {
    out.location.line = element.GetLineNum();
    if (auto error = check_attributes(element, {"name", "mass"})) return error;
    if (auto error = check_empty(element)) return error;
    if (auto error = read_name(element, out.name)) return error;
    if (element.Attribute("mass") != nullptr) {
      std::array<double, 1> mass{};
      if (auto error = read_numbers(element, "mass", mass)) return error;
      out.mass = mass[0];
    }
    return std::nullopt;
  }

  std::optional<ModelError> read_site(const XMLElement& element, RawSite& out) const {
    out.location.line = element.GetLineNum();
    if (auto error = check_attributes(element, {"name", "center"})) return error;
    if (auto error = check_empty(element)) return error;
    if (auto error = read_name(element, out.name)) return error;
    return read_centre(element, out.centre);
  }

  std::string source_;
  FileAxes map_;
  std::set<std::string, std::less<>> seen_header_;  // author, name, center: at most once each
};

std::string format_number(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string format_numbers(std::initializer_list<double> values) {
  std::string text;
  for (double value : values) {
    if (!text.empty()) text += ' ';
    text += format_number(value);
  }
  return text;
}

class Writer {
 public:
  explicit Writer(const FileFrame& frame) : map_(FileAxes::of(frame)) {}

  void write_joint(const RawJoint& joint, tinyxml2::XMLDocument& document, XMLNode& parent) const {
    XMLElement* element = document.NewElement("Joint");
    element->SetAttribute("name", joint.name.c_str());
    element->SetAttribute("center", centre_text(joint.centre).c_str());
    static constexpr std::array<const char*, 3> per_axis = {"limitx", "limity", "limitz"};
    for (int file_axis = 0; file_axis < 3; ++file_axis) {
      if (auto range = file_limit(map_, file_axis, joint.limits)) {
        element->SetAttribute(per_axis[file_axis], format_numbers({range->lower, range->upper}).c_str());
      }
    }
    for (const RawJoint& child : joint.children) write_joint(child, document, *element);
    for (const RawSegment& segment : joint.segments) {
      XMLElement* node = document.NewElement("Segment");
      node->SetAttribute("name", segment.name.c_str());
      if (segment.mass) node->SetAttribute("mass", format_number(*segment.mass).c_str());
      element->InsertEndChild(node);
    }
    for (const RawSite& site : joint.sites) {
      XMLElement* node = document.NewElement("Site");
      node->SetAttribute("name", site.name.c_str());
      node->SetAttribute("center", centre_text(site.centre).c_str());
      element->InsertEndChild(node);
    }
    parent.InsertEndChild(element);
  }

  std::string centre_text(const glm::dvec3& centre) const {
    const glm::dvec3 file = map_.file_position(centre);
    return format_numbers({file[0], file[1], file[2]});
  }

 private:
  FileAxes map_;
};

ModelError too_large(const std::string& label, std::uintmax_t size) {
  return {ModelErrorKind::too_large, label + ": input is " + std::to_string(size) + " bytes, over the limit of " +
                                         std::to_string(max_humanoid_bytes) + " bytes"};
}

}  // namespace

bool parse_signed_axis(std::string_view text, SignedAxis& axis) {
  int sign = 0;
  if (text.size() == 2 && (text[0] == '+' || text[0] == '-')) {
    sign = text[0] == '+' ? 0 : 1;
    text.remove_prefix(1);
  }
  if (text.size() != 1 || text[0] < 'x' || text[0] > 'z') return false;
  axis = static_cast<SignedAxis>((text[0] - 'x') * 2 + sign);
  return true;
}

glm::dvec3 unit_vector(SignedAxis axis) {
  glm::dvec3 v(0.0);
  v[static_cast<int>(axis) / 2] = static_cast<int>(axis) % 2 == 0 ? 1.0 : -1.0;
  return v;
}

FileAxes FileAxes::of(const FileFrame& frame) {
  const glm::dvec3 up = unit_vector(frame.up);
  const glm::dvec3 forward = unit_vector(frame.forward);
  const std::array<glm::dvec3, 3> humanoid_axes = {glm::cross(up, forward), up, forward};
  FileAxes axes;
  for (int k = 0; k < 3; ++k) {
    for (int a = 0; a < 3; ++a) {
      if (humanoid_axes[k][a] != 0.0) {
        axes.file_axis[k] = a;
        axes.sign[k] = humanoid_axes[k][a];
      }
    }
  }
  axes.scale = frame.scale;
  return axes;
}

glm::dvec3 FileAxes::direction(const glm::dvec3& file) const {
  glm::dvec3 v;
  for (int k = 0; k < 3; ++k) v[k] = sign[k] * file[file_axis[k]] + 0.0;  // + 0.0: no -0
  return v;
}

glm::dvec3 FileAxes::file_position(const glm::dvec3& humanoid) const {
  glm::dvec3 file;
  for (int k = 0; k < 3; ++k) file[file_axis[k]] = sign[k] * humanoid[k] / scale;
  return file;
}

glm::dquat FileAxes::rotation(const glm::dquat& file) const {
  const glm::dvec3 axis = direction({file.x, file.y, file.z});
  return {file.w, axis.x, axis.y, axis.z};
}

bool is_valid(const FileFrame& frame) {
  return glm::dot(unit_vector(frame.up), unit_vector(frame.forward)) == 0.0 && std::isfinite(frame.scale) &&
         frame.scale > 0.0;
}

Result<RawHumanoid, ModelError> read_humanoid_xml(std::string_view text, std::string_view source,
                                                  const FileFrame& frame) {
  const std::string label(source.empty() ? std::string_view("<input>") : source);
  if (!is_valid(frame)) {
    return ModelError{ModelErrorKind::bad_value, label + ": the file frame's up and forward axes must be "
                                                         "perpendicular and its scale finite and positive"};
  }
  if (text.size() > max_humanoid_bytes) return too_large(label, text.size());
  tinyxml2::XMLDocument document;
  if (document.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    return ModelError{ModelErrorKind::malformed_xml, label + ":" + std::to_string(document.ErrorLineNum()) +
                                                         ": malformed XML: " + document.ErrorStr()};
  }
  Reader reader(label, frame);
  const XMLElement* root = nullptr;
  for (const XMLNode* node = document.FirstChild(); node != nullptr; node = node->NextSibling()) {
    const XMLElement* element = node->ToElement();
    if (element == nullptr) continue;
    if (root != nullptr || std::string_view(element->Name()) != "Humanoid") {
      return reader.error(ModelErrorKind::unknown_element, *element,
                          root != nullptr ? "a second top-level element" : "the top-level element must be <Humanoid>");
    }
    root = element;
  }
  if (root == nullptr) return ModelError{ModelErrorKind::missing_attribute, label + ": no <Humanoid> element"};
  RawHumanoid humanoid;
  if (auto error = reader.read_humanoid(*root, humanoid)) return *error;
  return humanoid;
}

Result<RawHumanoid, ModelError> read_humanoid_xml_file(const std::string& path, const FileFrame& frame) {
  std::error_code code;
  const auto size = std::filesystem::file_size(path, code);
  if (code) return ModelError{ModelErrorKind::io, path + ": cannot read: " + code.message()};
  if (size > max_humanoid_bytes) return too_large(path, size);
  std::ifstream file(path, std::ios::binary);
  std::string text(size, '\0');
  if (!file.read(text.data(), static_cast<std::streamsize>(size))) {
    return ModelError{ModelErrorKind::io, path + ": cannot read"};
  }
  return read_humanoid_xml(text, path, frame);
}

std::string write_humanoid_xml(const RawHumanoid& humanoid, const FileFrame& frame) {
  tinyxml2::XMLDocument document;
  document.InsertEndChild(document.NewDeclaration());
  XMLElement* root = document.NewElement("Humanoid");
  document.InsertEndChild(root);
  root->InsertNewChildElement("author")->SetText(humanoid.author.c_str());
  root->InsertNewChildElement("name")->SetText(humanoid.name.c_str());
  const Writer writer(frame);
  root->InsertNewChildElement("center")->SetAttribute("value", writer.centre_text(humanoid.centre).c_str());
  for (const RawJoint& joint : humanoid.roots) writer.write_joint(joint, document, *root);
  tinyxml2::XMLPrinter printer;
  document.Print(&printer);
  return printer.CStr();
}

}  // namespace strider::motion
