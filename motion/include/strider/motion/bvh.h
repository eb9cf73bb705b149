#pragma once
// Biovision Hierarchy (BVH) motion files: writing a skeleton's poses, and reading any BVH file into a
// format-neutral description.
//
//   HIERARCHY
//   ROOT name { OFFSET x y z  CHANNELS n c1 … cn  (JOINT name { … } | End Site { OFFSET x y z })… }
//   MOTION
//   Frames: N
//   Frame Time: seconds
//   N lines of values, one per channel, in hierarchy order
//
// A joint's rotation channels compose left to right: "Zrotation Yrotation Xrotation" is
// R = Rz * Ry * Rx. Angles are degrees. The root's position channels are its position, in place of
// its OFFSET (the common reading; the CMU files have a zero root OFFSET).

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"

namespace strider::motion {

inline constexpr std::size_t max_bvh_bytes = 256u * 1024u * 1024u;

enum class BvhChannel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

struct BvhJoint {
  std::string name;
  int parent = no_parent;                // index in BvhAnimation::joints
  glm::dvec3 offset{0.0};                // from the parent's centre, in the parent's frame
  std::vector<BvhChannel> channels;      // in the file's order
  std::size_t first_channel = 0;         // index of channels[0] within a frame
  std::optional<glm::dvec3> end_site;    // the End Site's offset, where the joint has one
};

struct BvhAnimation {
  std::vector<BvhJoint> joints;  // in file order: depth-first, parents before children
  std::size_t channel_count = 0;  // values per frame
  std::size_t frame_count = 0;
  double frame_time = 0.0;       // seconds
  std::vector<double> values;    // frame after frame, channel_count values each, as in the file

  std::span<const double> frame(std::size_t index) const {
    return std::span<const double>(values).subspan(index * channel_count, channel_count);
  }
};

enum class BvhErrorKind {
  io,                 // the file cannot be read
  too_large,          // over max_bvh_bytes, or more than max_joints joints
  bad_syntax,         // a missing or unexpected keyword, brace or name
  unknown_channel,    // a channel name BVH does not have, or one listed twice
  bad_number,         // not a number, or a count or frame time out of its domain
  missing_motion,     // the hierarchy is not followed by a MOTION section
  wrong_value_count,  // a frame line with the wrong number of values, or not "Frames:" lines
};

struct BvhError {
  BvhErrorKind kind;
  std::string message;  // "source:line: what is wrong"
};

// Whether `text` is BVH by its content: its first word (after any byte order mark and white space)
// is HIERARCHY.
bool is_bvh_text(std::string_view text);

// Reads BVH text with LF, CRLF or mixed line endings; joint names run to the end of their line.
// `source` names the input in error messages. One hierarchy (ROOT) only.
Result<BvhAnimation, BvhError> read_bvh(std::string_view text, std::string_view source);

// Reads a file: the size limit is checked before the file is read.
Result<BvhAnimation, BvhError> read_bvh_file(const std::string& path);

// Writes `frames` of `skeleton`, one frame every `frame_time` seconds, in the skeleton's joint
// order. OFFSETs are skeleton.rest_offsets(), but the root's is 0 0 0 (as in the CMU files), and its
// position channels are its rest centre plus the root translation: so readers that add the root's
// OFFSET to its position (three.js's BVHLoader) and readers that replace it (PyMO, read_bvh) put the
// figure in the same place. The root has the channels "Xposition Yposition Zposition Xrotation
// Yrotation Zrotation", every other joint the three rotations, so a joint's rotation is
// rotation_from_euler of its channels: the library's own Euler order. A leaf joint gets an End Site
// at its first site, or where its body part ends (a hand, the head, the toes: by the part's length
// as a fraction of body height, bvh.cpp), never at its own centre. Each angle is
// unwrapped against the previous frame, so a joint turning through 180 degrees does not jump by
// 360. Numbers are written in the shortest fixed notation that reads back to the same double.
// Throws std::invalid_argument when frame_time is not finite and positive, a pose is not valid for
// the skeleton (validate_pose), or a joint name has a line break.
void write_bvh(std::ostream& out, const Skeleton& skeleton, std::span<const Pose> frames, double frame_time);
std::string write_bvh(const Skeleton& skeleton, std::span<const Pose> frames, double frame_time);

}  // namespace strider::motion
