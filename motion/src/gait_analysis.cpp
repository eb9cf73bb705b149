#include "strider/motion/gait_analysis.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>

#include "normal_gait_mot.h"
#include "strider/motion/foot.h"
#include "strider/motion/hanim_names.h"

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

// The joints a reviewer follows on each leg, and the feet's contact points.
struct Leg {
  int hip = 0, knee = 0, ankle = 0;
};

struct Body {
  Leg legs[2];
  FootPoints feet[2];
};

Result<Body, std::string> body_of(const Skeleton& skeleton) {
  Body body;
  for (int side = 0; side < 2; ++side) {
    auto foot = foot_points(skeleton, side == 0 ? FootSide::left : FootSide::right);
    if (!foot) return foot.error();
    body.feet[side] = foot.value();
    const std::string prefix = side == 0 ? "l_" : "r_";
    const auto hip = find_hanim_joint(skeleton, prefix + "hip");
    const auto knee = find_hanim_joint(skeleton, prefix + "knee");
    if (!hip || !knee) return "no joint \"" + prefix + (hip ? "knee" : "hip") + "\" in humanoid \"" + skeleton.name() + "\"";
    body.legs[side] = {*hip, *knee, body.feet[side].ankle};
  }
  return body;
}

// One frame, as a reviewer has it: world positions, and the feet's contacts.
struct Frame {
  double time = 0.0;
  glm::dvec3 root{0.0};
  glm::dvec3 pelvis_down{0.0};
  glm::dvec3 hip[2], knee[2], ankle[2], heel[2], ball[2];
  FootContacts contacts;
};

// The rest pose as a frame.
Frame rest_frame(const Skeleton& skeleton, const Body& body) {
  Frame rest;
  rest.pelvis_down = -up;
  for (int side = 0; side < 2; ++side) {
    const Leg& leg = body.legs[side];
    rest.hip[side] = skeleton.rest_centres()[leg.hip];
    rest.knee[side] = skeleton.rest_centres()[leg.knee];
    rest.ankle[side] = skeleton.rest_centres()[leg.ankle];
    rest.heel[side] = rest.ankle[side] + body.feet[side].heel;
    rest.ball[side] = rest.ankle[side] + body.feet[side].ball;
  }
  return rest;
}

// Frames as a reviewer records them, and the fastest turn of any joint from one frame to the next.
class Recorder {
 public:
  Recorder(const Skeleton& skeleton, const Body& body, double frame_time, std::size_t frame_count)
      : skeleton_(skeleton), body_(body), frame_time_(frame_time), world_(skeleton), previous_(skeleton) {
    frames_.reserve(frame_count);
  }

  // Adds `pose` at `time` (s, frame_time after the previous frame's) with the feet's `contacts`.
  void add(double time, const Pose& pose, const FootContacts& contacts) {
    forward_kinematics(skeleton_, pose, world_);
    Frame frame;
    frame.time = time;
    frame.root = world_.positions[0];
    frame.pelvis_down = world_.orientations[0] * -up;
    for (int side = 0; side < 2; ++side) {
      frame.hip[side] = world_.positions[body_.legs[side].hip];
      frame.knee[side] = world_.positions[body_.legs[side].knee];
      frame.ankle[side] = world_.positions[body_.legs[side].ankle];
      const ContactPoints points = contact_points(body_.feet[side], world_);
      frame.heel[side] = points.heel;
      frame.ball[side] = points.ball;
    }
    frame.contacts = contacts;
    if (!frames_.empty()) note_turns(pose);
    previous_ = pose;
    frames_.push_back(frame);
  }

  const Skeleton& skeleton() const { return skeleton_; }
  const Body& body() const { return body_; }
  std::vector<Frame>& frames() { return frames_; }
  const std::vector<Frame>& frames() const { return frames_; }
  double peak_joint_speed() const { return peak_turn_ * degrees_per_radian; }
  const std::string& fastest_joint() const { return skeleton_.joint_names()[fastest_]; }

 private:
  void note_turns(const Pose& pose) {
    for (std::size_t j = 0; j < skeleton_.joint_count(); ++j) {
      const glm::dquat turn = glm::conjugate(previous_.local_rotations[j]) * pose.local_rotations[j];
      const double speed = 2.0 * std::asin(std::min(1.0, glm::length(glm::dvec3(turn.x, turn.y, turn.z)))) / frame_time_;
      if (speed > peak_turn_) {
        peak_turn_ = speed;
        fastest_ = j;
      }
    }
  }

  const Skeleton& skeleton_;
  Body body_;
  double frame_time_;
  WorldPose world_;
  Pose previous_;
  std::vector<Frame> frames_;
  double peak_turn_ = 0.0;  // radians/s
  std::size_t fastest_ = 0;
};

// ---- Measuring, with the frames' contacts ----

FootState state(const Frame& frame, int side) {
  const FootContact& c = frame.contacts[side];
  return c.heel && c.ball ? FootState::flat : c.heel ? FootState::heel : c.ball ? FootState::ball : FootState::swing;
}

// A foot's first frames on the ground after a frame off it.
std::vector<std::size_t> heel_strikes(const std::vector<Frame>& frames, int side) {
  std::vector<std::size_t> strikes;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (state(frames[i], side) != FootState::swing && state(frames[i - 1], side) == FootState::swing) strikes.push_back(i);
  }
  return strikes;
}

// The cycle measured: from the first left heel strike to the next, with the right heel strike
// between them, and the walking direction (left heel to left heel) in the ground plane.
struct Cycle {
  std::size_t begin = 0, end = 0, right_strike = 0;  // frames
  double time = 0.0;                                 // s
  double stride = 0.0;                               // model units
  glm::dvec3 forward{0.0}, lateral{0.0};             // unit, horizontal; lateral to the left

  std::size_t strike(int side) const { return side == 0 ? begin : right_strike; }
  // The phase of frame i in the cycle of the foot that struck at frame `from`.
  double phase(const std::vector<Frame>& frames, std::size_t i, std::size_t from) const {
    return (frames[i].time - frames[from].time) / time;
  }
};

Result<Cycle, std::string> find_cycle(const std::vector<Frame>& frames) {
  const std::vector<std::size_t> left = heel_strikes(frames, 0);
  const std::vector<std::size_t> right = heel_strikes(frames, 1);
  if (left.size() < 2) {
    return "fewer than two left heel strikes in " + std::to_string(frames.back().time - frames.front().time) + " s";
  }
  Cycle cycle;
  cycle.begin = left[0];
  cycle.end = left[1];
  const auto right_strike = std::find_if(right.begin(), right.end(), [&](std::size_t i) { return i > cycle.begin; });
  if (right_strike == right.end() || *right_strike >= cycle.end) {
    return std::string("no right heel strike between its first two left ones");
  }
  cycle.right_strike = *right_strike;
  cycle.time = frames[cycle.end].time - frames[cycle.begin].time;
  if (frames.back().time < frames[cycle.right_strike].time + (1.0 - 1e-9) * cycle.time) {
    return "too few frames after its right heel strike at " + std::to_string(frames[cycle.right_strike].time) +
           " s for the right leg's cycle (" + std::to_string(cycle.time) + " s)";
  }
  glm::dvec3 forward = frames[cycle.end].heel[0] - frames[cycle.begin].heel[0];
  forward.y = 0.0;
  cycle.stride = glm::length(forward);
  cycle.forward = forward / cycle.stride;
  cycle.lateral = glm::cross(up, cycle.forward);
  return cycle;
}

void measure_steps(const std::vector<Frame>& frames, const Cycle& cycle, double height, GaitAnalysis& analysis) {
  analysis.cycle_time = cycle.time;
  analysis.cadence = 120.0 / cycle.time;
  analysis.velocity = cycle.stride / cycle.time;
  const glm::dvec3 step = frames[cycle.right_strike].heel[1] - frames[cycle.begin].heel[0];
  analysis.step_length = glm::dot(step, cycle.forward);
  analysis.step_width = std::abs(glm::dot(step, cycle.lateral)) / height;
}

// Each foot's events over its cycle, and double support over the left one.
void measure_events(const std::vector<Frame>& frames, const Cycle& cycle, GaitAnalysis& analysis) {
  for (int side = 0; side < 2; ++side) {
    const std::size_t strike = cycle.strike(side);
    FootEvents& events = analysis.events[side];
    FootState last = FootState::heel;
    for (std::size_t i = strike; i < frames.size() && cycle.phase(frames, i, strike) < 1.0; ++i) {
      const FootState now = state(frames[i], side);
      if (now == FootState::flat && last == FootState::heel) events.foot_flat = cycle.phase(frames, i, strike);
      if (now == FootState::ball && last == FootState::flat) events.heel_off = cycle.phase(frames, i, strike);
      if (now == FootState::swing && last == FootState::ball) events.toe_off = cycle.phase(frames, i, strike);
      last = now;
    }
  }
  std::size_t both = 0;
  for (std::size_t i = cycle.begin; i < cycle.end; ++i) {
    both += state(frames[i], 0) != FootState::swing && state(frames[i], 1) != FootState::swing;
  }
  analysis.double_support = static_cast<double>(both) / static_cast<double>(cycle.end - cycle.begin);
}

// Hip flexion, knee flexion, the shank's forward lean (the knee ahead of the ankle) and the foot's
// toes-up pitch of `side`, `ahead` being the walking direction.
std::array<double, 4> raw_angles(const Frame& f, int side, const glm::dvec3& ahead) {
  const glm::dvec3 thigh = f.knee[side] - f.hip[side];
  const glm::dvec3 shank = f.ankle[side] - f.knee[side];
  const glm::dvec3 sole = f.ball[side] - f.heel[side];
  return {lean(thigh, ahead) - lean(f.pelvis_down, ahead), angle_between(thigh, shank), -lean(shank, ahead),
          std::atan2(glm::dot(sole, up), glm::dot(sole, ahead)) * degrees_per_radian};
}

// Hip, knee, ankle and foot pitch from rest.
std::array<double, 4> angles_from_rest(const Frame& f, const Frame& rest, int side, const glm::dvec3& ahead) {
  const std::array<double, 4> a = raw_angles(f, side, ahead);
  const std::array<double, 4> r = raw_angles(rest, side, glm::dvec3(0.0, 0.0, 1.0));
  return {a[0] - r[0], a[1] - r[1], a[2] - r[2] + a[3] - r[3], a[3] - r[3]};
}

// Each leg's angles over its cycle, and the foot pitch at the strikes.
void measure_legs(const std::vector<Frame>& frames, const Cycle& cycle, const Frame& rest, GaitAnalysis& analysis) {
  for (int side = 0; side < 2; ++side) {
    const std::size_t strike = cycle.strike(side);
    std::vector<double> hip, knee, ankle;
    for (std::size_t i = strike; i < frames.size() && cycle.phase(frames, i, strike) <= 1.0 + 1e-9; ++i) {
      const auto a = angles_from_rest(frames[i], rest, side, cycle.forward);
      hip.push_back(a[0]);
      knee.push_back(a[1]);
      ankle.push_back(a[2]);
    }
    const double dx = hip.size() > 1 ? cycle.phase(frames, strike + 1, strike) : 1.0;
    for (int k = 0; k < cycle_samples; ++k) {
      const double phase = static_cast<double>(k) / (cycle_samples - 1);
      analysis.legs[side].hip[k] = interpolate(hip, 0.0, dx, phase);
      analysis.legs[side].knee[k] = interpolate(knee, 0.0, dx, phase);
      analysis.legs[side].ankle[k] = interpolate(ankle, 0.0, dx, phase);
    }
    const double pitch = angles_from_rest(frames[strike], rest, side, cycle.forward)[3];
    analysis.foot_pitch_at_contact = side == 0 ? pitch : std::min(analysis.foot_pitch_at_contact, pitch);
  }
}

// The left knee's figures, and each joint's agreement with `normal`.
void measure_knee_and_agreement(const NormativeGait& normal, GaitAnalysis& analysis) {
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
  const LegCurves& right = analysis.legs[1];
  analysis.hip = worse(agreement(left.hip, normal.phase, normal.hip_flexion),
                       agreement(right.hip, normal.phase, normal.hip_flexion));
  analysis.knee = worse(agreement(left.knee, normal.phase, normal.knee_flexion),
                        agreement(right.knee, normal.phase, normal.knee_flexion));
  analysis.ankle = worse(agreement(left.ankle, normal.phase, normal.ankle_dorsiflexion),
                         agreement(right.ankle, normal.phase, normal.ankle_dorsiflexion));
}

// The pelvis and the feet over the left cycle.
void measure_pelvis_and_feet(const std::vector<Frame>& frames, const Cycle& cycle, double height, GaitAnalysis& analysis) {
  const std::size_t begin = cycle.begin;
  const std::size_t end = cycle.end;
  const auto side_of = [&](std::size_t i) { return glm::dot(frames[i].root - frames[begin].heel[0], cycle.lateral); };
  double lowest = 1e300, highest = -1e300, leftmost = -1e300, rightmost = 1e300, mean_side = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    lowest = std::min(lowest, frames[i].root.y);
    highest = std::max(highest, frames[i].root.y);
    leftmost = std::max(leftmost, side_of(i));
    rightmost = std::min(rightmost, side_of(i));
    mean_side += side_of(i) / static_cast<double>(end - begin);
  }
  analysis.pelvis_vertical = (highest - lowest) / height;
  analysis.pelvis_lateral = (leftmost - rightmost) / height;
  for (int k = 0; k < cycle_samples; ++k) {
    const double phase = static_cast<double>(k) / (cycle_samples - 1);
    const auto i = std::min(end, begin + static_cast<std::size_t>(std::lround(phase * static_cast<double>(end - begin))));
    analysis.pelvis_height[k] = (frames[i].root.y - lowest) / height;
    analysis.pelvis_side[k] = (side_of(i) - mean_side) / height;
    for (int side = 0; side < 2; ++side) analysis.feet[side][k] = state(frames[i], side);
  }
}

// The recorded frames measured over one cycle from the first left heel strike. Errors name what the
// frames have too few of ("fewer than two left heel strikes ...").
Result<GaitAnalysis, std::string> measure(const Recorder& recorder, const NormativeGait& normal) {
  const std::vector<Frame>& frames = recorder.frames();
  const auto cycle = find_cycle(frames);
  if (!cycle) return cycle.error();
  const double height = recorder.skeleton().body_height();
  GaitAnalysis analysis;
  analysis.peak_joint_speed = recorder.peak_joint_speed();
  analysis.fastest_joint = recorder.fastest_joint();
  measure_steps(frames, cycle.value(), height, analysis);
  measure_events(frames, cycle.value(), analysis);
  measure_legs(frames, cycle.value(), rest_frame(recorder.skeleton(), recorder.body()), analysis);
  measure_knee_and_agreement(normal, analysis);
  measure_pelvis_and_feet(frames, cycle.value(), height, analysis);
  return analysis;
}

// ---- Contacts from positions (the header's rule) ----

constexpr int contact_point_count = 4;  // left heel, left ball, right heel, right ball

glm::dvec3 point_at(const Frame& frame, int point) {
  const int side = point / 2;
  return point % 2 == 0 ? frame.heel[side] : frame.ball[side];
}

// The point's speed at each frame, model units/s.
std::vector<double> point_speeds(const std::vector<Frame>& frames, int point, double frame_time) {
  const auto window = static_cast<std::size_t>(std::max(1L, std::lround(contact_speed_window / frame_time)));
  const std::size_t n = frames.size();
  std::vector<double> speeds(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t from = i - std::min(i, window);
    const std::size_t to = std::min(n - 1, i + window);
    speeds[i] = glm::length(point_at(frames[to], point) - point_at(frames[from], point)) /
                (static_cast<double>(to - from) * frame_time);
  }
  return speeds;
}

// The ground: a height that changes linearly with the distance along the walking direction.
struct Ground {
  glm::dvec3 origin{0.0};     // where the distance is 0, in the ground plane
  glm::dvec3 direction{0.0};  // unit, horizontal
  double mean_distance = 0.0;
  double mean_height = 0.0;
  double slope = 0.0;  // height per distance

  double height_above(const glm::dvec3& p) const {
    return p.y - (mean_height + slope * (glm::dot(p - origin, direction) - mean_distance));
  }
};

// The least-squares line through the heights of the points where they are slow.
Ground fit_ground(const std::vector<Frame>& frames, const std::array<std::vector<double>, contact_point_count>& speeds,
                  double slow, Ground ground) {
  std::vector<glm::dvec2> samples;  // (distance, height)
  for (int point = 0; point < contact_point_count; ++point) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (!(speeds[point][i] < slow)) continue;
      const glm::dvec3 p = point_at(frames[i], point);
      samples.emplace_back(glm::dot(p - ground.origin, ground.direction), p.y);
    }
  }
  if (samples.empty()) return ground;
  for (const glm::dvec2& s : samples) {
    ground.mean_distance += s.x / static_cast<double>(samples.size());
    ground.mean_height += s.y / static_cast<double>(samples.size());
  }
  double spread = 0.0, covariance = 0.0;
  for (const glm::dvec2& s : samples) {
    spread += (s.x - ground.mean_distance) * (s.x - ground.mean_distance);
    covariance += (s.x - ground.mean_distance) * (s.y - ground.mean_height);
  }
  ground.slope = spread > 0.0 ? covariance / spread : 0.0;
  return ground;
}

// The first and last frames of each stretch of `down`.
std::vector<std::pair<std::size_t, std::size_t>> stretches(const std::vector<bool>& down) {
  std::vector<std::pair<std::size_t, std::size_t>> found;
  for (std::size_t i = 0; i < down.size(); ++i) {
    if (!down[i]) continue;
    if (i == 0 || !down[i - 1]) found.emplace_back(i, i);
    found.back().second = i;
  }
  return found;
}

// The frames at which a point on `path` rests exactly: it moves no more than `rest` into or out of them.
std::vector<bool> resting(const std::vector<glm::dvec3>& path, double rest) {
  std::vector<bool> still(path.size(), false);
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (glm::length(path[i] - path[i - 1]) > rest) continue;
    still[i - 1] = true;
    still[i] = true;
  }
  return still;
}

// `down` with each stretch that meets a rest of `still` replaced by the rests that meet it.
std::vector<bool> rested(const std::vector<bool>& down, const std::vector<bool>& still) {
  std::vector<bool> settled(down.size(), false);
  const auto set = [&settled](std::size_t first, std::size_t last) {
    std::fill(settled.begin() + static_cast<std::ptrdiff_t>(first), settled.begin() + static_cast<std::ptrdiff_t>(last) + 1, true);
  };
  const auto rests = stretches(still);
  for (const auto& [first, last] : stretches(down)) {
    bool meets = false;
    for (const auto& [from, to] : rests) {
      if (from > last || to < first) continue;
      meets = true;
      set(from, to);
    }
    if (!meets) set(first, last);
  }
  return settled;
}

// Stretches up shorter than shortest_lift between two down taken as down.
void fill_short_lifts(std::vector<bool>& down, double frame_time) {
  const auto found = stretches(down);
  for (std::size_t k = 1; k < found.size(); ++k) {
    const std::size_t lift = found[k].first - found[k - 1].second - 1;  // frames
    if (static_cast<double>(lift) * frame_time >= shortest_lift) continue;
    std::fill(down.begin() + static_cast<std::ptrdiff_t>(found[k - 1].second) + 1,
              down.begin() + static_cast<std::ptrdiff_t>(found[k].first), true);
  }
}

// Whether the point on `path` is down at each frame, its speeds `speeds`, `slow` the speed below
// which it may be, `height` the body height.
std::vector<bool> point_contacts(const std::vector<glm::dvec3>& path, const std::vector<double>& speeds, const Ground& ground,
                                 double slow, double height, double frame_time) {
  std::vector<bool> down(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    down[i] = speeds[i] < slow && ground.height_above(path[i]) < contact_height * height;
  }
  down = rested(down, resting(path, rest_displacement * height));
  fill_short_lifts(down, frame_time);
  return down;
}

// Writes the contacts of the header's rule into `frames`, or says why there are none.
std::optional<std::string> derive_contacts(std::vector<Frame>& frames, double frame_time, double height) {
  glm::dvec3 travel = frames.back().root - frames.front().root;
  travel.y = 0.0;
  if (!(glm::length(travel) > 1e-9 * height)) return std::string("the root does not travel: no walking speed");
  const double slow = contact_speed * glm::length(travel) / (frames.back().time - frames.front().time);
  std::array<std::vector<double>, contact_point_count> speeds;
  for (int point = 0; point < contact_point_count; ++point) speeds[point] = point_speeds(frames, point, frame_time);
  const Ground ground = fit_ground(frames, speeds, slow, {glm::dvec3(frames.front().root.x, 0.0, frames.front().root.z),
                                                          glm::normalize(travel)});
  for (int point = 0; point < contact_point_count; ++point) {
    std::vector<glm::dvec3> path;
    for (const Frame& frame : frames) path.push_back(point_at(frame, point));
    const std::vector<bool> down = point_contacts(path, speeds[point], ground, slow, height, frame_time);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      FootContact& contact = frames[i].contacts[point / 2];
      (point % 2 == 0 ? contact.heel : contact.ball) = down[i];
    }
  }
  return std::nullopt;
}

// Recorded motion's frames, with the contacts of the header's rule.
Result<Recorder, std::string> record_motion(const Skeleton& skeleton, std::span<const Pose> poses, double frame_time) {
  if (poses.size() < 2) return "a motion of " + std::to_string(poses.size()) + " frames: it needs at least two";
  if (!(std::isfinite(frame_time) && frame_time > 0.0)) {
    return "the frame time must be finite and positive, got " + std::to_string(frame_time);
  }
  auto body = body_of(skeleton);
  if (!body) return body.error();
  Recorder recorder(skeleton, body.value(), frame_time, poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (const auto defect = validate_pose(skeleton, poses[i])) return "frame " + std::to_string(i) + ": " + *defect;
    recorder.add(static_cast<double>(i) * frame_time, poses[i], {});
  }
  if (const auto none = derive_contacts(recorder.frames(), frame_time, skeleton.body_height())) return *none;
  return recorder;
}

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
  auto body = body_of(skeleton);
  if (!body) return body.error();
  fps = std::min(fps, max_samples_per_cycle / walk.gait().cycle_time);
  const auto count = static_cast<std::size_t>(std::ceil(3.2 * walk.gait().cycle_time * fps));
  Recorder recorder(skeleton, body.value(), 1.0 / fps, count);
  Pose pose(skeleton);
  FootContacts contacts;
  for (std::size_t i = 0; i < count; ++i) {
    const double time = from + static_cast<double>(i) / fps;
    walk.sample(time, pose, contacts);
    recorder.add(time, pose, contacts);
  }
  auto analysis = measure(recorder, normal);
  if (!analysis) return "the walk has " + analysis.error();
  return analysis;
}

Result<std::vector<FootContacts>, std::string> motion_contacts(const Skeleton& skeleton, std::span<const Pose> frames,
                                                               double frame_time) {
  const auto recorded = record_motion(skeleton, frames, frame_time);
  if (!recorded) return recorded.error();
  std::vector<FootContacts> contacts;
  for (const Frame& frame : recorded.value().frames()) contacts.push_back(frame.contacts);
  return contacts;
}

Result<GaitAnalysis, std::string> analyse_motion(const Skeleton& skeleton, std::span<const Pose> frames, double frame_time,
                                                 const NormativeGait& normal) {
  const auto recorded = record_motion(skeleton, frames, frame_time);
  if (!recorded) return recorded.error();
  auto analysis = measure(recorded.value(), normal);
  if (!analysis) return "the motion has " + analysis.error();
  return analysis;
}

}  // namespace strider::motion
