#include "strider/motion/hanim_x3d.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/foot.h"
#include "strider/motion/gait_analysis.h"
#include "strider/motion/hanim_names.h"
#include "strider/motion/humanoid_file.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"
#include "strider/motion/skeleton.h"
#include "strider/motion/walk.h"

using namespace strider::motion;
using Catch::Matchers::StartsWith;

namespace {

constexpr double pi = std::numbers::pi;
const std::string box_man_path = STRIDER_TEST_DATA_DIR "/hanim/BoxMan.x3d";
const std::string jin_path = STRIDER_TEST_DATA_DIR "/hanim/JinLOA1.x3d";

RawHumanoid read_file(const std::string& path) {
  auto raw = read_hanim_x3d_file(path, FileFrame::hanim());
  INFO((raw ? std::string() : raw.error().message));
  REQUIRE(raw.ok());
  return std::move(raw).value();
}

SharedSkeleton skeleton_of(const RawHumanoid& raw) {
  auto skeleton = Skeleton::build(raw);
  INFO((skeleton ? std::string() : skeleton.error().message));
  REQUIRE(skeleton.ok());
  return std::make_shared<const Skeleton>(std::move(skeleton).value());
}

SharedSkeleton box_man() { return skeleton_of(read_file(box_man_path)); }
SharedSkeleton jin() { return skeleton_of(read_file(jin_path)); }

std::string joint_name(const Skeleton& skeleton, int joint) {
  return skeleton.joint_names()[static_cast<std::size_t>(joint)];
}

glm::dvec3 rest(const Skeleton& skeleton, std::string_view name) {
  const auto joint = skeleton.find_joint(name);
  REQUIRE(joint.has_value());
  return skeleton.rest_centres()[static_cast<std::size_t>(*joint)];
}

// An X3D scene around `humanoid`, whose first line is line 4 of the text.
std::string scene(const std::string& humanoid) {
  return "<?xml version=\"1.0\"?>\n<X3D>\n<Scene>\n" + humanoid + "</Scene>\n</X3D>\n";
}

// A humanoid of a root, a knee and an ankle, the knee's element holding `knee`'s extra attributes.
std::string three_joints(const std::string& knee = "") {
  return "<HAnimHumanoid name=\"T\">\n"
         "<HAnimJoint DEF=\"root\" name=\"humanoid_root\" center=\"0 1 0\" containerField=\"skeleton\">\n"
         "<HAnimJoint DEF=\"knee\" name=\"l_knee\" center=\"0.1 0.5 0\"" + knee + ">\n"
         "<HAnimJoint DEF=\"ankle\" name=\"l_ankle\" center=\"0.1 0.1 0\"/>\n"
         "</HAnimJoint>\n"
         "</HAnimJoint>\n"
         "</HAnimHumanoid>\n";
}

ModelError read_error(const std::string& text, ModelErrorKind kind) {
  auto raw = read_hanim_x3d(text, "test.x3d", FileFrame::hanim());
  REQUIRE_FALSE(raw.ok());
  CHECK(raw.error().kind == kind);
  return raw.error();
}

RawHumanoid read_text(const std::string& text, const FileFrame& frame = FileFrame::hanim()) {
  auto raw = read_hanim_x3d(text, "test.x3d", frame);
  INFO((raw ? std::string() : raw.error().message));
  REQUIRE(raw.ok());
  return std::move(raw).value();
}

double uniform(std::mt19937_64& random, double lower, double upper) {
  return std::uniform_real_distribution<double>(lower, upper)(random);
}

glm::dquat random_rotation(std::mt19937_64& random) {
  return rotation_from_euler({uniform(random, -pi, pi), uniform(random, -pi / 2, pi / 2), uniform(random, -pi, pi)});
}

WorldPose world_of(const Skeleton& skeleton, const Pose& pose) {
  WorldPose world(skeleton);
  forward_kinematics(skeleton, pose, world);
  return world;
}

bool has_note(const RawHumanoid& raw, const std::string& note) {
  return std::find(raw.notes.begin(), raw.notes.end(), note) != raw.notes.end();
}

constexpr Limb all_limbs[] = {Limb::left_arm, Limb::right_arm, Limb::left_leg, Limb::right_leg};

}  // namespace

TEST_CASE("BoxMan loads with its H-Anim 2001 names as the file spells them", "[hanim]") {
  const RawHumanoid raw = read_file(box_man_path);
  const SharedSkeleton skeleton = skeleton_of(raw);
  CHECK(skeleton->name() == "Humanoid");
  CHECK(skeleton->author() == "James Smith");
  CHECK(skeleton->joint_count() == 17);
  CHECK(skeleton->segments().size() == 17);
  CHECK(joint_name(*skeleton, 0) == "humanoid_root");
  CHECK(skeleton->find_joint("l_ankle").has_value());
  CHECK(skeleton->find_joint("l_midtarsal").has_value());
  CHECK(rest(*skeleton, "l_midtarsal") == glm::dvec3(0.1079, 0.0317, 0.0670));
  // The five sites on segments, each on its segment's joint; the viewpoints' site is left out.
  REQUIRE(skeleton->sites().size() == 5);
  for (const Site& site : skeleton->sites()) {
    INFO(site.name);
    const std::string joint = joint_name(*skeleton, site.joint);
    if (site.name == "l_middistal_tip") CHECK(joint == "l_midtarsal");
    if (site.name == "skull_tip") CHECK(joint == "skullbase");
    if (site.name == "r_hand_tip") CHECK(joint == "r_wrist");
  }
  CHECK(skeleton->sites()[0].rest_centre == glm::dvec3(0.095, 0.0005, 0.1924));
  CHECK(skeleton->body_height() == Approx(1.7771 - 0.0005).margin(1e-12));
}

TEST_CASE("JinLOA1 loads with its H-Anim 2.0 names, its humanoid's scale applied", "[hanim]") {
  const SharedSkeleton skeleton = jin();
  CHECK(skeleton->name() == "JinLOA1");
  CHECK(skeleton->author() == "Jin Hoon Lee and Min Joo Lee");  // the head's creator: no info field
  CHECK(skeleton->joint_count() == 18);
  CHECK(skeleton->segments().size() == 18);
  CHECK(skeleton->sites().empty());
  CHECK(joint_name(*skeleton, 0) == "humanoid_root");
  CHECK(std::abs(rest(*skeleton, "skullbase").y - 57.43 * 0.0225) <= 1e-9);
  CHECK(std::abs(rest(*skeleton, "l_radiocarpal").x - 7.808 * 0.0225) <= 1e-9);
  CHECK(skeleton->body_height() == Approx((57.43 - 3.64) * 0.0225).margin(1e-12));
  // The humanoid's joints list names every joint again by USE: references, not joints.
  CHECK(skeleton->find_joint("l_talocrural").has_value());
}

TEST_CASE("what the reader leaves out is noted, each kind once", "[hanim]") {
  const RawHumanoid box = read_file(box_man_path);
  for (const char* note : {"ignored 22 Shape nodes (geometry)", "ignored 1 Group node (the humanoid's skin)",
                           "ignored 1 Coordinate node (the humanoid's skin)", "ignored 1 HAnimSite node (viewpoints)",
                           "ignored 18 ROUTE statements (routes)", "ignored 1 Script node (scripts)",
                           "ignored 1 ExternProtoDeclare statement (prototypes)",
                           "ignored 1 ProtoInstance node (prototypes)", "ignored 1 WorldInfo node (not part of the humanoid)"}) {
    INFO(note);
    CHECK(has_note(box, box_man_path + ": " + note));
  }
  CHECK(box.notes.size() == 10);  // and the Background
  const RawHumanoid jin_raw = read_file(jin_path);
  CHECK(has_note(jin_raw, jin_path + ": ignored 18 Shape nodes (geometry)"));
  CHECK(has_note(jin_raw, jin_path + ": ignored 1 MetadataSet node (metadata)"));
  CHECK(has_note(jin_raw, jin_path + ": ignored 1 Viewpoint node (viewpoints)"));
  // The notes are part of the raw humanoid, and compare with it.
  RawHumanoid without_notes = jin_raw;
  without_notes.notes.clear();
  CHECK_FALSE(without_notes == jin_raw);
  CHECK(read_file(jin_path) == jin_raw);
}

TEST_CASE("all four limbs of both files solve FK-made position goals to 1e-9 of body height", "[hanim]") {
  std::mt19937_64 random(19774);
  for (const SharedSkeleton& skeleton : {box_man(), jin()}) {
    const double tolerance = 1e-9 * skeleton->body_height();
    for (Limb limb : all_limbs) {
      auto built = LimbChain::build(skeleton, limb);
      INFO(skeleton->name() << " limb " << static_cast<int>(limb) << ": " << (built ? "" : built.error()));
      REQUIRE(built.ok());
      const LimbChain& chain = built.value();
      int failures = 0;
      for (int trial = 0; trial < 2000; ++trial) {
        // Neither file limits a joint: any rotation is in limits, and the hinge turns about its axis.
        Pose target(*skeleton);
        target.root_translation = {uniform(random, -1, 1), uniform(random, -1, 1), uniform(random, -1, 1)};
        for (glm::dquat& rotation : target.local_rotations) rotation = random_rotation(random);
        target.local_rotations[chain.middle_joint()] = glm::angleAxis(uniform(random, -pi, pi), chain.hinge_axis());
        LimbGoal goal;
        goal.position = world_of(*skeleton, target).positions[chain.end_joint()];
        Pose pose = target;
        pose.local_rotations[chain.root_joint()] = glm::dquat(1, 0, 0, 0);
        pose.local_rotations[chain.middle_joint()] = glm::dquat(1, 0, 0, 0);
        const LimbSolution solution = chain.solve(goal, LimbOptions{}, pose);
        const double miss = glm::length(world_of(*skeleton, pose).positions[chain.end_joint()] - goal.position);
        if (!(solution.reached && miss <= tolerance)) ++failures;
      }
      CHECK(failures == 0);
    }
  }
}

namespace {

// The default walk (110 steps/min) of each file, measured as the walk tests measure the Little's.
GaitAnalysis default_walk_analysis(const SharedSkeleton& skeleton, ResolvedGait& gait) {
  auto resolved = resolve_gait(GaitParameters{}, skeleton->body_height());
  REQUIRE(resolved.ok());
  gait = resolved.value();
  auto walk = Walk::build(skeleton, gait);
  INFO(skeleton->name() << ": " << (walk ? "" : walk.error()));
  REQUIRE(walk.ok());
  Pose pose(*skeleton);
  walk.value().sample(0.5, pose);
  auto analysis = analyse_walk(walk.value());
  REQUIRE(analysis.ok());
  return std::move(analysis).value();
}

}  // namespace

TEST_CASE("a walk builds on both files, with the cadence, feet and pelvis it was asked for", "[hanim]") {
  for (const SharedSkeleton& skeleton : {box_man(), jin()}) {
    ResolvedGait gait;
    const GaitAnalysis analysis = default_walk_analysis(skeleton, gait);
    INFO(skeleton->name());
    for (const FootEvents& events : analysis.events) {
      CHECK(events.toe_off == Approx(gait.stance_time / gait.cycle_time).margin(0.002));
    }
    CHECK(analysis.foot_pitch_at_contact >= 10.0);
    CHECK(analysis.pelvis_vertical >= 0.02);
    CHECK(analysis.pelvis_vertical <= 0.04);
    CHECK(analysis.step_width == Approx(default_step_width_fraction).margin(0.002));
    CHECK(analysis.knee_swing_peak == Approx(58.0).margin(2.0));
    CHECK(analysis.cadence == Approx(gait.step_frequency).epsilon(0.005));
  }
}

namespace {

RawJoint* raw_joint_named(RawJoint& joint, std::string_view name) {
  if (joint.name == name) return &joint;
  for (RawJoint& child : joint.children) {
    if (RawJoint* found = raw_joint_named(child, name)) return found;
  }
  return nullptr;
}

Walk default_walk(const SharedSkeleton& skeleton) {
  auto walk = Walk::build(skeleton, resolve_gait(GaitParameters{}, skeleton->body_height()).value());
  INFO(skeleton->name() << ": " << (walk ? "" : walk.error()));
  REQUIRE(walk.ok());
  return std::move(walk).value();
}

GaitAnalysis analysis_of(const Walk& walk, double fps = 1200.0) {
  auto analysis = analyse_walk(walk, 0.0, fps);
  REQUIRE(analysis.ok());
  return std::move(analysis).value();
}

// At the left foot's toe-off, the hip's distance from where that foot's ball was planted, over the
// most the leg reaches with its foot on its ball: its longest reach and the ankle-to-ball distance.
// Beyond 1 the foot cannot stay where it was planted.
double toe_off_reach(const Walk& walk) {
  const Skeleton& skeleton = walk.skeleton();
  const LimbChain leg = LimbChain::build(walk.shared_skeleton(), Limb::left_leg).value();
  const ResolvedGait& gait = walk.gait();
  Pose pose(skeleton);
  WorldPose world(skeleton);
  walk.sample(gait.cycle_time + 0.3 * gait.stance_time, pose);  // the foot flat
  forward_kinematics(skeleton, pose, world);
  const glm::dvec3 ball = contact_points(walk.foot(0), world).ball;
  walk.sample(gait.cycle_time + gait.stance_time, pose);
  forward_kinematics(skeleton, pose, world);
  return glm::length(world.positions[leg.root_joint()] - ball) / (leg.max_reach() + glm::length(walk.foot(0).ball));
}

// How far, as a fraction of body height, a contact point the walk reports down moves while down.
double contact_slide(const Walk& walk) {
  const Skeleton& skeleton = walk.skeleton();
  Pose pose(skeleton);
  WorldPose world(skeleton);
  glm::dvec3 planted[2][2]{};
  bool was_down[2][2]{};
  double furthest = 0.0;
  for (int frame = 0; frame <= 2000; ++frame) {
    FootContacts contacts;
    walk.sample(2.0 * walk.gait().cycle_time * frame / 2000.0, pose, contacts);
    forward_kinematics(skeleton, pose, world);
    for (int side = 0; side < 2; ++side) {
      const ContactPoints points = contact_points(walk.foot(side), world);
      const bool down[2] = {contacts[side].heel, contacts[side].ball};
      const glm::dvec3 at[2] = {points.heel, points.ball};
      for (int point = 0; point < 2; ++point) {
        if (down[point] && !was_down[side][point]) planted[side][point] = at[point];
        if (down[point]) furthest = std::max(furthest, glm::length(at[point] - planted[side][point]));
        was_down[side][point] = down[point];
      }
    }
  }
  return furthest / skeleton.body_height();
}

}  // namespace

// Both files walk the walk tests' human walk: knees without limits (their rest bends of 2.5 and 1.2
// degrees below straight_rest_bend, so hinged about the lateral axis, flexing back), bending one way
// and without a flip; BoxMan's ball toward its toe tips, JinLOA1's stub of a forefoot a human's.
TEST_CASE("the default walks of both files have a human walk's knee, hip, ankle, events and pelvis", "[hanim]") {
  for (const SharedSkeleton& skeleton : {skeleton_of(read_file(box_man_path)), skeleton_of(read_file(jin_path))}) {
    const Walk walk = default_walk(skeleton);
    const GaitAnalysis analysis = analysis_of(walk);
    INFO(walk.skeleton().name());
    for (Limb leg : {Limb::left_leg, Limb::right_leg}) {
      CHECK(LimbChain::build(walk.shared_skeleton(), leg).value().hinge_axis().x > 0.999);
    }
    CHECK(toe_off_reach(walk) < 0.97);
    CHECK(contact_slide(walk) < 0.0005);
    CHECK(analysis.knee.r >= 0.9);
    CHECK(analysis.knee.rms <= 8.0);
    CHECK(analysis.hip.r >= 0.85);
    CHECK(analysis.ankle.r >= 0.85);
    for (const FootEvents& events : analysis.events) {
      CHECK(events.heel_off >= 0.25);
      CHECK(events.heel_off <= 0.40);
    }
    CHECK(analysis.knee_at_contact < 5.0);
    CHECK(analysis.pelvis_vertical >= 0.02);
    CHECK(analysis.pelvis_vertical <= 0.04);
    CHECK(analysis.peak_joint_speed <= 600.0);  // degrees/s
    CHECK(analysis.knee_swing_peak == Approx(58.0).margin(2.0));
    CHECK(analysis.knee_swing_peak_phase == Approx(0.74).margin(0.03));
  }
}

// JinLOA1's own forefoot is a stub, its ball (the l_metatarsophalangeal joint) 3.3 cm ahead of the
// ankle, 2.7% of its height, and 0.7 cm below it: at the left toe-off the hip would be 1.080 times as
// far from the planted ball as the leg and foot reach, so the trailing foot would slide by 4.4% of
// body height with the knee straight (knee r 0.265). Taken as a human's (foot.h), the ball lies 8%
// of the height ahead of the ankle and 4% below, and the ratio is 0.958.
TEST_CASE("a stub of a forefoot is taken as a human's, and the walk rolls over it", "[hanim]") {
  const SharedSkeleton jin = skeleton_of(read_file(jin_path));
  const double height = jin->body_height();
  for (FootSide side : {FootSide::left, FootSide::right}) {
    const FootPoints foot = foot_points(*jin, side).value();
    CHECK(std::hypot(foot.ball.x, foot.ball.z) == Approx(human_forefoot * height));
    CHECK(foot.ball.y == Approx(-human_ankle_height * height));
    CHECK_FALSE(foot.ball_site.has_value());
  }
  CHECK(toe_off_reach(default_walk(jin)) < 0.97);
  // BoxMan's mid-foot joint is a stub too, but its toe-tip site places the ball, 8.6% ahead.
  const SharedSkeleton box_man = skeleton_of(read_file(box_man_path));
  CHECK(foot_points(*box_man, FootSide::left).value().ball.z / box_man->body_height() == Approx(0.0861).margin(1e-4));
}

TEST_CASE("the humanoid's translation, rotation, scale and centre, and enclosing Transforms, place the skeleton", "[hanim]") {
  const std::string humanoid =
      "<Transform translation=\"10 0 0\">\n"
      "<HAnimHumanoid name=\"T\" translation=\"0 0 1\" rotation=\"0 1 0 3.141592653589793\" scale=\"2 2 2\" "
      "center=\"0 1 0\">\n"
      "<HAnimJoint name=\"humanoid_root\" center=\"1 1 0\" llimit=\"-0.1 -0.2 -0.3\" ulimit=\"0.4 0.5 0.6\">\n"
      "<HAnimSegment name=\"pelvis\" mass=\"12.5\"><HAnimSite name=\"tip\" translation=\"1 2 0\"/></HAnimSegment>\n"
      "</HAnimJoint>\n"
      "</HAnimHumanoid>\n"
      "</Transform>\n";
  const RawHumanoid raw = read_text(scene(humanoid));
  REQUIRE(raw.roots.size() == 1);
  const RawJoint& root = raw.roots[0];
  // p -> T + C + R S (p - C): (1 1 0) -> (10 0 1) + (0 1 0) + R (2 0 0) = (8 1 1).
  CHECK(glm::length(root.centre - glm::dvec3(8, 1, 1)) < 1e-12);
  CHECK(glm::length(raw.centre - glm::dvec3(10, 1, 1)) < 1e-12);
  CHECK(glm::length(root.sites[0].centre - glm::dvec3(8, 3, 1)) < 1e-12);
  CHECK(root.segments[0].mass == 12.5);
  // A half turn about y reverses x and z: their ranges are negated and swapped; y's stays.
  CHECK(root.limits[Axis::x] == AngleRange{-0.4, 0.1});
  CHECK(root.limits[Axis::y] == AngleRange{-0.2, 0.5});
  CHECK(root.limits[Axis::z] == AngleRange{-0.6, 0.3});
}

TEST_CASE("limits map through a whole signed-axis limitOrientation, and the file frame", "[hanim]") {
  // A quarter turn about z takes the limit frame's x to the joint's y and its y to -x.
  RawHumanoid raw = read_text(scene(three_joints(" llimit=\"-0.1 -0.2 -0.3\" ulimit=\"0.4 0.5 0.6\" "
                                                 "limitOrientation=\"0 0 1 1.5707963267948966\"")));
  const JointLimits& knee = raw.roots[0].children[0].limits;
  CHECK(knee[Axis::y] == AngleRange{-0.1, 0.4});
  CHECK(knee[Axis::x] == AngleRange{-0.5, 0.2});
  CHECK(knee[Axis::z] == AngleRange{-0.3, 0.6});
  // In single precision, as X3D writes rotations.
  raw = read_text(scene(three_joints(" llimit=\"-0.1 -0.2 -0.3\" ulimit=\"0.4 0.5 0.6\" "
                                     "limitOrientation=\"0 0 1 1.5707964\"")));
  CHECK(raw.roots[0].children[0].limits[Axis::y] == AngleRange{-0.1, 0.4});
  // A file whose up is -z and forward +x (the Little's frame) maps the axes as FileFrame does: its x
  // is forward, its y the humanoid's right and its z down.
  raw = read_text(scene(three_joints(" llimit=\"-0.1 -0.2 -0.3\" ulimit=\"0.4 0.5 0.6\"")), FileFrame::little());
  const RawJoint& turned = raw.roots[0].children[0];
  CHECK(turned.centre == glm::dvec3(-0.5, 0.0, 0.1));
  CHECK(turned.limits[Axis::z] == AngleRange{-0.1, 0.4});
  CHECK(turned.limits[Axis::x] == AngleRange{-0.5, 0.2});
  CHECK(turned.limits[Axis::y] == AngleRange{-0.6, 0.3});
}

TEST_CASE("a limitOrientation that is not a whole signed-axis permutation is refused", "[hanim]") {
  const auto error = read_error(scene(three_joints(" llimit=\"0 0 0\" ulimit=\"1 1 1\" limitOrientation=\"0 0 1 0.5\"")),
                                ModelErrorKind::bad_limit);
  CHECK(error.message ==
        "test.x3d:6: <HAnimJoint name=\"l_knee\">: limitOrientation: the limit frame's x axis does not lie along an "
        "axis of the humanoid frame, so its limits are not ranges about the joint's axes; only whole signed-axis "
        "permutations are taken");
  // A free joint's limit frame does not matter.
  CHECK_FALSE(read_text(scene(three_joints(" limitOrientation=\"0 0 1 0.5\""))).roots[0].children[0].limits.any());
}

TEST_CASE("a joint's rotation, translation and scale are a pose, left out with a note", "[hanim]") {
  const RawHumanoid raw = read_text(scene(three_joints(" rotation=\"1 0 0 0.3\" translation=\"0 0 0\"")));
  CHECK(raw.roots[0].children[0].centre == glm::dvec3(0.1, 0.5, 0.0));
  CHECK(raw.roots[0].children[0].children[0].centre == glm::dvec3(0.1, 0.1, 0.0));
  CHECK(raw.notes == std::vector<std::string>{"test.x3d: ignored the rotation, translation and scale of 1 HAnimJoint "
                                              "node: a pose; the skeleton is read in its default pose"});
}

TEST_CASE("the humanoid may be the document, or sit anywhere in the scene's groups", "[hanim]") {
  CHECK(read_text(three_joints()).roots.size() == 1);
  const RawHumanoid raw = read_text(scene("<Group><Switch><Transform>\n" + three_joints() + "</Transform></Switch></Group>\n"));
  CHECK(raw.name == "T");
  CHECK(raw.notes.empty());
  CHECK(Skeleton::build(raw).ok());
}

TEST_CASE("USE in the humanoid's lists is a reference; a USE of an undefined DEF is refused", "[hanim]") {
  const std::string lists = "<HAnimJoint USE=\"knee\" containerField=\"joints\"/>\n"
                            "<HAnimJoint USE=\"root\" containerField=\"joints\"/>\n";
  std::string humanoid = three_joints();
  humanoid.insert(humanoid.rfind("</HAnimHumanoid>"), lists);
  const auto skeleton = Skeleton::build(read_text(scene(humanoid)));
  REQUIRE(skeleton.ok());
  CHECK(skeleton.value().joint_count() == 3);

  humanoid = three_joints();
  humanoid.insert(humanoid.rfind("</HAnimHumanoid>"), "<HAnimJoint USE=\"hip\" containerField=\"joints\"/>\n");
  auto error = read_error(scene(humanoid), ModelErrorKind::bad_structure);
  CHECK(error.message == "test.x3d:10: <HAnimJoint USE=\"hip\">: USE of \"hip\", which no DEF before it defines");

  humanoid = "<Shape DEF=\"ball\"/>\n" + three_joints();
  humanoid.insert(humanoid.rfind("</HAnimHumanoid>"), "<HAnimJoint USE=\"ball\" containerField=\"joints\"/>\n");
  error = read_error(scene(humanoid), ModelErrorKind::bad_structure);
  CHECK(error.message == "test.x3d:11: <HAnimJoint USE=\"ball\">: USE of \"ball\", which is <Shape DEF=\"ball\"> at line 4");
}

TEST_CASE("a USE of a joint inside the skeleton is a structure error", "[hanim]") {
  std::string humanoid = three_joints();
  humanoid.insert(humanoid.find("</HAnimJoint>\n</HAnimJoint>"), "<HAnimJoint USE=\"root\"/>\n");
  const auto error = read_error(scene(humanoid), ModelErrorKind::bad_structure);
  CHECK(error.message == "test.x3d:8: <HAnimJoint USE=\"root\">: a second place in the skeleton for "
                         "<HAnimJoint name=\"humanoid_root\"> of line 5: a joint, segment or site has one");
}

TEST_CASE("a file holds one humanoid", "[hanim]") {
  auto error = read_error(scene(three_joints() + three_joints()), ModelErrorKind::bad_structure);
  CHECK(error.message == "test.x3d:11: <HAnimHumanoid name=\"T\">: a second humanoid (the first at line 4); a file holds one");
  error = read_error(scene("<Shape/>\n"), ModelErrorKind::missing_attribute);
  CHECK(error.message == "test.x3d: no <HAnimHumanoid> in the scene");
  // A USE of the humanoid, as BoxMan's Script holds, is no second humanoid.
  std::string humanoid = three_joints();
  humanoid.replace(humanoid.find("name=\"T\""), 8, "DEF=\"h\" name=\"T\"");
  CHECK(read_text(scene(humanoid + "<Group><HAnimHumanoid USE=\"h\"/></Group>\n")).name == "T");
}

TEST_CASE("malformed X3D is refused with its file and line", "[hanim]") {
  auto error = read_error("<X3D>\n<Scene>\n<HAnimHumanoid>\n</Scene>\n</X3D>\n", ModelErrorKind::malformed_xml);
  CHECK_THAT(error.message, StartsWith("test.x3d:3: malformed XML: "));
  error = read_error("<Humanoid/>\n", ModelErrorKind::unknown_element);
  CHECK(error.message == "test.x3d:1: <Humanoid>: the top-level element must be <X3D> or <HAnimHumanoid>");
  error = read_error("<X3D>\n<head/>\n</X3D>\n", ModelErrorKind::missing_attribute);
  CHECK(error.message == "test.x3d:1: <X3D>: no <Scene>");
}

TEST_CASE("a bad number, a wrong count and a bad scale are refused with their line", "[hanim]") {
  std::string humanoid = three_joints();
  humanoid.replace(humanoid.find("0.1 0.5 0"), 9, "0.1 half 0");
  auto error = read_error(scene(humanoid), ModelErrorKind::bad_number);
  CHECK(error.message == "test.x3d:6: <HAnimJoint name=\"l_knee\">: center: \"half\" is not a number");
  humanoid = three_joints();
  humanoid.replace(humanoid.find("0.1 0.5 0"), 9, "0.1, 0.5");
  error = read_error(scene(humanoid), ModelErrorKind::bad_number);
  CHECK(error.message == "test.x3d:6: <HAnimJoint name=\"l_knee\">: center: expected 3 numbers, got 2 in \"0.1, 0.5\"");
  error = read_error(scene(three_joints(" llimit=\"0 x 0\" ulimit=\"1 1 1\"")), ModelErrorKind::bad_number);
  CHECK(error.message == "test.x3d:6: <HAnimJoint name=\"l_knee\">: llimit: \"x\" is not a number");
  error = read_error(scene(three_joints(" llimit=\"0 0\" ulimit=\"1 1 1\"")), ModelErrorKind::bad_number);
  CHECK(error.message == "test.x3d:6: <HAnimJoint name=\"l_knee\">: llimit: expected 3 numbers, got 2 in \"0 0\"");
  error = read_error(scene(three_joints(" ulimit=\"1 1 1\"")), ModelErrorKind::bad_number);
  CHECK(error.message == "test.x3d:6: <HAnimJoint name=\"l_knee\">: llimit: expected 3 numbers, got 0 in \"\"");
  error = read_error(scene(three_joints(" llimit=\"0 2 0\" ulimit=\"1 1 1\"")), ModelErrorKind::bad_limit);
  CHECK(error.message == "test.x3d:6: <HAnimJoint name=\"l_knee\">: llimit/ulimit y: lower limit 2 is above upper limit 1");
  error = read_error(scene(three_joints(" rotation=\"0 0 1 1e999\"")), ModelErrorKind::bad_number);
  CHECK(error.message == "test.x3d:6: <HAnimJoint name=\"l_knee\">: rotation: \"1e999\" is not finite");
  humanoid = three_joints();
  humanoid.replace(humanoid.find("name=\"T\""), 8, "name=\"T\" scale=\"1 -1 1\"");
  error = read_error(scene(humanoid), ModelErrorKind::bad_value);
  CHECK(error.message ==
        "test.x3d:4: <HAnimHumanoid name=\"T\">: scale: -1 is not positive (a humanoid cannot be mirrored or flattened)");
}

TEST_CASE("a joint placed beyond 1e9 model units is refused, naming the joint", "[hanim]") {
  std::string humanoid = three_joints();
  humanoid.replace(humanoid.find("0.1 0.1 0"), 9, "0.1 -1e308 0");
  auto skeleton = Skeleton::build(read_text(scene(humanoid)));
  REQUIRE_FALSE(skeleton.ok());
  CHECK(skeleton.error().kind == ModelErrorKind::bad_value);
  CHECK(skeleton.error().message == "test.x3d:7: <Joint name=\"l_ankle\">: centre (0.1 -1e+308 0) is beyond +-1e9 model units");
  // Placed there by the humanoid's scale: each centre is finite in the file.
  humanoid = three_joints();
  humanoid.replace(humanoid.find("name=\"T\""), 8, "name=\"T\" scale=\"1e300 1e300 1e300\"");
  skeleton = Skeleton::build(read_text(scene(humanoid)));
  REQUIRE_FALSE(skeleton.ok());
  CHECK(skeleton.error().message == "test.x3d:5: <Joint name=\"humanoid_root\">: centre (0 1e+300 0) is beyond +-1e9 model units");
}

TEST_CASE("empty and duplicate names are refused with their lines", "[hanim]") {
  std::string humanoid = three_joints();
  humanoid.replace(humanoid.find("name=\"l_ankle\""), 14, "name=\"l_knee\"");
  auto error = read_error(scene(humanoid), ModelErrorKind::duplicate_name);
  CHECK(error.message == "test.x3d:7: <HAnimJoint name=\"l_knee\">: duplicate name \"l_knee\" (first used at line 6)");
  humanoid = three_joints();
  humanoid.replace(humanoid.find("name=\"l_ankle\""), 14, "name=\"\"");
  error = read_error(scene(humanoid), ModelErrorKind::empty_name);
  CHECK(error.message == "test.x3d:7: <HAnimJoint DEF=\"ankle\">: name is empty");
  humanoid = three_joints();
  humanoid.insert(humanoid.find("<HAnimJoint DEF=\"ankle\""), "<HAnimSegment name=\"l_ankle\"/>\n");
  error = read_error(scene(humanoid), ModelErrorKind::duplicate_name);
  CHECK(error.message == "test.x3d:8: <HAnimJoint name=\"l_ankle\">: duplicate name \"l_ankle\" (first used at line 7)");
}

TEST_CASE("input over the size limit is refused, a file by its size before it is read", "[hanim]") {
  const std::string text = scene(three_joints()) + std::string(max_humanoid_bytes, ' ');
  const auto error = read_error(text, ModelErrorKind::too_large);
  CHECK(error.message == "test.x3d: input is " + std::to_string(text.size()) + " bytes, over the limit of 4194304 bytes");
  auto raw = read_hanim_x3d_file("/nonexistent/humanoid.x3d", FileFrame::hanim());
  REQUIRE_FALSE(raw.ok());
  CHECK(raw.error().kind == ModelErrorKind::io);
}

TEST_CASE("a humanoid file's kind is told by its root element", "[hanim]") {
  CHECK(humanoid_file_kind("<Humanoid/>") == HumanoidFileKind::thesis_xml);
  CHECK(humanoid_file_kind("\xEF\xBB\xBF<?xml version=\"1.0\"?>\n<!-- <X3D> -->\n<Humanoid>") == HumanoidFileKind::thesis_xml);
  CHECK(humanoid_file_kind("<?xml version=\"1.0\"?>\n<!DOCTYPE X3D PUBLIC \"ISO//Web3D//DTD X3D 3.3//EN\" "
                           "\"x3d-3.3.dtd\" [ <!ENTITY a \"<Humanoid>\"> ]>\n<X3D profile='Immersive'>") ==
        HumanoidFileKind::hanim_x3d);
  CHECK(humanoid_file_kind("<HAnimHumanoid name='T'/>") == HumanoidFileKind::hanim_x3d);
  CHECK_FALSE(humanoid_file_kind("<Robot/>").has_value());
  CHECK(humanoid_file_kind("HIERARCHY\nROOT Hips") == HumanoidFileKind::bvh);
  CHECK(humanoid_file_kind("\r\n HIERARCHY\tROOT Hips") == HumanoidFileKind::bvh);
  CHECK_FALSE(humanoid_file_kind("HIERARCHYROOT").has_value());
  CHECK_FALSE(humanoid_file_kind("<!-- never closed").has_value());
  CHECK_FALSE(humanoid_file_kind("").has_value());
}

TEST_CASE("a humanoid file is read by the reader of its kind", "[hanim]") {
  auto x3d = read_humanoid_file(jin_path, FileFrame::hanim());
  REQUIRE(x3d.ok());
  CHECK(x3d.value().name == "JinLOA1");
  auto thesis = read_humanoid_text(little_humanoid_xml(), "little.xml", FileFrame::little());
  REQUIRE(thesis.ok());
  CHECK(thesis.value().name == "Little");
  auto neither = read_humanoid_text("<Skeleton/>", "body.xml", FileFrame::hanim());
  REQUIRE_FALSE(neither.ok());
  CHECK(neither.error().kind == ModelErrorKind::unknown_element);
  CHECK(neither.error().message == "body.xml: neither a strider humanoid (<Humanoid>), an H-Anim X3D file "
                                   "(<X3D>/<HAnimHumanoid>) nor BVH (HIERARCHY)");
  const std::string bvh = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 1 0\n CHANNELS 3 Xposition Yposition Zposition\n"
                          " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 1 0\n";
  auto capture = read_humanoid_text(bvh, "one.bvh", FileFrame::hanim());
  REQUIRE(capture.ok());
  CHECK(capture.value().roots.at(0).name == "HumanoidRoot");
  auto broken = read_humanoid_text("HIERARCHY\nROOT Hips\n", "walk.bvh", FileFrame::hanim());
  REQUIRE_FALSE(broken.ok());
  CHECK_THAT(broken.error().message, StartsWith("walk.bvh:"));
  auto missing = read_humanoid_file("/nonexistent/humanoid.x3d", FileFrame::hanim());
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.error().message, StartsWith("/nonexistent/humanoid.x3d: cannot read"));
}

TEST_CASE("H-Anim 1.1 and 2.0 joint names map both ways", "[hanim]") {
  CHECK(hanim_2_0_name("HumanoidRoot") == "humanoid_root");
  CHECK(hanim_1_1_name("humanoid_root") == "HumanoidRoot");
  for (const char* side : {"l_", "r_"}) {
    const std::string s = side;
    CHECK(hanim_2_0_name(s + "ankle") == s + "talocrural");
    CHECK(hanim_2_0_name(s + "wrist") == s + "radiocarpal");
    CHECK(hanim_2_0_name(s + "midtarsal") == s + "talocalcaneonavicular");
    CHECK(hanim_1_1_name(s + "talocrural") == s + "ankle");
    CHECK(hanim_1_1_name(s + "radiocarpal") == s + "wrist");
    CHECK(hanim_1_1_name(s + "talocalcaneonavicular") == s + "midtarsal");
    for (const char* same : {"hip", "knee", "shoulder", "elbow", "sternoclavicular", "acromioclavicular"}) {
      CHECK(hanim_2_0_name(s + same) == s + same);
      CHECK(hanim_1_1_name(s + same) == s + same);
    }
  }
  for (const char* same : {"sacroiliac", "vl5", "vl1", "vt12", "vt6", "vt1", "vc7", "vc4", "vc1", "skullbase"}) {
    CHECK(hanim_2_0_name(same) == same);
    CHECK(hanim_1_1_name(same) == same);
  }
  CHECK_FALSE(hanim_2_0_name("humanoid_root").has_value());
  CHECK_FALSE(hanim_1_1_name("HumanoidRoot").has_value());
  CHECK_FALSE(hanim_2_0_name("l_toe").has_value());
  for (const HAnimJointName& names : hanim_joint_names()) {
    CHECK(hanim_1_1_name(names.hanim_2_0) == names.hanim_1_1);
    CHECK(hanim_2_0_name(names.hanim_1_1) == names.hanim_2_0);
  }
}

TEST_CASE("find_hanim_joint finds a joint by either version's name", "[hanim]") {
  const SharedSkeleton little = little_humanoid();
  const SharedSkeleton jin_skeleton = jin();
  CHECK(find_hanim_joint(*little, "humanoid_root") == little->find_joint("HumanoidRoot"));
  CHECK(find_hanim_joint(*little, "l_talocrural") == little->find_joint("l_ankle"));
  CHECK(find_hanim_joint(*little, "l_ankle") == little->find_joint("l_ankle"));
  CHECK(find_hanim_joint(*jin_skeleton, "HumanoidRoot") == std::optional<int>(0));
  CHECK(find_hanim_joint(*jin_skeleton, "r_wrist") == jin_skeleton->find_joint("r_radiocarpal"));
  CHECK(find_hanim_joint(*jin_skeleton, "skullbase") == jin_skeleton->find_joint("skullbase"));
  CHECK_FALSE(find_hanim_joint(*jin_skeleton, "l_midtarsal").has_value());
  CHECK_FALSE(find_hanim_joint(*jin_skeleton, "vt6").has_value());
}

TEST_CASE("the feet of both files are found by either version's ankle", "[hanim]") {
  for (const SharedSkeleton& skeleton : {box_man(), jin()}) {
    for (FootSide side : {FootSide::left, FootSide::right}) {
      auto foot = foot_points(*skeleton, side);
      INFO(skeleton->name() << ": " << (foot ? "" : foot.error()));
      REQUIRE(foot.ok());
      CHECK(foot.value().ball.z > 0.0);
      CHECK(foot.value().heel.z < 0.0);
    }
  }
}
