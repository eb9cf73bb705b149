#include "strider/motion/gait_analysis.h"

#include <algorithm>
#include <string>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"

using namespace strider::motion;

TEST_CASE("the built-in normal gait is OpenSim's normal_gait over one cycle from the right heel strike", "[analysis]") {
  const NormativeGait& normal = normal_gait();
  REQUIRE(normal.phase.size() == 51);
  CHECK(normal.phase.front() == 0.0);
  CHECK(normal.phase.back() == 1.0);
  CHECK(normal.phase[36] == Approx(0.72));
  // Knee flexion positive (the file counts it negative): its swing peak and loading-response peak.
  CHECK(*std::max_element(normal.knee_flexion.begin(), normal.knee_flexion.end()) == Approx(58.25));
  CHECK(normal.knee_flexion[36] == Approx(58.25));
  CHECK(normal.knee_flexion[6] == Approx(17.04));
  CHECK(normal.hip_flexion[0] == Approx(24.61));
  CHECK(normal.ankle_dorsiflexion[32] == Approx(-14.07));
}

TEST_CASE("an OpenSim motion is read by its column names, times scaled to the cycle", "[analysis]") {
  const std::string text =
      "name\nendheader\ntime\tknee_angle_r\thip_flexion_r\tankle_angle_r\n"
      "1.0\t-5\t20\t1\n1.5\t-60\t0\t-10\n2.0\t-4\t21\t2\n";
  auto gait = read_opensim_motion(text);
  REQUIRE(gait.ok());
  CHECK(gait.value().phase == std::vector<double>{0.0, 0.5, 1.0});
  CHECK(gait.value().knee_flexion == std::vector<double>{5.0, 60.0, 4.0});
  CHECK(gait.value().hip_flexion == std::vector<double>{20.0, 0.0, 21.0});
  CHECK(gait.value().ankle_dorsiflexion == std::vector<double>{1.0, -10.0, 2.0});

  CHECK(read_opensim_motion("time\tknee_angle_r\n0\t1\n").error() == "no \"endheader\" line");
  CHECK(read_opensim_motion("endheader\ntime\tknee_angle_r\n0\t1\n").error() ==
        "needs columns time, hip_flexion_r, knee_angle_r and ankle_angle_r");
  CHECK(read_opensim_motion("endheader\ntime\thip_flexion_r\tknee_angle_r\tankle_angle_r\n0\t1\t2\n").error() ==
        "a row of 3 values under 4 columns");
  CHECK(read_opensim_motion("endheader\ntime\thip_flexion_r\tknee_angle_r\tankle_angle_r\n0\t1\t2\t3\n").error() ==
        "fewer than 3 rows");
}

TEST_CASE("a walk that stops has no cycle to analyse", "[analysis]") {
  const SharedSkeleton little = little_humanoid();
  const ResolvedGait gait = resolve_gait({}, little->body_height()).value();
  WalkEnds ends;
  ends.stop_after = 0.1;
  const Walk walk = Walk::build(little, gait, std::nullopt, ends).value();
  const auto analysis = analyse_walk(walk);
  REQUIRE_FALSE(analysis.ok());
  CHECK(analysis.error().rfind("the walk has fewer than two left heel strikes in", 0) == 0);
}

TEST_CASE("a slow walk is sampled at most max_samples_per_cycle times a cycle", "[analysis]") {
  const SharedSkeleton little = little_humanoid();
  GaitParameters parameters;
  parameters.step_frequency = 40.0;  // a 3 s cycle: 1200 Hz would sample it 3,600 times
  const ResolvedGait gait = resolve_gait(parameters, little->body_height()).value();
  const Walk walk = Walk::build(little, gait).value();
  const GaitAnalysis analysis = analyse_walk(walk).value();
  const GaitAnalysis capped = analyse_walk(walk, 0.0, max_samples_per_cycle / gait.cycle_time).value();
  CHECK(analysis.cadence == capped.cadence);
  CHECK(analysis.double_support == capped.double_support);
  CHECK(analysis.legs[0].knee == capped.legs[0].knee);
  CHECK(analysis.cadence == Approx(40.0).epsilon(0.002));
}

TEST_CASE("the analysis measures the walk's own cadence, step length and double support", "[analysis]") {
  const SharedSkeleton little = little_humanoid();
  GaitParameters parameters;
  parameters.step_frequency = 100.0;
  const ResolvedGait gait = resolve_gait(parameters, little->body_height()).value();
  const GaitAnalysis analysis = analyse_walk(Walk::build(little, gait).value()).value();
  CHECK(analysis.cadence == Approx(100.0).epsilon(0.002));
  CHECK(analysis.cycle_time == Approx(gait.cycle_time).epsilon(0.002));
  CHECK(analysis.step_length == Approx(gait.step_length).epsilon(0.002));
  CHECK(analysis.velocity == Approx(gait.velocity).epsilon(0.002));
  CHECK(analysis.double_support == Approx(gait.double_support_fraction).margin(0.003));
  CHECK(analysis.events[0].toe_off == Approx(gait.stance_time / gait.cycle_time).margin(0.002));
  // The contact diagram over the left cycle: the left heel strikes at 0, the right at half.
  CHECK(analysis.feet[0][0] == FootState::heel);
  CHECK(analysis.feet[0][80] == FootState::swing);
  CHECK(analysis.feet[1][50] == FootState::heel);
  CHECK(analysis.feet[1][25] == FootState::swing);
  CHECK(*std::min_element(analysis.pelvis_height.begin(), analysis.pelvis_height.end()) == Approx(0.0).margin(1e-3));
}
