#include "strider/motion/clip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/foot.h"
#include "strider/motion/gait_analysis.h"
#include "strider/motion/limb_ik.h"

#include "bvh_positions.h"

using namespace strider::motion;
using namespace strider::motion::testing;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double degrees_per_radian = 180.0 / pi;
constexpr double cmu_metres = 0.0254 / 0.45;  // metres per CMU length unit

const BvhAnimation& cmu_animation() {
  static const BvhAnimation animation = [] {
    auto read = read_bvh_file(STRIDER_TEST_DATA_DIR "/cmu_07_04_walk.bvh");
    if (!read) throw std::runtime_error(read.error().message);
    return std::move(read).value();
  }();
  return animation;
}

BvhHumanoid bvh_humanoid(const BvhAnimation& animation, const FileFrame& frame = FileFrame::hanim()) {
  auto humanoid = humanoid_from_bvh(animation, "cmu_07_04_walk.bvh", frame);
  if (!humanoid) FAIL(humanoid.error().message);
  return std::move(humanoid).value();
}

SharedSkeleton skeleton_of(const RawHumanoid& raw) {
  auto built = Skeleton::build(raw);
  if (!built) FAIL(built.error().message);
  return std::make_shared<const Skeleton>(std::move(built).value());
}

Clip clip_of(SharedSkeleton skeleton, const BvhClipFrames& frames) {
  auto clip = Clip::build(std::move(skeleton), frames);
  if (!clip) FAIL(clip.error());
  return std::move(clip).value();
}

// The CMU walk without its first frame, the standing reference pose of Hahne's conversions.
Clip cmu_walk(const FileFrame& frame = FileFrame::hanim()) {
  BvhHumanoid humanoid = bvh_humanoid(cmu_animation(), frame);
  humanoid.frames.root_translations.erase(humanoid.frames.root_translations.begin());
  humanoid.frames.rotations.erase(humanoid.frames.rotations.begin());
  return clip_of(skeleton_of(humanoid.humanoid), humanoid.frames);
}

Retarget retarget_of(SharedSkeleton source, SharedSkeleton target, const Pose& reference) {
  auto retarget = Retarget::build(std::move(source), std::move(target), reference);
  if (!retarget) FAIL(retarget.error());
  return std::move(retarget).value();
}

int joint(const Skeleton& skeleton, std::string_view name) {
  const auto index = skeleton.find_joint(name);
  REQUIRE(index.has_value());
  return *index;
}


// A file point in the humanoid frame: its components along the humanoid's left (up x forward), up
// and forward, in model units.
glm::dvec3 in_humanoid_frame(const FileFrame& frame, const glm::dvec3& file) {
  const glm::dvec3 up_axis = unit_vector(frame.up);
  const glm::dvec3 forward = unit_vector(frame.forward);
  return frame.scale * glm::dvec3(glm::dot(glm::cross(up_axis, forward), file), glm::dot(up_axis, file), glm::dot(forward, file));
}

// Every frame's forward kinematics of `clip` against the BVH rules, mapped by `frame`.
void check_positions_follow_the_bvh_rules(const BvhAnimation& animation, const FileFrame& frame, const Clip& clip) {
  const Skeleton& skeleton = clip.skeleton();
  REQUIRE(clip.frame_count() == animation.frame_count);
  WorldPose world(skeleton);
  double worst = 0.0;
  for (std::size_t f = 0; f < clip.frame_count(); ++f) {
    forward_kinematics(skeleton, clip.frame(f), world);
    const std::vector<glm::dvec3> expected = bvh_positions(animation, f);
    for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
      const glm::dvec3 want = in_humanoid_frame(frame, expected[j]);
      worst = std::max(worst, glm::length(world.positions[j] - want) / std::max(glm::length(want), frame.scale));
    }
  }
  CHECK(worst < 1e-9);
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<double>(a.size());
  double mean_a = 0.0, mean_b = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    mean_a += a[i] / n;
    mean_b += b[i] / n;
  }
  double covariance = 0.0, var_a = 0.0, var_b = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    covariance += (a[i] - mean_a) * (b[i] - mean_b);
    var_a += (a[i] - mean_a) * (a[i] - mean_a);
    var_b += (b[i] - mean_b) * (b[i] - mean_b);
  }
  return covariance / std::sqrt(var_a * var_b);
}

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * degrees_per_radian;
}

// The clip measured as recorded motion (gait_analysis.h: contacts from the feet's heights and speeds).
GaitAnalysis analysis_of(const Clip& clip) {
  std::vector<Pose> frames;
  for (std::size_t f = 0; f < clip.frame_count(); ++f) frames.push_back(clip.frame(f));
  auto analysis = analyse_motion(clip.skeleton(), frames, clip.frame_time());
  if (!analysis) FAIL(analysis.error());
  return std::move(analysis).value();
}

// ---- Synthetic BVH files ----

const std::string two_joints =
    "HIERARCHY\n"
    "ROOT hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"
    "  JOINT knee\n"
    "  {\n"
    "    OFFSET 0.3 -1 0.5\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0.2 -1 0.1\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 3\n"
    "Frame Time: 0.04\n"
    "0.5 1 -2 30 10 -20 45 10 5\n"
    "0.6 1.1 -1.5 35 12 -25 50 -10 15\n"
    "0.7 1.2 -1 40 14 -30 -40 20 -60\n";

BvhAnimation read(const std::string& text) {
  auto animation = read_bvh(text, "test.bvh");
  if (!animation) FAIL(animation.error().message);
  return std::move(animation).value();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

void check_same_pose(const Pose& a, const Pose& b, double tolerance) {
  REQUIRE(a.local_rotations.size() == b.local_rotations.size());
  CHECK(glm::length(a.root_translation - b.root_translation) <= tolerance);
  for (std::size_t j = 0; j < a.local_rotations.size(); ++j) {
    const glm::dquat d = a.local_rotations[j] - b.local_rotations[j];
    CHECK(std::sqrt(glm::dot(d, d)) <= tolerance);
  }
}

bool near(const glm::dvec3& a, const glm::dvec3& b, double tolerance = 1e-12) { return glm::length(a - b) <= tolerance; }

bool same_pose(const Pose& a, const Pose& b) {
  return a.root_translation == b.root_translation && a.local_rotations == b.local_rotations;
}

}  // namespace

TEST_CASE("the CMU walk reads as an H-Anim humanoid whose poses are the file's", "[clip]") {
  const BvhAnimation& animation = cmu_animation();
  const BvhHumanoid humanoid = bvh_humanoid(animation);
  CHECK(humanoid.humanoid.name == "cmu_07_04_walk");
  const SharedSkeleton skeleton = skeleton_of(humanoid.humanoid);
  REQUIRE(skeleton->joint_count() == 31);
  for (const char* name : {"HumanoidRoot", "l_hip", "l_knee", "l_ankle", "l_metatarsal", "r_hip", "r_knee", "r_ankle",
                           "l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist", "l_sternoclavicular",
                           "vl5", "vt12", "vt1", "vc7", "vc4", "skullbase", "LHipJoint", "LThumb"}) {
    CHECK(skeleton->find_joint(name).has_value());
  }
  CHECK(skeleton->joint_names()[0] == "HumanoidRoot");
  CHECK(skeleton->parents()[joint(*skeleton, "l_hip")] == joint(*skeleton, "LHipJoint"));
  // Rest centres are the summed OFFSETs; End Sites are sites on their joints.
  CHECK(skeleton->rest_centres()[joint(*skeleton, "l_knee")] == glm::dvec3(1.85590 + 2.36836, -1.73949 - 6.50702, 0.84976));
  REQUIRE(skeleton->sites().size() == 7);
  const auto toes = std::find_if(skeleton->sites().begin(), skeleton->sites().end(),
                                 [](const Site& site) { return site.name == "l_metatarsal_end"; });
  REQUIRE(toes != skeleton->sites().end());
  CHECK(toes->joint == joint(*skeleton, "l_metatarsal"));
  CHECK(near(toes->offset_local, {0.0, 0.0, 1.00661}));

  REQUIRE(humanoid.frames.rotations.size() == 450);
  CHECK(humanoid.frames.frame_time == Approx(1.0 / 120.0).epsilon(1e-5));
  const Clip clip = clip_of(skeleton, humanoid.frames);
  CHECK(clip.frame_count() == 450);
  CHECK(clip.duration() == Approx(449 * 0.0083333));
  check_positions_follow_the_bvh_rules(animation, FileFrame::hanim(), clip);

  for (Limb limb : {Limb::left_arm, Limb::right_arm, Limb::left_leg, Limb::right_leg}) {
    auto chain = LimbChain::build(skeleton, limb);
    CHECK(chain.ok());
  }
}

TEST_CASE("the CMU figure is +Y up and faces and walks +Z, in units of 1/0.45 inch", "[clip]") {
  const FileFrame metres{SignedAxis::plus_y, SignedAxis::plus_z, cmu_metres};
  const Clip walk = cmu_walk(metres);
  const Skeleton& skeleton = walk.skeleton();
  const auto rest = [&](const char* name) { return skeleton.rest_centres()[joint(skeleton, name)]; };
  // At rest: the left hip at +X, the toes ahead of the ankles, the head above the hips.
  CHECK(rest("l_hip").x - rest("r_hip").x == Approx(3.53887 * cmu_metres));
  CHECK(rest("l_metatarsal").z - rest("l_ankle").z == Approx(1.94506 * cmu_metres));
  CHECK(rest("skullbase").y > rest("HumanoidRoot").y);
  // A human's leg: hip to knee to ankle 0.81 m, subject 7 about 1.65 m tall.
  const double leg = glm::length(rest("l_knee") - rest("l_hip")) + glm::length(rest("l_ankle") - rest("l_knee"));
  CHECK(leg == Approx(0.809).margin(0.005));
  // It walks 3.47 m along +Z in the 3.73 s of the walk, 3 degrees_per_radian to its left.
  const glm::dvec3 travel = walk.loop_travel();
  CHECK(glm::length(travel) == Approx(3.467).margin(0.005));
  CHECK(std::atan2(travel.x, travel.z) * degrees_per_radian == Approx(3.1).margin(0.1));
  // The first frame of the file is the standing reference pose: the root unturned, the knees straight.
  const BvhHumanoid file = bvh_humanoid(cmu_animation());
  const auto& first = file.frames.rotations.front();
  CHECK(first[0] == glm::dquat(1.0, 0.0, 0.0, 0.0));
  CHECK(first[static_cast<std::size_t>(joint(skeleton, "l_knee"))] == glm::dquat(1.0, 0.0, 0.0, 0.0));
  CHECK(first[static_cast<std::size_t>(joint(skeleton, "r_knee"))] == glm::dquat(1.0, 0.0, 0.0, 0.0));
}

TEST_CASE("a BVH file in another frame maps offsets, sites and rotations as its FileFrame says", "[clip]") {
  const std::vector<FileFrame> frames = {{SignedAxis::plus_y, SignedAxis::minus_z, 0.5},
                                         {SignedAxis::plus_z, SignedAxis::plus_x, 2.0},
                                         {SignedAxis::minus_x, SignedAxis::plus_y, 0.25}};
  // An axis without a position channel keeps the OFFSET's value.
  const std::string no_y = replaced(replaced(two_joints, "CHANNELS 6 Xposition Yposition Zposition", "CHANNELS 5 Xposition Zposition"),
                                    "0.5 1 -2 30", "0.5 -2 30");
  const std::string texts[] = {two_joints, replaced(replaced(no_y, "0.6 1.1 -1.5", "0.6 -1.5"), "0.7 1.2 -1", "0.7 -1")};
  for (const std::string& text : texts) {
    const BvhAnimation animation = read(text);
    for (const FileFrame& frame : frames) {
      const BvhHumanoid humanoid = humanoid_from_bvh(animation, "test.bvh", frame).value();
      const SharedSkeleton skeleton = skeleton_of(humanoid.humanoid);
      CHECK(skeleton->rest_centres()[0] == in_humanoid_frame(frame, {1.0, 2.0, 3.0}));
      CHECK(near(skeleton->rest_offsets()[1], in_humanoid_frame(frame, {0.3, -1.0, 0.5})));
      REQUIRE(skeleton->sites().size() == 1);
      CHECK(skeleton->sites()[0].name == "knee_end");
      CHECK(near(skeleton->sites()[0].offset_local, in_humanoid_frame(frame, {0.2, -1.0, 0.1})));
      const Clip clip = clip_of(skeleton, humanoid.frames);
      check_positions_follow_the_bvh_rules(animation, frame, clip);
      // The End Site turns with its joint as the file's rules turn it.
      WorldPose world(*skeleton);
      forward_kinematics(*skeleton, clip.frame(2), world);
      const glm::dvec3 file_knee = bvh_positions(animation, 2)[1];
      const glm::dquat file_turn = glm::angleAxis(40 * pi / 180, glm::dvec3(0, 1, 0)) * glm::angleAxis(14 * pi / 180, glm::dvec3(1, 0, 0)) *
                                   glm::angleAxis(-30 * pi / 180, glm::dvec3(0, 0, 1)) * glm::angleAxis(-40 * pi / 180, glm::dvec3(0, 0, 1)) *
                                   glm::angleAxis(20 * pi / 180, glm::dvec3(1, 0, 0)) * glm::angleAxis(-60 * pi / 180, glm::dvec3(0, 1, 0));
      const glm::dvec3 want = in_humanoid_frame(frame, file_knee + file_turn * glm::dvec3(0.2, -1.0, 0.1));
      CHECK(near(site_position(*skeleton, world, 0), want, 1e-12 * frame.scale * 10.0));
    }
  }
}

TEST_CASE("a BVH file whose frame or channels a humanoid cannot take is refused", "[clip]") {
  const BvhAnimation animation = read(two_joints);
  auto bad_frame = humanoid_from_bvh(animation, "test.bvh", {SignedAxis::plus_y, SignedAxis::minus_y, 1.0});
  REQUIRE_FALSE(bad_frame.ok());
  CHECK(bad_frame.error().kind == ModelErrorKind::bad_value);
  const BvhAnimation moving_knee = read(replaced(replaced(replaced(replaced(two_joints, "CHANNELS 3 Zrotation", "CHANNELS 4 Yposition Zrotation"),
                                                                  "-20 45", "-20 0 45"), "-25 50", "-25 0 50"), "-30 -40", "-30 0 -40"));
  auto moving = humanoid_from_bvh(moving_knee, "test.bvh", FileFrame::hanim());
  REQUIRE_FALSE(moving.ok());
  CHECK(moving.error().kind == ModelErrorKind::bad_structure);
  CHECK(moving.error().message == "test.bvh: joint \"knee\" has position channels; only the root may move");
}

TEST_CASE("a clip samples its frames exactly at their times and slerps between them", "[clip]") {
  const Clip walk = cmu_walk();
  const Skeleton& skeleton = walk.skeleton();
  Pose pose(skeleton);
  for (std::size_t f = 0; f < walk.frame_count(); ++f) {
    walk.sample(static_cast<double>(f) * walk.frame_time(), false, pose);
    CHECK(same_pose(pose, walk.frame(f)));
  }
  for (std::size_t f : {0u, 17u, 200u, 447u}) {
    for (double t : {0.25, 0.5, 0.9}) {
      walk.sample((static_cast<double>(f) + t) * walk.frame_time(), false, pose);
      const Pose& from = walk.frame(f);
      const Pose& to = walk.frame(f + 1);
      CHECK(glm::length(pose.root_translation - (from.root_translation * (1 - t) + to.root_translation * t)) < 1e-12);
      for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
        // q(t) = q0 (q0^-1 q1)^t, the short way.
        glm::dquat step = glm::conjugate(from.local_rotations[j]) * to.local_rotations[j];
        if (step.w < 0.0) step = -step;
        const double angle = 2.0 * std::atan2(glm::length(glm::dvec3(step.x, step.y, step.z)), step.w);
        const glm::dvec3 axis = angle > 0.0 ? glm::normalize(glm::dvec3(step.x, step.y, step.z)) : glm::dvec3(1, 0, 0);
        const glm::dquat want = from.local_rotations[j] * glm::angleAxis(t * angle, axis);
        CHECK(std::abs(std::abs(glm::dot(pose.local_rotations[j], want)) - 1.0) < 1e-12);
      }
    }
  }
}

TEST_CASE("a looped clip goes on forward by its travel each loop; an unlooped one stops at its ends", "[clip]") {
  const Clip walk = cmu_walk();
  const double duration = walk.duration();
  CHECK(duration == Approx(448 * 0.0083333));
  glm::dvec3 travel = walk.frame(walk.frame_count() - 1).root_translation - walk.frame(0).root_translation;
  travel.y = 0.0;
  CHECK(walk.loop_travel() == travel);
  Pose pose(walk.skeleton());
  Pose within(walk.skeleton());
  for (double time : {0.0, 0.5 * walk.frame_time(), 1.0, 2.345}) {
    walk.sample(time, true, within);
    for (int loops : {1, 2, 5, -1}) {
      walk.sample(time + loops * duration, true, pose);
      Pose want = within;
      want.root_translation += static_cast<double>(loops) * travel;
      check_same_pose(pose, want, 1e-9);
    }
  }
  walk.sample(-1.0, false, pose);
  CHECK(same_pose(pose, walk.frame(0)));
  walk.sample(duration + 1.0, false, pose);
  CHECK(same_pose(pose, walk.frame(walk.frame_count() - 1)));
  walk.sample(duration, true, pose);  // the start of the second loop
  Pose second = walk.frame(0);
  second.root_translation += travel;
  check_same_pose(pose, second, 1e-9);
  Pose wrong(*little_humanoid());
  CHECK_THROWS_AS(walk.sample(0.0, false, wrong), std::invalid_argument);
  CHECK_THROWS_AS(walk.sample(std::nan(""), true, pose), std::invalid_argument);
}

TEST_CASE("a clip needs poses of its skeleton, a frame, and a finite positive frame time", "[clip]") {
  const SharedSkeleton little = little_humanoid();
  const Pose rest(*little);
  CHECK(Clip::build(little, 0.0, {rest}).error() == "the frame time must be finite and positive, got 0.000000");
  CHECK(Clip::build(little, std::nan(""), {rest}).error().rfind("the frame time must be finite and positive", 0) == 0);
  CHECK(Clip::build(little, 0.1, {}).error() == "a clip needs at least one frame");
  CHECK(Clip::build(nullptr, 0.1, {rest}).error() == "no skeleton");
  Pose bad = rest;
  bad.local_rotations[3] = glm::dquat(2.0, 0.0, 0.0, 0.0);
  CHECK(Clip::build(little, 0.1, {rest, bad}).error() == "frame 1: rotation of joint \"l_knee\" is not a unit quaternion");
  BvhClipFrames frames{0.1, {glm::dvec3(0.0)}, {rest.local_rotations, rest.local_rotations}};
  CHECK(Clip::build(little, frames).error() == "expected a root translation per frame: 2 frames, 1 root translations");
  frames.root_translations.push_back(glm::dvec3(0.0));
  frames.rotations[1].pop_back();
  CHECK(Clip::build(little, frames).error() ==
        "frame 1: expected " + std::to_string(little->joint_count()) + " joint rotations, got " +
            std::to_string(little->joint_count() - 1));
  // One frame: every time is that frame.
  Pose moved = rest;
  moved.root_translation = {1.0, 2.0, 3.0};
  const Clip still = Clip::build(little, 0.1, {moved}).value();
  CHECK(still.duration() == 0.0);
  Pose pose(*little);
  still.sample(12.5, true, pose);
  CHECK(same_pose(pose, moved));
}

TEST_CASE("the CMU clip is a human walk: a slow one, its knee bent more than the normal gait's in stance", "[clip]") {
  const Clip walk = cmu_walk(FileFrame{SignedAxis::plus_y, SignedAxis::plus_z, cmu_metres});
  const GaitAnalysis figures = analysis_of(walk);
  // A slow walk: 82 steps/min (normal 100-120), 0.92 m/s, a 1.34 m stride, a 0.65 m step.
  CHECK(figures.cadence == Approx(81.8).margin(1.0));
  CHECK(figures.cycle_time == Approx(1.467).margin(0.02));
  CHECK(figures.velocity == Approx(0.915).margin(0.02));
  CHECK(figures.velocity * figures.cycle_time == Approx(1.342).margin(0.01));
  CHECK(figures.step_length == Approx(0.646).margin(0.01));
  // Speed-derived contacts start a little after the strike and end before toe-off: stance 53-56% of
  // the cycle (normal 60%), double support 12.5%.
  for (const FootEvents& events : figures.events) CHECK(events.toe_off == Approx(0.545).margin(0.03));
  CHECK(figures.double_support == Approx(0.125).margin(0.02));
  CHECK(figures.pelvis_vertical >= 0.02);  // the walk tests' range: 2-4% of body height
  CHECK(figures.pelvis_vertical <= 0.04);
  // Against OpenSim's normal gait: the hip as a normal walker's (the walk tests ask r >= 0.85); the
  // knee's shape near normal, but 28 degrees flexed at the strike and 34 in loading response
  // (normal 5 and 18) and 66 in the swing (normal 58, the walk tests' 58 +- 2), so r 0.82 where the
  // walk tests ask 0.9 and RMS 15 degrees where they ask 8; the ankle r 0.58 (they ask 0.85).
  CHECK(figures.hip.r >= 0.95);
  CHECK(figures.knee.r == Approx(0.82).margin(0.03));
  CHECK(figures.knee.rms == Approx(15.3).margin(1.0));
  CHECK(figures.ankle.r == Approx(0.58).margin(0.05));
  CHECK(figures.knee_at_contact == Approx(27.5).margin(1.0));
  CHECK(figures.knee_loading_peak == Approx(34.2).margin(1.0));
  CHECK(figures.knee_swing_peak == Approx(66.0).margin(1.0));
  CHECK(figures.knee_swing_peak_phase == Approx(0.72).margin(0.03));  // the walk tests: 0.74 +- 0.03
}

TEST_CASE("the CMU walk retargeted onto the Little keeps its feet on the ground and its legs' angles", "[clip]") {
  const Clip walk = cmu_walk();
  const SharedSkeleton little = little_humanoid();
  const Skeleton& source = walk.skeleton();
  const Retarget retarget = retarget_of(walk.shared_skeleton(), little, walk.frame(0));
  CHECK(&retarget.target() == little.get());
  CHECK(retarget.mapped_joint_count() == 19);
  // The ratio of the legs, hip to knee to ankle, averaged over both.
  const auto leg = [](const Skeleton& s, const char* side) {
    const auto at = [&](const std::string& name) { return s.rest_centres()[joint(s, side + name)]; };
    return glm::length(at("knee") - at("hip")) + glm::length(at("ankle") - at("knee"));
  };
  CHECK(retarget.ratio() == Approx((leg(*little, "l_") + leg(*little, "r_")) / (leg(source, "l_") + leg(source, "r_"))));
  CHECK(retarget.ratio() == Approx(0.2823).margin(1e-4));

  Pose pose(*little);
  WorldPose world(*little);
  WorldPose source_world(source);
  const FootPoints feet[2] = {foot_points(*little, FootSide::left).value(), foot_points(*little, FootSide::right).value()};
  const double height = little->body_height();
  double lowest_ball = 1e300, lowest_ankle = 1e300;
  std::vector<double> knees[2][2];  // side, source / target
  double lowest_wrist_drop = 1e300;
  double worst_bone_angle = 0.0;  // degrees
  for (std::size_t f = 0; f < walk.frame_count(); ++f) {
    retarget.apply(walk.frame(f), pose);
    REQUIRE_FALSE(validate_pose(*little, pose).has_value());
    forward_kinematics(*little, pose, world);
    forward_kinematics(source, walk.frame(f), source_world);
    for (int side = 0; side < 2; ++side) {
      lowest_ball = std::min(lowest_ball, contact_points(feet[side], world).ball.y);
      lowest_ankle = std::min(lowest_ankle, world.positions[feet[side].ankle].y);
      const std::string prefix = side == 0 ? "l_" : "r_";
      for (int who = 0; who < 2; ++who) {
        const Skeleton& s = who == 0 ? source : *little;
        const WorldPose& w = who == 0 ? source_world : world;
        const glm::dvec3 hip = w.positions[joint(s, prefix + "hip")];
        const glm::dvec3 knee = w.positions[joint(s, prefix + "knee")];
        const glm::dvec3 ankle = w.positions[joint(s, prefix + "ankle")];
        knees[side][who].push_back(angle_between(knee - hip, ankle - knee));
      }
      // Each limb bone points where the capture's does: the T-posed capture's arms hang at the
      // arms-down Little's sides as the walker's do.
      for (const auto& [from, to] : {std::pair{"hip", "knee"}, {"knee", "ankle"}, {"shoulder", "elbow"}, {"elbow", "wrist"}}) {
        const auto bone = [&](const Skeleton& s, const WorldPose& w) {
          return glm::normalize(w.positions[joint(s, prefix + to)] - w.positions[joint(s, prefix + from)]);
        };
        worst_bone_angle = std::max(worst_bone_angle, angle_between(bone(source, source_world), bone(*little, world)));
      }
      const glm::dvec3 shoulder = world.positions[joint(*little, prefix + "shoulder")];
      const glm::dvec3 wrist = world.positions[joint(*little, prefix + "wrist")];
      lowest_wrist_drop = std::min(lowest_wrist_drop, (shoulder.y - wrist.y) / glm::length(wrist - shoulder));
    }
  }
  // The feet at their lowest where they rest (the ball on the ground, the ankle above it): the
  // capture's floor rises along the walk, so they are lowest at the start.
  CHECK(lowest_ball == Approx(0.0).margin(0.01 * height));
  CHECK(lowest_ankle == Approx(little->rest_centres()[feet[0].ankle].y).margin(0.01 * height));
  for (int side = 0; side < 2; ++side) CHECK(pearson(knees[side][0], knees[side][1]) > 0.95);
  CHECK(worst_bone_angle < 1e-6);
  CHECK(lowest_wrist_drop > 0.85);  // shoulder to wrist within 32 degrees of straight down
  // The root goes the capture's way, scaled by the legs' ratio.
  Pose first(*little);
  Pose last(*little);
  retarget.apply(walk.frame(0), first);
  retarget.apply(walk.frame(walk.frame_count() - 1), last);
  glm::dvec3 travel = last.root_translation - first.root_translation;
  travel.y = 0.0;
  CHECK(glm::length(travel - retarget.ratio() * walk.loop_travel()) < 1e-12);
  CHECK(glm::length(travel) == Approx(17.34).margin(0.01));
}

TEST_CASE("the CMU walk retargeted onto the Little measures as the capture does, its lengths scaled", "[clip]") {
  const Clip walk = cmu_walk();
  const SharedSkeleton little = little_humanoid();
  const Retarget retarget = retarget_of(walk.shared_skeleton(), little, walk.frame(0));
  std::vector<Pose> poses(walk.frame_count(), Pose(*little));
  for (std::size_t f = 0; f < walk.frame_count(); ++f) retarget.apply(walk.frame(f), poses[f]);
  auto retargeted = Clip::build(little, walk.frame_time(), std::move(poses));
  REQUIRE(retargeted.ok());
  const GaitAnalysis capture = analysis_of(walk);
  const GaitAnalysis figures = analysis_of(retargeted.value());
  CHECK(figures.cadence == Approx(capture.cadence).margin(1.0));
  CHECK(figures.velocity * figures.cycle_time == Approx(retarget.ratio() * capture.velocity * capture.cycle_time).epsilon(0.02));
  CHECK(figures.knee.r == Approx(capture.knee.r).margin(0.02));
  CHECK(figures.knee.rms == Approx(capture.knee.rms).margin(1.0));
  CHECK(figures.hip.r == Approx(capture.hip.r).margin(0.02));
  CHECK(figures.ankle.r == Approx(capture.ankle.r).margin(0.1));
  CHECK(figures.pelvis_vertical == Approx(capture.pelvis_vertical).margin(0.005));
}

TEST_CASE("a retarget of a humanoid onto itself reproduces its poses", "[clip]") {
  const Clip walk = cmu_walk();
  const Retarget cmu = retarget_of(walk.shared_skeleton(), walk.shared_skeleton(), walk.frame(0));
  CHECK(cmu.ratio() == 1.0);
  CHECK(cmu.height_offset() == 0.0);
  Pose pose(walk.skeleton());
  for (std::size_t f = 0; f < walk.frame_count(); f += 7) {
    cmu.apply(walk.frame(f), pose);
    check_same_pose(pose, walk.frame(f), 1e-12);
  }
  const SharedSkeleton little = little_humanoid();
  auto onto_itself = Retarget::build(little, little);
  REQUIRE(onto_itself.ok());
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal;
  Pose random_pose(*little);
  Pose out(*little);
  for (int i = 0; i < 20; ++i) {
    random_pose.root_translation = {normal(random), normal(random), normal(random)};
    for (auto& q : random_pose.local_rotations) q = glm::normalize(glm::dquat(normal(random), normal(random), normal(random), normal(random)));
    onto_itself.value().apply(random_pose, out);
    check_same_pose(out, random_pose, 1e-12);
  }
}

TEST_CASE("a retarget needs the same root and enough joints of the same names", "[clip]") {
  const Clip walk = cmu_walk();
  const SharedSkeleton little = little_humanoid();
  CHECK(Retarget::build(nullptr, little).error() == "no source skeleton");
  CHECK(Retarget::build(little, nullptr).error() == "no target skeleton");
  RawHumanoid renamed = little->to_raw();
  renamed.roots[0].name = "Hips";
  CHECK(Retarget::build(walk.shared_skeleton(), skeleton_of(renamed)).error() ==
        "the target's root \"Hips\" is not the source's root \"HumanoidRoot\"");
  RawHumanoid few;
  few.name = "Few";
  few.roots.push_back(RawJoint{});
  few.roots[0].name = "HumanoidRoot";
  few.roots[0].children.push_back(RawJoint{});
  few.roots[0].children[0].name = "l_hip";
  few.roots[0].children[0].centre = {0.1, -0.1, 0.0};
  CHECK(Retarget::build(walk.shared_skeleton(), skeleton_of(few)).error() ==
        "only 2 joints of \"Few\" have a joint of the same name in \"cmu_07_04_walk\"; a retarget needs 6");
  Pose wrong(*little);
  CHECK(Retarget::build(walk.shared_skeleton(), little, wrong).error() ==
        "the reference pose: expected 31 joint rotations, got " + std::to_string(little->joint_count()));
  const Retarget retarget = retarget_of(walk.shared_skeleton(), little, walk.frame(0));
  CHECK_THROWS_AS(retarget.apply(wrong, wrong), std::invalid_argument);
}
