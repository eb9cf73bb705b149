#pragma once
// The gait report: one self-contained HTML page, its charts SVG drawn here, for people to look at a
// walk as a biomechanics reviewer would. It shows the hip, knee and ankle angles over the normalised
// gait cycle beside a normative gait's, the feet's contact diagram, the pelvis's excursions, and the
// table of figures (gait_analysis.h; degrees, phases as % of the cycle, lengths as % of body height).
// With a recorded walk (a motion capture, analyse_motion) the page draws its curves, contacts and
// pelvis beside the walk's, and gives its figures a column of the table beside the walk's.

#include <optional>
#include <string>

#include "strider/motion/gait_analysis.h"
#include "strider/motion/gait_parameters.h"

namespace strider::report {

// Recorded motion measured as the walk is, its contacts derived (gait_analysis.h's analyse_motion).
struct RecordedGait {
  std::string name;               // as the page labels it, say the clip's file name
  double body_height = 0.0;       // model units of the recording
  motion::GaitAnalysis analysis;  // as measured
};

struct GaitReport {
  std::string humanoid;             // the humanoid's name, as the page titles it
  double body_height = 0.0;         // model units
  motion::ResolvedGait gait;        // as asked for
  motion::GaitAnalysis analysis;    // as measured
  std::optional<RecordedGait> recorded{};  // drawn beside the walk when given
};

// The page: UTF-8 HTML5 with inline CSS and SVG, no script and nothing fetched.
std::string gait_report_html(const GaitReport& report, const motion::NormativeGait& normal = motion::normal_gait());

}  // namespace strider::report
