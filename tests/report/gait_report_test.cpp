#include "strider/report/gait_report.h"

#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/walk.h"

using namespace strider;
using Catch::Matchers::Contains;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

report::GaitReport little_report(std::string name) {
  const motion::SharedSkeleton little = motion::little_humanoid();
  const motion::ResolvedGait gait = motion::resolve_gait({}, little->body_height()).value();
  const motion::Walk walk = motion::Walk::build(little, gait).value();
  return {std::move(name), little->body_height(), gait, motion::analyse_walk(walk).value()};
}

}  // namespace

TEST_CASE("the gait report draws the joint angles beside the normal gait's, the contacts, the pelvis and the figures", "[report]") {
  const report::GaitReport report = little_report("Little");
  const std::string page = report::gait_report_html(report);
  CHECK(page.rfind("<!doctype html>", 0) == 0);
  CHECK_THAT(page, Contains("<title>Gait report: Little</title>"));
  for (const char* chart : {"id=\"hip\"", "id=\"knee\"", "id=\"ankle\"", "id=\"contacts\"", "id=\"pelvis\""}) {
    CHECK_THAT(page, Contains(chart));
  }
  // Three series in each joint chart (left, right, normal) and two in the pelvis's.
  CHECK(count(page, "<polyline class=\"series\"") == 3 * 3 + 2);
  CHECK(count(page, "normal gait (OpenSim)") >= 3);
  // The contact diagram: heel, flat and ball bars for each foot (the right's stance wraps round the cycle).
  CHECK(count(page, "data-state=\"heel\"") >= 2);
  CHECK(count(page, "data-state=\"flat\"") >= 2);
  CHECK(count(page, "data-state=\"ball\"") >= 2);
  // The table of figures, with the walk's own.
  CHECK_THAT(page, Contains("<table id=\"figures\">"));
  char cadence[32];
  std::snprintf(cadence, sizeof cadence, "%.1f steps/min", report.analysis.cadence);
  CHECK_THAT(page, Contains(cadence));
  for (const char* figure : {"heel-off", "toe-off", "double support", "knee flexion against normal", "step length"}) {
    CHECK_THAT(page, Contains(figure));
  }
  // Self-contained: no script, nothing fetched.
  CHECK(page.find("<script") == std::string::npos);
  CHECK(page.find("src=") == std::string::npos);
  CHECK(page.find("href=") == std::string::npos);
}

TEST_CASE("the gait report escapes the humanoid's name", "[report]") {
  const std::string page = report::gait_report_html(little_report("<b>&\"Little\"</b>"));
  CHECK_THAT(page, Contains("Gait report: &lt;b&gt;&amp;&quot;Little&quot;&lt;/b&gt;"));
  CHECK(page.find("<b>") == std::string::npos);
}

namespace {

constexpr double capture_fps = 120.0;  // the CMU captures' rate

// The frames analyse_walk(walk, 0, fps) samples, and the contacts the walk reports with them.
struct WalkFrames {
  std::vector<motion::Pose> poses;
  std::vector<motion::FootContacts> contacts;
};

WalkFrames frames_of(const motion::Walk& walk, double fps) {
  WalkFrames frames;
  const auto count = static_cast<std::size_t>(std::ceil(3.2 * walk.gait().cycle_time * fps));
  for (std::size_t i = 0; i < count; ++i) {
    walk.sample(static_cast<double>(i) / fps, frames.poses.emplace_back(walk.skeleton()), frames.contacts.emplace_back());
  }
  return frames;
}

motion::Walk little_walk(double cadence) {
  const motion::SharedSkeleton little = motion::little_humanoid();
  motion::GaitParameters parameters;
  parameters.step_frequency = cadence;
  return motion::Walk::build(little, motion::resolve_gait(parameters, little->body_height()).value()).value();
}

bool down(const motion::FootContacts& contacts, int point) {
  const motion::FootContact& foot = contacts[static_cast<std::size_t>(point / 2)];
  return point % 2 == 0 ? foot.heel : foot.ball;
}

}  // namespace

TEST_CASE("contacts derived from a walk's frames are the walk's own, and it measures as the walk does", "[report][analysis]") {
  for (const double cadence : {81.8, 110.0, 150.0}) {  // the CMU walk's cadence, the default, a brisk walk
    INFO("cadence " << cadence);
    const motion::Walk walk = little_walk(cadence);
    const WalkFrames frames = frames_of(walk, capture_fps);
    const auto derived = motion::motion_contacts(walk.skeleton(), frames.poses, 1.0 / capture_fps);
    REQUIRE(derived.ok());
    // Every contact point down or up as the walk reports it, but within a frame of where the report
    // changes, from the first frame the left foot lands (the recording starts mid-step).
    const auto on_ground = [](const motion::FootContact& foot) { return foot.heel || foot.ball; };
    std::size_t first = 1;
    while (!on_ground(frames.contacts[first][0]) || on_ground(frames.contacts[first - 1][0])) ++first;
    CHECK(first < frames.contacts.size() / 2);
    for (std::size_t i = first; i + 1 < frames.contacts.size(); ++i) {
      for (int point = 0; point < 4; ++point) {
        if (down(derived.value()[i], point) == down(frames.contacts[i], point)) continue;
        INFO("frame " << i << ", contact point " << point);
        CHECK((down(frames.contacts[i - 1], point) != down(frames.contacts[i], point) ||
               down(frames.contacts[i + 1], point) != down(frames.contacts[i], point)));
      }
    }
    const motion::GaitAnalysis reported = motion::analyse_walk(walk, 0.0, capture_fps).value();
    const motion::GaitAnalysis recorded = motion::analyse_motion(walk.skeleton(), frames.poses, 1.0 / capture_fps).value();
    const double frame = 1.0 / (reported.cycle_time * capture_fps);  // a frame, as a phase of the cycle
    CHECK(recorded.cadence == Approx(reported.cadence).epsilon(1e-9));
    CHECK(recorded.velocity == Approx(reported.velocity).epsilon(1e-9));
    CHECK(recorded.step_length == Approx(reported.step_length).epsilon(1e-9));
    CHECK(recorded.double_support == Approx(reported.double_support).margin(2.0 * frame));
    for (int side = 0; side < 2; ++side) {
      CHECK(recorded.events[side].foot_flat == Approx(reported.events[side].foot_flat).margin(frame + 1e-9));
      CHECK(recorded.events[side].heel_off == Approx(reported.events[side].heel_off).margin(frame + 1e-9));
      CHECK(recorded.events[side].toe_off == Approx(reported.events[side].toe_off).margin(frame + 1e-9));
    }
    for (const auto& [ours, theirs] : {std::pair{recorded.hip, reported.hip}, {recorded.knee, reported.knee},
                                       {recorded.ankle, reported.ankle}}) {
      CHECK(ours.r == Approx(theirs.r).margin(0.005));
      CHECK(ours.rms == Approx(theirs.rms).margin(0.2));
    }
    CHECK(recorded.pelvis_vertical == Approx(reported.pelvis_vertical).margin(1e-4));
    CHECK(recorded.peak_joint_speed == Approx(reported.peak_joint_speed).epsilon(1e-9));
  }
}

TEST_CASE("recorded motion needs frames of its skeleton, a frame time, legs and feet, and travel", "[report][analysis]") {
  const motion::Walk walk = little_walk(110.0);
  const WalkFrames frames = frames_of(walk, capture_fps);
  const motion::Skeleton& little = walk.skeleton();
  const std::span<const motion::Pose> poses = frames.poses;
  CHECK(motion::analyse_motion(little, poses.first(1), 0.01).error() == "a motion of 1 frames: it needs at least two");
  CHECK(motion::analyse_motion(little, poses, 0.0).error() == "the frame time must be finite and positive, got 0.000000");
  std::vector<motion::Pose> bad(poses.begin(), poses.end());
  bad[3].local_rotations.pop_back();
  CHECK(motion::analyse_motion(little, bad, 0.01).error().rfind("frame 3: ", 0) == 0);
  const std::vector<motion::Pose> standing(10, motion::Pose(little));
  CHECK(motion::motion_contacts(little, standing, 0.01).error() == "the root does not travel: no walking speed");
  const auto short_walk = motion::analyse_motion(little, poses.first(60), 1.0 / capture_fps);
  CHECK(short_walk.error().rfind("the motion has fewer than two left heel strikes", 0) == 0);
}

TEST_CASE("the gait report draws a recorded walk's curves, contacts and figures beside the walk's", "[report]") {
  report::GaitReport report = little_report("Little");
  const std::string without = report::gait_report_html(report);
  const motion::Walk slower = little_walk(90.0);
  const WalkFrames frames = frames_of(slower, 100.0);
  report.recorded = report::RecordedGait{"capture<1>.bvh", slower.skeleton().body_height(),
                                         motion::analyse_motion(slower.skeleton(), frames.poses, 0.01).value()};
  const std::string page = report::gait_report_html(report);
  // Five series in each joint chart (the walk's legs, the recording's, normal) and four in the pelvis's.
  CHECK(count(page, "<polyline class=\"series\"") == 3 * 5 + 4);
  CHECK(count(page, ">recorded left</text>") == 3);
  CHECK(count(page, ">recorded right</text>") == 3);
  CHECK(count(page, "normal gait (OpenSim)") >= 3);
  CHECK_THAT(page, Contains("toe-off (recorded)"));
  // The recording's own contact diagram, and its column of the table, named (escaped).
  CHECK_THAT(page, Contains("id=\"contacts\""));
  CHECK_THAT(page, Contains("id=\"contacts-recorded\""));
  CHECK_THAT(page, Contains("<th>this walk</th><th>capture&lt;1&gt;.bvh (recorded)</th><th>normal gait</th>"));
  CHECK(page.find("capture<1>") == std::string::npos);
  CHECK(count(page, "<td>") == 4 * count(page, "<tr><td>"));
  for (const motion::GaitAnalysis* analysis : {&report.analysis, &report.recorded->analysis}) {
    char cadence[32];
    std::snprintf(cadence, sizeof cadence, "<td>%.1f steps/min</td>", analysis->cadence);
    CHECK_THAT(page, Contains(cadence));
  }
  char summary[64];
  std::snprintf(summary, sizeof summary, "Beside it, recorded: capture&lt;1&gt;.bvh, %.1f steps/min",
                report.recorded->analysis.cadence);
  CHECK_THAT(page, Contains(summary));
  // Without a recording, nothing of one.
  CHECK(without.find("recorded") == std::string::npos);
  CHECK(count(without, "<polyline class=\"series\"") == 3 * 3 + 2);
}
