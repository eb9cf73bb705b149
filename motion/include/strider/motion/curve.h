#pragma once
// Curves in space: piecewise cubics through knots, with arc-length parameterisation (thesis 4.1).
//
// A Curve of n knots is n-1 cubic pieces; piece k runs from knot k (u = k) to knot k+1 (u = k+1), so
// the parameter u is in [0, n-1]. Pieces are built as cubic Hermite pieces from a tangent dP/du at
// each end; the factories differ only in how they choose those tangents.
//
// End rule (cardinal, kochanek_bartels): the knots before the first and after the last are phantoms
// reflected through the end knots, p[-1] = 2 p[0] - p[1] and p[n] = 2 p[n-1] - p[n-2], so an end
// tangent follows the end chord: (1 - tension) (p[1] - p[0]) for a cardinal spline.
//
// Arc length is integrated once, at construction, by adaptive Gauss-Legendre quadrature of the speed
// |dP/du| into a table of parameter intervals (at least 16 per piece) and their cumulative lengths,
// accurate to about 1e-12 of the curve's length. A length is turned back into a parameter by a look-up
// in that table, a first guess from the speeds at the interval's ends, and a Newton iteration on the
// interval, safeguarded by bisection; mostly one integration of the speed per query.
//
// Queries allocate nothing; only the factories do. A Curve is an immutable value: copy it freely and
// read it from any number of threads at once.

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <glm/ext/vector_double1.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "strider/motion/result.h"

namespace strider::motion {

template <int N>
using CurvePoint = glm::vec<N, double>;

// Kochanek-Bartels shape of one knot. With all three 0 the spline is Catmull-Rom. Tension 1 stops
// the curve at the knot (zero tangent); bias > 0 leans the tangent towards the incoming chord
// (overshoot), < 0 towards the outgoing one; continuity != 0 gives the knot different incoming and
// outgoing tangents, a corner at 1 or -1. See Curve::kochanek_bartels for the formulas.
struct KnotShape {
  double tension = 0.0, continuity = 0.0, bias = 0.0;
};

namespace detail {

template <int N>
bool is_finite(const CurvePoint<N>& p) {
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(p[i])) return false;
  }
  return true;
}

// One cubic piece in power form, P(x) = ((a x + b) x + c) x + d, x in [0, 1].
template <int N>
struct CubicPiece {
  using Point = CurvePoint<N>;
  Point a{0.0}, b{0.0}, c{0.0}, d{0.0};

  // From p0 to p1 with end tangents m0, m1 (dP/dx).
  static CubicPiece hermite(const Point& p0, const Point& p1, const Point& m0, const Point& m1) {
    return {2.0 * (p0 - p1) + m0 + m1, 3.0 * (p1 - p0) - 2.0 * m0 - m1, m0, p0};
  }
  static CubicPiece line(const Point& p0, const Point& p1) { return {Point(0.0), Point(0.0), p1 - p0, p0}; }

  Point at(double x) const { return ((a * x + b) * x + c) * x + d; }
  Point derivative(double x) const { return (3.0 * a * x + 2.0 * b) * x + c; }
  Point second_derivative(double x) const { return 6.0 * a * x + 2.0 * b; }
  Point third_derivative() const { return 6.0 * a; }
  // Constant speed |c|: a straight segment traversed uniformly (or a single point).
  bool is_linear() const { return a == Point(0.0) && b == Point(0.0); }
};

}  // namespace detail

// Errors of every factory: fewer than 2 knots; a non-finite knot, tangent, shape or tension; other
// than one tangent or shape per knot; a curve whose length overflows.
template <int N>
class Curve {
 public:
  using Point = CurvePoint<N>;

  // Thesis 4.3-4.5: the tangent at knot k is (1 - tension) / 2 (p[k+1] - p[k-1]). Tension 0 is
  // Catmull-Rom, 1 gives zero tangents.
  static Result<Curve, std::string> cardinal(std::span<const Point> knots, double tension = 0.0);
  // One shape per knot; with in = p[k] - p[k-1], out = p[k+1] - p[k] and (t, c, b) knot k's shape,
  // the tangent leaving knot k is (1-t)(1-c)(1+b)/2 in + (1-t)(1+c)(1-b)/2 out and the tangent
  // arriving at it (1-t)(1+c)(1+b)/2 in + (1-t)(1-c)(1-b)/2 out.
  static Result<Curve, std::string> kochanek_bartels(std::span<const Point> knots, std::span<const KnotShape> shapes);
  // `tangents` are dP/du at the knots, one per knot.
  static Result<Curve, std::string> hermite(std::span<const Point> knots, std::span<const Point> tangents);
  // Straight segments between consecutive knots, each traversed at constant speed (the thesis's Line).
  static Result<Curve, std::string> polyline(std::span<const Point> knots);

  std::size_t knot_count() const { return pieces_.size() + 1; }

  // u is clamped to [0, knot_count() - 1]. At an interior knot, derivative is the leaving piece's.
  Point at(double u) const;
  Point derivative(double u) const;  // dP/du

  double length() const { return knot_lengths_.back(); }
  // Arc length from knot 0 to `knot`, which is clamped to the last knot.
  double length_to_knot(std::size_t knot) const;
  // Arc length from u = 0 to `u`, u clamped as by at().
  double length_to_parameter(double u) const;
  // The parameter at arc length `s` from knot 0, s clamped to [0, length()]. Where a stretch of the
  // curve has zero length, the smallest such parameter.
  double parameter_at_length(double s) const;
  Point at_length(double s) const;
  // The unit direction of travel at arc length s. Where the curve stops (zero speed, as at the knots
  // of a spline of tension 1), the direction in which it moves on: leaving that point, or arriving at
  // the end of the curve; the zero vector only if the whole curve is a single point.
  Point tangent_at_length(double s) const;
  // at_length(s) and tangent_at_length(s) together, for one search of the parameter.
  struct PointAndTangent {
    Point point;
    Point tangent;
  };
  PointAndTangent point_and_tangent_at_length(double s) const;
  // Fills `out` with points equally spaced in arc length from the start to the end, both included
  // (thesis fig. 4.5). One point is the start; none, nothing.
  void sample_equally(std::span<Point> out) const;

  // The heap bytes the curve holds: its pieces and arc-length tables, not the object itself.
  std::size_t memory_bytes() const {
    return pieces_.capacity() * sizeof(pieces_[0]) + arc_table_.capacity() * sizeof(ArcSample) +
           (knot_lengths_.capacity() + final_newton_steps_.capacity()) * sizeof(double);
  }

 private:
  struct ArcSample {  // where a table interval starts
    std::size_t piece = 0;
    double x = 0.0;
    double s = 0.0;          // the arc length from u = 0 to here
    double speed = 0.0;      // |dP/dx| here, on `piece`
    double end_speed = 0.0;  // |dP/dx| at the interval's end, on `piece`
  };
  struct Location {
    std::size_t piece = 0;
    double x = 0.0;  // in [0, 1] along the piece
  };

  Curve(std::vector<detail::CubicPiece<N>> pieces, double length_estimate);
  static Result<Curve, std::string> from_pieces(std::vector<detail::CubicPiece<N>> pieces);
  static Result<Curve, std::string> from_tangents(std::span<const Point> knots, std::span<const Point> leaving,
                                                  std::span<const Point> arriving);

  Location locate(double u) const;
  void tabulate(double tolerance);
  double solve_within(std::size_t interval, double s) const;
  static double first_guess(const ArcSample& start, double x_end, double span, double target);
  Point direction_near(double u) const;

  std::vector<detail::CubicPiece<N>> pieces_;
  std::vector<ArcSample> arc_table_;  // table intervals in order, closed by a sample at the end
  std::vector<double> knot_lengths_;
  double newton_tolerance_ = 0.0;  // in arc length
  // Per piece: a Newton step this short (in x) leaves an error within newton_tolerance_.
  std::vector<double> final_newton_steps_;
};

extern template class Curve<1>;
extern template class Curve<2>;
extern template class Curve<3>;

}  // namespace strider::motion
