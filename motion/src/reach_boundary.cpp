#include "strider/motion/detail/reach_boundary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace strider::motion::detail {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double max_sample_spacing = 0.125;  // radians of hinge angle between samples, at most
constexpr double min_sample_spacing = 1e-3;   // and at least, but for a stretch's ends

double cross(const Direction& a, const Direction& b) { return a.c * b.s - a.s * b.c; }
double dot(const Direction& a, const Direction& b) { return a.c * b.c + a.s * b.s; }

// v seen from a frame turned by angle `a` about x, y or z: Rx(a)^T v, Ry(a)^T v, Rz(a)^T v.
glm::dvec3 unturned_x(const Direction& a, const glm::dvec3& v) { return {v.x, a.c * v.y + a.s * v.z, a.c * v.z - a.s * v.y}; }
glm::dvec3 unturned_y(const Direction& a, const glm::dvec3& v) { return {a.c * v.x - a.s * v.z, v.y, a.s * v.x + a.c * v.z}; }
glm::dvec3 unturned_z(const Direction& a, const glm::dvec3& v) { return {a.c * v.x + a.s * v.y, a.c * v.y - a.s * v.x, v.z}; }

glm::dvec3 any_perpendicular(const glm::dvec3& axis) {
  const glm::dvec3 other = std::abs(axis.x) < 0.9 ? glm::dvec3(1.0, 0.0, 0.0) : glm::dvec3(0.0, 1.0, 0.0);
  return glm::normalize(glm::cross(axis, other));
}

struct Ball {
  glm::dvec3 centre;
  double radius;
};

// Where R^T goal goes as one Euler angle (free_axis) turns within `range`, the other two fixed:
// centre + radius (cos a u + sin a v) at that angle a.
struct BoundaryArc {
  glm::dvec3 centre;
  glm::dvec3 axis;  // unit
  glm::dvec3 u;
  glm::dvec3 v;
  double radius;
  const AngleInterval* range;
  std::array<Direction, 3> fixed;  // the Euler angles; fixed[free_axis] is unused
  int free_axis;
};

struct BoundaryArcs {
  std::array<BoundaryArc, 24> arcs;
  std::size_t count = 0;

  // The arc of Rot(axis, a) start, a within `range`.
  void add(const glm::dvec3& axis, const glm::dvec3& start, const AngleInterval& range, std::array<Direction, 3> fixed,
           int free_axis) {
    BoundaryArc& arc = arcs[count++];
    arc.axis = axis;
    arc.centre = glm::dot(axis, start) * axis;
    const glm::dvec3 off_axis = start - arc.centre;
    arc.radius = glm::length(off_axis);
    arc.u = arc.radius > 1e-300 ? off_axis / arc.radius : any_perpendicular(axis);
    arc.v = glm::cross(axis, arc.u);
    arc.range = &range;
    arc.fixed = fixed;
    arc.free_axis = free_axis;
  }
};

// The two directions where a cos + b sin is extreme, or one when it is constant.
std::size_t extremes(double a, double b, const Direction& fallback, std::array<Direction, 2>& out) {
  const double length = std::sqrt(a * a + b * b);
  if (length < 1e-12) {
    out[0] = fallback;
    return 1;
  }
  out[0] = {a / length, b / length};
  out[1] = {-out[0].c, -out[0].s};
  return 2;
}

Direction some_angle_of(const AngleInterval& range) { return range.whole ? Direction{} : range.lower_end; }

// The edges of the box (two angles at limits) and the folds of its faces (one at a limit, the other
// where the third angle's turning axis sees t extreme), as paths of t = R^T goal.
BoundaryArcs boundary_arcs(const EulerBox& box, const glm::dvec3& goal) {
  const AngleInterval& x = box.angles[0];
  const AngleInterval& y = box.angles[1];
  const AngleInterval& z = box.angles[2];
  const std::array<Direction, 2> y_ends = {y.lower_end, y.upper_end};
  BoundaryArcs result;
  std::array<Direction, 2> found;
  // t = Rz(z)^T Ry(y)^T Rx(x)^T goal.
  for (const Direction& y_end : y_ends) {
    if (!z.whole) {
      for (const Direction& z_end : {z.lower_end, z.upper_end}) {  // x turns
        const glm::dvec3 axis = -unturned_z(z_end, unturned_y(y_end, {1.0, 0.0, 0.0}));
        result.add(axis, unturned_z(z_end, unturned_y(y_end, goal)), x, {Direction{}, y_end, z_end}, 0);
      }
    }
    if (!x.whole) {
      for (const Direction& x_end : {x.lower_end, x.upper_end}) {  // z turns
        result.add({0.0, 0.0, -1.0}, unturned_y(y_end, unturned_x(x_end, goal)), z, {x_end, y_end, Direction{}}, 2);
      }
    }
    // Face y at its limit: x where t's height along z is extreme, z turning.
    const std::size_t count = extremes(goal.z, -goal.y, some_angle_of(x), found);
    for (std::size_t i = 0; i < count; ++i) {
      if (!x.contains(found[i])) continue;
      result.add({0.0, 0.0, -1.0}, unturned_y(y_end, unturned_x(found[i], goal)), z, {found[i], y_end, Direction{}}, 2);
    }
  }
  if (!x.whole && !z.whole) {
    for (const Direction& x_end : {x.lower_end, x.upper_end}) {  // y turns
      for (const Direction& z_end : {z.lower_end, z.upper_end}) {
        result.add(-unturned_z(z_end, {0.0, 1.0, 0.0}), unturned_z(z_end, unturned_x(x_end, goal)), y,
                   {x_end, Direction{}, z_end}, 1);
      }
    }
  }
  if (!x.whole) {  // face x at its limit: y where t's height along z is extreme, z turning
    for (const Direction& x_end : {x.lower_end, x.upper_end}) {
      const glm::dvec3 turned = unturned_x(x_end, goal);
      const std::size_t count = extremes(turned.z, turned.x, some_angle_of(y), found);
      for (std::size_t i = 0; i < count; ++i) {
        if (!y.contains(found[i])) continue;
        result.add({0.0, 0.0, -1.0}, unturned_y(found[i], turned), z, {x_end, found[i], Direction{}}, 2);
      }
    }
  }
  if (!z.whole) {  // face z at its limit: x where t's height along y is extreme, y turning
    const std::size_t count = extremes(goal.y, goal.z, some_angle_of(x), found);
    for (const Direction& z_end : {z.lower_end, z.upper_end}) {
      for (std::size_t i = 0; i < count; ++i) {
        if (!x.contains(found[i])) continue;
        result.add(-unturned_z(z_end, {0.0, 1.0, 0.0}), unturned_z(z_end, unturned_x(found[i], goal)), y,
                   {found[i], Direction{}, z_end}, 1);
      }
    }
  }
  return result;
}

// |point - end(theta)|^2 along the hinge.
Harmonic square_distance(const EndCircle& end, const glm::dvec3& point) {
  const glm::dvec3 offset = end.centre - point;
  return {2.0 * end.radius * glm::dot(end.first, offset), 2.0 * end.radius * glm::dot(end.second, offset),
          glm::dot(offset, offset) + end.radius * end.radius};
}

// The squared distance from the end's centre at hinge angle theta to the nearest point of an arc's
// whole circle, and where on the circle that point is.
class CircleDistance {
 public:
  CircleDistance() = default;
  CircleDistance(const EndCircle& end, const BoundaryArc& arc) : radius_(arc.radius) {
    const glm::dvec3 offset = end.centre - arc.centre;
    const auto along = [&](const glm::dvec3& direction) {
      return Harmonic{end.radius * glm::dot(end.first, direction), end.radius * glm::dot(end.second, direction),
                      glm::dot(offset, direction)};
    };
    square_ = square_distance(end, arc.centre);
    height_ = along(arc.axis);
    u_ = along(arc.u);
    v_ = along(arc.v);
  }

  double at(const Direction& d) const { return sample(d).first; }

  // The squared distance and the end's distance from the arc's axis.
  std::pair<double, double> sample(const Direction& d) const {
    const double square = square_.at(d);
    const double height = height_.at(d);
    const double off_axis = std::sqrt(std::max(0.0, square - height * height));
    return {square + radius_ * radius_ - 2.0 * radius_ * off_axis, off_axis};
  }

  // d/dtheta, and d2/dtheta2 when asked.
  double slope(const Direction& d, double* curvature = nullptr) const {
    const double square = square_.at(d);
    const double height = height_.at(d);
    const double off_axis = std::max(square - height * height, 1e-300);
    const double root = std::sqrt(off_axis);
    const double square_slope = square_.slope(d);
    const double height_slope = height_.slope(d);
    const double off_axis_slope = square_slope - 2.0 * height * height_slope;
    if (curvature) {
      const double square_curve = square_.c - square;
      const double height_curve = height_.c - height;
      const double off_axis_curve = square_curve - 2.0 * (height_slope * height_slope + height * height_curve);
      *curvature = square_curve - radius_ * (off_axis_curve / root - 0.5 * off_axis_slope * off_axis_slope / (off_axis * root));
    }
    return square_slope - radius_ * off_axis_slope / root;
  }

  // Where on the arc's circle the nearest point is, as a direction of its free angle.
  Direction foot(const Direction& d) const { return {u_.at(d), v_.at(d)}; }

 private:
  double radius_ = 0.0;
  Harmonic square_;  // |end - arc centre|^2
  Harmonic height_;  // (end - arc centre) . axis
  Harmonic u_;
  Harmonic v_;
};

// A sample of the distance along the hinge: its angle, direction and squared distance.
struct Sample {
  double angle;
  double value;
  double c;  // the angle's cosine and sine, unset until assigned, as samples are many
  double s;
  Direction direction() const { return {c, s}; }
};

// A minimum of f between two samples, the slope at `lower_end` being negative: a safeguarded Newton
// search for a zero slope, from the middle.
Direction minimum_between(const CircleDistance& f, const Sample& lower_end, const Sample& upper_end) {
  double lower = lower_end.angle;
  double upper = upper_end.angle;
  double angle = 0.5 * (lower + upper);
  Direction at = direction_of(angle);
  for (int step = 0; step < 30; ++step) {
    double curvature = 0.0;
    const double slope = f.slope(at, &curvature);
    (slope < 0.0 ? lower : upper) = angle;
    double next = curvature > 0.0 ? angle - slope / curvature : 0.5 * (lower + upper);
    if (!(next > lower && next < upper)) next = 0.5 * (lower + upper);
    const bool converged = std::abs(next - angle) < 1e-10;
    angle = next;
    at = direction_of(angle);
    if (converged) break;
  }
  return at;
}

// d turned by a small angle (at most max_sample_spacing), by the sine and cosine series.
Direction turned(const Direction& d, double angle) {
  const double square = angle * angle;
  const double c = 1.0 - square / 2.0 * (1.0 - square / 12.0 * (1.0 - square / 30.0));
  const double s = angle * (1.0 - square / 6.0 * (1.0 - square / 20.0 * (1.0 - square / 42.0)));
  const Direction next{d.c * c - d.s * s, d.s * c + d.c * s};
  const double norm = 1.5 - 0.5 * (next.c * next.c + next.s * next.s);  // back onto the circle
  return {next.c * norm, next.s * norm};
}

struct Candidate {
  double squared = std::numeric_limits<double>::infinity();
  std::array<Direction, 3> euler{};
  Direction hinge;
};

// Stretches of the hinge angle, radians.
struct Stretch {
  double lower;
  double upper;
  Direction lower_end;
  Direction upper_end;
};

// Unset until near_stretches fills them: the search keeps one for each hinge interval.
struct Stretches {
  std::array<Stretch, 4> items;
  std::array<Ball, 4> balls;  // around the end's centre along each stretch
  std::size_t count;

  // A window of angles, within the hinge angles of `within`.
  void add_within(const Stretch& window, const AngleInterval& within) {
    if (within.whole) {
      items[count++] = window;
      return;
    }
    const double shift = 2 * pi * std::ceil((within.lower - window.upper) / (2 * pi));
    for (double offset : {shift, shift + 2 * pi}) {
      const bool from_window = window.lower + offset > within.lower;
      const bool to_window = window.upper + offset < within.upper;
      Stretch piece{from_window ? window.lower + offset : within.lower, to_window ? window.upper + offset : within.upper,
                    from_window ? window.lower_end : within.lower_end, to_window ? window.upper_end : within.upper_end};
      if (piece.lower <= piece.upper && count < items.size()) items[count++] = piece;
    }
  }
};

// The least of a harmonic within the hinge angles `hinges`, and where.
std::pair<double, Direction> least_within(const Harmonic& h, const AngleInterval& hinges) {
  const double amplitude = std::sqrt(h.a * h.a + h.b * h.b);
  const Direction lowest = amplitude > 0.0 ? Direction{-h.a / amplitude, -h.b / amplitude} : some_angle_of(hinges);
  if (hinges.contains(lowest)) return {h.c - amplitude, lowest};
  const double at_lower = h.at(hinges.lower_end);
  const double at_upper = h.at(hinges.upper_end);
  return at_lower <= at_upper ? std::pair{at_lower, hinges.lower_end} : std::pair{at_upper, hinges.upper_end};
}

class Search {
 public:
  Search(const EndCircle& end, const glm::dvec3& goal, double upper_bound)
      : end_(end), goal_(goal), goal_distance_(glm::length(goal)), reach_square_(square_distance(end, glm::dvec3(0.0))) {
    best_.squared = upper_bound * upper_bound;
    reach_amplitude_ = std::sqrt(reach_square_.a * reach_square_.a + reach_square_.b * reach_square_.b);
    reach_phase_ = std::atan2(reach_square_.b, reach_square_.a);
    reach_phase_direction_ =
        reach_amplitude_ > 0.0 ? Direction{reach_square_.a / reach_amplitude_, reach_square_.b / reach_amplitude_} : Direction{};
    near_for_.fill(std::numeric_limits<double>::quiet_NaN());
  }

  // A corner of the box: t fixed, the hinge angle nearest it.
  void corner(const std::array<Direction, 3>& euler) {
    const glm::dvec3 t = unturned_z(euler[2], unturned_y(euler[1], unturned_x(euler[0], goal_)));
    const Harmonic square = square_distance(end_, t);
    for (std::size_t i = 0; i < end_.hinge_count; ++i) {
      const auto [least, hinge] = least_within(square, end_.hinges[i]);
      consider(least, euler, hinge);
    }
  }

  // The hinge angles at which the end is as far from the root as the goal, or as near to that as
  // the hinge allows: where the nearest pose usually is.
  void set_probes() {
    probe_count_ = 0;
    const double amplitude = reach_amplitude_;
    if (amplitude > 1e-12 * reach_square_.c) {
      const double k = std::clamp((goal_distance_ * goal_distance_ - reach_square_.c) / amplitude, -1.0, 1.0);
      const double off = std::acos(k);
      for (double angle : {reach_phase_ + off, reach_phase_ - off}) {
        const Direction d = direction_of(angle);
        for (std::size_t i = 0; i < end_.hinge_count; ++i) {
          const AngleInterval& hinges = end_.hinges[i];
          if (hinges.contains(d)) {
            probes_[probe_count_++] = d;
          } else {
            probes_[probe_count_++] = hinges.lower_end;
            probes_[probe_count_++] = hinges.upper_end;
          }
          if (probe_count_ + 2 > probes_.size()) return;
        }
      }
    } else {
      probes_[probe_count_++] = some_angle_of(end_.hinges[0]);
    }
  }

  // The arc at the probes; returns the least squared distance, whether or not its foot is on the arc.
  double probe(const BoundaryArc& arc, const CircleDistance& distance) {
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < probe_count_; ++i) {
      const double value = distance.at(probes_[i]);
      least = std::min(least, value);
      if (value < best_.squared) {
        const Direction foot = distance.foot(probes_[i]);
        if (arc.range->contains(foot)) consider(value, angles_at(arc, foot), probes_[i]);
      }
    }
    return least;
  }

  void arc(const BoundaryArc& arc, const CircleDistance& distance) {
    for (std::size_t i = 0; i < end_.hinge_count; ++i) {
      const Stretches& near = near_stretches(i);
      for (std::size_t k = 0; k < near.count; ++k) {
        const Ball& ball = near.balls[k];
        const double bound = std::sqrt(square_distance_to(arc, ball.centre)) - ball.radius;
        if (bound > 0.0 && bound * bound >= best_.squared) continue;
        along_hinge(arc, distance, near.items[k]);
      }
    }
  }

  const Candidate& best() const { return best_; }

 private:
  // The Euler angles of the arc's point at `foot`, a direction of its free angle of any length.
  static std::array<Direction, 3> angles_at(const BoundaryArc& arc, const Direction& foot) {
    std::array<Direction, 3> euler = arc.fixed;
    const double length = std::sqrt(foot.c * foot.c + foot.s * foot.s);
    euler[arc.free_axis] = length > 0.0 ? Direction{foot.c / length, foot.s / length} : some_angle_of(*arc.range);
    return euler;
  }

  void consider(double squared, const std::array<Direction, 3>& euler, const Direction& hinge) {
    if (squared < best_.squared) best_ = {squared, euler, hinge};
  }

  // The hinge angles of interval i at which the end is no farther from the goal's sphere than the
  // best distance yet: only there can a point of the sphere be nearer. Kept until the best changes.
  const Stretches& near_stretches(std::size_t i) {
    if (near_for_[i] == best_.squared) return near_[i];
    near_for_[i] = best_.squared;
    Stretches& result = near_[i];
    result.count = 0;
    const AngleInterval& hinges = end_.hinges[i];
    const double best = std::sqrt(best_.squared);
    const double nearest = std::max(0.0, goal_distance_ - best);
    const double farthest = goal_distance_ + best;
    const Stretch whole{hinges.whole ? -pi : hinges.lower, hinges.whole ? pi : hinges.upper,
                        hinges.whole ? Direction{-1.0, 0.0} : hinges.lower_end, hinges.whole ? Direction{-1.0, 0.0} : hinges.upper_end};
    if (!std::isfinite(best) || reach_amplitude_ < 1e-12 * reach_square_.c) {
      const double reach = std::sqrt(reach_square_.c);
      if (!std::isfinite(best) || (reach >= nearest && reach <= farthest)) result.items[result.count++] = whole;
      return with_balls(result);
    }
    // reach^2 = c0 + amplitude cos(theta - phase), between nearest^2 and farthest^2.
    const double highest = (farthest * farthest - reach_square_.c) / reach_amplitude_;
    const double lowest = (nearest * nearest - reach_square_.c) / reach_amplitude_;
    if (highest < -1.0 || lowest > 1.0) return result;  // no stretch
    const auto off_phase = [this](double angle, double cosine, double sign) {
      const double sine = sign * std::sqrt(std::max(0.0, 1.0 - cosine * cosine));
      const Direction& phase = reach_phase_direction_;
      return std::pair{reach_phase_ + sign * angle, Direction{phase.c * cosine - phase.s * sine, phase.s * cosine + phase.c * sine}};
    };
    const double inner = highest >= 1.0 ? 0.0 : std::acos(highest);
    const double outer = lowest <= -1.0 ? pi : std::acos(lowest);
    const auto [inner_after, inner_after_end] = off_phase(inner, std::min(1.0, highest), 1.0);
    const auto [inner_before, inner_before_end] = off_phase(inner, std::min(1.0, highest), -1.0);
    const auto [outer_after, outer_after_end] = off_phase(outer, std::max(-1.0, lowest), 1.0);
    const auto [outer_before, outer_before_end] = off_phase(outer, std::max(-1.0, lowest), -1.0);
    if (inner == 0.0) {
      result.add_within({outer_before, outer_after, outer_before_end, outer_after_end}, hinges);
    } else if (outer == pi) {
      result.add_within({inner_after, inner_before + 2 * pi, inner_after_end, inner_before_end}, hinges);
    } else {
      result.add_within({inner_after, outer_after, inner_after_end, outer_after_end}, hinges);
      result.add_within({outer_before, inner_before, outer_before_end, inner_before_end}, hinges);
    }
    return with_balls(result);
  }

  Stretches& with_balls(Stretches& stretches) const {
    for (std::size_t k = 0; k < stretches.count; ++k) stretches.balls[k] = end_ball(stretches.items[k]);
    return stretches;
  }

  // The ball around the end's centre along a stretch.
  Ball end_ball(const Stretch& stretch) const {
    const double half = 0.5 * (stretch.upper - stretch.lower);
    if (half >= 0.5 * pi) return {end_.centre, end_.radius};
    const Direction sum{stretch.lower_end.c + stretch.upper_end.c, stretch.lower_end.s + stretch.upper_end.s};
    const double length = std::sqrt(sum.c * sum.c + sum.s * sum.s);
    const Direction middle = length > 0.0 ? Direction{sum.c / length, sum.s / length} : stretch.lower_end;
    const double half_cos = 0.5 * length;  // |lower + upper| = 2 cos(half)
    const double half_sin = std::sqrt(std::max(0.0, 1.0 - half_cos * half_cos));
    return {end_.centre + end_.radius * half_cos * (middle.c * end_.first + middle.s * end_.second), end_.radius * half_sin};
  }

  // The squared distance from a point to an arc.
  static double square_distance_to(const BoundaryArc& arc, const glm::dvec3& point) {
    const glm::dvec3 offset = point - arc.centre;
    const Direction foot{glm::dot(offset, arc.u), glm::dot(offset, arc.v)};
    if (arc.range->contains(foot)) {
      const double height = glm::dot(offset, arc.axis);
      const double off_axis = std::sqrt(foot.c * foot.c + foot.s * foot.s) - arc.radius;
      return height * height + off_axis * off_axis;
    }
    const auto end_at = [&](const Direction& d) { return arc.centre + arc.radius * (d.c * arc.u + d.s * arc.v); };
    const glm::dvec3 to_lower = point - end_at(arc.range->lower_end);
    const glm::dvec3 to_upper = point - end_at(arc.range->upper_end);
    return std::min(glm::dot(to_lower, to_lower), glm::dot(to_upper, to_upper));
  }

  // The arc against a stretch of hinge angles: the local minima of samples, each refined.
  void along_hinge(const BoundaryArc& arc, const CircleDistance& distance, const Stretch& stretch) {
    const std::size_t count = sample(arc, distance, stretch);
    for (std::size_t k = 0; k < count; ++k) {
      const Sample& sample = samples_[k];
      const Sample& below = samples_[k > 0 ? k - 1 : k];
      const Sample& above = samples_[k + 1 < count ? k + 1 : k];
      if (below.value < sample.value || above.value < sample.value) continue;
      // Within the neighbours the distance falls by at most the end's speed times the spacing.
      const double reach_speed = end_.radius * std::max(sample.angle - below.angle, above.angle - sample.angle);
      const double lowest = 0.5 * (std::sqrt(sample.value) + std::sqrt(std::min(below.value, above.value)) - reach_speed);
      if (lowest > 0.0 && lowest * lowest >= best_.squared) continue;
      // The minimum is on the side the distance falls to, if it falls at all.
      const double slope = distance.slope(sample.direction());
      const Sample& toward = slope < 0.0 ? above : below;
      Direction hinge = sample.direction();
      if (slope < 0.0 && &toward != &sample) hinge = minimum_between(distance, sample, toward);
      if (slope > 0.0 && &toward != &sample) hinge = minimum_between(distance, toward, sample);
      const Direction foot = distance.foot(hinge);
      if (arc.range->contains(foot)) consider(distance.at(hinge), angles_at(arc, foot), hinge);
    }
  }

  // Samples the distance along a stretch into samples_, returning how many: on the fixed grid of
  // the hinge angle (its directions from a table) and at the stretch's ends, and finer between two
  // where the distance bends more sharply. It does where the end passes near the arc's axis and
  // the nearest point swings round: at the scale of the end's distance from the axis, or of the
  // arc's radius, of which a quarter is kept between samples.
  std::size_t sample(const BoundaryArc& arc, const CircleDistance& distance, const Stretch& stretch) {
    const double per_unit = end_.radius > 0.0 ? 0.25 / end_.radius : 0.0;
    std::size_t count = 0;
    double last_off_axis = 0.0;
    const auto add = [&](double angle, const Direction& at) {
      const auto [value, off_axis] = distance.sample(at);
      if (count > 0) {
        const Sample& previous = samples_[count - 1];
        const double wanted = per_unit * std::max(arc.radius, std::min(off_axis, last_off_axis));
        const double gap = angle - previous.angle;
        if (wanted < gap) {
          const double pieces = std::min(std::ceil(gap / std::max(wanted, min_sample_spacing)), 64.0);
          const double step = gap / pieces;
          Direction between = previous.direction();
          for (double piece = 1.0; piece < pieces && count + 2 < samples_.size(); piece += 1.0) {
            between = turned(between, step);
            samples_[count++] = {previous.angle + step * piece, distance.sample(between).first, between.c, between.s};
          }
        }
      }
      last_off_axis = off_axis;
      if (count < samples_.size()) samples_[count++] = {angle, value, at.c, at.s};
    };
    add(stretch.lower, stretch.lower_end);
    const double spacing = 2 * pi / static_cast<double>(grid_size);
    const auto first = static_cast<long>(std::floor((stretch.lower + pi) / spacing)) + 1;
    for (long step = first;; ++step) {
      const double angle = -pi + spacing * static_cast<double>(step);
      if (angle >= stretch.upper) break;
      const long index = step % static_cast<long>(grid_size);
      add(angle, grid_[static_cast<std::size_t>(index < 0 ? index + static_cast<long>(grid_size) : index)]);
    }
    if (stretch.upper > stretch.lower) add(stretch.upper, stretch.upper_end);
    return count;
  }

  const EndCircle& end_;
  glm::dvec3 goal_;
  double goal_distance_;
  Harmonic reach_square_;  // |end|^2 along the hinge
  double reach_amplitude_;
  double reach_phase_;
  Direction reach_phase_direction_;
  std::array<Stretches, max_arcs> near_;
  std::array<double, max_arcs> near_for_{};  // the best squared distance near_ was found for
  static constexpr std::size_t grid_size = 64;
  static_assert(2.0 * pi / grid_size <= max_sample_spacing);
  static const std::array<Direction, grid_size> grid_;
  std::array<Sample, 256> samples_;
  std::array<Direction, 8> probes_;
  std::size_t probe_count_ = 0;
  Candidate best_;
};

const std::array<Direction, Search::grid_size> Search::grid_ = [] {
  std::array<Direction, grid_size> grid;
  for (std::size_t k = 0; k < grid_size; ++k) grid[k] = direction_of(-pi + 2 * pi * static_cast<double>(k) / grid_size);
  return grid;
}();

}  // namespace

AngleInterval AngleInterval::whole_circle() {
  AngleInterval interval = between(-pi, pi);
  interval.whole = true;
  return interval;
}

AngleInterval AngleInterval::between(double lower, double upper) {
  AngleInterval interval;
  interval.lower = lower;
  interval.upper = upper;
  interval.lower_end = direction_of(lower);
  interval.upper_end = direction_of(upper);
  interval.middle = direction_of(0.5 * (lower + upper));
  interval.whole = upper - lower >= 2 * pi - 1e-12;
  return interval;
}

bool AngleInterval::contains(const Direction& d) const {
  if (whole) return true;
  const double slack = -1e-12 * (std::abs(d.c) + std::abs(d.s));
  const bool after_lower = cross(lower_end, d) >= slack;
  const bool before_upper = cross(d, upper_end) >= slack;
  if (upper - lower > pi) return after_lower || before_upper;
  return after_lower && before_upper && dot(middle, d) >= slack;
}

EulerBox EulerBox::of(const JointLimits& limits) {
  EulerBox box;
  for (const int axis : {0, 2}) {
    const auto& range = limits.per_axis[axis];
    box.angles[axis] = range ? AngleInterval::between(range->lower, range->upper) : AngleInterval::whole_circle();
  }
  const auto& y = limits.per_axis[1];
  const auto on_branch = [](double angle) { return std::clamp(angle, -pi / 2, pi / 2); };
  box.angles[1] = y ? AngleInterval::between(on_branch(y->lower), on_branch(y->upper)) : AngleInterval::between(-pi / 2, pi / 2);
  return box;
}

EndCircle EndCircle::of(const glm::dvec3& upper, const glm::dvec3& lower, const glm::dvec3& axis, const ArcSet& hinges) {
  EndCircle circle;
  const glm::dvec3 along = glm::dot(axis, lower) * axis;
  circle.centre = upper + along;
  circle.radius = glm::length(lower - along);
  circle.first = circle.radius > 1e-300 ? (lower - along) / circle.radius : any_perpendicular(axis);
  circle.second = glm::cross(axis, circle.first);
  for (std::size_t i = 0; i < hinges.count; ++i) {
    const Arc& arc = hinges.arcs[i];
    const double start = arc.full ? -pi : angle_of(arc.start);
    const AngleInterval interval = arc.full ? AngleInterval::whole_circle() : AngleInterval::between(start, start + arc_length(arc));
    circle.hinges[circle.hinge_count] = interval;
    ++circle.hinge_count;
  }
  return circle;
}

std::optional<BoundaryPose> nearest_boundary_pose(const EulerBox& root, const EndCircle& end, const glm::dvec3& goal,
                                                  double upper_bound) {
  if (end.hinge_count == 0) return std::nullopt;
  Search search(end, goal, upper_bound);
  const AngleInterval& x = root.angles[0];
  const AngleInterval& y = root.angles[1];
  const AngleInterval& z = root.angles[2];
  if (!x.whole && !z.whole) {
    for (const Direction& x_end : {x.lower_end, x.upper_end}) {
      for (const Direction& y_end : {y.lower_end, y.upper_end}) {
        for (const Direction& z_end : {z.lower_end, z.upper_end}) search.corner({x_end, y_end, z_end});
      }
    }
  }
  const BoundaryArcs arcs = boundary_arcs(root, goal);
  // Most promising first, so that the best distance soon rules out the rest.
  std::array<CircleDistance, 24> distances;
  std::array<std::pair<double, std::size_t>, 24> order;
  search.set_probes();
  for (std::size_t i = 0; i < arcs.count; ++i) {
    distances[i] = CircleDistance(end, arcs.arcs[i]);
    order[i] = {search.probe(arcs.arcs[i], distances[i]), i};
  }
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(arcs.count));
  for (std::size_t i = 0; i < arcs.count; ++i) search.arc(arcs.arcs[order[i].second], distances[order[i].second]);
  const Candidate& best = search.best();
  if (!(best.squared < upper_bound * upper_bound)) return std::nullopt;
  BoundaryPose pose;
  for (int axis = 0; axis < 3; ++axis) pose.root_euler[axis] = angle_of(best.euler[axis]);
  pose.hinge_angle = angle_of(best.hinge);
  pose.distance = std::sqrt(std::max(0.0, best.squared));
  return pose;
}

}  // namespace strider::motion::detail
