#include "strider/motion/bvh.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/gtc/quaternion.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/humanoid_file.h"
#include "strider/motion/walk.h"
#include "strider/motion/joint_limits.h"
#include "strider/motion/pose.h"

#include "bvh_positions.h"

using namespace strider::motion;
using namespace strider::motion::testing;

namespace {

constexpr double pi = std::numbers::pi;

Pose random_pose(const Skeleton& skeleton, std::mt19937_64& random) {
  std::normal_distribution<double> normal;
  Pose pose(skeleton);
  pose.root_translation = {normal(random), normal(random), normal(random)};
  for (auto& rotation : pose.local_rotations) {
    rotation = glm::normalize(glm::dquat(normal(random), normal(random), normal(random), normal(random)));
  }
  return pose;
}

BvhAnimation read(const std::string& text) {
  auto animation = read_bvh(text, "test.bvh");
  if (!animation) FAIL(animation.error().message);
  return std::move(animation).value();
}

BvhError read_error(const std::string& text) {
  auto animation = read_bvh(text, "test.bvh");
  REQUIRE_FALSE(animation.ok());
  return animation.error();
}


const std::string two_joints =
    "HIERARCHY\n"
    "ROOT hips\n"
    "{\n"
    "  OFFSET 0 1 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT left knee\n"
    "  {\n"
    "    OFFSET 0 -0.5 0\n"
    "    CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -0.5 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: .04\n"
    "0 1 0 0 0 0 10 20 30\n"
    "0.5 1 -2e-1 90 0 0 -10 -20 -30\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

std::string with_crlf(const std::string& text) {
  std::string out;
  for (char c : text) out.append(c == '\n' ? "\r\n" : std::string(1, c));
  return out;
}

}  // namespace

TEST_CASE("a BVH file reads into joints, channels and frames", "[bvh]") {
  const BvhAnimation animation = read(two_joints);
  REQUIRE(animation.joints.size() == 2);
  const BvhJoint& hips = animation.joints[0];
  const BvhJoint& knee = animation.joints[1];
  CHECK(hips.name == "hips");
  CHECK(hips.parent == no_parent);
  CHECK(hips.offset == glm::dvec3(0, 1, 0));
  CHECK(hips.channels == std::vector<BvhChannel>{BvhChannel::x_position, BvhChannel::y_position, BvhChannel::z_position,
                                                 BvhChannel::z_rotation, BvhChannel::x_rotation, BvhChannel::y_rotation});
  CHECK_FALSE(hips.end_site.has_value());
  CHECK(knee.name == "left knee");
  CHECK(knee.parent == 0);
  CHECK(knee.first_channel == 6);
  CHECK(knee.end_site == glm::dvec3(0, -0.5, 0));
  CHECK(animation.channel_count == 9);
  CHECK(animation.frame_count == 2);
  CHECK(animation.frame_time == 0.04);
  CHECK(animation.values.size() == 18);
  CHECK(animation.frame(1)[0] == 0.5);
  CHECK(animation.frame(1)[2] == -0.2);
  CHECK(animation.frame(1)[8] == -30.0);
}

TEST_CASE("CRLF line endings read like LF", "[bvh]") {
  const BvhAnimation animation = read(with_crlf(two_joints));
  REQUIRE(animation.joints.size() == 2);
  CHECK(animation.joints[1].name == "left knee");
  CHECK(animation.values == read(two_joints).values);
}

TEST_CASE("the CMU walk reads with its 31 joints, 96 channels and 450 frames", "[bvh]") {
  auto result = read_bvh_file(STRIDER_TEST_DATA_DIR "/cmu_07_04_walk.bvh");
  if (!result) FAIL(result.error().message);
  const BvhAnimation& walk = result.value();
  CHECK(walk.joints.size() == 31);
  CHECK(walk.channel_count == 96);
  CHECK(walk.frame_count == 450);
  CHECK(walk.values.size() == 450 * 96);
  CHECK(walk.frame_time == 0.0083333);
  CHECK(walk.joints.front().name == "Hips");
  CHECK(walk.joints.front().channels ==
        std::vector<BvhChannel>{BvhChannel::x_position, BvhChannel::y_position, BvhChannel::z_position,
                                BvhChannel::z_rotation, BvhChannel::y_rotation, BvhChannel::x_rotation});
  CHECK(walk.joints.back().name == "RThumb");
  CHECK(walk.joints[2].name == "LeftUpLeg");
  CHECK(walk.joints[2].parent == 1);
  CHECK(walk.joints[2].offset == glm::dvec3(1.85590, -1.73949, 0.84976));
  for (const BvhJoint& joint : walk.joints) CHECK(joint.name.find('\r') == std::string::npos);
  CHECK(std::count_if(walk.joints.begin(), walk.joints.end(), [](const BvhJoint& j) { return j.end_site.has_value(); }) ==
        7);
  CHECK(walk.frame(0)[0] == 8.2497);
  CHECK(walk.frame(0)[1] == 16.249);
  CHECK(walk.frame(0)[2] == -31.1331);
}

TEST_CASE("the writer's hierarchy is the skeleton's", "[bvh]") {
  const Skeleton& little = *little_humanoid();
  const std::vector<Pose> frames{Pose(little)};
  const std::string text = write_bvh(little, frames, 1.0 / 30.0);
  CHECK(text.starts_with("HIERARCHY\nROOT HumanoidRoot\n{\n\tOFFSET 0 0 0\n"
                         "\tCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"
                         "\tJOINT sacroiliac\n\t{\n"));
  CHECK(text.find("\n\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n") != std::string::npos);
  CHECK(text.find("\nMOTION\nFrames: 1\nFrame Time: 0.03333333333333333\n0 3.8563 0.1296 0 0 0 0 0 0") !=
        std::string::npos);

  const BvhAnimation animation = read(text);
  REQUIRE(animation.joints.size() == little.joint_count());
  for (std::size_t j = 0; j < little.joint_count(); ++j) {
    const BvhJoint& joint = animation.joints[j];
    CHECK(joint.name == little.joint_names()[j]);
    CHECK(joint.parent == little.parents()[j]);
    CHECK(joint.offset == (j == 0 ? glm::dvec3(0.0) : little.rest_offsets()[j]));
    CHECK(joint.channels.size() == (j == 0 ? 6u : 3u));
    const bool leaf = j + 1 == little.joint_count() || little.parents()[j + 1] != static_cast<int>(j);
    CHECK(joint.end_site.has_value() == leaf);
    if (leaf) CHECK(glm::length(*joint.end_site) > 0.03 * little.body_height());
  }
  // The hand goes on along the forearm, the head up, the toes forward along the ground.
  const auto end_of = [&](const char* name) { return *animation.joints[*little.find_joint(name)].end_site; };
  const double height = little.body_height();
  const glm::dvec3 forearm = little.rest_offsets()[*little.find_joint("l_wrist")];
  CHECK(glm::length(end_of("l_wrist")) == Approx(0.108 * height));
  CHECK(glm::dot(glm::normalize(end_of("l_wrist")), glm::normalize(forearm)) == Approx(1.0));
  CHECK(end_of("skullbase") == glm::dvec3(0.0, 0.1 * height, 0.0));
  CHECK(end_of("r_midtarsal").y == 0.0);
  CHECK(end_of("r_midtarsal").z == Approx(0.038 * height));
  CHECK(animation.frame_time == 1.0 / 30.0);
}

TEST_CASE("written frames give the same joint positions as forward kinematics", "[bvh]") {
  const Skeleton& little = *little_humanoid();
  std::mt19937_64 random(20240607);
  std::vector<Pose> frames;
  for (int i = 0; i < 5; ++i) frames.push_back(random_pose(little, random));
  const BvhAnimation animation = read(write_bvh(little, frames, 0.01));
  REQUIRE(animation.frame_count == frames.size());
  REQUIRE(animation.channel_count == 6 + 3 * (little.joint_count() - 1));
  WorldPose world(little);
  for (std::size_t frame = 0; frame < frames.size(); ++frame) {
    forward_kinematics(little, frames[frame], world);
    // Both readings of the root's position put every joint where forward kinematics does.
    for (RootPosition reading : {RootPosition::replaces_offset, RootPosition::adds_to_offset}) {
      const std::vector<glm::dvec3> positions = bvh_positions(animation, frame, reading);
      for (std::size_t j = 0; j < little.joint_count(); ++j) {
        const double scale = std::max(1.0, glm::length(world.positions[j]));
        CHECK(glm::length(positions[j] - world.positions[j]) < 1e-6 * scale);
      }
    }
  }
}

TEST_CASE("rotation channels are the library's Euler angles, in degrees", "[bvh]") {
  const Skeleton& little = *little_humanoid();
  const int elbow = *little.find_joint("l_elbow");
  Pose pose(little);
  pose.local_rotations[elbow] = rotation_from_euler({0.1, 0.2, 0.3});
  const std::vector<Pose> frames{pose};
  const BvhAnimation animation = read(write_bvh(little, frames, 0.01));
  const std::size_t first = animation.joints[static_cast<std::size_t>(elbow)].first_channel;
  CHECK(animation.frame(0)[first] == Approx(0.1 * 180.0 / pi));
  CHECK(animation.frame(0)[first + 1] == Approx(0.2 * 180.0 / pi));
  CHECK(animation.frame(0)[first + 2] == Approx(0.3 * 180.0 / pi));
}

TEST_CASE("a joint turning through 180 degrees does not jump by 360", "[bvh]") {
  const Skeleton& little = *little_humanoid();
  std::vector<Pose> frames;
  for (double degrees : {150.0, 170.0, 190.0, 210.0, 250.0}) {
    Pose pose(little);
    pose.local_rotations[0] = rotation_from_euler({0.0, 0.0, degrees * pi / 180.0});
    frames.push_back(pose);
  }
  const BvhAnimation animation = read(write_bvh(little, frames, 0.01));
  const std::vector<double> expected{150.0, 170.0, 190.0, 210.0, 250.0};
  for (std::size_t frame = 0; frame < frames.size(); ++frame) {
    CHECK(animation.frame(frame)[5] == Approx(expected[frame]));
  }
}

TEST_CASE("the writer refuses what BVH cannot hold", "[bvh]") {
  const Skeleton& little = *little_humanoid();
  std::vector<Pose> frames{Pose(little)};
  CHECK_THROWS_AS(write_bvh(little, frames, 0.0), std::invalid_argument);
  frames[0].local_rotations[3] = glm::dquat(2.0, 0.0, 0.0, 0.0);
  CHECK_THROWS_WITH(write_bvh(little, frames, 0.01),
                    "write_bvh: frames[0]: rotation of joint \"l_knee\" is not a unit quaternion");
}

TEST_CASE("malformed BVH is refused with the line and the reason", "[bvh]") {
  SECTION("no MOTION section") {
    const BvhError error = read_error(two_joints.substr(0, two_joints.find("MOTION")));
    CHECK(error.kind == BvhErrorKind::missing_motion);
    CHECK(error.message == "test.bvh:16: no MOTION section after the hierarchy");
  }
  SECTION("a frame line with a value missing") {
    const BvhError error = read_error(replaced(two_joints, "-10 -20 -30", "-10 -20"));
    CHECK(error.kind == BvhErrorKind::wrong_value_count);
    CHECK(error.message == "test.bvh:20: frame 2 has 8 values, expected 9");
  }
  SECTION("an unknown channel") {
    const BvhError error = read_error(replaced(two_joints, "Xrotation Yrotation Zrotation", "Xrotation Wrotation Zrotation"));
    CHECK(error.kind == BvhErrorKind::unknown_channel);
    CHECK(error.message == "test.bvh:9: unknown channel \"Wrotation\" in joint \"left knee\"");
  }
  SECTION("a channel listed twice") {
    const BvhError error = read_error(replaced(two_joints, "Xrotation Yrotation Zrotation", "Xrotation Yrotation Xrotation"));
    CHECK(error.kind == BvhErrorKind::unknown_channel);
    CHECK(error.message == "test.bvh:9: channel \"Xrotation\" twice in joint \"left knee\"");
  }
  SECTION("fewer frame lines than Frames:") {
    const BvhError error = read_error(replaced(two_joints, "Frames: 2", "Frames: 3"));
    CHECK(error.kind == BvhErrorKind::wrong_value_count);
    CHECK(error.message == "test.bvh:17: Frames: 3 but 2 frame lines");
  }
  SECTION("more frame lines than Frames:") {
    const BvhError error = read_error(replaced(two_joints, "Frames: 2", "Frames: 1"));
    CHECK(error.kind == BvhErrorKind::wrong_value_count);
    CHECK(error.message == "test.bvh:20: more frame lines than Frames: 1");
  }
  SECTION("a value that is not a number") {
    const BvhError error = read_error(replaced(two_joints, "10 20 30", "10 x 30"));
    CHECK(error.kind == BvhErrorKind::bad_number);
    CHECK(error.message == "test.bvh:19: frame 1: \"x\" is not a number");
  }
  SECTION("an offset that is not a number") {
    const BvhError error = read_error(replaced(two_joints, "OFFSET 0 1 0", "OFFSET 0 one 0"));
    CHECK(error.kind == BvhErrorKind::bad_number);
    CHECK(error.message == "test.bvh:4: expected a number, got \"one\"");
  }
  SECTION("a frame time of zero") {
    const BvhError error = read_error(replaced(two_joints, ".04", "0"));
    CHECK(error.kind == BvhErrorKind::bad_number);
    CHECK(error.message == "test.bvh:18: the frame time must be a positive number, got \"0\"");
  }
  SECTION("a missing closing brace") {
    const BvhError error = read_error(two_joints.substr(0, two_joints.find("}\nMOTION")));
    CHECK(error.kind == BvhErrorKind::bad_syntax);
    CHECK(error.message == "test.bvh:15: expected JOINT, End Site or }, got the end of the input in joint \"hips\"");
  }
  SECTION("not a BVH file") {
    const BvhError error = read_error("<Humanoid/>");
    CHECK(error.kind == BvhErrorKind::bad_syntax);
    CHECK(error.message == "test.bvh:1: expected HIERARCHY, got \"<Humanoid/>\"");
  }
  SECTION("a file that does not exist") {
    auto result = read_bvh_file(STRIDER_TEST_DATA_DIR "/no_such_file.bvh");
    REQUIRE_FALSE(result.ok());
    CHECK(result.error().kind == BvhErrorKind::io);
  }
}

TEST_CASE("a hierarchy whose offsets sum beyond 1e9 model units is refused, naming the joint", "[bvh]") {
  const std::string text = replaced(replaced(two_joints, "OFFSET 0 1 0", "OFFSET 0 6e8 0"), "OFFSET 0 -0.5 0", "OFFSET 0 6e8 0");
  const auto raw = read_humanoid_text(text, "test.bvh", FileFrame::hanim());
  REQUIRE(raw.ok());
  const auto skeleton = Skeleton::build(raw.value());
  REQUIRE_FALSE(skeleton.ok());
  CHECK(skeleton.error().kind == ModelErrorKind::bad_value);
  CHECK(skeleton.error().message == "test.bvh: <Joint name=\"left knee\">: centre (0 1.2e+09 0) is beyond +-1e9 model units");
}

TEST_CASE("a joint name with a control character is refused: XML could not hold it", "[bvh]") {
  // Found by fuzz/humanoid_xml_fuzz.cpp: written as XML, such a name was cut at its NUL byte, and
  // became the name of another node.
  const std::string text = replaced(two_joints, "JOINT left knee", std::string("JOINT left knee\0x", 17));
  const auto raw = read_humanoid_text(text, "test.bvh", FileFrame::hanim());
  REQUIRE(raw.ok());
  const auto skeleton = Skeleton::build(raw.value());
  REQUIRE_FALSE(skeleton.ok());
  CHECK(skeleton.error().kind == ModelErrorKind::bad_value);
  CHECK(skeleton.error().message ==
        "test.bvh: <Joint name=\"left knee\\x00x\">: name has a control character at byte 9; names are printable text");
}

TEST_CASE("a walk exported as BVH reads back with the same joint positions", "[bvh]") {
  const SharedSkeleton little = little_humanoid();
  auto gait = resolve_gait({}, little->body_height());
  REQUIRE(gait.ok());
  WalkEnds ends;
  ends.from_standing = true;
  ends.stop_after = 1.0;
  auto walk = Walk::build(little, gait.value(), std::nullopt, ends);
  REQUIRE(walk.ok());
  std::vector<Pose> frames;
  for (int i = 0; i <= 150; ++i) walk.value().sample(i / 60.0, frames.emplace_back(*little));
  auto animation = read_bvh(write_bvh(*little, frames, 1.0 / 60.0), "walk.bvh");
  REQUIRE(animation.ok());
  REQUIRE(animation.value().frame_count == frames.size());
  WorldPose world(*little);
  double worst = 0.0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    forward_kinematics(*little, frames[f], world);
    const std::vector<glm::dvec3> positions = bvh_positions(animation.value(), f);
    for (std::size_t j = 0; j < little->joint_count(); ++j) worst = std::max(worst, glm::length(positions[j] - world.positions[j]));
  }
  CHECK(worst < 1e-9 * little->body_height());
}
