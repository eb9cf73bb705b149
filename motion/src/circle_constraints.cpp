#include "strider/motion/detail/circle_constraints.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace strider::motion::detail {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double sign_tolerance = 1e-12;

// The matrix entry at (row, column) of a family, as a harmonic of its angle.
Harmonic entry(const RotationFamily& family, int row, int column) {
  return {family.cos_part[column][row], family.sin_part[column][row], family.constant[column][row]};
}

Harmonic combine(double p, const Harmonic& first, double q, const Harmonic& second) {
  return {p * first.a + q * second.a, p * first.b + q * second.b, p * first.c + q * second.c};
}

// The angle atan2(sine_entry, cosine_entry) stays within the ends: as signs of two cross products,
// cross(direction(lower), v) >= 0 and cross(v, direction(upper)) >= 0, with v = (cos, sin) entries.
AxisConstraint angle_constraint(const Harmonic& cosine_entry, const Harmonic& sine_entry,
                                const LimitBounds::Ends& ends) {
  return {combine(-ends.lower_sin, cosine_entry, ends.lower_cos, sine_entry),
          combine(ends.upper_sin, cosine_entry, -ends.upper_cos, sine_entry), ends.wide};
}

// y = asin(R02) within its ends; an end at or past +-pi/2 is no bound (its cos is marked 0).
AxisConstraint middle_angle_constraint(const Harmonic& r02, const LimitBounds::Ends& ends) {
  constexpr Harmonic always{0.0, 0.0, 1.0};
  return {ends.lower_cos != 0.0 ? Harmonic{r02.a, r02.b, r02.c - ends.lower_sin} : always,
          ends.upper_cos != 0.0 ? Harmonic{-r02.a, -r02.b, ends.upper_sin - r02.c} : always, false};
}

// Pseudo-angle in [0, 4): increases with the angle from 0 to 2*pi, with no trigonometry.
double pseudo_angle(const Direction& d) { return d.s >= 0.0 ? 1.0 - d.c : 3.0 + d.c; }

Direction normalised(double c, double s) {
  const double length = std::sqrt(c * c + s * s);
  return {c / length, s / length};
}

// The midpoint of the counterclockwise arc from `from` to `to` (the whole circle when they are equal).
Direction arc_midpoint(const Direction& from, const Direction& to) {
  const double cross = from.c * to.s - from.s * to.c;
  const double dot = from.c * to.c + from.s * to.s;
  if (std::abs(cross) < 1e-15 && dot > 0.0) return {-from.c, -from.s};
  if (std::abs(cross) < 1e-15) return {-from.s, from.c};
  const Direction bisector = normalised(from.c + to.c, from.s + to.s);
  return cross > 0.0 ? bisector : Direction{-bisector.c, -bisector.s};
}

// Where boundary harmonics cross zero.
class Roots {
 public:
  explicit Roots(const ConstraintSet& constraints) {
    for (std::size_t i = 0; i < constraints.size(); ++i) {
      add(constraints[i].lower);
      add(constraints[i].upper);
    }
  }

  std::size_t size() const { return count_; }
  const Direction& operator[](std::size_t i) const { return points_[i].direction; }

  // Orders the points by increasing key(point); insertion sort, as they are few.
  template <class Key>
  void sort_by(Key key) {
    for (std::size_t i = 0; i < count_; ++i) points_[i].key = key(points_[i].direction);
    for (std::size_t i = 1; i < count_; ++i) {
      const Point point = points_[i];
      std::size_t at = i;
      for (; at > 0 && points_[at - 1].key > point.key; --at) points_[at] = points_[at - 1];
      points_[at] = point;
    }
  }

 private:
  struct Point {
    Direction direction;
    double key;
  };

  // The roots of h = 0: a*cos + b*sin = -c, solved as vectors.
  void add(const Harmonic& h) {
    const double r = std::sqrt(h.a * h.a + h.b * h.b);
    if (r < 1e-14) return;
    const double k = -h.c / r;
    if (k > 1.0 || k < -1.0) return;
    const double root_sine = std::sqrt(std::max(0.0, 1.0 - k * k));
    const Direction phase{h.a / r, h.b / r};
    points_[count_++].direction = {k * phase.c - root_sine * phase.s, k * phase.s + root_sine * phase.c};
    if (root_sine > 0.0) points_[count_++].direction = {k * phase.c + root_sine * phase.s, k * phase.s - root_sine * phase.c};
  }

  std::array<Point, 4 * 9> points_;  // two harmonics of nine constraints, two roots each
  std::size_t count_ = 0;
};

}  // namespace

Direction direction_of(double angle) { return {std::cos(angle), std::sin(angle)}; }
double angle_of(const Direction& direction) { return std::atan2(direction.s, direction.c); }

bool AxisConstraint::holds(const Direction& d) const {
  const bool lower_holds = lower.at(d) >= -sign_tolerance;
  const bool upper_holds = upper.at(d) >= -sign_tolerance;
  return either ? lower_holds || upper_holds : lower_holds && upper_holds;
}

LimitBounds LimitBounds::of(const JointLimits& limits) {
  LimitBounds bounds;
  for (const Axis axis : {Axis::x, Axis::z}) {
    const auto& range = limits[axis];
    if (!range || range->upper - range->lower >= 2 * pi) continue;
    bounds.per_axis[static_cast<int>(axis)] = {true, std::sin(range->lower), std::cos(range->lower),
                                               std::sin(range->upper), std::cos(range->upper),
                                               range->upper - range->lower > pi};
  }
  if (const auto& y = limits[Axis::y]; y && (y->lower > -pi / 2 || y->upper < pi / 2)) {
    const bool lower = y->lower > -pi / 2;
    const bool upper = y->upper < pi / 2;
    bounds.per_axis[1] = {true, lower ? std::sin(y->lower) : -1.0, lower ? 1.0 : 0.0,
                          upper ? std::sin(y->upper) : 1.0, upper ? 1.0 : 0.0, false};
  }
  return bounds;
}

bool LimitBounds::hold_at(const glm::dmat3& rotation) const {
  // ConstraintSet::add's signs with every harmonic at its constant: the entries of one rotation.
  const auto r = [&rotation](int row, int column) { return rotation[column][row]; };
  const auto angle_holds = [](const Ends& ends, double cosine_entry, double sine_entry) {
    const bool lower = -ends.lower_sin * cosine_entry + ends.lower_cos * sine_entry >= -sign_tolerance;
    const bool upper = ends.upper_sin * cosine_entry - ends.upper_cos * sine_entry >= -sign_tolerance;
    return ends.wide ? lower || upper : lower && upper;
  };
  if (per_axis[0].limited && !angle_holds(per_axis[0], r(2, 2), -r(1, 2))) return false;
  if (const Ends& y = per_axis[1]; y.limited) {
    if (y.lower_cos != 0.0 && r(0, 2) - y.lower_sin < -sign_tolerance) return false;
    if (y.upper_cos != 0.0 && y.upper_sin - r(0, 2) < -sign_tolerance) return false;
  }
  return !per_axis[2].limited || angle_holds(per_axis[2], r(0, 0), -r(0, 1));
}

void ConstraintSet::add(const LimitBounds& limits, const RotationFamily& family) {
  // R = Rx(x) Ry(y) Rz(z): x = atan2(-R12, R22), y = asin(R02), z = atan2(-R01, R00).
  if (const auto& x = limits.per_axis[0]; x.limited) {
    const Harmonic r12 = entry(family, 1, 2);
    items_[count_++] = angle_constraint(entry(family, 2, 2), combine(-1.0, r12, 0.0, r12), x);
  }
  if (const auto& y = limits.per_axis[1]; y.limited) items_[count_++] = middle_angle_constraint(entry(family, 0, 2), y);
  if (const auto& z = limits.per_axis[2]; z.limited) {
    const Harmonic r01 = entry(family, 0, 1);
    items_[count_++] = angle_constraint(entry(family, 0, 0), combine(-1.0, r01, 0.0, r01), z);
  }
}

bool ConstraintSet::holds(const Direction& d) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (!items_[i].holds(d)) return false;
  }
  return true;
}

ArcSet feasible_arcs(const ConstraintSet& constraints) {
  ArcSet result;
  Roots roots(constraints);
  roots.sort_by(pseudo_angle);
  const std::size_t count = roots.size();
  if (count == 0) {
    if (constraints.holds({1.0, 0.0})) result.arcs[result.count++] = {{1.0, 0.0}, {1.0, 0.0}, true};
    return result;
  }
  // Walk the pieces between consecutive roots, starting with the one that ends at the first root,
  // so that a feasible run across the last root is closed by joining the last arc to the first.
  bool open = false;
  bool any_infeasible = false;
  for (std::size_t i = 0; i < count; ++i) {
    const Direction& from = roots[(i + count - 1) % count];
    const Direction& to = roots[i];
    if (!constraints.holds(arc_midpoint(from, to))) {
      open = false;
      any_infeasible = true;
    } else if (open) {
      result.arcs[result.count - 1].end = to;
    } else if (result.count < max_arcs) {
      result.arcs[result.count++] = {from, to, false};
      open = true;
    }
  }
  if (!any_infeasible) {
    result.count = 1;
    result.arcs[0] = {{1.0, 0.0}, {1.0, 0.0}, true};
  } else if (open && result.count > 1 && result.arcs[0].start.c == roots[count - 1].c &&
             result.arcs[0].start.s == roots[count - 1].s) {
    result.arcs[0].start = result.arcs[result.count - 1].start;
    --result.count;
  }
  return result;
}

std::optional<Direction> nearest_feasible(const ConstraintSet& constraints, const Direction& wanted) {
  if (constraints.holds(wanted)) return wanted;
  // The feasible set is closed and bounded by roots, so its point nearest an infeasible one is a root.
  Roots roots(constraints);
  roots.sort_by([&wanted](const Direction& d) { return -(d.c * wanted.c + d.s * wanted.s); });
  for (std::size_t i = 0; i < roots.size(); ++i) {
    if (constraints.holds(roots[i])) return roots[i];
  }
  return std::nullopt;
}

double arc_length(const Arc& arc) {
  if (arc.full) return 2 * pi;
  double length = angle_of(arc.end) - angle_of(arc.start);
  if (length < 0.0) length += 2 * pi;
  return length;
}

}  // namespace strider::motion::detail
