#include "strider/protocol/service.h"

#include <atomic>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "strider/documents/gltf.h"
#include "strider/documents/motion_document.h"
#include "strider/motion/default_humanoid.h"
#include "strider/motion/joint_limits.h"
#include "strider/motion/keyframed_motion.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"

using namespace strider::protocol;
using namespace strider::motion;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using json = nlohmann::json;

namespace {

json call_text(Service& service, const std::string& text) {
  const std::string reply = service.handle(text);
  INFO(reply);
  REQUIRE(reply.back() == '}');
  return json::parse(reply);
}

json call(Service& service, const json& request) { return call_text(service, request.dump()); }

json result_of(Service& service, const json& request) {
  const json reply = call(service, request);
  INFO(reply.dump());
  REQUIRE(reply.at("ok") == true);
  return reply.at("result");
}

json error_of(Service& service, const json& request) {
  const json reply = call(service, request);
  INFO(reply.dump());
  REQUIRE(reply.at("ok") == false);
  return reply.at("error");
}

void check_error(const json& error, const std::string& code, const std::string& field = "") {
  INFO(error.dump());
  CHECK(error.at("code") == code);
  CHECK(error.at("message").is_string());
  if (field.empty()) {
    CHECK_FALSE(error.contains("field"));
  } else {
    CHECK(error.value("field", "") == field);
  }
}

void check_near(const json& actual, const glm::dvec3& expected, double tolerance = 1e-9) {
  REQUIRE(actual.size() == 3);
  for (int i = 0; i < 3; ++i) CHECK(std::abs(actual[i].get<double>() - expected[i]) <= tolerance);
}

std::string models_file(const std::string& name) {
  std::ifstream file(std::string(STRIDER_MODELS_DIR) + "/" + name, std::ios::binary);
  REQUIRE(file);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

const json little_frame = {{"up", "-z"}, {"forward", "+x"}};

json load_copy(const std::string& name) {
  return {{"op", "humanoid.load"}, {"name", name}, {"xml", std::string(little_humanoid_xml())}, {"frame", little_frame}};
}

json walk_request(const std::string& op) {
  return {{"op", op}, {"humanoid", "Little"}, {"from", 0}, {"to", 1}, {"fps", 30}};
}

// The Little humanoid's left arm turned to a pose within its limits: every limited axis at the middle
// of its range.
json left_arm_rotations() {
  const Skeleton& little = *little_humanoid();
  json rotations = json::object();
  for (const char* name : {"l_shoulder", "l_elbow"}) {
    const JointLimits& limits = little.limits()[*little.find_joint(name)];
    glm::dvec3 euler(0.0);
    for (int axis = 0; axis < 3; ++axis) {
      if (const auto& range = limits.per_axis[axis]) euler[axis] = 0.5 * (range->lower + range->upper);
    }
    const glm::dquat q = rotation_from_euler(euler);
    rotations[name] = {q.w, q.x, q.y, q.z};
  }
  return rotations;
}

glm::dvec3 vector_of(const json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }

}  // namespace

TEST_CASE("server.info reports the protocol, the version, the limits and the humanoids", "[protocol]") {
  Service service;
  const json result = result_of(service, {{"op", "server.info"}});
  CHECK(result.at("protocol") == 1);
  CHECK(result.at("version") == "0.1.0");
  const json& limits = result.at("limits");
  CHECK(limits.at("max_message_bytes") == 1048576);
  CHECK(limits.at("max_humanoid_xml_bytes") == 4194304);
  CHECK(limits.at("max_humanoids") == 64);
  CHECK(limits.at("max_batch") == 1024);
  CHECK(limits.at("max_frames_per_sample") == 10000);
  CHECK(limits.at("max_fps") == 240);
  CHECK(limits.at("max_seconds") == 3600);
  CHECK(limits.at("max_connections") == 1024);
  CHECK(limits.at("idle_timeout_seconds") == 300);
  CHECK(limits.at("max_streams_per_connection") == 16);
  CHECK(limits.at("max_characters_per_stream") == 10000);
  CHECK(limits.at("max_gait_changes") == 256);
  CHECK(limits.at("max_queued_bytes") == 8388608);
  CHECK(limits.at("slow_reader_seconds") == 5);
  CHECK(limits.at("max_request_depth") == 32);
  CHECK(limits.at("max_object_members") == 1024);
  CHECK(limits.at("max_request_values") == 262144);
  CHECK(limits.at("max_memory_bytes") == 1073741824);
  CHECK(limits.at("header_timeout_seconds") == 10);
  CHECK(limits.size() == 19);
  CHECK(result.at("humanoids") == json::array({"Little"}));
}

TEST_CASE("humanoid.list and humanoid.describe show the Little humanoid", "[protocol]") {
  Service service;
  const Skeleton& little = *little_humanoid();
  const json list = result_of(service, {{"op", "humanoid.list"}}).at("humanoids");
  REQUIRE(list.size() == 1);
  CHECK(list[0].at("name") == "Little");
  CHECK(list[0].at("joints") == 25);
  CHECK(list[0].at("height").get<double>() == Approx(7.3858).margin(1e-4));

  const json description = result_of(service, {{"op", "humanoid.describe"}, {"humanoid", "Little"}});
  CHECK(description.at("name") == "Little");
  CHECK(description.at("author") == "Aydemir Memisoglu");
  CHECK(description.at("height").get<double>() == little.body_height());
  const json& joints = description.at("joints");
  REQUIRE(joints.size() == little.joint_count());
  CHECK(joints[0].at("name") == "HumanoidRoot");
  CHECK(joints[0].at("parent").is_null());
  CHECK(joints[0].at("limits") == json::object());
  for (std::size_t i = 0; i < little.joint_count(); ++i) {
    CHECK(joints[i].at("name") == little.joint_names()[i]);
    check_near(joints[i].at("centre"), little.rest_centres()[i], 0.0);
  }
  const json& knee = joints[*little.find_joint("l_knee")];
  CHECK(knee.at("parent") == "l_hip");
  REQUIRE(knee.at("limits").size() == 1);
  const json& hip_limits = joints[*little.find_joint("l_hip")].at("limits");
  CHECK(hip_limits.size() == 3);
  const auto& hip_x = little.limits()[*little.find_joint("l_hip")].per_axis[0];
  CHECK(hip_limits.at("x") == json::array({hip_x->lower, hip_x->upper}));
  const json& chains = description.at("chains");
  CHECK(chains.size() == 4);
  CHECK(chains.at("left_arm").at("joints") == json::array({"l_shoulder", "l_elbow", "l_wrist"}));
  CHECK(chains.at("right_leg").at("joints") == json::array({"r_hip", "r_knee", "r_ankle"}));
  // The Little's feet have no sites: the ball is the midtarsal joint, the heel derived behind the ankle.
  const json& left_foot = description.at("feet").at("left");
  CHECK(left_foot.at("ankle") == "l_ankle");
  CHECK(left_foot.at("heel_site").is_null());
  CHECK(left_foot.at("ball_site").is_null());
  check_near(left_foot.at("ball"), little.rest_centres()[*little.find_joint("l_midtarsal")] -
                                       little.rest_centres()[*little.find_joint("l_ankle")], 1e-15);
  CHECK(left_foot.at("heel")[2].get<double>() < 0.0);
  CHECK(description.at("feet").at("right").at("ankle") == "r_ankle");
}

double rest_distance(const Skeleton& skeleton, const char* from, const char* to) {
  return glm::distance(skeleton.rest_centres()[*skeleton.find_joint(from)], skeleton.rest_centres()[*skeleton.find_joint(to)]);
}

TEST_CASE("humanoid.describe tells each limb as ik.solve reads it: hinge, segments, reach and limits", "[protocol]") {
  Service service;
  const Skeleton& little = *little_humanoid();
  const json chains = result_of(service, {{"op", "humanoid.describe"}, {"humanoid", "Little"}}).at("chains");

  const json& leg = chains.at("left_leg");
  check_near(leg.at("hinge_axis"), {1.0, 0.0, 0.0}, 1e-12);
  CHECK(leg.at("segments")[0].get<double>() == Approx(rest_distance(little, "l_hip", "l_knee")).epsilon(1e-14));
  CHECK(leg.at("segments")[1].get<double>() == Approx(rest_distance(little, "l_knee", "l_ankle")).epsilon(1e-14));
  const auto& knee_x = little.limits()[*little.find_joint("l_knee")].per_axis[0];
  CHECK(leg.at("limits").at("hinge") == json::array({json::array({knee_x->lower, knee_x->upper})}));
  // The Little's knee is a little flexed at rest and cannot straighten past it: the longest reach is
  // the rest's; 3 rad of flexion folds the leg to nearly nothing.
  CHECK(leg.at("reach")[1].get<double>() == Approx(rest_distance(little, "l_hip", "l_ankle")).epsilon(1e-12));
  CHECK(leg.at("reach")[0].get<double>() > 0.0);
  CHECK(leg.at("reach")[0].get<double>() < 0.05 * leg.at("segments")[0].get<double>());
  const auto& hip = little.limits()[*little.find_joint("l_hip")].per_axis;
  const json& hip_box = leg.at("limits").at("root");
  CHECK(hip_box.at("x") == json::array({hip[0]->lower, hip[0]->upper}));
  CHECK(hip_box.at("y") == json::array({hip[1]->lower, hip[1]->upper}));
  CHECK(hip_box.at("z") == json::array({hip[2]->lower, hip[2]->upper}));
  CHECK(leg.at("limits").at("end").is_null());  // the ankle has no limits

  // The elbow's limit is an Euler angle [-3, 0] about +x; as a hinge it is [0, 3] about an axis near -x.
  const json& arm = chains.at("left_arm");
  CHECK(arm.at("hinge_axis")[0].get<double>() < -0.99);
  REQUIRE(arm.at("limits").at("hinge").size() == 1);
  CHECK(arm.at("limits").at("hinge")[0][0].get<double>() == Approx(0.0).margin(1e-9));
  CHECK(arm.at("limits").at("hinge")[0][1].get<double>() == Approx(3.0).margin(1e-2));
}

TEST_CASE("humanoid.describe shows the Euler branch the solver reads for a root limited on x only", "[protocol]") {
  Service service;
  json request = load_copy("OnlyX");
  std::string& xml = request["xml"].get_ref<std::string&>();
  const std::string shoulder_limits = R"(limitx="-1.00 3.00" limity="-1.70 3.10" limitz="-1.00 1.30")";
  const auto at = xml.find(shoulder_limits);
  REQUIRE(at != std::string::npos);
  xml.replace(at, shoulder_limits.size(), R"(limity="-1.70 3.10")");  // the file's y is the loaded x
  result_of(service, request);
  const json root = result_of(service, {{"op", "humanoid.describe"}, {"humanoid", "OnlyX"}})
                        .at("chains").at("left_arm").at("limits").at("root");
  CHECK(root.at("x") == json::array({-3.1, 1.7}));
  CHECK(root.at("y") == json::array({-M_PI / 2, M_PI / 2}));
  CHECK(root.at("z").is_null());
}

TEST_CASE("humanoid.load of XML text, then describe and unload", "[protocol]") {
  Service service;
  const json loaded = result_of(service, load_copy("Copy"));
  CHECK(loaded.at("name") == "Copy");
  CHECK(loaded.at("joints") == 25);
  CHECK(loaded.at("height").get<double>() == Approx(little_humanoid()->body_height()).margin(1e-12));
  CHECK(result_of(service, {{"op", "server.info"}}).at("humanoids") == json::array({"Little", "Copy"}));
  const json description = result_of(service, {{"op", "humanoid.describe"}, {"humanoid", "Copy"}});
  CHECK(description.at("name") == "Copy");
  CHECK(description.at("joints").size() == 25);

  check_error(error_of(service, load_copy("Copy")), "bad_request", "$.name");
  CHECK(result_of(service, {{"op", "humanoid.unload"}, {"humanoid", "Copy"}}) == json({{"unloaded", "Copy"}}));
  check_error(error_of(service, {{"op", "humanoid.describe"}, {"humanoid", "Copy"}}), "not_found", "$.humanoid");
  check_error(error_of(service, {{"op", "humanoid.unload"}, {"humanoid", "Copy"}}), "not_found", "$.humanoid");
}

TEST_CASE("humanoid.load rejects defects, bad frames and too much", "[protocol]") {
  SECTION("a model defect, with the loader's message") {
    Service service;
    const json error = error_of(service, {{"op", "humanoid.load"}, {"name", "Bad"}, {"xml", "<Humanoid><Bogus/></Humanoid>"}});
    check_error(error, "bad_request", "$.xml");
    CHECK_THAT(error.at("message").get<std::string>(), StartsWith("xml:1:"));
  }
  SECTION("neither xml nor file, or both") {
    Service service;
    check_error(error_of(service, {{"op", "humanoid.load"}, {"name", "X"}}), "bad_request", "$.xml");
    json both = load_copy("X");
    both["file"] = "little.xml";
    check_error(error_of(service, both), "bad_request", "$.file");
  }
  SECTION("a frame whose axes are not perpendicular, or an unknown axis") {
    Service service;
    json request = load_copy("X");
    request["frame"] = {{"up", "+z"}, {"forward", "-z"}};
    check_error(error_of(service, request), "bad_request", "$.frame");
    request["frame"] = {{"up", "up"}};
    check_error(error_of(service, request), "bad_request", "$.frame.up");
    request["frame"] = {{"scale", 0}};
    check_error(error_of(service, request), "bad_request", "$.frame.scale");
  }
  SECTION("a bad name") {
    Service service;
    check_error(error_of(service, load_copy("")), "bad_request", "$.name");
    check_error(error_of(service, load_copy("a b")), "bad_request", "$.name");
  }
  SECTION("too many humanoids") {
    ServiceOptions options;
    options.limits.max_humanoids = 2;
    Service service(options);
    result_of(service, load_copy("Second"));
    check_error(error_of(service, load_copy("Third")), "limit_exceeded");
  }
  SECTION("XML over max_humanoid_xml_bytes") {
    ServiceOptions options;
    options.limits.max_humanoid_xml_bytes = 1000;
    Service service(options);
    check_error(error_of(service, load_copy("Big")), "limit_exceeded");
  }
}

TEST_CASE("humanoid.load reads bare file names in the models directory only", "[protocol]") {
  ServiceOptions options;
  options.models_directory = STRIDER_MODELS_DIR;
  Service service(options);
  const json request = {{"op", "humanoid.load"}, {"name", "FromFile"}, {"file", "little.xml"}, {"frame", little_frame}};
  const json loaded = result_of(service, request);
  CHECK(loaded.at("joints") == 25);
  CHECK(loaded.at("height").get<double>() == little_humanoid()->body_height());

  for (const char* escape : {"../models/little.xml", "/etc/passwd", "..", "sub/little.xml", "a\\b.xml", ""}) {
    json escaping = request;
    escaping["name"] = "Escape";
    escaping["file"] = escape;
    INFO(escape);
    check_error(error_of(service, escaping), "bad_request", "$.file");
  }
  json missing = request;
  missing["name"] = "Missing";
  missing["file"] = "no-such-model.xml";
  check_error(error_of(service, missing), "not_found", "$.file");

  Service without_directory;
  check_error(error_of(without_directory, request), "not_found", "$.file");
}

TEST_CASE("loading and unloading need the token when one is configured", "[protocol]") {
  ServiceOptions options;
  options.token = "s3cret";
  Service service(options);
  json request = load_copy("Guarded");
  check_error(error_of(service, request), "unauthorized");
  request["token"] = "s3cre";
  check_error(error_of(service, request), "unauthorized");
  request["token"] = "s3cret";
  result_of(service, request);
  json unload = {{"op", "humanoid.unload"}, {"humanoid", "Guarded"}};
  check_error(error_of(service, unload), "unauthorized");
  unload["token"] = "s3cret";
  CHECK(result_of(service, unload).at("unloaded") == "Guarded");
  // Reading needs no token.
  result_of(service, {{"op", "humanoid.list"}});
}

TEST_CASE("pose.fk of the rest pose gives the rest centres", "[protocol]") {
  Service service;
  const Skeleton& little = *little_humanoid();
  const json result = result_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}});
  const json& positions = result.at("positions");
  const json& orientations = result.at("orientations");
  REQUIRE(positions.size() == little.joint_count());
  for (std::size_t i = 0; i < little.joint_count(); ++i) {
    const std::string& name = little.joint_names()[i];
    check_near(positions.at(name), little.rest_centres()[i], 1e-12);
    CHECK(orientations.at(name) == json::array({1.0, 0.0, 0.0, 0.0}));
  }
}

TEST_CASE("pose.fk applies the root translation, quaternions and Euler angles", "[protocol]") {
  Service service;
  const Skeleton& little = *little_humanoid();
  const json result = result_of(service, {{"op", "pose.fk"},
                                          {"humanoid", "Little"},
                                          {"root", {0.5, 0.0, -1.0}},
                                          {"rotations", {{"l_shoulder", {0.0, 1.0, 0.0, 0.0}}}},
                                          {"euler", {{"l_elbow", {0.0, 0.3, 0.0}}}}});
  Pose pose(little);
  pose.root_translation = {0.5, 0.0, -1.0};
  pose.local_rotations[*little.find_joint("l_shoulder")] = glm::dquat(0.0, 1.0, 0.0, 0.0);
  pose.local_rotations[*little.find_joint("l_elbow")] = rotation_from_euler({0.0, 0.3, 0.0});
  WorldPose world(little);
  forward_kinematics(little, pose, world);
  for (std::size_t i = 0; i < little.joint_count(); ++i) {
    check_near(result.at("positions").at(little.joint_names()[i]), world.positions[i], 1e-12);
  }

  SECTION("a joint in both rotations and euler") {
    check_error(error_of(service, {{"op", "pose.fk"},
                                   {"humanoid", "Little"},
                                   {"rotations", {{"l_elbow", {1, 0, 0, 0}}}},
                                   {"euler", {{"l_elbow", {0, 0, 0}}}}}),
                "bad_request", "$.euler.l_elbow");
  }
  SECTION("a rotation that is not unit") {
    check_error(error_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}, {"rotations", {{"l_elbow", {1, 0.01, 0, 0}}}}}),
                "bad_request", "$.rotations.l_elbow");
  }
  SECTION("a joint the humanoid lacks") {
    check_error(error_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}, {"euler", {{"l_tail", {0, 0, 0}}}}}),
                "not_found", "$.euler.l_tail");
  }
}

TEST_CASE("ik.solve reaches a goal made by forward kinematics", "[protocol]") {
  Service service;
  const json arm = left_arm_rotations();
  const json posed = result_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}, {"rotations", arm}});
  const glm::dvec3 wrist = vector_of(posed.at("positions").at("l_wrist"));

  const json result = result_of(service, {{"op", "ik.solve"},
                                          {"humanoid", "Little"},
                                          {"chain", "left_arm"},
                                          {"goal", {{"kind", "position"}, {"position", {wrist.x, wrist.y, wrist.z}}}}});
  const json& solution = result.at("solution");
  CHECK(solution.at("reached") == true);
  CHECK(solution.at("limits_met") == true);
  CHECK(solution.at("residual").get<double>() < 1e-6);
  CHECK(solution.at("orientation_residual") == 0.0);
  CHECK(solution.at("feasible_arcs").is_array());
  CHECK(solution.at("feasible_arcs").size() >= 1);
  const json& rotations = solution.at("rotations");
  REQUIRE(rotations.size() == 3);
  const json solved = result_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}, {"rotations", rotations}});
  check_near(solved.at("positions").at("l_wrist"), wrist, 1e-6);

  SECTION("the same chain named by its joints") {
    const json by_joints =
        result_of(service, {{"op", "ik.solve"},
                            {"humanoid", "Little"},
                            {"chain", {{"root", "l_shoulder"}, {"middle", "l_elbow"}, {"end", "l_wrist"}}},
                            {"goal", {{"kind", "position"}, {"position", {wrist.x, wrist.y, wrist.z}}}}});
    CHECK(by_joints.at("solution") == solution);
  }
}

TEST_CASE("ik.solve and pose.fk replies carry the library's numbers exactly, whole ones as 1.0", "[protocol]") {
  Service service;
  const SharedSkeleton little = little_humanoid();
  const std::string text = service.handle(
      R"({"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[0.9,5.0,1.2]},)"
      R"("swivel":{"mode":"angle","angle":0.1}})");
  INFO(text);
  CHECK_THAT(text, Contains(R"("l_wrist":[1.0,0.0,0.0,0.0])"));  // as the rest of the protocol writes numbers
  const json solution = json::parse(text).at("result").at("solution");
  const LimbChain chain = LimbChain::build(little, Limb::left_arm).value();
  LimbGoal goal;
  goal.position = {0.9, 5.0, 1.2};
  LimbOptions options;
  options.swivel.mode = SwivelMode::angle;
  options.swivel.angle = 0.1;
  options.report_feasible_arcs = true;
  Pose pose(*little);
  const LimbSolution expected = chain.solve(goal, options, pose);
  const glm::dquat& shoulder = pose.local_rotations[chain.root_joint()];
  const glm::dquat& elbow = pose.local_rotations[chain.middle_joint()];
  CHECK(solution.at("rotations").at("l_shoulder") == json({shoulder.w, shoulder.x, shoulder.y, shoulder.z}));
  CHECK(solution.at("rotations").at("l_elbow") == json({elbow.w, elbow.x, elbow.y, elbow.z}));
  CHECK(solution.at("residual").get<double>() == expected.residual);
  CHECK(solution.at("hinge_angle").get<double>() == expected.hinge_angle);
  CHECK(solution.at("swivel").get<double>() == expected.swivel);

  Pose posing(*little);  // a pose the request carries exactly: a unit quaternion of halves
  posing.root_translation = {0.1, 0.2, 0.3};
  posing.local_rotations[chain.root_joint()] = glm::dquat(0.5, 0.5, 0.5, 0.5);
  WorldPose world(*little);
  forward_kinematics(*little, posing, world);
  const json posed = result_of(service, {{"op", "pose.fk"},
                                         {"humanoid", "Little"},
                                         {"root", {0.1, 0.2, 0.3}},
                                         {"rotations", {{"l_shoulder", {0.5, 0.5, 0.5, 0.5}}}}});
  for (std::size_t j = 0; j < little->joint_count(); ++j) {
    const glm::dvec3& p = world.positions[j];
    const glm::dquat& q = world.orientations[j];
    CHECK(posed.at("positions").at(little->joint_names()[j]) == json({p.x, p.y, p.z}));
    CHECK(posed.at("orientations").at(little->joint_names()[j]) == json({q.w, q.x, q.y, q.z}));
  }
}

TEST_CASE("ik.solve answers an unreachable goal with reached false", "[protocol]") {
  Service service;
  const json result = result_of(service, {{"op", "ik.solve"},
                                          {"humanoid", "Little"},
                                          {"chain", "right_arm"},
                                          {"goal", {{"kind", "position"}, {"position", {0, 50, 0}}}},
                                          {"options", {{"limits", false}}}});
  const json& solution = result.at("solution");
  CHECK(solution.at("reached") == false);
  CHECK(solution.at("residual").get<double>() > 40.0);
  CHECK_FALSE(solution.contains("feasible_arcs"));
}

TEST_CASE("ik.solve of pose and aim goals, in the chain parent's frame", "[protocol]") {
  Service service;
  const json pose_goal = result_of(service, {{"op", "ik.solve"},
                                             {"humanoid", "Little"},
                                             {"chain", "left_leg"},
                                             {"goal", {{"kind", "pose"},
                                                       {"frame", "chain_parent"},
                                                       {"position", {0.4, -3.5, 0.2}},
                                                       {"orientation", {1, 0, 0, 0}}}}});
  CHECK(pose_goal.at("solution").at("orientation_residual").get<double>() < 1e-6);
  const json posed = result_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}, {"rotations", left_arm_rotations()}});
  const glm::dvec3 wrist = vector_of(posed.at("positions").at("l_wrist"));
  const glm::dvec3 target = wrist + glm::dvec3(0.0, 0.0, 3.0);
  const json aim_goal = result_of(service, {{"op", "ik.solve"},
                                            {"humanoid", "Little"},
                                            {"chain", "left_arm"},
                                            {"goal", {{"kind", "aim"},
                                                      {"position", {wrist.x, wrist.y, wrist.z}},
                                                      {"axis", {0, -1, 0}},
                                                      {"target", {target.x, target.y, target.z}}}},
                                            {"swivel", {{"mode", "pole"}, {"pole", {3, 5, -2}}}}});
  CHECK(aim_goal.at("solution").at("reached") == true);

  check_error(error_of(service, {{"op", "ik.solve"},
                                 {"humanoid", "Little"},
                                 {"chain", "right_arm"},
                                 {"goal", {{"kind", "position"}, {"position", {0, 5, 0}}, {"orientation", {1, 0, 0, 0}}}}}),
              "bad_request", "$.goal.orientation");
  check_error(error_of(service, {{"op", "ik.solve"},
                                 {"humanoid", "Little"},
                                 {"chain", "right_arm"},
                                 {"goal", {{"kind", "aim"}, {"position", {0, 5, 0}}, {"axis", {0, 0, 1}}, {"target", {0, 5, 0}}}}}),
              "bad_request", "$.goal.target");
  check_error(error_of(service, {{"op", "ik.solve"},
                                 {"humanoid", "Little"},
                                 {"chain", "right_arm"},
                                 {"goal", {{"kind", "aim"}, {"position", {0, 5, 0}}, {"axis", {0, 0, 0}}, {"target", {1, 5, 0}}}}}),
              "bad_request", "$.goal.axis");
}

TEST_CASE("ik.solve of a batch, with the closest swivel carried from goal to goal", "[protocol]") {
  Service service;
  json goals = json::array();
  for (int i = 0; i < 5; ++i) goals.push_back({{"kind", "position"}, {"position", {-2.0, 5.5 + 0.1 * i, 0.5}}});
  const json request = {{"op", "ik.solve"},
                        {"humanoid", "Little"},
                        {"chain", "right_arm"},
                        {"goals", goals},
                        {"swivel", {{"mode", "closest"}, {"angle", 0.2}}}};
  const json solutions = result_of(service, request).at("solutions");
  REQUIRE(solutions.size() == 5);
  for (std::size_t i = 1; i < solutions.size(); ++i) {
    CHECK(std::abs(solutions[i].at("swivel").get<double>() - solutions[i - 1].at("swivel").get<double>()) < 0.5);
  }
  for (const json& solution : solutions) CHECK(solution.at("reached") == true);

  ServiceOptions options;
  options.limits.max_batch = 4;
  Service small(options);
  check_error(error_of(small, request), "limit_exceeded");
  json both = request;
  both["goal"] = goals[0];
  check_error(error_of(service, both), "bad_request", "$.goal");
  json bad_goal = request;
  bad_goal["goals"][3]["position"][1] = "up";
  check_error(error_of(service, bad_goal), "bad_request", "$.goals[3].position[1]");
  json no_goals = request;
  no_goals["goals"] = json::array();
  check_error(error_of(service, no_goals), "bad_request", "$.goals");
}

TEST_CASE("ik.solve in closest mode without an angle starts from the input pose's own swivel", "[protocol]") {
  Service service;
  const json goal = {{"kind", "position"}, {"position", {-2.0, 5.5, 0.5}}};
  const auto at_angle = [&](double psi) -> json {
    return result_of(service, {{"op", "ik.solve"}, {"humanoid", "Little"}, {"chain", "right_arm"}, {"goal", goal},
                               {"swivel", {{"mode", "angle"}, {"angle", psi}}}})
        .at("solution");
  };
  const auto closest_from = [&](const json& pose) -> json {
    json request = {{"op", "ik.solve"}, {"humanoid", "Little"}, {"chain", "right_arm"}, {"goal", goal},
                    {"swivel", {{"mode", "closest"}}}};
    if (!pose.is_null()) request["pose"] = pose;
    return result_of(service, request).at("solution");
  };
  // The input pose is an earlier answer at psi = 0.9: the next answer keeps that psi.
  const json earlier = at_angle(0.9);
  CHECK(earlier.at("swivel").get<double>() == Approx(0.9).margin(1e-9));
  const json pose = {{"rotations", earlier.at("rotations")}};
  CHECK(closest_from(pose).at("swivel").get<double>() == Approx(0.9).margin(1e-9));
  // Without a pose the input is the rest pose, and the answer keeps the rest's swivel.
  const auto chain = LimbChain::build(little_humanoid(), Limb::right_arm);
  REQUIRE(chain);
  const double rest_swivel = chain.value().swivel(Pose(*little_humanoid()));
  CHECK(closest_from(nullptr).at("swivel").get<double>() == Approx(rest_swivel).margin(1e-9));
}

TEST_CASE("ik.solve validates its chain, swivel and options", "[protocol]") {
  Service service;
  const json base = {{"op", "ik.solve"},
                     {"humanoid", "Little"},
                     {"chain", "right_arm"},
                     {"goal", {{"kind", "position"}, {"position", {-2.0, 5.5, 0.5}}}}};
  json request = base;
  request["chain"] = "tail";
  check_error(error_of(service, request), "bad_request", "$.chain");
  request["chain"] = {{"root", "l_shoulder"}, {"middle", "l_wrist"}, {"end", "l_elbow"}};
  check_error(error_of(service, request), "bad_request", "$.chain");
  request["chain"] = {{"root", "l_shoulder"}, {"middle", "l_elbow"}, {"end", "l_hand"}};
  check_error(error_of(service, request), "not_found", "$.chain.end");
  request = base;
  request["swivel"] = {{"mode", "angle"}};
  check_error(error_of(service, request), "bad_request", "$.swivel.angle");
  request["swivel"] = {{"mode", "automatic"}, {"pole", {0, 0, 0}}};
  check_error(error_of(service, request), "bad_request", "$.swivel.pole");
  request = base;
  request["options"] = {{"weight", 1.5}};
  check_error(error_of(service, request), "bad_request", "$.options.weight");
  request["options"] = {{"soften", -1}};
  check_error(error_of(service, request), "bad_request", "$.options.soften");
  request["options"] = {{"limits", 1}};
  check_error(error_of(service, request), "bad_request", "$.options.limits");
  request = base;
  request["goal"]["kind"] = "point";
  check_error(error_of(service, request), "bad_request", "$.goal.kind");
  request = base;
  request["pose"] = {{"root", {0, 0, 0}}, {"euler", {}}};
  check_error(error_of(service, request), "bad_request", "$.pose.euler");
}

TEST_CASE("gait.sample gives floor((to - from) * fps) + 1 frames at their times", "[protocol]") {
  Service service;
  json request = walk_request("gait.sample");
  request["from"] = 0.5;
  request["to"] = 1.5;
  request["positions"] = true;
  request["gait"] = {{"step_frequency", 100}};
  const json result = result_of(service, request);
  const json& gait = result.at("gait");
  CHECK(gait.at("step_frequency") == 100.0);
  CHECK(gait.at("cycle_time").get<double>() == Approx(1.2));
  CHECK(gait.at("step_time").get<double>() == Approx(0.6));
  CHECK(gait.size() == 15);
  CHECK(gait.at("step_width").get<double>() == Approx(0.065 * little_humanoid()->body_height()));
  CHECK(result.at("joints").size() == 25);
  CHECK(result.at("joints")[0] == "HumanoidRoot");
  const json& frames = result.at("frames");
  REQUIRE(frames.size() == 31);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    CHECK(frames[i].at("time").get<double>() == Approx(0.5 + static_cast<double>(i) / 30.0).margin(1e-12));
    CHECK(frames[i].at("root").size() == 3);
    CHECK(frames[i].at("rotations").size() == 25);
    CHECK(frames[i].at("positions").size() == 25);
    // The balls are the midtarsal joints; the heels lie behind the ankles, on the sole.
    const json& contacts = frames[i].at("contacts");
    CHECK(contacts.at("l_ball") == frames[i].at("positions")[5]);
    CHECK(contacts.at("r_ball") == frames[i].at("positions")[9]);
    for (const char* point : {"l_heel", "r_heel"}) CHECK(contacts.at(point).size() == 3);
    for (const json& name : contacts.at("down")) {
      CHECK(contacts.at(name.get<std::string>())[1].get<double>() < 1e-3);  // on the ground (rest heights 0 and 0.0005)
    }
  }
  CHECK(frames[30].at("time").get<double>() == Approx(1.5));
  CHECK_FALSE(result_of(service, walk_request("gait.sample")).at("frames")[0].contains("positions"));
  CHECK_FALSE(result_of(service, walk_request("gait.sample")).at("frames")[0].contains("contacts"));
  // At time 0 the left heel strikes, toes up, while the right foot pushes off from its ball.
  json from_strike = walk_request("gait.sample");
  from_strike["positions"] = true;
  from_strike["to"] = 0;
  CHECK(result_of(service, from_strike).at("frames")[0].at("contacts").at("down") == json::array({"l_heel", "r_ball"}));
}

TEST_CASE("gait.sample rejects bad gaits, times and rates", "[protocol]") {
  Service service;
  json request = walk_request("gait.sample");
  request["gait"] = {{"velocity", 1.0}, {"step_length", 1.0}, {"step_frequency", 100}};
  check_error(error_of(service, request), "bad_request", "$.gait");
  request["gait"] = {{"cadence", 100}};
  check_error(error_of(service, request), "bad_request", "$.gait.cadence");

  request = walk_request("gait.sample");
  request["fps"] = 0;
  check_error(error_of(service, request), "bad_request", "$.fps");
  request["fps"] = 241;
  check_error(error_of(service, request), "limit_exceeded");
  request = walk_request("gait.sample");
  request["to"] = 3601;
  check_error(error_of(service, request), "limit_exceeded");
  request["to"] = 100;
  request["fps"] = 200;
  check_error(error_of(service, request), "limit_exceeded");
  request = walk_request("gait.sample");
  request["from"] = 2;
  check_error(error_of(service, request), "bad_request", "$.to");
  request = walk_request("gait.sample");
  request.erase("to");
  check_error(error_of(service, request), "bad_request", "$.to");
}

TEST_CASE("gait.sample from standing, stopping", "[protocol]") {
  Service service;
  json request = walk_request("gait.sample");
  request["from_standing"] = true;
  request["stop_after"] = 0.5;
  request["from"] = -1;
  request["to"] = 4;
  request["fps"] = 10;
  const json frames = result_of(service, request).at("frames");
  REQUIRE(frames.size() == 51);
  CHECK(frames[0].at("time") == -1.0);
  // Standing at the start and still again at the end.
  CHECK(frames[0].at("root") == frames[1].at("root"));
  CHECK(frames[49].at("root") == frames[50].at("root"));
}

TEST_CASE("motion.sample samples the wave motion document", "[protocol]") {
  Service service;
  const json document = json::parse(models_file("wave.motion.json"));
  const json result =
      result_of(service, {{"op", "motion.sample"}, {"humanoid", "Little"}, {"motion", document}, {"fps", 30}});
  CHECK(result.at("duration") == 4.0);
  CHECK(result.at("joints").size() == 25);
  const json& frames = result.at("frames");
  REQUIRE(frames.size() == 121);
  CHECK(frames[120].at("time").get<double>() == Approx(4.0));

  auto spec = strider::documents::read_motion_document(document.dump(), *little_humanoid());
  REQUIRE(spec.ok());
  auto motion = KeyframedMotion::build(little_humanoid(), std::move(spec).value());
  REQUIRE(motion.ok());
  Pose pose(*little_humanoid());
  motion.value().sample(1.0, pose);
  const json& frame = frames[30];
  check_near(frame.at("root"), pose.root_translation, 0.0);
  for (std::size_t i = 0; i < pose.local_rotations.size(); ++i) {
    const glm::dquat& q = pose.local_rotations[i];
    CHECK(frame.at("rotations")[i] == json::array({q.w, q.x, q.y, q.z}));
  }
}

TEST_CASE("motion.sample reports document defects at their path within the request", "[protocol]") {
  Service service;
  json document = json::parse(models_file("wave.motion.json"));
  document["effectors"]["right_wrist"]["path"]["knots"][1] = {1, 2};
  const json request = {{"op", "motion.sample"}, {"humanoid", "Little"}, {"motion", document}, {"fps", 30}};
  check_error(error_of(service, request), "bad_request", "$.motion.effectors.right_wrist.path.knots[1]");
  json not_a_document = request;
  not_a_document["motion"] = "wave";
  check_error(error_of(service, not_a_document), "bad_request", "$.motion");
  json too_long = request;
  too_long["motion"] = json::parse(models_file("wave.motion.json"));
  too_long["motion"]["duration"] = 3601;
  check_error(error_of(service, too_long), "limit_exceeded");
}

TEST_CASE("export.bvh writes a walk or a motion as BVH", "[protocol]") {
  Service service;
  const json walk = result_of(service, walk_request("export.bvh"));
  CHECK_THAT(walk.at("bvh").get<std::string>(), StartsWith("HIERARCHY"));
  CHECK_THAT(walk.at("bvh").get<std::string>(), Contains("Frames: 31"));
  CHECK(walk.at("frames") == 31);

  const json motion = result_of(service, {{"op", "export.bvh"},
                                          {"humanoid", "Little"},
                                          {"motion", json::parse(models_file("wave.motion.json"))},
                                          {"fps", 10}});
  CHECK_THAT(motion.at("bvh").get<std::string>(), StartsWith("HIERARCHY"));
  CHECK(motion.at("frames") == 41);

  json mixed = walk_request("export.bvh");
  mixed["motion"] = json::parse(models_file("wave.motion.json"));
  check_error(error_of(service, mixed), "bad_request", "$.from");
}

TEST_CASE("export.gltf writes a walk or a motion as GLB in base64 or as glTF text", "[protocol]") {
  Service service;
  const json glb = result_of(service, walk_request("export.gltf"));
  CHECK(glb.at("container") == "glb");
  CHECK(glb.at("encoding") == "base64");
  CHECK(glb.at("frames") == 31);
  CHECK_THAT(glb.at("gltf").get<std::string>(), StartsWith(strider::documents::base64_of(std::string("glTF\x02\0", 6))));

  json text_request = walk_request("export.gltf");
  text_request["container"] = "gltf";
  const json text = result_of(service, text_request);
  CHECK(text.at("container") == "gltf");
  CHECK_FALSE(text.contains("encoding"));
  const json asset = json::parse(text.at("gltf").get<std::string>());
  CHECK(asset.at("nodes").size() == 25);
  CHECK(asset.at("animations").at(0).at("name") == "walk");
  CHECK(asset.at("accessors").at(asset.at("animations").at(0).at("samplers").at(0).at("input").get<std::size_t>()).at("count") == 31);

  const json motion = result_of(service, {{"op", "export.gltf"},
                                          {"humanoid", "Little"},
                                          {"motion", json::parse(models_file("wave.motion.json"))},
                                          {"fps", 10},
                                          {"container", "gltf"}});
  CHECK(motion.at("frames") == 41);
  CHECK(json::parse(motion.at("gltf").get<std::string>()).at("animations").at(0).at("name") == "motion");

  json unknown = walk_request("export.gltf");
  unknown["container"] = "obj";
  check_error(error_of(service, unknown), "bad_request", "$.container");
  json mixed = walk_request("export.gltf");
  mixed["motion"] = json::parse(models_file("wave.motion.json"));
  check_error(error_of(service, mixed), "bad_request", "$.from");
}

TEST_CASE("malformed requests get one error code each, with the field", "[protocol]") {
  Service service;
  SECTION("not JSON, or not an object") {
    for (const char* text : {"not json", "{\"op\": ", "[1, 2]", "\"server.info\"", ""}) {
      INFO(text);
      const json reply = call_text(service, text);
      CHECK(reply.at("id").is_null());
      CHECK(reply.at("ok") == false);
      check_error(reply.at("error"), "bad_json");
    }
  }
  SECTION("an unknown field, at any depth") {
    check_error(error_of(service, {{"op", "server.info"}, {"humanoids", 1}}), "bad_request", "$.humanoids");
    check_error(error_of(service, {{"op", "ik.solve"},
                                   {"humanoid", "Little"},
                                   {"chain", "left_arm"},
                                   {"goal", {{"kind", "position"}, {"position", {0, 5, 0}}, {"positon", {0, 5, 0}}}}}),
                "bad_request", "$.goal.positon");
  }
  SECTION("a wrong type") {
    check_error(error_of(service, {{"op", "humanoid.describe"}, {"humanoid", 5}}), "bad_request", "$.humanoid");
    check_error(error_of(service, {{"op", 5}}), "bad_request", "$.op");
    check_error(error_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}, {"root", {0, 0}}}), "bad_request", "$.root");
  }
  SECTION("a number beyond a double") {
    const json reply = call_text(service, R"({"id": 7, "op": "pose.fk", "humanoid": "Little", "root": [0, 1e999, 0]})");
    CHECK(reply.at("id").is_null());  // the request could not be read
    check_error(reply.at("error"), "bad_request", "$.root[1]");
  }
  SECTION("a number out of range") {
    check_error(error_of(service, {{"op", "pose.fk"}, {"humanoid", "Little"}, {"root", {0, 0, 1e300}}}), "bad_request",
                "$.root[2]");
  }
  SECTION("a missing field") {
    check_error(error_of(service, {{"op", "pose.fk"}}), "bad_request", "$.humanoid");
    check_error(error_of(service, {{"id", 1}}), "bad_request", "$.op");
  }
  SECTION("a field given twice") {
    const json reply = call_text(service, R"({"op": "pose.fk", "humanoid": "Little", "euler": {"l_elbow": [0, 0, 0], "l_elbow": [1, 0, 0]}})");
    check_error(reply.at("error"), "bad_request", "$.euler.l_elbow");
    std::string many = R"({"op": "pose.fk", "humanoid": "Little", "euler": {)";
    for (const std::string& joint : little_humanoid()->joint_names()) many.append("\"" + joint + "\": [0, 0, 0], ");
    many.append(R"("r_wrist": [1, 0, 0]}})");  // the 26th member of an object, the 25th name again
    check_error(call_text(service, many).at("error"), "bad_request", "$.euler.r_wrist");
  }
  SECTION("nesting too deep") {
    const json reply = call_text(service, std::string(R"({"op": "server.info", "x": )").append(100, '[').append(100, ']').append("}"));
    std::string deepest = "$.x";  // the 33rd level
    for (int level = 0; level < 31; ++level) deepest.append("[0]");
    check_error(reply.at("error"), "limit_exceeded");
    CHECK(reply.at("error").at("message") == deepest + ": nested deeper than max_request_depth (32)");
  }
  SECTION("an object of more than max_object_members") {
    std::string many = R"({"id": 1, "op": "server.info", "x": {)";
    for (int i = 0; i < 1025; ++i) many.append(i == 0 ? "" : ", ").append("\"m" + std::to_string(i) + "\": 0");
    const json reply = call_text(service, many + "}}");
    CHECK(reply.at("id").is_null());
    check_error(reply.at("error"), "limit_exceeded");
    CHECK(reply.at("error").at("message") == "$.x.m1024: an object of more than max_object_members (1024) members");
  }
  SECTION("more than max_request_values values") {
    ServiceOptions options;
    options.limits.max_request_values = 10;
    Service small(options);
    check_error(call_text(small, R"({"op": "server.info", "x": [1, 2, 3, 4, 5, 6, 7, 8]})").at("error"), "limit_exceeded");
    CHECK(call_text(small, R"({"op": "server.info", "x": [1, 2, 3, 4, 5, 6, 7]})").at("error").at("field") == "$.x");
  }
  SECTION("a NUL byte, which would end the text for the JSON reader") {
    const json reply = call_text(service, std::string(R"({"id": 3, "op": "server.info"})") + '\0' + "rest");
    CHECK(reply.at("id").is_null());
    check_error(reply.at("error"), "bad_json");
  }
  SECTION("text cut short: no id, though one was read") {
    const json reply = call_text(service, R"({"id": 4, "op": "server.info", )");
    CHECK(reply.at("id").is_null());
    check_error(reply.at("error"), "bad_json");
  }
  SECTION("a long name is quoted cut to 64 bytes") {
    const json unknown = call(service, {{"op", std::string(100000, 'o')}});
    CHECK(unknown.at("error").at("message") == "no operation named \"" + std::string(64, 'o') + "...\"");
    const json field = call(service, {{"op", "server.info"}, {std::string(1000, 'f'), 1}});
    CHECK(field.at("error").at("field") == "$[\"" + std::string(64, 'f') + "...\"]");
  }
  SECTION("an unknown operation or humanoid") {
    check_error(error_of(service, {{"op", "pose.ik"}}), "unknown_op");
    check_error(error_of(service, {{"op", "pose.fk"}, {"humanoid", "Big"}}), "not_found", "$.humanoid");
  }
  SECTION("a message over max_message_bytes") {
    ServiceOptions options;
    options.limits.max_message_bytes = 100;
    Service small(options);
    json request = {{"id", "big"}, {"op", "server.info"}, {"padding", std::string(200, ' ')}};
    const json reply = call(small, request);
    CHECK(reply.at("id").is_null());
    check_error(reply.at("error"), "limit_exceeded");
  }
}

TEST_CASE("ids are echoed: strings, numbers, null, and null for none", "[protocol]") {
  Service service;
  for (const json& id : {json("a-1"), json(42), json(-1.5), json(nullptr)}) {
    CHECK(call(service, {{"id", id}, {"op", "humanoid.list"}}).at("id") == id);
    CHECK(call(service, {{"id", id}, {"op", "no.such"}}).at("id") == id);
  }
  const json none = call(service, {{"op", "humanoid.list"}});
  CHECK(none.at("id").is_null());
  CHECK(none.at("ok") == true);
  const json object_id = call(service, {{"id", {{"a", 1}}}, {"op", "humanoid.list"}});
  CHECK(object_id.at("id").is_null());
  check_error(object_id.at("error"), "bad_request", "$.id");
  CHECK(call_text(service, R"({"id": "x", "op": "server.info"})").at("id") == "x");
}

TEST_CASE("replies are one JSON object without a trailing newline", "[protocol]") {
  Service service;
  const std::string reply = service.handle(R"({"id":1,"op":"server.info"})");
  CHECK_THAT(reply, StartsWith(R"({"id":1,"ok":true,"result":{"protocol":1,)"));
  CHECK(reply.back() == '}');
}

TEST_CASE("answers name the operation and the outcome", "[protocol]") {
  Service service;
  const Answer listed = service.answer(R"({"op": "humanoid.list"})");
  CHECK(listed.op == "humanoid.list");
  CHECK(listed.outcome == "ok");
  CHECK(listed.reply == service.handle(R"({"op": "humanoid.list"})"));
  const Answer missing = service.answer(R"({"op": "humanoid.describe", "humanoid": "Big"})");
  CHECK(missing.op == "humanoid.describe");
  CHECK(missing.outcome == "not_found");
  const Answer unknown = service.answer(R"({"op": "made.up"})");
  CHECK(unknown.op.empty());
  CHECK(unknown.outcome == "unknown_op");
  CHECK(service.answer("{").outcome == "bad_json");
  CHECK(service.limits().max_batch == 1024);
}

TEST_CASE("an overloaded reply echoes the id when it can", "[protocol]") {
  Service service;
  const json reply = json::parse(service.overloaded(service.read(R"({"id": "q7", "op": "gait.sample"})"), "busy"));
  CHECK(reply.at("id") == "q7");
  check_error(reply.at("error"), "overloaded");
  CHECK(reply.at("error").at("message") == "busy");
  CHECK(json::parse(service.overloaded(service.read("garbage"))).at("id").is_null());
}

TEST_CASE("a request is read once: its operation and its work decided by what it is, not its spelling", "[protocol]") {
  Service service;
  const Request escaped = service.read(R"({"id": 1, "op": "gait.\u0073tream", "characters": []})");
  CHECK(escaped.op() == "gait.stream");
  CHECK(escaped.may_work_long());
  const Request brief = service.read(R"({"op": "humanoid.describe", "humanoid": "gait.stream"})");
  CHECK(brief.op() == "humanoid.describe");
  CHECK_FALSE(brief.may_work_long());
  for (const char* op : {"gait.sample", "gait.report", "motion.sample", "export.bvh", "export.gltf", "humanoid.load",
                         "stream.update"}) {
    CHECK(service.read(json({{"op", op}}).dump()).may_work_long());
  }
  for (const char* op : {"server.info", "humanoid.list", "humanoid.unload", "pose.fk", "ik.solve", "stream.stop"}) {
    CHECK_FALSE(service.read(json({{"op", op}}).dump()).may_work_long());
  }
  const Request unreadable = service.read("{");
  CHECK(unreadable.op().empty());
  CHECK_FALSE(unreadable.may_work_long());
  const Answer answer = service.answer(service.read(R"({"id": 2, "op": "humanoid.list"})"));
  CHECK(answer.op == "humanoid.list");
  CHECK(json::parse(answer.reply).at("id") == 2);
}

TEST_CASE("unloading leaves holders of the skeleton working", "[protocol]") {
  HumanoidRegistry registry(4);
  CHECK(registry.load("Other", little_humanoid()) == LoadOutcome::loaded);
  CHECK(registry.load("Other", little_humanoid()) == LoadOutcome::name_taken);
  const SharedSkeleton held = registry.find("Little");
  REQUIRE(held);
  CHECK(registry.unload("Little"));
  CHECK_FALSE(registry.unload("Little"));
  CHECK(registry.find("Little") == nullptr);
  CHECK(held->joint_count() == 25);
  REQUIRE(registry.list().size() == 1);
  CHECK(registry.list()[0].name == "Other");
  CHECK(registry.load("A", little_humanoid()) == LoadOutcome::loaded);
  CHECK(registry.load("B", little_humanoid()) == LoadOutcome::loaded);
  CHECK(registry.load("C", little_humanoid()) == LoadOutcome::loaded);
  CHECK(registry.load("D", little_humanoid()) == LoadOutcome::full);
}

TEST_CASE("many threads may call handle at once", "[protocol]") {
  Service service;
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&service, &failures, t] {
      const std::string name = "T" + std::to_string(t);
      for (int i = 0; i < 20; ++i) {
        const std::vector<json> requests = {
            load_copy(name),
            {{"op", "pose.fk"}, {"humanoid", name}, {"euler", {{"l_elbow", {0, 0.1 * i, 0}}}}},
            {{"op", "ik.solve"}, {"humanoid", "Little"}, {"chain", "left_leg"},
             {"goal", {{"kind", "position"}, {"position", {0.4, 1.0 + 0.05 * i, 0.2}}}}},
            {{"op", "humanoid.list"}},
            {{"op", "humanoid.unload"}, {"humanoid", name}},
        };
        for (const json& request : requests) {
          const json reply = json::parse(service.handle(request.dump()));
          if (reply.at("ok") != true) ++failures;
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  CHECK(failures == 0);
  CHECK(result_of(service, {{"op", "server.info"}}).at("humanoids") == json::array({"Little"}));
}

TEST_CASE("gait.report measures a walk against the normal gait, and draws its page when asked", "[protocol]") {
  Service service;
  json request = {{"op", "gait.report"}, {"humanoid", "Little"}, {"gait", {{"step_frequency", 100}}}};
  const json result = result_of(service, request);
  CHECK(result.at("gait").at("step_frequency") == 100.0);
  const json& figures = result.at("figures");
  CHECK(figures.at("cadence").get<double>() == Approx(100.0).epsilon(0.002));
  CHECK(figures.at("knee").at("r").get<double>() > 0.8);
  CHECK(figures.at("left").at("toe_off").get<double>() ==
        Approx(result.at("gait").at("stance_time").get<double>() / result.at("gait").at("cycle_time").get<double>()).margin(0.002));
  CHECK(figures.at("fastest_joint").is_string());
  CHECK_FALSE(result.contains("html"));
  request["html"] = true;
  const std::string page = result_of(service, request).at("html").get<std::string>();
  CHECK(page.rfind("<!doctype html>", 0) == 0);
  CHECK(page.find("<table id=\"figures\">") != std::string::npos);

  check_error(error_of(service, {{"op", "gait.report"}, {"humanoid", "Nobody"}}), "not_found", "$.humanoid");
  check_error(error_of(service, {{"op", "gait.report"}, {"humanoid", "Little"}, {"gait", {{"step_frequency", 300}}}}),
              "bad_request", "$.gait");
  check_error(error_of(service, {{"op", "gait.report"}, {"humanoid", "Little"}, {"html", 1}}), "bad_request", "$.html");
}

TEST_CASE("humanoid.load reads an H-Anim X3D file's text, told by its content, with all four limbs", "[protocol]") {
  std::ifstream file(STRIDER_TEST_DATA_DIR "/hanim/JinLOA1.x3d", std::ios::binary);
  REQUIRE(file);
  const std::string x3d((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  Service service;
  const json loaded = result_of(service, {{"op", "humanoid.load"}, {"name", "Jin"}, {"xml", x3d}});
  CHECK(loaded.at("joints") == 18);
  CHECK(loaded.at("height").get<double>() == Approx((57.43 - 3.64) * 0.0225).margin(1e-12));
  const json description = result_of(service, {{"op", "humanoid.describe"}, {"humanoid", "Jin"}});
  CHECK(description.at("joints")[0].at("name") == "humanoid_root");
  const json& chains = description.at("chains");
  CHECK(chains.size() == 4);
  CHECK(chains.at("left_arm").at("joints") == json::array({"l_shoulder", "l_elbow", "l_radiocarpal"}));
  CHECK(chains.at("right_arm").at("joints") == json::array({"r_shoulder", "r_elbow", "r_radiocarpal"}));
  CHECK(chains.at("left_leg").at("joints") == json::array({"l_hip", "l_knee", "l_talocrural"}));
  CHECK(chains.at("right_leg").at("joints") == json::array({"r_hip", "r_knee", "r_talocrural"}));
  CHECK(description.at("feet").at("left").at("ankle") == "l_talocrural");

  const json broken = error_of(service, {{"op", "humanoid.load"}, {"name", "Broken"},
                                         {"xml", "<X3D><Scene><HAnimHumanoid>\n<HAnimJoint USE=\"x\"/>"
                                                 "</HAnimHumanoid></Scene></X3D>"}});
  check_error(broken, "bad_request", "$.xml");
  CHECK(broken.at("message") == "xml:2: <HAnimJoint USE=\"x\">: USE of \"x\", which no DEF before it defines");
  const json neither = error_of(service, {{"op", "humanoid.load"}, {"name", "Neither"}, {"xml", "<Skeleton/>"}});
  check_error(neither, "bad_request", "$.xml");
  CHECK(neither.at("message") == "xml: neither a strider humanoid (<Humanoid>), an H-Anim X3D file (<X3D>/<HAnimHumanoid>) "
                                 "nor BVH (HIERARCHY)");
  const json bvh_as_xml = error_of(service, {{"op", "humanoid.load"}, {"name", "Capture"}, {"xml", "HIERARCHY\nROOT Hips"}});
  check_error(bvh_as_xml, "bad_request", "$.xml");
  CHECK(bvh_as_xml.at("message") == "BVH text goes in \"bvh\", which loads its frames as a clip too");
}

std::string test_data_file(const std::string& name) {
  std::ifstream file(std::string(STRIDER_TEST_DATA_DIR) + "/" + name, std::ios::binary);
  REQUIRE(file);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

json load_cmu_walk(Service& service) {
  return result_of(service, {{"op", "humanoid.load"}, {"name", "CMU"}, {"bvh", test_data_file("cmu_07_04_walk.bvh")},
                             {"first_frame", 1}});
}

TEST_CASE("humanoid.load of a BVH capture loads its hierarchy as a humanoid and its frames as a clip", "[protocol][clip]") {
  Service service;
  const json loaded = load_cmu_walk(service);
  CHECK(loaded.at("joints") == 31);
  // Frame 0, CMU's standing reference pose, is dropped: 449 frames at 120 Hz.
  CHECK(loaded.at("clip").at("frames") == 449);
  CHECK(loaded.at("clip").at("frame_time").get<double>() == Approx(0.0083333));
  CHECK(loaded.at("clip").at("duration").get<double>() == Approx(448 * 0.0083333));
  const json chains = result_of(service, {{"op", "humanoid.describe"}, {"humanoid", "CMU"}}).at("chains");
  CHECK(chains.at("left_leg").at("joints") == json::array({"l_hip", "l_knee", "l_ankle"}));

  json out_of_range = {{"op", "humanoid.load"}, {"name", "CMU2"}, {"bvh", test_data_file("cmu_07_04_walk.bvh")},
                       {"first_frame", 450}};
  check_error(error_of(service, out_of_range), "bad_request", "$.first_frame");
  check_error(error_of(service, {{"op", "humanoid.load"}, {"name", "Bad"}, {"bvh", "HIERARCHY\nROOT Hips\n{"}}),
              "bad_request", "$.bvh");
  check_error(error_of(service, {{"op", "humanoid.load"}, {"name", "Two"}, {"bvh", "HIERARCHY"}, {"xml", "<Humanoid/>"}}),
              "bad_request", "$.bvh");
  json xml_with_frame = load_copy("Copy");
  xml_with_frame["first_frame"] = 1;
  check_error(error_of(service, xml_with_frame), "bad_request", "$.first_frame");
}

TEST_CASE("motion.sample plays a clip at its frame times, looped on forward, and retargeted onto another humanoid",
          "[protocol][clip]") {
  Service service;
  load_cmu_walk(service);
  const double frame_time = 0.0083333;
  const json own = result_of(service, {{"op", "motion.sample"}, {"humanoid", "CMU"}, {"clip", "CMU"}, {"fps", 120}, {"to", 0.5}});
  CHECK(own.at("frames").size() == 61);
  CHECK(own.at("duration").get<double>() == Approx(448 * frame_time));

  // Looped, the second loop's first frame is the first frame moved on by the loop's travel.
  const double duration = own.at("duration").get<double>();
  json looped_request = {{"op", "motion.sample"}, {"humanoid", "CMU"}, {"clip", "CMU"}, {"fps", 1.0 / duration},
                         {"from", 0.0}, {"to", duration * 1.0000001}, {"loop", true}};
  const json looped = result_of(service, looped_request).at("frames");
  REQUIRE(looped.size() == 2);
  json clamped_request = looped_request;
  clamped_request.erase("loop");
  clamped_request["to"] = 3 * duration;
  clamped_request["fps"] = 1.0 / (1.5 * duration);
  const json clamped = result_of(service, clamped_request).at("frames");
  REQUIRE(clamped.size() == 3);
  CHECK(clamped[2].at("root") == clamped[1].at("root"));  // past the end, the last frame
  const json first = result_of(service, {{"op", "motion.sample"}, {"humanoid", "CMU"}, {"clip", "CMU"}, {"fps", 10},
                                         {"to", 0.0}}).at("frames")[0];
  const json last = result_of(service, {{"op", "motion.sample"}, {"humanoid", "CMU"}, {"clip", "CMU"}, {"fps", 10},
                                        {"from", duration}, {"to", duration}}).at("frames")[0];
  for (int axis : {0, 2}) {
    const double travel = last.at("root")[axis].get<double>() - first.at("root")[axis].get<double>();
    CHECK(looped[1].at("root")[axis].get<double>() == Approx(first.at("root")[axis].get<double>() + travel).margin(1e-6));
  }
  CHECK(looped[1].at("rotations")[3] == first.at("rotations")[3]);

  // Onto the Little: its joints, its feet on the ground throughout.
  const json little = result_of(service, {{"op", "motion.sample"}, {"humanoid", "Little"}, {"clip", "CMU"}, {"fps", 30},
                                          {"positions", true}});
  CHECK(little.at("joints").size() == 25);
  double lowest = 1e9;
  for (const json& frame : little.at("frames")) {
    for (const json& position : frame.at("positions")) lowest = std::min(lowest, position[1].get<double>());
  }
  CHECK(std::abs(lowest) < 0.03 * little_humanoid()->body_height());

  check_error(error_of(service, {{"op", "motion.sample"}, {"humanoid", "Little"}, {"clip", "Little"}, {"fps", 30}}),
              "not_found", "$.clip");
  check_error(error_of(service, {{"op", "motion.sample"}, {"humanoid", "Little"}, {"clip", "Nobody"}, {"fps", 30}}),
              "not_found", "$.clip");
  check_error(error_of(service, {{"op", "motion.sample"}, {"humanoid", "Little"}, {"clip", "CMU"}, {"fps", 30},
                                 {"from", 1.0}, {"to", 0.5}}),
              "bad_request", "$.to");
  check_error(error_of(service, {{"op", "motion.sample"}, {"humanoid", "Little"}, {"loop", true}, {"fps", 30},
                                 {"motion", json::object()}}),
              "bad_request", "$.loop");
}
