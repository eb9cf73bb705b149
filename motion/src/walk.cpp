#include "strider/motion/walk.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace strider::motion {
namespace {

constexpr double pi = std::numbers::pi;
constexpr int left = 0;
constexpr int right = 1;
constexpr double degree = pi / 180.0;
constexpr double swing_knee_peak = 60.0 * degree;  // normal gait: 55-65 degrees early in swing
constexpr double toe_off_pitch = 35.0 * degree;    // the foot's rise about its toe when it leaves the ground
constexpr double heel_off_fraction = 0.9;          // of a step after heel strike: as the other foot passes
constexpr int pelvis_keys_per_cycle = 96;
constexpr double reach_margin = 0.998;
constexpr double pelvis_softness = 0.004;  // of body height: how gently the pelvis passes between its limits  // of a leg's longest reach, kept in hand against interpolation
const glm::dvec3 up(0.0, 1.0, 0.0);

glm::dquat about_x(double angle) { return glm::angleAxis(angle, glm::dvec3(1.0, 0.0, 0.0)); }
glm::dquat about_y(double angle) { return glm::angleAxis(angle, glm::dvec3(0.0, 1.0, 0.0)); }
glm::dquat about_z(double angle) { return glm::angleAxis(angle, glm::dvec3(0.0, 0.0, 1.0)); }

double smoothstep(double x) {
  const double t = std::clamp(x, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// The distance from hip to ankle when the knee is flexed by `flexion` (the angle between thigh and
// shank), for a hinge perpendicular to both.
double leg_reach(double thigh, double shank, double flexion) {
  return std::sqrt(thigh * thigh + shank * shank + 2.0 * thigh * shank * std::cos(flexion));
}

double flexion_at_reach(double thigh, double shank, double reach) {
  const double c = (reach * reach - thigh * thigh - shank * shank) / (2.0 * thigh * shank);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

}  // namespace

Result<Walk, std::string> Walk::build(SharedSkeleton skeleton, const ResolvedGait& gait,
                                      std::optional<Curve<2>> ground_path, WalkEnds ends,
                                      std::span<const GaitChange> changes) {
  if (ends.stop_after && !std::isfinite(*ends.stop_after)) return std::string("the stop time is not finite");
  auto first = build_steady(skeleton, gait, ground_path);
  if (!first) return first.error();
  Walk walk = std::move(first).value();
  walk.ends_.from_standing = ends.from_standing;
  if (ends.from_standing) walk.plan_start();
  Walk* current = &walk;
  for (const GaitChange& change : changes) {
    const double after = current->changes_from();
    if (!std::isfinite(change.time) || change.time < after) {
      return std::string("gait changes must come in order, each after the walk's start and the change before");
    }
    auto next = build_steady(skeleton, change.gait, ground_path);
    if (!next) return "gait change at " + std::to_string(change.time) + " s: " + next.error();
    if (auto error = current->hand_over(change.time, std::move(next).value())) return *error;
    current = &current->following_.front();
  }
  const double after = current->changes_from();
  if (ends.stop_after) {
    current->ends_.stop_after = std::max(*ends.stop_after, after);
    if (auto error = current->plan_stop()) return *error;
  }
  return walk;
}

// One gait's walk, under way at time 0 with its left heel striking.
Result<Walk, std::string> Walk::build_steady(SharedSkeleton skeleton, const ResolvedGait& gait,
                                             const std::optional<Curve<2>>& ground_path) {
  if (!skeleton) return std::string("no skeleton");
  const Skeleton& s = *skeleton;
  Walk walk;
  walk.skeleton_ = skeleton;
  walk.gait_ = gait;
  walk.ground_path_ = ground_path;
  const auto root = s.find_joint("HumanoidRoot");
  if (!root || *root != 0) return std::string("the walk needs HumanoidRoot as the skeleton's root joint");
  walk.root_ = *root;
  for (int side : {left, right}) {
    auto leg = LimbChain::build(skeleton, side == left ? Limb::left_leg : Limb::right_leg);
    if (!leg) return "the walk needs legs: " + leg.error();
    walk.legs_[side] = std::move(leg).value();
  }

  // Rest geometry: the hips about their midpoint, the feet, and the knees' rest flexion.
  const auto hip_centre = [&](int side) { return s.rest_centres()[walk.legs_[side]->root_joint()]; };
  const glm::dvec3 hip_middle = 0.5 * (hip_centre(left) + hip_centre(right));
  walk.hips_to_root_ = s.rest_centres()[walk.root_] - hip_middle;
  double rest_flexion = 0.0;
  for (int side : {left, right}) {
    const LimbChain& leg = *walk.legs_[side];
    walk.hip_offset_[side] = hip_centre(side) - hip_middle;
    const glm::dvec3 ankle = s.rest_centres()[leg.end_joint()];
    walk.foot_side_[side] = ankle.x;
    walk.ankle_height_[side] = ankle.y;
    walk.thigh_[side] = glm::length(s.rest_offsets()[leg.middle_joint()]);
    walk.shank_[side] = glm::length(s.rest_offsets()[leg.end_joint()]);
    rest_flexion = std::max(rest_flexion, angle_between(s.rest_offsets()[leg.middle_joint()], s.rest_offsets()[leg.end_joint()]));
    for (std::size_t j = 0; j < s.joint_count(); ++j) {
      if (s.parents()[j] == leg.end_joint()) walk.toe_[side] = static_cast<int>(j);
    }
  }
  // A stance knee bent enough that the leg keeps a margin of reach, more at loading response.
  double reaching = rest_flexion;
  for (int side : {left, right}) {
    const double margin = reach_margin * walk.legs_[side]->max_reach();
    reaching = std::max(reaching, flexion_at_reach(walk.thigh_[side], walk.shank_[side], margin));
  }
  walk.reaching_knee_flexion_ = reaching;
  const double heel_strike = std::max(reaching, rest_flexion + 3.0 * degree);
  walk.stance_knee_ = {heel_strike, std::max(heel_strike + 3.0 * degree, gait.stance_knee_flexion),
                       heel_strike + 2.0 * degree};
  walk.plant_lead_ = 0.5 * (gait.step_length + gait.velocity * gait.double_support_time);
  walk.heel_off_ = heel_off_fraction * gait.step_time;
  walk.toe_off_rise_ = walk.toe_[left] >= 0 && walk.toe_[right] >= 0 ? toe_off_pitch : 0.0;

  walk.spine_[0] = s.find_joint("vl5").value_or(-1);
  walk.spine_[1] = s.find_joint("vt6").value_or(-1);
  for (int side : {left, right}) {
    auto arm = LimbChain::build(skeleton, side == left ? Limb::left_arm : Limb::right_arm);
    if (!arm) continue;
    walk.shoulder_[side] = arm.value().root_joint();
    walk.elbow_[side] = arm.value().middle_joint();
    const glm::dvec3 upper_arm = glm::normalize(s.rest_offsets()[walk.elbow_[side]]);
    const glm::dvec3 axis = glm::cross(upper_arm, -up);
    walk.arm_hang_[side] = glm::length(axis) > 1e-9 ? glm::angleAxis(angle_between(upper_arm, -up), glm::normalize(axis))
                                                    : glm::dquat(1.0, 0.0, 0.0, 0.0);
    // A relaxed bend about the humanoid's lateral axis, as that axis lies once the arm hangs.
    walk.elbow_bend_[side] = glm::angleAxis(-0.3, glm::conjugate(walk.arm_hang_[side]) * glm::dvec3(1.0, 0.0, 0.0));
  }

  for (int side : {left, right}) {
    glm::dvec3 toe_off_ankle;
    glm::dquat toe_off_foot;
    walk.planted_foot(side, 0.0, walk.toe_off_rise_, toe_off_ankle, toe_off_foot);
    const Ground plant = walk.ground_at(walk.plant_lead_);  // of the strike at time 0
    walk.swing_[side].span = 2.0 * gait.step_length - glm::dot(toe_off_ankle - plant.point, plant.forward);
    walk.swing_start_rise_[side] = toe_off_ankle.y - walk.ankle_height_[side];
  }

  // The pelvis height and the swing depend on each other: a lower pelvis lets the swinging leg reach
  // its path, a higher swing bends the knee more. A few rounds settle both.
  if (auto error = walk.fit_pelvis_height(false)) return *error;
  const auto fit_swings = [&walk]() -> std::optional<std::string> {
    for (int side : {left, right}) {
      if (auto error = walk.fit_swing(side)) return error;
    }
    return std::nullopt;
  };
  for (int round = 0; round < 3; ++round) {
    if (auto error = fit_swings()) return *error;
    if (auto error = walk.fit_pelvis_height(true)) return *error;
  }
  if (auto error = fit_swings()) return *error;
  walk.standing_height_ = std::numeric_limits<double>::infinity();
  for (int side : {left, right}) {
    const double reach = leg_reach(walk.thigh_[side], walk.shank_[side], walk.reaching_knee_flexion_);
    const double sideways = walk.hip_offset_[side].x - walk.foot_side_[side];
    walk.standing_height_ = std::min(walk.standing_height_, walk.ankle_height_[side] +
                                                                std::sqrt(reach * reach - sideways * sideways) -
                                                                walk.hip_offset_[side].y);
  }
  return walk;
}

// The first step from standing: the left foot stands where the walk's first left plant is, the right
// swings from beside it to its first plant while the hips speed up evenly from rest to the walking
// speed.
void Walk::plan_start() {
  const ResolvedGait& gait = gait_;
  start_travel_ = 0.5 * (gait.step_length - gait.velocity * gait.double_support_time);  // the left foot trails so far
  start_duration_ = 2.0 * start_travel_ / gait.velocity;
  steady_shift_ = gait.step_time - start_duration_;
  steady_begin_ = gait.step_time;
  distance_offset_ = gait.step_length - start_travel_;
  // Late, as the hips gather speed: the foot keeps within the leg's reach.
  build_swing_of(start_swing_, plant_lead_ + start_travel_, 0.0, 0.8 * swing_lift_[right], start_duration_, 0.7);
}

// The last step to standing: after the first heel strike at or after the stop time that foot stays
// flat, the other swings to beside it, and the hips slow down evenly to rest above the feet.
std::optional<std::string> Walk::plan_stop() {
  const ResolvedGait& gait = gait_;
  // In steady time the left heel strikes at k * cycle, the right at step + k * cycle.
  const double asked = std::max(steady_time(*ends_.stop_after), steady_begin_);
  const double steps = std::ceil(asked / gait.step_time - 1e-12);
  stop_strike_ = steps * gait.step_time;
  stop_side_ = static_cast<int>(std::llround(steps)) % 2 == 0 ? left : right;
  stop_begin_ = stop_strike_ - steady_shift_;
  stop_duration_ = 2.0 * plant_lead_ / gait.velocity;
  const int other = 1 - stop_side_;
  // From the other foot's toe-off ankle, ahead of its plant, to beside the stopping foot, a step ahead.
  const double span = swing_[other].span - gait.step_length;
  if (auto error = build_swing_of(stop_swing_, span, swing_start_rise_[other], 0.8 * swing_lift_[other],
                                  stop_duration_ - gait.double_support_time, 0.4)) {
    return "last step: " + *error;
  }
  return std::nullopt;
}

// Hands the walk over to `next` at this gait's first heel strike at or after `time`. Over the step
// that follows both gaits run side by side, in step, weighted from this one to the next: the foot
// that struck stays planted, the other swings from its plant in this gait to its plant in the next.
std::optional<std::string> Walk::hand_over(double time, Walk next) {
  const double asked = std::max(steady_time(time), steady_begin_);
  const double steps = std::ceil(asked / gait_.step_time - 1e-12);
  hand_over_strike_ = steps * gait_.step_time;
  hand_over_side_ = static_cast<int>(std::llround(steps)) % 2 == 0 ? left : right;
  hand_over_begin_ = hand_over_strike_ - steady_shift_;
  hand_over_duration_ = 0.5 * (gait_.step_time + next.gait_.step_time);
  // The next gait joins at its own strike of the same foot, a cycle in so that times stay positive;
  // the striking foot's plant, as a distance along the path, is the same in both.
  hand_over_next_strike_ = (hand_over_side_ == left ? 0.0 : next.gait_.step_time) + next.gait_.cycle_time;
  next.steady_begin_ = hand_over_next_strike_ + next.gait_.step_time;
  next.steady_shift_ = next.steady_begin_ - (hand_over_begin_ + hand_over_duration_);
  const double plant = gait_.velocity * hand_over_strike_ + plant_lead_ - distance_offset_;
  next.distance_offset_ = next.gait_.velocity * hand_over_next_strike_ + next.plant_lead_ - plant;

  const int other = 1 - hand_over_side_;
  glm::dvec3 from;
  glm::dvec3 to;
  glm::dquat foot;
  planted_foot(other, hand_over_strike_ - gait_.step_time, toe_off_rise_, from, foot);
  next.planted_foot(other, next.steady_begin_, 0.0, to, foot);
  hand_over_toe_off_ = gait_.double_support_time / gait_.step_time;
  const double span = std::hypot(to.x - from.x, to.z - from.z);
  if (auto error = build_swing_of(hand_over_swing_, span, swing_start_rise_[other],
                                  0.5 * (swing_lift_[other] + next.swing_lift_[other]),
                                  hand_over_duration_ * (1.0 - hand_over_toe_off_), 0.5)) {
    return "gait change: " + *error;
  }
  following_.clear();
  following_.push_back(std::move(next));
  return std::nullopt;
}

// The step of a gait change, `since` seconds into it.
Walk::Body Walk::hand_over_body(double since) const {
  const Walk& next = following_.front();
  const double span = hand_over_duration_;
  const double u = std::clamp(since / span, 0.0, 1.0);
  // Hermite weights on [0, 1]: the step's progress leaves at this gait's pace and arrives at the next's.
  const double h01 = u * u * (3.0 - 2.0 * u);
  const double h10 = u * (1.0 - u) * (1.0 - u);
  const double h11 = u * u * (u - 1.0);
  const double progress = h10 * span / gait_.step_time + h01 + h11 * span / next.gait_.step_time;
  const double this_time = hand_over_strike_ + progress * gait_.step_time;
  const double next_time = hand_over_next_strike_ + progress * next.gait_.step_time;
  const double weight = smoothstep(progress);
  const auto blend = [weight](double from, double to) { return from + weight * (to - from); };

  Body body;
  const double hips_from = gait_.velocity * hand_over_strike_ - distance_offset_;
  const double hips_to = next.gait_.velocity * next.steady_begin_ - next.distance_offset_;
  const double hips_along = (1.0 - h01) * hips_from + h10 * span * gait_.velocity + h01 * hips_to +
                            h11 * span * next.gait_.velocity;
  body.ground = ground_at(hips_along + distance_offset_);
  body.rotation = blend(pelvic_rotation_at(this_time), next.pelvic_rotation_at(next_time));
  body.tilt = blend(pelvic_tilt_at(this_time), next.pelvic_tilt_at(next_time));
  body.arm_swing = blend(gait_.arm_swing * std::cos(2.0 * pi * this_time / gait_.cycle_time),
                         next.gait_.arm_swing * std::cos(2.0 * pi * next_time / next.gait_.cycle_time));
  const glm::dvec3 hips = body.ground.point + body.ground.left * blend(lateral_at(this_time), next.lateral_at(next_time));
  const glm::dquat pelvis = about_y(body.ground.heading + body.rotation) * about_z(body.tilt);

  const int striking = hand_over_side_;
  const int other = 1 - striking;
  const double rise = blend(heel_rise(progress * gait_.step_time), next.heel_rise(progress * next.gait_.step_time));
  planted_foot(striking, hand_over_strike_, rise, body.ankle[striking], body.foot[striking]);
  if (progress < hand_over_toe_off_) {
    place_foot(other, this_time, body.ankle[other], body.foot[other]);
  } else {
    glm::dvec3 from;
    glm::dquat from_foot;
    planted_foot(other, hand_over_strike_ - gait_.step_time, toe_off_rise_, from, from_foot);
    glm::dvec3 to;
    glm::dquat to_foot;
    next.planted_foot(other, next.steady_begin_, 0.0, to, to_foot);
    const double swing_time = hand_over_duration_ * (1.0 - hand_over_toe_off_);
    swing_foot(hand_over_swing_, (progress - hand_over_toe_off_) / (1.0 - hand_over_toe_off_) * swing_time, from,
               from_foot, to, to_foot, body.ankle[other], body.foot[other]);
  }
  double height = blend(pelvis_height_at(this_time), next.pelvis_height_at(next_time));
  for (int side : {left, right}) {
    height = std::min(height, reaching_height(side, hips, pelvis, body.ankle[side], reaching_knee_flexion_));
  }
  body.hips = hips + up * height;
  return body;
}

double Walk::changes_from() const {
  if (!following_.empty()) return following_.front().changes_from();
  return steady_begin_ - steady_shift_;  // the time at which this gait's steady walk begins
}

std::optional<double> Walk::stop_time() const {
  if (!following_.empty()) return following_.front().stop_time();
  if (!ends_.stop_after) return std::nullopt;
  return stop_begin_ + stop_duration_;
}

// Steady time runs as if this gait's walk had always been under way, its left heel striking at 0.
double Walk::steady_time(double time) const { return time + steady_shift_; }

// At each of many times in a cycle, the highest pelvis at which the leading stance knee has no less
// than its flexion and every other leg still reaches its foot.
std::optional<std::string> Walk::fit_pelvis_height(bool swing_legs_reach) {
  const ResolvedGait& gait = gait_;
  const std::array<double, 4> flexion_times = {0.0, gait.double_support_time,
                                               0.5 * (gait.step_time + gait.double_support_time), gait.step_time};
  const std::array<CurvePoint<1>, 4> flexions = {
      CurvePoint<1>(stance_knee_.heel_strike), CurvePoint<1>(stance_knee_.loading_response),
      CurvePoint<1>(stance_knee_.mid_stance), CurvePoint<1>(stance_knee_.mid_stance)};
  auto leading_knee = TimedCurve<1>::cardinal(flexion_times, flexions);
  if (!leading_knee) return "stance knee: " + leading_knee.error();
  const double reaching = reaching_knee_flexion_;
  const double cycle = gait.cycle_time;
  std::array<double, pelvis_keys_per_cycle + 4> key_times{};
  std::array<CurvePoint<1>, pelvis_keys_per_cycle + 4> key_heights{};
  for (int i = 0; i < pelvis_keys_per_cycle; ++i) {
    const double time = cycle * i / pelvis_keys_per_cycle;
    std::array<double, 2> limits{};
    for (int side : {left, right}) {
      const double since_strike = std::fmod(time - side * gait.step_time + cycle, cycle);
      if (since_strike < gait.step_time) {
        limits[side] = stance_hip_height(side, time, leading_knee.value().at(since_strike).x);
      } else if (since_strike <= gait.stance_time || swing_legs_reach) {
        limits[side] = stance_hip_height(side, time, reaching);
      } else {
        limits[side] = std::numeric_limits<double>::infinity();
      }
    }
    // A smooth minimum, below both: where one leg's limit takes over from the other's the pelvis
    // turns gently instead of at a kink.
    const double lower = std::min(limits[0], limits[1]);
    const double upper = std::max(limits[0], limits[1]);
    const double softness = pelvis_softness * skeleton_->body_height();
    const double height = std::isinf(upper) ? lower : lower - softness * std::log1p(std::exp(-(upper - lower) / softness));
    key_times[i + 2] = time;
    key_heights[i + 2] = CurvePoint<1>(height);
  }
  for (int i = 0; i < 2; ++i) {  // two keys of the neighbouring cycles on each side: a smooth repeat
    key_times[i] = key_times[pelvis_keys_per_cycle + i] - cycle;
    key_heights[i] = key_heights[pelvis_keys_per_cycle + i];
    key_times[pelvis_keys_per_cycle + 2 + i] = key_times[2 + i] + cycle;
    key_heights[pelvis_keys_per_cycle + 2 + i] = key_heights[2 + i];
  }
  auto pelvis_height = TimedCurve<1>::cardinal(key_times, key_heights);
  if (!pelvis_height) return "pelvis height: " + pelvis_height.error();
  pelvis_height_ = std::move(pelvis_height).value();
  return std::nullopt;
}

// A swing path over `span` from `rise` above its landing height to the landing, rising to `lift`,
// traversed with an ease-in, ease-out velocity over `duration`, fastest at that fraction of it.
std::optional<std::string> Walk::build_swing_of(Swing& swing, double span, double rise, double lift, double duration,
                                                double fastest_at) {
  if (!(span > 0.0 && duration > 0.0)) return std::string("a swing needs a forward span and a duration");
  // Up from the starting height first, so that the toe clears the ground as the foot turns flat.
  const std::array<CurvePoint<2>, 5> knots = {CurvePoint<2>(0.0, rise), CurvePoint<2>(0.12 * span, rise + 0.6 * (lift - rise)),
                                              CurvePoint<2>(0.35 * span, lift), CurvePoint<2>(0.7 * span, 0.55 * lift),
                                              CurvePoint<2>(span, 0.0)};
  auto path = Curve<2>::cardinal(knots);
  if (!path) return "swing path: " + path.error();
  const double length = path.value().length();
  const std::array<double, 3> times = {0.0, fastest_at * duration, duration};
  const std::array<double, 3> speeds = {0.0, 2.0 * length / duration, 0.0};
  auto distance = DistanceCurve::from_velocity(times, speeds);
  if (!distance) return "swing distance: " + distance.error();
  swing.path = std::move(path).value();
  swing.distance = std::move(distance).value();
  swing.span = span;
  return std::nullopt;
}

std::optional<std::string> Walk::build_swing(int side, double lift) {
  swing_lift_[side] = lift;
  return build_swing_of(swing_[side], swing_[side].span, swing_start_rise_[side], lift, gait_.swing_time, 0.5);
}

// The lift at which the swinging knee peaks at swing_knee_peak, by the secant method, over the
// first swing of `side`. Only the swing path changes with the lift: the hip along the swing and the
// plants it swings between are found once.
std::optional<std::string> Walk::fit_swing(int side) {
  constexpr int intervals = 100;
  const double first_strike = side * gait_.step_time;
  std::array<double, intervals + 1> times{};
  std::array<glm::dvec3, intervals + 1> hips{};
  for (int i = 0; i <= intervals; ++i) {
    times[i] = first_strike + gait_.stance_time + gait_.swing_time * i / intervals;
    hips[i] = hip_position(side, times[i]);
  }
  const SwingPlants plants = swing_plants(side, first_strike);
  const auto peak_flexion = [&](double lift) {
    if (build_swing(side, lift)) return 0.0;
    double peak = 0.0;
    for (int i = 0; i <= intervals; ++i) {
      glm::dvec3 ankle;
      glm::dquat foot;
      const FootPhase phase = foot_phase(side, times[i]);
      if (phase.cycle == 0 && phase.since_strike > gait_.stance_time) {
        swing_foot(swing_[side], phase.since_strike - gait_.stance_time, plants.from, plants.from_foot, plants.to,
                   plants.to_foot, ankle, foot);
      } else {
        place_foot(side, times[i], ankle, foot);  // the ends, where rounding puts them in a stance
      }
      peak = std::max(peak, flexion_at_reach(thigh_[side], shank_[side], glm::length(ankle - hips[i])));
    }
    return peak;
  };
  const double height = skeleton_->body_height();
  const double lowest = swing_start_rise_[side] + 0.01 * height;
  double low = std::max(lowest, 0.02 * height);
  double high = 0.15 * height;
  double miss_low = peak_flexion(low) - swing_knee_peak;
  double miss_high = peak_flexion(high) - swing_knee_peak;
  for (int i = 0; i < 30 && std::abs(miss_high) > 1e-6 && miss_high != miss_low; ++i) {
    const double next = std::clamp(high - miss_high * (high - low) / (miss_high - miss_low), lowest, 0.3 * height);
    low = high;
    miss_low = miss_high;
    high = next;
    miss_high = peak_flexion(high) - swing_knee_peak;
  }
  return build_swing(side, high);
}

Walk::Ground Walk::ground_at(double steady_distance) const {
  const double distance = steady_distance - distance_offset_;
  Ground ground;
  if (!ground_path_) {
    ground.point = {0.0, 0.0, distance};
    return ground;
  }
  const Curve<2>& path = *ground_path_;
  const double along = std::clamp(distance, 0.0, path.length());
  const auto [point, tangent] = path.point_and_tangent_at_length(along);
  const double beyond = distance - along;  // past either end: straight on along the end tangent
  ground.point = {point.x + beyond * tangent.x, 0.0, point.y + beyond * tangent.y};
  ground.forward = {tangent.x, 0.0, tangent.y};
  ground.left = {tangent.y, 0.0, -tangent.x};
  ground.heading = std::atan2(tangent.x, tangent.y);
  return ground;
}

double Walk::lateral_at(double time) const {
  // Toward the stance leg, furthest at mid-stance.
  const double left_mid_stance = 0.5 * (gait_.step_time + gait_.double_support_time);
  return gait_.lateral_displacement * std::cos(2.0 * pi * (time - left_mid_stance) / gait_.cycle_time);
}

double Walk::pelvic_rotation_at(double time) const {
  // The swing side's hip leads: the left hip is forward as the left heel strikes.
  return -gait_.pelvic_rotation * std::cos(2.0 * pi * time / gait_.cycle_time);
}

double Walk::pelvic_tilt_at(double time) const {
  // The swing side's hip drops, from the end of double support.
  return gait_.pelvic_tilt * std::sin(2.0 * pi * (time - 0.5 * gait_.double_support_time) / gait_.cycle_time);
}

glm::dquat Walk::pelvis_orientation(double heading, double time) const {
  return about_y(heading + pelvic_rotation_at(time)) * about_z(pelvic_tilt_at(time));
}

// Where the hip is at `time` once the pelvis height is known.
glm::dvec3 Walk::hip_position(int side, double time) const {
  const Ground ground = ground_at(gait_.velocity * time);
  const double height = pelvis_height_at(time);
  return ground.point + ground.left * lateral_at(time) + up * height +
         pelvis_orientation(ground.heading, time) * hip_offset_[side];
}

// The hip midpoint's height at which the stance hip reaches its ankle with the knee so flexed.
double Walk::stance_hip_height(int side, double time, double knee_flexion) const {
  const Ground ground = ground_at(gait_.velocity * time);
  glm::dvec3 ankle;
  glm::dquat foot;
  place_foot(side, time, ankle, foot);
  return reaching_height(side, ground.point + ground.left * lateral_at(time),
                         pelvis_orientation(ground.heading, time), ankle, knee_flexion);
}

// The hip midpoint's height at which hip `side` reaches `ankle` with the knee so flexed, for hips
// at `hips` (height aside) turned by `pelvis`.
double Walk::reaching_height(int side, const glm::dvec3& hips, const glm::dquat& pelvis, const glm::dvec3& ankle,
                             double knee_flexion) const {
  const glm::dvec3 hip = hips + pelvis * hip_offset_[side];
  const double reach = leg_reach(thigh_[side], shank_[side], knee_flexion);
  const double horizontal = std::hypot(hip.x - ankle.x, hip.z - ankle.z);
  return ankle.y + std::sqrt(std::max(0.0, reach * reach - horizontal * horizontal)) - (hip.y - hips.y);
}

// The foot's pitch about its toe, from heel-off to toe-off.
double Walk::heel_rise(double since_strike) const {
  return toe_off_rise_ * smoothstep((since_strike - heel_off_) / (gait_.stance_time - heel_off_));
}

// The ankle and foot of the plant made at `strike_time`, the heel risen by `rise` about the toe.
void Walk::planted_foot(int side, double strike_time, double rise, glm::dvec3& ankle, glm::dquat& orientation) const {
  const Ground ground = ground_at(gait_.velocity * strike_time + plant_lead_);
  const glm::dquat yaw = about_y(ground.heading);
  const glm::dvec3 flat = ground.point + ground.left * foot_side_[side] + up * ankle_height_[side];
  orientation = yaw * about_x(rise);
  ankle = flat;
  if (toe_[side] < 0 || rise == 0.0) return;
  const glm::dvec3& toe_from_ankle = skeleton_->rest_offsets()[toe_[side]];
  const glm::dvec3 toe = flat + yaw * toe_from_ankle;
  ankle = toe - orientation * toe_from_ankle;
}

Walk::FootPhase Walk::foot_phase(int side, double time) const {
  const double first_strike = side * gait_.step_time;
  // A time a rounding error before a heel strike counts as the strike itself.
  const double cycles = std::floor((time - first_strike) / gait_.cycle_time + 1e-12);
  const double strike = first_strike + cycles * gait_.cycle_time;
  return {static_cast<long>(cycles), strike, std::max(0.0, time - strike)};
}

void Walk::place_foot(int side, double time, glm::dvec3& ankle, glm::dquat& orientation) const {
  const auto [cycle, strike, since_strike] = foot_phase(side, time);
  if (since_strike <= gait_.stance_time) {
    planted_foot(side, strike, heel_rise(since_strike), ankle, orientation);
    return;
  }
  const SwingPlants plants = swing_plants(side, strike);
  swing_foot(swing_[side], since_strike - gait_.stance_time, plants.from, plants.from_foot, plants.to, plants.to_foot,
             ankle, orientation);
}

Walk::SwingPlants Walk::swing_plants(int side, double strike) const {
  SwingPlants plants;
  planted_foot(side, strike, toe_off_rise_, plants.from, plants.from_foot);
  planted_foot(side, strike + gait_.cycle_time, 0.0, plants.to, plants.to_foot);
  return plants;
}

void Walk::swing_foot(const Swing& swing, double since_lift, const glm::dvec3& from, const glm::dquat& from_foot,
                      const glm::dvec3& to, const glm::dquat& to_foot, glm::dvec3& ankle, glm::dquat& orientation) const {
  const double travelled = swing.distance->distance(since_lift);
  const CurvePoint<2> along = swing.path->at_length(std::min(travelled, swing.path->length()));
  const double fraction = along.x / swing.span;
  glm::dvec3 horizontal = (to - from) * fraction;
  horizontal.y = 0.0;
  ankle = from + horizontal;
  ankle.y = to.y + along.y;
  orientation = glm::slerp(from_foot, to_foot, smoothstep(fraction / 0.4));  // flat again early in the swing
}

double Walk::pelvis_height_at(double time) const {
  const double cycle = gait_.cycle_time;
  return pelvis_height_->at(time - cycle * std::floor(time / cycle)).x;
}

Walk::Body Walk::steady_body(double time) const {
  Body body;
  body.ground = ground_at(gait_.velocity * time);
  body.rotation = pelvic_rotation_at(time);
  body.tilt = pelvic_tilt_at(time);
  body.arm_swing = gait_.arm_swing * std::cos(2.0 * pi * time / gait_.cycle_time);
  body.hips = body.ground.point + body.ground.left * lateral_at(time) + up * pelvis_height_at(time);
  for (int side : {left, right}) place_foot(side, time, body.ankle[side], body.foot[side]);
  return body;
}

// The first step: the hips speed up from rest, the determinants grow from nothing, the right foot
// swings from standing to its first plant; the left foot is already where the walk has it.
Walk::Body Walk::start_body(double time) const {
  const double progress = std::clamp(time / start_duration_, 0.0, 1.0);
  const double steady = steady_time(start_duration_ * progress);
  const double weight = smoothstep(progress);
  Body body = steady_body(steady);
  body.ground = ground_at(distance_offset_ + start_travel_ * progress * progress);
  body.rotation *= weight;
  body.tilt *= weight;
  body.arm_swing *= weight;
  const glm::dvec3 hips = body.ground.point + body.ground.left * (weight * lateral_at(steady));
  const glm::dquat pelvis = about_y(body.ground.heading + body.rotation) * about_z(body.tilt);
  const double blended = standing_height_ + weight * (pelvis_height_at(steady) - standing_height_);
  const double height = std::min(blended, reaching_height(left, hips, pelvis, body.ankle[left], reaching_knee_flexion_));
  glm::dvec3 from;
  glm::dquat from_foot;
  const Ground standing = ground_at(distance_offset_);
  from = standing.point + standing.left * foot_side_[right] + up * ankle_height_[right];
  from_foot = about_y(standing.heading);
  glm::dvec3 to;
  glm::dquat to_foot;
  planted_foot(right, gait_.step_time, 0.0, to, to_foot);
  swing_foot(start_swing_, start_duration_ * progress, from, from_foot, to, to_foot, body.ankle[right], body.foot[right]);
  body.hips = hips + up * std::min(height, reaching_height(right, hips, pelvis, body.ankle[right], reaching_knee_flexion_));
  return body;
}

// The last step: the stopping foot stays flat, the other swings to beside it after its toe-off, the
// hips slow to rest above the feet, the determinants fade away.
Walk::Body Walk::stop_body(double since_stop) const {
  const double elapsed = std::clamp(since_stop, 0.0, stop_duration_);
  const double progress = elapsed / stop_duration_;
  const double weight = smoothstep(progress);
  const double steady = stop_strike_ + elapsed;
  Body body = steady_body(steady);
  const double travelled = gait_.velocity * (elapsed - 0.5 * elapsed * elapsed / stop_duration_);
  body.ground = ground_at(gait_.velocity * stop_strike_ + travelled);
  body.rotation *= 1.0 - weight;
  body.tilt *= 1.0 - weight;
  body.arm_swing *= 1.0 - weight;
  const int stopping = stop_side_;
  const int other = 1 - stopping;
  planted_foot(stopping, stop_strike_, 0.0, body.ankle[stopping], body.foot[stopping]);
  const glm::dvec3 hips = body.ground.point + body.ground.left * ((1.0 - weight) * lateral_at(steady));
  const glm::dquat pelvis = about_y(body.ground.heading + body.rotation) * about_z(body.tilt);
  double height = pelvis_height_at(steady) + weight * (standing_height_ - pelvis_height_at(steady));
  height = std::min(height, reaching_height(stopping, hips, pelvis, body.ankle[stopping], reaching_knee_flexion_));
  if (elapsed > gait_.double_support_time) {
    glm::dvec3 from;
    glm::dquat from_foot;
    planted_foot(other, stop_strike_ - gait_.step_time, toe_off_rise_, from, from_foot);
    glm::dvec3 to;
    glm::dquat to_foot;
    planted_foot(other, stop_strike_, 0.0, to, to_foot);  // beside the stopping foot
    swing_foot(stop_swing_, elapsed - gait_.double_support_time, from, from_foot, to, to_foot, body.ankle[other],
               body.foot[other]);
  }
  height = std::min(height, reaching_height(other, hips, pelvis, body.ankle[other], reaching_knee_flexion_));
  body.hips = hips + up * height;
  return body;
}

void Walk::sample(double time, Pose& pose) const {
  if (!following_.empty() && time >= hand_over_begin_) {
    if (time < hand_over_begin_ + hand_over_duration_) {
      pose_body(hand_over_body(time - hand_over_begin_), pose);
    } else {
      following_.front().sample(time, pose);
    }
  } else if (ends_.from_standing && time < start_duration_) {
    pose_body(start_body(time), pose);
  } else if (ends_.stop_after && time >= stop_begin_) {
    pose_body(stop_body(time - stop_begin_), pose);
  } else {
    pose_body(steady_body(steady_time(time)), pose);
  }
}

void Walk::pose_body(const Body& body, Pose& pose) const {
  std::fill(pose.local_rotations.begin(), pose.local_rotations.end(), glm::dquat(1.0, 0.0, 0.0, 0.0));
  const Skeleton& skeleton = *skeleton_;
  const glm::dquat pelvis = about_y(body.ground.heading + body.rotation) * about_z(body.tilt);
  pose.root_translation = body.hips + pelvis * hips_to_root_ - skeleton.rest_centres()[root_];
  pose.local_rotations[root_] = pelvis;

  // The spine turns back what the pelvis turns, so the chest faces the way of travel.
  const glm::dquat counter = about_y(-0.5 * body.rotation) * about_z(-0.5 * body.tilt);
  for (int vertebra : spine_) {
    if (vertebra >= 0) pose.local_rotations[vertebra] = counter;
  }

  for (int side : {left, right}) {
    LimbGoal goal;
    goal.kind = GoalKind::pose;
    goal.position = body.ankle[side];
    goal.orientation = body.foot[side];
    LimbOptions options;
    options.swivel.mode = SwivelMode::pole;  // the knee points the way of travel
    options.swivel.pole = goal.position + body.ground.forward * (10.0 * skeleton.body_height()) + up * skeleton.body_height();
    legs_[side]->solve(goal, options, pose);
  }

  // Each arm swings with the opposite leg: the left arm is back as the left heel strikes.
  for (int side : {left, right}) {
    if (shoulder_[side] < 0) continue;
    pose.local_rotations[shoulder_[side]] = about_x(side == left ? body.arm_swing : -body.arm_swing) * arm_hang_[side];
    pose.local_rotations[elbow_[side]] = elbow_bend_[side];
  }
}

}  // namespace strider::motion
