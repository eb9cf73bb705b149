#include "strider/motion/skeleton.h"

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/humanoid_xml.h"

using namespace strider::motion;

namespace {

Skeleton build(const std::string& joints) {
  auto raw = read_humanoid_xml("<Humanoid><name>T</name>" + joints + "</Humanoid>", "test.xml", FileFrame::hanim());
  REQUIRE(raw.ok());
  auto skeleton = Skeleton::build(raw.value());
  REQUIRE(skeleton.ok());
  return std::move(skeleton).value();
}

int index_of(const Skeleton& skeleton, std::string_view name) {
  const auto index = skeleton.find_joint(name);
  REQUIRE(index.has_value());
  return *index;
}

}  // namespace

TEST_CASE("joints are stored depth-first with parents before children") {
  const Skeleton skeleton = build(
      "<Joint name=\"root\" center=\"0 0 0\">"
      "  <Joint name=\"a\" center=\"1 0 0\"><Joint name=\"a1\" center=\"2 0 0\"/></Joint>"
      "  <Joint name=\"b\" center=\"-1 0 0\"/>"
      "</Joint>");
  REQUIRE(skeleton.joint_count() == 4);
  CHECK(std::vector<std::string>(skeleton.joint_names().begin(), skeleton.joint_names().end()) ==
        std::vector<std::string>{"root", "a", "a1", "b"});
  CHECK(std::vector<int>(skeleton.parents().begin(), skeleton.parents().end()) == std::vector<int>{no_parent, 0, 1, 0});
}

TEST_CASE("the Little humanoid has the H-Anim hierarchy") {
  const Skeleton& little = *little_humanoid();
  const auto parent_of = [&](std::string_view name) {
    return std::string(little.joint_names()[little.parents()[index_of(little, name)]]);
  };
  CHECK(parent_of("sacroiliac") == "HumanoidRoot");
  CHECK(parent_of("l_hip") == "sacroiliac");
  CHECK(parent_of("r_knee") == "r_hip");
  CHECK(parent_of("l_ankle") == "l_knee");
  CHECK(parent_of("r_midtarsal") == "r_ankle");
  CHECK(parent_of("vl5") == "HumanoidRoot");
  CHECK(parent_of("vt6") == "vl5");
  CHECK(parent_of("vt1") == "vt6");
  CHECK(parent_of("vc4") == "vt1");
  CHECK(parent_of("skullbase") == "vc4");
  CHECK(parent_of("l_sternoclavicular") == "vt1");
  CHECK(parent_of("r_acromioclavicular") == "r_sternoclavicular");
  CHECK(parent_of("l_shoulder") == "l_acromioclavicular");
  CHECK(parent_of("r_elbow") == "r_shoulder");
  CHECK(parent_of("l_wrist") == "l_elbow");
  for (std::size_t i = 1; i < little.joint_count(); ++i) CHECK(little.parents()[i] < static_cast<int>(i));
}

TEST_CASE("rest offsets run from the parent's centre to the joint's") {
  const Skeleton& little = *little_humanoid();
  const int knee = index_of(little, "l_knee");
  const int hip = index_of(little, "l_hip");
  CHECK(little.rest_offsets()[knee] == little.rest_centres()[knee] - little.rest_centres()[hip]);
  CHECK(little.rest_offsets()[0] == little.rest_centres()[0]);
}

TEST_CASE("joint names are found by name and unknown names are not") {
  const Skeleton& little = *little_humanoid();
  for (std::size_t i = 0; i < little.joint_count(); ++i) CHECK(little.find_joint(little.joint_names()[i]) == static_cast<int>(i));
  CHECK_FALSE(little.find_joint("l_tail").has_value());
  CHECK_FALSE(little.find_joint("").has_value());
}

TEST_CASE("body height spans the lowest and highest rest centres and sites") {
  CHECK(little_humanoid()->body_height() == Approx(7.3858).margin(1e-12));
  const Skeleton skeleton = build(
      "<Joint name=\"root\" center=\"0 1 0\"><Site name=\"top\" center=\"0 2.5 0\"/>"
      "<Joint name=\"foot\" center=\"0 0.5 0\"/></Joint>");
  CHECK(skeleton.body_height() == Approx(2.0).margin(1e-15));
}

TEST_CASE("sites keep their offset from their joint and segments their mass") {
  const Skeleton skeleton = build(
      "<Joint name=\"root\" center=\"0 1 0\"><Segment name=\"pelvis\" mass=\"10\"/>"
      "<Site name=\"tip\" center=\"0.5 2 0\"/></Joint>");
  REQUIRE(skeleton.sites().size() == 1);
  CHECK(skeleton.sites()[0].offset_local == glm::dvec3(0.5, 1, 0));
  CHECK(skeleton.sites()[0].joint == 0);
  REQUIRE(skeleton.segments().size() == 1);
  CHECK(skeleton.segments()[0].mass == 10.0);
}

TEST_CASE("a skeleton gives back the description it was built from") {
  const Skeleton& little = *little_humanoid();
  auto again = Skeleton::build(little.to_raw());
  REQUIRE(again.ok());
  CHECK(again.value().to_raw() == little.to_raw());
  CHECK(again.value().joint_count() == little.joint_count());
}

TEST_CASE("non-finite values from a non-XML source are rejected") {
  RawHumanoid raw;
  raw.source = "generated";
  raw.roots.push_back(RawJoint{});
  raw.roots[0].name = "root";
  raw.roots[0].centre = glm::dvec3(0, std::nan(""), 0);
  auto built = Skeleton::build(raw);
  REQUIRE_FALSE(built.ok());
  CHECK(built.error().message == "generated: <Joint name=\"root\">: centre is not finite");
  raw.roots[0].centre = glm::dvec3(0);
  raw.roots[0].limits[Axis::y] = AngleRange{1, 0};
  built = Skeleton::build(raw);
  REQUIRE_FALSE(built.ok());
  CHECK(built.error().kind == ModelErrorKind::bad_limit);
  CHECK(built.error().message == "generated: <Joint name=\"root\">: limit about y has lower 1.000000 above upper 0.000000");
}
