#include "strider/motion/keyframed_motion.h"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "strider/motion/default_humanoid.h"

using namespace strider::motion;
using Catch::Matchers::Contains;

namespace {

template <class T>
T made(Result<T, std::string> result) {
  INFO((result.ok() ? std::string() : result.error()));
  REQUIRE(result.ok());
  return std::move(result).value();
}

int joint(const Skeleton& skeleton, std::string_view name) {
  const auto index = skeleton.find_joint(name);
  REQUIRE(index.has_value());
  return *index;
}

glm::dvec3 rest(std::string_view name) {
  const Skeleton& little = *little_humanoid();
  return little.rest_centres()[joint(little, name)];
}

// The rotation between a and b, radians: 0 when they are the same rotation. From the sine, which
// unlike acos of the dot product keeps its precision near 0.
double angle_between(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat step = glm::conjugate(a) * b;
  return 2.0 * std::atan2(glm::length(glm::dvec3(step.x, step.y, step.z)), std::abs(step.w));
}

DistanceSpec distance_keys(std::vector<double> times, std::vector<double> distances, double tension = 0.0) {
  return {DistanceSpec::Kind::distance, std::move(times), std::move(distances), tension};
}

// The double interpolant the spec's inputs describe, made here from the curve classes.
DoubleInterpolant interpolant(const TrajectorySpec& spec) {
  std::vector<CurvePoint<1>> distances;
  for (double value : spec.distance.values) distances.emplace_back(value);
  return DoubleInterpolant(made(Curve<3>::cardinal(spec.path.knots, spec.path.tension)),
                           DistanceCurve::from_distance(made(TimedCurve<1>::cardinal(spec.distance.times, distances,
                                                                                     spec.distance.tension))));
}

// The right wrist rising in front of the Little, a left foot that lifts and turns, the pelvis
// lowering and turning, the spine and the head keyed.
KeyframedMotionSpec waving_spec() {
  KeyframedMotionSpec spec;
  spec.duration = 2.0;
  const glm::dvec3 wrist = rest("r_wrist");
  spec.effectors[Limb::right_arm].trajectory = {
      {{wrist, wrist + glm::dvec3(0.3, 0.5, 0.3), wrist + glm::dvec3(0.6, 0.9, 0.4), wrist + glm::dvec3(0.8, 1.0, 0.2)},
       0.2},
      distance_keys({0.0, 0.7, 2.0}, {0.0, 0.6, 1.5}),
      std::nullopt};
  spec.effectors[Limb::right_arm].swivel = {SwivelMode::pole, wrist + glm::dvec3(0.0, -3.0, -1.0), 0.0};
  const glm::dvec3 ankle = rest("l_ankle");
  spec.effectors[Limb::left_leg].trajectory = {
      {{ankle, ankle + glm::dvec3(0.0, 0.4, 0.5)}, 0.0},
      distance_keys({0.0, 2.0}, {0.0, 0.6}),
      RotationTrackSpec{{0.0, 2.0}, {glm::dquat(1, 0, 0, 0), rotation_from_euler({0.3, 0.1, 0.0})},
                        RotationTrack::Interpolation::slerp}};
  spec.pelvis = TrajectorySpec{{{rest("HumanoidRoot"), rest("HumanoidRoot") + glm::dvec3(0.05, -0.1, 0.1)}, 0.0},
                               distance_keys({0.0, 1.0, 2.0}, {0.0, 0.1, 0.12}, 0.5),
                               RotationTrackSpec{{0.0, 1.0, 2.0},
                                                 {glm::dquat(1, 0, 0, 0), rotation_from_euler({0.0, 0.1, 0.0}),
                                                  rotation_from_euler({0.02, 0.15, 0.0})},
                                                 RotationTrack::Interpolation::squad}};
  spec.joints["vl5"] = EulerTrackSpec{{0.0, 0.5, 1.5}, {{0.0, 0.0, 0.0}, {0.1, 0.2, 0.0}, {-0.1, 0.0, 0.1}}, 0.0};
  spec.joints["skullbase"] = RotationTrackSpec{{0.0, 1.0, 2.0},
                                               {glm::dquat(1, 0, 0, 0), rotation_from_euler({0.0, -0.4, 0.0}),
                                                rotation_from_euler({0.2, -0.3, 0.1})},
                                               RotationTrack::Interpolation::squad};
  return spec;
}

KeyframedMotion waving() { return made(KeyframedMotion::build(little_humanoid(), waving_spec())); }

std::string build_error(const KeyframedMotionSpec& spec, SharedSkeleton skeleton = little_humanoid()) {
  auto built = KeyframedMotion::build(std::move(skeleton), spec);
  REQUIRE_FALSE(built.ok());
  return built.error();
}

}  // namespace

TEST_CASE("effectors are on their paths at S(t), within 1e-9 of body height", "[keyframed]") {
  const KeyframedMotion motion = waving();
  const Skeleton& little = motion.skeleton();
  const KeyframedMotionSpec& spec = motion.spec();
  const DoubleInterpolant wrist = interpolant(spec.effectors.at(Limb::right_arm).trajectory);
  const DoubleInterpolant ankle = interpolant(spec.effectors.at(Limb::left_leg).trajectory);
  const RotationTrackSpec& foot_keys = *spec.effectors.at(Limb::left_leg).trajectory.orientation;
  const RotationTrack foot = made(RotationTrack::make(foot_keys.times, foot_keys.rotations, foot_keys.interpolation));
  Pose pose(little);
  WorldPose world(little);
  for (int frame = 0; frame <= 40; ++frame) {
    const double time = frame / 20.0;
    motion.sample(time, pose);
    forward_kinematics(little, pose, world);
    INFO("time " << time);
    CHECK(glm::length(world.positions[joint(little, "r_wrist")] - wrist.position(time)) < 1e-9 * little.body_height());
    CHECK(glm::length(world.positions[joint(little, "l_ankle")] - ankle.position(time)) < 1e-9 * little.body_height());
    CHECK(angle_between(world.orientations[joint(little, "l_ankle")], foot.at(time)) < 1e-9);
    CHECK_FALSE(first_limit_violation(little, pose, 1e-9).has_value());
  }
}

TEST_CASE("velocity keys are integrated into the distance along the path", "[keyframed]") {
  KeyframedMotionSpec spec;
  spec.duration = 1.0;
  const glm::dvec3 wrist = rest("r_wrist");
  const glm::dvec3 direction = glm::normalize(glm::dvec3(0.2, 1.0, 0.3));
  // V rises linearly from 0 to 1 over the second, so S(t) = t^2 / 2 along a straight path.
  spec.effectors[Limb::right_arm].trajectory = {{{wrist, wrist + direction}, 0.0},
                                                {DistanceSpec::Kind::velocity, {0.0, 1.0}, {0.0, 1.0}, 0.0},
                                                std::nullopt};
  const KeyframedMotion motion = made(KeyframedMotion::build(little_humanoid(), spec));
  const Skeleton& little = motion.skeleton();
  Pose pose(little);
  WorldPose world(little);
  for (double time : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    motion.sample(time, pose);
    forward_kinematics(little, pose, world);
    const glm::dvec3 expected = wrist + direction * (0.5 * time * time);
    CHECK(glm::length(world.positions[joint(little, "r_wrist")] - expected) < 1e-9 * little.body_height());
  }
}

TEST_CASE("joint channels reproduce their keys", "[keyframed]") {
  const KeyframedMotion motion = waving();
  const Skeleton& little = motion.skeleton();
  const auto& euler = std::get<EulerTrackSpec>(motion.spec().joints.at("vl5"));
  const auto& rotations = std::get<RotationTrackSpec>(motion.spec().joints.at("skullbase"));
  Pose pose(little);
  for (std::size_t i = 0; i < euler.times.size(); ++i) {
    motion.sample(euler.times[i], pose);
    CHECK(angle_between(pose.local_rotations[joint(little, "vl5")], rotation_from_euler(euler.angles[i])) < 1e-12);
  }
  for (std::size_t i = 0; i < rotations.times.size(); ++i) {
    motion.sample(rotations.times[i], pose);
    CHECK(angle_between(pose.local_rotations[joint(little, "skullbase")], rotations.rotations[i]) < 1e-12);
  }
  // Past its last key a channel holds it.
  motion.sample(1.8, pose);
  CHECK(angle_between(pose.local_rotations[joint(little, "vl5")], rotation_from_euler(euler.angles.back())) < 1e-12);
}

TEST_CASE("the pelvis translation and orientation follow their curves", "[keyframed]") {
  const KeyframedMotion motion = waving();
  const Skeleton& little = motion.skeleton();
  const TrajectorySpec& pelvis = *motion.spec().pelvis;
  const DoubleInterpolant centre = interpolant(pelvis);
  const RotationTrackSpec& turn = *pelvis.orientation;
  const RotationTrack orientation = made(RotationTrack::make(turn.times, turn.rotations, turn.interpolation));
  Pose pose(little);
  WorldPose world(little);
  for (double time : {0.0, 0.3, 1.0, 1.45, 2.0}) {
    motion.sample(time, pose);
    CHECK(glm::length(pose.root_translation - (centre.position(time) - little.rest_centres()[0])) < 1e-12);
    CHECK(angle_between(pose.local_rotations[0], orientation.at(time)) < 1e-12);
    forward_kinematics(little, pose, world);
    CHECK(glm::length(world.positions[0] - centre.position(time)) < 1e-12);
  }
}

TEST_CASE("without a pelvis the root stays at rest and unkeyed joints are at rest", "[keyframed]") {
  KeyframedMotionSpec spec = waving_spec();
  spec.pelvis.reset();
  const KeyframedMotion motion = made(KeyframedMotion::build(little_humanoid(), spec));
  Pose pose(motion.skeleton());
  pose.root_translation = {1.0, 2.0, 3.0};
  for (glm::dquat& rotation : pose.local_rotations) rotation = rotation_from_euler({0.3, 0.2, 0.1});
  motion.sample(0.5, pose);
  CHECK(pose.root_translation == glm::dvec3(0.0));
  for (const char* name : {"HumanoidRoot", "l_shoulder", "l_elbow", "r_hip", "vt6"}) {
    CHECK(pose.local_rotations[joint(motion.skeleton(), name)] == glm::dquat(1.0, 0.0, 0.0, 0.0));
  }
}

TEST_CASE("time is clamped to the duration, and sampling is deterministic", "[keyframed]") {
  const KeyframedMotion motion = waving();
  const KeyframedMotion again = waving();
  const auto pose_at = [](const KeyframedMotion& m, double time) {
    Pose pose(m.skeleton());
    m.sample(time, pose);
    return pose;
  };
  const auto same = [](const Pose& a, const Pose& b) {
    return a.root_translation == b.root_translation && a.local_rotations == b.local_rotations;
  };
  CHECK(same(pose_at(motion, -1.0), pose_at(motion, 0.0)));
  CHECK(same(pose_at(motion, std::numeric_limits<double>::quiet_NaN()), pose_at(motion, 0.0)));
  CHECK(same(pose_at(motion, 7.0), pose_at(motion, motion.duration())));
  CHECK_FALSE(same(pose_at(motion, 0.5), pose_at(motion, 0.0)));
  CHECK(same(pose_at(motion, 1.234), pose_at(again, 1.234)));
  CHECK(same(pose_at(motion, 1.234), pose_at(motion, 1.234)));
}

TEST_CASE("a pose of another size is refused", "[keyframed]") {
  const KeyframedMotion motion = waving();
  Pose pose(motion.skeleton());
  pose.local_rotations.pop_back();
  CHECK_THROWS_AS(motion.sample(0.0, pose), std::invalid_argument);
}

TEST_CASE("build rejects what it cannot move, naming the part of the spec", "[keyframed]") {
  KeyframedMotionSpec spec = waving_spec();
  SECTION("no skeleton") { CHECK(build_error(spec, nullptr) == "no skeleton"); }
  SECTION("a duration that is not positive") {
    spec.duration = 0.0;
    CHECK(build_error(spec) == "duration: expected a finite number of seconds > 0, got 0");
    spec.duration = std::numeric_limits<double>::infinity();
    CHECK_THAT(build_error(spec), Contains("duration: expected a finite number"));
  }
  SECTION("an unknown joint") {
    spec.joints["l_tail"] = spec.joints.at("vl5");
    CHECK(build_error(spec) == "joint l_tail: no such joint in Little");
  }
  SECTION("a channel on a joint a limb solves") {
    spec.joints["r_elbow"] = spec.joints.at("vl5");
    CHECK(build_error(spec) == "joint r_elbow: the right_arm effector solves it");
  }
  SECTION("a channel on the root when the pelvis turns it") {
    spec.joints["HumanoidRoot"] = spec.joints.at("vl5");
    CHECK(build_error(spec) == "joint HumanoidRoot: the pelvis orientation sets it");
    spec.pelvis->orientation.reset();
    CHECK(KeyframedMotion::build(little_humanoid(), spec).ok());
  }
  SECTION("a swivel that needs the previous frame, or is not finite") {
    spec.effectors[Limb::right_arm].swivel.mode = SwivelMode::closest;
    CHECK_THAT(build_error(spec), Contains("right_arm effector: swivel: closest needs the previous frame"));
    spec.effectors[Limb::right_arm].swivel = {SwivelMode::pole, glm::dvec3(std::nan(""), 0.0, 0.0), 0.0};
    CHECK(build_error(spec) == "right_arm effector: swivel: the pole and angle must be finite");
  }
  SECTION("a tension on velocity keys") {
    spec.pelvis->distance = {DistanceSpec::Kind::velocity, {0.0, 1.0}, {0.0, 0.1}, 0.5};
    CHECK(build_error(spec) == "pelvis: velocity: velocity keys take no tension, got 0.5");
  }
  SECTION("a curve its factory rejects") {
    spec.effectors[Limb::left_leg].trajectory.distance.times = {1.0, 1.0};
    CHECK_THAT(build_error(spec), Contains("left_leg effector: distance: times are not strictly increasing"));
    spec = waving_spec();
    spec.effectors[Limb::left_leg].trajectory.path.knots.resize(1);
    CHECK_THAT(build_error(spec), Contains("left_leg effector: path:"));
    spec = waving_spec();
    spec.pelvis->orientation->rotations[1] = glm::dquat(2.0, 0.0, 0.0, 0.0);
    CHECK_THAT(build_error(spec), Contains("pelvis: orientation:"));
    spec = waving_spec();
    std::get<EulerTrackSpec>(spec.joints.at("vl5")).angles.pop_back();
    CHECK_THAT(build_error(spec), Contains("joint vl5: expected 3"));
  }
  SECTION("a limb the skeleton lacks") {
    RawHumanoid raw = little_humanoid()->to_raw();
    raw.name = "Armless";
    for (RawJoint& vertebra : raw.roots[0].children) {
      if (vertebra.name != "vl5") continue;
      RawJoint* chest = &vertebra;
      while (chest->name != "vt1") chest = &chest->children[0];
      std::erase_if(chest->children, [](const RawJoint& j) { return j.name == "r_sternoclavicular"; });
    }
    auto built = Skeleton::build(raw);
    REQUIRE(built.ok());
    const auto armless = std::make_shared<const Skeleton>(std::move(built).value());
    CHECK_THAT(build_error(spec, armless), Contains("right_arm effector: "));
  }
}
