#include "strider/motion/gait_analysis.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "normal_gait_mot.h"

namespace strider::motion {
namespace {

constexpr double degrees_per_radian = 180.0 / std::numbers::pi;
const glm::dvec3 up(0.0, 1.0, 0.0);

// The sagittal angle of `v` from `down`, forward positive.
double lean(const glm::dvec3& v, const glm::dvec3& forward) {
  return std::atan2(glm::dot(v, forward), -glm::dot(v, up)) * degrees_per_radian;
}

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * degrees_per_radian;
}

// Linear interpolation of evenly sampled (x0 + i dx) values at x.
double interpolate(std::span<const double> values, double x0, double dx, double x) {
  const double position = std::clamp((x - x0) / dx, 0.0, static_cast<double>(values.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(position), values.size() - 2);
  const double t = position - static_cast<double>(i);
  return values[i] + t * (values[i + 1] - values[i]);
}

Agreement agreement(const CycleCurve& ours, std::span<const double> phases, std::span<const double> normal) {
  const std::size_t n = phases.size();
  double mean_ours = 0.0;
  double mean_normal = 0.0;
  std::vector<double> at(n);
  for (std::size_t i = 0; i < n; ++i) {
    at[i] = interpolate(ours, 0.0, 1.0 / (cycle_samples - 1), phases[i]);
    mean_ours += at[i] / static_cast<double>(n);
    mean_normal += normal[i] / static_cast<double>(n);
  }
  double covariance = 0.0;
  double var_ours = 0.0;
  double var_normal = 0.0;
  double squares = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    covariance += (at[i] - mean_ours) * (normal[i] - mean_normal);
    var_ours += (at[i] - mean_ours) * (at[i] - mean_ours);
    var_normal += (normal[i] - mean_normal) * (normal[i] - mean_normal);
    squares += (at[i] - normal[i]) * (at[i] - normal[i]);
  }
  return {covariance / std::sqrt(var_ours * var_normal), std::sqrt(squares / static_cast<double>(n))};
}

Agreement worse(const Agreement& a, const Agreement& b) { return {std::min(a.r, b.r), std::max(a.rms, b.rms)}; }

// One sampled frame, as a reviewer has it: world positions, and the feet's contact points.
struct Frame {
  double time = 0.0;
  glm::dvec3 root{0.0};
  glm::dvec3 pelvis_down{0.0};
  glm::dvec3 hip[2], knee[2], ankle[2], heel[2], ball[2];
  FootContacts contacts;
};

struct Leg {
  int hip = 0, knee = 0, ankle = 0;
};

}  // namespace

Result<NormativeGait, std::string> read_opensim_motion(std::string_view text) {
  std::istringstream in{std::string(text)};
  std::string line;
  while (std::getline(in, line) && line.rfind("endheader", 0) != 0) {}
  if (!in) return std::string("no \"endheader\" line");
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::istringstream columns(line);
    for (std::string name; columns >> name;) names.push_back(name);
  }
  const auto column = [&names](std::string_view name) -> std::optional<std::size_t> {
    const auto found = std::find(names.begin(), names.end(), name);
    if (found == names.end()) return std::nullopt;
    return static_cast<std::size_t>(found - names.begin());
  };
  const auto time = column("time");
  const auto hip = column("hip_flexion_r");
  const auto knee = column("knee_angle_r");
  const auto ankle = column("ankle_angle_r");
  if (!time || !hip || !knee || !ankle) return std::string("needs columns time, hip_flexion_r, knee_angle_r and ankle_angle_r");
  NormativeGait gait;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<double> values;
    for (double value = 0.0; fields >> value;) values.push_back(value);
    if (values.empty()) continue;
    if (values.size() != names.size()) return "a row of " + std::to_string(values.size()) + " values under " +
                                              std::to_string(names.size()) + " columns";
    gait.phase.push_back(values[*time]);
    gait.hip_flexion.push_back(values[*hip]);
    gait.knee_flexion.push_back(-values[*knee]);
    gait.ankle_dorsiflexion.push_back(values[*ankle]);
  }
  if (gait.phase.size() < 3) return std::string("fewer than 3 rows");
  const double first = gait.phase.front();
  const double span = gait.phase.back() - first;
  if (!(span > 0.0)) return std::string("times do not increase");
  for (double& phase : gait.phase) phase = (phase - first) / span;
  return gait;
}

const NormativeGait& normal_gait() {
  static const NormativeGait gait = [] {
    auto read = read_opensim_motion(embedded_normal_gait_mot);
    if (!read) throw std::logic_error("embedded normal gait: " + read.error());
    return std::move(read).value();
  }();
  return gait;
}

Result<GaitAnalysis, std::string> analyse_walk(const Walk& walk, double from, double fps, const NormativeGait& normal) {
  const Skeleton& skeleton = walk.skeleton();
  const double height = skeleton.body_height();
  const double cycle_guess = walk.gait().cycle_time;
  Leg legs[2];
  for (int side = 0; side < 2; ++side) {
    auto chain = LimbChain::build(walk.shared_skeleton(), side == 0 ? Limb::left_leg : Limb::right_leg);
    if (!chain) return chain.error();
    legs[side] = {chain.value().root_joint(), chain.value().middle_joint(), chain.value().end_joint()};
  }

  // Sample, keeping positions and each joint's fastest turn.
  Pose pose(skeleton);
  Pose previous(skeleton);
  WorldPose world(skeleton);
  std::vector<Frame> frames;
  const auto count = static_cast<std::size_t>(std::ceil(3.2 * cycle_guess * fps));
  frames.reserve(count);
  GaitAnalysis analysis;
  std::size_t fastest = 0;
  for (std::size_t i = 0; i < count; ++i) {
    Frame frame;
    frame.time = from + static_cast<double>(i) / fps;
    walk.sample(frame.time, pose, frame.contacts);
    forward_kinematics(skeleton, pose, world);
    frame.root = world.positions[0];
    frame.pelvis_down = world.orientations[0] * -up;
    for (int side = 0; side < 2; ++side) {
      frame.hip[side] = world.positions[legs[side].hip];
      frame.knee[side] = world.positions[legs[side].knee];
      frame.ankle[side] = world.positions[legs[side].ankle];
      const ContactPoints points = contact_points(walk.foot(side), world);
      frame.heel[side] = points.heel;
      frame.ball[side] = points.ball;
    }
    if (i > 0) {
      for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
        const glm::dquat turn = glm::conjugate(previous.local_rotations[j]) * pose.local_rotations[j];
        const double speed = 2.0 * std::asin(std::min(1.0, glm::length(glm::dvec3(turn.x, turn.y, turn.z)))) * fps;
        if (speed > analysis.peak_joint_speed) {
          analysis.peak_joint_speed = speed;
          fastest = j;
        }
      }
    }
    std::swap(pose, previous);
    frames.push_back(frame);
  }
  analysis.peak_joint_speed *= degrees_per_radian;
  analysis.fastest_joint = skeleton.joint_names()[fastest];

  // Contacts as the walk reports them with its frames.
  glm::dvec3 rest_heel[2], rest_ball[2];
  for (int side = 0; side < 2; ++side) {
    const glm::dvec3 ankle = skeleton.rest_centres()[walk.foot(side).ankle];
    rest_heel[side] = ankle + walk.foot(side).heel;
    rest_ball[side] = ankle + walk.foot(side).ball;
  }
  const auto state = [](const Frame& frame, int side) {
    const FootContact& c = frame.contacts[side];
    return c.heel && c.ball ? FootState::flat : c.heel ? FootState::heel : c.ball ? FootState::ball : FootState::swing;
  };
  const auto strikes_of = [&](int side) {
    std::vector<std::size_t> strikes;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      if (state(frames[i], side) == FootState::heel && state(frames[i - 1], side) == FootState::swing) strikes.push_back(i);
    }
    return strikes;
  };
  const std::vector<std::size_t> left_strikes = strikes_of(0);
  const std::vector<std::size_t> right_strikes = strikes_of(1);
  if (left_strikes.size() < 2 || right_strikes.empty()) {
    return std::string("the walk has fewer than two left heel strikes in ") + std::to_string(3.2 * cycle_guess) + " s";
  }
  const std::size_t begin = left_strikes[0];
  const std::size_t end = left_strikes[1];
  const double cycle = frames[end].time - frames[begin].time;
  analysis.cycle_time = cycle;
  analysis.cadence = 120.0 / cycle;
  glm::dvec3 forward = frames[end].heel[0] - frames[begin].heel[0];
  forward.y = 0.0;
  const double stride = glm::length(forward);
  forward /= stride;
  const glm::dvec3 lateral = glm::cross(up, forward);
  analysis.velocity = stride / cycle;
  const auto right_strike = *std::find_if(right_strikes.begin(), right_strikes.end(), [&](std::size_t i) { return i > begin; });
  analysis.step_length = glm::dot(frames[right_strike].heel[1] - frames[begin].heel[0], forward);
  analysis.step_width = std::abs(glm::dot(frames[right_strike].heel[1] - frames[begin].heel[0], lateral)) / height;

  // Events and the contact diagram over the left cycle.
  const auto phase_of = [&](std::size_t i, std::size_t strike) { return (frames[i].time - frames[strike].time) / cycle; };
  std::size_t both = 0;
  for (int side = 0; side < 2; ++side) {
    const std::size_t strike = side == 0 ? begin : right_strike;
    FootEvents& events = analysis.events[side];
    FootState last = FootState::heel;
    for (std::size_t i = strike; i < frames.size() && phase_of(i, strike) < 1.0; ++i) {
      const FootState now = state(frames[i], side);
      if (now == FootState::flat && last == FootState::heel) events.foot_flat = phase_of(i, strike);
      if (now == FootState::ball && last == FootState::flat) events.heel_off = phase_of(i, strike);
      if (now == FootState::swing && last == FootState::ball) events.toe_off = phase_of(i, strike);
      last = now;
    }
  }
  for (std::size_t i = begin; i < end; ++i) both += state(frames[i], 0) != FootState::swing && state(frames[i], 1) != FootState::swing;
  analysis.double_support = static_cast<double>(both) / static_cast<double>(end - begin);

  // Angles per frame, then over each leg's cycle.
  Frame rest;
  for (int side = 0; side < 2; ++side) {
    rest.hip[side] = skeleton.rest_centres()[legs[side].hip];
    rest.knee[side] = skeleton.rest_centres()[legs[side].knee];
    rest.ankle[side] = skeleton.rest_centres()[legs[side].ankle];
    rest.heel[side] = rest_heel[side];
    rest.ball[side] = rest_ball[side];
  }
  rest.pelvis_down = -up;
  // Hip, knee, the shank's forward lean (the knee ahead of the ankle) and the foot's toes-up pitch.
  const auto raw_angles = [](const Frame& f, int side, const glm::dvec3& ahead) {
    const glm::dvec3 thigh = f.knee[side] - f.hip[side];
    const glm::dvec3 shank = f.ankle[side] - f.knee[side];
    const glm::dvec3 sole = f.ball[side] - f.heel[side];
    return std::array<double, 4>{lean(thigh, ahead) - lean(f.pelvis_down, ahead), angle_between(thigh, shank),
                                 -lean(shank, ahead), std::atan2(glm::dot(sole, up), glm::dot(sole, ahead)) * degrees_per_radian};
  };
  std::array<double, 4> rest_angles[2];
  for (int side = 0; side < 2; ++side) rest_angles[side] = raw_angles(rest, side, glm::dvec3(0.0, 0.0, 1.0));
  // Hip, knee, ankle and foot pitch from rest.
  const auto leg_angles = [&](const Frame& f, int side) {
    const std::array<double, 4> a = raw_angles(f, side, forward);
    const std::array<double, 4>& r = rest_angles[side];
    return std::array<double, 4>{a[0] - r[0], a[1] - r[1], a[2] - r[2] + a[3] - r[3], a[3] - r[3]};
  };
  for (int side = 0; side < 2; ++side) {
    const std::size_t strike = side == 0 ? begin : right_strike;
    std::vector<double> times, hip, knee, ankle;
    for (std::size_t i = strike; i < frames.size() && phase_of(i, strike) <= 1.0 + 1e-9; ++i) {
      const auto a = leg_angles(frames[i], side);
      times.push_back(phase_of(i, strike));
      hip.push_back(a[0]);
      knee.push_back(a[1]);
      ankle.push_back(a[2]);
    }
    const double dx = times.size() > 1 ? times[1] - times[0] : 1.0;
    for (int k = 0; k < cycle_samples; ++k) {
      const double phase = static_cast<double>(k) / (cycle_samples - 1);
      analysis.legs[side].hip[k] = interpolate(hip, 0.0, dx, phase);
      analysis.legs[side].knee[k] = interpolate(knee, 0.0, dx, phase);
      analysis.legs[side].ankle[k] = interpolate(ankle, 0.0, dx, phase);
    }
    if (side == 0) analysis.foot_pitch_at_contact = leg_angles(frames[strike], side)[3];
    else analysis.foot_pitch_at_contact = std::min(analysis.foot_pitch_at_contact, leg_angles(frames[strike], side)[3]);
  }
  const LegCurves& left = analysis.legs[0];
  const auto most = [&left](double from_phase, double to_phase) {
    double peak = -1e9;
    for (int k = 0; k < cycle_samples; ++k) {
      const double phase = static_cast<double>(k) / (cycle_samples - 1);
      if (phase >= from_phase - 1e-9 && phase <= to_phase + 1e-9) peak = std::max(peak, left.knee[k]);
    }
    return peak;
  };
  analysis.knee_at_contact = left.knee[0];
  analysis.knee_loading_peak = most(0.0, 0.2);
  analysis.knee_late_stance = most(0.35, 0.5);
  const auto swing_peak = std::max_element(left.knee.begin() + 50, left.knee.end());
  analysis.knee_swing_peak = *swing_peak;
  analysis.knee_swing_peak_phase = static_cast<double>(swing_peak - left.knee.begin()) / (cycle_samples - 1);
  analysis.hip = worse(agreement(analysis.legs[0].hip, normal.phase, normal.hip_flexion),
                       agreement(analysis.legs[1].hip, normal.phase, normal.hip_flexion));
  analysis.knee = worse(agreement(analysis.legs[0].knee, normal.phase, normal.knee_flexion),
                        agreement(analysis.legs[1].knee, normal.phase, normal.knee_flexion));
  analysis.ankle = worse(agreement(analysis.legs[0].ankle, normal.phase, normal.ankle_dorsiflexion),
                         agreement(analysis.legs[1].ankle, normal.phase, normal.ankle_dorsiflexion));

  // The pelvis and the feet over the left cycle.
  double lowest = 1e300, highest = -1e300, leftmost = -1e300, rightmost = 1e300, mean_side = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    lowest = std::min(lowest, frames[i].root.y);
    highest = std::max(highest, frames[i].root.y);
    const double side = glm::dot(frames[i].root - frames[begin].heel[0], lateral);
    leftmost = std::max(leftmost, side);
    rightmost = std::min(rightmost, side);
    mean_side += side / static_cast<double>(end - begin);
  }
  analysis.pelvis_vertical = (highest - lowest) / height;
  analysis.pelvis_lateral = (leftmost - rightmost) / height;
  for (int k = 0; k < cycle_samples; ++k) {
    const double phase = static_cast<double>(k) / (cycle_samples - 1);
    const auto i = std::min(end, begin + static_cast<std::size_t>(std::lround(phase * static_cast<double>(end - begin))));
    analysis.pelvis_height[k] = (frames[i].root.y - lowest) / height;
    analysis.pelvis_side[k] = (glm::dot(frames[i].root - frames[begin].heel[0], lateral) - mean_side) / height;
    for (int side = 0; side < 2; ++side) analysis.feet[side][k] = state(frames[i], side);
  }
  return analysis;
}

}  // namespace strider::motion
