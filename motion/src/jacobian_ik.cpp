#include "strider/motion/jacobian_ik.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace strider::motion {
namespace {

constexpr double pi = std::numbers::pi;
// The most position error one step aims to remove, times body height.
constexpr double max_aimed_distance = 0.3;
// Steps in a row without lowering the error by a relative progress_ratio before giving up.
constexpr int stall_steps = 8;
constexpr double progress_ratio = 1e-9;
constexpr std::size_t max_rows = 6;
constexpr std::size_t max_columns = 3 * max_chain_joints;

using Vector6 = std::array<double, max_rows>;
using Matrix6 = std::array<Vector6, max_rows>;

struct Frame {
  glm::dvec3 position{0.0};
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};
};

using ChainRotations = std::array<glm::dquat, max_chain_joints>;

bool is_finite(double v) { return std::isfinite(v); }
bool is_finite(const glm::dvec3& v) { return is_finite(v.x) && is_finite(v.y) && is_finite(v.z); }
bool is_finite(const glm::dquat& q) { return is_finite(q.w) && is_finite(q.x) && is_finite(q.y) && is_finite(q.z); }

bool is_valid(const JacobianGoal& goal) {
  if (!is_finite(goal.position) || !is_finite(goal.effector_offset)) return false;
  if (goal.orientation && (!is_finite(*goal.orientation) || std::abs(glm::length(*goal.orientation) - 1.0) > 1e-6)) {
    return false;
  }
  return !goal.orientation_weight || (is_finite(*goal.orientation_weight) && *goal.orientation_weight >= 0.0);
}

void check(const JacobianOptions& options) {
  const auto bad = [](const std::optional<double>& v) { return v && (!is_finite(*v) || *v < 0.0); };
  if (options.max_iterations < 0 || bad(options.tolerance) || bad(options.damping) ||
      bad(options.orientation_tolerance)) {
    throw std::invalid_argument("JacobianChain::solve: options hold a negative or non-finite value");
  }
}

// The rotation vector (axis times angle, angle in [0, pi]) of a unit quaternion.
glm::dvec3 rotation_vector(glm::dquat q) {
  if (q.w < 0.0) q = -q;
  const glm::dvec3 v(q.x, q.y, q.z);
  const double s = glm::length(v);
  if (s < 1e-12) return 2.0 * v;  // the limit of the expression below
  return v * (2.0 * std::atan2(s, q.w) / s);
}

glm::dquat rotation_from_vector(const glm::dvec3& v) {
  const double angle = glm::length(v);
  if (angle < 1e-12) return glm::normalize(glm::dquat(1.0, 0.5 * v.x, 0.5 * v.y, 0.5 * v.z));
  const glm::dvec3 axis = v * (std::sin(0.5 * angle) / angle);
  return {std::cos(0.5 * angle), axis.x, axis.y, axis.z};
}

double rotation_angle(const glm::dquat& from, const glm::dquat& to) {
  return glm::length(rotation_vector(to * glm::conjugate(from)));
}

// `angle` when it lies in `range` (modulo 2*pi), else the bound nearest to it around the circle.
double clamp_angle(double angle, const AngleRange& range) {
  const double past_lower = angle - range.lower - 2.0 * pi * std::floor((angle - range.lower) / (2.0 * pi));
  const double width = range.upper - range.lower;
  if (past_lower <= width) return angle;
  return 2.0 * pi - past_lower < past_lower - width ? range.lower : range.upper;
}

// A rotation's Euler angles after clamping into limits, and which of them were clamped.
struct ClampedEuler {
  glm::dvec3 euler{0.0};
  std::array<bool, 3> clamped{};
};

// `rotation` clamped into `limits`, each limited Euler angle into its range on whichever Euler triple
// that moves least; nothing when `rotation` is within them.
std::optional<ClampedEuler> clamp_into_limits(const JointLimits& limits, const glm::dquat& rotation) {
  if (within_limits(limits, rotation)) return std::nullopt;
  const auto clamp = [&limits](const glm::dvec3& euler) {
    ClampedEuler result{euler};
    for (int axis = 0; axis < 3; ++axis) {
      if (const auto& range = limits.per_axis[axis]) result.euler[axis] = clamp_angle(euler[axis], *range);
      result.clamped[axis] = result.euler[axis] != euler[axis];
    }
    return result;
  };
  const glm::dvec3 euler = euler_from_rotation(rotation);
  const ClampedEuler primary = clamp(euler);
  // Where y's range reaches past +-pi/2 the other Euler triple counts too, as in within_limits.
  const auto& y = limits[Axis::y];
  if (!y || (y->lower >= -pi / 2 && y->upper <= pi / 2)) return primary;
  const ClampedEuler other = clamp(alternate_euler(euler));
  const auto moved = [&rotation](const ClampedEuler& c) {
    return rotation_angle(rotation, rotation_from_euler(c.euler));
  };
  return moved(other) < moved(primary) ? other : primary;
}

glm::dquat clamped_rotation(const JointLimits& limits, const glm::dquat& rotation) {
  const auto clamped = clamp_into_limits(limits, rotation);
  return clamped ? rotation_from_euler(clamped->euler) : rotation;
}

// The local axes the rates of the Euler angles turn about: R(euler + d) = R(euler) exp(d.x a_x +
// d.y a_y + d.z a_z) to first order, a_x, a_y, a_z the columns.
glm::dmat3 euler_rate_axes(const glm::dvec3& euler) {
  const glm::dquat y_z = rotation_from_euler({0.0, euler.y, euler.z});
  const glm::dquat z = rotation_from_euler({0.0, 0.0, euler.z});
  return {glm::conjugate(y_z) * glm::dvec3(1, 0, 0), glm::conjugate(z) * glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)};
}

// Solves a x = b in place by Cholesky for the symmetric positive definite leading n x n block of
// `a`; false when it is not positive definite.
bool solve_positive_definite(Matrix6& a, std::size_t n, Vector6& b) {
  for (std::size_t j = 0; j < n; ++j) {
    double diagonal = a[j][j];
    for (std::size_t k = 0; k < j; ++k) diagonal -= a[j][k] * a[j][k];
    if (!(diagonal > 0.0)) return false;
    a[j][j] = std::sqrt(diagonal);
    for (std::size_t i = j + 1; i < n; ++i) {
      double sum = a[i][j];
      for (std::size_t k = 0; k < j; ++k) sum -= a[i][k] * a[j][k];
      a[i][j] = sum / a[j][j];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {  // L z = b
    for (std::size_t k = 0; k < i; ++k) b[i] -= a[i][k] * b[k];
    b[i] /= a[i][i];
  }
  for (std::size_t i = n; i-- > 0;) {  // L^T x = z
    for (std::size_t k = i + 1; k < n; ++k) b[i] -= a[k][i] * b[k];
    b[i] /= a[i][i];
  }
  return true;
}

using ChainFrames = std::array<Frame, max_chain_joints>;
using ChainTurns = std::array<glm::dvec3, max_chain_joints>;  // per joint, a rotation vector in its own frame
// Per joint, the local axes a step may turn it about, as columns; a zero column is held still.
using ChainAxes = std::array<glm::dmat3, max_chain_joints>;

// delta_theta = J^T (J J^T + lambda^2 I)^-1 e over the first `rows` rows of e (3, or 6 with an
// orientation goal), turning each joint about its `free` axes, into `turns`.
// lambda^2 = damping^2 + |e|^2 / 2 is Sugihara's (2011) Levenberg-Marquardt damping: far from the
// goal the step is short and follows the gradient (|delta_theta| <= 1/sqrt(2) rad), near it the
// step is Gauss-Newton's and converges fast. False when the system is singular, which takes zero
// damping and nothing left to aim at (an orientation goal weighted zero).
bool damped_least_squares(const ChainFrames& frames, std::size_t count, const glm::dvec3& effector,
                          double orientation_weight, std::size_t rows, double damping, Vector6 e,
                          const ChainAxes& free, ChainTurns& turns) {
  std::array<Vector6, max_columns> jacobian;  // one column per joint axis
  for (std::size_t i = 0; i < count; ++i) {
    const glm::dmat3 axes = glm::mat3_cast(frames[i].orientation) * free[i];  // in the humanoid frame
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 linear = glm::cross(axes[k], effector - frames[i].position);
      const glm::dvec3 angular = orientation_weight * axes[k];
      jacobian[3 * i + k] = {linear.x, linear.y, linear.z, angular.x, angular.y, angular.z};
    }
  }
  double lambda_squared = damping * damping;
  for (std::size_t r = 0; r < rows; ++r) lambda_squared += 0.5 * e[r] * e[r];
  Matrix6 system{};
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c <= r; ++c) {
      double sum = r == c ? lambda_squared : 0.0;
      for (std::size_t column = 0; column < 3 * count; ++column) sum += jacobian[column][r] * jacobian[column][c];
      system[r][c] = sum;
      system[c][r] = sum;
    }
  }
  if (!solve_positive_definite(system, rows, e)) return false;
  for (std::size_t i = 0; i < count; ++i) {
    glm::dvec3 rates;
    for (int k = 0; k < 3; ++k) {
      double sum = 0.0;
      for (std::size_t r = 0; r < rows; ++r) sum += jacobian[3 * i + k][r] * e[r];
      rates[k] = sum;
    }
    turns[i] = free[i] * rates;
  }
  return true;
}

struct Error {
  glm::dvec3 position{0.0};     // goal minus effector
  glm::dvec3 orientation{0.0};  // rotation vector from the end's orientation to the goal's, humanoid frame

  double weighted(double orientation_weight) const {
    return std::sqrt(glm::dot(position, position) +
                     orientation_weight * orientation_weight * glm::dot(orientation, orientation));
  }
};

}  // namespace

Result<JacobianChain, std::string> JacobianChain::build(SharedSkeleton skeleton, std::string_view root_joint,
                                                        std::string_view end_joint) {
  if (!skeleton) return std::string("JacobianChain: no skeleton");
  const auto quoted = [](std::string_view name) { return std::string(1, '"').append(name).append(1, '"'); };
  const std::optional<int> root = skeleton->find_joint(root_joint);
  if (!root) return "JacobianChain: no joint " + quoted(root_joint) + " in skeleton " + quoted(skeleton->name());
  const std::optional<int> end = skeleton->find_joint(end_joint);
  if (!end) return "JacobianChain: no joint " + quoted(end_joint) + " in skeleton " + quoted(skeleton->name());

  const auto parents = skeleton->parents();
  JacobianChain chain;
  for (int joint = *end; joint != *root; joint = parents[joint]) {
    if (joint == no_parent) {
      return "JacobianChain: " + quoted(root_joint) + " is not an ancestor of " + quoted(end_joint);
    }
    chain.joints_.push_back(joint);
  }
  chain.joints_.push_back(*root);
  if (chain.joints_.size() > max_chain_joints) {
    return "JacobianChain: " + quoted(root_joint) + " to " + quoted(end_joint) + " is " +
           std::to_string(chain.joints_.size()) + " joints, more than " + std::to_string(max_chain_joints);
  }
  std::reverse(chain.joints_.begin(), chain.joints_.end());
  for (int joint = parents[*root]; joint != no_parent; joint = parents[joint]) chain.ancestors_.push_back(joint);
  std::reverse(chain.ancestors_.begin(), chain.ancestors_.end());
  chain.skeleton_ = std::move(skeleton);
  return chain;
}

JacobianResult JacobianChain::solve(const JacobianGoal& goal, const JacobianOptions& options, Pose& pose) const {
  if (!is_valid(goal)) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    return {JacobianStatus::invalid_goal, 0, nan, nan};
  }
  check(options);
  const Skeleton& skeleton = *skeleton_;
  if (pose.local_rotations.size() != skeleton.joint_count()) {
    throw std::invalid_argument("JacobianChain::solve: pose not sized for the skeleton (" +
                                std::to_string(skeleton.joint_count()) + " joints)");
  }
  const double height = skeleton.body_height();
  const double tolerance = options.tolerance.value_or(1e-6 * height);
  const double damping = options.damping.value_or(0.01 * height);
  const double weight = goal.orientation ? goal.orientation_weight.value_or(0.1 * height) : 0.0;
  const std::size_t count = joints_.size();
  const std::size_t rows = goal.orientation ? 6 : 3;
  const auto offsets = skeleton.rest_offsets();
  const auto limits = skeleton.limits();

  // The frame the chain's root hangs from; the skeleton's root hangs from the root translation.
  Frame base{pose.root_translation};
  for (const int joint : ancestors_) {
    base.position += base.orientation * offsets[joint];
    base.orientation = base.orientation * pose.local_rotations[joint];
  }

  ChainRotations rotations;
  for (std::size_t i = 0; i < count; ++i) {
    const glm::dquat& rotation = pose.local_rotations[joints_[i]];
    rotations[i] = options.enforce_limits ? clamped_rotation(limits[joints_[i]], rotation) : rotation;
  }
  ChainRotations best = rotations;
  Error best_error;
  double best_size = std::numeric_limits<double>::infinity();
  int steps_without_progress = 0;

  ChainFrames frames;
  glm::dvec3 effector{0.0};
  Error error;
  const auto measure = [&] {
    Frame parent = base;
    for (std::size_t i = 0; i < count; ++i) {
      frames[i].position = parent.position + parent.orientation * offsets[joints_[i]];
      frames[i].orientation = parent.orientation * rotations[i];
      parent = frames[i];
    }
    const Frame& end = frames[count - 1];
    effector = end.position + end.orientation * goal.effector_offset;
    error.position = goal.position - effector;
    if (goal.orientation) error.orientation = rotation_vector(*goal.orientation * glm::conjugate(end.orientation));
  };
  // The error one step aims to remove: far goals pull along a bounded error, not one that grows
  // with their distance (Buss and Kim's clamping of the target).
  const auto aimed_error = [&] {
    const double length = glm::length(error.position);
    const double largest = max_aimed_distance * height;
    const glm::dvec3 position = length > largest ? error.position * (largest / length) : error.position;
    const glm::dvec3 orientation = weight * error.orientation;
    return Vector6{position.x, position.y, position.z, orientation.x, orientation.y, orientation.z};
  };

  ChainTurns turns;
  JacobianStatus status = JacobianStatus::max_iterations;
  int iteration = 0;
  for (;; ++iteration) {
    measure();
    if (glm::length(error.position) <= tolerance &&
        (!goal.orientation || glm::length(error.orientation) <= options.orientation_tolerance)) {
      best = rotations;
      best_error = error;
      status = JacobianStatus::converged;
      break;
    }
    const double size = error.weighted(weight);
    if (size < best_size * (1.0 - progress_ratio)) {
      best = rotations;
      best_error = error;
      best_size = size;
      steps_without_progress = 0;
    } else if (++steps_without_progress >= stall_steps) {
      status = JacobianStatus::stalled;
      break;
    }
    if (iteration == options.max_iterations) break;

    // An Euler angle the step drives out of its limits is clamped and held at the bound, and the
    // step solved again from there, its joint turning only with its other angles: the others then
    // make up for it, instead of the next step pushing into the limit again.
    ChainRotations from = rotations;
    ChainAxes free;
    free.fill(glm::dmat3(1.0));
    std::array<std::array<bool, 3>, max_chain_joints> held{};
    for (;;) {
      if (!damped_least_squares(frames, count, effector, weight, rows, damping, aimed_error(), free, turns)) {
        status = JacobianStatus::stalled;
        break;
      }
      bool held_more = false;
      for (std::size_t i = 0; i < count; ++i) {
        rotations[i] = glm::normalize(from[i] * rotation_from_vector(turns[i]));
        if (!options.enforce_limits) continue;
        const auto clamped = clamp_into_limits(limits[joints_[i]], rotations[i]);
        if (!clamped) continue;
        rotations[i] = rotation_from_euler(clamped->euler);
        bool newly_held = false;
        for (int k = 0; k < 3; ++k) {
          newly_held = newly_held || (clamped->clamped[k] && !held[i][k]);
          held[i][k] = held[i][k] || clamped->clamped[k];
        }
        if (!newly_held) continue;
        from[i] = rotations[i];
        free[i] = euler_rate_axes(clamped->euler);
        for (int k = 0; k < 3; ++k) {
          if (held[i][k]) free[i][k] = glm::dvec3(0.0);
        }
        held_more = true;
      }
      if (!held_more) break;
      rotations = from;
      measure();
    }
    if (status == JacobianStatus::stalled) break;
  }

  for (std::size_t i = 0; i < count; ++i) pose.local_rotations[joints_[i]] = best[i];
  return {status, iteration, glm::length(best_error.position),
          goal.orientation ? glm::length(best_error.orientation) : 0.0};
}

}  // namespace strider::motion
