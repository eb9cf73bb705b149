// bench_gait: the walk's gait figures, measured as a biomechanics reviewer would (gait_analysis.h)
// against OpenSim's normal gait, on the default gait of the Little humanoid (the headline figures)
// and of a straight-legged humanoid; then the pelvis's travel and the fastest joint across the
// walking range, against 1.3 times a human's peak joint speed at that cadence (450 degrees/s at
// 110 steps/min, the knee's, scaled by the cadence). Figures are deterministic: no timing.

#include <cstdio>
#include <string>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/gait_analysis.h"
#include "strider/motion/walk.h"
#include "test_humanoids.h"

namespace {

namespace motion = strider::motion;

constexpr double human_peak_speed = 450.0;  // degrees/s, the knee at 110 steps/min
constexpr double human_step_frequency = 110.0;

motion::GaitAnalysis analysed(const motion::SharedSkeleton& skeleton, motion::GaitParameters parameters = {}) {
  const motion::ResolvedGait gait = motion::resolve_gait(parameters, skeleton->body_height()).value();
  return motion::analyse_walk(motion::Walk::build(skeleton, gait).value()).value();
}

void describe(const std::string& name, const motion::GaitAnalysis& a) {
  std::printf("%s, default gait (%.1f steps/min): knee r %.3f RMS %.1f deg, hip r %.3f RMS %.1f deg, ankle r %.3f RMS %.1f deg; "
              "heel-off %.1f%%, toe-off %.1f%%, foot flat %.1f%%, foot pitch at contact %.1f deg, pelvis vertical %.2f%%, "
              "step width %.2f%%, knee in late stance %.1f deg, swing peak %.1f deg at %.0f%%, peak joint speed %.0f deg/s (%s)\n",
              name.c_str(), a.cadence, a.knee.r, a.knee.rms, a.hip.r, a.hip.rms, a.ankle.r, a.ankle.rms, 100.0 * a.events[0].heel_off,
              100.0 * a.events[0].toe_off, 100.0 * a.events[0].foot_flat, a.foot_pitch_at_contact, 100.0 * a.pelvis_vertical,
              100.0 * a.step_width, a.knee_late_stance, a.knee_swing_peak, 100.0 * a.knee_swing_peak_phase, a.peak_joint_speed,
              a.fastest_joint.c_str());
}

}  // namespace

int main() {
  const motion::SharedSkeleton little = motion::little_humanoid();
  const motion::GaitAnalysis headline = analysed(little);
  describe("Little", headline);
  describe("LongLegs", analysed(motion::testing::long_legged()));
  std::printf("across the walking range (Little, LongLegs): pelvis vertical travel %% of height; fastest joint deg/s "
              "against 1.3 x a human's at that cadence\n");
  for (double frequency : {60.0, 80.0, 100.0, 110.0, 120.0, 140.0, 160.0, 181.0}) {
    motion::GaitParameters parameters;
    parameters.step_frequency = frequency;
    const double limit = 1.3 * human_peak_speed * frequency / human_step_frequency;
    const motion::GaitAnalysis a = analysed(little, parameters);
    const motion::GaitAnalysis b = analysed(motion::testing::long_legged(), parameters);
    std::printf("  %3.0f steps/min: pelvis %.2f%%, %.2f%%; fastest %4.0f, %4.0f (1.3 x human %4.0f)\n", frequency,
                100.0 * a.pelvis_vertical, 100.0 * b.pelvis_vertical, a.peak_joint_speed, b.peak_joint_speed, limit);
  }
  std::printf("figure gait_knee_r %.3f\n", headline.knee.r);
  std::printf("figure gait_knee_rms_deg %.2f deg\n", headline.knee.rms);
  std::printf("figure gait_hip_r %.3f\n", headline.hip.r);
  std::printf("figure gait_ankle_r %.3f\n", headline.ankle.r);
  std::printf("figure gait_pelvis_vertical_pct %.2f %%\n", 100.0 * headline.pelvis_vertical);
  std::printf("figure gait_heel_off_pct %.1f %%\n", 100.0 * headline.events[0].heel_off);
  std::printf("figure gait_foot_pitch_contact_deg %.1f deg\n", headline.foot_pitch_at_contact);
  std::printf("figure gait_peak_joint_speed_deg_s %.0f deg/s\n", headline.peak_joint_speed);
  std::printf("figure gait_peak_speed_vs_human %.2f x\n", headline.peak_joint_speed / human_peak_speed);
}
