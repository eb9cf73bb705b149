#include "strider/motion/walk.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/gait_analysis.h"
#include "test_humanoids.h"

using namespace strider::motion;
using strider::motion::testing::long_legged;
using strider::motion::testing::walking_humanoids;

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

GaitAnalysis analysis_of(const Walk& walk) {
  auto analysis = analyse_walk(walk);
  REQUIRE(analysis.ok());
  return std::move(analysis).value();
}

// Frames of a walk: the pose, its forward kinematics, the contacts the walk reports and where the
// feet's heels and balls are.
struct Recording {
  std::vector<double> times;
  std::vector<Pose> poses;
  std::vector<WorldPose> worlds;
  std::vector<FootContacts> contacts;
  std::vector<std::array<ContactPoints, 2>> points;
};

Recording record(const Walk& walk, double from, double to, double rate = frame_rate) {
  const Skeleton& skeleton = walk.skeleton();
  Recording recording;
  const auto frames = static_cast<std::size_t>(std::floor((to - from) * rate + 1e-9)) + 1;
  for (std::size_t frame = 0; frame < frames; ++frame) {
    const double time = from + static_cast<double>(frame) / rate;
    Pose pose(skeleton);
    FootContacts contacts;
    walk.sample(time, pose, contacts);
    WorldPose world(skeleton);
    forward_kinematics(skeleton, pose, world);
    recording.points.push_back({contact_points(walk.foot(0), world), contact_points(walk.foot(1), world)});
    recording.times.push_back(time);
    recording.poses.push_back(std::move(pose));
    recording.worlds.push_back(std::move(world));
    recording.contacts.push_back(contacts);
  }
  return recording;
}

bool on_ground(const FootContact& contact) { return contact.heel || contact.ball; }

// The times at which a foot's heel strikes: its first contact after a swing.
std::vector<double> strikes(const Recording& recording, int side) {
  std::vector<double> times;
  for (std::size_t i = 1; i < recording.times.size(); ++i) {
    if (on_ground(recording.contacts[i][side]) && !on_ground(recording.contacts[i - 1][side])) {
      CHECK(recording.contacts[i][side].heel);
      CHECK_FALSE(recording.contacts[i][side].ball);
      times.push_back(recording.times[i]);
    }
  }
  return times;
}

// A reported contact is where it says: a point down lies at its rest height above the ground and
// does not move (by 0.05% of body height) until it lifts; no point is ever below the ground. A
// foot goes heel, flat, ball, swing, and again.
void check_contacts(const Walk& walk, const Recording& recording) {
  const Skeleton& skeleton = walk.skeleton();
  const double height = skeleton.body_height();
  double deepest = 0.0;
  double furthest = 0.0;
  for (int side = 0; side < 2; ++side) {
    const glm::dvec3 ankle = skeleton.rest_centres()[walk.foot(side).ankle];
    const double rest[2] = {ankle.y + walk.foot(side).heel.y, ankle.y + walk.foot(side).ball.y};
    glm::dvec3 planted[2]{};
    for (std::size_t i = 0; i < recording.times.size(); ++i) {
      const FootContact& contact = recording.contacts[i][side];
      const glm::dvec3 points[2] = {recording.points[i][side].heel, recording.points[i][side].ball};
      const bool down[2] = {contact.heel, contact.ball};
      for (int point = 0; point < 2; ++point) {
        deepest = std::max(deepest, rest[point] - points[point].y);
        if (!down[point]) continue;
        CHECK(points[point].y == Approx(rest[point]).margin(1e-9 * height));
        const bool touched_down = i == 0 || !(point == 0 ? recording.contacts[i - 1][side].heel : recording.contacts[i - 1][side].ball);
        if (touched_down) planted[point] = points[point];
        furthest = std::max(furthest, glm::length(points[point] - planted[point]));
      }
      if (i > 0) {
        const FootContact& before = recording.contacts[i - 1][side];
        // From a swing only the heel lands; the ball leaves last.
        if (!on_ground(before) && on_ground(contact)) CHECK(contact.heel);
        if (on_ground(before) && !on_ground(contact)) CHECK(before.ball);
      }
    }
  }
  CHECK(deepest < 1e-9 * height);
  CHECK(furthest < 0.0005 * height);
}

// Per frame, the fastest any joint turns, rad/s.
double fastest_turn(const Recording& recording) {
  double fastest = 0.0;
  const double rate = 1.0 / (recording.times[1] - recording.times[0]);
  for (std::size_t i = 1; i < recording.poses.size(); ++i) {
    for (std::size_t j = 0; j < recording.poses[i].local_rotations.size(); ++j) {
      const glm::dquat turn = glm::conjugate(recording.poses[i - 1].local_rotations[j]) * recording.poses[i].local_rotations[j];
      fastest = std::max(fastest, 2.0 * std::asin(std::min(1.0, glm::length(glm::dvec3(turn.x, turn.y, turn.z)))) * rate);
    }
  }
  return fastest;
}

// The largest change of any joint's angular velocity from one frame to the next, rad/s: at a high
// frame rate this is small for motion continuous in rate, and stays at the size of the jump at a
// kink, however fine the frames.
double largest_rate_change(const Recording& recording) {
  const double rate = 1.0 / (recording.times[1] - recording.times[0]);
  const auto velocity = [&](std::size_t i, std::size_t j) {
    glm::dquat turn = glm::conjugate(recording.poses[i - 1].local_rotations[j]) * recording.poses[i].local_rotations[j];
    if (turn.w < 0.0) turn = -turn;
    const glm::dvec3 axis(turn.x, turn.y, turn.z);
    const double sine = glm::length(axis);
    return sine < 1e-15 ? glm::dvec3(0.0) : axis * (2.0 * std::asin(std::min(1.0, sine)) / sine * rate);
  };
  double largest = 0.0;
  for (std::size_t i = 2; i < recording.poses.size(); ++i) {
    for (std::size_t j = 0; j < recording.poses[i].local_rotations.size(); ++j) {
      largest = std::max(largest, glm::length(velocity(i, j) - velocity(i - 1, j)));
    }
  }
  return largest;
}

// The number of frames in which some joint is outside its limits.
std::size_t frames_outside_limits(const Recording& recording, const Skeleton& skeleton) {
  return static_cast<std::size_t>(std::count_if(recording.poses.begin(), recording.poses.end(), [&](const Pose& pose) {
    return first_limit_violation(skeleton, pose, 1e-9).has_value();
  }));
}

double knee_flexion(const Skeleton& skeleton, const WorldPose& world, const std::string& side) {
  const glm::dvec3 thigh = world.positions[joint(skeleton, side + "knee")] - world.positions[joint(skeleton, side + "hip")];
  const glm::dvec3 shank = world.positions[joint(skeleton, side + "ankle")] - world.positions[joint(skeleton, side + "knee")];
  return std::atan2(glm::length(glm::cross(thigh, shank)), glm::dot(thigh, shank));
}

// Every check a walk of any kind must pass: contacts where they are said to be, no slide, no
// ground penetration, joint limits kept, knees never hyperextended, no jumps.
void check_walk(const Walk& walk, const Recording& recording) {
  const Skeleton& skeleton = walk.skeleton();
  check_contacts(walk, recording);
  CHECK(frames_outside_limits(recording, skeleton) == 0);
  double least_knee = pi;
  for (const WorldPose& world : recording.worlds) {
    for (const char* side : {"l_", "r_"}) least_knee = std::min(least_knee, knee_flexion(skeleton, world, side));
  }
  CHECK(least_knee > 1.4 * degree);
  CHECK(fastest_turn(recording) < 25.0);  // rad/s: no jumps
}

}  // namespace

TEST_CASE("a walk's step length, cadence and double support, measured from its contacts, follow formulas 4.6-4.11", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
    for (double frequency : {90.0, 110.0, 130.0}) {
      GaitParameters parameters;
      parameters.step_frequency = frequency;
      const ResolvedGait gait = gait_for(*skeleton, parameters);
      const Walk walk = walk_of(skeleton, gait);
      const Recording recording = record(walk, 0.5, 0.5 + 3.0 * gait.cycle_time);
      INFO(skeleton->name() << " at " << frequency << " steps/min");
      const auto left = strikes(recording, 0);
      const auto right = strikes(recording, 1);
      REQUIRE(left.size() >= 2);
      REQUIRE(right.size() >= 2);
      const double cycle = left[1] - left[0];
      CHECK(cycle == Approx(gait.cycle_time).epsilon(0.01));
      CHECK(120.0 / cycle == Approx(gait.step_frequency).epsilon(0.01));
      const auto heel_at = [&](double time, int side) {
        const auto i = static_cast<std::size_t>(std::lround((time - recording.times[0]) * frame_rate));
        return side == 0 ? recording.points[i][0].heel : recording.points[i][1].heel;
      };
      const double step = heel_at(*std::upper_bound(right.begin(), right.end(), left[0]), 1).z - heel_at(left[0], 0).z;
      CHECK(step == Approx(gait.step_length).epsilon(0.01));
      std::size_t both = 0;
      for (const FootContacts& contacts : recording.contacts) both += on_ground(contacts[0]) && on_ground(contacts[1]);
      CHECK(static_cast<double>(both) / static_cast<double>(recording.contacts.size()) ==
            Approx(gait.double_support_fraction).epsilon(0.01));
      check_walk(walk, recording);
    }
  }
}

TEST_CASE("a stance rolls over the three rockers: heel strike toes up, foot flat, heel-off, toe-off", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
    const ResolvedGait gait = gait_for(*skeleton);
    const Walk walk = walk_of(skeleton, gait);
    const Recording recording = record(walk, 0.0, gait.cycle_time, 4000.0);
    INFO(skeleton->name());
    // The left heel strikes at time 0 with the foot pitched toes up, the ball in the air.
    const glm::dvec3 sole = recording.points[0][0].ball - recording.points[0][0].heel;
    const glm::dvec3 rest_sole = walk.foot(0).ball - walk.foot(0).heel;
    const double pitch = std::atan2(sole.y, std::hypot(sole.x, sole.z)) - std::atan2(rest_sole.y, std::hypot(rest_sole.x, rest_sole.z));
    CHECK(pitch / degree == Approx(19.0).margin(0.5));
    CHECK(recording.contacts[0][0].heel);
    CHECK_FALSE(recording.contacts[0][0].ball);
    const auto first = [&](auto&& holds) {
      for (std::size_t i = 0; i < recording.times.size(); ++i) {
        if (holds(recording.contacts[i][0])) return recording.times[i] / gait.cycle_time;
      }
      return 1.0;
    };
    const double foot_flat = first([](const FootContact& c) { return c.heel && c.ball; });
    const double heel_off = first([](const FootContact& c) { return !c.heel && c.ball; });
    const double toe_off = first([](const FootContact& c) { return !c.heel && !c.ball; });
    CHECK(foot_flat == Approx(0.098).margin(0.02));  // normal: 8-12% of the cycle
    CHECK(heel_off > 0.25);                          // normal: 30-35%
    CHECK(heel_off < 0.40);
    CHECK(toe_off == Approx(gait.stance_time / gait.cycle_time).margin(0.001));
    CHECK(walk.foot_flat_time() / gait.cycle_time == Approx(foot_flat).margin(0.001));
    CHECK(walk.heel_off_time() / gait.cycle_time == Approx(heel_off).margin(0.001));
  }
}

TEST_CASE("the feet's contact points are the skeleton's sites where it has them, else derived from the foot's joints", "[walk]") {
  const FootPoints derived = walk_of(long_legged(), gait_for(*long_legged())).foot(0);
  CHECK_FALSE(derived.heel_site.has_value());
  CHECK_FALSE(derived.ball_site.has_value());
  CHECK(derived.ball == glm::dvec3(0.0, -0.08, 0.16));  // the midtarsal joint, on the ground
  CHECK(derived.heel.z == Approx(-heel_behind_ankle * 0.16));
  CHECK(derived.heel.y == Approx(-0.08));

  const SharedSkeleton with_sites = long_legged(true);
  const Walk walk = walk_of(with_sites, gait_for(*with_sites));
  const FootPoints& sited = walk.foot(1);
  REQUIRE(sited.heel_site.has_value());
  REQUIRE(sited.ball_site.has_value());
  CHECK(with_sites->sites()[static_cast<std::size_t>(*sited.heel_site)].name == "r_calcaneus_posterior_pt");
  CHECK(sited.heel.z == Approx(-0.07));
  CHECK(sited.ball.z == Approx(0.14));  // between the first and fifth metatarsal heads
  CHECK(sited.ball.x == Approx(0.0).margin(1e-12));
  // The walk strikes on that heel: where the heel site is at the strike, it stays.
  Pose pose(*with_sites);
  WorldPose world(*with_sites);
  walk.sample(0.0, pose);
  forward_kinematics(*with_sites, pose, world);
  const glm::dvec3 heel = site_position(*with_sites, world, *walk.foot(0).heel_site);
  walk.sample(0.05, pose);
  forward_kinematics(*with_sites, pose, world);
  CHECK(glm::length(site_position(*with_sites, world, *walk.foot(0).heel_site) - heel) < 1e-9);
  CHECK(heel.y == Approx(0.0).margin(1e-9));
}

TEST_CASE("every joint angle is continuous in rate through contact, foot flat, heel-off, toe-off and the swing", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
    const ResolvedGait gait = gait_for(*skeleton);
    const Walk walk = walk_of(skeleton, gait);
    INFO(skeleton->name());
    // A whole cycle at 20000 frames/s: here the rate changes by some 0.07 rad/s from frame to frame
    // at most; a kink of 0.1 rad/s (6 degrees/s) would show whole (a swing leaving 5% too fast does).
    const Recording recording = record(walk, 0.0, gait.cycle_time, 20000.0);
    CHECK(largest_rate_change(recording) < 0.1);
  }
}

TEST_CASE("the knee is near straight at the strike and in terminal stance, flexes to stance_knee_flexion from rest in loading response", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
    for (double loading : {0.0, 15.0, 25.0}) {
      GaitParameters parameters;
      parameters.stance_knee_flexion = loading * degree;
      const GaitAnalysis analysis = analysis_of(walk_of(skeleton, gait_for(*skeleton, parameters)));
      INFO(skeleton->name() << " with stance_knee_flexion " << loading);
      CHECK(analysis.knee_loading_peak == Approx(loading).margin(2.0));  // degrees from rest
      CHECK(analysis.knee_at_contact < 5.0);
      CHECK(analysis.knee_late_stance < 8.0);
    }
  }
}

TEST_CASE("the walk's figures are a human walk's on every humanoid the project ships or tests with", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
    const ResolvedGait gait = gait_for(*skeleton);
    const GaitAnalysis analysis = analysis_of(walk_of(skeleton, gait));
    INFO(skeleton->name());
    // Against OpenSim's normal gait, from rest (the Little's knees rest bent 18 degrees).
    CHECK(analysis.knee.r >= 0.9);
    CHECK(analysis.knee.rms <= 8.0);
    CHECK(analysis.hip.r >= 0.85);
    CHECK(analysis.ankle.r >= 0.85);
    for (const FootEvents& events : analysis.events) {
      CHECK(events.heel_off >= 0.25);
      CHECK(events.heel_off <= 0.40);
      CHECK(events.toe_off == Approx(gait.stance_time / gait.cycle_time).margin(0.002));
    }
    CHECK(analysis.foot_pitch_at_contact >= 10.0);
    CHECK(analysis.pelvis_vertical >= 0.02);
    CHECK(analysis.pelvis_vertical <= 0.04);
    CHECK(analysis.peak_joint_speed <= 600.0);  // degrees/s
    CHECK(analysis.step_width == Approx(default_step_width_fraction).margin(0.002));
    CHECK(analysis.knee_swing_peak == Approx(58.0).margin(2.0));
    CHECK(analysis.knee_swing_peak_phase == Approx(0.74).margin(0.03));
    CHECK(analysis.cadence == Approx(gait.step_frequency).epsilon(0.005));
  }
  // The Little's knee in late stance, as a reviewer measures it (the angle between thigh and
  // shank, its rest bend included).
  const SharedSkeleton little = little_humanoid();
  const GaitAnalysis analysis = analysis_of(walk_of(little, gait_for(*little)));
  const double rest_bend = std::acos(glm::dot(glm::normalize(little->rest_offsets()[joint(*little, "l_knee")]),
                                              glm::normalize(little->rest_offsets()[joint(*little, "l_ankle")])));
  CHECK(analysis.knee_late_stance + rest_bend / degree <= 25.0);
}

TEST_CASE("the pelvis rides 2-4% of body height at normal speeds, more with speed, never beyond 6%", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
    double previous = 0.0;
    for (double frequency : {60.0, 80.0, 100.0, 110.0, 120.0, 140.0, 160.0, 175.0, 181.0}) {
      GaitParameters parameters;
      parameters.step_frequency = frequency;
      const GaitAnalysis analysis = analysis_of(walk_of(skeleton, gait_for(*skeleton, parameters)));
      INFO(skeleton->name() << " at " << frequency << " steps/min");
      CHECK(analysis.pelvis_vertical <= 0.06);
      if (frequency >= 100.0 && frequency <= 120.0) {
        CHECK(analysis.pelvis_vertical >= 0.02);
        CHECK(analysis.pelvis_vertical <= 0.04);
      }
      if (frequency >= 100.0) CHECK(analysis.pelvis_vertical >= previous - 0.001);
      previous = analysis.pelvis_vertical;
    }
  }
}

TEST_CASE("the feet walk their step width apart, near the line of progression", "[walk]") {
  const SharedSkeleton little = little_humanoid();
  for (double width : {0.0, 0.04, 0.12}) {
    GaitParameters parameters;
    parameters.step_width = width * little->body_height();
    const Walk walk = walk_of(little, gait_for(*little, parameters));
    INFO("step width " << width);
    CHECK(analysis_of(walk).step_width == Approx(width).margin(0.001));
    check_walk(walk, record(walk, 0.0, walk.gait().cycle_time));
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

TEST_CASE("the swing side's hip drops most just after the other foot's toe-off, level again by mid-stance", "[walk]") {
  const ResolvedGait gait = gait_for(*little_humanoid());
  const Walk walk = walk_of(little_humanoid(), gait);
  Pose pose(*little_humanoid());
  const auto tilt_at = [&](double phase) {
    walk.sample(phase * gait.cycle_time, pose);
    return euler_from_rotation(pose.local_rotations[0]).z;  // > 0: the left hip up, the right (swinging) down
  };
  double deepest = 0.0;
  double deepest_at = 0.0;
  for (int i = 0; i <= 100; ++i) {
    const double phase = 0.5 * i / 100.0;
    if (tilt_at(phase) > deepest) deepest = tilt_at(phase), deepest_at = phase;
  }
  CHECK(deepest == Approx(gait.pelvic_tilt).margin(1e-3));
  CHECK(deepest_at == Approx(gait.double_support_time / gait.cycle_time + 0.04).margin(0.01));  // normal: 16%
  CHECK(std::abs(tilt_at(0.40)) < 1e-12);
  CHECK(tilt_at(0.5 + deepest_at) == Approx(-deepest).margin(1e-9));  // and the left, swinging, in the other step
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
  check_walk(walk, recording);  // turning as it goes, without a jump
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

TEST_CASE("a gait's walks on any path take its straight walk's swing fit, whatever builds came before", "[walk]") {
  const SharedSkeleton little = little_humanoid();
  const SharedSkeleton twin = std::make_shared<const Skeleton>(*little);  // the same humanoid, cached apart
  const double height = little->body_height();
  GaitParameters parameters;
  parameters.step_frequency = 107.3;  // a gait no other test walks, so that the first build fits it
  const ResolvedGait gait = gait_for(*little, parameters);
  const std::vector<CurvePoint<2>> knots = {{0.0, 0.0}, {0.0, 4.0 * height}, {2.0 * height, 8.0 * height}};
  const Curve<2> path = Curve<2>::cardinal(knots).value();
  const Walk curved_first = walk_of(little, gait, path);       // fits on the straight walk
  const Walk straight = walk_of(little, gait);                 // takes the fit
  const Walk twin_straight = walk_of(twin, gait);              // fits again, for the twin
  const Walk twin_curved = walk_of(twin, gait, path);          // takes the twin's fit
  Pose expected(*little);
  Pose pose(*little);
  for (double time : {0.0, 0.45, 1.3, 4.0}) {
    curved_first.sample(time, expected);
    twin_curved.sample(time, pose);
    CHECK(pose.root_translation == expected.root_translation);
    CHECK(pose.local_rotations == expected.local_rotations);
    straight.sample(time, expected);
    twin_straight.sample(time, pose);
    CHECK(pose.root_translation == expected.root_translation);
    CHECK(pose.local_rotations == expected.local_rotations);
  }
}

TEST_CASE("walks of several humanoids built in turn each walk as their humanoid's first walk did", "[walk]") {
  const SharedSkeleton little = little_humanoid();
  const ResolvedGait little_gait = gait_for(*little);
  std::optional<Walk> little_first = walk_of(little, little_gait);
  std::optional<Walk> long_first = walk_of(long_legged(), gait_for(*long_legged()));
  Pose expected(*little);
  Pose pose(*little);
  const auto check_same = [&](const Walk& walk, const Walk& first) {
    for (double time : {0.0, 0.45, 1.3, 4.0}) {
      first.sample(time, expected);
      walk.sample(time, pose);
      CHECK(pose.root_translation == expected.root_translation);
      CHECK(pose.local_rotations == expected.local_rotations);
    }
  };
  check_same(walk_of(little, little_gait), *little_first);  // while both humanoids walk
  const Walk little_again = walk_of(little, little_gait);
  little_first.reset();
  long_first.reset();
  // The long-legged humanoid has gone with its walk; a copy of the Little, wherever it lies, is read anew.
  const SharedSkeleton copy = std::make_shared<const Skeleton>(*little);
  check_same(walk_of(copy, gait_for(*copy)), little_again);
}

TEST_CASE("a humanoid goes with its last walk: no cache keeps it", "[walk]") {
  SharedSkeleton skeleton = std::make_shared<const Skeleton>(*little_humanoid());
  const std::weak_ptr<const Skeleton> watched = skeleton;
  std::optional<Walk> walk = walk_of(skeleton, gait_for(*skeleton));
  std::optional<Walk> another = walk_of(skeleton, gait_for(*skeleton));  // shares what the first read of it
  skeleton.reset();
  walk.reset();
  CHECK_FALSE(watched.expired());  // `another` walks it still
  another.reset();
  CHECK(watched.expired());
}

TEST_CASE("a walk needs legs and feet", "[walk]") {
  RawHumanoid raw;
  raw.roots.push_back(RawJoint{});
  raw.roots[0].name = "HumanoidRoot";
  auto skeleton = Skeleton::build(raw);
  REQUIRE(skeleton.ok());
  auto walk = Walk::build(std::make_shared<const Skeleton>(std::move(skeleton).value()), gait_for(*little_humanoid()));
  REQUIRE_FALSE(walk.ok());
  CHECK(walk.error() == "the walk needs legs: no joint \"l_hip\" in humanoid \"\"");

  // Legs whose ankles have nothing below them and no sites: no ball to roll over.
  RawHumanoid footless = long_legged()->to_raw();
  for (RawJoint& leg : footless.roots[0].children[0].children) leg.children[0].children[0].children.clear();
  auto built = Skeleton::build(footless);
  REQUIRE(built.ok());
  auto no_feet = Walk::build(std::make_shared<const Skeleton>(std::move(built).value()), gait_for(*long_legged()));
  REQUIRE_FALSE(no_feet.ok());
  CHECK(no_feet.error() ==
        "the walk needs feet: the l_ankle of humanoid \"LongLegs\" has no joint below it and no site for the ball of the foot");
}

TEST_CASE("a walk from standing to standing starts and stops still, without jumps or slides", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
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

    // Standing before the start and after the stop: nothing moves, both feet flat.
    const auto at = [&](double time) { return static_cast<std::size_t>(std::lround((time + 0.2) * frame_rate)); };
    for (std::size_t j = 0; j < skeleton->joint_count(); ++j) {
      CHECK(glm::length(recording.worlds[at(-0.1)].positions[j] - recording.worlds[at(0.0)].positions[j]) < 1e-12);
      CHECK(glm::length(recording.worlds[at(stop + 0.01)].positions[j] - recording.worlds[at(stop + 0.25)].positions[j]) < 1e-12);
    }
    for (double time : {0.0, stop + 0.1}) {
      for (int side = 0; side < 2; ++side) {
        CHECK(recording.contacts[at(time)][side].heel);
        CHECK(recording.contacts[at(time)][side].ball);
      }
      // The feet stand side by side.
      const WorldPose& world = recording.worlds[at(time)];
      CHECK(std::abs(world.positions[joint(*skeleton, "l_ankle")].z - world.positions[joint(*skeleton, "r_ankle")].z) < 1e-9);
    }
    // It got somewhere, and the hips come to rest above the feet.
    const glm::dvec3 hips = recording.worlds[at(stop + 0.1)].positions[joint(*skeleton, "sacroiliac")];
    CHECK(hips.z > 2.0 * gait.step_length);
    CHECK(std::abs(hips.z - recording.worlds[at(stop + 0.1)].positions[joint(*skeleton, "l_ankle")].z) <
          0.05 * skeleton->body_height());
    check_walk(walk, recording);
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

TEST_CASE("changing speed mid-walk blends over a step, without a jump or a slide", "[walk]") {
  for (const SharedSkeleton& skeleton : walking_humanoids()) {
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
    check_walk(walk, recording);
  }
}

TEST_CASE("gait changes out of order are refused", "[walk]") {
  const ResolvedGait gait = gait_for(*little_humanoid());
  const std::vector<GaitChange> changes = {{3.0, gait}, {2.0, gait}};
  auto walk = Walk::build(little_humanoid(), gait, std::nullopt, {}, changes);
  REQUIRE_FALSE(walk.ok());
  CHECK(walk.error() == "gait changes must come in order, each after the walk's start and the change before");
}

TEST_CASE("a trailing leg short of its foot keeps its knee continuous through toe-off", "[walk]") {
  // LongLegs with the ball 10 cm ahead of the ankle rather than 16 (6% of its height, a human's 8%):
  // at toe-off the hip is 1.006 times as far from the planted ball as the leg and the foot reach, so
  // through pre-swing the leg is short of its foot. It keeps its knee's least flexion there as in
  // the swing that follows: no jump of the knee from straight to that flexion at toe-off.
  RawHumanoid raw = long_legged()->to_raw();
  for (RawJoint& leg : raw.roots[0].children[0].children) leg.children[0].children[0].children[0].centre.z = 0.10;
  auto built = Skeleton::build(raw);
  REQUIRE(built.ok());
  const SharedSkeleton skeleton = std::make_shared<const Skeleton>(std::move(built).value());
  const Walk walk = walk_of(skeleton, gait_for(*skeleton));
  const double cycle = walk.gait().cycle_time;
  const Recording fine = record(walk, 0.0, cycle, 20000.0);
  // A jump turns a joint as far between frames however fine they are; a rate does not.
  CHECK(fastest_turn(fine) <= 1.5 * fastest_turn(record(walk, 0.0, cycle, 5000.0)));
  double least_knee = pi;
  for (const WorldPose& world : fine.worlds) {
    for (const char* side : {"l_", "r_"}) least_knee = std::min(least_knee, knee_flexion(*skeleton, world, side));
  }
  CHECK(least_knee > 1.4 * degree);
}

TEST_CASE("a walk's memory grows by about one walk per gait change", "[walk][memory]") {
  const SharedSkeleton skeleton = little_humanoid();
  const ResolvedGait gait = gait_for(*skeleton);
  const std::size_t heap = walk_of(skeleton, gait).memory_bytes();
  CHECK(heap > 1000);  // curves of strides and swings, limb chains
  const std::size_t one = sizeof(Walk) + heap;
  GaitParameters faster;
  faster.step_frequency = 130.0;
  std::vector<GaitChange> changes;
  for (int i = 0; i < 4; ++i) changes.push_back({2.0 + 2.0 * i, gait_for(*skeleton, faster)});
  auto changed = Walk::build(skeleton, gait, std::nullopt, {}, changes);
  REQUIRE(changed.ok());
  // Each change holds the next gait's walk (the object and its heap) and the swing of the step it
  // takes over in.
  const double ratio = static_cast<double>(sizeof(Walk) + changed.value().memory_bytes()) / static_cast<double>(one);
  CHECK(ratio > 4.5);
  CHECK(ratio < 6.5);
}

namespace {

// How far apart two walks' poses and contacts are over [from, to], sampled at 97 frames/s: the
// largest difference of a root coordinate or rotation component, and the frames whose contacts differ.
struct Difference {
  double largest = 0.0;
  int contacts = 0;
};

Difference difference_between(const Walk& a, const Walk& b, double from, double to) {
  Pose pose_a(a.skeleton());
  Pose pose_b(b.skeleton());
  FootContacts contacts_a;
  FootContacts contacts_b;
  Difference difference;
  for (double time = from; time <= to; time += 1.0 / 97.0) {
    a.sample(time, pose_a, contacts_a);
    b.sample(time, pose_b, contacts_b);
    for (int i = 0; i < 3; ++i) {
      difference.largest = std::max(difference.largest, std::abs(pose_a.root_translation[i] - pose_b.root_translation[i]));
    }
    for (std::size_t j = 0; j < pose_a.local_rotations.size(); ++j) {
      for (int i = 0; i < 4; ++i) {
        difference.largest = std::max(difference.largest, std::abs(pose_a.local_rotations[j][i] - pose_b.local_rotations[j][i]));
      }
    }
    for (int side = 0; side < 2; ++side) {
      if (contacts_a[side].heel != contacts_b[side].heel || contacts_a[side].ball != contacts_b[side].ball) ++difference.contacts;
    }
  }
  return difference;
}

}  // namespace

TEST_CASE("a walk given its gait changes one at a time samples as the walk built with them all", "[walk][changes]") {
  const SharedSkeleton skeleton = little_humanoid();
  const ResolvedGait normal = gait_for(*skeleton);
  GaitParameters faster;
  faster.step_frequency = 130.0;
  GaitParameters slower;
  slower.step_frequency = 90.0;
  slower.step_width = 0.15;
  const std::array<CurvePoint<2>, 4> route = {CurvePoint<2>(0.0, 0.0), CurvePoint<2>(1.0, 8.0), CurvePoint<2>(-3.0, 16.0),
                                              CurvePoint<2>(-4.0, 30.0)};
  auto path = Curve<2>::cardinal(route);
  REQUIRE(path.ok());
  // Stopping after the changes, and before the last (which puts the stop off); from standing or under way.
  for (const double stop : {12.0, 4.0}) {
    WalkEnds ends;
    ends.from_standing = stop > 5.0;
    ends.stop_after = stop;
    INFO("stop after " << stop);
    auto first = Walk::build(skeleton, normal, path.value(), ends);
    REQUIRE(first.ok());
    std::vector<Walk> walks = {std::move(first).value()};
    std::vector<GaitChange> changes;
    for (int i = 0; i < 5; ++i) {
      // The third change comes as early as the walk allows, right after the second's step.
      const double time = i == 2 ? walks.back().changes_from() : 1.3 + 1.7 * i;
      changes.push_back({time, gait_for(*skeleton, i % 2 == 0 ? faster : slower)});
      auto changed = walks.back().with_change(changes.back());
      REQUIRE(changed.ok());
      walks.push_back(std::move(changed).value());
    }
    auto all = Walk::build(skeleton, normal, path.value(), ends, changes);
    REQUIRE(all.ok());
    const Walk& built = all.value();
    const Walk& appended = walks.back();
    CHECK(appended.changes_from() == built.changes_from());
    REQUIRE(appended.stop_time().has_value());
    CHECK(*appended.stop_time() == *built.stop_time());
    const Difference difference = difference_between(appended, built, -1.0, *built.stop_time() + 1.0);
    CHECK(difference.largest <= 1e-12);
    CHECK(difference.contacts == 0);

    // The walks it was made from are as they were: the gaits they share are not changed.
    auto two = Walk::build(skeleton, normal, path.value(), ends, std::span(changes).first(2));
    REQUIRE(two.ok());
    CHECK(walks[2].stop_time() == two.value().stop_time());
    CHECK(difference_between(walks[2], two.value(), -1.0, *two.value().stop_time() + 1.0).largest <= 1e-12);
  }
}

TEST_CASE("a gait change given to a walk is refused as build refuses it, and leaves the walk as it was", "[walk][changes]") {
  const SharedSkeleton skeleton = little_humanoid();
  const ResolvedGait gait = gait_for(*skeleton);
  auto walk = Walk::build(skeleton, gait, std::nullopt, {}, std::vector<GaitChange>{{3.0, gait}});
  REQUIRE(walk.ok());
  const double changes_from = walk.value().changes_from();
  auto early = walk.value().with_change({2.0, gait});
  REQUIRE_FALSE(early.ok());
  CHECK(early.error() == "gait changes must come in order, each after the walk's start and the change before");
  CHECK(walk.value().changes_from() == changes_from);
}
