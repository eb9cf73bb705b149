#pragma once
// Joint limits along a one-parameter family of rotations, as arcs of the circle of that parameter.
// Used by limb_ik.h for the swivel angle and the hinge angle. Angles are carried as (cos, sin) pairs,
// so finding arcs needs square roots only.

#include <array>
#include <cstddef>
#include <optional>

#include <glm/mat3x3.hpp>

#include "strider/motion/joint_limits.h"

namespace strider::motion::detail {

// A point of the unit circle: the cosine and sine of an angle.
struct Direction {
  double c = 1.0;
  double s = 0.0;
};

Direction direction_of(double angle);
double angle_of(const Direction& direction);  // in (-pi, pi]

// a*cos + b*sin + c. Trivial, so that constraint sets cost nothing to create.
struct Harmonic {
  double a;
  double b;
  double c;
  double at(const Direction& d) const { return a * d.c + b * d.s + c; }
  double slope(const Direction& d) const { return b * d.c - a * d.s; }  // d/d(angle)
};

// One limited axis: holds where lower >= 0 and upper >= 0, or, for ranges wider than pi, where
// either is.
struct AxisConstraint {
  Harmonic lower;
  Harmonic upper;
  bool either;  // unset until assigned: sets of these are made on every solve
  bool holds(const Direction& d) const;
};

// R(angle) = cos_part * cos(angle) + sin_part * sin(angle) + constant. Left unset until assigned.
struct RotationFamily {
  glm::dmat3 cos_part;
  glm::dmat3 sin_part;
  glm::dmat3 constant;
  glm::dmat3 at(const Direction& d) const { return cos_part * d.c + sin_part * d.s + constant; }
};

// A joint's limits with the sines and cosines of their ends worked out once.
struct LimitBounds {
  struct Ends {
    bool limited = false;
    double lower_sin = 0.0, lower_cos = 1.0, upper_sin = 0.0, upper_cos = 1.0;
    bool wide = false;  // wider than pi
  };
  std::array<Ends, 3> per_axis{};  // y: limited ends only inside (-pi/2, pi/2); lower/upper_cos mark which

  static LimitBounds of(const JointLimits& limits);
  bool any() const { return per_axis[0].limited || per_axis[1].limited || per_axis[2].limited; }
  // Whether one rotation is within the bounds: the signs ConstraintSet::add builds, at that rotation.
  bool hold_at(const glm::dmat3& rotation) const;
};

class ConstraintSet {
 public:
  // Adds one constraint per limited axis on `family` (the canonical Euler branch of joint_limits.h:
  // y in [-pi/2, pi/2]).
  void add(const LimitBounds& limits, const RotationFamily& family);
  void clear() { count_ = 0; }
  bool holds(const Direction& d) const;
  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  const AxisConstraint& operator[](std::size_t i) const { return items_[i]; }

 private:
  std::array<AxisConstraint, 9> items_;  // three joints of three axes; the first count_ are set
  std::size_t count_ = 0;
};

// A counterclockwise arc from start to end; full covers the whole circle.
struct Arc {
  Direction start;
  Direction end;
  bool full = false;
};

inline constexpr std::size_t max_arcs = 16;

struct ArcSet {
  std::array<Arc, max_arcs> arcs{};
  std::size_t count = 0;
};

// The arcs where every constraint holds, in closed form: the roots of each boundary harmonic cut the
// circle, and each piece is kept or dropped by its midpoint.
ArcSet feasible_arcs(const ConstraintSet& constraints);

// The feasible point nearest `wanted` (itself when feasible); nothing when no point is feasible.
std::optional<Direction> nearest_feasible(const ConstraintSet& constraints, const Direction& wanted);

// The length of an arc in radians.
double arc_length(const Arc& arc);

}  // namespace strider::motion::detail
