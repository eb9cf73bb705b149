#include "strider/report/gait_report.h"

#include <string>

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
