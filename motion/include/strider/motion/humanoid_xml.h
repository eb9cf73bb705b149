#pragma once
// Reading and writing the thesis's humanoid XML format (Memisoglu 2003, Appendix A.1):
//
//   <Humanoid>
//     <author>…</author> <name>…</name> <center value="x y z"/>
//     <Joint name="…" center="x y z" [limitx="lower upper"] [limity=…] [limitz=…]
//            [llimit="x y z" ulimit="x y z"]>
//       <Joint …/>…  <Segment name="…" [mass="m"]/>…  <Site name="…" center="x y z"/>…
//     </Joint>
//   </Humanoid>
//
// Joint and site centres are absolute rest positions. Limits are radians about the file's axes.
// The file may use another frame than the humanoid frame of skeleton.h; FileFrame says which.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/model_error.h"
#include "strider/motion/raw_humanoid.h"
#include "strider/motion/result.h"

namespace strider::motion {

inline constexpr std::size_t max_humanoid_bytes = 4u * 1024u * 1024u;

// A file axis with its sign, such as -z.
enum class SignedAxis { plus_x, minus_x, plus_y, minus_y, plus_z, minus_z };

// How a file's coordinates map to the humanoid frame: which file axis points up and which points
// forward (the humanoid's left is up x forward, so the file frame is right-handed), and how many
// model units one file unit is. Axes are whole, signed axes, so limits map exactly.
struct FileFrame {
  SignedAxis up = SignedAxis::plus_y;
  SignedAxis forward = SignedAxis::plus_z;
  double scale = 1.0;

  // H-Anim's own frame: +y up, +z forward, unit scale.
  static FileFrame hanim() { return {}; }
  // The Little humanoid's file frame: -z up, +x forward (so its left is -y).
  static FileFrame little() { return {SignedAxis::minus_z, SignedAxis::plus_x, 1.0}; }
};

// A signed axis as a unit vector of the file's coordinates.
glm::dvec3 unit_vector(SignedAxis axis);

// A file frame as a signed axis permutation and a scale: humanoid axis k (x left, y up, z forward)
// is sign[k] times file axis file_axis[k], lengths times scale. The permutation is a rotation P
// (the file frame is right-handed), so a file rotation R is P R P^-1 in the humanoid frame.
struct FileAxes {
  std::array<int, 3> file_axis{};
  std::array<double, 3> sign{};
  double scale = 1.0;

  static FileAxes of(const FileFrame& frame);
  glm::dvec3 direction(const glm::dvec3& file) const;  // not scaled; never -0
  glm::dvec3 position(const glm::dvec3& file) const { return direction(file) * scale; }
  glm::dvec3 file_position(const glm::dvec3& humanoid) const;  // position's inverse
  // P R P^-1: the quaternion (w, v) becomes (w, P v), the same turn about the mapped axis.
  glm::dquat rotation(const glm::dquat& file) const;
};

// Parses "+x", "-z", "y" (= "+y"); false when `text` is none of these.
bool parse_signed_axis(std::string_view text, SignedAxis& axis);
// Whether up and forward are perpendicular and the scale finite and positive.
bool is_valid(const FileFrame& frame);

// Reads XML text. `source` names the input in error messages. Checks syntax only: the size limit,
// well-formedness, known elements and attributes, numbers. Skeleton::build checks the rest.
Result<RawHumanoid, ModelError> read_humanoid_xml(std::string_view text, std::string_view source,
                                                  const FileFrame& frame);

// Reads a file: the size limit is checked before the file is read.
Result<RawHumanoid, ModelError> read_humanoid_xml_file(const std::string& path, const FileFrame& frame);

// Writes `humanoid` in the same format and frame; reading the text back with the same frame gives
// `humanoid` again, number for number, when the scale is 1 or a power of two.
std::string write_humanoid_xml(const RawHumanoid& humanoid, const FileFrame& frame);

}  // namespace strider::motion
