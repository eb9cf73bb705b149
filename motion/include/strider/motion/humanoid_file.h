#pragma once
// Humanoid files of any format the library reads, told apart by their content, not their name:
//   thesis_xml  the thesis's humanoid XML (humanoid_xml.h), whose root element is <Humanoid>;
//   hanim_x3d   an H-Anim humanoid in X3D's XML encoding (hanim_x3d.h), root <X3D> or <HAnimHumanoid>;
//   bvh         a BVH motion capture (bvh.h), first word HIERARCHY: its hierarchy as a humanoid
//               (clip.h's humanoid_from_bvh; its frames are read by clip.h, not here).
// The frame is the caller's: each file is read in the FileFrame given (the Little's own file with
// FileFrame::little(), X3D files in H-Anim's frame with FileFrame::hanim()).

#include <optional>
#include <string>
#include <string_view>

#include "strider/motion/humanoid_xml.h"
#include "strider/motion/model_error.h"
#include "strider/motion/raw_humanoid.h"
#include "strider/motion/result.h"

namespace strider::motion {

enum class HumanoidFileKind { thesis_xml, hanim_x3d, bvh };

// The kind of `text`: BVH by its first word, else by its root element, after any XML declaration,
// processing instructions, comments and DOCTYPE; nothing when it is none of the kinds.
std::optional<HumanoidFileKind> humanoid_file_kind(std::string_view text);

// Reads `text` with the reader of its kind. An unknown kind is an unknown_element error: "source:
// neither a strider humanoid (<Humanoid>), an H-Anim X3D file (<X3D>/<HAnimHumanoid>) nor BVH
// (HIERARCHY)".
Result<RawHumanoid, ModelError> read_humanoid_text(std::string_view text, std::string_view source,
                                                   const FileFrame& frame);

// Reads the file at `path` with the reader of its kind; `path` names it in errors.
Result<RawHumanoid, ModelError> read_humanoid_file(const std::string& path, const FileFrame& frame);

// The text of the file at `path`: an io error when it cannot be read, too_large when it is over
// max_humanoid_bytes, which is checked before the file is read.
Result<std::string, ModelError> read_humanoid_file_text(const std::string& path);

}  // namespace strider::motion
