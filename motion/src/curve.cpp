#include "strider/motion/curve.h"

#include <algorithm>
#include <array>
#include <optional>

#include <glm/geometric.hpp>

namespace strider::motion {
namespace {

template <int N>
using Piece = detail::CubicPiece<N>;

// Gauss-Legendre, 5 points on [-1, 1]: exact for polynomials up to degree 9.
constexpr std::array<double, 5> gauss_nodes = {-0.906179845938663992797626878299, -0.538469310105683091036314420700,
                                               0.0, 0.538469310105683091036314420700,
                                               0.906179845938663992797626878299};
constexpr std::array<double, 5> gauss_weights = {0.236926885056189087514264040720, 0.478628670499366468041291514836,
                                                 0.568888888888888888888888888889, 0.478628670499366468041291514836,
                                                 0.236926885056189087514264040720};

constexpr int min_table_depth = 4;  // at least 16 table intervals per piece: close first guesses
constexpr int max_table_depth = 30;
constexpr double table_tolerance = 1e-13;   // per table interval, relative to the curve's length
constexpr double newton_tolerance = 1e-12;  // relative to the curve's length
constexpr int max_newton_iterations = 64;   // enough for bisection down to rounding
constexpr double zero_direction = 1e-12;    // relative to a piece's coefficients

// The arc length of `piece` from x0 to x1.
template <int N>
double speed_integral(const Piece<N>& piece, double x0, double x1) {
  if (piece.is_linear()) return glm::length(piece.c) * (x1 - x0);
  const double half = 0.5 * (x1 - x0);
  const double middle = 0.5 * (x0 + x1);
  double sum = 0.0;
  for (std::size_t i = 0; i < gauss_nodes.size(); ++i) {
    sum += gauss_weights[i] * glm::length(piece.derivative(middle + half * gauss_nodes[i]));
  }
  return sum * half;
}

struct TableInterval {
  double x = 0.0;       // where it starts on its piece
  double length = 0.0;  // its arc length
};

// Splits [x0, x1] until the 5-point rule on it agrees with the rule on its halves to `tolerance`.
// The interval keeps its own (whole) estimate, so that the table matches what a query integrates.
template <int N>
void refine(const Piece<N>& piece, double x0, double x1, double whole, int depth, double tolerance,
            std::vector<TableInterval>& intervals) {
  if (piece.is_linear()) {
    intervals.push_back({x0, whole});
    return;
  }
  const double middle = 0.5 * (x0 + x1);
  const double left = speed_integral(piece, x0, middle);
  const double right = speed_integral(piece, middle, x1);
  if (depth >= max_table_depth || (depth >= min_table_depth && std::abs(left + right - whole) <= tolerance)) {
    intervals.push_back({x0, whole});
    return;
  }
  refine(piece, x0, middle, left, depth + 1, tolerance, intervals);
  refine(piece, middle, x1, right, depth + 1, tolerance, intervals);
}

// The piece split into table intervals: refine from [0, 1], begun at its least depth (the same
// intervals, without integrating the levels above it).
template <int N>
void split_piece(const Piece<N>& piece, double tolerance, std::vector<TableInterval>& intervals) {
  if (piece.is_linear()) {
    intervals.push_back({0.0, speed_integral(piece, 0.0, 1.0)});
    return;
  }
  constexpr int first_intervals = 1 << min_table_depth;
  for (int i = 0; i < first_intervals; ++i) {
    const double x0 = static_cast<double>(i) / first_intervals;
    const double x1 = static_cast<double>(i + 1) / first_intervals;
    refine(piece, x0, x1, speed_integral(piece, x0, x1), min_table_depth, tolerance, intervals);
  }
}

template <int N>
double estimated_length(std::span<const Piece<N>> pieces) {
  double length = 0.0;
  for (const Piece<N>& piece : pieces) {
    for (int i = 0; i < 8; ++i) length += speed_integral(piece, i / 8.0, (i + 1) / 8.0);
  }
  return length;
}

// The first of the derivatives that does not vanish at x, as a unit vector: the direction in which
// the piece leaves x (or, `arriving`, comes into x), P(x +- h) - P(x) being led by that term.
template <int N>
std::optional<CurvePoint<N>> direction_at(const Piece<N>& piece, double x, bool arriving) {
  const double scale = std::max({glm::length(piece.a), glm::length(piece.b), glm::length(piece.c)});
  const double sign = arriving ? -1.0 : 1.0;
  for (const CurvePoint<N>& candidate :
       {piece.derivative(x), sign * piece.second_derivative(x), piece.third_derivative()}) {
    const double size = glm::length(candidate);
    if (size > zero_direction * scale) return candidate / size;
  }
  return std::nullopt;
}

template <int N>
std::optional<std::string> knots_error(std::span<const CurvePoint<N>> knots) {
  if (knots.size() < 2) {
    return std::string("a curve needs at least 2 knots, got ").append(std::to_string(knots.size()));
  }
  for (std::size_t k = 0; k < knots.size(); ++k) {
    if (!detail::is_finite(knots[k])) return std::string("knot ").append(std::to_string(k)).append(" is not finite");
  }
  return std::nullopt;
}

std::string count_error(const char* what, std::size_t expected, std::size_t got) {
  return std::string("expected ")
      .append(std::to_string(expected))
      .append(" ")
      .append(what)
      .append(" (one per knot), got ")
      .append(std::to_string(got));
}

// Knot k's neighbours, with the phantom knots of the end rule (curve.h) beyond the ends.
template <int N>
CurvePoint<N> previous_knot(std::span<const CurvePoint<N>> knots, std::size_t k) {
  return k > 0 ? knots[k - 1] : 2.0 * knots[0] - knots[1];
}
template <int N>
CurvePoint<N> next_knot(std::span<const CurvePoint<N>> knots, std::size_t k) {
  const std::size_t last = knots.size() - 1;
  return k < last ? knots[k + 1] : 2.0 * knots[last] - knots[last - 1];
}

}  // namespace

template <int N>
Result<Curve<N>, std::string> Curve<N>::from_pieces(std::vector<detail::CubicPiece<N>> pieces) {
  const double length_estimate = estimated_length<N>(pieces);
  if (!std::isfinite(length_estimate)) return std::string("the curve's length overflows: knots or tangents too large");
  return Curve(std::move(pieces), length_estimate);
}

template <int N>
Curve<N>::Curve(std::vector<detail::CubicPiece<N>> pieces, double length_estimate) : pieces_(std::move(pieces)) {
  tabulate(table_tolerance * length_estimate);
  newton_tolerance_ = newton_tolerance * length();
  // After a Newton step h the error is at most max|d speed/dx| h^2 / 2 <= (3 |a| + |b|) h^2.
  final_newton_steps_.reserve(pieces_.size());
  for (const Piece<N>& piece : pieces_) {
    const double bend = 3.0 * glm::length(piece.a) + glm::length(piece.b);
    final_newton_steps_.push_back(bend > 0.0 ? std::sqrt(newton_tolerance_ / bend) : 1.0);
  }
}

template <int N>
void Curve<N>::tabulate(double tolerance) {
  constexpr std::size_t least_intervals = std::size_t{1} << min_table_depth;  // a piece's, unless linear
  std::vector<TableInterval> intervals;
  intervals.reserve(least_intervals);
  arc_table_.reserve(pieces_.size() * least_intervals + 1);
  knot_lengths_.reserve(pieces_.size() + 1);
  double s = 0.0;
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    knot_lengths_.push_back(s);
    intervals.clear();
    split_piece(pieces_[k], tolerance, intervals);
    for (std::size_t i = 0; i < intervals.size(); ++i) {
      const double x = intervals[i].x;
      const double x_end = i + 1 < intervals.size() ? intervals[i + 1].x : 1.0;
      const Piece<N>& piece = pieces_[k];
      arc_table_.push_back({k, x, s, glm::length(piece.derivative(x)), glm::length(piece.derivative(x_end))});
      s += intervals[i].length;
    }
  }
  knot_lengths_.push_back(s);
  arc_table_.push_back({pieces_.size() - 1, 1.0, s, 0.0, 0.0});
}

template <int N>
Result<Curve<N>, std::string> Curve<N>::from_tangents(std::span<const Point> knots, std::span<const Point> leaving,
                                                      std::span<const Point> arriving) {
  std::vector<detail::CubicPiece<N>> pieces;
  pieces.reserve(knots.size() - 1);
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    pieces.push_back(detail::CubicPiece<N>::hermite(knots[k], knots[k + 1], leaving[k], arriving[k + 1]));
  }
  return from_pieces(std::move(pieces));
}

template <int N>
Result<Curve<N>, std::string> Curve<N>::cardinal(std::span<const Point> knots, double tension) {
  if (auto error = knots_error(knots)) return *std::move(error);
  if (!std::isfinite(tension)) return std::string("tension is not finite");
  const double s = 0.5 * (1.0 - tension);  // the thesis's s of matrix 4.5
  std::vector<Point> tangents(knots.size());
  for (std::size_t k = 0; k < knots.size(); ++k) tangents[k] = s * (next_knot(knots, k) - previous_knot(knots, k));
  return from_tangents(knots, tangents, tangents);
}

template <int N>
Result<Curve<N>, std::string> Curve<N>::kochanek_bartels(std::span<const Point> knots,
                                                         std::span<const KnotShape> shapes) {
  if (auto error = knots_error(knots)) return *std::move(error);
  if (shapes.size() != knots.size()) return count_error("knot shapes", knots.size(), shapes.size());
  std::vector<Point> leaving(knots.size());
  std::vector<Point> arriving(knots.size());
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const auto [t, c, b] = shapes[k];
    if (!std::isfinite(t) || !std::isfinite(c) || !std::isfinite(b)) {
      return std::string("shape of knot ").append(std::to_string(k)).append(" is not finite");
    }
    const Point in = knots[k] - previous_knot(knots, k);
    const Point out = next_knot(knots, k) - knots[k];
    leaving[k] = 0.5 * (1 - t) * ((1 - c) * (1 + b) * in + (1 + c) * (1 - b) * out);
    arriving[k] = 0.5 * (1 - t) * ((1 + c) * (1 + b) * in + (1 - c) * (1 - b) * out);
  }
  return from_tangents(knots, leaving, arriving);
}

template <int N>
Result<Curve<N>, std::string> Curve<N>::hermite(std::span<const Point> knots, std::span<const Point> tangents) {
  if (auto error = knots_error(knots)) return *std::move(error);
  if (tangents.size() != knots.size()) return count_error("tangents", knots.size(), tangents.size());
  for (std::size_t k = 0; k < tangents.size(); ++k) {
    if (!detail::is_finite(tangents[k])) {
      return std::string("tangent ").append(std::to_string(k)).append(" is not finite");
    }
  }
  return from_tangents(knots, tangents, tangents);
}

template <int N>
Result<Curve<N>, std::string> Curve<N>::polyline(std::span<const Point> knots) {
  if (auto error = knots_error(knots)) return *std::move(error);
  std::vector<detail::CubicPiece<N>> pieces;
  pieces.reserve(knots.size() - 1);
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    pieces.push_back(detail::CubicPiece<N>::line(knots[k], knots[k + 1]));
  }
  return from_pieces(std::move(pieces));
}

template <int N>
typename Curve<N>::Location Curve<N>::locate(double u) const {
  const double last = static_cast<double>(pieces_.size());
  if (!(u > 0.0)) return {0, 0.0};  // NaN too
  if (u >= last) return {pieces_.size() - 1, 1.0};
  const auto piece = static_cast<std::size_t>(u);
  return {piece, u - static_cast<double>(piece)};
}

template <int N>
typename Curve<N>::Point Curve<N>::at(double u) const {
  const Location here = locate(u);
  return pieces_[here.piece].at(here.x);
}

template <int N>
typename Curve<N>::Point Curve<N>::derivative(double u) const {
  const Location here = locate(u);
  return pieces_[here.piece].derivative(here.x);
}

template <int N>
double Curve<N>::length_to_knot(std::size_t knot) const {
  return knot_lengths_[std::min(knot, knot_lengths_.size() - 1)];
}

template <int N>
double Curve<N>::length_to_parameter(double u) const {
  const Location here = locate(u);
  const auto before = [](const Location& l, const ArcSample& a) {
    return l.piece < a.piece || (l.piece == a.piece && l.x < a.x);
  };
  const auto after = std::upper_bound(arc_table_.begin(), arc_table_.end(), here, before);
  const ArcSample& start = *std::prev(after);
  return start.s + speed_integral(pieces_[start.piece], start.x, here.x);
}

template <int N>
double Curve<N>::parameter_at_length(double s) const {
  s = s > 0.0 ? std::min(s, length()) : 0.0;  // NaN to 0 too
  const auto reached = std::lower_bound(arc_table_.begin(), arc_table_.end(), s,
                                        [](const ArcSample& a, double length) { return a.s < length; });
  if (reached->s == s) return static_cast<double>(reached->piece) + reached->x;
  return solve_within(static_cast<std::size_t>(reached - arc_table_.begin()) - 1, s);
}

// Newton on the arc length from the interval's start, kept inside the interval by bisection.
template <int N>
double Curve<N>::solve_within(std::size_t interval, double s) const {
  const ArcSample& start = arc_table_[interval];
  const ArcSample& end = arc_table_[interval + 1];
  const Piece<N>& piece = pieces_[start.piece];
  const double x_end = end.piece == start.piece ? end.x : 1.0;
  const double target = s - start.s;
  double lower = start.x;
  double upper = x_end;
  double x = first_guess(start, x_end, end.s - start.s, target);
  for (int iteration = 0; iteration < max_newton_iterations; ++iteration) {
    const double error = speed_integral(piece, start.x, x) - target;
    if (std::abs(error) <= newton_tolerance_) break;
    (error > 0.0 ? upper : lower) = x;
    const double speed = glm::length(piece.derivative(x));
    const double newton = speed > 0.0 ? x - error / speed : lower;
    if (!(newton > lower && newton < upper)) {
      x = 0.5 * (lower + upper);
      continue;
    }
    if (std::abs(newton - x) <= final_newton_steps_[start.piece]) return static_cast<double>(start.piece) + newton;
    x = newton;
  }
  return static_cast<double>(start.piece) + x;
}

// The cubic through the interval's ends in (arc length, x) with slopes 1 / speed there, or, where
// the curve stops at an end, the straight line.
template <int N>
double Curve<N>::first_guess(const ArcSample& start, double x_end, double span, double target) {
  const double t = target / span;
  const double linear = start.x + (x_end - start.x) * t;
  if (!(start.speed > 0.0 && start.end_speed > 0.0)) return linear;
  const double cubic = start.x + (x_end - start.x) * t * t * (3.0 - 2.0 * t) +
                       span / start.speed * t * (1.0 - t) * (1.0 - t) - span / start.end_speed * t * t * (1.0 - t);
  return cubic > start.x && cubic < x_end ? cubic : linear;
}

template <int N>
typename Curve<N>::Point Curve<N>::at_length(double s) const {
  return at(parameter_at_length(s));
}

template <int N>
typename Curve<N>::Point Curve<N>::tangent_at_length(double s) const {
  return direction_near(parameter_at_length(s));
}

template <int N>
typename Curve<N>::PointAndTangent Curve<N>::point_and_tangent_at_length(double s) const {
  const double u = parameter_at_length(s);
  return {at(u), direction_near(u)};
}

// The direction of travel at u (see tangent_at_length): leaving u, looking further along the curve
// past pieces that are single points; failing that (and at the very end), arriving at u.
template <int N>
typename Curve<N>::Point Curve<N>::direction_near(double u) const {
  const Location here = locate(u);
  const bool at_end = here.piece + 1 == pieces_.size() && here.x == 1.0;
  if (!at_end) {
    for (std::size_t k = here.piece; k < pieces_.size(); ++k) {
      if (auto direction = direction_at(pieces_[k], k == here.piece ? here.x : 0.0, false)) return *direction;
    }
  }
  for (std::size_t k = here.piece + 1; k-- > 0;) {
    if (auto direction = direction_at(pieces_[k], k == here.piece ? here.x : 1.0, true)) return *direction;
  }
  return Point(0.0);
}

template <int N>
void Curve<N>::sample_equally(std::span<Point> out) const {
  if (out.empty()) return;
  if (out.size() == 1) {
    out[0] = at(0.0);
    return;
  }
  const std::size_t last = out.size() - 1;
  for (std::size_t i = 0; i < last; ++i) {
    out[i] = at_length(length() * static_cast<double>(i) / static_cast<double>(last));
  }
  out[last] = at(static_cast<double>(pieces_.size()));
}

template class Curve<1>;
template class Curve<2>;
template class Curve<3>;

}  // namespace strider::motion
