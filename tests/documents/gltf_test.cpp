#include "strider/documents/gltf.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/gait_parameters.h"
#include "strider/motion/walk.h"

using namespace strider::documents;
using namespace strider::motion;
using json = nlohmann::json;

namespace {

constexpr double frame_time = 1.0 / 30.0;
constexpr std::string_view data_uri_prefix = "data:application/octet-stream;base64,";

// Two seconds of the Little's default walk at 30 frames a second.
std::vector<Pose> walk_frames(const SharedSkeleton& skeleton, std::size_t count = 61) {
  auto gait = resolve_gait({}, skeleton->body_height());
  REQUIRE(gait.ok());
  auto walk = Walk::build(skeleton, gait.value());
  REQUIRE(walk.ok());
  std::vector<Pose> frames;
  for (std::size_t i = 0; i < count; ++i) walk.value().sample(static_cast<double>(i) * frame_time, frames.emplace_back(*skeleton));
  return frames;
}

std::uint32_t u32_at(const std::string& bytes, std::size_t offset) {
  std::uint32_t value = 0;
  std::memcpy(&value, bytes.data() + offset, sizeof value);
  return value;
}

// A glTF asset read back: its JSON and its one buffer.
struct Asset {
  json gltf;
  std::string buffer;
};

// Reads a .glb, checking its header and chunks as the spec lays them out.
Asset read_glb(const std::string& glb) {
  REQUIRE(glb.size() >= 28);
  CHECK(glb.substr(0, 4) == "glTF");
  CHECK(u32_at(glb, 4) == 2);
  CHECK(u32_at(glb, 8) == glb.size());
  const std::uint32_t json_length = u32_at(glb, 12);
  CHECK(json_length % 4 == 0);
  CHECK(glb.substr(16, 4) == "JSON");
  const std::size_t bin_header = 20 + json_length;
  REQUIRE(bin_header + 8 <= glb.size());
  const std::uint32_t bin_length = u32_at(glb, bin_header);
  CHECK(bin_length % 4 == 0);
  CHECK(glb.substr(bin_header + 4, 4) == std::string("BIN\0", 4));
  CHECK(bin_header + 8 + bin_length == glb.size());
  const std::string text = glb.substr(20, json_length);
  CHECK(text.find_last_not_of(' ') + 1 >= text.size() - 3);  // padded with at most 3 spaces
  return {json::parse(text), glb.substr(bin_header + 8, bin_length)};
}

std::string base64_decoded(std::string_view text) {
  constexpr std::string_view alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes;
  std::uint32_t group = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    const auto value = alphabet.find(c);
    REQUIRE(value != std::string_view::npos);
    group = (group << 6) | static_cast<std::uint32_t>(value);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes.push_back(static_cast<char>((group >> bits) & 0xFF));
    }
  }
  return bytes;
}

Asset read_gltf(const std::string& text) {
  Asset asset{json::parse(text), {}};
  const std::string uri = asset.gltf["buffers"][0]["uri"];
  REQUIRE(uri.starts_with(data_uri_prefix));
  asset.buffer = base64_decoded(std::string_view(uri).substr(data_uri_prefix.size()));
  return asset;
}

// The floats of accessor `index`, checking that they lie within the buffer.
std::vector<float> floats_of(const Asset& asset, std::size_t index) {
  const json& accessor = asset.gltf["accessors"][index];
  const json& view = asset.gltf["bufferViews"][accessor["bufferView"].get<std::size_t>()];
  CHECK(accessor["componentType"] == 5126);
  const std::size_t offset = view["byteOffset"].get<std::size_t>();
  const std::size_t length = view["byteLength"].get<std::size_t>();
  REQUIRE(offset % 4 == 0);
  REQUIRE(offset + length <= asset.buffer.size());
  std::vector<float> values(length / sizeof(float));
  std::memcpy(values.data(), asset.buffer.data() + offset, length);
  return values;
}

// The sampler output accessor of the channel that animates `path` of `node`.
std::size_t output_of(const json& animation, std::size_t node, const std::string& path) {
  for (const json& channel : animation["channels"]) {
    if (channel["target"]["node"] == node && channel["target"]["path"] == path) {
      return animation["samplers"][channel["sampler"].get<std::size_t>()]["output"];
    }
  }
  FAIL("no " << path << " channel for node " << node);
  return 0;
}

glm::dvec3 vec3_of(const json& array) { return {array[0].get<double>(), array[1].get<double>(), array[2].get<double>()}; }

// Every node's world position in every frame, by our own FK over the asset's nodes and animation.
std::vector<std::vector<glm::dvec3>> world_positions_of(const Asset& asset) {
  const json& nodes = asset.gltf["nodes"];
  const json& animation = asset.gltf["animations"][0];
  std::vector<int> parents(nodes.size(), -1);
  for (std::size_t node = 0; node < nodes.size(); ++node) {
    for (const json& child : nodes[node].value("children", json::array())) parents[child.get<std::size_t>()] = static_cast<int>(node);
  }
  std::vector<std::vector<float>> rotations;
  for (std::size_t node = 0; node < nodes.size(); ++node) rotations.push_back(floats_of(asset, output_of(animation, node, "rotation")));
  const std::vector<float> root = floats_of(asset, output_of(animation, 0, "translation"));
  std::vector<std::vector<glm::dvec3>> frames(root.size() / 3, std::vector<glm::dvec3>(nodes.size()));
  for (std::size_t frame = 0; frame < frames.size(); ++frame) {
    std::vector<glm::dquat> orientations(nodes.size());
    for (std::size_t node = 0; node < nodes.size(); ++node) {
      const float* q = &rotations[node][4 * frame];
      const glm::dquat local(q[3], q[0], q[1], q[2]);  // glTF's x y z w
      if (parents[node] < 0) {
        frames[frame][node] = {root[3 * frame], root[3 * frame + 1], root[3 * frame + 2]};
        orientations[node] = local;
        continue;
      }
      const auto parent = static_cast<std::size_t>(parents[node]);
      frames[frame][node] = frames[frame][parent] + orientations[parent] * vec3_of(nodes[node]["translation"]);
      orientations[node] = orientations[parent] * local;
    }
  }
  return frames;
}

// The largest distance, over frames and joints, between the asset's joints and motion::forward_kinematics,
// in metres / metres_per_unit.
double largest_fk_difference(const Asset& asset, const Skeleton& skeleton, const std::vector<Pose>& frames,
                             double metres_per_unit) {
  const auto positions = world_positions_of(asset);
  REQUIRE(positions.size() == frames.size());
  WorldPose world(skeleton);
  double largest = 0.0;
  for (std::size_t frame = 0; frame < frames.size(); ++frame) {
    forward_kinematics(skeleton, frames[frame], world);
    for (std::size_t joint = 0; joint < skeleton.joint_count(); ++joint) {
      largest = std::max(largest, glm::distance(positions[frame][joint] / metres_per_unit, world.positions[joint]));
    }
  }
  return largest;
}

}  // namespace

TEST_CASE("write_gltf's GLB holds a node per joint in the skeleton's hierarchy", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  const std::vector<Pose> frames = walk_frames(skeleton);
  const Asset asset = read_glb(write_gltf(*skeleton, frames, frame_time));
  const json& gltf = asset.gltf;
  CHECK(gltf["asset"]["version"] == "2.0");
  CHECK(gltf["asset"]["generator"] == "strider");
  CHECK(gltf["scene"] == 0);
  CHECK(gltf["scenes"][0]["nodes"] == json::array({0}));
  REQUIRE(gltf["nodes"].size() == skeleton->joint_count());
  std::vector<int> parents(skeleton->joint_count(), no_parent);
  for (std::size_t node = 0; node < skeleton->joint_count(); ++node) {
    const json& n = gltf["nodes"][node];
    CHECK(n["name"] == skeleton->joint_names()[node]);
    CHECK(glm::distance(vec3_of(n["translation"]), skeleton->rest_offsets()[node]) < 1e-12);
    CHECK_FALSE(n.contains("rotation"));  // the identity, glTF's default
    for (const json& child : n.value("children", json::array())) parents[child.get<std::size_t>()] = static_cast<int>(node);
  }
  CHECK(std::equal(parents.begin(), parents.end(), skeleton->parents().begin()));
  CHECK(gltf["buffers"].size() == 1);
  CHECK_FALSE(gltf["buffers"][0].contains("uri"));
  CHECK(gltf["buffers"][0]["byteLength"].get<std::size_t>() <= asset.buffer.size());
}

TEST_CASE("write_gltf's animation has LINEAR samplers sharing one time accessor with its min and max", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  const std::vector<Pose> frames = walk_frames(skeleton);
  GltfOptions options;
  options.animation_name = "stroll";
  const Asset asset = read_glb(write_gltf(*skeleton, frames, frame_time, options));
  REQUIRE(asset.gltf["animations"].size() == 1);
  const json& animation = asset.gltf["animations"][0];
  CHECK(animation["name"] == "stroll");
  CHECK(animation["channels"].size() == skeleton->joint_count() + 1);
  const json& input = animation["samplers"][0]["input"];
  for (const json& sampler : animation["samplers"]) {
    CHECK(sampler["interpolation"] == "LINEAR");
    CHECK(sampler["input"] == input);
    const json& output = asset.gltf["accessors"][sampler["output"].get<std::size_t>()];
    CHECK(output["count"] == frames.size());
    CHECK((output["type"] == "VEC4" || output["type"] == "VEC3"));
  }
  const json& times = asset.gltf["accessors"][input.get<std::size_t>()];
  CHECK(times["type"] == "SCALAR");
  CHECK(times["count"] == frames.size());
  const std::vector<float> values = floats_of(asset, input);
  REQUIRE(values.size() == frames.size());
  CHECK(times["min"] == json::array({values.front()}));
  CHECK(times["max"] == json::array({values.back()}));
  CHECK(values.front() == 0.0f);
  CHECK(values.back() == Approx(2.0));
  CHECK(std::is_sorted(values.begin(), values.end()));
}

TEST_CASE("joint positions from the GLB's buffer are motion::forward_kinematics's in every frame", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  const std::vector<Pose> frames = walk_frames(skeleton);
  const Asset asset = read_glb(write_gltf(*skeleton, frames, frame_time));
  CHECK(largest_fk_difference(asset, *skeleton, frames, 1.0) < 1e-6 * skeleton->body_height());
}

TEST_CASE("a .gltf holds the GLB's JSON with the same buffer as a base64 data URI", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  const std::vector<Pose> frames = walk_frames(skeleton, 5);
  const Asset glb = read_glb(write_gltf(*skeleton, frames, frame_time));
  GltfOptions options;
  options.container = GltfContainer::gltf;
  const Asset gltf = read_gltf(write_gltf(*skeleton, frames, frame_time, options));
  CHECK(gltf.buffer == glb.buffer);
  json without_uri = gltf.gltf;
  without_uri["buffers"][0].erase("uri");
  CHECK(without_uri == glb.gltf);
  CHECK(largest_fk_difference(gltf, *skeleton, frames, 1.0) < 1e-6 * skeleton->body_height());
}

TEST_CASE("metres_per_unit scales every length and no rotation", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  const std::vector<Pose> frames = walk_frames(skeleton, 10);
  GltfOptions options;
  options.metres_per_unit = 0.25;
  const Asset asset = read_glb(write_gltf(*skeleton, frames, frame_time, options));
  CHECK(vec3_of(asset.gltf["nodes"][3]["translation"]) == skeleton->rest_offsets()[3] * 0.25);
  CHECK(largest_fk_difference(asset, *skeleton, frames, 0.25) < 1e-6 * skeleton->body_height());
}

TEST_CASE("consecutive rotations are written in one hemisphere", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  std::vector<Pose> frames(4, Pose(*skeleton));
  const glm::dquat turn = glm::angleAxis(0.3, glm::dvec3(1.0, 0.0, 0.0));
  for (std::size_t i = 0; i < frames.size(); ++i) frames[i].local_rotations[3] = i % 2 == 0 ? turn : -turn;
  const Asset asset = read_glb(write_gltf(*skeleton, frames, frame_time));
  const std::vector<float> q = floats_of(asset, output_of(asset.gltf["animations"][0], 3, "rotation"));
  REQUIRE(q.size() == 16);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(q[4 * i] == Approx(turn.x));  // x y z w, never flipped to -turn
    CHECK(q[4 * i + 3] == Approx(turn.w));
  }
}

TEST_CASE("the skin's inverse bind matrices undo each joint's rest translation", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  const std::vector<Pose> frames = walk_frames(skeleton, 2);
  const Asset asset = read_glb(write_gltf(*skeleton, frames, frame_time));
  REQUIRE(asset.gltf["skins"].size() == 1);
  const json& skin = asset.gltf["skins"][0];
  CHECK(skin["skeleton"] == 0);
  CHECK(skin["joints"].size() == skeleton->joint_count());
  const std::vector<float> matrices = floats_of(asset, skin["inverseBindMatrices"].get<std::size_t>());
  REQUIRE(matrices.size() == 16 * skeleton->joint_count());
  for (std::size_t joint = 0; joint < skeleton->joint_count(); ++joint) {
    const float* m = &matrices[16 * joint];
    const glm::dvec3 translation(m[12], m[13], m[14]);
    CHECK(glm::distance(translation, -skeleton->rest_centres()[joint]) < 1e-5);
    CHECK((m[0] == 1.0f && m[5] == 1.0f && m[10] == 1.0f && m[15] == 1.0f && m[3] == 0.0f && m[7] == 0.0f));
  }
}

TEST_CASE("write_gltf refuses what glTF cannot hold", "[gltf]") {
  const SharedSkeleton skeleton = little_humanoid();
  std::vector<Pose> frames = walk_frames(skeleton, 2);
  CHECK_THROWS_AS(write_gltf(*skeleton, std::span<const Pose>(), frame_time), std::invalid_argument);
  CHECK_THROWS_AS(write_gltf(*skeleton, frames, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(write_gltf(*skeleton, frames, std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(write_gltf(*skeleton, frames, 1e-50), std::invalid_argument);  // 0 and 1e-50 are one float
  GltfOptions options;
  options.metres_per_unit = 0.0;
  CHECK_THROWS_AS(write_gltf(*skeleton, frames, frame_time, options), std::invalid_argument);
  frames[1].local_rotations[2] = glm::dquat(2.0, 0.0, 0.0, 0.0);
  CHECK_THROWS_WITH(write_gltf(*skeleton, frames, frame_time), Catch::Matchers::StartsWith("write_gltf: frames[1]: "));
}

TEST_CASE("base64_of is RFC 4648's", "[gltf]") {
  CHECK(base64_of("") == "");
  CHECK(base64_of("f") == "Zg==");
  CHECK(base64_of("fo") == "Zm8=");
  CHECK(base64_of("foo") == "Zm9v");
  CHECK(base64_of("foob") == "Zm9vYg==");
  CHECK(base64_of("fooba") == "Zm9vYmE=");
  CHECK(base64_of("foobar") == "Zm9vYmFy");
  CHECK(base64_of(std::string("\xff\x00\xfe", 3)) == "/wD+");
}
