#include "strider/documents/motion_document.h"

#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "strider/motion/default_humanoid.h"

using namespace strider::documents;
using namespace strider::motion;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using json = nlohmann::json;

namespace {

std::string wave_text() {
  std::ifstream file(std::string(STRIDER_MODELS_DIR) + "/wave.motion.json", std::ios::binary);
  REQUIRE(file);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

KeyframedMotionSpec read(std::string_view text) {
  auto spec = read_motion_document(text, *little_humanoid());
  INFO((spec.ok() ? std::string() : spec.error().path + ": " + spec.error().message));
  REQUIRE(spec.ok());
  return std::move(spec).value();
}

DocumentError error_of_text(std::string_view text, const Skeleton& skeleton = *little_humanoid()) {
  auto spec = read_motion_document(text, skeleton);
  REQUIRE_FALSE(spec.ok());
  return spec.error();
}

DocumentError error_of(const json& document) { return error_of_text(document.dump()); }

// A small valid document: the pelvis lowering, the right wrist rising, the spine keyed.
json base() {
  return json::parse(R"({
    "format": "strider-motion", "version": 1, "duration": 2,
    "pelvis": {"path": {"knots": [[0, 3.8563, 0.1296], [0, 3.8, 0.2]]}, "distance": {"keys": [[0, 0], [2, 0.1]]}},
    "effectors": {
      "right_wrist": {
        "path": {"knots": [[-2.9274, 6.1421, -0.2611], [-2.6, 6.6, 0], [-2.3, 7.0, 0.1], [-2.2, 7.1, 0.1]]},
        "distance": {"keys": [[0, 0], [1, 0.5], [2, 1.0]]}}},
    "joints": {"vl5": {"euler": {"keys": [[0, [0, 0, 0]], [1, [0, 0.2, 0]]]}}}
  })");
}

void check_error(const DocumentError& error, const std::string& path, const std::string& message) {
  CHECK(error.path == path);
  CHECK_THAT(error.message, Contains(message));
}

}  // namespace

TEST_CASE("the base document of these tests reads", "[motion_document]") {
  const KeyframedMotionSpec spec = read(base().dump());
  CHECK(spec.duration == 2.0);
  REQUIRE(spec.pelvis);
  CHECK(spec.pelvis->distance.kind == DistanceSpec::Kind::distance);
  CHECK(spec.effectors.at(Limb::right_arm).trajectory.path.knots.size() == 4);
  CHECK(spec.effectors.at(Limb::right_arm).swivel.mode == SwivelMode::automatic);
  CHECK(std::get<EulerTrackSpec>(spec.joints.at("vl5")).angles[1] == glm::dvec3(0.0, 0.2, 0.0));
}

TEST_CASE("the sample document loads and samples with its effectors reached", "[motion_document]") {
  const SharedSkeleton little = little_humanoid();
  auto built = KeyframedMotion::build(little, read(wave_text()));
  REQUIRE(built.ok());
  const KeyframedMotion& motion = built.value();
  CHECK(motion.duration() == 4.0);
  CHECK(motion.spec().effectors.size() == 3);
  const std::array<CurvePoint<3>, 2> rest_ankles = {little->rest_centres()[*little->find_joint("l_ankle")],
                                                    little->rest_centres()[*little->find_joint("r_ankle")]};
  Pose pose(*little);
  WorldPose world(*little);
  for (int frame = 0; frame <= 120; ++frame) {
    motion.sample(frame / 30.0, pose);
    forward_kinematics(*little, pose, world);
    INFO("frame " << frame);
    CHECK_FALSE(validate_pose(*little, pose).has_value());
    CHECK_FALSE(first_limit_violation(*little, pose, 1e-9).has_value());
    // The feet stay planted as the pelvis sways.
    CHECK(glm::length(world.positions[*little->find_joint("l_ankle")] - rest_ankles[0]) < 1e-3);
    CHECK(glm::length(world.positions[*little->find_joint("r_ankle")] - rest_ankles[1]) < 1e-3);
  }
  motion.sample(2.0, pose);
  forward_kinematics(*little, pose, world);
  CHECK(world.positions[*little->find_joint("r_wrist")].y > 7.0);  // the hand is up
}

TEST_CASE("read, write, read gives the same spec", "[motion_document]") {
  for (const std::string& text : {wave_text(), base().dump()}) {
    const KeyframedMotionSpec first = read(text);
    const std::string written = write_motion_document(first);
    const KeyframedMotionSpec second = read(written);
    CHECK(second == first);
    CHECK(write_motion_document(second) == written);
  }
}

TEST_CASE("every field of the format survives a write and a read", "[motion_document]") {
  json document = base();
  document["pelvis"]["path"]["tension"] = 0.25;
  document["pelvis"]["orientation"] = {{"keys", {{0, {1, 0, 0, 0}}, {2, {0.0, 0.0, 1.0, 0.0}}}}, {"interpolation", "slerp"}};
  document["effectors"]["right_wrist"].erase("distance");
  document["effectors"]["right_wrist"]["velocity"] = {{"keys", {{0, 0}, {0.5, 1.0}, {2, 0.1}}}};
  document["effectors"]["right_wrist"]["swivel"] = {{"mode", "angle"}, {"angle", -0.4}};
  document["effectors"]["left_ankle"] = {
      {"path", {{"knots", {{0.4446, 0.307, -0.3444}, {0.4446, 0.5, -0.2}}}, {"tension", 0.5}}},
      {"distance", {{"keys", {{0, 0}, {2, 0.1}}}, {"tension", 1.0}}},
      {"orientation", {{"keys", {{0, {1, 0, 0, 0}}, {1, {0.6, 0.8, 0, 0}}, {2, {1, 0, 0, 0}}}}}},
      {"swivel", {{"mode", "pole"}, {"pole", {0.4446, 2.3, 20}}}}};
  document["joints"]["skullbase"] = {{"rotation", {{"keys", {{0, {1, 0, 0, 0}}, {2, {0.0, 1.0, 0.0, 0.0}}}}}}};
  document["joints"]["vl5"]["euler"]["tension"] = -0.5;
  const KeyframedMotionSpec spec = read(document.dump());
  CHECK(spec.pelvis->orientation->interpolation == RotationTrack::Interpolation::slerp);
  CHECK(spec.effectors.at(Limb::right_arm).trajectory.distance.kind == DistanceSpec::Kind::velocity);
  CHECK(spec.effectors.at(Limb::right_arm).swivel.angle == -0.4);
  CHECK(spec.effectors.at(Limb::left_leg).swivel.pole == glm::dvec3(0.4446, 2.3, 20.0));
  CHECK(spec.effectors.at(Limb::left_leg).trajectory.orientation->interpolation == RotationTrack::Interpolation::squad);
  CHECK(std::get<RotationTrackSpec>(spec.joints.at("skullbase")).rotations[1] == glm::dquat(0.0, 1.0, 0.0, 0.0));
  CHECK(read(write_motion_document(spec)) == spec);
}

TEST_CASE("the writer puts a field, key or knot a line", "[motion_document]") {
  const std::string written = write_motion_document(read(base().dump()));
  CHECK_THAT(written, StartsWith("{\n  \"format\": \"strider-motion\",\n  \"version\": 1,\n  \"duration\": 2.0,\n"));
  CHECK_THAT(written, Contains("\n          [-2.6, 6.6, 0.0],\n"));
  CHECK_THAT(written, Contains("\n          [1.0, [0.0, 0.2, 0.0]]\n"));
}

// One defect a test: each is rejected with its JSON path and what was expected.

TEST_CASE("malformed JSON is rejected at $ with its byte offset", "[motion_document]") {
  const DocumentError error = error_of_text(R"({"format": "strider-motion", "version": 1,, })");
  CHECK(error.path == "$");
  CHECK_THAT(error.message, StartsWith("expected JSON, got malformed text at byte 43 ("));
}

TEST_CASE("a document over the size limit is rejected before it is parsed", "[motion_document]") {
  const std::string huge(max_motion_document_bytes + 1, ' ');
  check_error(error_of_text(huge), "$", "expected at most 4194304 bytes, got 4194305");
}

TEST_CASE("a document that is not an object is rejected", "[motion_document]") {
  check_error(error_of_text("[1, 2]"), "$", "expected an object, got an array of 2");
}

TEST_CASE("another format or version is rejected", "[motion_document]") {
  json document = base();
  document["format"] = "strider-walk";
  check_error(error_of(document), "$.format", R"(expected "strider-motion", got the string "strider-walk")");
  document = base();
  document["version"] = 2;
  check_error(error_of(document), "$.version", "expected 1, got the number 2");
}

TEST_CASE("a missing required field is rejected at its path", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["path"].erase("knots");
  check_error(error_of(document), "$.effectors.right_wrist.path.knots", "expected this field, got none");
}

TEST_CASE("an unknown field is rejected: typos do not pass", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["path"]["tensoin"] = 0.5;
  check_error(error_of(document), "$.effectors.right_wrist.path.tensoin",
              R"(expected one of the fields "knots", "tension", got an unknown field)");
  document = base();
  document["efectors"] = document["effectors"];
  CHECK(error_of(document).path == "$.efectors");
  document = base();
  document["pelvis"]["swivel"] = {{"mode", "automatic"}};  // effectors have a swivel, the pelvis has not
  CHECK(error_of(document).path == "$.pelvis.swivel");
}

TEST_CASE("an unknown effector is rejected", "[motion_document]") {
  json document = base();
  document["effectors"]["left_elbow"] = document["effectors"]["right_wrist"];
  check_error(error_of(document), "$.effectors.left_elbow",
              R"(expected one of the fields "left_ankle", "right_ankle", "left_wrist", "right_wrist", got an unknown field)");
}

TEST_CASE("a field given twice is rejected", "[motion_document]") {
  const std::string text = R"({"format": "strider-motion", "version": 1, "duration": 2,
    "joints": {"vl5": {"euler": {"keys": [[0, [0, 0, 0]], [1, [0, 0.2, 0]]], "tension": 0, "tension": 1}}}})";
  check_error(error_of_text(text), "$.joints.vl5.euler.tension", R"(expected each field once, got "tension" again)");
}

TEST_CASE("a value of the wrong type is rejected", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["path"]["knots"][1] = "up";
  check_error(error_of(document), "$.effectors.right_wrist.path.knots[1]",
              R"(expected an array of 3 numbers, got the string "up")");
  document = base();
  document["joints"]["vl5"]["euler"]["keys"][1][1][2] = nullptr;
  check_error(error_of(document), "$.joints.vl5.euler.keys[1][1][2]", "expected a number, got null");
  document = base();
  document["effectors"] = json::array();
  check_error(error_of(document), "$.effectors", "expected an object, got an array of 0");
}

TEST_CASE("an array of the wrong length is rejected", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["path"]["knots"][3] = {1.0, 2.0};
  check_error(error_of(document), "$.effectors.right_wrist.path.knots[3]", "expected an array of 3 numbers, got 2");
  document = base();
  document["pelvis"]["distance"]["keys"][1] = {2, 0.1, 5};
  check_error(error_of(document), "$.pelvis.distance.keys[1]", "expected a key [time, distance], got an array of 3");
}

TEST_CASE("too few knots or keys are rejected", "[motion_document]") {
  json document = base();
  document["pelvis"]["path"]["knots"].erase(1);
  check_error(error_of(document), "$.pelvis.path.knots", "expected an array of at least 2 knots [x, y, z], got 1");
  document = base();
  document["joints"]["vl5"]["euler"]["keys"] = json::array();
  check_error(error_of(document), "$.joints.vl5.euler.keys", "expected an array of at least 2 keys [time, [x, y, z]], got 0");
}

TEST_CASE("a number beyond a double is rejected at its path", "[motion_document]") {
  std::string text = base().dump();
  const std::string knot = "[-2.3,7.0,0.1]";
  REQUIRE(text.find(knot) != std::string::npos);
  text.replace(text.find(knot), knot.size(), "[-2.3,7e999,0.1]");
  check_error(error_of_text(text), "$.effectors.right_wrist.path.knots[2][1]",
              "expected a finite number, got 7e999, which overflows a double");
}

TEST_CASE("times that do not increase are rejected", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["distance"]["keys"][2][0] = 1.0;
  check_error(error_of(document), "$.effectors.right_wrist.distance.keys[2][0]",
              "expected a time after the previous key's 1.0, got 1.0");
}

TEST_CASE("a quaternion that is not unit is rejected", "[motion_document]") {
  json document = base();
  document["joints"]["vl5"] = {{"rotation", {{"keys", {{0, {1, 0, 0, 0}}, {1, {0.7071, 0.7071, 0, 0}}}}}}};
  check_error(error_of(document), "$.joints.vl5.rotation.keys[1][1]",
              "expected a unit quaternion [w, x, y, z] (length 1 within 1e-6), got one of length 0.99999");
}

TEST_CASE("a duration that is not positive is rejected", "[motion_document]") {
  json document = base();
  document["duration"] = 0;
  check_error(error_of(document), "$.duration", "expected a number of seconds > 0, got the number 0");
}

TEST_CASE("both or neither of distance and velocity are rejected", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["velocity"] = {{"keys", {{0, 0}, {1, 1}}}};
  check_error(error_of(document), "$.effectors.right_wrist",
              R"(expected exactly one of the fields "distance" and "velocity", got both)");
  document = base();
  document["pelvis"].erase("distance");
  check_error(error_of(document), "$.pelvis", R"(expected exactly one of the fields "distance" and "velocity", got neither)");
  document = base();
  document["joints"]["vl5"]["rotation"] = {{"keys", {{0, {1, 0, 0, 0}}, {1, {1, 0, 0, 0}}}}};
  check_error(error_of(document), "$.joints.vl5", R"(expected exactly one of the fields "euler" and "rotation", got both)");
}

TEST_CASE("a tension on velocity keys is rejected as an unknown field", "[motion_document]") {
  json document = base();
  document["pelvis"].erase("distance");
  document["pelvis"]["velocity"] = {{"keys", {{0, 0}, {1, 0.1}}}, {"tension", 0.5}};
  check_error(error_of(document), "$.pelvis.velocity.tension", R"(expected one of the fields "keys", got an unknown field)");
}

TEST_CASE("a choice outside its options is rejected", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["swivel"] = {{"mode", "closest"}};
  check_error(error_of(document), "$.effectors.right_wrist.swivel.mode",
              R"(expected "automatic" or "pole" or "angle", got the string "closest")");
  document = base();
  document["pelvis"]["orientation"] = {{"keys", {{0, {1, 0, 0, 0}}, {1, {1, 0, 0, 0}}}}, {"interpolation", "linear"}};
  check_error(error_of(document), "$.pelvis.orientation.interpolation", R"(expected "slerp" or "squad", got the string "linear")");
}

TEST_CASE("a swivel parameter its mode does not use is rejected, one it needs is required", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["swivel"] = {{"mode", "angle"}, {"angle", 0.2}, {"pole", {0, 0, 1}}};
  check_error(error_of(document), "$.effectors.right_wrist.swivel.pole", R"(expected no "pole" with the mode "angle", got one)");
  document["effectors"]["right_wrist"]["swivel"] = {{"mode", "pole"}};
  check_error(error_of(document), "$.effectors.right_wrist.swivel.pole", "expected this field, got none");
}

TEST_CASE("an unknown joint is rejected", "[motion_document]") {
  json document = base();
  document["joints"]["l_tail"] = document["joints"]["vl5"];
  check_error(error_of(document), "$.joints.l_tail", R"(expected a joint of Little, got "l_tail")");
}

TEST_CASE("a channel on a joint an effector solves is rejected", "[motion_document]") {
  json document = base();
  document["joints"]["r_elbow"] = document["joints"]["vl5"];
  check_error(error_of(document), "$.joints.r_elbow", "expected a joint no effector solves, got one the right_wrist effector solves");
}

TEST_CASE("a channel on the root is rejected when the pelvis orientation sets it", "[motion_document]") {
  json document = base();
  document["joints"]["HumanoidRoot"] = document["joints"]["vl5"];
  CHECK(read_motion_document(document.dump(), *little_humanoid()).ok());
  document["pelvis"]["orientation"] = {{"keys", {{0, {1, 0, 0, 0}}, {1, {1, 0, 0, 0}}}}};
  check_error(error_of(document), "$.joints.HumanoidRoot", "expected a joint the pelvis orientation does not set, got the root");
}

TEST_CASE("an effector on a limb the humanoid lacks is rejected", "[motion_document]") {
  RawHumanoid raw = little_humanoid()->to_raw();
  raw.name = "Legless";
  std::erase_if(raw.roots[0].children, [](const RawJoint& joint) { return joint.name == "sacroiliac"; });
  auto legless = Skeleton::build(raw);
  REQUIRE(legless.ok());
  json document = base();
  document["effectors"]["left_ankle"] = document["effectors"]["right_wrist"];
  const DocumentError error = error_of_text(document.dump(), legless.value());
  CHECK(error.path == "$.effectors.left_ankle");
  CHECK_THAT(error.message, StartsWith("expected a limb of Legless, got "));
}

TEST_CASE("nesting deeper than the format's is rejected", "[motion_document]") {
  const std::string text = R"({"format": "strider-motion", "joints": )" + std::string(40, '[') + std::string(40, ']') + "}";
  const DocumentError error = error_of_text(text);
  CHECK_THAT(error.path, StartsWith("$.joints[0][0]"));
  CHECK_THAT(error.message, Contains("expected at most 16 levels of nesting"));
}

TEST_CASE("a number beyond 1e9, whose curve could overflow, is rejected at its path", "[motion_document]") {
  json document = base();
  document["effectors"]["right_wrist"]["path"]["knots"][2] = {1e300, -1e300, 1e300};
  check_error(error_of(document), "$.effectors.right_wrist.path.knots[2][0]", "expected a number within +-1e9, got 1e+300");
  // Found by fuzz/motion_document_fuzz.cpp: Euler angles of 1e308 sampled a rotation of NaN.
  document = base();
  document["joints"]["vl5"]["euler"]["keys"][1][1][2] = 1e308;
  check_error(error_of(document), "$.joints.vl5.euler.keys[1][1][2]", "expected a number within +-1e9, got 1e+308");
}
