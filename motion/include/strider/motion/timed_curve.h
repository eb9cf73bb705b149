#pragma once
// Values over time, from keys at strictly increasing times: a TimedCurve of points, the distance
// travelled along a path (the thesis's kinetic spline, S(t) or V(t)), the double interpolant that
// moves along a path by that distance (thesis 4.1), and a track of rotations.
//
// Between its first and last key a track interpolates; outside it holds the end key's value (and a
// derivative or velocity is zero there). Time is in seconds. Queries allocate nothing; only the
// factories do. Every type here is an immutable value: copy it freely and read it from any number of
// threads at once.

#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "strider/motion/curve.h"
#include "strider/motion/result.h"

namespace strider::motion {

// Piece i runs from key i to key i+1. Errors of every factory: fewer than 2 keys, a count of values
// other than one per time, a non-finite time or value, times not strictly increasing.
template <int N>
class TimedCurve {
 public:
  using Point = CurvePoint<N>;

  // Cardinal spline with tangents for unevenly spaced keys: with p, t the keys' values and times,
  // dP/dt at key i is (1 - tension) (p[i+1] - p[i-1]) / (t[i+1] - t[i-1]), the thesis's 4.3 when the
  // keys are evenly spaced. End rule: phantom keys reflected through the end keys in value and time,
  // so the end tangents are (1 - tension) times the end chords' slopes.
  static Result<TimedCurve, std::string> cardinal(std::span<const double> times, std::span<const Point> values,
                                                  double tension = 0.0);
  static Result<TimedCurve, std::string> linear(std::span<const double> times, std::span<const Point> values);
  // `derivatives` are dP/dt at the keys, one per key.
  static Result<TimedCurve, std::string> hermite(std::span<const double> times, std::span<const Point> values,
                                                 std::span<const Point> derivatives);

  Point at(double time) const;          // held constant outside [start_time, end_time]
  Point derivative(double time) const;  // d/dt; zero outside; at an interior key the leaving piece's
  double start_time() const { return times_.front(); }
  double end_time() const { return times_.back(); }
  // The heap bytes the curve holds: its keys' times and pieces, not the object itself.
  std::size_t memory_bytes() const { return times_.capacity() * sizeof(double) + pieces_.capacity() * sizeof(pieces_[0]); }

 private:
  TimedCurve(std::vector<double> times, std::vector<detail::CubicPiece<N>> pieces);
  static TimedCurve from_derivatives(std::span<const double> times, std::span<const Point> values,
                                     std::span<const Point> derivatives);

  std::vector<double> times_;
  std::vector<detail::CubicPiece<N>> pieces_;  // in x = (time - times_[i]) / (times_[i+1] - times_[i])
};

extern template class TimedCurve<1>;
extern template class TimedCurve<2>;
extern template class TimedCurve<3>;

// The distance travelled along a path over time, S(t), in model units.
class DistanceCurve {
 public:
  static DistanceCurve from_distance(TimedCurve<1> distance);
  // V(t) linear between the keys (the thesis's Line), integrated exactly: S is piecewise quadratic,
  // S(start_time) = 0. Errors: as TimedCurve's, for velocities.
  static Result<DistanceCurve, std::string> from_velocity(std::span<const double> times,
                                                          std::span<const double> velocities);

  double distance(double time) const { return distance_.at(time).x; }
  double velocity(double time) const { return distance_.derivative(time).x; }  // dS/dt
  double start_time() const { return distance_.start_time(); }
  double end_time() const { return distance_.end_time(); }
  std::size_t memory_bytes() const { return distance_.memory_bytes(); }  // heap bytes, as TimedCurve's

 private:
  explicit DistanceCurve(TimedCurve<1> distance) : distance_(std::move(distance)) {}

  TimedCurve<1> distance_;
};

// Thesis 4.1: the point of the path at arc length S(t), so that the path fixes where the object goes
// and the distance curve how fast.
class DoubleInterpolant {
 public:
  DoubleInterpolant(Curve<3> path, DistanceCurve distance) : path_(std::move(path)), distance_(std::move(distance)) {}

  // S(time) clamped to [0, path().length()].
  CurvePoint<3> position(double time) const { return path_.at_length(distance_.distance(time)); }
  // The unit direction of the path there (Curve::tangent_at_length), e.g. to face along it.
  CurvePoint<3> direction(double time) const { return path_.tangent_at_length(distance_.distance(time)); }
  const Curve<3>& path() const { return path_; }
  const DistanceCurve& distance() const { return distance_; }

 private:
  Curve<3> path_;
  DistanceCurve distance_;
};

// Orientations over time. Keys are taken the shorter way: each key is flipped to the same
// hemisphere as the one before it. slerp turns at constant angular velocity between keys; squad
// (Shoemake's spherical quadrangle) is smooth through the keys, its inner quadrangle points chosen
// for the keys' uneven spacing so that angular velocity is continuous at interior keys, like the
// TimedCurve cardinal tangents above with tension 0: in log space (q[i]^-1 q[j]) the tangent at key
// i is (log(q[i]^-1 q[i+1]) - log(q[i]^-1 q[i-1])) / (t[i+1] - t[i-1]). The end keys are their own
// quadrangle points (the end rule of phantom keys reflected through them).
class RotationTrack {
 public:
  enum class Interpolation { slerp, squad };

  // Errors: as TimedCurve's, for rotations, and a rotation that is not a unit quaternion (beyond 1e-6).
  static Result<RotationTrack, std::string> make(std::span<const double> times, std::span<const glm::dquat> rotations,
                                                 Interpolation interpolation);

  glm::dquat at(double time) const;  // unit; held constant outside [start_time, end_time]
  double start_time() const { return times_.front(); }
  double end_time() const { return times_.back(); }

 private:
  RotationTrack(std::vector<double> times, std::vector<glm::dquat> keys, Interpolation interpolation);

  std::vector<double> times_;
  std::vector<glm::dquat> keys_;      // unit, each in the hemisphere of the one before
  std::vector<glm::dquat> controls_;  // squad's inner quadrangle points, one per key; empty for slerp
  Interpolation interpolation_;
};

}  // namespace strider::motion
