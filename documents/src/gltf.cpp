#include "strider/documents/gltf.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

namespace strider::documents {
namespace {

using json = nlohmann::ordered_json;
using motion::Pose;
using motion::Skeleton;

static_assert(std::endian::native == std::endian::little, "glTF buffers are little-endian, as this machine's floats");

constexpr std::uint32_t glb_magic = 0x46546C67;       // "glTF"
constexpr std::uint32_t glb_version = 2;
constexpr std::uint32_t json_chunk_type = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t bin_chunk_type = 0x004E4942;   // "BIN\0"
constexpr std::size_t glb_header_bytes = 12;
constexpr std::size_t chunk_header_bytes = 8;
constexpr int float_component_type = 5126;  // componentType FLOAT

// The one buffer of the asset, with the bufferViews and accessors that describe it.
class Buffer {
 public:
  // `values` as a new bufferView and an accessor of its elements of `type` ("SCALAR", "VEC3", "VEC4",
  // "MAT4"), `components` floats each; returns the accessor's index.
  std::size_t add(std::span<const float> values, std::size_t components, const char* type) {
    const std::size_t offset = bytes_.size();
    bytes_.resize(offset + values.size_bytes());
    std::memcpy(bytes_.data() + offset, values.data(), values.size_bytes());
    views_.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size_bytes()}});
    accessors_.push_back({{"bufferView", views_.size() - 1},
                          {"componentType", float_component_type},
                          {"count", values.size() / components},
                          {"type", type}});
    return accessors_.size() - 1;
  }

  json& accessor(std::size_t index) { return accessors_[index]; }
  std::size_t size() const { return bytes_.size(); }
  std::string take_bytes() { return std::move(bytes_); }
  json take_accessors() { return std::move(accessors_); }
  json take_views() { return std::move(views_); }

 private:
  std::string bytes_;
  json views_ = json::array();
  json accessors_ = json::array();
};

json json_of(const glm::dvec3& vector) { return {vector.x, vector.y, vector.z}; }

void check_writable(const Skeleton& skeleton, std::span<const Pose> frames, double frame_time,
                    const GltfOptions& options) {
  if (frames.empty()) throw std::invalid_argument("write_gltf: expected at least one frame, got none");
  if (!std::isfinite(frame_time) || frame_time <= 0.0) {
    throw std::invalid_argument("write_gltf: the frame time must be finite and positive");
  }
  if (!std::isfinite(options.metres_per_unit) || options.metres_per_unit <= 0.0) {
    throw std::invalid_argument("write_gltf: metres_per_unit must be finite and positive");
  }
  for (std::size_t frame = 0; frame < frames.size(); ++frame) {
    if (auto problem = motion::validate_pose(skeleton, frames[frame])) {
      throw std::invalid_argument(
          std::string("write_gltf: frames[").append(std::to_string(frame)).append("]: ").append(*problem));
    }
  }
}

// Frame i at i × frame_time seconds, with the min and max the spec requires of a sampler's input.
std::size_t add_times(Buffer& buffer, std::size_t count, double frame_time) {
  std::vector<float> times(count);
  for (std::size_t frame = 0; frame < count; ++frame) {
    times[frame] = static_cast<float>(static_cast<double>(frame) * frame_time);
    if (!std::isfinite(times[frame]) || (frame > 0 && !(times[frame] > times[frame - 1]))) {
      throw std::invalid_argument(std::string("write_gltf: frame ").append(std::to_string(frame)).append(
          "'s time is not finite or not later than the one before as a 32-bit float"));
    }
  }
  const std::size_t accessor = buffer.add(times, 1, "SCALAR");
  buffer.accessor(accessor)["min"] = json::array({times.front()});
  buffer.accessor(accessor)["max"] = json::array({times.back()});
  return accessor;
}

// The root's translation over the frames: its rest centre plus the root translation, in metres.
std::size_t add_root_translations(Buffer& buffer, const Skeleton& skeleton, std::span<const Pose> frames,
                                  double metres_per_unit) {
  std::vector<float> translations;
  translations.reserve(3 * frames.size());
  for (const Pose& pose : frames) {
    const glm::dvec3 metres = (skeleton.rest_offsets()[0] + pose.root_translation) * metres_per_unit;
    for (int axis = 0; axis < 3; ++axis) translations.push_back(static_cast<float>(metres[axis]));
  }
  return buffer.add(translations, 3, "VEC3");
}

// A joint's local rotations over the frames as x y z w, each in the hemisphere of the one before.
std::size_t add_rotations(Buffer& buffer, std::span<const Pose> frames, std::size_t joint) {
  std::vector<float> rotations;
  rotations.reserve(4 * frames.size());
  glm::dquat previous = frames[0].local_rotations[joint];
  for (const Pose& pose : frames) {
    glm::dquat rotation = pose.local_rotations[joint];
    if (glm::dot(rotation, previous) < 0.0) rotation = -rotation;
    previous = rotation;
    for (const double component : {rotation.x, rotation.y, rotation.z, rotation.w}) {
      rotations.push_back(static_cast<float>(component));
    }
  }
  return buffer.add(rotations, 4, "VEC4");
}

// Each joint's rest world position, metres: its offsets from the root's rest centre down.
std::vector<glm::dvec3> rest_positions(const Skeleton& skeleton, double metres_per_unit) {
  std::vector<glm::dvec3> positions(skeleton.joint_count());
  for (std::size_t joint = 0; joint < skeleton.joint_count(); ++joint) {
    const int parent = skeleton.parents()[joint];
    const glm::dvec3 offset = skeleton.rest_offsets()[joint] * metres_per_unit;
    positions[joint] = parent == motion::no_parent ? offset : positions[static_cast<std::size_t>(parent)] + offset;
  }
  return positions;
}

// The skin's inverse bind matrices, column-major: each joint's rest transform, a translation, undone.
std::size_t add_inverse_bind_matrices(Buffer& buffer, const Skeleton& skeleton, double metres_per_unit) {
  std::vector<float> matrices;
  matrices.reserve(16 * skeleton.joint_count());
  for (const glm::dvec3& rest : rest_positions(skeleton, metres_per_unit)) {
    const glm::vec3 undo(glm::dvec3(0.0) - rest);  // 0 - x rather than -x: a zero stays +0
    matrices.insert(matrices.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, undo.x, undo.y, undo.z, 1});
  }
  return buffer.add(matrices, 16, "MAT4");
}

json nodes_json(const Skeleton& skeleton, double metres_per_unit) {
  json nodes = json::array();
  for (std::size_t joint = 0; joint < skeleton.joint_count(); ++joint) {
    nodes.push_back({{"name", skeleton.joint_names()[joint]},
                     {"translation", json_of(skeleton.rest_offsets()[joint] * metres_per_unit)}});
    const int parent = skeleton.parents()[joint];
    if (parent != motion::no_parent) nodes[static_cast<std::size_t>(parent)]["children"].push_back(joint);
  }
  return nodes;
}

json skin_json(Buffer& buffer, const Skeleton& skeleton, double metres_per_unit) {
  json joints = json::array();
  for (std::size_t joint = 0; joint < skeleton.joint_count(); ++joint) joints.push_back(joint);
  return {{"name", skeleton.name()},
          {"inverseBindMatrices", add_inverse_bind_matrices(buffer, skeleton, metres_per_unit)},
          {"skeleton", 0},
          {"joints", std::move(joints)}};
}

json animation_json(Buffer& buffer, const Skeleton& skeleton, std::span<const Pose> frames, double frame_time,
                    const GltfOptions& options) {
  const std::size_t times = add_times(buffer, frames.size(), frame_time);
  json samplers = json::array();
  json channels = json::array();
  const auto add_channel = [&](std::size_t output, std::size_t node, const char* path) {
    samplers.push_back({{"input", times}, {"interpolation", "LINEAR"}, {"output", output}});
    channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
  };
  add_channel(add_root_translations(buffer, skeleton, frames, options.metres_per_unit), 0, "translation");
  for (std::size_t joint = 0; joint < skeleton.joint_count(); ++joint) {
    add_channel(add_rotations(buffer, frames, joint), joint, "rotation");
  }
  return {{"name", options.animation_name}, {"channels", std::move(channels)}, {"samplers", std::move(samplers)}};
}

// The asset's JSON, its buffer without a URI; `buffer` gets the bytes.
json asset_json(Buffer& buffer, const Skeleton& skeleton, std::span<const Pose> frames, double frame_time,
                const GltfOptions& options) {
  json asset = json::object();
  asset["asset"] = {{"version", "2.0"}, {"generator", "strider"}};
  asset["scene"] = 0;
  asset["scenes"] = json::array({json{{"name", skeleton.name()}, {"nodes", json::array({0})}}});
  asset["nodes"] = nodes_json(skeleton, options.metres_per_unit);
  asset["skins"] = json::array({skin_json(buffer, skeleton, options.metres_per_unit)});
  asset["animations"] = json::array({animation_json(buffer, skeleton, frames, frame_time, options)});
  asset["accessors"] = buffer.take_accessors();
  asset["bufferViews"] = buffer.take_views();
  asset["buffers"] = json::array({json{{"byteLength", buffer.size()}}});
  return asset;
}

std::string text_of(const json& asset) {
  try {
    return asset.dump();
  } catch (const json::type_error&) {
    throw std::invalid_argument("write_gltf: a joint or humanoid name is not UTF-8, which glTF's JSON needs");
  }
}

void append_u32(std::string& out, std::uint32_t value) {
  char bytes[4];
  std::memcpy(bytes, &value, sizeof bytes);
  out.append(bytes, sizeof bytes);
}

// The 12-byte header, the JSON chunk padded with spaces and the BIN chunk padded with zeros, each
// to a multiple of 4 bytes.
std::string glb_of(std::string text, std::string bin) {
  text.resize((text.size() + 3) / 4 * 4, ' ');
  bin.resize((bin.size() + 3) / 4 * 4, '\0');
  const std::size_t length = glb_header_bytes + 2 * chunk_header_bytes + text.size() + bin.size();
  if (length > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument(std::string("write_gltf: ").append(std::to_string(length)).append(
        " bytes, more than a GLB can hold (4 GiB)"));
  }
  std::string glb;
  glb.reserve(length);
  append_u32(glb, glb_magic);
  append_u32(glb, glb_version);
  append_u32(glb, static_cast<std::uint32_t>(length));
  append_u32(glb, static_cast<std::uint32_t>(text.size()));
  append_u32(glb, json_chunk_type);
  glb.append(text);
  append_u32(glb, static_cast<std::uint32_t>(bin.size()));
  append_u32(glb, bin_chunk_type);
  glb.append(bin);
  return glb;
}

}  // namespace

std::string write_gltf(const Skeleton& skeleton, std::span<const Pose> frames, double frame_time,
                       const GltfOptions& options) {
  check_writable(skeleton, frames, frame_time, options);
  Buffer buffer;
  json asset = asset_json(buffer, skeleton, frames, frame_time, options);
  if (options.container == GltfContainer::glb) return glb_of(text_of(asset), buffer.take_bytes());
  asset["buffers"][0]["uri"] = std::string("data:application/octet-stream;base64,").append(base64_of(buffer.take_bytes()));
  return text_of(asset);
}

std::string base64_of(std::string_view bytes) {
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t at = 0; at < bytes.size(); at += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - at);
    std::uint32_t group = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      group = (group << 8) | (i < n ? static_cast<unsigned char>(bytes[at + i]) : 0u);
    }
    for (std::size_t i = 0; i < 4; ++i) out.push_back(i <= n ? alphabet[(group >> (18 - 6 * i)) & 0x3F] : '=');
  }
  return out;
}

}  // namespace strider::documents
