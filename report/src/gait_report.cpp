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
  for (const auto& [phase, label] : marks) {
    const double x = x_of(phase);
    svg += "<line class=\"mark\" x1=\"" + number(x, 1) + "\" x2=\"" + number(x, 1) + "\" y1=\"" + number(top_margin, 1) +
           "\" y2=\"" + number(top_margin + plot_height, 1) + "\"/>";
    svg += "<text class=\"tick\" x=\"" + number(x + 3.0, 1) + "\" y=\"" + number(top_margin + 10.0, 1) + "\">" +
           escaped(label) + "</text>";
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

// Each foot's contact with the ground over the left foot's cycle, as bars of the rockers.
std::string contact_diagram(const motion::GaitAnalysis& analysis) {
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
  std::string svg = "<svg id=\"contacts\" class=\"chart\" viewBox=\"0 0 " + number(width, 0) + " " + number(height, 0) +
                    "\" role=\"img\" aria-label=\"Foot contact diagram\"><title>Foot contact diagram</title>";
  svg += "<text class=\"title\" x=\"" + number(left_margin, 1) + "\" y=\"15\">Foot contacts over the cycle (from the left heel strike)</text>";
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

struct Row {
  std::string name;
  std::string ours;
  std::string normal;
};

std::string figures_table(const GaitReport& report) {
  const motion::GaitAnalysis& a = report.analysis;
  const auto agreement = [](const motion::Agreement& g) { return "r " + number(g.r, 3) + ", RMS " + number(g.rms, 1) + "°"; };
  const std::vector<Row> rows = {
      {"cadence", number(a.cadence, 1) + " steps/min", "asked " + number(report.gait.step_frequency, 1)},
      {"step length", number(a.step_length, 3) + " units (" + percent(a.step_length / report.body_height) + " of height)",
       "asked " + number(report.gait.step_length, 3)},
      {"velocity", number(a.velocity, 3) + " units/s", "asked " + number(report.gait.velocity, 3)},
      {"double support", percent(a.double_support), "asked " + percent(report.gait.double_support_fraction)},
      {"foot flat (left, right)", percent(a.events[0].foot_flat) + ", " + percent(a.events[1].foot_flat), "8–12%"},
      {"heel-off (left, right)", percent(a.events[0].heel_off) + ", " + percent(a.events[1].heel_off), "30–35%"},
      {"toe-off (left, right)", percent(a.events[0].toe_off) + ", " + percent(a.events[1].toe_off), "60–62%"},
      {"foot pitch at contact", number(a.foot_pitch_at_contact, 1) + "° toes up", "15–25°"},
      {"pelvis vertical travel", percent(a.pelvis_vertical, 2) + " of height", "2–3%"},
      {"pelvis lateral travel", percent(a.pelvis_lateral, 2) + " of height", "2–3%"},
      {"step width", percent(a.step_width, 2) + " of height", "4–6%"},
      {"knee at contact", number(a.knee_at_contact, 1) + "°", "4°"},
      {"knee loading-response peak", number(a.knee_loading_peak, 1) + "°",
       "asked " + number(report.gait.stance_knee_flexion * 180.0 / 3.14159265358979323846, 1) + "°; normal 17°"},
      {"knee in late stance (35–50%)", "at most " + number(a.knee_late_stance, 1) + "°", "5–10°"},
      {"knee swing peak", number(a.knee_swing_peak, 1) + "° at " + percent(a.knee_swing_peak_phase, 0), "58° at 72%"},
      {"peak joint speed", number(a.peak_joint_speed, 0) + "°/s (" + a.fastest_joint + ")", "knee ≈ 450°/s"},
      {"hip flexion against normal", agreement(a.hip), "—"},
      {"knee flexion against normal", agreement(a.knee), "—"},
      {"ankle dorsiflexion against normal", agreement(a.ankle), "—"},
  };
  std::string table = "<table id=\"figures\"><thead><tr><th>figure</th><th>this walk</th><th>normal gait</th></tr></thead><tbody>";
  for (const Row& row : rows) {
    table += "<tr><td>" + escaped(row.name) + "</td><td>" + escaped(row.ours) + "</td><td>" + escaped(row.normal) + "</td></tr>";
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

}  // namespace

std::string gait_report_html(const GaitReport& report, const motion::NormativeGait& normal) {
  const motion::GaitAnalysis& a = report.analysis;
  const auto normal_series = [&normal](const std::vector<double>& values) {
    return Series{"normal gait (OpenSim)", "#8a8f98", true, values};
  };
  const std::vector<std::pair<double, std::string>> marks = {{a.events[0].toe_off, "toe-off"}};
  const std::array<Series, 3> hip = {Series{"left", "#1f6fd1", false, values_of(a.legs[0].hip)},
                                     Series{"right", "#e07b00", false, values_of(a.legs[1].hip)},
                                     normal_series(normal.hip_flexion)};
  const std::array<Series, 3> knee = {Series{"left", "#1f6fd1", false, values_of(a.legs[0].knee)},
                                      Series{"right", "#e07b00", false, values_of(a.legs[1].knee)},
                                      normal_series(normal.knee_flexion)};
  const std::array<Series, 3> ankle = {Series{"left", "#1f6fd1", false, values_of(a.legs[0].ankle)},
                                       Series{"right", "#e07b00", false, values_of(a.legs[1].ankle)},
                                       normal_series(normal.ankle_dorsiflexion)};
  std::vector<double> height;
  std::vector<double> side;
  for (int k = 0; k < cycle_samples; ++k) {
    height.push_back(100.0 * a.pelvis_height[k]);
    side.push_back(100.0 * a.pelvis_side[k]);
  }
  const std::array<Series, 2> pelvis = {Series{"vertical, above its lowest", "#2e8b57", false, height},
                                        Series{"lateral, to the left", "#8e44ad", false, side}};

  std::string page = "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Gait report: " +
                     escaped(report.humanoid) + "</title><style>" + std::string(style) + "</style></head><body>\n";
  page += "<h1>Gait report: " + escaped(report.humanoid) + "</h1>\n";
  page += "<p class=\"summary\">" + number(report.gait.step_frequency, 1) + " steps/min, step length " +
          number(report.gait.step_length, 3) + " units, " + number(report.gait.velocity, 3) + " units/s; body height " +
          number(report.body_height, 3) +
          " units. Measured from the walk's joint positions and the contacts its frames report, over one "
          "cycle from the left heel strike; angles from the rest pose, the curves of both legs against "
          "OpenSim's normal gait (normal.mot).</p>\n";
  page += "<section><h2>Figures</h2>" + figures_table(report) + "</section>\n";
  page += "<section><h2>Sagittal joint angles</h2><div class=\"charts\">" +
          line_chart("hip", "Hip flexion", "degrees", 10.0, hip, marks) +
          line_chart("knee", "Knee flexion", "degrees", 10.0, knee, marks) +
          line_chart("ankle", "Ankle dorsiflexion", "degrees", 10.0, ankle, marks) + "</div></section>\n";
  page += "<section><h2>Foot contacts</h2>" + contact_diagram(a) + "</section>\n";
  page += "<section><h2>Pelvis</h2>" +
          line_chart("pelvis", "Pelvis (HumanoidRoot) excursions", "% of body height", 0.5, pelvis, marks) + "</section>\n";
  page += "</body></html>\n";
  return page;
}

}  // namespace strider::report
