#include "strider/motion/limb_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>

#include "strider/motion/hanim_names.h"

namespace strider::motion {
namespace {

using detail::Direction;
using detail::RotationFamily;

constexpr double pi = std::numbers::pi;
const glm::dquat identity_rotation(1.0, 0.0, 0.0, 0.0);

bool is_finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool is_finite(const glm::dquat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

// Rot(axis, angle) * after, as a family in the angle (Rodrigues' formula):
// cos * (I - a a^T) after + sin * [a]x after + a a^T after.
RotationFamily turned_about(const glm::dvec3& axis, const glm::dmat3& after) {
  RotationFamily family;
  for (int column = 0; column < 3; ++column) {
    family.constant[column] = axis * glm::dot(axis, after[column]);
    family.cos_part[column] = after[column] - family.constant[column];
    family.sin_part[column] = glm::cross(axis, after[column]);
  }
  return family;
}

// Rot(axis, angle) * after at one angle.
glm::dmat3 turned_about(const glm::dvec3& axis, const Direction& angle, const glm::dmat3& after) {
  glm::dmat3 turned;
  for (int column = 0; column < 3; ++column) {
    const glm::dvec3 along = axis * glm::dot(axis, after[column]);
    turned[column] = (after[column] - along) * angle.c + glm::cross(axis, after[column]) * angle.s + along;
  }
  return turned;
}

// before * Rot(axis, angle)^T * target: the end joint's rotation as the swivel turns the root.
RotationFamily end_rotation_family(const glm::dvec3& axis, const glm::dmat3& before, const glm::dmat3& target) {
  const RotationFamily turned = turned_about(axis, target);  // Rot(axis, angle) * target
  // Rot^T = cos (I - a a^T) - sin [a]x + a a^T: only the sine part changes sign.
  return {before * turned.cos_part, -(before * turned.sin_part), before * turned.constant};
}

glm::dquat hinge_rotation(const glm::dvec3& axis, const Direction& angle) {
  // Half-angle formulas; sin(a/2) = sin(a) / (2 cos(a/2)) is one square root fewer, but not near a = pi.
  const double half_cos = std::sqrt(std::max(0.0, 0.5 * (1.0 + angle.c)));
  const double half_sin = angle.c > -0.5 ? 0.5 * angle.s / half_cos
                                         : std::copysign(std::sqrt(std::max(0.0, 0.5 * (1.0 - angle.c))), angle.s);
  return {half_cos, axis.x * half_sin, axis.y * half_sin, axis.z * half_sin};
}

// The smallest rotation taking unit vector `from` to unit vector `to`.
glm::dquat shortest_arc(const glm::dvec3& from, const glm::dvec3& to) {
  const double dot = glm::dot(from, to);
  if (dot < -1.0 + 1e-15) {
    glm::dvec3 axis = glm::cross(from, glm::dvec3(1.0, 0.0, 0.0));
    if (glm::length(axis) < 1e-6) axis = glm::cross(from, glm::dvec3(0.0, 1.0, 0.0));
    axis = glm::normalize(axis);
    return {0.0, axis.x, axis.y, axis.z};
  }
  const glm::dvec3 axis = glm::cross(from, to);
  return glm::normalize(glm::dquat(1.0 + dot, axis.x, axis.y, axis.z));
}

double angle_between(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat difference = glm::conjugate(a) * b;
  const double half_sine = glm::length(glm::dvec3(difference.x, difference.y, difference.z));
  // A met goal leaves a residual of rounding size: the series is exact there and spares an atan2.
  if (half_sine < 1e-4) return 2.0 * half_sine * (1.0 + half_sine * half_sine / 6.0);
  return 2.0 * std::atan2(half_sine, std::abs(difference.w));
}

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// The nearest angle to `angle` within [lower, upper], modulo 2*pi.
double clamp_angle(double angle, const AngleRange& range) {
  const double lifted = range.lower + std::fmod(std::fmod(angle - range.lower, 2 * pi) + 2 * pi, 2 * pi);
  if (lifted <= range.upper) return lifted;
  return lifted - range.upper < range.lower + 2 * pi - lifted ? range.upper : range.lower;
}

glm::dquat clamp_to_limits(const JointLimits& limits, const glm::dquat& rotation) {
  if (within_limits(limits, rotation)) return rotation;
  glm::dvec3 euler = euler_from_rotation(rotation);
  for (int axis = 0; axis < 3; ++axis) {
    if (const auto& range = limits.per_axis[axis]) euler[axis] = clamp_angle(euler[axis], *range);
  }
  return rotation_from_euler(euler);
}

// `v` less its part along unit `axis`, normalised; nothing when `v` lies along the axis.
std::optional<glm::dvec3> perpendicular_part(const glm::dvec3& v, const glm::dvec3& axis) {
  const glm::dvec3 part = v - glm::dot(v, axis) * axis;
  const double squared = glm::dot(part, part);
  if (squared <= 1e-18 * glm::dot(v, v)) return std::nullopt;
  return part * (1.0 / std::sqrt(squared));
}

// Any unit vector perpendicular to unit `axis`.
glm::dvec3 any_perpendicular(const glm::dvec3& axis) {
  const glm::dvec3 other = std::abs(axis.x) < 0.9 ? glm::dvec3(1.0, 0.0, 0.0) : glm::dvec3(0.0, 1.0, 0.0);
  return glm::normalize(glm::cross(axis, other));
}

double wrapped_angle(double angle) {  // to (-pi, pi]
  if (angle > -pi && angle <= pi) return angle;
  const double wrapped = std::remainder(angle, 2 * pi);
  return wrapped <= -pi ? wrapped + 2 * pi : wrapped;
}

Direction rotate(const Direction& phase, double c, double s) {
  return {c * phase.c - s * phase.s, c * phase.s + s * phase.c};
}

double dot(const Direction& a, const Direction& b) { return a.c * b.c + a.s * b.s; }

Direction normalised(double c, double s) {
  const double length = std::sqrt(c * c + s * s);
  return length > 1e-300 ? Direction{c / length, s / length} : Direction{};
}

std::string quoted(std::string_view text) { return std::string("\"").append(text).append("\""); }

std::string joint_error(const Skeleton& skeleton, std::string_view name) {
  return "no joint " + quoted(name) + " in humanoid " + quoted(skeleton.name());
}

bool options_valid(const LimbOptions& options) {
  return std::isfinite(options.swivel.angle) && is_finite(options.swivel.pole) && std::isfinite(options.soften) &&
         options.soften >= 0.0 && options.weight >= 0.0 && options.weight <= 1.0 && std::isfinite(options.tolerance) &&
         options.tolerance > 0.0;
}

bool goal_valid(const LimbGoal& goal) {
  if (!is_finite(goal.position)) return false;
  switch (goal.kind) {
    case GoalKind::position: return true;
    case GoalKind::pose: return is_finite(goal.orientation) && std::abs(glm::length(goal.orientation) - 1.0) <= 1e-6;
    case GoalKind::aim:
      return is_finite(goal.aim_axis) && glm::length(goal.aim_axis) > 1e-12 && is_finite(goal.aim_target) &&
             glm::length(goal.aim_target - goal.position) > 1e-12;
  }
  return false;
}

// Automatic: the middle of the longest feasible arc; `found` whether there is one.
Direction middle_of_longest_arc(const detail::ConstraintSet& constraints, bool& found) {
  const detail::ArcSet arcs =
      constraints.empty() ? detail::ArcSet{{detail::Arc{{}, {}, true}}, 1} : detail::feasible_arcs(constraints);
  found = arcs.count > 0;
  if (!found || arcs.arcs[0].full) return {};
  const detail::Arc* longest = &arcs.arcs[0];
  for (std::size_t i = 1; i < arcs.count; ++i) {
    if (detail::arc_length(arcs.arcs[i]) > detail::arc_length(*longest)) longest = &arcs.arcs[i];
  }
  return detail::direction_of(detail::angle_of(longest->start) + 0.5 * detail::arc_length(*longest));
}

}  // namespace

// The hinge angles that reach a distance, preferred first: the two exact ones within limits, or the
// one whose reach is nearest.
struct LimbChain::HingeChoices {
  std::array<Direction, 2> angles{};
  std::array<double, 2> radians{};  // the same angles, in (-pi, pi]
  std::array<double, 2> sides{};    // the side of full extension each is on: flexion_side_ or its opposite
  std::size_t count = 0;
  bool within_limits = true;
};

// The limb root's parent frame in world, and the root's centre in that frame.
struct LimbChain::ParentFrame {
  glm::dvec3 position{0.0};
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 root_position{0.0};
};

// The in-limit pose whose end is nearest a goal (limb root's parent frame).
struct LimbChain::Reach {
  glm::dmat3 root{1.0};
  Direction hinge;
  double hinge_radians = 0.0;
  double distance = std::numeric_limits<double>::infinity();
};

// A goal seen from the limb root's parent frame. Every field is set by target_of: the struct is
// made on every solve, and default values would cost a block fill.
struct LimbChain::Target {
  GoalKind kind;
  glm::dvec3 root_position;  // the root's centre
  glm::dvec3 position;
  glm::dvec3 axis;           // unit, from the root to the goal
  double distance;           // to the goal, softened
  glm::dvec3 pole;           // pole swivels
  glm::dvec3 aim_target;     // aim goals
  glm::dvec3 aim_axis;       // aim goals: unit, in the end's frame
  glm::dquat end_now;        // aim goals: the input pose's end frame
  glm::dquat end_goal;       // pose and aim goals: the end frame wanted
};

// Where a solve puts the limb, before its end is turned.
struct LimbChain::Placement {
  glm::dmat3 root{1.0};
  glm::dquat middle{1.0, 0.0, 0.0, 0.0};
  Direction hinge;
  double hinge_radians = 0.0;
  Direction wanted_swivel;
  Direction swivel;
  bool found = false;      // a swivel at a hinge angle that reaches the goal's distance meets the limits
  bool as_wanted = false;  // that swivel is the one asked for
  bool nearest = false;    // none did: the in-limit pose nearest the goal
  detail::ConstraintSet constraints;  // the limits along the swivel, where built
};

// Everything about a solve that depends on the hinge angle but not yet on the swivel.
struct LimbChain::SwivelSetup {
  glm::dquat middle_rotation{1.0, 0.0, 0.0, 0.0};
  glm::dmat3 swivel_zero{1.0};  // the root rotation at swivel 0
  glm::dvec3 frame_y{0.0};      // with the goal axis, the plane swivel angles are measured in
  glm::dvec3 end_direction{0.0};  // unit, root to end with the root unturned: the limb frame's x
  RotationFamily root_family;
  RotationFamily end_family;    // pose and aim goals on a limited end: the end rotation that meets the goal
};

Result<LimbChain, std::string> LimbChain::build(SharedSkeleton skeleton, Limb limb) {
  if (!skeleton) return std::string("no skeleton");
  const bool left = limb == Limb::left_arm || limb == Limb::left_leg;
  const std::string side = left ? "l_" : "r_";
  const bool arm = limb == Limb::left_arm || limb == Limb::right_arm;
  // The skeleton's spelling of an H-Anim 1.1 name (hanim_names.h), or the name itself where it has none.
  const auto spelt = [&skeleton](const std::string& name) {
    const auto joint = find_hanim_joint(*skeleton, name);
    return joint ? skeleton->joint_names()[static_cast<std::size_t>(*joint)] : name;
  };
  const std::string root = spelt(side + (arm ? "shoulder" : "hip"));
  const std::string middle = spelt(side + (arm ? "elbow" : "knee"));
  const std::string end = spelt(side + (arm ? "wrist" : "ankle"));
  return build(std::move(skeleton), root, middle, end);
}

Result<LimbChain, std::string> LimbChain::build(SharedSkeleton skeleton, std::string_view root,
                                                std::string_view middle, std::string_view end) {
  if (!skeleton) return std::string("no skeleton");
  const Skeleton& s = *skeleton;
  const auto root_index = s.find_joint(root);
  const auto middle_index = s.find_joint(middle);
  const auto end_index = s.find_joint(end);
  if (!root_index) return joint_error(s, root);
  if (!middle_index) return joint_error(s, middle);
  if (!end_index) return joint_error(s, end);
  if (s.parents()[*middle_index] != *root_index) {
    return quoted(middle) + " is not a child of " + quoted(root);
  }
  if (s.parents()[*end_index] != *middle_index) {
    return quoted(end) + " is not a child of " + quoted(middle);
  }
  LimbChain chain;
  chain.root_ = *root_index;
  chain.middle_ = *middle_index;
  chain.end_ = *end_index;
  chain.root_offset_ = s.rest_offsets()[chain.root_];
  chain.upper_ = s.rest_offsets()[chain.middle_];
  chain.lower_ = s.rest_offsets()[chain.end_];
  const double upper_length = glm::length(chain.upper_);
  const double lower_length = glm::length(chain.lower_);
  if (upper_length < 1e-12 || lower_length < 1e-12) {
    return "the limb " + std::string(root) + " - " + std::string(middle) + " - " + std::string(end) +
           " has a segment of zero length";
  }
  chain.reach_ = upper_length + lower_length;

  // The hinge axis (the header's comment): the rest bend's where the limb bends at rest, else its one
  // limited axis, else across the limb and the humanoid's forward axis, so that a knee flexes back
  // and any other middle joint forward.
  const glm::dvec3 bend = glm::cross(chain.upper_, chain.lower_);
  const JointLimits& middle_limits = s.limits()[chain.middle_];
  const int limited = middle_limits.per_axis[0].has_value() + middle_limits.per_axis[1].has_value() +
                      middle_limits.per_axis[2].has_value();
  const bool bent_at_rest = angle_between(chain.upper_, chain.lower_) >= straight_rest_bend;
  if (bent_at_rest) {
    chain.hinge_axis_ = glm::normalize(bend);
  } else if (limited == 1) {
    for (int axis = 0; axis < 3; ++axis) chain.hinge_axis_[axis] = middle_limits.per_axis[axis] ? 1.0 : 0.0;
  } else {
    const bool knee = find_hanim_joint(s, "l_knee") == middle_index || find_hanim_joint(s, "r_knee") == middle_index;
    const glm::dvec3 flexing(0.0, 0.0, knee ? -1.0 : 1.0);  // where flexion takes the lower segment
    const glm::dvec3 across = glm::cross(glm::normalize(chain.upper_ + chain.lower_), flexing);
    chain.hinge_axis_ = glm::length(across) > 1e-6 ? glm::normalize(across) : glm::dvec3(knee ? 1.0 : -1.0, 0.0, 0.0);
  }
  const glm::dvec3& n = chain.hinge_axis_;
  const glm::dvec3 lower_along = glm::dot(n, chain.lower_) * n;
  chain.distance_a_ = glm::dot(chain.upper_, chain.upper_) + glm::dot(chain.lower_, chain.lower_) +
                      2.0 * glm::dot(chain.upper_, lower_along);
  chain.distance_b_ = 2.0 * glm::dot(chain.upper_, chain.lower_ - lower_along);
  chain.distance_c_ = 2.0 * glm::dot(chain.upper_, glm::cross(n, chain.lower_));
  // The two hinge solutions lie either side of the fully extended angle: a limb bent at rest flexes to
  // the side rest (angle 0) is on, a straight one by positive turns.
  chain.flexion_side_ = bent_at_rest && chain.distance_c_ > 0.0 ? -1.0 : 1.0;

  chain.hinge_constraints_.add(detail::LimitBounds::of(middle_limits), turned_about(n, glm::dmat3(1.0)));
  chain.root_bounds_ = detail::LimitBounds::of(s.limits()[chain.root_]);
  chain.end_bounds_ = detail::LimitBounds::of(s.limits()[chain.end_]);
  chain.hinge_arcs_ = detail::feasible_arcs(chain.hinge_constraints_);
  chain.root_box_ = detail::EulerBox::of(s.limits()[chain.root_]);
  chain.end_box_ = detail::EulerBox::of(s.limits()[chain.end_]);
  chain.end_circle_ = detail::EndCircle::of(chain.upper_, chain.lower_, n, chain.hinge_arcs_);
  const auto distance_at = [&chain](const Direction& d) {
    return std::sqrt(std::max(0.0, chain.distance_a_ + chain.distance_b_ * d.c + chain.distance_c_ * d.s));
  };
  chain.distance_amplitude_ = std::sqrt(chain.distance_b_ * chain.distance_b_ + chain.distance_c_ * chain.distance_c_);
  chain.longest_hinge_ = normalised(chain.distance_b_, chain.distance_c_);
  chain.longest_hinge_angle_ = detail::angle_of(chain.longest_hinge_);
  const Direction& longest = chain.longest_hinge_;
  {  // The side of the root-to-end line the middle joint flexes to, from a quarter turn into flexion.
    const glm::dvec3 end = chain.upper_ + hinge_rotation(n, rotate(longest, 0.0, chain.flexion_side_)) * chain.lower_;
    const glm::dvec3 along = glm::normalize(end);
    const glm::dvec3 off = chain.upper_ - glm::dot(chain.upper_, along) * along;
    chain.bend_sign_ = glm::dot(off, glm::cross(along, n)) < 0.0 ? -1.0 : 1.0;
  }
  chain.max_reach_ = 0.0;
  chain.min_reach_ = chain.reach_;
  const auto consider = [&](const Direction& d) {
    chain.max_reach_ = std::max(chain.max_reach_, distance_at(d));
    chain.min_reach_ = std::min(chain.min_reach_, distance_at(d));
  };
  for (const Direction& d : {longest, Direction{-longest.c, -longest.s}}) {
    if (chain.hinge_constraints_.holds(d)) consider(d);
  }
  for (std::size_t i = 0; i < chain.hinge_arcs_.count; ++i) {
    if (chain.hinge_arcs_.arcs[i].full) continue;
    consider(chain.hinge_arcs_.arcs[i].start);
    consider(chain.hinge_arcs_.arcs[i].end);
  }
  if (chain.max_reach_ < chain.min_reach_) chain.max_reach_ = chain.min_reach_ = distance_at({});  // no feasible hinge

  for (int joint = s.parents()[chain.root_]; joint != no_parent; joint = s.parents()[joint]) {
    chain.ancestors_.push_back(joint);
  }
  std::reverse(chain.ancestors_.begin(), chain.ancestors_.end());
  chain.skeleton_ = std::move(skeleton);
  return chain;
}

LimbChain::HingeChoices LimbChain::choose_hinge(double distance, bool enforce_limits) const {
  const auto allowed = [&](const Direction& d) { return !enforce_limits || hinge_constraints_.holds(d); };
  HingeChoices choices;
  const Direction& longest = longest_hinge_;
  if (distance_amplitude_ > 1e-14 * distance_a_) {
    const double k = (distance * distance - distance_a_) / distance_amplitude_;
    if (std::abs(k) <= 1.0) {
      const double s = std::sqrt(1.0 - k * k);
      const double off_longest = std::acos(k);  // half the price of an atan2 of the direction
      for (double side : {flexion_side_, -flexion_side_}) {
        const Direction angle = rotate(longest, k, side * s);
        if (!allowed(angle)) continue;
        choices.radians[choices.count] = wrapped_angle(longest_hinge_angle_ + side * off_longest);
        choices.sides[choices.count] = side;
        choices.angles[choices.count++] = angle;
      }
      if (choices.count > 0) return choices;
    }
  }
  // No allowed angle reaches `distance` exactly: take the allowed angle whose reach is nearest.
  const auto miss = [&](const Direction& d) {
    return std::abs(std::sqrt(std::max(0.0, distance_a_ + distance_b_ * d.c + distance_c_ * d.s)) - distance);
  };
  std::array<Direction, 2 + 2 * detail::max_arcs> candidates{};
  std::size_t count = 0;
  for (const Direction& d : {longest, Direction{-longest.c, -longest.s}}) {
    if (allowed(d)) candidates[count++] = d;
  }
  if (enforce_limits) {
    for (std::size_t i = 0; i < hinge_arcs_.count; ++i) {
      if (hinge_arcs_.arcs[i].full) continue;
      candidates[count++] = hinge_arcs_.arcs[i].start;
      candidates[count++] = hinge_arcs_.arcs[i].end;
    }
  }
  if (count == 0) {  // the hinge's limits admit no angle at all
    choices = choose_hinge(distance, false);
    choices.within_limits = false;
    return choices;
  }
  choices.angles[0] = *std::min_element(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(count),
                                        [&](const Direction& a, const Direction& b) { return miss(a) < miss(b); });
  choices.radians[0] = detail::angle_of(choices.angles[0]);
  // Full extension, and the fully folded angle opposite it, count as the flexion side.
  const double past_longest = longest.c * choices.angles[0].s - longest.s * choices.angles[0].c;
  choices.sides[0] = std::abs(past_longest) <= 1e-12 ? flexion_side_ : std::copysign(1.0, past_longest);
  choices.count = 1;
  return choices;
}

LimbSolution LimbChain::solve(const LimbGoal& goal, const LimbOptions& options, Pose& pose) const {
  LimbRotations rotations;
  const LimbSolution solution = solve_rotations(goal, options, pose, rotations);
  if (solution.status == LimbStatus::solved) {
    pose.local_rotations[root_] = rotations.root;
    pose.local_rotations[middle_] = rotations.middle;
    pose.local_rotations[end_] = rotations.end;
  }
  return solution;
}

bool LimbChain::solve_batch(std::span<const LimbGoal> goals, const LimbOptions& options, const Pose& pose,
                            std::span<LimbRotations> rotations, std::span<LimbSolution> solutions) const {
  if (goals.size() != rotations.size() || goals.size() != solutions.size()) return false;
  LimbOptions step = options;
  for (std::size_t i = 0; i < goals.size(); ++i) {
    solutions[i] = solve_rotations(goals[i], step, pose, rotations[i]);
    if (options.swivel.mode == SwivelMode::closest && solutions[i].status == LimbStatus::solved) {
      step.swivel.angle = solutions[i].swivel;
    }
  }
  return true;
}

LimbChain::ParentFrame LimbChain::parent_frame(GoalFrame frame, const Pose& pose) const {
  ParentFrame parent;
  parent.root_position = root_offset_;
  if (ancestors_.empty()) {
    parent.root_position += pose.root_translation;
  } else if (frame == GoalFrame::world) {
    const Skeleton& skeleton = *skeleton_;
    parent.position = skeleton.rest_offsets()[0] + pose.root_translation;
    parent.orientation = pose.local_rotations[0];
    for (std::size_t i = 1; i < ancestors_.size(); ++i) {
      const int joint = ancestors_[i];
      parent.position += parent.orientation * skeleton.rest_offsets()[joint];
      parent.orientation = parent.orientation * pose.local_rotations[joint];
    }
  }
  return parent;
}

double LimbChain::softened(double distance, const LimbOptions& options) const {
  if (options.soften <= 0.0) return distance;
  const double full = options.enforce_limits
                          ? max_reach_
                          : std::sqrt(distance_a_ + distance_amplitude_);
  const double soft_start = full - options.soften;
  if (distance <= soft_start) return distance;
  return soft_start + options.soften * (1.0 - std::exp(-(distance - soft_start) / options.soften));
}

glm::dvec3 LimbChain::swivel_reference(const glm::dvec3& axis) const {
  if (const auto hinge = perpendicular_part(hinge_axis_, axis)) return *hinge;
  return perpendicular_part(upper_ + lower_, axis).value_or(any_perpendicular(axis));
}

void LimbChain::set_up_frame(const Direction& hinge_angle, const glm::dvec3& goal_axis, SwivelSetup& setup) const {
  // The limb frame (end direction, hinge axis) at swivel 0 of the root is turned onto the goal frame
  // (goal axis, the hinge axis's rest direction as near as the goal axis allows).
  setup.middle_rotation = hinge_rotation(hinge_axis_, hinge_angle);
  setup.end_direction = glm::normalize(upper_ + setup.middle_rotation * lower_);
  const glm::dvec3& x0 = setup.end_direction;
  const glm::dvec3 y0 = perpendicular_part(hinge_axis_, x0).value_or(any_perpendicular(x0));
  setup.frame_y = swivel_reference(goal_axis);
  const glm::dmat3 limb_frame(x0, y0, glm::cross(x0, y0));
  const glm::dmat3 goal_frame(goal_axis, setup.frame_y, glm::cross(goal_axis, setup.frame_y));
  setup.swivel_zero = goal_frame * glm::transpose(limb_frame);
}

void LimbChain::add_swivel_limits(const glm::dvec3& goal_axis, GoalKind kind, const glm::dmat3& end_goal,
                                  SwivelSetup& setup, detail::ConstraintSet& constraints) const {
  setup.root_family = turned_about(goal_axis, setup.swivel_zero);
  // The end's rotation along the swivel matters only where its limits bound the swivel.
  const bool end_bounds_swivel = kind != GoalKind::position && end_bounds_.any();
  if (end_bounds_swivel) {
    const glm::dmat3 before = glm::transpose(setup.swivel_zero * glm::mat3_cast(setup.middle_rotation));
    setup.end_family = end_rotation_family(goal_axis, before, end_goal);
  }
  constraints.clear();
  if (root_bounds_.any()) constraints.add(root_bounds_, setup.root_family);
  if (end_bounds_swivel) constraints.add(end_bounds_, setup.end_family);
}

// Whether the root at `root` and the end meeting `end_goal` (pose and aim goals) are within limits.
bool LimbChain::wanted_within_limits(const glm::dmat3& root, const glm::dquat& middle, GoalKind kind,
                                     const glm::dquat& end_goal) const {
  if (!root_bounds_.hold_at(root)) return false;
  if (kind == GoalKind::position || !end_bounds_.any()) return true;
  const glm::dquat end = glm::conjugate(glm::quat_cast(root) * middle) * end_goal;
  return end_bounds_.hold_at(glm::mat3_cast(end));
}

double LimbChain::reach_at(const Direction& hinge) const {
  return std::sqrt(std::max(0.0, distance_a_ + distance_b_ * hinge.c + distance_c_ * hinge.s));
}

// Either the root is at the boundary of its limits (reach_boundary.h), or the limb points at the
// goal: at the allowed hinge angle whose reach is nearest the goal's distance among those where some
// swivel keeps the root within limits, with the feasible swivel nearest `wanted_swivel`. The hinge
// angles that reach the goal's distance are left out when `reaching_tried`: they were.
LimbChain::Reach LimbChain::nearest_in_limits(const glm::dvec3& goal, const glm::dvec3& goal_axis,
                                              const Direction& wanted_swivel, bool reaching_tried) const {
  Reach best;
  if (const auto boundary = detail::nearest_boundary_pose(root_box_, end_circle_, goal, best.distance)) {
    best.root = glm::mat3_cast(rotation_from_euler(boundary->root_euler));
    best.hinge_radians = boundary->hinge_angle;
    best.hinge = detail::direction_of(boundary->hinge_angle);
    best.distance = boundary->distance;
  }
  // Along the hinge, pointing the limb at the goal misses it by |reach - distance|: least where the
  // reach is the distance, or is longest or shortest, or at an end of the hinge's range.
  const double distance = glm::length(goal);
  struct Aimed {
    double miss;
    Direction hinge;
  };
  std::array<Aimed, 4 + 2 * detail::max_arcs> hinges;
  std::size_t count = 0;
  const auto consider = [&](const Direction& hinge) {
    const double miss = std::abs(reach_at(hinge) - distance);
    if (miss < best.distance && hinge_constraints_.holds(hinge)) hinges[count++] = {miss, hinge};
  };
  consider(longest_hinge_);
  consider({-longest_hinge_.c, -longest_hinge_.s});
  if (!reaching_tried) {
    const HingeChoices exact = choose_hinge(distance, true);
    for (std::size_t i = 0; i < exact.count; ++i) consider(exact.angles[i]);
  }
  for (std::size_t i = 0; i < end_circle_.hinge_count; ++i) {
    if (end_circle_.hinges[i].whole) continue;
    consider(end_circle_.hinges[i].lower_end);
    consider(end_circle_.hinges[i].upper_end);
  }
  std::sort(hinges.begin(), hinges.begin() + static_cast<std::ptrdiff_t>(count),
            [](const Aimed& a, const Aimed& b) { return a.miss < b.miss; });
  SwivelSetup setup;
  detail::ConstraintSet constraints;
  for (const Aimed& aimed : std::span(hinges).first(count)) {
    set_up_frame(aimed.hinge, goal_axis, setup);
    add_swivel_limits(goal_axis, GoalKind::position, glm::dmat3(1.0), setup, constraints);
    if (const auto swivel = detail::nearest_feasible(constraints, wanted_swivel)) {
      return {setup.root_family.at(*swivel), aimed.hinge, detail::angle_of(aimed.hinge), aimed.miss};
    }
  }
  return best;
}

double LimbChain::swivel_of(const glm::dquat& root, const glm::dquat& middle) const {
  const glm::dvec3 end = root * (upper_ + middle * lower_);
  const double length = glm::length(end);
  const glm::dvec3 axis = length > 1e-12 * reach_ ? end / length : glm::normalize(upper_ + lower_);
  const auto hinge = perpendicular_part(root * (middle * hinge_axis_), axis);
  if (!hinge) return 0.0;
  const glm::dvec3 reference = swivel_reference(axis);
  return std::atan2(glm::dot(axis, glm::cross(reference, *hinge)), glm::dot(reference, *hinge));
}

double LimbChain::swivel(const Pose& pose) const {
  if (pose.local_rotations.size() != skeleton_->joint_count()) return 0.0;
  return swivel_of(pose.local_rotations[root_], pose.local_rotations[middle_]);
}

inline LimbChain::Target LimbChain::target_of(const LimbGoal& goal, const LimbOptions& options, const Pose& pose) const {
  const ParentFrame parent = parent_frame(goal.frame, pose);
  const glm::dquat to_parent = glm::conjugate(parent.orientation);
  const auto in_parent = [&](const glm::dvec3& p) { return goal.frame == GoalFrame::world ? to_parent * (p - parent.position) : p; };
  Target target;
  target.kind = goal.kind;
  target.root_position = parent.root_position;
  target.position = in_parent(goal.position);
  target.pole = options.swivel.mode == SwivelMode::pole ? in_parent(options.swivel.pole) : glm::dvec3(0.0);
  const bool aim = goal.kind == GoalKind::aim;
  target.aim_target = aim ? in_parent(goal.aim_target) : glm::dvec3(0.0);
  target.aim_axis = aim ? glm::normalize(goal.aim_axis) : glm::dvec3(0.0);
  target.end_now = aim ? pose.local_rotations[root_] * pose.local_rotations[middle_] * pose.local_rotations[end_] : identity_rotation;
  const glm::dvec3 to_goal = target.position - target.root_position;
  const double distance = glm::length(to_goal);
  target.axis = distance > 1e-12 * reach_ ? to_goal / distance : glm::normalize(upper_ + lower_);
  target.distance = softened(distance, options);
  target.end_goal = identity_rotation;
  if (goal.kind == GoalKind::pose) {
    target.end_goal = glm::normalize(goal.frame == GoalFrame::world ? to_parent * goal.orientation : goal.orientation);
  } else if (aim) {
    target.end_goal = aimed_from(target, target.position);
  }
  return target;
}

inline glm::dquat LimbChain::aimed_from(const Target& target, const glm::dvec3& end) const {
  const glm::dvec3 to_target = target.aim_target - end;
  if (glm::length(to_target) <= 1e-12 * reach_) return target.end_now;
  return shortest_arc(target.end_now * target.aim_axis, glm::normalize(to_target)) * target.end_now;
}

// The wanted swivel, then the nearest feasible one; with the other hinge angle when the first allows
// no swivel at all. Where the wanted swivel meets the limits and no arcs are asked for, the limits
// are checked at that one rotation and the families along the swivel are not built.
inline LimbChain::Placement LimbChain::place_at_reach(const Target& target, const HingeChoices& hinge,
                                               const LimbOptions& options) const {
  const bool enforce = options.enforce_limits;
  const glm::dmat3 end_goal =
      target.kind == GoalKind::position || !enforce || !end_bounds_.any() ? glm::dmat3(1.0) : glm::mat3_cast(target.end_goal);
  Placement placed;
  placed.wanted_swivel = detail::direction_of(options.swivel.angle);
  SwivelSetup setup;
  for (std::size_t choice = 0; choice < hinge.count && !placed.found; ++choice) {
    placed.hinge = hinge.angles[choice];
    placed.hinge_radians = hinge.radians[choice];
    set_up_frame(placed.hinge, target.axis, setup);
    placed.middle = setup.middle_rotation;
    if (options.swivel.mode == SwivelMode::pole) placed.wanted_swivel = swivel_toward(target, setup, hinge.sides[choice]);
    if (options.swivel.mode != SwivelMode::automatic && !options.report_feasible_arcs) {
      placed.root = turned_about(target.axis, placed.wanted_swivel, setup.swivel_zero);
      if (!enforce || wanted_within_limits(placed.root, setup.middle_rotation, target.kind, target.end_goal)) {
        placed.swivel = placed.wanted_swivel;
        placed.found = true;
        placed.as_wanted = options.swivel.mode != SwivelMode::pole;
        continue;
      }
    }
    if (enforce) add_swivel_limits(target.axis, target.kind, end_goal, setup, placed.constraints);
    else setup.root_family = turned_about(target.axis, setup.swivel_zero);
    if (options.swivel.mode != SwivelMode::automatic) {
      const std::optional<Direction> nearest = detail::nearest_feasible(placed.constraints, placed.wanted_swivel);
      placed.found = nearest.has_value();
      placed.swivel = nearest.value_or(placed.wanted_swivel);
      placed.as_wanted = options.swivel.mode != SwivelMode::pole && placed.found &&
                         placed.swivel.c == placed.wanted_swivel.c && placed.swivel.s == placed.wanted_swivel.s;
    } else {
      placed.swivel = middle_of_longest_arc(placed.constraints, placed.found);
    }
    placed.root = setup.root_family.at(placed.swivel);
  }
  return placed;
}

// The swivel that turns the limb's bend toward the pole: the way the middle joint stands off the
// root-to-end line for a hinge angle on `side` of full extension, across the end direction and the
// hinge axis (exactly the middle joint's side where the hinge axis is square to both segments). Not
// from the middle joint's centre, which lies on the line at full extension: so it is defined there,
// and continuous as the limb straightens and bends again.
Direction LimbChain::swivel_toward(const Target& target, const SwivelSetup& setup, double side) const {
  const glm::dvec3 frame_z = glm::cross(target.axis, setup.frame_y);
  const glm::dvec3 bend = (side == flexion_side_ ? bend_sign_ : -bend_sign_) * glm::cross(setup.end_direction, hinge_axis_);
  const glm::dvec3 middle_at_zero = setup.swivel_zero * bend;
  const Direction middle_side = normalised(glm::dot(setup.frame_y, middle_at_zero), glm::dot(frame_z, middle_at_zero));
  const glm::dvec3 to_pole = target.pole - target.root_position;
  const Direction pole_side = normalised(glm::dot(setup.frame_y, to_pole), glm::dot(frame_z, to_pole));
  return {dot(pole_side, middle_side), pole_side.s * middle_side.c - pole_side.c * middle_side.s};
}

// Where no swivel at the hinge angles reaching the goal's distance meets the limits: the in-limit
// pose nearest the goal, an aim goal aiming from where the end then is.
void LimbChain::place_nearest(Target& target, const HingeChoices& hinge, Placement& placed) const {
  const bool reaching_tried = hinge.within_limits && (target.kind == GoalKind::position || !end_bounds_.any());
  const Reach reach = nearest_in_limits(target.axis * target.distance, target.axis, placed.wanted_swivel, reaching_tried);
  placed.root = reach.root;
  placed.middle = hinge_rotation(hinge_axis_, reach.hinge);
  placed.hinge = reach.hinge;
  placed.hinge_radians = reach.hinge_radians;
  placed.as_wanted = false;
  placed.nearest = true;
  if (target.kind == GoalKind::aim) {
    target.end_goal = aimed_from(target, target.root_position + placed.root * (upper_ + placed.middle * lower_));
  }
}

LimbSolution LimbChain::solve_rotations(const LimbGoal& goal, const LimbOptions& options, const Pose& pose,
                                        LimbRotations& rotations) const {
  LimbSolution solution;
  if (!goal_valid(goal) || !options_valid(options) || pose.local_rotations.size() != skeleton_->joint_count()) {
    solution.status = LimbStatus::invalid_goal;
    return solution;
  }
  const Skeleton& skeleton = *skeleton_;
  const bool enforce = options.enforce_limits;
  Target target = target_of(goal, options, pose);
  const HingeChoices hinge = choose_hinge(target.distance, enforce);
  Placement placed = place_at_reach(target, hinge, options);
  if (enforce && !placed.found && end_circle_.hinge_count > 0) place_nearest(target, hinge, placed);

  const glm::dquat& end_input = pose.local_rotations[end_];
  rotations.root = glm::quat_cast(placed.root);  // unit to rounding: an orthonormal matrix
  rotations.middle = placed.middle;
  rotations.end = goal.kind == GoalKind::position ? end_input : glm::conjugate(rotations.root * rotations.middle) * target.end_goal;
  if (enforce) {  // the end where it cannot meet the goal, and every joint where no hinge angle is allowed
    if (goal.kind == GoalKind::position || !placed.found) rotations.end = clamp_to_limits(skeleton.limits()[end_], rotations.end);
    if (!placed.found && !placed.nearest) rotations.root = clamp_to_limits(skeleton.limits()[root_], rotations.root);
    if (!hinge.within_limits) rotations.middle = clamp_to_limits(skeleton.limits()[middle_], rotations.middle);
  }
  if (placed.nearest && options.report_feasible_arcs) {  // the arcs about the limb's own root-to-end line
    const glm::dvec3 end_axis = glm::normalize(placed.root * (upper_ + placed.middle * lower_));
    SwivelSetup setup;
    set_up_frame(placed.hinge, end_axis, setup);
    const glm::dmat3 end_frame = glm::mat3_cast(rotations.root * rotations.middle * rotations.end);
    add_swivel_limits(end_axis, goal.kind, end_frame, setup, placed.constraints);
  }
  if (options.report_feasible_arcs) {
    solution.has_swivel_constraints = true;
    solution.swivel_constraints = placed.constraints;
  }
  if (options.weight < 1.0) {
    rotations.root = glm::slerp(pose.local_rotations[root_], rotations.root, options.weight);
    rotations.middle = glm::slerp(pose.local_rotations[middle_], rotations.middle, options.weight);
    rotations.end = glm::slerp(end_input, rotations.end, options.weight);
  }
  measure(target, rotations, solution);
  // Enforced limits hold by construction, or by clamping; a blend, unenforced limits or a pose on
  // the limits' boundary need the check.
  solution.limits_met = enforce && options.weight == 1.0 && !placed.nearest
                            ? true
                            : within_limits(skeleton.limits()[root_], rotations.root) &&
                                  within_limits(skeleton.limits()[middle_], rotations.middle) &&
                                  within_limits(skeleton.limits()[end_], rotations.end);
  solution.reached = solution.residual <= options.tolerance * reach_ && solution.orientation_residual <= options.tolerance &&
                     (!enforce || ((placed.found || placed.nearest) && hinge.within_limits && solution.limits_met));
  if (placed.nearest || options.weight < 1.0) {
    solution.swivel = swivel_of(rotations.root, rotations.middle);
  } else {
    solution.swivel = placed.as_wanted ? wrapped_angle(options.swivel.angle) : detail::angle_of(placed.swivel);
  }
  solution.swivel_feasible = enforce && options.weight == 1.0 && solution.limits_met && (placed.found || placed.nearest);
  solution.hinge_angle = placed.hinge_radians;
  return solution;
}

// The residuals of the rotations against the target.
inline void LimbChain::measure(const Target& target, const LimbRotations& rotations, LimbSolution& solution) const {
  const glm::dvec3 end_position = target.root_position + rotations.root * (upper_ + rotations.middle * lower_);
  solution.residual = glm::length(end_position - target.position);
  const glm::dquat end_frame = rotations.root * rotations.middle * rotations.end;
  if (target.kind == GoalKind::pose) {
    solution.orientation_residual = angle_between(end_frame, target.end_goal);
  } else if (target.kind == GoalKind::aim) {
    solution.orientation_residual = angle_between(end_frame * target.aim_axis, target.aim_target - end_position);
  }
}

std::optional<SwivelArcs> LimbSolution::feasible_arcs() const {
  if (!has_swivel_constraints) return std::nullopt;
  SwivelArcs result;
  if (swivel_constraints.empty()) {
    result.arcs[result.count++] = {-pi, pi};
    return result;
  }
  const detail::ArcSet arcs = detail::feasible_arcs(swivel_constraints);
  bool holds_swivel = false;
  for (std::size_t i = 0; i < arcs.count; ++i) {
    const double start = arcs.arcs[i].full ? -pi : detail::angle_of(arcs.arcs[i].start);
    result.arcs[result.count++] = {start, start + detail::arc_length(arcs.arcs[i])};
    const double past_start = std::remainder(swivel - start, 2 * pi);
    holds_swivel |= (past_start >= -1e-9 ? past_start : past_start + 2 * pi) <= detail::arc_length(arcs.arcs[i]) + 1e-9;
  }
  // A pose at a limit may have a single feasible swivel, its own, which rounding can lose.
  if (swivel_feasible && !holds_swivel && result.count < result.arcs.size()) {
    SwivelArc* at = result.arcs.begin();
    while (at != result.arcs.begin() + result.count && at->start < swivel) ++at;
    std::move_backward(at, result.arcs.begin() + result.count, result.arcs.begin() + result.count + 1);
    *at = {swivel, swivel};
    ++result.count;
  }
  return result;
}

}  // namespace strider::motion
