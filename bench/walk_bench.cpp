// bench_walk: walking frames per second on one thread for the Little humanoid. A frame is the full
// pose (pelvis and gait determinants, both legs by the SRS solver, arms, spine) and forward
// kinematics of every joint. Compared with the thesis's 397 frames/s (Pentium 4 1.4 GHz, with
// rendering). Method: bench/README.md.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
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
}
