// bench_walk: walking frames per second on one thread for the Little humanoid. A frame is the full
// pose (pelvis and gait determinants, both legs by the SRS solver, arms, spine) and forward
// kinematics of every joint. Compared with the thesis's 397 frames/s (Pentium 4 1.4 GHz, with
// rendering). Also what building a walk on a ground path costs (the pelvis-height and swing fits),
// which a stream pays once per distinct walk, in frames' worth of sampling: of a gait built before
// (its swings' fit cached), and of a new gait. Method: bench/README.md.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <vector>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/walk.h"

#include "timing.h"

namespace {

namespace bench = strider::bench;
namespace motion = strider::motion;
using bench::Clock;

constexpr double run_seconds = std::chrono::duration<double>(bench::run_length).count();
constexpr double frame_time = 1.0 / 60.0;    // frames 60 Hz apart, as a stream sends them
constexpr double thesis_frames_per_s = 397.0;

struct Walker {
  motion::SharedSkeleton skeleton = motion::little_humanoid();
  motion::Walk walk = motion::Walk::build(skeleton, motion::resolve_gait({}, skeleton->body_height()).value()).value();
  motion::Pose pose{*skeleton};
  motion::WorldPose world{*skeleton};
  double time = 0.0;
  double checksum = 0.0;

  void frame() {
    walk.sample(time, pose);
    motion::forward_kinematics(*skeleton, pose, world);
    checksum += world.positions.back().y;
    time += frame_time;
  }
};

// Frames per second of one run of `frames` frames.
double run(Walker& walker, std::size_t frames) {
  const auto start = Clock::now();
  for (std::size_t i = 0; i < frames; ++i) walker.frame();
  return static_cast<double>(frames) / std::chrono::duration<double>(Clock::now() - start).count();
}

// A walk on a curving ground path, as a character of a stream with a route of its own is built: the
// walk built before stays until this one replaces it, as a stream's characters (and a character's
// walk before a stream.update) do, so that what walks of one humanoid share is shared.
struct WalkBuilder {
  motion::SharedSkeleton skeleton = motion::little_humanoid();
  motion::ResolvedGait gait = motion::resolve_gait({}, skeleton->body_height()).value();
  std::optional<motion::Walk> walking;
  double checksum = 0.0;

  void operator()(std::size_t i) {
    const double x = 0.01 * static_cast<double>(i % 100);
    const std::array<motion::CurvePoint<2>, 3> route = {motion::CurvePoint<2>(x, 0.0), motion::CurvePoint<2>(x, 10.0),
                                                        motion::CurvePoint<2>(5.0, 15.0)};
    auto walk = motion::Walk::build(skeleton, gait, motion::Curve<2>::cardinal(route).value()).value();
    checksum += walk.changes_from();
    walking = std::move(walk);
  }
};

// The same, each walk of a gait not built before: it pays for the fit of its swings, which walks of
// a gait built before take from the cache (walk.h).
struct NewGaitWalkBuilder {
  motion::SharedSkeleton skeleton = motion::little_humanoid();
  std::optional<motion::Walk> walking;
  std::size_t built = 0;
  double checksum = 0.0;

  void operator()(std::size_t i) {
    motion::GaitParameters parameters;
    parameters.step_frequency = 100.0 + 1e-6 * static_cast<double>(++built);
    const auto gait = motion::resolve_gait(parameters, skeleton->body_height()).value();
    const double x = 0.01 * static_cast<double>(i % 100);
    const std::array<motion::CurvePoint<2>, 3> route = {motion::CurvePoint<2>(x, 0.0), motion::CurvePoint<2>(x, 10.0),
                                                        motion::CurvePoint<2>(5.0, 15.0)};
    auto walk = motion::Walk::build(skeleton, gait, motion::Curve<2>::cardinal(route).value()).value();
    checksum += walk.changes_from();
    walking = std::move(walk);
  }
};

}  // namespace

int main() {
  Walker walker;
  // Calibrate the frames per run so that a run lasts about run_seconds.
  std::size_t frames = 64;
  while (static_cast<double>(frames) / run(walker, frames) < run_seconds) frames *= 2;
  std::vector<double> rates;
  for (int i = 0; i < bench::run_count; ++i) rates.push_back(run(walker, frames));
  const double median = bench::median(rates);
  const auto [slowest, fastest] = std::minmax_element(rates.begin(), rates.end());
  std::printf("Walk::sample + forward_kinematics, Little humanoid (%zu joints), one thread: %.0f frames/s "
              "(median of %d runs of %zu frames; runs %.0f..%.0f)\n",
              walker.skeleton->joint_count(), median, bench::run_count, frames, *slowest, *fastest);
  std::printf("checksum %g\n", walker.checksum);
  std::printf("figure walk_frames_per_s %.0f frames/s\n", median);
  std::printf("figure walk_vs_thesis %.0f x\n", median / thesis_frames_per_s);

  WalkBuilder builder;
  const std::size_t builds = bench::calls_per_run(builder);
  std::vector<double> build_ns;
  for (int i = 0; i < bench::run_count; ++i) build_ns.push_back(bench::time_run(builder, builds));
  const double build_us = bench::median(build_ns) / 1e3;
  std::printf("Walk::build on a 3-knot ground path: %.0f us (median of %d runs of %zu builds; checksum %g)\n", build_us,
              bench::run_count, builds, builder.checksum);
  std::printf("figure walk_build_us %.0f us\n", build_us);
  std::printf("figure walk_build_in_frames %.0f frames\n", build_us * 1e-6 * median);

  NewGaitWalkBuilder new_gaits;
  const std::size_t new_gait_builds = bench::calls_per_run(new_gaits);
  std::vector<double> new_gait_ns;
  for (int i = 0; i < bench::run_count; ++i) new_gait_ns.push_back(bench::time_run(new_gaits, new_gait_builds));
  const double new_gait_us = bench::median(new_gait_ns) / 1e3;
  std::printf("Walk::build on a 3-knot ground path, each of a gait not built before: %.0f us (median of %d runs of "
              "%zu builds; checksum %g)\n", new_gait_us, bench::run_count, new_gait_builds, new_gaits.checksum);
  std::printf("figure walk_build_new_gait_us %.0f us\n", new_gait_us);
}
