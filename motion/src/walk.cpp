#include "strider/motion/walk.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <numbers>

#include "strider/motion/hanim_names.h"

namespace strider::motion {
namespace {

constexpr double pi = std::numbers::pi;
constexpr int left = 0;
constexpr int right = 1;
const glm::dvec3 up(0.0, 1.0, 0.0);
const glm::dvec3 lateral_axis(1.0, 0.0, 0.0);

// The gait's shape. Timings are fractions of the stance or the swing, so that they scale with the
// cadence; the values were chosen against OpenSim's normal gait (models/normal_gait.mot) on the
// Little and on a straight-legged humanoid, by the figures of gait_analysis.h.
//
// The rockers: the heel rocker lays the foot flat at 16% of the stance (normal: 8-12% of the
// cycle), the heel rises from 53% of it (30-35%), toe-off ends it (60-62%).
constexpr double foot_flat_in_stance = 0.16;
constexpr double heel_off_in_stance = 0.528;
// Where the heel strikes: ahead of the hip midpoint by this fraction of a step.
constexpr double heel_strike_lead = 0.422;
// The foot at the strike: toes up by this much, turning towards flat at this multiple of the heel
// rocker's mean rate (it slaps down, then slows to lie flat).
constexpr double strike_pitch = degrees(19.0);
constexpr double strike_pitch_rate_fraction = 2.5;
// The stance knee, from rest: a few degrees at the strike (more, in turn, where a swing would
// otherwise straighten its knee before the strike: long, fast steps), flexing at this rate per
// cycle into its loading-response peak (stance_knee_flexion) at 22% of the stance, nearly straight by 65% of it
// (terminal stance), a little flexed at the other foot's strike. The normal gait's: 4 degrees at
// the strike, 17 at 12% of the cycle, 2-3 at 40%, 8 at 50%, 40 at toe-off, 58 at 72% in swing.
constexpr double strike_knee = degrees(3.4);
constexpr std::array<double, 4> strike_knees = {strike_knee, degrees(5.0), degrees(7.5), degrees(11.0)};  // tried in turn
constexpr double strike_knee_rate = degrees(280.0);
constexpr double loading_peak_in_stance = 0.22;
constexpr double terminal_stance_in_stance = 0.65;
constexpr double terminal_knee = degrees(3.0);
constexpr double other_strike_knee = degrees(5.2);
constexpr double other_strike_knee_rate = degrees(56.0);
// Pre-swing flexes the knee towards toe_off_knee, short by toe_off_knee_margin of the most the leg
// can with its ball on the ground; the foot rolls over its ball no faster than
// fastest_pre_swing_roll per cycle (440 degrees/s at 110 steps/min), leaving at its mean rate.
constexpr double toe_off_knee = degrees(38.0);
constexpr double toe_off_knee_margin = degrees(2.0);
constexpr double fastest_pre_swing_roll = degrees(480.0);
constexpr double toe_off_pitch_rate_fraction = 1.0;
constexpr double least_heel_rise = degrees(3.0);  // at the other foot's strike
// A knee keeps at least this flexion from straight, so that a leg always has the plane it bends in.
constexpr double least_knee_flexion = degrees(1.5);
// The swing: its lift is fitted so that the knee peaks at swing_knee_peak; its ankle path rises to
// that lift by lift_at of the span and is fastest at fastest_at of its time; the ankle is back to
// neutral at neutral_ankle_at of it and dorsiflexed by swing_dorsiflexion at 60%.
constexpr double swing_knee_peak = degrees(58.0);
constexpr double lift_at = 0.13;
constexpr double fastest_at = 0.385;
// Where the leg would straighten before the strike with the swing fastest at fastest_at (long
// steps at high cadences), the swing is fastest later, at the first of these that keeps it bent.
constexpr std::array<double, 4> later_fastest_at = {0.45, 0.5, 0.55, 0.6};
constexpr double swing_knee_margin = degrees(1.5);  // what a swing knee keeps beyond least_knee_flexion
constexpr double neutral_ankle_at = 0.394;
constexpr double swing_dorsiflexion = degrees(2.0);
constexpr double flat_ends = 0.3;  // of a swing from or to standing, over which the foot stays flat
constexpr double within_reach_softness = degrees(0.2);  // of the swing knee's smooth floor
// The pelvis's vertical travel stays below this fraction of body height: at high speeds the stance
// knee flexes more through mid-stance (Saunders' stance-leg flexion). The ceiling is a smooth
// minimum over pelvis_softness of the body height.
constexpr double max_pelvis_travel = 0.05;
constexpr double pelvis_softness = 0.003;
constexpr int loading_samples = 25;  // times over a loading response at which the pelvis's lowest is sought

glm::dquat about_x(double angle) { return glm::angleAxis(angle, glm::dvec3(1.0, 0.0, 0.0)); }
glm::dquat about_y(double angle) { return glm::angleAxis(angle, glm::dvec3(0.0, 1.0, 0.0)); }
glm::dquat about_z(double angle) { return glm::angleAxis(angle, glm::dvec3(0.0, 0.0, 1.0)); }

double smoothstep(double x) {
  const double t = std::clamp(x, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// The distance from hip to ankle when the knee is flexed by `flexion` (the angle between thigh and
// shank).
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

FootContact contact_of(double pitch) {
  constexpr double flat = 1e-9;  // radians
  return {pitch <= flat, pitch >= -flat};
}

// A smooth curve of one value through keys with given rates.
template <std::size_t Keys>
Result<TimedCurve<1>, std::string> keyed(const std::array<double, Keys>& times, const std::array<double, Keys>& values,
                                        const std::array<double, Keys>& rates) {
  std::array<CurvePoint<1>, Keys> points;
  std::array<CurvePoint<1>, Keys> derivatives;
  for (std::size_t i = 0; i < Keys; ++i) {
    points[i] = CurvePoint<1>(values[i]);
    derivatives[i] = CurvePoint<1>(rates[i]);
  }
  return TimedCurve<1>::hermite(times, points, derivatives);
}

// The rate of f at x from the left and from the right, second order; `at_x` is f(x) where known.
template <class F, class Value>
auto rate_before(F f, double x, double h, const Value& at_x) {
  return (3.0 * at_x - 4.0 * f(x - h) + f(x - 2.0 * h)) / (2.0 * h);
}
template <class F>
auto rate_before(F f, double x, double h) {
  return rate_before(f, x, h, f(x));
}
template <class F, class Value>
auto rate_after(F f, double x, double h, const Value& at_x) {
  return (-3.0 * at_x + 4.0 * f(x + h) - f(x + 2.0 * h)) / (2.0 * h);
}
template <class F>
auto rate_after(F f, double x, double h) {
  return rate_after(f, x, h, f(x));
}

// Where the increasing f reaches 0 in [low, high]: the last x found with f(x) < 0, within
// `tolerance` of the root (low itself where f(low) >= 0, high where f(high) < 0). Regula falsi
// with the Illinois rule: the value at an end kept twice is halved, so that both ends close in.
template <class F>
double increasing_root(F f, double low, double high, double tolerance) {
  double f_low = f(low);
  double f_high = f(high);
  if (f_low >= 0.0) return low;
  if (f_high < 0.0) return high;
  int last_moved = 0;  // -1 low, +1 high
  for (int i = 0; i < 100 && high - low > tolerance; ++i) {
    double x = low - f_low * (high - low) / (f_high - f_low);
    if (!(x > low && x < high)) x = 0.5 * (low + high);
    const double f_x = f(x);
    if (f_x < 0.0) {
      low = x;
      f_low = f_x;
      if (last_moved == -1) f_high *= 0.5;
      last_moved = -1;
    } else {
      high = x;
      f_high = f_x;
      if (last_moved == 1) f_low *= 0.5;
      last_moved = 1;
    }
  }
  return low;
}

// The lowest of f(0) .. f(count - 1), and where it is.
struct Lowest {
  int at = 0;
  double value = 0.0;
};
template <class F>
Lowest lowest_of(F f, int count) {
  Lowest lowest{0, f(0)};
  for (int i = 1; i < count; ++i) {
    const double value = f(i);
    if (value < lowest.value) lowest = {i, value};
  }
  return lowest;
}

// From f(start) towards lower values of f(0) .. f(count - 1), one step at a time, to the first that
// neither neighbour is below.
template <class F>
Lowest descend(F f, int start, int count) {
  Lowest here{std::clamp(start, 0, count - 1), 0.0};
  here.value = f(here.at);
  for (const int direction : {-1, 1}) {
    bool moved = false;
    for (int next = here.at + direction; next >= 0 && next < count; next += direction) {
      const double value = f(next);
      if (!(value < here.value)) break;
      here = {next, value};
      moved = true;
    }
    if (moved) break;
  }
  return here;
}

template <class Held>
std::size_t memory_of(const std::optional<Held>& held) {
  return held ? held->memory_bytes() : 0;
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
  if (ends.from_standing) {
    if (auto error = walk.plan_start()) return *error;
  }
  walk.changed_.reserve(changes.size());
  for (const GaitChange& change : changes) {
    if (auto error = walk.change_gait(change)) return *error;
  }
  if (!ends.stop_after) return walk;
  if (walk.changed_.empty()) {
    if (auto error = walk.stop_at_or_after(*ends.stop_after)) return *error;
    return walk;
  }
  Walk last = *walk.changed_.back();
  if (auto error = last.stop_at_or_after(*ends.stop_after)) return *error;
  walk.changed_.back() = std::make_shared<const Walk>(std::move(last));
  return walk;
}

Result<Walk, std::string> Walk::with_change(const GaitChange& change) const {
  Walk walk = *this;
  if (auto error = walk.change_gait(change)) return *error;
  return walk;
}

// Appends `change` to the walk's gait changes: its last gait hands over to the new one, which takes
// the stop over, if the walk has one. The walks of the gaits before stay as they are; the last is
// copied, not changed, being shared with the walks it was copied from.
std::optional<std::string> Walk::change_gait(const GaitChange& change) {
  if (!std::isfinite(change.time) || change.time < changes_from()) {
    return std::string("gait changes must come in order, each after the walk's start and the change before");
  }
  auto built = build_steady(skeleton_, change.gait, ground_path_);
  if (!built) return "gait change at " + std::to_string(change.time) + " s: " + built.error();
  Walk next = std::move(built).value();
  std::optional<Walk> copied;
  if (!changed_.empty()) copied = *changed_.back();
  Walk& last = copied ? *copied : *this;
  // The stop asked for was put off to no earlier than the last change had taken over: asked at or
  // after that, the stop stays where it was asked for; before, the next gait's change puts it off
  // further. Either way max(stop_after, the next gait's change) is the stop build would plan.
  const std::optional<double> stop_after = last.ends_.stop_after;
  last.forget_stop();
  if (auto error = last.hand_over(change.time, next)) return *error;
  if (stop_after) {
    if (auto error = next.stop_at_or_after(*stop_after)) return *error;
  }
  if (copied) changed_.back() = std::make_shared<const Walk>(std::move(*copied));
  changed_.push_back(std::make_shared<const Walk>(std::move(next)));
  return std::nullopt;
}

// Of the last gait's walk: the stop at its first heel strike at or after `asked`, or after its own
// change has taken over.
std::optional<std::string> Walk::stop_at_or_after(double asked) {
  ends_.stop_after = std::max(asked, changes_from());
  return plan_stop();
}

// Of a gait's walk that another takes over from: no stop, as build makes it.
void Walk::forget_stop() {
  ends_.stop_after.reset();
  stop_side_ = 0;
  stop_strike_ = 0.0;
  stop_begin_ = 0.0;
  stop_duration_ = 0.0;
  stop_swing_ = {};
  stop_lift_off_ = {};
  stop_beside_ = {};
}

// The swing fits of the last (humanoid, gait) pairs built, in slots picked by a hash of the pair.
// A skeleton is told apart by its shared owner, which the slot's weak pointer keeps from being
// reused while the slot holds it.
class Walk::SwingFits {
 public:
  static SwingFits& shared() {
    static SwingFits fits;
    return fits;
  }

  std::optional<SwingFit> find(const SharedSkeleton& skeleton, const ResolvedGait& gait) {
    const std::lock_guard lock(mutex_);
    const Slot& slot = slots_[slot_of(skeleton, gait)];
    if (!slot.taken || !same_owner(slot.skeleton, skeleton) || !(slot.gait == gait)) return std::nullopt;
    return slot.fit;
  }

  void store(const SharedSkeleton& skeleton, const ResolvedGait& gait, const SwingFit& fit) {
    const std::lock_guard lock(mutex_);
    slots_[slot_of(skeleton, gait)] = {true, skeleton, gait, fit};
  }

 private:
  static constexpr std::size_t slot_count = 1024;
  struct Slot {
    bool taken = false;
    std::weak_ptr<const Skeleton> skeleton;
    ResolvedGait gait;
    SwingFit fit;
  };

  static bool same_owner(const std::weak_ptr<const Skeleton>& held, const SharedSkeleton& skeleton) {
    return !held.owner_before(skeleton) && !skeleton.owner_before(held);
  }

  static std::size_t slot_of(const SharedSkeleton& skeleton, const ResolvedGait& gait) {
    static_assert(sizeof(ResolvedGait) == 15 * sizeof(double), "every field of ResolvedGait is hashed");
    const auto words = std::bit_cast<std::array<std::uint64_t, 15>>(gait);
    std::uint64_t hash = std::hash<const Skeleton*>{}(skeleton.get());
    for (const std::uint64_t word : words) hash = (hash ^ word) * 0x100000001b3ULL;  // FNV-1a over words
    return static_cast<std::size_t>(hash ^ (hash >> 32)) % slot_count;
  }

  std::mutex mutex_;
  std::array<Slot, slot_count> slots_{};
};

// The rigs of the skeletons walking, so that a skeleton's walks read it once and share what they
// read: direct-mapped on the skeleton, 64 slots, each holding its rig weakly (a rig goes with the
// last walk that holds it; the rig holds its skeleton, so a live rig's skeleton is never another's).
class Walk::Rigs {
 public:
  static Rigs& shared() {
    static Rigs rigs;
    return rigs;
  }

  std::shared_ptr<const Rig> find(const SharedSkeleton& skeleton) {
    const std::lock_guard lock(mutex_);
    std::shared_ptr<const Rig> rig = slots_[slot_of(skeleton.get())].lock();
    return rig && rig->skeleton == skeleton ? rig : nullptr;
  }

  void store(const std::shared_ptr<const Rig>& rig) {
    const std::lock_guard lock(mutex_);
    slots_[slot_of(rig->skeleton.get())] = rig;
  }

 private:
  static constexpr std::size_t slot_count = 64;
  static std::size_t slot_of(const Skeleton* skeleton) {
    return std::hash<const Skeleton*>{}(skeleton) / alignof(Skeleton) % slot_count;  // pointers' low bits are 0
  }

  std::mutex mutex_;
  std::array<std::weak_ptr<const Rig>, slot_count> slots_{};
};

// One gait's walk, under way at time 0 with its left heel striking: with the fit of the gait's
// straight walk, found once.
Result<Walk, std::string> Walk::build_steady(SharedSkeleton skeleton, const ResolvedGait& gait,
                                             const std::optional<Curve<2>>& ground_path) {
  if (!skeleton) return std::string("no skeleton");
  SwingFits& fits = SwingFits::shared();
  if (const std::optional<SwingFit> fit = fits.find(skeleton, gait)) return steady_walk(std::move(skeleton), gait, ground_path, &*fit);
  auto straight = steady_walk(skeleton, gait, std::nullopt, nullptr);
  if (!straight) return straight;
  const SwingFit fit = straight.value().swing_fit_;
  fits.store(skeleton, gait, fit);
  if (!ground_path) return straight;
  return steady_walk(std::move(skeleton), gait, ground_path, &fit);
}

// One gait's walk along `ground_path`, with its swings fitted here, or with `fit`.
Result<Walk, std::string> Walk::steady_walk(SharedSkeleton skeleton, const ResolvedGait& gait,
                                            const std::optional<Curve<2>>& ground_path, const SwingFit* fit) {
  Walk walk;
  walk.skeleton_ = std::move(skeleton);
  walk.gait_ = gait;
  walk.ground_path_ = ground_path;
  if (auto error = walk.read_skeleton()) return *error;
  if (fit) {
    if (auto error = walk.plan_strides(fit->strike_flexion, fit)) return *error;
    return walk;
  }
  // A swing that would straighten its knee before the strike (long, fast steps) gets more room from
  // a knee more flexed at the strike.
  for (double strike : strike_knees) {
    if (auto error = walk.plan_strides(strike, nullptr)) return *error;
    if (!walk.strides_[left].swing_straightens && !walk.strides_[right].swing_straightens) break;
  }
  return walk;
}

std::optional<std::string> Walk::read_skeleton() {
  auto rig = rig_of(skeleton_);
  if (!rig) return std::move(rig).error();
  rig_ = std::move(rig).value();
  return std::nullopt;
}

// The legs, feet, arms and spine, and their rest geometry: found once for the walks of a skeleton.
Result<std::shared_ptr<const Walk::Rig>, std::string> Walk::rig_of(const SharedSkeleton& skeleton) {
  Rigs& rigs = Rigs::shared();
  if (auto found = rigs.find(skeleton)) return found;
  const Skeleton& s = *skeleton;
  auto made = std::make_shared<Rig>();
  Rig& rig = *made;
  rig.skeleton = skeleton;
  const auto root = find_hanim_joint(s, "HumanoidRoot");
  if (!root || *root != 0) return std::string("the walk needs HumanoidRoot (humanoid_root) as the skeleton's root joint");
  rig.root = *root;
  for (int side : {left, right}) {
    auto leg = LimbChain::build(skeleton, side == left ? Limb::left_leg : Limb::right_leg);
    if (!leg) return "the walk needs legs: " + leg.error();
    rig.legs[side] = std::move(leg).value();
    auto foot = foot_points(s, side == left ? FootSide::left : FootSide::right);
    if (!foot) return "the walk needs feet: " + foot.error();
    rig.feet[side] = foot.value();
  }
  const auto hip_centre = [&](int side) { return s.rest_centres()[rig.legs[side]->root_joint()]; };
  const glm::dvec3 hip_middle = 0.5 * (hip_centre(left) + hip_centre(right));
  rig.hips_to_root = s.rest_centres()[rig.root] - hip_middle;
  double rest_flexion = std::numeric_limits<double>::infinity();
  for (int side : {left, right}) {
    const LimbChain& leg = *rig.legs[side];
    const glm::dvec3& thigh = s.rest_offsets()[leg.middle_joint()];
    const glm::dvec3& shank = s.rest_offsets()[leg.end_joint()];
    rig.hip_offset[side] = hip_centre(side) - hip_middle;
    rig.thigh[side] = glm::length(thigh);
    rig.shank[side] = glm::length(shank);
    rig.rest_flexion[side] = angle_between(thigh, shank);
    rig.rest_lean[side] = std::atan2(-shank.z, -shank.y);
    rest_flexion = std::min(rest_flexion, rig.rest_flexion[side]);
  }
  rig.least_flexion = std::max(0.0, least_knee_flexion - rest_flexion);
  for (int side : {left, right}) {
    rig.straightening_reach[side] =
        leg_reach(rig.thigh[side], rig.shank[side], rig.rest_flexion[side] + rig.least_flexion + 30.0 * within_reach_softness);
    const glm::dvec3 ankle = s.rest_centres()[rig.feet[side].ankle];
    int i = 0;
    for (const glm::dvec3& point : {rig.feet[side].heel, rig.feet[side].ball}) {
      rig.sole_points[side][i++] = {std::hypot(point.y, point.z), std::atan2(point.z, point.y), ankle.y + point.y};
    }
  }

  rig.spine[0] = s.find_joint("vl5").value_or(-1);
  rig.spine[1] = s.find_joint("vt6").value_or(-1);
  for (int side : {left, right}) {
    auto arm = LimbChain::build(skeleton, side == left ? Limb::left_arm : Limb::right_arm);
    if (!arm) continue;
    rig.shoulder[side] = arm.value().root_joint();
    rig.elbow[side] = arm.value().middle_joint();
    const glm::dvec3 upper_arm = glm::normalize(s.rest_offsets()[rig.elbow[side]]);
    const glm::dvec3 axis = glm::cross(upper_arm, -up);
    rig.arm_hang[side] = glm::length(axis) > 1e-9 ? glm::angleAxis(angle_between(upper_arm, -up), glm::normalize(axis))
                                               : glm::dquat(1.0, 0.0, 0.0, 0.0);
    // A relaxed bend about the humanoid's lateral axis, as that axis lies once the arm hangs.
    rig.elbow_bend[side] = glm::angleAxis(-0.3, glm::conjugate(rig.arm_hang[side]) * lateral_axis);
  }
  rigs.store(made);
  return std::shared_ptr<const Rig>(std::move(made));
}

// The steady strides. The pelvis rides on the leading leg, so its height needs only each stance
// knee curve and the foot's pitch up to the other foot's strike. From them: the trailing heel's
// rise into that strike, which keeps the height and its rate continuous there; pre-swing's rise to
// toe-off, where the knee flexes as far as the ball on the ground lets it; and the swing from that
// toe-off to the next strike, its lift fitted here or taken from `fit`.
std::optional<std::string> Walk::plan_strides(double strike_flexion, const SwingFit* fit) {
  const ResolvedGait& gait = gait_;
  const double cycle = gait.cycle_time;
  const double step = gait.step_time;
  const double stance = gait.stance_time;
  for (int side : {left, right}) foot_side_[side] = (side == left ? 0.5 : -0.5) * gait.step_width;
  // The flat foot's ankle is further on than its heel by the heel's length.
  plant_lead_ = heel_strike_lead * gait.step_length - 0.5 * (rig_->feet[left].heel.z + rig_->feet[right].heel.z);
  foot_flat_ = foot_flat_in_stance * stance;
  strike_pitch_ = strike_pitch;
  strike_pitch_rate_ = strike_pitch_rate_fraction * strike_pitch / foot_flat_;

  const double loading = std::max(gait.stance_knee_flexion, rig_->least_flexion);
  const double strike = std::max(std::min(strike_flexion, loading), rig_->least_flexion);
  const double terminal = std::max(std::min(terminal_knee, loading), rig_->least_flexion);
  const double other_strike = terminal + (other_strike_knee - terminal_knee);
  const double loading_peak = std::min(loading_peak_in_stance * stance, 0.35 * step);
  const double terminal_at = std::min(terminal_stance_in_stance * stance, 0.8 * step);
  {
    const std::array<double, 4> times = {0.0, loading_peak, terminal_at, step};
    const std::array<double, 4> values = {strike, loading, terminal, other_strike};
    // The knee flexes from the strike at the normal rate for the normal loading flexion, slower for less.
    const double loading_rate = strike_knee_rate * (loading - strike) / (default_stance_knee_flexion - strike_knee);
    const std::array<double, 4> rates = {std::max(0.0, loading_rate) / cycle, 0.0, 0.0, other_strike_knee_rate / cycle};
    auto knee = keyed(times, values, rates);
    if (!knee) return "stance knee: " + knee.error();
    for (Stride& stride : strides_) stride.knee = knee.value();
  }
  const double default_heel_off = std::min(heel_off_in_stance * stance, 0.8 * step);
  const auto pitch_curve = [&](double heel_off, double rise, double rise_rate, double toe_off, double toe_off_rate) {
    const std::array<double, 5> times = {0.0, foot_flat_, heel_off, step, stance};
    const std::array<double, 5> values = {-strike_pitch_, 0.0, 0.0, rise, toe_off};
    const std::array<double, 5> rates = {strike_pitch_rate_, 0.0, 0.0, rise_rate, toe_off_rate};
    return keyed(times, values, rates);
  };
  {
    auto flat = pitch_curve(default_heel_off, 0.0, 0.0, 0.0, 0.0);  // until the heel rises
    if (!flat) return "stance pitch: " + flat.error();
    for (Stride& stride : strides_) stride.pitch = flat.value();
  }
  // The pelvis rises from its lowest, in loading response, by no more than max_pelvis_travel: the
  // lowest of its heights at loading_samples times over each leg's loading response. Without a fit
  // they are all measured; with one, the search descends from where the gait's straight walk has its
  // lowest to the nearest sample lower than both its neighbours (on a height curve that falls and
  // rises once, the same sample).
  pelvis_ceiling_ = std::numeric_limits<double>::infinity();
  double lowest = pelvis_ceiling_;
  for (int side : {left, right}) {
    const Plant plant = plant_of(side, side * step);
    const auto height_at = [&](int sample) {
      const double since = loading_peak * sample / (loading_samples - 1.0);
      return leading_height(leading_leg(side, side * step + since, plant), strides_[side].pitch->at(since).x);
    };
    const auto [at, height] = fit ? descend(height_at, fit->lowest_at[side], loading_samples) : lowest_of(height_at, loading_samples);
    swing_fit_.lowest_at[side] = at;
    lowest = std::min(lowest, height);
  }
  pelvis_ceiling_ = lowest + max_pelvis_travel * skeleton_->body_height();

  const double h = 1e-5 * step;
  double rises[2]{};
  double rise_rates[2]{};
  for (int side : {left, right}) {
    // Into the other foot's strike: the pitch, and its rate, at which the height this leg holds
    // becomes the one the other leg takes over at.
    const int other = 1 - side;
    const double strike_time = side * step + step;  // the other foot's
    // Near the strike each leg's plant stays as it is at the strike.
    const LeadingLeg taking = leading_leg(other, strike_time);
    const double taken_over = leading_height(taking, -strike_pitch_);
    const LeadingLeg holding = leading_leg(side, strike_time);
    const double highest = 0.45 * pi;
    if (leading_height(holding, highest) < taken_over) return std::string("the trailing leg cannot reach the other's heel strike");
    const double taking_over = increasing_root([&](double rise) { return leading_height(holding, rise) - taken_over; },
                                               0.0, highest, 1e-13);
    const double rise = std::max(taking_over, least_heel_rise);
    const double taken_over_rate = rate_after(
        [&](double time) {
          return leading_height(leading_leg(other, time, taking.plant), strides_[other].pitch->at(time - strike_time).x);
        },
        strike_time, h);
    const double held_rate =
        rate_before([&](double time) { return leading_height(leading_leg(side, time, holding.plant), rise); }, strike_time, h,
                    leading_height(holding, rise));
    const double per_rise = (leading_height(holding, rise + 1e-6) - leading_height(holding, rise - 1e-6)) / 2e-6;
    rises[side] = rise;
    rise_rates[side] = (taken_over_rate - held_rate) / per_rise;
    // A rise from rest that neither dips below flat nor overshoots: no faster at its end than 2.5
    // times its mean rate, starting later if need be.
    strides_[side].heel_off = default_heel_off;
    if (rise_rates[side] > 0.0) strides_[side].heel_off = std::max(default_heel_off, step - 2.5 * rise / rise_rates[side]);
  }
  for (int side : {left, right}) {
    // Toe-off: the knee flexed short of the most it can with the ball on the ground.
    const double toe_off = side * step + stance;
    const glm::dvec3 hip = steady_hip(side, toe_off).hip;
    const Plant plant = plant_of(side, side * step);
    const glm::dvec3 ball = plant.ankle + plant.heading * rig_->feet[side].ball;
    const double closest = glm::length(hip - ball) - glm::length(rig_->feet[side].ball);
    const double most = flexion_at_reach(rig_->thigh[side], rig_->shank[side], closest) - rig_->rest_flexion[side];
    const double flexion = std::max(other_strike + degrees(2.0), std::min(toe_off_knee, most - toe_off_knee_margin));
    // No faster a roll than fastest_pre_swing_roll where the leg still reaches: at high cadences,
    // where double support all but vanishes, the knee straightens through pre-swing instead.
    const double reaching = pitch_to_reach(side, plant, hip, knee_reach(side, rig_->least_flexion + degrees(1.0)));
    const double toe_off_pitch = std::max(reaching, std::min(pitch_to_reach(side, plant, hip, knee_reach(side, flexion)),
                                                             rises[side] + fastest_pre_swing_roll / cycle * (stance - step)));
    const double rate = toe_off_pitch_rate_fraction * (toe_off_pitch - rises[side]) / (stance - step);
    auto pitch = pitch_curve(strides_[side].heel_off, rises[side], rise_rates[side], toe_off_pitch, rate);
    if (!pitch) return "stance pitch: " + pitch.error();
    strides_[side].pitch = std::move(pitch).value();
  }
  for (int side : {left, right}) {
    strides_[side].toe_off = stance_motion(side, side * step + stance);
    strides_[side].strike = stance_motion(side, side * step + cycle);
    strides_[side].lift_offset = rolled_offset(side, strides_[side].toe_off.pitch);
    strides_[side].strike_offset = rolled_offset(side, -strike_pitch_);
    double lift = 0.0;
    double fastest = 0.0;
    if (fit) {
      lift = fit->lift[side];
      fastest = fit->fastest[side];
      strides_[side].swing_straightens = fit->straightens[side];
    } else if (auto error = fit_swing(side, lift, fastest)) {
      return error;
    }
    if (auto error = make_swing(side, lift, fastest)) return error;
    swing_fit_.lift[side] = lift;
    swing_fit_.fastest[side] = fastest;
    swing_fit_.straightens[side] = strides_[side].swing_straightens;
  }
  swing_fit_.strike_flexion = strike_flexion;
  return std::nullopt;
}

// The first step from standing: the left foot stands where the walk's first left plant is, the right
// swings from beside it to its first heel strike while the hips speed up evenly from rest to the
// walking speed from above the left ankle.
std::optional<std::string> Walk::plan_start() {
  const ResolvedGait& gait = gait_;
  start_travel_ = gait.step_length - plant_lead_;
  if (!(start_travel_ > 0.0)) return std::string("first step: the step is too short to start from standing");
  start_duration_ = 2.0 * start_travel_ / gait.velocity;
  steady_shift_ = gait.step_time - start_duration_;
  steady_begin_ = gait.step_time;
  distance_offset_ = plant_lead_;
  const Ground standing_ground = ground_at(distance_offset_);
  start_stand_.ankle = standing_ground.point + standing_ground.left * foot_side_[right] +
                       up * skeleton_->rest_centres()[rig_->feet[right].ankle].y;
  start_stand_.heading = plant_of(left, 0.0).heading;
  const Body standing = start_body(0.0);
  start_stand_.ankle_angle = shank_lean(right, hip_of(right, standing.hips, standing.pelvis),
                                        start_stand_.ankle, standing.ground.forward);
  if (auto error = build_swing(start_swing_, start_stand_, start_stand_.ankle.y, strike_at(right, gait.step_time), start_duration_,
                               0.8 * strides_[right].swing.lift, fastest_at)) {
    return "first step: " + *error;
  }
  start_swing_.leaves_flat = true;
  return std::nullopt;
}

// The last step to standing: after the first heel strike at or after the stop time that foot rolls
// flat and stays, the other swings to beside it after its toe-off, and the hips slow down evenly to
// rest above the feet.
std::optional<std::string> Walk::plan_stop() {
  const ResolvedGait& gait = gait_;
  // In steady time the left heel strikes at k * cycle, the right at step + k * cycle.
  const double asked = std::max(steady_time(*ends_.stop_after), steady_begin_);
  const double steps = std::ceil(asked / gait.step_time - 1e-12);
  stop_strike_ = steps * gait.step_time;
  stop_side_ = static_cast<int>(std::llround(steps)) % 2 == 0 ? left : right;
  stop_begin_ = stop_strike_ - steady_shift_;
  stop_duration_ = 2.0 * plant_lead_ / gait.velocity;
  if (!(stop_duration_ > gait.double_support_time)) return std::string("last step: the step is too short to stop");
  const int other = 1 - stop_side_;
  const Plant stopping = plant_of(stop_side_, stop_strike_);
  stop_lift_off_ = lift_off([this](double since) { return stop_body(since); }, other, gait.double_support_time,
                            plant_of(other, stop_strike_ - gait.step_time).heading);
  stop_beside_.ankle = stopping.ankle + (stopping.heading * lateral_axis) * (foot_side_[other] - foot_side_[stop_side_]);
  stop_beside_.ankle.y = skeleton_->rest_centres()[rig_->feet[other].ankle].y;
  stop_beside_.heading = stopping.heading;
  // Twice: the standing hips follow from where the swing puts the foot, its flat ankle from them.
  for (int round = 0; round < 2; ++round) {
    if (auto error = build_swing(stop_swing_, stop_lift_off_, stop_beside_.ankle.y, stop_beside_,
                                 stop_duration_ - gait.double_support_time, strides_[other].swing.lift, fastest_at)) {
      return "last step: " + *error;
    }
    stop_swing_.lands_flat = true;
    const Body stopped = stop_body(stop_duration_);
    stop_beside_.ankle_angle = shank_lean(other, hip_of(other, stopped.hips, stopped.pelvis),
                                          stop_beside_.ankle, stopped.ground.forward);
  }
  return std::nullopt;
}

// Hands the walk over to `next` at this gait's first heel strike at or after `time`. Over the step
// that follows both gaits run side by side, in step, weighted from this one to the next: the foot
// that struck rolls as both gaits have it, the other swings from its toe-off in this gait to its
// strike in the next.
std::optional<std::string> Walk::hand_over(double time, Walk& next) {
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
  hand_over_toe_off_ = gait_.double_support_time / gait_.step_time;

  // The lift-off: the time into the step at which its progress reaches the toe-off.
  const double lifting = increasing_root([&](double since) { return hand_over_progress(since, next) - hand_over_toe_off_; },
                                         0.0, hand_over_duration_, 1e-12 * hand_over_duration_);
  const int other = 1 - hand_over_side_;
  hand_over_lift_off_ = lift_off([this, &next](double since) { return hand_over_body(since, next); }, other, lifting,
                                 plant_of(other, hand_over_strike_ - gait_.step_time).heading);
  const Walk& then = next;
  const FootMotion landing = then.strike_at(other, then.steady_begin_);
  const double lift = 0.5 * (strides_[other].swing.lift + then.strides_[other].swing.lift);
  if (auto error = build_swing(hand_over_swing_, hand_over_lift_off_, then.plant_of(other, then.steady_begin_).ankle.y, landing,
                               hand_over_duration_ * (1.0 - hand_over_toe_off_), lift, fastest_at)) {
    return "gait change: " + *error;
  }
  return std::nullopt;
}

// A swing path from `from` to `to` over `duration`, rising to `lift` above `base` (the landing
// ankle's height when flat); it leaves and arrives in the direction and at the speed of the ends'
// motions, and the ankle's dorsiflexion turns from the one end's to the other's at their rates,
// through neutral after toe-off's plantarflexion and a slight dorsiflexion in mid-swing.
std::optional<std::string> Walk::build_swing(Swing& swing, const FootMotion& from, double base, const FootMotion& to,
                                             double duration, double lift, double fastest) {
  glm::dvec3 ahead = to.ankle - from.ankle;
  ahead.y = 0.0;
  const double span = glm::length(ahead);
  if (!(span > 0.0 && duration > 0.0)) return std::string("a swing needs a forward span and a duration");
  ahead /= span;
  const double start_rise = from.ankle.y - base;
  const double end_rise = to.ankle.y - base;
  const double top = std::max(lift, start_rise);
  const auto in_profile = [&ahead](const glm::dvec3& v) { return CurvePoint<2>(glm::dot(v, ahead), v.y); };
  const std::array<CurvePoint<2>, 4> knots = {CurvePoint<2>(0.0, start_rise), CurvePoint<2>(lift_at * span, top),
                                              CurvePoint<2>(0.75 * span, end_rise + 0.4 * (top - end_rise)),
                                              CurvePoint<2>(span, end_rise)};
  // An end that moves leaves along its velocity, one at rest along the chord.
  const auto end_tangent = [span](const CurvePoint<2>& velocity, const CurvePoint<2>& chord) {
    const double speed = glm::length(velocity);
    return speed > 1e-9 * span ? velocity * (glm::length(chord) / speed) : chord;
  };
  const std::array<CurvePoint<2>, 4> tangents = {end_tangent(in_profile(from.velocity), knots[1] - knots[0]),
                                                 0.5 * (knots[2] - knots[0]), 0.5 * (knots[3] - knots[1]),
                                                 end_tangent(in_profile(to.velocity), knots[3] - knots[2])};
  auto path = Curve<2>::hermite(knots, tangents);
  if (!path) return "swing path: " + path.error();
  // The double interpolant's velocity: from the leaving speed up to its fastest and down to the
  // arriving speed, covering the path.
  const double length = path.value().length();
  const double leaving = glm::length(from.velocity);
  const double arriving = glm::length(to.velocity);
  // Where the ends are fast for the path (at high cadences), the middle key comes earlier so that
  // the speed never falls below zero.
  if (!(2.0 * length > duration * arriving)) return std::string("the swing is too short for its landing's speed");
  const double middle_at =
      std::min(fastest * duration, 0.95 * (2.0 * length - duration * arriving) / std::max(leaving - arriving, 1e-12));
  const double middle = (2.0 * length - middle_at * leaving - (duration - middle_at) * arriving) / duration;
  const std::array<double, 3> times = {0.0, middle_at, duration};
  const std::array<double, 3> speeds = {leaving, middle, arriving};
  auto distance = DistanceCurve::from_velocity(times, speeds);
  if (!distance) return "swing distance: " + distance.error();
  const std::array<double, 4> ankle_times = {0.0, neutral_ankle_at * duration, 0.6 * duration, duration};
  const std::array<double, 4> ankle_angles = {from.ankle_angle, 0.0, swing_dorsiflexion, to.ankle_angle};
  const std::array<double, 4> ankle_rates = {from.ankle_rate, swing_dorsiflexion / (0.6 - neutral_ankle_at) / duration,
                                             0.0, to.ankle_rate};
  auto ankle = keyed(ankle_times, ankle_angles, ankle_rates);
  if (!ankle) return "swing ankle: " + ankle.error();
  swing.path = std::move(path).value();
  swing.distance = std::move(distance).value();
  swing.ankle = std::move(ankle).value();
  swing.span = span;
  swing.lift = top;
  swing.duration = duration;
  return std::nullopt;
}

// The lift at which the swinging knee peaks at swing_knee_peak, by the secant method, over the
// first swing of `side`, and the fraction of the swing at which its ankle is fastest. Only the
// swing path changes with the lift: the hip along the swing is found once.
std::optional<std::string> Walk::fit_swing(int side, double& lift, double& fastest) {
  constexpr int intervals = 100;
  const ResolvedGait& gait = gait_;
  const double lift_off = side * gait.step_time + gait.stance_time;
  std::array<glm::dvec3, intervals + 1> hips{};
  for (int i = 0; i <= intervals; ++i) hips[i] = steady_hip(side, lift_off + gait.swing_time * i / intervals).hip;
  const double base = plant_of(side, side * gait.step_time + gait.cycle_time).ankle.y;
  const FootMotion& departure = strides_[side].toe_off;
  const FootMotion& arrival = strides_[side].strike;
  Swing& swing = strides_[side].swing;
  fastest = fastest_at;
  // The peak and the least flexion of the knee over the swing, from rest; the least short of the
  // strike, whose own flexion the stance sets.
  const auto flexions = [&](double lift) -> std::pair<double, double> {
    if (build_swing(swing, departure, base, arrival, gait.swing_time, lift, fastest)) return {0.0, 0.0};
    double peak = 0.0;
    double least = pi;
    for (int i = 0; i <= intervals; ++i) {
      const glm::dvec3 ankle = swing_ankle(swing, gait.swing_time * i / intervals, departure, arrival, base);
      const double flexion = flexion_at_reach(rig_->thigh[side], rig_->shank[side], glm::length(ankle - hips[i])) - rig_->rest_flexion[side];
      peak = std::max(peak, flexion);
      if (i < intervals * 95 / 100) least = std::min(least, flexion);
    }
    return {peak, least};
  };
  const double height = skeleton_->body_height();
  const double lowest = departure.ankle.y - base + 0.005 * height;
  const auto fit = [&]() {
    double low = std::max(lowest, 0.02 * height);
    double high = 0.12 * height;
    double miss_low = flexions(low).first - swing_knee_peak;
    double miss_high = flexions(high).first - swing_knee_peak;
    for (int i = 0; i < 30 && std::abs(miss_high) > 1e-6 && miss_high != miss_low; ++i) {
      const double next = std::clamp(high - miss_high * (high - low) / (miss_high - miss_low), lowest, 0.3 * height);
      low = high;
      miss_low = miss_high;
      high = next;
      miss_high = flexions(high).first - swing_knee_peak;
    }
    return high;
  };
  const auto stays_bent = [&](double lift) {
    return rig_->rest_flexion[side] + flexions(lift).second >= least_knee_flexion + swing_knee_margin;
  };
  lift = fit();
  for (double later : later_fastest_at) {
    if (stays_bent(lift)) break;
    fastest = later;
    lift = fit();
  }
  strides_[side].swing_straightens = !stays_bent(lift);
  return std::nullopt;
}

// The first swing of `side`, from its toe-off to its next strike.
std::optional<std::string> Walk::make_swing(int side, double lift, double fastest) {
  const ResolvedGait& gait = gait_;
  const double base = plant_of(side, side * gait.step_time + gait.cycle_time).ankle.y;
  return build_swing(strides_[side].swing, strides_[side].toe_off, base, strides_[side].strike, gait.swing_time, lift,
                     fastest);
}

// How far a gait change's step has come `since` seconds into it, from 0 to 1: Hermite weights that
// leave at this gait's pace and arrive at the next's.
double Walk::hand_over_progress(double since, const Walk& next) const {
  const double span = hand_over_duration_;
  const double u = std::clamp(since / span, 0.0, 1.0);
  const double h01 = u * u * (3.0 - 2.0 * u);
  const double h10 = u * (1.0 - u) * (1.0 - u);
  const double h11 = u * u * (u - 1.0);
  return h10 * span / gait_.step_time + h01 + h11 * span / next.gait_.step_time;
}

// The step of a gait change to `next`, `since` seconds into it.
Walk::Body Walk::hand_over_body(double since, const Walk& next) const {
  const double span = hand_over_duration_;
  const double u = std::clamp(since / span, 0.0, 1.0);
  const double h01 = u * u * (3.0 - 2.0 * u);
  const double h10 = u * (1.0 - u) * (1.0 - u);
  const double h11 = u * u * (u - 1.0);
  const double progress = hand_over_progress(since, next);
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
  body.arm_swing = blend(arm_swing_at(this_time), next.arm_swing_at(next_time));
  const glm::dvec3 hips = body.ground.point + body.ground.left * blend(lateral_at(this_time), next.lateral_at(next_time));
  body.pelvis = pelvis_turn(body.ground.heading, body.rotation, body.tilt);
  const glm::dquat& pelvis = body.pelvis;

  const int striking = hand_over_side_;
  const int other = 1 - striking;
  const double since_this = progress * gait_.step_time;
  const double since_next = progress * next.gait_.step_time;
  place_rolled(striking, plant_of(striking, hand_over_strike_),
               blend(strides_[striking].pitch->at(since_this).x, next.strides_[striking].pitch->at(since_next).x), body);
  const double knee = blend(strides_[striking].knee->at(since_this).x, next.strides_[striking].knee->at(since_next).x);
  double height = riding_height(striking, hips, pelvis, body.ankle[striking], knee);
  const bool swinging = progress > hand_over_toe_off_ && hand_over_swing_.path;
  const double since_lift = (progress - hand_over_toe_off_) / (1.0 - hand_over_toe_off_) * hand_over_duration_ *
                            (1.0 - hand_over_toe_off_);
  if (!swinging) {
    place_rolled(other, plant_of(other, hand_over_strike_ - gait_.step_time),
                 strides_[other].pitch->at(gait_.step_time + since_this).x, body);
  } else {
    place_swinging(other, hand_over_swing_, since_lift, hand_over_lift_off_, next.strike_at(other, next.steady_begin_),
                   next.plant_of(other, next.steady_begin_).ankle.y, body);
  }
  height = std::min(height, reaching_height(other, hips, pelvis, body.ankle[other], knee_reach(other, rig_->least_flexion)));
  body.hips = hips + up * height;
  if (swinging) pitch_swinging(other, hand_over_swing_, since_lift, hip_of(other, body.hips, pelvis), body.ground.forward, body);
  return body;
}

double Walk::changes_from() const {
  const Walk& last = last_gait();
  return last.steady_begin_ - last.steady_shift_;  // the time at which the last gait's steady walk begins
}

std::optional<double> Walk::stop_time() const {
  const Walk& last = last_gait();
  if (!last.ends_.stop_after) return std::nullopt;
  return last.stop_begin_ + last.stop_duration_;
}

std::size_t Walk::memory_bytes() const {
  const auto swing_bytes = [](const Swing& swing) {
    return memory_of(swing.path) + memory_of(swing.distance) + memory_of(swing.ankle);
  };
  std::size_t bytes = memory_of(ground_path_) + swing_bytes(start_swing_) + swing_bytes(stop_swing_) +
                      swing_bytes(hand_over_swing_);
  for (int side : {left, right}) {
    bytes += memory_of(strides_[side].knee) + memory_of(strides_[side].pitch) +
             swing_bytes(strides_[side].swing);
  }
  // Each gait's walk is made by make_shared: the object and the shared count, in one allocation.
  constexpr std::size_t shared_count_bytes = 2 * sizeof(long) + sizeof(void*);
  bytes += changed_.capacity() * sizeof(changed_[0]);
  for (const auto& gait : changed_) bytes += sizeof(Walk) + shared_count_bytes + gait->memory_bytes();
  return bytes;
}

// Steady time runs as if this gait's walk had always been under way, its left heel striking at 0.
double Walk::steady_time(double time) const { return time + steady_shift_; }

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
  // The turn about +Y by the heading, from the tangent's half-angle: cos h = t.y, sin h = t.x.
  const double half_cos = std::sqrt(std::max(0.0, 0.5 * (1.0 + tangent.y)));
  const double half_sin = std::copysign(std::sqrt(std::max(0.0, 0.5 * (1.0 - tangent.y))), tangent.x);
  ground.turn = glm::normalize(glm::dquat(half_cos, 0.0, half_sin, 0.0));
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

// The swing side's hip drops after the heel strike, most just after the other foot's toe-off (the
// end of double support), and is level again by mid-stance (OpenSim's normal gait: 4 degrees at 16%
// of the cycle, level from 36% to 50%). Positive tilts raise the left hip.
double Walk::pelvic_tilt_at(double time) const {
  const double steps = std::floor(time / gait_.step_time);
  const double into = (time - steps * gait_.step_time) / gait_.cycle_time;  // of the cycle, since the last strike
  const double deepest = gait_.double_support_time / gait_.cycle_time + 0.04;
  const double level = std::min(deepest + 0.2, 0.48);
  double drop = 0.0;
  if (into < deepest) {
    drop = 0.5 * (1.0 - std::cos(pi * into / deepest));
  } else if (into < level) {
    drop = 0.5 * (1.0 + std::cos(pi * (into - deepest) / (level - deepest)));
  }
  const bool left_leads = static_cast<long long>(steps) % 2 == 0;
  return (left_leads ? 1.0 : -1.0) * gait_.pelvic_tilt * drop;
}

// Each arm swings with the opposite leg: the left arm is back as the left heel strikes.
double Walk::arm_swing_at(double time) const { return gait_.arm_swing * std::cos(2.0 * pi * time / gait_.cycle_time); }

glm::dquat Walk::pelvis_turn(double heading, double rotation, double tilt) {
  return about_y(heading + rotation) * about_z(tilt);
}

glm::dvec3 Walk::hip_of(int side, const glm::dvec3& hips, const glm::dquat& pelvis) const {
  return hips + pelvis * rig_->hip_offset[side];
}

Walk::FootPhase Walk::foot_phase(int side, double time) const {
  const double first_strike = side * gait_.step_time;
  // A time a rounding error before a heel strike counts as the strike itself.
  const double cycles = std::floor((time - first_strike) / gait_.cycle_time + 1e-12);
  const double strike = first_strike + cycles * gait_.cycle_time;
  return {strike, std::max(0.0, time - strike)};
}

// The foot whose heel struck last: the left for the first step of each cycle, then the right.
int Walk::leading_side(double time) const {
  return foot_phase(left, time).since_strike < gait_.step_time ? left : right;
}

// The plant of the heel strike at steady time `strike`.
Walk::Plant Walk::plant_of(int side, double strike) const {
  const Ground ground = ground_at(gait_.velocity * strike + plant_lead_);
  const double ankle_height = skeleton_->rest_centres()[rig_->feet[side].ankle].y;
  return {ground.point + ground.left * foot_side_[side] + up * ankle_height, ground.turn};
}

// The ankle of `plant` rolled by `pitch` about its heel (toes up, pitch < 0) or its ball (heel up,
// pitch > 0), and its velocity when the pitch turns at `pitch_rate`.
glm::dvec3 Walk::rolled_ankle(int side, const Plant& plant, double pitch) const {
  return plant.ankle + plant.heading * rolled_offset(side, pitch);
}

// Where rolling by `pitch` moves the ankle, in the plant's frame.
glm::dvec3 Walk::rolled_offset(int side, double pitch) const {
  const glm::dvec3& pivot = pitch < 0.0 ? rig_->feet[side].heel : rig_->feet[side].ball;
  return pivot - about_x(pitch) * pivot;
}

glm::dvec3 Walk::rolled_velocity(int side, const Plant& plant, double pitch, double pitch_rate) const {
  const glm::dvec3& pivot = pitch < 0.0 ? rig_->feet[side].heel : rig_->feet[side].ball;
  return -(plant.heading * glm::cross(lateral_axis, about_x(pitch) * pivot)) * pitch_rate;
}

// Hip to ankle with the knee flexed by `flexion` from rest.
double Walk::knee_reach(int side, double flexion) const {
  return leg_reach(rig_->thigh[side], rig_->shank[side], rig_->rest_flexion[side] + std::max(flexion, 0.0));
}

// The hip midpoint's height at which hip `side` is `reach` from `ankle`, for hips at `hips` (height
// aside) turned by `pelvis`.
double Walk::reaching_height(int side, const glm::dvec3& hips, const glm::dquat& pelvis, const glm::dvec3& ankle,
                             double reach) const {
  const glm::dvec3 hip = hip_of(side, hips, pelvis);
  const double horizontal = std::hypot(hip.x - ankle.x, hip.z - ankle.z);
  return ankle.y + std::sqrt(std::max(0.0, reach * reach - horizontal * horizontal)) - (hip.y - hips.y);
}

// The pitch about its ball at which the foot of `plant` puts its ankle `reach` from `hip`: as far as
// the heel must rise for the leg to reach.
double Walk::pitch_to_reach(int side, const Plant& plant, const glm::dvec3& hip, double reach) const {
  // With w the ball from the ankle at rest, the ankle is ball - R(pitch) w, and
  // |hip - ankle|^2 = |d|^2 + |w|^2 + 2 d . R(pitch) w for d = hip - ball in the plant's frame:
  // a cos(pitch) + b sin(pitch) = c, the distance falling as the heel rises towards the hip.
  const glm::dvec3& w = rig_->feet[side].ball;
  const glm::dvec3 d = glm::conjugate(plant.heading) * (hip - (plant.ankle + plant.heading * w));
  const double a = d.y * w.y + d.z * w.z;
  const double b = d.z * w.y - d.y * w.z;
  const double c = 0.5 * (reach * reach - glm::dot(d, d) - glm::dot(w, w)) - d.x * w.x;
  return std::atan2(b, a) + std::acos(std::clamp(c / std::hypot(a, b), -1.0, 1.0));
}

// How far forward of its rest lean the shank leans, radians, for the knee of the leg from `hip` to
// `ankle` bent forward as the leg solver bends it (towards a pole far ahead).
double Walk::shank_lean(int side, const glm::dvec3& hip, const glm::dvec3& ankle, const glm::dvec3& forward) const {
  const glm::dvec3 leg = ankle - hip;
  const double length = glm::length(leg);
  const glm::dvec3 along = leg / length;
  const glm::dvec3 pole = glm::normalize(10.0 * forward + up);
  const glm::dvec3 bend = glm::normalize(pole - glm::dot(pole, along) * along);
  const double t = rig_->thigh[side];
  const double s = rig_->shank[side];
  const double at_hip = std::acos(std::clamp((t * t + length * length - s * s) / (2.0 * t * length), -1.0, 1.0));
  const glm::dvec3 knee = hip + t * (std::cos(at_hip) * along + std::sin(at_hip) * bend);
  const glm::dvec3 shank = knee - ankle;
  return std::atan2(glm::dot(shank, forward), glm::dot(shank, up)) - rig_->rest_lean[side];
}

// The pelvis height at steady `time` on the leg of `side`, its foot pitched by `pitch`, its knee on
// its stance curve.
double Walk::leading_height(int side, double time, double pitch) const {
  return leading_height(leading_leg(side, time), pitch);
}

Walk::LeadingLeg Walk::leading_leg(int side, double time) const {
  return leading_leg(side, time, plant_of(side, foot_phase(side, time).strike));
}

Walk::LeadingLeg Walk::leading_leg(int side, double time, const Plant& plant) const {
  const Ground ground = ground_at(gait_.velocity * time);
  return {side, ground.point + ground.left * lateral_at(time), ground.forward,
          pelvis_turn(ground.heading, pelvic_rotation_at(time), pelvic_tilt_at(time)), plant,
          strides_[side].knee->at(foot_phase(side, time).since_strike).x};
}

double Walk::leading_height(const LeadingLeg& leg, double pitch) const {
  return riding_height(leg.side, leg.hips, leg.pelvis, rolled_ankle(leg.side, leg.plant, pitch), leg.flexion);
}

// The hip midpoint's height on the leg of `side` reaching `ankle` with its knee flexed by `flexion`
// from rest, under the pelvis's ceiling: a smooth minimum of the two, so that beneath the ceiling
// the knee flexes more.
double Walk::riding_height(int side, const glm::dvec3& hips, const glm::dquat& pelvis, const glm::dvec3& ankle,
                           double flexion) const {
  const double height = reaching_height(side, hips, pelvis, ankle, knee_reach(side, flexion));
  const double softness = pelvis_softness * skeleton_->body_height();
  const double above = (height - pelvis_ceiling_) / softness;
  return above < -40.0 ? height : height - softness * std::log1p(std::exp(above));
}

// The hip of `side` at steady `time`, the pelvis riding on the leading leg.
Walk::SteadyHip Walk::steady_hip(int side, double time) const {
  const int lead = leading_side(time);
  const LeadingLeg leg = leading_leg(lead, time);
  const double height = leading_height(leg, strides_[lead].pitch->at(foot_phase(lead, time).since_strike).x);
  return {hip_of(side, leg.hips + up * height, leg.pelvis), leg.forward};
}

// Where and how the foot of `side` leaves the ground `at` seconds into a step that `body_at` poses,
// the foot's heading `heading`: for the swings of starts, stops and gait changes.
template <class BodyAt>
Walk::FootMotion Walk::lift_off(BodyAt body_at, int side, double at, const glm::dquat& heading) const {
  const auto angle_in = [&](const Body& body) {
    return shank_lean(side, hip_of(side, body.hips, body.pelvis), body.ankle[side], body.ground.forward) - body.pitch[side];
  };
  const double h = 1e-5 * gait_.step_time;
  const Body lifting = body_at(at);
  FootMotion motion;
  motion.ankle = lifting.ankle[side];
  motion.velocity = rate_before([&](double since) { return body_at(since).ankle[side]; }, at, h, motion.ankle);
  motion.heading = heading;
  motion.pitch = lifting.pitch[side];
  motion.ankle_angle = angle_in(lifting);
  motion.ankle_rate = rate_before([&](double since) { return angle_in(body_at(since)); }, at, h, motion.ankle_angle);
  return motion;
}

// The heel strike of `side` at steady time `strike`: the first cycle's, moved to its plant.
Walk::FootMotion Walk::strike_at(int side, double strike) const {
  return strike_on(side, plant_of(side, strike));
}

Walk::FootMotion Walk::strike_on(int side, const Plant& plant) const {
  FootMotion motion = strides_[side].strike;
  motion.ankle = plant.ankle + plant.heading * strides_[side].strike_offset;
  motion.heading = plant.heading;
  return motion;
}

// A steady stance foot at `time` and how it moves: where the swings leave and arrive.
Walk::FootMotion Walk::stance_motion(int side, double time) const {
  const FootPhase phase = foot_phase(side, time);
  const Plant plant = plant_of(side, phase.strike);
  const double pitch = strides_[side].pitch->at(phase.since_strike).x;
  const bool ending = phase.since_strike > 0.5 * gait_.cycle_time;  // a toe-off: the rates from before it
  const double pitch_rate = strides_[side].pitch->derivative(phase.since_strike - (ending ? 1e-9 * gait_.cycle_time : 0.0)).x;
  const auto ankle_angle = [&](double at) {
    const FootPhase then = foot_phase(side, at);
    const Plant on = then.strike == phase.strike ? plant : plant_of(side, then.strike);
    const double rolled = strides_[side].pitch->at(then.since_strike).x;
    const SteadyHip hip = steady_hip(side, at);
    const glm::dvec3 ankle = rolled_ankle(side, on, rolled);
    // At toe-off the ankle where the trailing leg reaches it (steady_body).
    return shank_lean(side, hip.hip, ending ? within_reach(side, hip.hip, ankle) : ankle, hip.forward) - rolled;
  };
  FootMotion motion;
  motion.ankle = rolled_ankle(side, plant, pitch);
  motion.velocity = rolled_velocity(side, plant, pitch, pitch_rate);
  motion.heading = plant.heading;
  motion.pitch = pitch;
  motion.ankle_angle = ankle_angle(time);
  const double h = 1e-5 * gait_.step_time;
  motion.ankle_rate = ending ? rate_before(ankle_angle, time, h, motion.ankle_angle)
                             : rate_after(ankle_angle, time, h, motion.ankle_angle);
  return motion;
}

// The swing's ankle `since_lift` seconds after the foot left `from`, landing as `to` on ground whose
// flat ankle height is `base`: the profile stretched over this step's span.
glm::dvec3 Walk::swing_ankle(const Swing& swing, double since_lift, const FootMotion& from, const FootMotion& to,
                             double base) const {
  const double travelled = swing.distance->distance(since_lift);
  const CurvePoint<2> along = swing.path->at_length(std::min(travelled, swing.path->length()));
  glm::dvec3 horizontal = (to.ankle - from.ankle) * (along.x / swing.span);
  horizontal.y = 0.0;
  glm::dvec3 ankle = from.ankle + horizontal;
  ankle.y = base + along.y;
  return ankle;
}

// `ankle`, pulled towards `hip` where the leg would otherwise straighten past the least flexion: a
// smooth maximum of the knee's flexion and that least, so that a swinging leg keeps its knee's
// plane (a straight leg has none), and a trailing leg short of its foot (the header's comment) meets
// its swing with the same knee. Bent well beyond the least it changes nothing.
glm::dvec3 Walk::within_reach(int side, const glm::dvec3& hip, const glm::dvec3& ankle) const {
  const glm::dvec3 leg = ankle - hip;
  const double length = glm::length(leg);
  if (length < rig_->straightening_reach[side]) return ankle;  // bent well beyond the least
  const double flexion = flexion_at_reach(rig_->thigh[side], rig_->shank[side], length) - rig_->rest_flexion[side];
  const double kept =
      rig_->least_flexion + within_reach_softness * std::log1p(std::exp((flexion - rig_->least_flexion) / within_reach_softness));
  return hip + leg * (knee_reach(side, kept) / length);
}

// A foot on the ground: `plant` rolled by `pitch`.
void Walk::place_rolled(int side, const Plant& plant, double pitch, Body& body) const {
  const glm::dquat roll = about_x(pitch);
  const glm::dvec3& pivot = pitch < 0.0 ? rig_->feet[side].heel : rig_->feet[side].ball;
  body.ankle[side] = plant.ankle + plant.heading * (pivot - roll * pivot);
  body.pitch[side] = pitch;
  body.foot[side] = plant.heading * roll;
  body.contacts[side] = contact_of(pitch);
}

// A swinging foot's ankle, turning from its lift-off's heading to its landing's; its pitch follows
// once the hip is known (pitch_swinging).
void Walk::place_swinging(int side, const Swing& swing, double since_lift, const FootMotion& from, const FootMotion& to,
                          double base, Body& body) const {
  body.ankle[side] = swing_ankle(swing, since_lift, from, to, base);
  body.contacts[side] = {};
  const double fraction = std::clamp(since_lift / swing.duration, 0.0, 1.0);
  body.foot[side] = glm::slerp(from.heading, to.heading, smoothstep(fraction));
}

// `pitch`, or the nearest pitch that keeps the heel and the ball of a foot whose ankle is at
// `height` on or above the ground.
double Walk::clear_of_ground(int side, double height, double pitch) const {
  for (const SolePoint& point : rig_->sole_points[side]) {
    // The point's height above the ankle is p.y cos(pitch) - p.z sin(pitch) = r cos(pitch + phase):
    // it must be no lower than at rest above the ground, which rules out a band of pitch + phase
    // about pi (the point at its lowest, under the ankle).
    const double lowest = point.rest_height - height;
    if (lowest >= point.radius || lowest <= -point.radius) continue;  // no pitch, or every pitch, clears
    const double reach = std::acos(lowest / point.radius);
    const double turn = pitch + point.phase - 2.0 * pi * std::floor((pitch + point.phase) / (2.0 * pi));  // in [0, 2 pi)
    if (turn <= reach || turn >= 2.0 * pi - reach) continue;
    pitch += (turn - reach < 2.0 * pi - reach - turn ? reach : 2.0 * pi - reach) - turn;
  }
  return pitch;
}

// The swinging foot's pitch: the shank's lean less the swing's ankle dorsiflexion, plus
// `correction`.
void Walk::pitch_swinging(int side, const Swing& swing, double since_lift, const glm::dvec3& hip, const glm::dvec3& forward,
                          Body& body, double correction) const {
  const double since = std::clamp(since_lift, 0.0, swing.duration);
  double pitch = shank_lean(side, hip, body.ankle[side], forward) - swing.ankle->at(since).x + correction;
  // A foot that leaves or lands flat and at rest (from or to standing) stays flat until clear.
  const double into = since / swing.duration;
  if (swing.leaves_flat) pitch *= smoothstep(into / flat_ends);
  if (swing.lands_flat) pitch *= smoothstep((1.0 - into) / flat_ends);
  pitch = clear_of_ground(side, body.ankle[side].y, pitch);
  body.pitch[side] = pitch;
  body.foot[side] = body.foot[side] * about_x(pitch);
}

Walk::Body Walk::steady_body(double time) const {
  Body body;
  body.ground = ground_at(gait_.velocity * time);
  body.rotation = pelvic_rotation_at(time);
  body.tilt = pelvic_tilt_at(time);
  body.arm_swing = arm_swing_at(time);
  const glm::dvec3 hips = body.ground.point + body.ground.left * lateral_at(time);
  body.pelvis = pelvis_turn(body.ground.heading, body.rotation, body.tilt);
  const glm::dquat& pelvis = body.pelvis;
  const int lead = leading_side(time);
  const int trail = 1 - lead;

  const FootPhase leading = foot_phase(lead, time);
  place_rolled(lead, plant_of(lead, leading.strike), strides_[lead].pitch->at(leading.since_strike).x, body);
  double height = riding_height(lead, hips, pelvis, body.ankle[lead], strides_[lead].knee->at(leading.since_strike).x);
  const double heel_off = strides_[lead].heel_off;
  if (ground_path_ && leading.since_strike > heel_off) {
    // On a curving path the heel's rise, fitted on the straight first cycle, leaves the pelvis a
    // little off the height the other leg takes over at: the difference is eased in.
    const double strike = leading.strike + gait_.step_time;
    const double miss = leading_height(trail, strike, -strike_pitch_) - leading_height(lead, strike, strides_[lead].pitch->at(gait_.step_time).x);
    height += miss * smoothstep((leading.since_strike - heel_off) / (gait_.step_time - heel_off));
  }
  body.hips = hips + up * height;

  const FootPhase trailing = foot_phase(trail, time);
  if (trailing.since_strike <= gait_.stance_time) {
    place_rolled(trail, plant_of(trail, trailing.strike), strides_[trail].pitch->at(trailing.since_strike).x, body);
    // As in the swing that follows: a trailing leg too short for its foot (a forefoot short for the
    // step) keeps its knee's least flexion, so that the knee is continuous through toe-off.
    body.ankle[trail] = within_reach(trail, hip_of(trail, body.hips, pelvis), body.ankle[trail]);
  } else {
    const Stride& stride = strides_[trail];
    const Plant lifted = plant_of(trail, trailing.strike);
    const Plant landing = plant_of(trail, trailing.strike + gait_.cycle_time);
    FootMotion from = stride.toe_off;
    from.ankle = lifted.ankle + lifted.heading * stride.lift_offset;
    from.heading = lifted.heading;
    const FootMotion to = strike_on(trail, landing);
    const double since_lift = trailing.since_strike - gait_.stance_time;
    place_swinging(trail, stride.swing, since_lift, from, to, landing.ankle.y, body);
    const glm::dvec3 hip = hip_of(trail, body.hips, pelvis);
    body.ankle[trail] = within_reach(trail, hip, body.ankle[trail]);
    double miss = 0.0;
    if (ground_path_) {
      // On a curving path the shank leans at lift-off and landing otherwise than on the first
      // cycle's straight start: the pitch is eased into both ends.
      const double lift_time = trailing.strike + gait_.stance_time;
      const double land_time = trailing.strike + gait_.cycle_time;
      const SteadyHip lifting_hip = steady_hip(trail, lift_time);
      const double lifting = shank_lean(trail, lifting_hip.hip, within_reach(trail, lifting_hip.hip, from.ankle),
                                        lifting_hip.forward);
      const SteadyHip landing_hip = steady_hip(trail, land_time);
      const double landing_lean = shank_lean(trail, landing_hip.hip, to.ankle, landing_hip.forward);
      const double arrival = smoothstep(since_lift / stride.swing.duration);
      miss = (1.0 - arrival) * (from.ankle_angle - (lifting - from.pitch)) + arrival * (to.ankle_angle - (landing_lean - to.pitch));
    }
    pitch_swinging(trail, stride.swing, since_lift, hip, body.ground.forward, body, miss);
  }
  return body;
}

// The first step: the hips speed up from rest, the determinants grow from nothing, the right foot
// swings from standing to its first heel strike; the left foot is already where the walk has it, its
// heel rising towards the strike as in the walk.
Walk::Body Walk::start_body(double time) const {
  const ResolvedGait& gait = gait_;
  const double progress = std::clamp(time / start_duration_, 0.0, 1.0);
  const double steady = steady_time(start_duration_ * progress);
  const double weight = smoothstep(progress);
  Body body;
  body.ground = ground_at(distance_offset_ + start_travel_ * progress * progress);
  body.rotation = weight * pelvic_rotation_at(steady);
  body.tilt = weight * pelvic_tilt_at(steady);
  body.arm_swing = weight * arm_swing_at(steady);
  const glm::dvec3 hips = body.ground.point + body.ground.left * (weight * lateral_at(steady));
  body.pelvis = pelvis_turn(body.ground.heading, body.rotation, body.tilt);
  const glm::dquat& pelvis = body.pelvis;

  const double since = foot_flat_ + progress * (gait.step_time - foot_flat_);  // along the left stance
  place_rolled(left, plant_of(left, 0.0), strides_[left].pitch->at(since).x, body);
  const double knee = terminal_knee + weight * (strides_[left].knee->at(since).x - terminal_knee);
  double height = riding_height(left, hips, pelvis, body.ankle[left], knee);
  if (start_swing_.path) {
    place_swinging(right, start_swing_, start_duration_ * progress, start_stand_, strike_at(right, gait.step_time),
                   start_stand_.ankle.y, body);
    height = std::min(height, reaching_height(right, hips, pelvis, body.ankle[right], knee_reach(right, rig_->least_flexion)));
  } else {  // planning the start: standing
    place_rolled(right, Plant{start_stand_.ankle, plant_of(left, 0.0).heading}, 0.0, body);
  }
  body.hips = hips + up * height;
  if (start_swing_.path) {
    pitch_swinging(right, start_swing_, start_duration_ * progress, hip_of(right, body.hips, pelvis), body.ground.forward,
                   body);
    if (glm::length(body.ankle[right] - start_stand_.ankle) < 1e-9 * skeleton_->body_height()) body.contacts[right] = {true, true};
  }
  return body;
}

// The last step: the stopping foot rolls flat and stays, the other swings to beside it after its
// toe-off, the hips slow to rest above the feet, the determinants fade away.
Walk::Body Walk::stop_body(double since_stop) const {
  const ResolvedGait& gait = gait_;
  const double elapsed = std::clamp(since_stop, 0.0, stop_duration_);
  const double progress = elapsed / stop_duration_;
  const double weight = smoothstep(progress);
  const double steady = stop_strike_ + elapsed;
  Body body;
  const double travelled = gait.velocity * (elapsed - 0.5 * elapsed * elapsed / stop_duration_);
  body.ground = ground_at(gait.velocity * stop_strike_ + travelled);
  body.rotation = (1.0 - weight) * pelvic_rotation_at(steady);
  body.tilt = (1.0 - weight) * pelvic_tilt_at(steady);
  body.arm_swing = (1.0 - weight) * arm_swing_at(steady);
  const glm::dvec3 hips = body.ground.point + body.ground.left * ((1.0 - weight) * lateral_at(steady));
  body.pelvis = pelvis_turn(body.ground.heading, body.rotation, body.tilt);
  const glm::dquat& pelvis = body.pelvis;

  const int stopping = stop_side_;
  const int other = 1 - stopping;
  place_rolled(stopping, plant_of(stopping, stop_strike_), strides_[stopping].pitch->at(std::min(elapsed, foot_flat_)).x,
               body);
  const double walking_knee = strides_[stopping].knee->at(std::min(elapsed, gait.step_time)).x;
  const double knee = walking_knee + weight * (terminal_knee - walking_knee);
  double height = riding_height(stopping, hips, pelvis, body.ankle[stopping], knee);
  const bool swinging = elapsed > gait.double_support_time && stop_swing_.path;
  const double since_lift = elapsed - gait.double_support_time;
  if (!swinging) {
    place_rolled(other, plant_of(other, stop_strike_ - gait.step_time),
                 strides_[other].pitch->at(gait.step_time + std::min(elapsed, gait.double_support_time)).x, body);
  } else {
    place_swinging(other, stop_swing_, since_lift, stop_lift_off_, stop_beside_, stop_beside_.ankle.y, body);
  }
  height = std::min(height, reaching_height(other, hips, pelvis, body.ankle[other], knee_reach(other, rig_->least_flexion)));
  body.hips = hips + up * height;
  if (swinging) {
    pitch_swinging(other, stop_swing_, since_lift, hip_of(other, body.hips, pelvis), body.ground.forward, body);
    if (glm::length(body.ankle[other] - stop_beside_.ankle) < 1e-9 * skeleton_->body_height()) body.contacts[other] = {true, true};
  }
  return body;
}

void Walk::sample(double time, Pose& pose, FootContacts& contacts) const {
  // Gait k (0 this walk's, k the walk of change k) walks until its hand-over to gait k + 1 ends:
  // the first gait whose hand-over has not ended by `time`, or the last.
  const auto gait = [this](std::size_t k) -> const Walk& { return k == 0 ? *this : *changed_[k - 1]; };
  std::size_t low = 0;
  std::size_t high = changed_.size();
  while (low < high) {
    const std::size_t middle = low + (high - low) / 2;
    const Walk& candidate = gait(middle);
    if (time >= candidate.hand_over_begin_ + candidate.hand_over_duration_) {
      low = middle + 1;
    } else {
      high = middle;
    }
  }
  const Walk& walking = gait(low);
  const bool handing_over = low < changed_.size() && time >= walking.hand_over_begin_;
  const Body body = handing_over ? walking.hand_over_body(time - walking.hand_over_begin_, *changed_[low])
                                 : walking.gait_body(time);
  walking.pose_body(body, pose);
  contacts = body.contacts;
}

// The body at `time` in this gait's own walk: its start from standing, its steady walk or its stop.
Walk::Body Walk::gait_body(double time) const {
  if (ends_.from_standing && time < start_duration_) return start_body(time);
  if (ends_.stop_after && time >= stop_begin_) return stop_body(time - stop_begin_);
  return steady_body(steady_time(time));
}

void Walk::sample(double time, Pose& pose) const {
  FootContacts contacts;
  sample(time, pose, contacts);
}

void Walk::pose_body(const Body& body, Pose& pose) const {
  std::fill(pose.local_rotations.begin(), pose.local_rotations.end(), glm::dquat(1.0, 0.0, 0.0, 0.0));
  const Skeleton& skeleton = *skeleton_;
  const glm::dquat& pelvis = body.pelvis;
  pose.root_translation = body.hips + pelvis * rig_->hips_to_root - skeleton.rest_centres()[rig_->root];
  pose.local_rotations[rig_->root] = pelvis;

  // The spine turns back what the pelvis turns, so the chest faces the way of travel.
  const glm::dquat counter = about_y(-0.5 * body.rotation) * about_z(-0.5 * body.tilt);
  for (int vertebra : rig_->spine) {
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
    rig_->legs[side]->solve(goal, options, pose);
  }

  const glm::dquat swing = about_x(body.arm_swing);  // the left arm's; the right swings the other way
  for (int side : {left, right}) {
    if (rig_->shoulder[side] < 0) continue;
    pose.local_rotations[rig_->shoulder[side]] = (side == left ? swing : glm::conjugate(swing)) * rig_->arm_hang[side];
    pose.local_rotations[rig_->elbow[side]] = rig_->elbow_bend[side];
  }
}

}  // namespace strider::motion
