#include "strider/motion/gait_parameters.h"

#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

namespace strider::motion {
namespace {

constexpr double seconds_per_minute = 60.0;
constexpr double step_length_per_frequency = 0.004;  // 4.7: per step/min, per unit of body height

// The three quantities 4.6 ties together.
struct Cadence {
  double velocity = 0.0;
  double step_length = 0.0;
  double step_frequency = 0.0;
};

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

double in_degrees(double angle) { return angle * 180.0 / std::numbers::pi; }

GaitError error(GaitErrorKind kind, std::string message) { return {kind, std::move(message)}; }

std::optional<GaitError> check_positive(std::string_view name, const std::optional<double>& value,
                                        std::string_view unit) {
  if (!value || (std::isfinite(*value) && *value > 0.0)) return std::nullopt;
  return error(GaitErrorKind::bad_value,
               std::string(name).append(" must be finite and positive, got ").append(number(*value)).append(unit));
}

std::optional<GaitError> check_angle(std::string_view name, double amplitude, double max) {
  if (std::isfinite(amplitude) && amplitude >= 0.0 && amplitude <= max) return std::nullopt;
  return error(GaitErrorKind::bad_determinant, std::string(name)
                                                   .append(" ")
                                                   .append(number(in_degrees(amplitude)))
                                                   .append(" degrees is outside [0, ")
                                                   .append(number(in_degrees(max)))
                                                   .append("] degrees"));
}

// A length given as model units whose range is [0, max_fraction of the body height].
std::optional<GaitError> check_length(std::string_view name, const std::optional<double>& value, double max_fraction,
                                      double body_height) {
  if (!value) return std::nullopt;
  const double max = max_fraction * body_height;
  if (std::isfinite(*value) && *value >= 0.0 && *value <= max) return std::nullopt;
  return error(GaitErrorKind::bad_determinant, std::string(name)
                                                   .append(" ")
                                                   .append(number(*value))
                                                   .append(" is outside [0, ")
                                                   .append(number(max))
                                                   .append("], ")
                                                   .append(number(max_fraction))
                                                   .append(" of body height ")
                                                   .append(number(body_height)));
}

std::optional<GaitError> check_inputs(const GaitParameters& p, double body_height) {
  if (auto e = check_positive("body height", body_height, "")) return e;
  if (auto e = check_positive("velocity", p.velocity, "")) return e;
  if (auto e = check_positive("step_length", p.step_length, "")) return e;
  if (auto e = check_positive("step_frequency", p.step_frequency, " steps/min")) return e;
  if (auto e = check_positive("double_support_time", p.double_support_time, " s")) return e;
  if (auto e = check_angle("pelvic_rotation", p.pelvic_rotation, max_pelvic_rotation)) return e;
  if (auto e = check_angle("pelvic_tilt", p.pelvic_tilt, max_pelvic_tilt)) return e;
  if (auto e = check_angle("stance_knee_flexion", p.stance_knee_flexion, max_stance_knee_flexion)) return e;
  if (auto e = check_angle("arm_swing", p.arm_swing, max_arm_swing)) return e;
  if (auto e = check_length("lateral_displacement", p.lateral_displacement, max_lateral_displacement_fraction, body_height)) {
    return e;
  }
  if (auto e = check_length("step_width", p.step_width, max_step_width_fraction, body_height)) return e;
  return std::nullopt;
}

// "velocity 2 and step_length 1": the given members of 4.6, and the body height when 4.7 was used.
std::string givens(const GaitParameters& p, double body_height) {
  std::string text;
  const auto add = [&text](std::string_view name, const std::optional<double>& value, std::string_view unit) {
    if (!value) return;
    if (!text.empty()) text.append(" and ");
    text.append(name).append(" ").append(number(*value)).append(unit);
  };
  add("velocity", p.velocity, "");
  add("step_length", p.step_length, "");
  add("step_frequency", p.step_frequency, " steps/min");
  const int given = int{p.velocity.has_value()} + int{p.step_length.has_value()} + int{p.step_frequency.has_value()};
  if (given < 2) add("body height", body_height, "");
  return text;
}

Cadence from_step_frequency(double step_frequency, double body_height) {
  const double step_length = step_length_per_frequency * step_frequency * body_height;
  return {step_length * step_frequency / seconds_per_minute, step_length, step_frequency};
}

Result<Cadence, GaitError> resolve_cadence(const GaitParameters& p, double body_height) {
  const auto& v = p.velocity;
  const auto& length = p.step_length;
  const auto& f = p.step_frequency;
  if (v && length && f) {
    const double expected = *length * *f / seconds_per_minute;
    if (std::abs(*v - expected) > gait_consistency_tolerance * expected) {
      return error(GaitErrorKind::inconsistent, std::string("velocity ")
                                                    .append(number(*v))
                                                    .append(", step_length ")
                                                    .append(number(*length))
                                                    .append(" and step_frequency ")
                                                    .append(number(*f))
                                                    .append(" steps/min disagree: velocity should be ")
                                                    .append(number(expected)));
    }
    return Cadence{expected, *length, *f};
  }
  if (v && length) return Cadence{*v, *length, seconds_per_minute * *v / *length};
  if (v && f) return Cadence{*v, seconds_per_minute * *v / *f, *f};
  if (length && f) return Cadence{*length * *f / seconds_per_minute, *length, *f};
  // One degree of freedom left: 4.7 closes the system. With velocity alone, 4.6 and 4.7 give
  // velocity = 0.004 * f^2 * H / 60.
  if (v) return from_step_frequency(std::sqrt(seconds_per_minute * *v / (step_length_per_frequency * body_height)),
                                    body_height);
  if (length) return from_step_frequency(*length / (step_length_per_frequency * body_height), body_height);
  return from_step_frequency(f.value_or(default_step_frequency), body_height);
}

std::optional<GaitError> check_step_frequency(const GaitParameters& p, double body_height, double step_frequency) {
  if (step_frequency <= max_step_frequency) return std::nullopt;
  std::string message = std::string("step_frequency ").append(number(step_frequency)).append(" steps/min");
  if (!p.step_frequency) message.append(", from ").append(givens(p, body_height)).append(",");
  return error(GaitErrorKind::too_fast,
               message.append(" is above the maximum of ").append(number(max_step_frequency)).append(" steps/min"));
}

Result<double, GaitError> double_support_time(const GaitParameters& p, double step_frequency, double step_time) {
  if (p.double_support_time) {
    const double t_ds = *p.double_support_time;
    if (t_ds < step_time) return t_ds;
    return error(GaitErrorKind::bad_double_support, std::string("double_support_time ")
                                                        .append(number(t_ds))
                                                        .append(" s is not below the step time ")
                                                        .append(number(step_time))
                                                        .append(" s at ")
                                                        .append(number(step_frequency))
                                                        .append(" steps/min: swing time would be ")
                                                        .append(number(step_time - t_ds))
                                                        .append(" s"));
  }
  const double t_ds = (-0.0016 * step_frequency + 0.2908) * 2.0 * step_time;  // 4.11
  if (t_ds > 0.0) return t_ds;
  return error(GaitErrorKind::bad_double_support, std::string("at step_frequency ")
                                                      .append(number(step_frequency))
                                                      .append(" steps/min formula 4.11 gives double_support_time ")
                                                      .append(number(t_ds))
                                                      .append(" s: give a double_support_time in (0, ")
                                                      .append(number(step_time))
                                                      .append(") s"));
}

}  // namespace

Result<ResolvedGait, GaitError> resolve_gait(const GaitParameters& parameters, double body_height) {
  if (auto e = check_inputs(parameters, body_height)) return *e;
  auto cadence = resolve_cadence(parameters, body_height);
  if (!cadence) return cadence.error();
  const Cadence& c = cadence.value();
  if (auto e = check_step_frequency(parameters, body_height, c.step_frequency)) return *e;

  ResolvedGait gait;
  gait.velocity = c.velocity;
  gait.step_length = c.step_length;
  gait.step_frequency = c.step_frequency;
  gait.step_time = seconds_per_minute / c.step_frequency;
  gait.cycle_time = 2.0 * gait.step_time;
  auto t_ds = double_support_time(parameters, c.step_frequency, gait.step_time);
  if (!t_ds) return t_ds.error();
  gait.double_support_time = t_ds.value();
  gait.stance_time = gait.step_time + gait.double_support_time;
  gait.swing_time = gait.step_time - gait.double_support_time;
  gait.double_support_fraction = 2.0 * gait.double_support_time / gait.cycle_time;

  gait.pelvic_rotation = parameters.pelvic_rotation;
  gait.pelvic_tilt = parameters.pelvic_tilt;
  gait.lateral_displacement =
      parameters.lateral_displacement.value_or(default_lateral_displacement_fraction * body_height);
  gait.step_width = parameters.step_width.value_or(default_step_width_fraction * body_height);
  gait.stance_knee_flexion = parameters.stance_knee_flexion;
  gait.arm_swing = parameters.arm_swing;
  return gait;
}

}  // namespace strider::motion
