#include "strider/motion/gait_parameters.h"

#include <limits>
#include <numbers>
#include <string>

#include <catch2/catch.hpp>

using namespace strider::motion;

namespace {

constexpr double human_height = 1.75;  // metres, so model units are metres here

ResolvedGait resolve(const GaitParameters& parameters, double body_height = human_height) {
  auto gait = resolve_gait(parameters, body_height);
  if (!gait) FAIL(gait.error().message);
  return gait.value();
}

GaitError resolve_error(const GaitParameters& parameters, double body_height = human_height) {
  auto gait = resolve_gait(parameters, body_height);
  REQUIRE_FALSE(gait.ok());
  return gait.error();
}

void check_same(const ResolvedGait& a, const ResolvedGait& b) {
  CHECK(a.velocity == Approx(b.velocity).epsilon(1e-12));
  CHECK(a.step_length == Approx(b.step_length).epsilon(1e-12));
  CHECK(a.step_frequency == Approx(b.step_frequency).epsilon(1e-12));
  CHECK(a.double_support_time == Approx(b.double_support_time).epsilon(1e-12));
  CHECK(a.cycle_time == Approx(b.cycle_time).epsilon(1e-12));
  CHECK(a.step_time == Approx(b.step_time).epsilon(1e-12));
  CHECK(a.stance_time == Approx(b.stance_time).epsilon(1e-12));
  CHECK(a.swing_time == Approx(b.swing_time).epsilon(1e-12));
  CHECK(a.double_support_fraction == Approx(b.double_support_fraction).epsilon(1e-12));
}

}  // namespace

TEST_CASE("4.7 gives a 1.75 m human at 110 steps/min a 0.77 m step", "[gait]") {
  GaitParameters parameters;
  parameters.step_frequency = 110.0;
  const ResolvedGait gait = resolve(parameters);
  CHECK(gait.step_length == Approx(0.004 * 110.0 * 1.75));
  CHECK(gait.step_length == Approx(0.77));
  CHECK(gait.velocity == Approx(0.77 * 110.0 / 60.0));  // 4.6, 1.41 m/s
}

TEST_CASE("the step times follow 4.8 to 4.11", "[gait]") {
  GaitParameters parameters;
  parameters.step_frequency = 120.0;
  const ResolvedGait gait = resolve(parameters);
  CHECK(gait.step_time == Approx(0.5));                         // 60 / 120
  CHECK(gait.cycle_time == Approx(1.0));                        // 4.8
  CHECK(gait.double_support_time == Approx(-0.0016 * 120.0 + 0.2908));  // 4.11, times t_cycle = 1
  CHECK(gait.stance_time == Approx(0.5 + 0.0988));              // 4.9
  CHECK(gait.swing_time == Approx(0.5 - 0.0988));               // 4.10
  CHECK(gait.stance_time + gait.swing_time == Approx(gait.cycle_time));
  CHECK(gait.double_support_fraction == Approx(2.0 * 0.0988));
}

TEST_CASE("a given double support time replaces 4.11", "[gait]") {
  GaitParameters parameters;
  parameters.step_frequency = 120.0;
  parameters.double_support_time = 0.2;
  const ResolvedGait gait = resolve(parameters);
  CHECK(gait.double_support_time == 0.2);
  CHECK(gait.stance_time == Approx(0.7));
  CHECK(gait.swing_time == Approx(0.3));
}

TEST_CASE("every subset of velocity, step length and step frequency resolves to the same walk", "[gait]") {
  GaitParameters by_frequency;
  by_frequency.step_frequency = 110.0;
  const ResolvedGait reference = resolve(by_frequency);
  const double v = reference.velocity;
  const double length = reference.step_length;
  const double f = reference.step_frequency;

  GaitParameters p;
  SECTION("velocity") { p.velocity = v; }
  SECTION("step length") { p.step_length = length; }
  SECTION("step frequency") { p.step_frequency = f; }
  SECTION("velocity and step length") {
    p.velocity = v;
    p.step_length = length;
  }
  SECTION("velocity and step frequency") {
    p.velocity = v;
    p.step_frequency = f;
  }
  SECTION("step length and step frequency") {
    p.step_length = length;
    p.step_frequency = f;
  }
  SECTION("all three") {
    p.velocity = v;
    p.step_length = length;
    p.step_frequency = f;
  }
  const ResolvedGait gait = resolve(p);
  check_same(gait, reference);
  CHECK(gait.velocity == Approx(gait.step_length * gait.step_frequency / 60.0).epsilon(1e-12));  // 4.6
}

TEST_CASE("two given quantities override 4.7", "[gait]") {
  GaitParameters parameters;
  parameters.velocity = 1.0;
  parameters.step_length = 0.5;
  const ResolvedGait gait = resolve(parameters);
  CHECK(gait.step_frequency == Approx(120.0));  // not 0.5 / (0.004 * 1.75) = 71.4
}

TEST_CASE("with nothing given the walk is the default step frequency", "[gait]") {
  const ResolvedGait gait = resolve(GaitParameters{}, 7.3858);
  CHECK(gait.step_frequency == default_step_frequency);
  CHECK(gait.step_length == Approx(0.004 * 110.0 * 7.3858));
}

TEST_CASE("the gait determinants default to the thesis's and Saunders's values", "[gait]") {
  const ResolvedGait gait = resolve(GaitParameters{});
  CHECK(gait.pelvic_rotation == Approx(3.0 * std::numbers::pi / 180.0));
  CHECK(gait.pelvic_tilt == Approx(5.0 * std::numbers::pi / 180.0));
  CHECK(gait.lateral_displacement == Approx(0.0125 * human_height));
  CHECK(gait.step_width == Approx(0.065 * human_height));  // 11 cm
  CHECK(gait.stance_knee_flexion == Approx(15.0 * std::numbers::pi / 180.0));
  CHECK(gait.arm_swing == Approx(15.0 * std::numbers::pi / 180.0));

  GaitParameters parameters;
  parameters.pelvic_rotation = 0.0;
  parameters.lateral_displacement = 0.03;
  parameters.step_width = 0.2;
  const ResolvedGait custom = resolve(parameters);
  CHECK(custom.pelvic_rotation == 0.0);
  CHECK(custom.lateral_displacement == 0.03);
  CHECK(custom.step_width == 0.2);
}

TEST_CASE("inconsistent velocity, step length and step frequency are refused", "[gait]") {
  GaitParameters parameters;
  parameters.velocity = 2.0;
  parameters.step_length = 1.0;
  parameters.step_frequency = 100.0;
  const GaitError error = resolve_error(parameters);
  CHECK(error.kind == GaitErrorKind::inconsistent);
  CHECK(error.message == "velocity 2, step_length 1 and step_frequency 100 steps/min disagree: velocity should be 1.667");
}

TEST_CASE("values that are not finite and positive are refused", "[gait]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  GaitParameters p;
  double body_height = human_height;
  std::string message;
  SECTION("velocity") {
    p.velocity = -1.0;
    message = "velocity must be finite and positive, got -1";
  }
  SECTION("step length") {
    p.step_length = nan;
    message = "step_length must be finite and positive, got nan";
  }
  SECTION("step frequency") {
    p.step_frequency = 0.0;
    message = "step_frequency must be finite and positive, got 0 steps/min";
  }
  SECTION("double support time") {
    p.double_support_time = inf;
    message = "double_support_time must be finite and positive, got inf s";
  }
  SECTION("body height") {
    body_height = 0.0;
    message = "body height must be finite and positive, got 0";
  }
  const GaitError error = resolve_error(p, body_height);
  CHECK(error.kind == GaitErrorKind::bad_value);
  CHECK(error.message == message);
}

TEST_CASE("step frequency is capped at 182 steps/min", "[gait]") {
  GaitParameters p;
  SECTION("182 itself walks, given a double support time") {
    p.step_frequency = 182.0;
    p.double_support_time = 0.05;
    CHECK(resolve(p).step_frequency == 182.0);
  }
  SECTION("at 182, 4.11 leaves no double support") {
    p.step_frequency = 182.0;
    const GaitError error = resolve_error(p);
    CHECK(error.kind == GaitErrorKind::bad_double_support);
    CHECK(error.message ==
          "at step_frequency 182 steps/min formula 4.11 gives double_support_time -0.0002637 s: give a "
          "double_support_time in (0, 0.3297) s");
  }
  SECTION("above 182") {
    p.step_frequency = 182.5;
    const GaitError error = resolve_error(p);
    CHECK(error.kind == GaitErrorKind::too_fast);
    CHECK(error.message == "step_frequency 182.5 steps/min is above the maximum of 182 steps/min");
  }
  SECTION("a velocity that needs more than 182") {
    p.velocity = 4.0;  // 4.6 and 4.7: f = sqrt(60 * 4 / (0.004 * 1.75)) = 185.2
    const GaitError error = resolve_error(p);
    CHECK(error.kind == GaitErrorKind::too_fast);
    CHECK(error.message ==
          "step_frequency 185.2 steps/min, from velocity 4 and body height 1.75, is above the maximum of 182 steps/min");
  }
  SECTION("a velocity and step length that need more than 182") {
    p.velocity = 2.0;
    p.step_length = 0.5;
    CHECK(resolve_error(p).message ==
          "step_frequency 240 steps/min, from velocity 2 and step_length 0.5, is above the maximum of 182 steps/min");
  }
}

TEST_CASE("a double support time as long as the step is refused", "[gait]") {
  GaitParameters p;
  p.step_frequency = 110.0;
  p.double_support_time = 0.6;
  const GaitError error = resolve_error(p);
  CHECK(error.kind == GaitErrorKind::bad_double_support);
  CHECK(error.message ==
        "double_support_time 0.6 s is not below the step time 0.5455 s at 110 steps/min: swing time would be -0.05455 s");
}

TEST_CASE("gait determinants out of range are refused", "[gait]") {
  GaitParameters p;
  SECTION("pelvic rotation") {
    p.pelvic_rotation = degrees(20.0);
    CHECK(resolve_error(p).message == "pelvic_rotation 20 degrees is outside [0, 15] degrees");
  }
  SECTION("pelvic tilt") {
    p.pelvic_tilt = -degrees(1.0);
    CHECK(resolve_error(p).message == "pelvic_tilt -1 degrees is outside [0, 15] degrees");
  }
  SECTION("stance knee flexion") {
    p.stance_knee_flexion = degrees(50.0);
    CHECK(resolve_error(p).message == "stance_knee_flexion 50 degrees is outside [0, 45] degrees");
  }
  SECTION("arm swing") {
    p.arm_swing = degrees(90.0);
    CHECK(resolve_error(p).message == "arm_swing 90 degrees is outside [0, 60] degrees");
  }
  SECTION("lateral displacement") {
    p.lateral_displacement = 0.1;
    CHECK(resolve_error(p).message == "lateral_displacement 0.1 is outside [0, 0.0875], 0.05 of body height 1.75");
  }
  SECTION("step width") {
    p.step_width = 0.5;
    CHECK(resolve_error(p).message == "step_width 0.5 is outside [0, 0.4375], 0.25 of body height 1.75");
  }
  CHECK(resolve_error(p).kind == GaitErrorKind::bad_determinant);
}
