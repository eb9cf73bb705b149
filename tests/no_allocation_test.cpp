// Proves that the hot paths allocate nothing: this program counts every operator new.
#include <atomic>
#include <cstdlib>
#include <new>

#include <catch2/catch.hpp>

#include <array>

#include "strider/motion/curve.h"
#include "strider/motion/default_humanoid.h"
#include "strider/motion/jacobian_ik.h"
#include "strider/motion/limb_ik.h"
#include "strider/motion/pose.h"
#include "strider/motion/timed_curve.h"
#include "strider/motion/walk.h"
#include "strider/protocol/service.h"
#include "strider/protocol/stream.h"

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// The nothrow form too, which the replaced delete frees: the library's own would not pair with it
// where a sanitizer's runtime provides the operators (AddressSanitizer's does).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++allocations;
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace strider::motion;

TEST_CASE("forward kinematics allocates nothing") {
  const Skeleton& little = *little_humanoid();
  Pose pose(little);
  pose.local_rotations[3] = rotation_from_euler({0.5, 0.1, -0.2});
  WorldPose world(little);
  const long before = allocations.load();
  for (int i = 0; i < 1000; ++i) forward_kinematics(little, pose, world);
  CHECK(allocations.load() == before);
}

TEST_CASE("Euler conversion and limit checks allocate nothing") {
  const Skeleton& little = *little_humanoid();
  const long before = allocations.load();
  bool all = true;
  for (int i = 0; i < 1000; ++i) {
    const glm::dquat q = rotation_from_euler({0.001 * i, 0.2, -0.1});
    all = within_limits(little.limits()[3], q) && all;
    (void)euler_from_rotation(q);
  }
  CHECK(allocations.load() == before);
  CHECK(all);
}

TEST_CASE("limb solves and batch solves allocate nothing") {
  auto built = LimbChain::build(little_humanoid(), Limb::left_arm);
  REQUIRE(built.ok());
  const LimbChain& arm = built.value();
  Pose pose(arm.skeleton());
  std::array<LimbGoal, 32> goals{};
  for (std::size_t i = 0; i < goals.size(); ++i) {
    goals[i].kind = static_cast<GoalKind>(i % 3);
    goals[i].position = arm.skeleton().rest_centres()[arm.root_joint()] + glm::dvec3(0.3, -1.0 - 0.02 * i, 1.0);
    goals[i].aim_target = goals[i].position + glm::dvec3(0, 0, 1);
  }
  std::array<LimbRotations, 32> rotations{};
  std::array<LimbSolution, 32> solutions{};
  LimbOptions options;
  options.swivel.mode = SwivelMode::closest;
  const long before = allocations.load();
  for (const LimbGoal& goal : goals) arm.solve(goal, options, pose);
  CHECK(arm.solve_batch(goals, options, pose, rotations, solutions));
  CHECK(allocations.load() == before);
}

TEST_CASE("solves for goals the limits keep out of reach allocate nothing") {
  auto built = LimbChain::build(little_humanoid(), Limb::left_arm);
  REQUIRE(built.ok());
  const LimbChain& arm = built.value();
  Pose pose(arm.skeleton());
  LimbGoal goal;  // across the chest, where the shoulder's limits stop the arm
  goal.position = arm.skeleton().rest_centres()[arm.root_joint()] + glm::dvec3(-2.0, 0.0, 0.0);
  LimbOptions options;
  options.report_feasible_arcs = true;
  const long before = allocations.load();
  const LimbSolution solution = arm.solve(goal, options, pose);
  const auto arcs = solution.feasible_arcs();
  CHECK(allocations.load() == before);
  CHECK_FALSE(solution.reached);
  CHECK(arcs.has_value());
}

TEST_CASE("damped least squares solves allocate nothing") {
  auto built = JacobianChain::build(little_humanoid(), "vl5", "skullbase");
  REQUIRE(built.ok());
  const JacobianChain& spine = built.value();
  Pose pose(*little_humanoid());
  JacobianGoal goal;
  goal.position = little_humanoid()->rest_centres()[*little_humanoid()->find_joint("skullbase")] + glm::dvec3(0.3, -0.2, 0.4);
  goal.orientation = rotation_from_euler({0.2, 0.1, 0.0});
  const long before = allocations.load();
  for (int i = 0; i < 20; ++i) spine.solve(goal, JacobianOptions{}, pose);
  CHECK(allocations.load() == before);
}

TEST_CASE("walking frames allocate nothing") {
  const SharedSkeleton little = little_humanoid();
  auto walk = Walk::build(little, resolve_gait({}, little->body_height()).value());
  REQUIRE(walk.ok());
  Pose pose(*little);
  WorldPose world(*little);
  const long before = allocations.load();
  for (int frame = 0; frame < 600; ++frame) {
    walk.value().sample(frame / 60.0, pose);
    forward_kinematics(*little, pose, world);
  }
  CHECK(allocations.load() == before);
}

TEST_CASE("walking frames through gait changes allocate nothing") {
  const SharedSkeleton little = little_humanoid();
  const ResolvedGait gait = resolve_gait({}, little->body_height()).value();
  GaitParameters faster;
  faster.step_frequency = 130.0;
  auto walk = Walk::build(little, gait);
  REQUIRE(walk.ok());
  for (double time : {1.0, 3.0, 5.0}) {
    walk = walk.value().with_change({time, resolve_gait(faster, little->body_height()).value()});
    REQUIRE(walk.ok());
  }
  Pose pose(*little);
  const long before = allocations.load();
  for (int frame = 0; frame < 480; ++frame) walk.value().sample(frame / 60.0, pose);
  CHECK(allocations.load() == before);
}

TEST_CASE("the allocation counter sees allocations") {
  const long before = allocations.load();
  void* p = ::operator new(16);  // a call, not a new-expression, so it cannot be elided
  ::operator delete(p);
  CHECK(allocations.load() == before + 1);
}

// Curves and tracks: appended here, so their headers are included here too.

TEST_CASE("curve and track queries allocate nothing", "[curve]") {
  const std::array<CurvePoint<3>, 5> knots = {{{0, 0, 0}, {1, 0.5, 0}, {2, 0, 1}, {3, 1, 1}, {4, 0, 0}}};
  const std::array<double, 5> times = {0.0, 0.5, 1.2, 1.5, 2.0};
  const std::array<double, 5> speeds = {0.0, 3.0, 3.0, 2.0, 0.0};
  const std::array<glm::dquat, 5> rotations = {
      rotation_from_euler({0, 0, 0}), rotation_from_euler({0.3, 0, 0}), rotation_from_euler({0.3, 0.5, 0}),
      rotation_from_euler({0, 0.5, 0.2}), rotation_from_euler({0, 0, 1})};
  const Curve<3> path = Curve<3>::cardinal(knots, 0.2).value();
  const TimedCurve<3> timed = TimedCurve<3>::cardinal(times, knots).value();
  const DoubleInterpolant motion(path, DistanceCurve::from_velocity(times, speeds).value());
  const RotationTrack turn = RotationTrack::make(times, rotations, RotationTrack::Interpolation::squad).value();
  std::array<CurvePoint<3>, 16> samples{};
  const long before = allocations.load();
  double checksum = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double u = 0.02 * i;
    const double s = path.length() * i / 200.0;
    const double time = 0.01 * i;
    checksum += path.at(u).x + path.derivative(u).y + path.length_to_knot(2) + path.length_to_parameter(u) +
                path.parameter_at_length(s) + path.at_length(s).z + path.tangent_at_length(s).x;
    checksum += timed.at(time).x + timed.derivative(time).y + motion.position(time).z + motion.direction(time).x +
                motion.distance().velocity(time) + turn.at(time).w;
  }
  path.sample_equally(samples);
  CHECK(allocations.load() == before);
  CHECK(std::isfinite(checksum + samples[7].x));
}

// Keyframed motion: appended here, so its header is included here too.
#include "strider/motion/keyframed_motion.h"

TEST_CASE("keyframed motion frames allocate nothing", "[keyframed]") {
  const SharedSkeleton little = little_humanoid();
  const auto rest = [&](const char* name) { return little->rest_centres()[*little->find_joint(name)]; };
  const glm::dquat identity(1.0, 0.0, 0.0, 0.0);
  KeyframedMotionSpec spec;
  spec.duration = 2.0;
  spec.pelvis = TrajectorySpec{{{rest("HumanoidRoot"), rest("HumanoidRoot") + glm::dvec3(0.05, -0.1, 0.1)}, 0.0},
                               {DistanceSpec::Kind::velocity, {0.0, 1.0, 2.0}, {0.0, 0.1, 0.0}, 0.0},
                               RotationTrackSpec{{0.0, 2.0}, {identity, rotation_from_euler({0.0, 0.2, 0.0})},
                                                 RotationTrack::Interpolation::squad}};
  spec.effectors[Limb::right_arm].trajectory = {{{rest("r_wrist"), rest("r_wrist") + glm::dvec3(0.5, 0.8, 0.3)}, 0.0},
                                                {DistanceSpec::Kind::distance, {0.0, 2.0}, {0.0, 1.0}, 0.0},
                                                std::nullopt};
  spec.effectors[Limb::left_leg].trajectory = {{{rest("l_ankle"), rest("l_ankle") + glm::dvec3(0.0, 0.3, 0.3)}, 0.0},
                                               {DistanceSpec::Kind::distance, {0.0, 2.0}, {0.0, 0.4}, 0.0},
                                               RotationTrackSpec{{0.0, 2.0}, {identity, rotation_from_euler({0.3, 0.0, 0.0})},
                                                                 RotationTrack::Interpolation::slerp}};
  spec.effectors[Limb::left_leg].swivel = {SwivelMode::pole, rest("l_knee") + glm::dvec3(0.0, 0.0, 10.0), 0.0};
  spec.joints["vl5"] = EulerTrackSpec{{0.0, 1.0, 2.0}, {{0.0, 0.0, 0.0}, {0.1, 0.2, 0.0}, {0.0, 0.0, 0.1}}, 0.0};
  spec.joints["skullbase"] = RotationTrackSpec{{0.0, 2.0}, {identity, rotation_from_euler({0.0, -0.4, 0.0})},
                                               RotationTrack::Interpolation::squad};
  auto motion = KeyframedMotion::build(little, spec);
  REQUIRE(motion.ok());
  Pose pose(*little);
  WorldPose world(*little);
  const long before = allocations.load();
  for (int frame = 0; frame < 600; ++frame) {
    motion.value().sample(frame / 300.0, pose);
    forward_kinematics(*little, pose, world);
  }
  CHECK(allocations.load() == before);
}

// Stream frames: made through the protocol, as the server makes them.

TEST_CASE("a stream's frames allocate nothing once its buffers have held one", "[stream]") {
  strider::protocol::Service service;
  struct InTurn final : strider::protocol::Workers {
    void run(std::size_t count, const std::function<void(std::size_t)>& piece) override {
      for (std::size_t k = 0; k < count; ++k) piece(k);
    }
  } workers;
  class Host final : public strider::protocol::StreamHost {
   public:
    std::size_t stream_count() const override { return stream ? 1 : 0; }
    std::optional<std::uint32_t> start(std::unique_ptr<strider::protocol::WalkStream> started) override {
      stream = std::move(started);
      return 1;
    }
    std::optional<Running> find(std::uint32_t) override { return std::nullopt; }
    std::optional<strider::protocol::StreamTotals> stop(std::uint32_t) override { return std::nullopt; }
    std::unique_ptr<strider::protocol::WalkStream> stream;
  } host;
  for (const char* layout : {R"("json","positions":true)", R"("binary","positions":true)", R"("delta","keyframe_interval":7)"}) {
    const std::string request = std::string(R"({"op":"gait.stream","fps":60,"encoding":)")
                                    .append(layout)
                                    .append(R"(,"characters":[{"humanoid":"Little"},{"humanoid":"Little","from_standing":true}]})");
    REQUIRE(service.answer(request, &host).outcome == "ok");
    std::string frame;
    host.stream->write_frame(1, 0, frame);
    const long before = allocations.load();
    for (std::uint64_t n = 1; n < 600; ++n) host.stream->write_frame(1, n, frame);
    CHECK(allocations.load() == before);
    // Frames made ahead: the frame written and the one made ahead swap buffers.
    for (std::uint64_t n = 600; n < 602; ++n) {
      host.stream->write_ahead(1, n, workers);
      host.stream->write_frame(1, n, frame);
    }
    const long before_ahead = allocations.load();
    for (std::uint64_t n = 602; n < 1200; ++n) {
      host.stream->write_ahead(1, n, workers);
      host.stream->write_frame(1, n, frame);
    }
    CHECK(allocations.load() == before_ahead);
  }
}

// Clips and retargets: appended here, so their header is included here too. The clip's frames come
// through BVH text, written and read by the library: a vector of poses built here sets off GCC 12's
// -Wmismatched-new-delete against this file's counting operator new.
#include "strider/motion/clip.h"

TEST_CASE("clip samples and retargeted poses allocate nothing", "[clip]") {
  const SharedSkeleton little = little_humanoid();
  std::array<Pose, 3> frames{Pose(*little), Pose(*little), Pose(*little)};
  frames[1].local_rotations[3] = rotation_from_euler({0.6, 0.0, 0.0});
  frames[2].root_translation = {0.1, 0.0, 1.0};
  const auto bvh = humanoid_from_bvh(read_bvh(write_bvh(*little, frames, 0.1), "clip.bvh").value(), "clip.bvh", FileFrame::hanim());
  REQUIRE(bvh.ok());
  const auto clip = Clip::build(little, bvh.value().frames);
  REQUIRE(clip.ok());
  const auto retarget = Retarget::build(little, little);
  REQUIRE(retarget.ok());
  Pose pose(*little);
  Pose target(*little);
  const long before = allocations.load();
  for (int i = 0; i < 600; ++i) {
    clip.value().sample(i / 97.0 - 1.0, i % 2 == 0, pose);
    retarget.value().apply(pose, target);
  }
  CHECK(allocations.load() == before);
}
