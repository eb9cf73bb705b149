// gait.report: a walk measured as a reviewer would (gait_analysis.h) against the normal gait, as
// figures, and as the page strider::report draws.

#include <string>

#include "motion_fields.h"
#include "operations.h"
#include "walk_fields.h"
#include "strider/motion/gait_analysis.h"
#include "strider/report/gait_report.h"

namespace strider::protocol {
namespace {

Json agreement_json(const motion::Agreement& agreement) { return {{"r", agreement.r}, {"rms", agreement.rms}}; }

Json events_json(const motion::FootEvents& events) {
  return {{"foot_flat", events.foot_flat}, {"heel_off", events.heel_off}, {"toe_off", events.toe_off}};
}

Json figures_json(const motion::GaitAnalysis& a) {
  return {{"cadence", a.cadence},
          {"cycle_time", a.cycle_time},
          {"step_length", a.step_length},
          {"velocity", a.velocity},
          {"double_support", a.double_support},
          {"left", events_json(a.events[0])},
          {"right", events_json(a.events[1])},
          {"foot_pitch_at_contact", a.foot_pitch_at_contact},
          {"pelvis_vertical", a.pelvis_vertical},
          {"pelvis_lateral", a.pelvis_lateral},
          {"step_width", a.step_width},
          {"knee_at_contact", a.knee_at_contact},
          {"knee_loading_peak", a.knee_loading_peak},
          {"knee_late_stance", a.knee_late_stance},
          {"knee_swing_peak", a.knee_swing_peak},
          {"knee_swing_peak_phase", a.knee_swing_peak_phase},
          {"peak_joint_speed", a.peak_joint_speed},
          {"fastest_joint", a.fastest_joint},
          {"hip", agreement_json(a.hip)},
          {"knee", agreement_json(a.knee)},
          {"ankle", agreement_json(a.ankle)}};
}

}  // namespace

Json gait_report(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"humanoid", "gait", "html"});
  const motion::SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  const bool with_html = fields.boolean_or("html", false);
  WalkSpec spec;
  const auto gait = fields.optional("gait");
  spec.gait = gait ? gait_of(*gait, skeleton->body_height()) : motion::resolve_gait({}, skeleton->body_height()).value();
  const motion::Walk walk = walk_of(skeleton, spec, "$.gait");
  auto analysis = motion::analyse_walk(walk);
  if (!analysis) fields.required("humanoid").reject(analysis.error());
  Json result = {{"gait", gait_json(walk.gait())}, {"figures", figures_json(analysis.value())}};
  if (with_html) {
    const report::GaitReport page{fields.required("humanoid").string(), skeleton->body_height(), walk.gait(),
                                  std::move(analysis).value()};
    result["html"] = report::gait_report_html(page);
  }
  return result;
}

}  // namespace strider::protocol
