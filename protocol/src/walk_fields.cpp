#include "walk_fields.h"

#include <cmath>
#include <string>
#include <utility>

#include "fault.h"
#include "motion_fields.h"

namespace strider::protocol {
namespace {

std::string number_text(double value) { return Json(value).dump(); }

motion::GaitParameters gait_parameters_of(const Field& field) {
  const Object fields = field.object({"velocity", "step_length", "step_frequency", "double_support_time",
                                      "pelvic_rotation", "pelvic_tilt", "lateral_displacement", "step_width",
                                      "stance_knee_flexion", "arm_swing"});
  const auto given = [&fields](std::string_view name) -> std::optional<double> {
    const auto value = fields.optional(name);
    return value ? std::optional(value->number()) : std::nullopt;
  };
  motion::GaitParameters gait;
  gait.velocity = given("velocity");
  gait.step_length = given("step_length");
  gait.step_frequency = given("step_frequency");
  gait.double_support_time = given("double_support_time");
  gait.lateral_displacement = given("lateral_displacement");
  gait.step_width = given("step_width");
  gait.pelvic_rotation = fields.number_or("pelvic_rotation", gait.pelvic_rotation);
  gait.pelvic_tilt = fields.number_or("pelvic_tilt", gait.pelvic_tilt);
  gait.stance_knee_flexion = fields.number_or("stance_knee_flexion", gait.stance_knee_flexion);
  gait.arm_swing = fields.number_or("arm_swing", gait.arm_swing);
  return gait;
}

// Points [x, z] of the ground plane through which a Cardinal spline runs.
motion::Curve<2> path_of(const Field& field) {
  const std::vector<Field> points = field.elements();
  if (points.size() < 2) field.reject("expected at least 2 points [x, z]");
  std::vector<motion::CurvePoint<2>> knots;
  for (const Field& point : points) {
    double xz[2] = {};
    point.numbers(xz);
    if (!(std::abs(xz[0]) <= max_coordinate && std::abs(xz[1]) <= max_coordinate)) {
      point.reject("expected coordinates within +-1e9");
    }
    knots.emplace_back(xz[0], xz[1]);
  }
  auto curve = motion::Curve<2>::cardinal(knots);
  if (!curve) field.reject(curve.error());
  return std::move(curve).value();
}

std::vector<motion::GaitChange> changes_of(const Field& field, double body_height, const Limits& limits) {
  std::vector<motion::GaitChange> changes;
  for (const Field& element : field.elements()) {
    const Object change = element.object({"time", "gait"});
    changes.push_back({time_of(change.required("time"), limits), gait_of(change.required("gait"), body_height)});
  }
  return changes;
}

}  // namespace

double time_of(const Field& field, const Limits& limits) {
  const double time = field.number();
  if (std::abs(time) > limits.max_seconds) {
    fail(ErrorCode::limit_exceeded, joined(field.path(), ": ", number_text(time), " s is further from 0 than max_seconds (",
                                           number_text(limits.max_seconds), ")"));
  }
  return time;
}

double fps_of(const Object& fields, const Limits& limits) {
  const Field field = fields.required("fps");
  const double fps = field.number();
  if (!(fps >= min_fps)) field.reject(joined("expected frames per second from ", number_text(min_fps)));
  if (fps > limits.max_fps) {
    fail(ErrorCode::limit_exceeded, joined(number_text(fps), " fps is more than max_fps (", number_text(limits.max_fps), ")"));
  }
  return fps;
}

motion::ResolvedGait gait_of(const Field& field, double body_height) {
  const auto gait = motion::resolve_gait(gait_parameters_of(field), body_height);
  if (!gait) throw Fault{ErrorCode::bad_request, gait.error().message, field.path()};
  return gait.value();
}

WalkSpec walk_spec_of(const Object& fields, const motion::Skeleton& skeleton, const Limits& limits) {
  WalkSpec spec;
  const auto gait = fields.optional("gait");
  spec.gait = gait ? gait_of(*gait, skeleton.body_height())
                   : motion::resolve_gait({}, skeleton.body_height()).value();
  spec.ends.from_standing = fields.boolean_or("from_standing", false);
  if (const auto stop_after = fields.optional("stop_after")) spec.ends.stop_after = time_of(*stop_after, limits);
  if (const auto path = fields.optional("path")) spec.path = path_of(*path);
  if (const auto changes = fields.optional("changes")) spec.changes = changes_of(*changes, skeleton.body_height(), limits);
  return spec;
}

motion::Walk walk_of(const motion::SharedSkeleton& skeleton, const WalkSpec& spec, const std::string& path) {
  auto walk = motion::Walk::build(skeleton, spec.gait, spec.path, spec.ends, spec.changes);
  if (!walk) throw Fault{ErrorCode::bad_request, walk.error(), path};
  return std::move(walk).value();
}

motion::Walk walk_with_change(const motion::Walk& walk, const motion::GaitChange& change, const std::string& path) {
  auto changed = walk.with_change(change);
  if (!changed) throw Fault{ErrorCode::bad_request, changed.error(), path};
  return std::move(changed).value();
}

Json gait_json(const motion::ResolvedGait& gait) {
  return {{"velocity", gait.velocity},
          {"step_length", gait.step_length},
          {"step_frequency", gait.step_frequency},
          {"double_support_time", gait.double_support_time},
          {"cycle_time", gait.cycle_time},
          {"step_time", gait.step_time},
          {"stance_time", gait.stance_time},
          {"swing_time", gait.swing_time},
          {"double_support_fraction", gait.double_support_fraction},
          {"pelvic_rotation", gait.pelvic_rotation},
          {"pelvic_tilt", gait.pelvic_tilt},
          {"lateral_displacement", gait.lateral_displacement},
          {"step_width", gait.step_width},
          {"stance_knee_flexion", gait.stance_knee_flexion},
          {"arm_swing", gait.arm_swing}};
}

FrameContacts frame_contacts(const std::array<motion::FootPoints, 2>& feet, const motion::WorldPose& world,
                             const motion::FootContacts& contacts) {
  FrameContacts frame;
  for (int side = 0; side < 2; ++side) {
    const motion::ContactPoints points = motion::contact_points(feet[static_cast<std::size_t>(side)], world);
    frame.points[2 * side] = points.heel;
    frame.points[2 * side + 1] = points.ball;
    frame.down[2 * side] = contacts[side].heel;
    frame.down[2 * side + 1] = contacts[side].ball;
  }
  return frame;
}

Json contacts_json(const FrameContacts& contacts) {
  Json json = Json::object();
  Json down = Json::array();
  for (std::size_t i = 0; i < contact_point_names.size(); ++i) {
    const std::string name(contact_point_names[i]);
    json[name] = json_of(contacts.points[i]);
    if (contacts.down[i]) down.push_back(name);
  }
  json["down"] = std::move(down);
  return json;
}

}  // namespace strider::protocol
