#pragma once
// glTF 2.0 export: a skeleton's poses as an animated node hierarchy, for three.js, Blender, Unity and
// the other tools that read glTF.
//
// Frames and units: glTF's frame is right-handed, +Y up, +Z the way a model faces, +X its left: the
// humanoid frame's axes (skeleton.h), so no axis changes. glTF's lengths are metres; every length
// written (node translations, the root's translation channel, the inverse bind matrices) is model
// units times GltfOptions::metres_per_unit. Times are seconds; rotations unit quaternions, written in
// glTF's order x, y, z, w.
//
// The asset ("asset.generator": "strider"):
// - a node per joint, in skeleton order (node i is joint i), named as the joint, children as the
//   skeleton's; at rest each node's translation is its rest offset from its parent (the root's: its
//   rest centre) and its rotation the identity; one scene holding the root node;
// - a skin of every joint (skeleton: the root), its inverse bind matrices the rest pose's; no mesh
//   uses it, so importers that build armatures from skins (Blender) get an armature;
// - one animation: per joint a rotation channel of its local rotations, and for the root a
//   translation channel of its rest centre plus the root translation; LINEAR samplers sharing one
//   time accessor, frame i at i × frame_time seconds. Consecutive quaternions are kept in the same
//   hemisphere, so a slerp between two frames turns the short way.
// The animation's and the skin's values are 32-bit floats in one buffer: a .glb's BIN chunk, or a
// .gltf's base64 data URI; the nodes' rest translations are JSON numbers.

#include <span>
#include <string>
#include <string_view>

#include "strider/motion/pose.h"
#include "strider/motion/skeleton.h"

namespace strider::documents {

enum class GltfContainer {
  glb,   // binary glTF: a 12-byte header, a JSON chunk and a BIN chunk holding the buffer
  gltf,  // JSON text, the buffer embedded as a "data:application/octet-stream;base64," URI
};

struct GltfOptions {
  GltfContainer container = GltfContainer::glb;
  std::string animation_name = "walk";
  double metres_per_unit = 1.0;  // metres per model unit: finite, > 0
};

// The glTF asset of `frames` of `skeleton`, one frame every `frame_time` seconds: the bytes of a .glb
// or the text of a .gltf, as options.container says. Throws std::invalid_argument when there are no
// frames, frame_time is not finite and positive, the frame times do not strictly increase as 32-bit
// floats, metres_per_unit is not finite and positive, or a pose is not valid for the skeleton
// (validate_pose).
std::string write_gltf(const motion::Skeleton& skeleton, std::span<const motion::Pose> frames, double frame_time,
                       const GltfOptions& options = {});

// `bytes` in base64 (RFC 4648, the standard alphabet, padded with '='), as data URIs hold it.
std::string base64_of(std::string_view bytes);

}  // namespace strider::documents
