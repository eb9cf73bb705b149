#include "strider/motion/humanoid_xml.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/skeleton.h"

using namespace strider::motion;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

// Reads and builds `text` as "test.xml" in the H-Anim frame; the error, if any.
std::optional<ModelError> load_error(const std::string& text) {
  auto raw = read_humanoid_xml(text, "test.xml", FileFrame::hanim());
  if (!raw) return raw.error();
  auto skeleton = Skeleton::build(raw.value());
  if (!skeleton) return skeleton.error();
  return std::nullopt;
}

ModelError expect_error(const std::string& text, ModelErrorKind kind) {
  const auto error = load_error(text);
  REQUIRE(error.has_value());
  CHECK(error->kind == kind);
  return *error;
}

std::string humanoid(const std::string& joints) {
  return "<Humanoid>\n<name>T</name>\n" + joints + "</Humanoid>\n";
}

RawHumanoid read_little_file() {
  auto raw = read_humanoid_xml_file(STRIDER_MODELS_DIR "/little.xml", FileFrame::little());
  REQUIRE(raw.ok());
  return raw.value();
}

RawHumanoid without_locations(const RawHumanoid& raw) {
  auto skeleton = Skeleton::build(raw);
  REQUIRE(skeleton.ok());
  return skeleton.value().to_raw();
}

}  // namespace

TEST_CASE("the Little humanoid file loads in its own frame") {
  auto built = Skeleton::build(read_little_file());
  REQUIRE(built.ok());
  const Skeleton& little = built.value();
  CHECK(little.name() == "Little");
  CHECK(little.author() == "Aydemir Memisoglu");
  CHECK(little.joint_count() == 25);
  CHECK(little.joint_names()[0] == "HumanoidRoot");
  // file (-0.0005, -0.4446, -4.2920), up -z, forward +x, left -y
  const glm::dvec3 l_hip = little.rest_centres()[*little.find_joint("l_hip")];
  CHECK(l_hip == glm::dvec3(0.4446, 4.2920, -0.0005));
  CHECK(little.body_height() == Approx(7.3858).margin(1e-12));
}

TEST_CASE("the embedded default humanoid is models/little.xml") {
  std::ifstream file(STRIDER_MODELS_DIR "/little.xml", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  CHECK(little_humanoid_xml() == text);
  CHECK(little_humanoid()->to_raw() == without_locations(read_little_file()));
}

TEST_CASE("file limits map to the humanoid frame's axes with their signs") {
  const std::string text = humanoid(
      "<Joint name=\"a\" center=\"1 2 3\" limitx=\"-1 2\" limity=\"-0.5 0.25\" limitz=\"-3 -2\"/>\n");
  auto raw = read_humanoid_xml(text, "test.xml", FileFrame::little());
  REQUIRE(raw.ok());
  const RawJoint& joint = raw.value().roots.at(0);
  CHECK(joint.centre == glm::dvec3(-2, -3, 1));
  CHECK(joint.limits[Axis::z] == AngleRange{-1, 2});      // file +x is forward
  CHECK(joint.limits[Axis::x] == AngleRange{-0.25, 0.5});  // file +y is the humanoid's right
  CHECK(joint.limits[Axis::y] == AngleRange{2, 3});        // file +z is down
}

TEST_CASE("the scale turns file units into model units") {
  const std::string text = humanoid("<Joint name=\"a\" center=\"1 2 4\"/>\n");
  auto raw = read_humanoid_xml(text, "test.xml", {SignedAxis::plus_y, SignedAxis::plus_z, 0.5});
  REQUIRE(raw.ok());
  CHECK(raw.value().roots.at(0).centre == glm::dvec3(0.5, 1, 2));
}

TEST_CASE("llimit and ulimit triples give limits on all three axes") {
  auto raw = read_humanoid_xml(humanoid("<Joint name=\"a\" center=\"0 0 0\" llimit=\"-1 -2 -3\" ulimit=\"1 2 3\"/>\n"),
                               "test.xml", FileFrame::hanim());
  REQUIRE(raw.ok());
  const JointLimits& limits = raw.value().roots.at(0).limits;
  CHECK(limits[Axis::x] == AngleRange{-1, 1});
  CHECK(limits[Axis::y] == AngleRange{-2, 2});
  CHECK(limits[Axis::z] == AngleRange{-3, 3});
}

TEST_CASE("segments and sites are read with their joint") {
  auto raw = read_humanoid_xml(humanoid("<Joint name=\"a\" center=\"0 1 0\">\n"
                                        "  <Segment name=\"s\" mass=\"2.5\"/>\n"
                                        "  <Site name=\"tip\" center=\"0 2 0\"/>\n"
                                        "</Joint>\n"),
                               "test.xml", FileFrame::hanim());
  REQUIRE(raw.ok());
  const RawJoint& joint = raw.value().roots.at(0);
  REQUIRE(joint.segments.size() == 1);
  CHECK(joint.segments[0].name == "s");
  CHECK(joint.segments[0].mass == 2.5);
  REQUIRE(joint.sites.size() == 1);
  CHECK(joint.sites[0].centre == glm::dvec3(0, 2, 0));
}

TEST_CASE("save then load gives back the same humanoid, number for number") {
  const RawHumanoid little = read_little_file();
  for (const FileFrame& frame : {FileFrame::little(), FileFrame::hanim(), FileFrame{SignedAxis::minus_z, SignedAxis::plus_x, 0.25}}) {
    const std::string saved = write_humanoid_xml(little, frame);
    auto again = read_humanoid_xml(saved, "saved.xml", frame);
    REQUIRE(again.ok());
    CHECK(without_locations(again.value()) == without_locations(little));
    CHECK(write_humanoid_xml(again.value(), frame) == saved);
  }
}

TEST_CASE("segments, sites and limit triples survive a round trip") {
  auto raw = read_humanoid_xml(humanoid("<Joint name=\"a\" center=\"0.1 1 0\" llimit=\"-1 -2 -3\" ulimit=\"1 2 3\">\n"
                                        "  <Joint name=\"b\" center=\"0.1 0.3 0.7\"/>\n"
                                        "  <Segment name=\"s\" mass=\"2.5\"/><Segment name=\"t\"/>\n"
                                        "  <Site name=\"tip\" center=\"0 2 0\"/>\n"
                                        "</Joint>\n"),
                               "test.xml", FileFrame::hanim());
  REQUIRE(raw.ok());
  auto again = read_humanoid_xml(write_humanoid_xml(raw.value(), FileFrame::hanim()), "saved.xml", FileFrame::hanim());
  REQUIRE(again.ok());
  CHECK(without_locations(again.value()) == without_locations(raw.value()));
}

TEST_CASE("malformed XML is rejected with its line") {
  const auto error = expect_error("<Humanoid>\n<Joint name=\"a\" center=\"0 0 0\">\n</Humanoid>\n",
                                  ModelErrorKind::malformed_xml);
  CHECK_THAT(error.message, StartsWith("test.xml:2: malformed XML: "));
  CHECK_THAT(error.message, Contains("MISMATCHED_ELEMENT"));
}

TEST_CASE("a joint without a centre is rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"a\"/>\n"), ModelErrorKind::missing_attribute);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: missing attribute \"center\"");
}

TEST_CASE("a centre with the wrong count of numbers is rejected") {
  auto error = expect_error(humanoid("<Joint name=\"a\" center=\"1 2\"/>\n"), ModelErrorKind::bad_number);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: center: expected 3 numbers, got 2 in \"1 2\"");
  // Found by fuzz/humanoid_xml_fuzz.cpp: from the fifth number on, each was written past the three.
  error = expect_error(humanoid("<Joint name=\"a\" center=\"1 2 3 4 5 6\"/>\n"), ModelErrorKind::bad_number);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: center: expected 3 numbers, got 6 in \"1 2 3 4 5 6\"");
}

TEST_CASE("a non-numeric value is rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"a\" center=\"1 two 3\"/>\n"), ModelErrorKind::bad_number);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: center: \"two\" is not a number");
}

TEST_CASE("a non-finite value is rejected") {
  auto error = expect_error(humanoid("<Joint name=\"a\" center=\"1 inf 3\"/>\n"), ModelErrorKind::bad_number);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: center: \"inf\" is not finite");
  error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\" limitx=\"1e999 2\"/>\n"), ModelErrorKind::bad_number);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: limitx: \"1e999\" is not finite");
  error = expect_error(humanoid("<Joint name=\"a\" center=\"nan 0 0\"/>\n"), ModelErrorKind::bad_number);
  CHECK_THAT(error.message, Contains("\"nan\" is not finite"));
}

TEST_CASE("a centre beyond 1e9 model units is rejected, naming its joint") {
  // Two such joints would make a body height of infinity.
  auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 1e308 0\">\n"
                                     "  <Joint name=\"b\" center=\"0 -1e308 0\"/>\n"
                                     "</Joint>\n"),
                            ModelErrorKind::bad_value);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: centre (0 1e+308 0) is beyond +-1e9 model units");
  error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\"><Site name=\"tip\" center=\"-2e9 0 0\"/></Joint>\n"),
                       ModelErrorKind::bad_value);
  CHECK(error.message == "test.xml:3: <Site name=\"tip\">: centre (-2e+09 0 0) is beyond +-1e9 model units");
  error = expect_error("<Humanoid>\n<center value=\"0 0 1e10\"/>\n<Joint name=\"a\" center=\"0 0 0\"/>\n</Humanoid>\n",
                       ModelErrorKind::bad_value);
  CHECK(error.message == "test.xml: <center>: value (0 0 1e+10) is beyond +-1e9 model units");
}

TEST_CASE("the bound is in model units, after the scale, and a humanoid at the bound has a finite height") {
  const std::string text = humanoid("<Joint name=\"a\" center=\"0 1e6 0\">\n"
                                    "  <Joint name=\"b\" center=\"0 -1e6 0\"/>\n"
                                    "</Joint>\n");
  auto raw = read_humanoid_xml(text, "test.xml", {SignedAxis::plus_y, SignedAxis::plus_z, 1e3});
  REQUIRE(raw.ok());
  auto skeleton = Skeleton::build(raw.value());
  REQUIRE(skeleton.ok());
  CHECK(skeleton.value().body_height() == 2e9);
  raw = read_humanoid_xml(text, "test.xml", {SignedAxis::plus_y, SignedAxis::plus_z, 2e3});
  REQUIRE(raw.ok());
  skeleton = Skeleton::build(raw.value());
  REQUIRE_FALSE(skeleton.ok());
  CHECK(skeleton.error().message == "test.xml:3: <Joint name=\"a\">: centre (0 2e+09 0) is beyond +-1e9 model units");
}

TEST_CASE("a lower limit above the upper limit is rejected") {
  auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\" limity=\"1.5 0.5\"/>\n"), ModelErrorKind::bad_limit);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: limity: lower limit 1.5 is above upper limit 0.5");
  error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\" llimit=\"0 3 0\" ulimit=\"1 2 1\"/>\n"),
                       ModelErrorKind::bad_limit);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: llimit/ulimit y: lower limit 3 is above upper limit 2");
}

TEST_CASE("both limit forms on one joint are rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\" limitx=\"0 1\" llimit=\"0 0 0\" ulimit=\"1 1 1\"/>\n"),
                                  ModelErrorKind::bad_limit);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: both llimit/ulimit and limitx given; use one form");
}

TEST_CASE("llimit without ulimit is rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\" llimit=\"0 0 0\"/>\n"),
                                  ModelErrorKind::missing_attribute);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: missing attribute \"ulimit\"");
}

TEST_CASE("a duplicate name is rejected with both lines") {
  const auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\">\n"
                                           "  <Joint name=\"b\" center=\"0 1 0\"/>\n"
                                           "  <Joint name=\"a\" center=\"0 2 0\"/>\n"
                                           "</Joint>\n"),
                                  ModelErrorKind::duplicate_name);
  CHECK(error.message == "test.xml:5: <Joint name=\"a\">: duplicate name \"a\" (first used at line 3)");
}

TEST_CASE("an empty name is rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"\" center=\"0 0 0\"/>\n"), ModelErrorKind::empty_name);
  CHECK(error.message == "test.xml:3: <Joint>: name is empty");
}

TEST_CASE("a joint without a name is rejected") {
  const auto error = expect_error(humanoid("<Joint center=\"0 0 0\"/>\n"), ModelErrorKind::missing_attribute);
  CHECK(error.message == "test.xml:3: <Joint>: missing attribute \"name\"");
}

TEST_CASE("an unknown element is rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\">\n<Bone name=\"x\"/>\n</Joint>\n"),
                                  ModelErrorKind::unknown_element);
  CHECK(error.message == "test.xml:4: <Bone name=\"x\">: unknown element inside <Joint name=\"a\">");
}

TEST_CASE("an unknown attribute is rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\" limtx=\"0 1\"/>\n"),
                                  ModelErrorKind::unknown_element);
  CHECK(error.message == "test.xml:3: <Joint name=\"a\">: unknown attribute \"limtx\"");
}

TEST_CASE("a top-level element other than Humanoid is rejected") {
  const auto error = expect_error("<Robot/>\n", ModelErrorKind::unknown_element);
  CHECK(error.message == "test.xml:1: <Robot>: the top-level element must be <Humanoid>");
}

TEST_CASE("a header element given twice is rejected") {
  const auto error = expect_error("<Humanoid>\n<name>A</name>\n<name>B</name>\n</Humanoid>\n", ModelErrorKind::unknown_element);
  CHECK(error.message == "test.xml:3: <name>: given twice");
}

TEST_CASE("a negative segment mass is rejected") {
  const auto error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\">\n<Segment name=\"s\" mass=\"-1\"/>\n</Joint>\n"),
                                  ModelErrorKind::bad_value);
  CHECK(error.message == "test.xml:4: <Segment name=\"s\">: mass must be finite and not negative");
}

TEST_CASE("a humanoid needs exactly one root joint") {
  auto error = expect_error(humanoid(""), ModelErrorKind::bad_structure);
  CHECK(error.message == "test.xml: <Humanoid>: expected exactly one root Joint, found 0");
  error = expect_error(humanoid("<Joint name=\"a\" center=\"0 0 0\"/>\n<Joint name=\"b\" center=\"0 0 0\"/>\n"),
                       ModelErrorKind::bad_structure);
  CHECK(error.message == "test.xml: <Humanoid>: expected exactly one root Joint, found 2");
}

TEST_CASE("more than 1024 joints are rejected") {
  std::string joints = "<Joint name=\"root\" center=\"0 0 0\">\n";
  for (int i = 0; i < 1024; ++i) joints += "<Joint name=\"j" + std::to_string(i) + "\" center=\"0 1 0\"/>\n";
  joints += "</Joint>\n";
  const auto error = expect_error(humanoid(joints), ModelErrorKind::too_many_joints);
  CHECK(error.message == "test.xml:1027: <Joint name=\"j1023\">: more than 1024 joints");
}

TEST_CASE("exactly 1024 joints are accepted") {
  std::string joints = "<Joint name=\"root\" center=\"0 0 0\">\n";
  for (int i = 0; i < 1023; ++i) joints += "<Joint name=\"j" + std::to_string(i) + "\" center=\"0 1 0\"/>\n";
  joints += "</Joint>\n";
  CHECK_FALSE(load_error(humanoid(joints)).has_value());
}

TEST_CASE("input over 4 MiB is rejected before it is parsed") {
  const std::string text = humanoid("<Joint name=\"a\" center=\"0 0 0\"/>\n") + std::string(max_humanoid_bytes, ' ');
  const auto error = expect_error(text, ModelErrorKind::too_large);
  CHECK(error.message == "test.xml: input is " + std::to_string(text.size()) + " bytes, over the limit of 4194304 bytes");
}

TEST_CASE("a file over 4 MiB is rejected by its size") {
  const auto path = std::filesystem::temp_directory_path() / "strider_too_large.xml";
  std::ofstream(path).close();
  std::filesystem::resize_file(path, max_humanoid_bytes + 1);
  auto raw = read_humanoid_xml_file(path.string(), FileFrame::hanim());
  std::filesystem::remove(path);
  REQUIRE_FALSE(raw.ok());
  CHECK(raw.error().kind == ModelErrorKind::too_large);
  CHECK(raw.error().message == path.string() + ": input is 4194305 bytes, over the limit of 4194304 bytes");
}

TEST_CASE("a missing file is an io error naming it") {
  auto raw = read_humanoid_xml_file("/nonexistent/humanoid.xml", FileFrame::hanim());
  REQUIRE_FALSE(raw.ok());
  CHECK(raw.error().kind == ModelErrorKind::io);
  CHECK_THAT(raw.error().message, StartsWith("/nonexistent/humanoid.xml: cannot read"));
}

TEST_CASE("an invalid file frame is rejected") {
  auto raw = read_humanoid_xml(humanoid(""), "test.xml", {SignedAxis::plus_y, SignedAxis::minus_y, 1.0});
  REQUIRE_FALSE(raw.ok());
  CHECK(raw.error().kind == ModelErrorKind::bad_value);
}

TEST_CASE("signed axes parse") {
  SignedAxis axis{};
  CHECK((parse_signed_axis("-z", axis) && axis == SignedAxis::minus_z));
  CHECK((parse_signed_axis("+x", axis) && axis == SignedAxis::plus_x));
  CHECK((parse_signed_axis("y", axis) && axis == SignedAxis::plus_y));
  CHECK_FALSE(parse_signed_axis("w", axis));
  CHECK_FALSE(parse_signed_axis("--x", axis));
  CHECK_FALSE(parse_signed_axis("", axis));
}
