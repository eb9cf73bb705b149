#include "strider/motion/humanoid_file.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <utility>

#include "strider/motion/bvh.h"
#include "strider/motion/clip.h"
#include "strider/motion/hanim_x3d.h"

namespace strider::motion {
namespace {

// Moves `at` past the next `end`; false when there is none.
bool skip_past(std::string_view text, std::size_t& at, std::string_view end) {
  const std::size_t found = text.find(end, at);
  if (found == std::string_view::npos) return false;
  at = found + end.size();
  return true;
}

// Moves `at` past a DOCTYPE declaration, whose internal subset in [ ] may hold '>'.
bool skip_doctype(std::string_view text, std::size_t& at) {
  bool in_subset = false;
  for (; at < text.size(); ++at) {
    if (text[at] == '[' || text[at] == ']') in_subset = text[at] == '[';
    if (text[at] == '>' && !in_subset) {
      ++at;
      return true;
    }
  }
  return false;
}

// The name of the document's root element; empty when the text does not come to one.
std::string_view root_element_name(std::string_view text) {
  std::size_t at = text.starts_with("\xEF\xBB\xBF") ? 3 : 0;  // a UTF-8 byte order mark
  while (true) {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    const std::string_view rest = text.substr(at);
    bool skipped = false;
    if (rest.starts_with("<?")) {
      skipped = skip_past(text, at, "?>");
    } else if (rest.starts_with("<!--")) {
      skipped = skip_past(text, at, "-->");
    } else if (rest.starts_with("<!DOCTYPE")) {
      skipped = skip_doctype(text, at);
    } else if (rest.starts_with("<")) {
      const std::size_t end = rest.find_first_of(" \t\r\n/>", 1);
      return rest.substr(1, (end == std::string_view::npos ? rest.size() : end) - 1);
    }
    if (!skipped) return {};
  }
}

// A BVH file's hierarchy as a humanoid; its reader's errors as model errors.
Result<RawHumanoid, ModelError> read_bvh_humanoid(std::string_view text, std::string_view source, const FileFrame& frame) {
  auto animation = read_bvh(text, source);
  if (!animation) {
    const BvhErrorKind kind = animation.error().kind;
    const ModelErrorKind model_kind = kind == BvhErrorKind::io          ? ModelErrorKind::io
                                      : kind == BvhErrorKind::too_large ? ModelErrorKind::too_large
                                      : kind == BvhErrorKind::bad_number ? ModelErrorKind::bad_number
                                                                          : ModelErrorKind::bad_structure;
    return ModelError{model_kind, animation.error().message};
  }
  auto humanoid = humanoid_from_bvh(animation.value(), source, frame);
  if (!humanoid) return humanoid.error();
  return std::move(humanoid.value().humanoid);
}

}  // namespace

std::optional<HumanoidFileKind> humanoid_file_kind(std::string_view text) {
  if (is_bvh_text(text)) return HumanoidFileKind::bvh;
  const std::string_view root = root_element_name(text);
  if (root == "Humanoid") return HumanoidFileKind::thesis_xml;
  if (root == "X3D" || root == "HAnimHumanoid") return HumanoidFileKind::hanim_x3d;
  return std::nullopt;
}

Result<RawHumanoid, ModelError> read_humanoid_text(std::string_view text, std::string_view source,
                                                   const FileFrame& frame) {
  if (const auto kind = humanoid_file_kind(text)) {
    switch (*kind) {
      case HumanoidFileKind::thesis_xml: return read_humanoid_xml(text, source, frame);
      case HumanoidFileKind::hanim_x3d: return read_hanim_x3d(text, source, frame);
      case HumanoidFileKind::bvh: return read_bvh_humanoid(text, source, frame);
    }
  }
  const std::string label(source.empty() ? std::string_view("<input>") : source);
  return ModelError{ModelErrorKind::unknown_element,
                    label + ": neither a strider humanoid (<Humanoid>), an H-Anim X3D file (<X3D>/<HAnimHumanoid>) nor BVH "
                            "(HIERARCHY)"};
}

Result<RawHumanoid, ModelError> read_humanoid_file(const std::string& path, const FileFrame& frame) {
  auto text = read_humanoid_file_text(path);
  if (!text) return text.error();
  return read_humanoid_text(text.value(), path, frame);
}

Result<std::string, ModelError> read_humanoid_file_text(const std::string& path) {
  std::error_code code;
  const auto size = std::filesystem::file_size(path, code);
  if (code) return ModelError{ModelErrorKind::io, path + ": cannot read: " + code.message()};
  if (size > max_humanoid_bytes) {
    return ModelError{ModelErrorKind::too_large, path + ": input is " + std::to_string(size) +
                                                     " bytes, over the limit of " + std::to_string(max_humanoid_bytes) +
                                                     " bytes"};
  }
  std::ifstream file(path, std::ios::binary);
  std::string text(size, '\0');
  if (!file.read(text.data(), static_cast<std::streamsize>(size))) {
    return ModelError{ModelErrorKind::io, path + ": cannot read"};
  }
  return text;
}

}  // namespace strider::motion
