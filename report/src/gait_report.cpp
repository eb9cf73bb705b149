#include "strider/report/gait_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <span>
#include <string_view>
#include <vector>

namespace strider::report {
namespace {

using motion::cycle_samples;
using motion::CycleCurve;
using motion::FootState;

std::string number(double value, int decimals) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string escaped(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A curve over the cycle to draw: its values at evenly spaced phases from 0 to 1.
struct Series {
  std::string label;
  std::string colour;
  bool dashed = false;
  std::vector<double> values;
};

std::vector<double> values_of(const CycleCurve& curve) { return {curve.begin(), curve.end()}; }

// The chart area, in SVG user units.
constexpr double chart_width = 600.0;
constexpr double chart_height = 230.0;
constexpr double left_margin = 46.0;
constexpr double right_margin = 150.0;  // for the legend
constexpr double top_margin = 24.0;
constexpr double bottom_margin = 30.0;

// A line chart of `series` over the gait cycle (0-100%), with a y axis in `unit` rounded out to
// multiples of `grid`, and vertical lines at `marks` (phases, labelled).
std::string line_chart(std::string_view id, std::string_view title, std::string_view unit, double grid,
                       std::span<const Series> series, std::span<const std::pair<double, std::string>> marks) {
  double low = 1e300;
  double high = -1e300;
  for (const Series& s : series) {
    for (double v : s.values) {
      low = std::min(low, v);
      high = std::max(high, v);
    }
  }
  low = grid * std::floor(low / grid);
  high = grid * std::ceil(high / grid);
  if (high - low < grid) high = low + grid;
  const double plot_width = chart_width - left_margin - right_margin;
  const double plot_height = chart_height - top_margin - bottom_margin;
  const auto x_of = [&](double phase) { return left_margin + phase * plot_width; };
  const auto y_of = [&](double value) { return top_margin + (high - value) / (high - low) * plot_height; };

  std::string svg = "<svg id=\"" + std::string(id) + "\" class=\"chart\" viewBox=\"0 0 " + number(chart_width, 0) + " " +
                    number(chart_height, 0) + "\" role=\"img\" aria-label=\"" + escaped(title) + "\">";
  svg += "<title>" + escaped(title) + "</title>";
  svg += "<text class=\"title\" x=\"" + number(left_margin, 1) + "\" y=\"15\">" + escaped(title) + " (" + escaped(unit) + ")</text>";
  for (double v = low; v <= high + 1e-9; v += grid) {
    const double y = y_of(v);
    svg += "<line class=\"grid\" x1=\"" + number(x_of(0.0), 1) + "\" x2=\"" + number(x_of(1.0), 1) + "\" y1=\"" +
           number(y, 1) + "\" y2=\"" + number(y, 1) + "\"/>";
    svg += "<text class=\"tick\" x=\"" + number(left_margin - 6.0, 1) + "\" y=\"" + number(y + 4.0, 1) +
           "\" text-anchor=\"end\">" + number(v, std::abs(grid) < 1.0 ? 1 : 0) + "</text>";
  }
  for (int percent = 0; percent <= 100; percent += 10) {
    const double x = x_of(percent / 100.0);
    svg += "<line class=\"grid\" x1=\"" + number(x, 1) + "\" x2=\"" + number(x, 1) + "\" y1=\"" + number(top_margin, 1) +
           "\" y2=\"" + number(top_margin + plot_height, 1) + "\"/>";
    svg += "<text class=\"tick\" x=\"" + number(x, 1) + "\" y=\"" + number(chart_height - 12.0, 1) +
           "\" text-anchor=\"middle\">" + std::to_string(percent) + "%</text>";
  }
  double mark_y = top_margin + 10.0;  // each mark's label below the one before
  for (const auto& [phase, label] : marks) {
    const double x = x_of(phase);
    svg += "<line class=\"mark\" x1=\"" + number(x, 1) + "\" x2=\"" + number(x, 1) + "\" y1=\"" + number(top_margin, 1) +
           "\" y2=\"" + number(top_margin + plot_height, 1) + "\"/>";
    svg += "<text class=\"tick\" x=\"" + number(x + 3.0, 1) + "\" y=\"" + number(mark_y, 1) + "\">" + escaped(label) + "</text>";
    mark_y += 12.0;
  }
  double legend_y = top_margin + 8.0;
  for (const Series& s : series) {
    std::string points;
    for (std::size_t i = 0; i < s.values.size(); ++i) {
      const double phase = static_cast<double>(i) / static_cast<double>(s.values.size() - 1);
      points += number(x_of(phase), 1) + "," + number(y_of(s.values[i]), 1) + " ";
    }
    const std::string dash = s.dashed ? " stroke-dasharray=\"5 3\"" : "";
    svg += "<polyline class=\"series\" fill=\"none\" stroke=\"" + s.colour + "\" stroke-width=\"2\"" + dash + " points=\"" +
           points + "\"><title>" + escaped(s.label) + "</title></polyline>";
    const double legend_x = chart_width - right_margin + 12.0;
    svg += "<line x1=\"" + number(legend_x, 1) + "\" x2=\"" + number(legend_x + 22.0, 1) + "\" y1=\"" + number(legend_y, 1) +
           "\" y2=\"" + number(legend_y, 1) + "\" stroke=\"" + s.colour + "\" stroke-width=\"2\"" + dash + "/>";
    svg += "<text class=\"legend\" x=\"" + number(legend_x + 28.0, 1) + "\" y=\"" + number(legend_y + 4.0, 1) + "\">" +
           escaped(s.label) + "</text>";
    legend_y += 18.0;
  }
  return svg + "</svg>";
}

// Each foot's contact with the ground over the left foot's cycle, as bars of the rockers, in the SVG
// element `id` under `heading`; `label` names the diagram.
std::string contact_diagram(std::string_view id, std::string_view label, std::string_view heading,
                            const motion::GaitAnalysis& analysis) {
  const double width = chart_width;
  const double height = 110.0;
  const double plot_width = width - left_margin - right_margin;
  const auto x_of = [&](double phase) { return left_margin + phase * plot_width; };
  const auto colour = [](FootState state) {
    switch (state) {
      case FootState::heel: return "#d98c1f";
      case FootState::flat: return "#2e8b57";
      case FootState::ball: return "#3a6fc4";
      case FootState::swing: break;
    }
    return "none";
  };
  std::string svg = "<svg id=\"" + std::string(id) + "\" class=\"chart\" viewBox=\"0 0 " + number(width, 0) + " " +
                    number(height, 0) + "\" role=\"img\" aria-label=\"" + escaped(label) + "\"><title>" + escaped(label) + "</title>";
  svg += "<text class=\"title\" x=\"" + number(left_margin, 1) + "\" y=\"15\">" + escaped(heading) + "</text>";
  const char* names[2] = {"left", "right"};
  for (int side = 0; side < 2; ++side) {
    const double y = 28.0 + 26.0 * side;
    svg += "<text class=\"tick\" x=\"" + number(left_margin - 6.0, 1) + "\" y=\"" + number(y + 13.0, 1) +
           "\" text-anchor=\"end\">" + names[side] + "</text>";
    svg += "<rect class=\"track\" x=\"" + number(x_of(0.0), 1) + "\" y=\"" + number(y, 1) + "\" width=\"" +
           number(plot_width, 1) + "\" height=\"18\"/>";
    int begin = 0;
    for (int k = 1; k <= cycle_samples; ++k) {
      const auto& feet = analysis.feet[side];
      if (k < cycle_samples && feet[k] == feet[begin]) continue;
      if (feet[begin] != FootState::swing) {
        const double from = static_cast<double>(begin) / (cycle_samples - 1);
        const double to = static_cast<double>(std::min(k, cycle_samples - 1)) / (cycle_samples - 1);
        svg += std::string("<rect class=\"contact\" data-state=\"") +
               (feet[begin] == FootState::heel ? "heel" : feet[begin] == FootState::flat ? "flat" : "ball") + "\" x=\"" +
               number(x_of(from), 1) + "\" y=\"" + number(y, 1) + "\" width=\"" + number(x_of(to) - x_of(from), 1) +
               "\" height=\"18\" fill=\"" + colour(feet[begin]) + "\"/>";
      }
      begin = k;
    }
  }
  for (int percent = 0; percent <= 100; percent += 10) {
    svg += "<text class=\"tick\" x=\"" + number(x_of(percent / 100.0), 1) + "\" y=\"" + number(height - 20.0, 1) +
           "\" text-anchor=\"middle\">" + std::to_string(percent) + "%</text>";
  }
  const std::array<std::pair<const char*, FootState>, 3> keys = {
      std::pair{"heel only", FootState::heel}, std::pair{"foot flat", FootState::flat}, std::pair{"ball only", FootState::ball}};
  double key_y = 32.0;
  for (const auto& [label, state] : keys) {
    const double key_x = width - right_margin + 12.0;
    svg += "<rect x=\"" + number(key_x, 1) + "\" y=\"" + number(key_y - 8.0, 1) + "\" width=\"22\" height=\"10\" fill=\"" +
           colour(state) + "\"/><text class=\"legend\" x=\"" + number(key_x + 28.0, 1) + "\" y=\"" + number(key_y + 1.0, 1) +
           "\">" + label + "</text>";
    key_y += 18.0;
  }
  return svg + "</svg>";
}

std::string percent(double fraction, int decimals = 1) { return number(100.0 * fraction, decimals) + "%"; }

// One analysis's figures, a row of the table each, lengths in the units of a body `height` tall.
std::vector<std::string> measured(const motion::GaitAnalysis& a, double height) {
  const auto agreement = [](const motion::Agreement& g) { return "r " + number(g.r, 3) + ", RMS " + number(g.rms, 1) + "°"; };
  const auto both = [](double left, double right) { return percent(left) + ", " + percent(right); };
  return {number(a.cadence, 1) + " steps/min",
          number(a.step_length, 3) + " units (" + percent(a.step_length / height) + " of height)",
          number(a.velocity, 3) + " units/s",
          percent(a.double_support),
          both(a.events[0].foot_flat, a.events[1].foot_flat),
          both(a.events[0].heel_off, a.events[1].heel_off),
          both(a.events[0].toe_off, a.events[1].toe_off),
          number(a.foot_pitch_at_contact, 1) + "° toes up",
          percent(a.pelvis_vertical, 2) + " of height",
          percent(a.pelvis_lateral, 2) + " of height",
          percent(a.step_width, 2) + " of height",
          number(a.knee_at_contact, 1) + "°",
          number(a.knee_loading_peak, 1) + "°",
          "at most " + number(a.knee_late_stance, 1) + "°",
          number(a.knee_swing_peak, 1) + "° at " + percent(a.knee_swing_peak_phase, 0),
          number(a.peak_joint_speed, 0) + "°/s (" + a.fastest_joint + ")",
          agreement(a.hip),
          agreement(a.knee),
          agreement(a.ankle)};
}

// Each row's figure, and the normal gait's value beside what the walk asked for.
std::vector<std::pair<std::string, std::string>> references(const GaitReport& report) {
  const motion::ResolvedGait& g = report.gait;
  return {{"cadence", "asked " + number(g.step_frequency, 1)},
          {"step length", "asked " + number(g.step_length, 3)},
          {"velocity", "asked " + number(g.velocity, 3)},
          {"double support", "asked " + percent(g.double_support_fraction)},
          {"foot flat (left, right)", "8–12%"},
          {"heel-off (left, right)", "30–35%"},
          {"toe-off (left, right)", "60–62%"},
          {"foot pitch at contact", "15–25°"},
          {"pelvis vertical travel", "2–3%"},
          {"pelvis lateral travel", "2–3%"},
          {"step width", "4–6%"},
          {"knee at contact", "4°"},
          {"knee loading-response peak",
           "asked " + number(g.stance_knee_flexion * 180.0 / 3.14159265358979323846, 1) + "°; normal 17°"},
          {"knee in late stance (35–50%)", "5–10°"},
          {"knee swing peak", "58° at 72%"},
          {"peak joint speed", "knee ≈ 450°/s"},
          {"hip flexion against normal", "—"},
          {"knee flexion against normal", "—"},
          {"ankle dorsiflexion against normal", "—"}};
}

std::string figures_table(const GaitReport& report) {
  const auto rows = references(report);
  const std::vector<std::string> walk = measured(report.analysis, report.body_height);
  const std::vector<std::string> recorded =
      report.recorded ? measured(report.recorded->analysis, report.recorded->body_height) : std::vector<std::string>{};
  std::string table = "<table id=\"figures\"><thead><tr><th>figure</th><th>this walk</th>";
  if (report.recorded) table += "<th>" + escaped(report.recorded->name) + " (recorded)</th>";
  table += "<th>normal gait</th></tr></thead><tbody>";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    table += "<tr><td>" + escaped(rows[i].first) + "</td><td>" + escaped(walk[i]) + "</td>";
    if (report.recorded) table += "<td>" + escaped(recorded[i]) + "</td>";
    table += "<td>" + escaped(rows[i].second) + "</td></tr>";
  }
  return table + "</tbody></table>";
}

constexpr std::string_view style = R"(
body { font: 15px/1.45 system-ui, sans-serif; margin: 2rem auto; max-width: 980px; color: #1d232a; padding: 0 1rem; }
h1 { font-size: 1.5rem; margin-bottom: 0.2rem; }
p.summary { color: #4b5563; margin-top: 0; }
section { margin: 1.6rem 0; }
.charts { display: grid; grid-template-columns: 1fr; gap: 0.8rem; }
svg.chart { width: 100%; height: auto; background: #fafbfc; border: 1px solid #e3e7eb; border-radius: 6px; }
svg .grid { stroke: #e3e7eb; stroke-width: 1; }
svg .mark { stroke: #9aa5b1; stroke-width: 1; stroke-dasharray: 2 3; }
svg .track { fill: #f0f2f5; }
svg text { font: 11px system-ui, sans-serif; fill: #4b5563; }
svg text.title { font-size: 13px; fill: #1d232a; font-weight: 600; }
table { border-collapse: collapse; width: 100%; }
th, td { text-align: left; padding: 0.3rem 0.6rem; border-bottom: 1px solid #e3e7eb; }
th { background: #f5f7f9; }
)";

// The series of one joint's chart: the walk's legs, the recording's, and the normal curve.
std::vector<Series> joint_series(const GaitReport& report, CycleCurve motion::LegCurves::*joint, const std::vector<double>& normal) {
  const motion::LegCurves* legs = report.analysis.legs;
  std::vector<Series> series = {Series{"left", "#1f6fd1", false, values_of(legs[0].*joint)},
                                Series{"right", "#e07b00", false, values_of(legs[1].*joint)}};
  if (report.recorded) {
    const motion::LegCurves* recorded = report.recorded->analysis.legs;
    series.push_back(Series{"recorded left", "#0e9f8e", false, values_of(recorded[0].*joint)});
    series.push_back(Series{"recorded right", "#c2185b", false, values_of(recorded[1].*joint)});
  }
  series.push_back(Series{"normal gait (OpenSim)", "#8a8f98", true, normal});
  return series;
}

// The pelvis's excursions, % of body height: the walk's, and the recording's.
std::vector<Series> pelvis_series(const GaitReport& report) {
  const auto percents = [](const CycleCurve& curve) {
    std::vector<double> values;
    for (double v : curve) values.push_back(100.0 * v);
    return values;
  };
  const motion::GaitAnalysis& a = report.analysis;
  std::vector<Series> series = {Series{"vertical, above its lowest", "#2e8b57", false, percents(a.pelvis_height)},
                                Series{"lateral, to the left", "#8e44ad", false, percents(a.pelvis_side)}};
  if (report.recorded) {
    const motion::GaitAnalysis& r = report.recorded->analysis;
    series.push_back(Series{"recorded vertical", "#7cb342", true, percents(r.pelvis_height)});
    series.push_back(Series{"recorded lateral", "#ba68c8", true, percents(r.pelvis_side)});
  }
  return series;
}

std::string summary(const GaitReport& report) {
  std::string text = "<p class=\"summary\">" + number(report.gait.step_frequency, 1) + " steps/min, step length " +
                     number(report.gait.step_length, 3) + " units, " + number(report.gait.velocity, 3) + " units/s; body height " +
                     number(report.body_height, 3) +
                     " units. Measured from the walk's joint positions and the contacts its frames report, over one "
                     "cycle from the left heel strike; angles from the rest pose, the curves of both legs against "
                     "OpenSim's normal gait (normal.mot).</p>\n";
  if (!report.recorded) return text;
  const RecordedGait& r = *report.recorded;
  return text + "<p class=\"summary\">Beside it, recorded: " + escaped(r.name) + ", " + number(r.analysis.cadence, 1) +
         " steps/min, step length " + number(r.analysis.step_length, 3) + " units, " + number(r.analysis.velocity, 3) +
         " units/s; body height " + number(r.body_height, 3) +
         " units. Measured the same way, its contacts derived from the feet's heights and speeds: a heel or ball is down "
         "while it moves slower than " + percent(motion::contact_speed, 0) + " of the walking speed within " +
         percent(motion::contact_height, 0) + " of the body height of the ground.</p>\n";
}

std::string contact_section(const GaitReport& report) {
  std::string section = "<section><h2>Foot contacts</h2>" +
                        contact_diagram("contacts", "Foot contact diagram", "Foot contacts over the cycle (from the left heel strike)",
                                        report.analysis);
  if (report.recorded) {
    const std::string& name = report.recorded->name;
    section += contact_diagram("contacts-recorded", "Foot contact diagram: " + name,
                               name + " (recorded): foot contacts over its cycle",
                               report.recorded->analysis);
  }
  return section + "</section>\n";
}

}  // namespace

std::string gait_report_html(const GaitReport& report, const motion::NormativeGait& normal) {
  std::vector<std::pair<double, std::string>> marks = {{report.analysis.events[0].toe_off, "toe-off"}};
  if (report.recorded) marks.emplace_back(report.recorded->analysis.events[0].toe_off, "toe-off (recorded)");
  const std::vector<Series> hip = joint_series(report, &motion::LegCurves::hip, normal.hip_flexion);
  const std::vector<Series> knee = joint_series(report, &motion::LegCurves::knee, normal.knee_flexion);
  const std::vector<Series> ankle = joint_series(report, &motion::LegCurves::ankle, normal.ankle_dorsiflexion);

  std::string page = "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Gait report: " +
                     escaped(report.humanoid) + "</title><style>" + std::string(style) + "</style></head><body>\n";
  page += "<h1>Gait report: " + escaped(report.humanoid) + "</h1>\n";
  page += summary(report);
  page += "<section><h2>Figures</h2>" + figures_table(report) + "</section>\n";
  page += "<section><h2>Sagittal joint angles</h2><div class=\"charts\">" +
          line_chart("hip", "Hip flexion", "degrees", 10.0, hip, marks) +
          line_chart("knee", "Knee flexion", "degrees", 10.0, knee, marks) +
          line_chart("ankle", "Ankle dorsiflexion", "degrees", 10.0, ankle, marks) + "</div></section>\n";
  page += contact_section(report);
  page += "<section><h2>Pelvis</h2>" +
          line_chart("pelvis", "Pelvis (HumanoidRoot) excursions", "% of body height", 0.5, pelvis_series(report), marks) +
          "</section>\n";
  page += "</body></html>\n";
  return page;
}

}  // namespace strider::report
