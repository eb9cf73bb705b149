#include "strider/motion/walk.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <vector>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"

using namespace strider::motion;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double degree = pi / 180.0;
constexpr double frame_rate = 1000.0;  // frames per second the walks are measured at

ResolvedGait gait_for(const Skeleton& skeleton, GaitParameters parameters = {}) {
  auto gait = resolve_gait(parameters, skeleton.body_height());
  REQUIRE(gait.ok());
  return gait.value();
}

Walk walk_of(SharedSkeleton skeleton, const ResolvedGait& gait, std::optional<Curve<2>> path = std::nullopt,
             WalkEnds ends = {}) {
  auto walk = Walk::build(std::move(skeleton), gait, std::move(path), ends);
  REQUIRE(walk.ok());
  return std::move(walk).value();
}

int joint(const Skeleton& skeleton, std::string_view name) {
  const auto index = skeleton.find_joint(name);
  REQUIRE(index.has_value());
  return *index;
}

// A humanoid of other proportions than the Little's, in metres and H-Anim's frame: straight legs
// at rest, a short trunk, narrow hips.
SharedSkeleton long_legged() {
  const auto node = [](std::string name, glm::dvec3 centre, std::vector<RawJoint> children = {}) {
    RawJoint joint;
    joint.name = std::move(name);
    joint.centre = centre;
    joint.children = std::move(children);
    return joint;
  };
  const auto leg = [&](const std::string& side, double x) {
    RawJoint knee = node(side + "knee", {x, 0.52, 0.0}, {node(side + "ankle", {x, 0.08, 0.0}, {node(side + "midtarsal", {x, 0.0, 0.16})})});
    knee.limits[Axis::x] = AngleRange{0.0, 2.6};
    return node(side + "hip", {x, 1.0, 0.0}, {knee});
  };
  RawHumanoid raw;
  raw.name = "LongLegs";
  raw.roots.push_back(node("HumanoidRoot", {0.0, 1.02, 0.0},
                           {node("sacroiliac", {0.0, 1.0, 0.0}, {leg("l_", 0.09), leg("r_", -0.09)}),
                            node("vl5", {0.0, 1.1, 0.0}, {node("vt6", {0.0, 1.3, 0.0}, {node("skullbase", {0.0, 1.6, 0.0})})})}));
  auto built = Skeleton::build(raw);
  REQUIRE(built.ok());
  return std::make_shared<const Skeleton>(std::move(built).value());
}

// Frames of a walk, with the world pose of each.
struct Recording {
  std::vector<double> times;
  std::vector<Pose> poses;
  std::vector<WorldPose> worlds;
};

Recording record(const Walk& walk, double from, double to) {
  const Skeleton& skeleton = walk.skeleton();
  Recording recording;
  for (double time = from; time <= to; time += 1.0 / frame_rate) {
    Pose pose(skeleton);
    walk.sample(time, pose);
    WorldPose world(skeleton);
    forward_kinematics(skeleton, pose, world);
    recording.times.push_back(time);
    recording.poses.push_back(std::move(pose));
    recording.worlds.push_back(std::move(world));
  }
  return recording;
}

// A foot is down while its toe is as low as it stands at rest and does not move.
std::vector<bool> foot_down(const Recording& recording, const Skeleton& skeleton, int toe) {
  const double tolerance = 1e-7 * skeleton.body_height();
  const double standing = skeleton.rest_centres()[toe].y;
  std::vector<bool> down(recording.times.size(), false);
  for (std::size_t i = 1; i < down.size(); ++i) {
    const glm::dvec3& now = recording.worlds[i].positions[toe];
    const glm::dvec3& before = recording.worlds[i - 1].positions[toe];
    down[i] = now.y < standing + tolerance && glm::length(now - before) < tolerance;
  }
  return down;
}

// The furthest a toe moves while down.
double slide(const Recording& recording, const Skeleton& skeleton, int toe) {
  const auto down = foot_down(recording, skeleton, toe);
  glm::dvec3 planted(0.0);
  double furthest = 0.0;
  for (std::size_t i = 1; i < down.size(); ++i) {
    if (down[i] && !down[i - 1]) planted = recording.worlds[i - 1].positions[toe];
    if (down[i]) furthest = std::max(furthest, glm::length(recording.worlds[i].positions[toe] - planted));
  }
  return furthest;
}

// The times at which a foot comes down.
std::vector<double> strikes(const Recording& recording, const std::vector<bool>& down) {
  std::vector<double> times;
  for (std::size_t i = 2; i < down.size(); ++i) {
    if (down[i] && !down[i - 1]) times.push_back(recording.times[i]);
  }
  return times;
}

// The fastest any joint turns between two frames, rad/s.
double fastest_turn(const Recording& recording) {
  double fastest = 0.0;
  for (std::size_t i = 1; i < recording.poses.size(); ++i) {
    for (std::size_t j = 0; j < recording.poses[i].local_rotations.size(); ++j) {
      const double dot = std::abs(glm::dot(recording.poses[i - 1].local_rotations[j], recording.poses[i].local_rotations[j]));
      fastest = std::max(fastest, 2.0 * std::acos(std::min(1.0, dot)) * frame_rate);
    }
  }
  return fastest;
}

// The number of frames in which some joint is outside its limits.
std::size_t frames_outside_limits(const Recording& recording, const Skeleton& skeleton) {
  return static_cast<std::size_t>(std::count_if(recording.poses.begin(), recording.poses.end(), [&](const Pose& pose) {
    return first_limit_violation(skeleton, pose, 1e-9).has_value();
  }));
}

// Both toes planted without sliding, by 0.05% of body height.
void check_no_slide(const Recording& recording, const Skeleton& skeleton) {
  for (const char* toe : {"l_midtarsal", "r_midtarsal"}) {
    CHECK(slide(recording, skeleton, joint(skeleton, toe)) < 0.0005 * skeleton.body_height());
  }
}

double knee_flexion(const Skeleton& skeleton, const WorldPose& world, const std::string& side) {
  const glm::dvec3 thigh = world.positions[joint(skeleton, side + "knee")] - world.positions[joint(skeleton, side + "hip")];
  const glm::dvec3 shank = world.positions[joint(skeleton, side + "ankle")] - world.positions[joint(skeleton, side + "knee")];
  return std::atan2(glm::length(glm::cross(thigh, shank)), glm::dot(thigh, shank));
}

}  // namespace

TEST_CASE("a walk's measured step length, cadence and double support follow formulas 4.6-4.11", "[walk]") {
  for (const SharedSkeleton& skeleton : {little_humanoid(), long_legged()}) {
    const ResolvedGait gait = gait_for(*skeleton);
    const Walk walk = walk_of(skeleton, gait);
    const Recording recording = record(walk, 0.5, 0.5 + 3.0 * gait.cycle_time);
    const auto left_down = foot_down(recording, *skeleton, joint(*skeleton, "l_midtarsal"));
    const auto right_down = foot_down(recording, *skeleton, joint(*skeleton, "r_midtarsal"));
    const auto left_strikes = strikes(recording, left_down);
    const auto right_strikes = strikes(recording, right_down);
    REQUIRE(left_strikes.size() >= 2);
    REQUIRE(right_strikes.size() >= 2);
    const double cycle = left_strikes[1] - left_strikes[0];
    CHECK(cycle == Approx(gait.cycle_time).epsilon(0.01));
    CHECK(120.0 / cycle == Approx(gait.step_frequency).epsilon(0.01));  // steps per minute
    const auto toe_at = [&](double time, const char* name) {
      const auto i = static_cast<std::size_t>(std::lround((time - recording.times[0]) * frame_rate));
      return recording.worlds[i].positions[joint(*skeleton, name)];
    };
    const double step = std::abs(toe_at(right_strikes[0] + 0.01, "r_midtarsal").z - toe_at(left_strikes[0] + 0.01, "l_midtarsal").z);
    CHECK(std::fmod(step, 2.0 * gait.step_length) == Approx(gait.step_length).epsilon(0.01));
    std::size_t both = 0;
    for (std::size_t i = 0; i < left_down.size(); ++i) both += left_down[i] && right_down[i];
    CHECK(static_cast<double>(both) / static_cast<double>(left_down.size()) == Approx(gait.double_support_fraction).epsilon(0.01));
  }
}

TEST_CASE("pelvic rotation and tilt swing by their parameters", "[walk]") {
  GaitParameters parameters;
  parameters.pelvic_rotation = 4.0 * degree;
  parameters.pelvic_tilt = 6.0 * degree;
  const ResolvedGait gait = gait_for(*little_humanoid(), parameters);
  const Walk walk = walk_of(little_humanoid(), gait);
  const Recording recording = record(walk, 0.0, gait.cycle_time);
  double rotation = 0.0;
  double tilt = 0.0;
  for (const Pose& pose : recording.poses) {
    const glm::dvec3 euler = euler_from_rotation(pose.local_rotations[0]);  // Ry(rotation) Rz(tilt)
    CHECK(std::abs(euler.x) < 1e-9);
    rotation = std::max(rotation, std::abs(euler.y));
    tilt = std::max(tilt, std::abs(euler.z));
  }
  CHECK(rotation == Approx(4.0 * degree).margin(0.1 * degree));
  CHECK(tilt == Approx(6.0 * degree).margin(0.1 * degree));
}

TEST_CASE("a planted foot does not slide and no foot goes below the ground", "[walk]") {
  for (const SharedSkeleton& skeleton : {little_humanoid(), long_legged()}) {
    const ResolvedGait gait = gait_for(*skeleton);
    const Walk walk = walk_of(skeleton, gait);
    const Recording recording = record(walk, 0.0, 2.0 * gait.cycle_time);
    check_no_slide(recording, *skeleton);
    for (const char* ankle : {"l_ankle", "r_ankle"}) {  // nor, while the foot is flat, its ankle
      CHECK(slide(recording, *skeleton, joint(*skeleton, ankle)) < 0.0005 * skeleton->body_height());
    }
    double lowest = 0.0;  // the ground is y = 0
    for (const WorldPose& world : recording.worlds) {
      for (const char* name : {"l_ankle", "r_ankle", "l_midtarsal", "r_midtarsal"}) {
        lowest = std::min(lowest, world.positions[joint(*skeleton, name)].y);
      }
    }
    CHECK(lowest > -1e-9 * skeleton->body_height());
  }
}

TEST_CASE("a walk keeps every joint limit, the knees never hyperextend, and joints turn at bounded speed", "[walk]") {
  for (const SharedSkeleton& skeleton : {little_humanoid(), long_legged()}) {
    const ResolvedGait gait = gait_for(*skeleton);
    const Walk walk = walk_of(skeleton, gait);
    const Recording recording = record(walk, 0.0, 2.0 * gait.cycle_time);
    CHECK(frames_outside_limits(recording, *skeleton) == 0);
    for (const WorldPose& world : recording.worlds) {
      for (const char* side : {"l_", "r_"}) CHECK(knee_flexion(*skeleton, world, side) > 0.0);
    }
    CHECK(fastest_turn(recording) < 25.0);  // rad/s: no jumps (a human knee peaks near 8; these long steps are quicker)
  }
}

TEST_CASE("the knee flexes 50-70 degrees in swing and 10-25 degrees at loading response", "[walk]") {
  for (const SharedSkeleton& skeleton : {little_humanoid(), long_legged()}) {
    const ResolvedGait gait = gait_for(*skeleton);
    const Walk walk = walk_of(skeleton, gait);
    const Recording recording = record(walk, 0.0, gait.cycle_time);
    double swing_peak = 0.0;
    double loading_peak = 0.0;
    for (std::size_t i = 0; i < recording.times.size(); ++i) {
      const double flexion = knee_flexion(*skeleton, recording.worlds[i], "l_");
      const double phase = recording.times[i];  // the left heel strikes at 0
      if (phase > gait.stance_time) swing_peak = std::max(swing_peak, flexion);
      if (phase < 0.2 * gait.stance_time) loading_peak = std::max(loading_peak, flexion);
    }
    INFO(skeleton->name());
    CHECK(swing_peak / degree >= 50.0);
    CHECK(swing_peak / degree <= 70.0);
    CHECK(loading_peak / degree >= 10.0);
    CHECK(loading_peak / degree <= 25.0);
  }
}

TEST_CASE("a walk's pose depends on the time alone", "[walk]") {
  const ResolvedGait gait = gait_for(*little_humanoid());
  const Walk walk = walk_of(little_humanoid(), gait);
  const Walk again = walk_of(little_humanoid(), gait);
  Pose forward(*little_humanoid());
  Pose backward(*little_humanoid());
  for (double time : {0.3, 7.25, 1.0, 0.0}) {
    walk.sample(time, forward);
    walk.sample(13.0, backward);  // a frame far away in between changes nothing
    again.sample(time, backward);
    CHECK(forward.root_translation == backward.root_translation);
    CHECK(forward.local_rotations == backward.local_rotations);
  }
}

TEST_CASE("a walk along a curved path follows it, feet planted", "[walk]") {
  const SharedSkeleton little = little_humanoid();
  const double height = little->body_height();
  const std::vector<CurvePoint<2>> knots = {{0.0, 0.0}, {0.0, 4.0 * height}, {2.0 * height, 8.0 * height}, {6.0 * height, 10.0 * height}};
  auto path = Curve<2>::cardinal(knots);
  REQUIRE(path.ok());
  const ResolvedGait gait = gait_for(*little);
  const Walk walk = walk_of(little, gait, path.value());
  const double duration = path.value().length() / gait.velocity;
  const Recording recording = record(walk, 0.0, duration);
  for (std::size_t i = 0; i < recording.times.size(); i += 50) {
    const glm::dvec3 hips = recording.worlds[i].positions[joint(*little, "sacroiliac")];
    const CurvePoint<2> on_path = path.value().at_length(gait.velocity * recording.times[i]);
    CHECK(std::hypot(hips.x - on_path.x, hips.z - on_path.y) < 0.1 * height);
  }
  check_no_slide(recording, *little);
  CHECK(frames_outside_limits(recording, *little) == 0);  // turning as it goes, without a jump
  CHECK(fastest_turn(recording) < 25.0);
}

TEST_CASE("a walk along a path from elsewhere, in any heading, is the walk from the origin moved there", "[walk]") {
  const SharedSkeleton little = little_humanoid();
  const ResolvedGait gait = gait_for(*little);
  const Walk at_origin = walk_of(little, gait);
  const glm::dvec3 start(-3.0, 0.0, 25.0);
  const double heading = 0.75 * pi;  // about +Y, from +Z
  const glm::dquat turn = glm::angleAxis(heading, glm::dvec3(0.0, 1.0, 0.0));
  const glm::dvec3 ahead = turn * glm::dvec3(0.0, 0.0, 1.0);
  const std::vector<CurvePoint<2>> knots = {{start.x, start.z}, {start.x + ahead.x, start.z + ahead.z}};
  const Walk moved = walk_of(little, gait, Curve<2>::cardinal(knots).value());
  Pose expected(*little);
  Pose pose(*little);
  WorldPose expected_world(*little);
  WorldPose world(*little);
  for (double time : {0.0, 0.4, 1.3, 6.0}) {
    at_origin.sample(time, expected);
    moved.sample(time, pose);
    forward_kinematics(*little, expected, expected_world);
    forward_kinematics(*little, pose, world);
    for (std::size_t j = 0; j < little->joint_count(); ++j) {
      const glm::dvec3 should = start + turn * expected_world.positions[j];
      CHECK(glm::length(world.positions[j] - should) < 1e-9);
    }
  }
}

TEST_CASE("a walk needs legs", "[walk]") {
  RawHumanoid raw;
  raw.roots.push_back(RawJoint{});
  raw.roots[0].name = "HumanoidRoot";
  auto skeleton = Skeleton::build(raw);
  REQUIRE(skeleton.ok());
  auto walk = Walk::build(std::make_shared<const Skeleton>(std::move(skeleton).value()), gait_for(*little_humanoid()));
  REQUIRE_FALSE(walk.ok());
  CHECK(walk.error() == "the walk needs legs: no joint \"l_hip\" in humanoid \"\"");
}

TEST_CASE("a walk from standing to standing starts and stops still, without jumps or slides", "[walk]") {
  for (const SharedSkeleton& skeleton : {little_humanoid(), long_legged()}) {
    const ResolvedGait gait = gait_for(*skeleton);
    WalkEnds ends;
    ends.from_standing = true;
    ends.stop_after = 2.0;
    const Walk walk = walk_of(skeleton, gait, std::nullopt, ends);
    REQUIRE(walk.stop_time().has_value());
    const double stop = *walk.stop_time();
    CHECK(stop > 2.0);
    CHECK(stop < 2.0 + 2.0 * gait.cycle_time);
    const Recording recording = record(walk, -0.2, stop + 0.3);
    INFO(skeleton->name());

    // Standing before the start and after the stop: nothing moves.
    const auto at = [&](double time) -> const WorldPose& {
      return recording.worlds[static_cast<std::size_t>(std::lround((time + 0.2) * frame_rate))];
    };
    for (std::size_t j = 0; j < skeleton->joint_count(); ++j) {
      CHECK(glm::length(at(-0.1).positions[j] - at(0.0).positions[j]) < 1e-12);
      CHECK(glm::length(at(stop + 0.01).positions[j] - at(stop + 0.25).positions[j]) < 1e-12);
    }
    // The feet stand side by side at both ends.
    for (double time : {0.0, stop + 0.1}) {
      const glm::dvec3 left_foot = at(time).positions[joint(*skeleton, "l_ankle")];
      const glm::dvec3 right_foot = at(time).positions[joint(*skeleton, "r_ankle")];
      CHECK(std::abs(left_foot.z - right_foot.z) < 1e-9);
    }
    // It got somewhere, and the hips come to rest above the feet.
    const glm::dvec3 hips = at(stop + 0.1).positions[joint(*skeleton, "sacroiliac")];
    CHECK(hips.z > 2.0 * gait.step_length);
    CHECK(std::abs(hips.z - at(stop + 0.1).positions[joint(*skeleton, "l_ankle")].z) < 0.05 * skeleton->body_height());

    CHECK(frames_outside_limits(recording, *skeleton) == 0);
    CHECK(fastest_turn(recording) < 25.0);
    check_no_slide(recording, *skeleton);
    double lowest = 0.0;
    for (const WorldPose& world : recording.worlds) {
      for (const char* name : {"l_midtarsal", "r_midtarsal"}) lowest = std::min(lowest, world.positions[joint(*skeleton, name)].y);
    }
    CHECK(lowest > -1e-9 * skeleton->body_height());
  }
}

TEST_CASE("the hips start from rest and come to rest", "[walk]") {
  const SharedSkeleton little = little_humanoid();
  const ResolvedGait gait = gait_for(*little);
  WalkEnds ends;
  ends.from_standing = true;
  ends.stop_after = 1.5;
  const Walk walk = walk_of(little, gait, std::nullopt, ends);
  const auto root_at = [&](double time) {
    Pose pose(*little);
    walk.sample(time, pose);
    return pose.root_translation;
  };
  const double step = 1e-4;
  CHECK(glm::length(root_at(step) - root_at(0.0)) / step < 0.01 * gait.velocity);
  const double stop = *walk.stop_time();
  CHECK(glm::length(root_at(stop) - root_at(stop - step)) / step < 0.01 * gait.velocity);
  const double steady = 0.5 * (walk.start_duration() + 1.5);
  CHECK((root_at(steady + step) - root_at(steady)).z / step == Approx(gait.velocity).epsilon(0.2));
}

namespace {

// The knee flexion of the normative gait table (OpenSim's normal_gait, degrees over one cycle from
// the right heel strike): (fraction of the cycle, flexion in degrees).
std::vector<std::pair<double, double>> normative_knee() {
  std::ifstream file(STRIDER_TEST_DATA_DIR "/normal_gait.mot");
  REQUIRE(file.good());
  std::string line;
  while (std::getline(file, line) && line.rfind("endheader", 0) != 0) {}
  std::getline(file, line);  // column names: time, ..., knee_angle_r is the eighth
  std::vector<std::pair<double, double>> knee;
  while (std::getline(file, line)) {
    std::istringstream fields(line);
    std::vector<double> values;
    for (double value = 0.0; fields >> value;) values.push_back(value);
    if (values.size() >= 8) knee.emplace_back(values[0], -values[7]);  // OpenSim counts flexion negative
  }
  return knee;
}

}  // namespace

TEST_CASE("the knee's swing and loading-response peaks follow the normative gait table", "[walk]") {
  const auto table = normative_knee();
  REQUIRE(table.size() == 51);
  const auto peak_of = [](const auto& curve, double from, double to) {
    std::pair<double, double> peak{0.0, -1e9};
    for (const auto& [phase, flexion] : curve) {
      if (phase >= from && phase <= to && flexion > peak.second) peak = {phase, flexion};
    }
    return peak;
  };
  const auto normal_swing = peak_of(table, 0.0, 1.0);
  const auto normal_loading = peak_of(table, 0.0, 0.2);
  CHECK(normal_swing.second == Approx(58.25));
  CHECK(normal_loading.second == Approx(17.04));

  for (const SharedSkeleton& skeleton : {little_humanoid(), long_legged()}) {
    const ResolvedGait gait = gait_for(*skeleton);
    const Walk walk = walk_of(skeleton, gait);
    std::vector<std::pair<double, double>> ours;  // from the left heel strike, as the table's from the right
    Pose pose(*skeleton);
    WorldPose world(*skeleton);
    for (int i = 0; i <= 200; ++i) {
      walk.sample(gait.cycle_time * i / 200.0, pose);
      forward_kinematics(*skeleton, pose, world);
      ours.emplace_back(i / 200.0, knee_flexion(*skeleton, world, "l_") / degree);
    }
    const auto swing = peak_of(ours, 0.0, 1.0);
    const auto loading = peak_of(ours, 0.0, 0.2);
    INFO(skeleton->name());
    CHECK(std::abs(swing.second - normal_swing.second) < 8.0);
    CHECK(std::abs(swing.first - normal_swing.first) < 0.1);
    // The Little's knees cannot straighten past their rest bend of 18 degrees: more room here.
    CHECK(std::abs(loading.second - normal_loading.second) < 10.0);
  }
}

TEST_CASE("changing speed mid-walk blends over a step, without a jump or a slide", "[walk]") {
  for (const SharedSkeleton& skeleton : {little_humanoid(), long_legged()}) {
    const ResolvedGait normal = gait_for(*skeleton);
    GaitParameters faster;
    faster.step_frequency = 130.0;
    GaitParameters slower;
    slower.step_frequency = 90.0;
    const std::vector<GaitChange> changes = {{2.0, gait_for(*skeleton, faster)}, {4.0, gait_for(*skeleton, slower)}};
    WalkEnds ends;
    ends.from_standing = true;
    ends.stop_after = 7.0;
    auto built = Walk::build(skeleton, normal, std::nullopt, ends, changes);
    REQUIRE(built.ok());
    const Walk& walk = built.value();
    const Recording recording = record(walk, 0.0, *walk.stop_time() + 0.2);
    INFO(skeleton->name());

    // The hips' speed, averaged over a whole cycle, is each gait's in turn.
    const auto speed_between = [&](double from, double to) {
      const auto at = [&](double time) { return recording.worlds[static_cast<std::size_t>(std::lround(time * frame_rate))].positions[0]; };
      return (at(to).z - at(from).z) / (to - from);
    };
    CHECK(speed_between(0.8, 0.8 + normal.cycle_time) == Approx(normal.velocity).epsilon(0.01));
    CHECK(speed_between(3.0, 3.0 + changes[0].gait.cycle_time) == Approx(changes[0].gait.velocity).epsilon(0.01));
    CHECK(speed_between(5.2, 5.2 + changes[1].gait.cycle_time) == Approx(changes[1].gait.velocity).epsilon(0.01));

    CHECK(frames_outside_limits(recording, *skeleton) == 0);
    CHECK(fastest_turn(recording) < 25.0);
    check_no_slide(recording, *skeleton);
  }
}

TEST_CASE("gait changes out of order are refused", "[walk]") {
  const ResolvedGait gait = gait_for(*little_humanoid());
  const std::vector<GaitChange> changes = {{3.0, gait}, {2.0, gait}};
  auto walk = Walk::build(little_humanoid(), gait, std::nullopt, {}, changes);
  REQUIRE_FALSE(walk.ok());
  CHECK(walk.error() == "gait changes must come in order, each after the walk's start and the change before");
}
