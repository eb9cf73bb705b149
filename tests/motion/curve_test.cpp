#include "strider/motion/curve.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

using namespace strider::motion;

namespace {

using P1 = CurvePoint<1>;
using P2 = CurvePoint<2>;
using P3 = CurvePoint<3>;

constexpr double pi = std::numbers::pi;

template <int N>
Curve<N> made(Result<Curve<N>, std::string> curve) {
  REQUIRE(curve.ok());
  return std::move(curve).value();
}

template <int N>
double gap(const CurvePoint<N>& a, const CurvePoint<N>& b) {
  return glm::length(a - b);
}

// A winding 3-D path with uneven knot spacing, so that u is far from proportional to arc length.
const std::vector<P3> winding_knots = {{0, 0, 0}, {1, 0.5, 0.2}, {1.5, 2, -0.3}, {4, 2.2, 0},
                                       {4.2, 0.1, 1}, {6, -0.5, 1.5}, {6.3, 0.3, 3}};

std::vector<P2> circle_knots(double radius, int count) {
  std::vector<P2> knots;
  for (int k = 0; k <= count; ++k) {
    const double angle = 2 * pi * k / count;
    knots.push_back({radius * std::cos(angle), radius * std::sin(angle)});
  }
  return knots;
}

// An independent measure of arc length: the curve sampled at many equal steps of u and joined by
// straight segments (its length short of the curve's by about (step * curvature)^2 / 24 relative).
template <int N>
class FinePolyline {
 public:
  explicit FinePolyline(const Curve<N>& curve, int steps_per_piece = 20000) {
    const int steps = steps_per_piece * static_cast<int>(curve.knot_count() - 1);
    step_ = static_cast<double>(curve.knot_count() - 1) / steps;
    points_.push_back(curve.at(0.0));
    lengths_.push_back(0.0);
    for (int i = 1; i <= steps; ++i) {
      points_.push_back(curve.at(i * step_));
      lengths_.push_back(lengths_.back() + gap(points_[i], points_[i - 1]));
    }
  }
  double length() const { return lengths_.back(); }
  double length_to(double u) const {
    const auto i = std::min(static_cast<std::size_t>(u / step_), lengths_.size() - 2);
    const double within = u / step_ - static_cast<double>(i);
    return lengths_[i] + within * (lengths_[i + 1] - lengths_[i]);
  }
  CurvePoint<N> at_length(double s) const {
    const auto after = std::upper_bound(lengths_.begin(), lengths_.end(), s);
    const auto i = std::min(static_cast<std::size_t>(after - lengths_.begin()), lengths_.size() - 1) - 1;
    const double within = (s - lengths_[i]) / (lengths_[i + 1] - lengths_[i]);
    return points_[i] + within * (points_[i + 1] - points_[i]);
  }

 private:
  double step_ = 0.0;
  std::vector<CurvePoint<N>> points_;
  std::vector<double> lengths_;
};

// The thesis's equation 4.4 with its Cardinal matrix 4.5, written out for one segment.
P3 thesis_cardinal_point(double u, double tension, const P3& before, const P3& from, const P3& to, const P3& after) {
  const double s = (1 - tension) / 2;
  const double m[4][4] = {{-s, 2 - s, s - 2, s}, {2 * s, s - 3, 3 - 2 * s, -s}, {-s, 0, s, 0}, {0, 1, 0, 0}};
  const double powers[4] = {u * u * u, u * u, u, 1};
  const P3 points[4] = {before, from, to, after};
  P3 sum(0.0);
  for (int row = 0; row < 4; ++row) {
    for (int column = 0; column < 4; ++column) sum += powers[row] * m[row][column] * points[column];
  }
  return sum;
}

}  // namespace

TEST_CASE("a cardinal spline passes through its knots", "[curve]") {
  for (const double tension : {0.0, 0.5, -0.5, 1.0}) {
    const Curve<3> curve = made(Curve<3>::cardinal(winding_knots, tension));
    REQUIRE(curve.knot_count() == winding_knots.size());
    for (std::size_t k = 0; k < winding_knots.size(); ++k) CHECK(gap(curve.at(k), winding_knots[k]) < 1e-12);
  }
}

TEST_CASE("cardinal segments equal the thesis's matrix 4.5 evaluated by hand", "[curve]") {
  const auto& p = winding_knots;
  for (const double tension : {0.0, 0.3}) {
    const Curve<3> curve = made(Curve<3>::cardinal(p, tension));
    for (const double u : {0.1, 0.5, 0.8}) {
      CHECK(gap(curve.at(2 + u), thesis_cardinal_point(u, tension, p[1], p[2], p[3], p[4])) < 1e-12);
    }
  }
}

TEST_CASE("a cardinal spline of tension 1 has zero tangents at its knots", "[curve]") {
  const Curve<3> curve = made(Curve<3>::cardinal(winding_knots, 1.0));
  for (std::size_t k = 0; k < winding_knots.size(); ++k) CHECK(glm::length(curve.derivative(k)) < 1e-12);
  CHECK(glm::length(curve.derivative(1.5)) > 0.1);
}

TEST_CASE("the cardinal end rule reflects the end knots", "[curve]") {
  const auto& p = winding_knots;
  const Curve<3> curve = made(Curve<3>::cardinal(p, 0.25));
  CHECK(gap(curve.derivative(0.0), 0.75 * (p[1] - p[0])) < 1e-12);
  CHECK(gap(curve.derivative(p.size() - 1.0), 0.75 * (p[p.size() - 1] - p[p.size() - 2])) < 1e-12);
}

TEST_CASE("Kochanek-Bartels with zero tension, continuity and bias is Catmull-Rom", "[curve]") {
  const std::vector<KnotShape> shapes(winding_knots.size());
  const Curve<3> kb = made(Curve<3>::kochanek_bartels(winding_knots, shapes));
  const Curve<3> catmull_rom = made(Curve<3>::cardinal(winding_knots));
  for (double u = 0; u <= 6; u += 0.05) CHECK(gap(kb.at(u), catmull_rom.at(u)) < 1e-12);
}

TEST_CASE("Kochanek-Bartels bias leans a knot's tangent towards one chord", "[curve]") {
  const auto& p = winding_knots;
  std::vector<KnotShape> shapes(p.size());
  shapes[2].bias = 1.0;
  CHECK(gap(made(Curve<3>::kochanek_bartels(p, shapes)).derivative(2.0), p[2] - p[1]) < 1e-12);
  shapes[2].bias = -1.0;
  CHECK(gap(made(Curve<3>::kochanek_bartels(p, shapes)).derivative(2.0), p[3] - p[2]) < 1e-12);
  shapes[2] = {0.5, 0.0, 1.0};  // tension scales it
  CHECK(gap(made(Curve<3>::kochanek_bartels(p, shapes)).derivative(2.0), 0.5 * (p[2] - p[1])) < 1e-12);
}

TEST_CASE("Kochanek-Bartels continuity 1 turns a knot into a corner along both chords", "[curve]") {
  const auto& p = winding_knots;
  std::vector<KnotShape> shapes(p.size());
  shapes[2].continuity = 1.0;
  const Curve<3> curve = made(Curve<3>::kochanek_bartels(p, shapes));
  CHECK(gap(curve.derivative(2.0 - 1e-9), p[2] - p[1]) < 1e-6);  // arriving
  CHECK(gap(curve.derivative(2.0), p[3] - p[2]) < 1e-12);        // leaving
  CHECK(gap(curve.at(2.0), p[2]) < 1e-12);
}

TEST_CASE("a Hermite curve passes through its knots with the tangents given", "[curve]") {
  const std::vector<P3> knots = {{0, 0, 0}, {1, 1, 0}, {2, 0, 1}};
  const std::vector<P3> tangents = {{1, 0, 0}, {0, 3, 0}, {-1, 0, 2}};
  const Curve<3> curve = made(Curve<3>::hermite(knots, tangents));
  for (std::size_t k = 0; k < knots.size(); ++k) {
    CHECK(gap(curve.at(k), knots[k]) < 1e-12);
    CHECK(gap(curve.derivative(k), tangents[k]) < 1e-12);
  }
  CHECK(gap(curve.derivative(1.0 - 1e-9), tangents[1]) < 1e-6);
}

TEST_CASE("a polyline is linear and its length is exactly the sum of its chords", "[curve]") {
  const Curve<3> line = made(Curve<3>::polyline(winding_knots));
  double chords = 0.0;
  for (std::size_t k = 0; k + 1 < winding_knots.size(); ++k) {
    CHECK(line.length_to_knot(k) == chords);
    chords += glm::distance(winding_knots[k], winding_knots[k + 1]);
    for (const double x : {0.25, 0.5, 0.9}) {
      CHECK(gap(line.at(k + x), winding_knots[k] + x * (winding_knots[k + 1] - winding_knots[k])) < 1e-12);
    }
  }
  CHECK(line.length() == chords);
  const double half = line.length_to_knot(3) + 0.5 * glm::distance(winding_knots[3], winding_knots[4]);
  CHECK(gap(line.at_length(half), 0.5 * (winding_knots[3] + winding_knots[4])) < 1e-12);
}

TEST_CASE("a stretch of zero length maps to its first parameter and looks ahead for a direction", "[curve]") {
  const std::vector<P3> knots = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 2, 0}};
  const Curve<3> line = made(Curve<3>::polyline(knots));
  CHECK(line.parameter_at_length(1.0) == 1.0);
  CHECK(gap(line.tangent_at_length(1.0), P3(0, 1, 0)) < 1e-12);
  CHECK(gap(line.tangent_at_length(line.length()), P3(0, 1, 0)) < 1e-12);
}

TEST_CASE("a cubic along a straight line has the length between its ends and is parameterised by it", "[curve]") {
  // Uneven collinear knots: the cubic runs along the line at a speed far from constant.
  const P3 direction = glm::normalize(P3(1, 2, -0.5));
  std::vector<P3> knots;
  for (const double along : {0.0, 1.0, 3.0, 6.0, 6.5}) knots.push_back(P3(2, -1, 0.5) + along * direction);
  const Curve<3> curve = made(Curve<3>::cardinal(knots));
  REQUIRE(glm::length(curve.derivative(2.5)) > 2 * glm::length(curve.derivative(0.5)));
  CHECK(std::abs(curve.length() - 6.5) < 1e-7 * 6.5);
  for (double s = 0; s <= 6.5; s += 0.1) CHECK(std::abs(glm::distance(curve.at_length(s), knots[0]) - s) < 1e-7 * 6.5);
}

TEST_CASE("the arc length of a curve approximating a circle matches a fine polyline", "[curve]") {
  const Curve<2> circle = made(Curve<2>::cardinal(circle_knots(2.0, 12)));
  const FinePolyline<2> fine(circle);
  CHECK(std::abs(circle.length() - fine.length()) < 1e-7 * fine.length());
  CHECK(std::abs(circle.length() - 4 * pi) < 1e-2 * 4 * pi);
  for (std::size_t k = 0; k < circle.knot_count(); ++k) {
    CHECK(std::abs(circle.length_to_knot(k) - fine.length_to(k)) < 1e-7 * fine.length());
  }
}

TEST_CASE("the arc length through a cusp matches the analytic integral", "[curve]") {
  // P(x) = ((x - c)^2, (x - c)^3): the speed |x - c| sqrt(4 + 9 (x - c)^2) has a kink at c, away from
  // where a fixed subdivision of the piece would put a boundary.
  const double c = 0.3;
  const std::vector<P2> knots = {{c * c, -c * c * c}, {(1 - c) * (1 - c), (1 - c) * (1 - c) * (1 - c)}};
  const std::vector<P2> tangents = {{-2 * c, 3 * c * c}, {2 * (1 - c), 3 * (1 - c) * (1 - c)}};
  const Curve<2> cusp = made(Curve<2>::hermite(knots, tangents));
  const auto from_cusp = [](double t) { return (std::pow(4 + 9 * t * t, 1.5) - 8) / 27; };  // over [c, c + t]
  const double exact = from_cusp(c) + from_cusp(1 - c);
  CHECK(std::abs(cusp.length() - exact) < 1e-7 * exact);
  CHECK(std::abs(cusp.parameter_at_length(from_cusp(c)) - c) < 1e-6);
  CHECK(std::abs(cusp.length_to_parameter(0.8) - from_cusp(c) - from_cusp(0.8 - c)) < 1e-7 * exact);
}

TEST_CASE("at_length then measuring the length back gives the distance asked for", "[curve]") {
  for (const double tension : {0.2, 1.0}) {  // 1: the curve stops at every knot
    const Curve<3> curve = made(Curve<3>::cardinal(winding_knots, tension));
    const FinePolyline<3> fine(curve);
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> distance(0.0, curve.length());
    for (int i = 0; i < 200; ++i) {
      const double s = distance(random);
      const double u = curve.parameter_at_length(s);
      CHECK(std::abs(fine.length_to(u) - s) < 1e-7 * curve.length());
      CHECK(std::abs(curve.length_to_parameter(u) - s) < 1e-9 * curve.length());
      CHECK(gap(curve.at_length(s), curve.at(u)) == 0.0);
    }
    CHECK(curve.parameter_at_length(-1.0) == 0.0);
    CHECK(curve.parameter_at_length(curve.length() + 1.0) == curve.knot_count() - 1.0);
  }
}

TEST_CASE("sample_equally spaces its points equally in arc length, both ends included", "[curve]") {
  const Curve<3> curve = made(Curve<3>::cardinal(winding_knots));
  const FinePolyline<3> fine(curve);
  std::array<P3, 25> samples;
  curve.sample_equally(samples);
  CHECK(samples.front() == curve.at(0.0));
  CHECK(samples.back() == curve.at(curve.knot_count() - 1.0));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double s = curve.length() * static_cast<double>(i) / (samples.size() - 1);
    CHECK(gap(samples[i], fine.at_length(s)) < 1e-7 * curve.length());
  }
}

TEST_CASE("tangent_at_length is the unit direction of travel, also where the curve stops", "[curve]") {
  const Curve<3> curve = made(Curve<3>::cardinal(winding_knots));
  for (const double s : {0.0, 1.0, 3.3, curve.length()}) {
    const P3 tangent = curve.tangent_at_length(s);
    CHECK(gap(tangent, glm::normalize(curve.derivative(curve.parameter_at_length(s)))) < 1e-12);
  }
  const Curve<3> stopping = made(Curve<3>::cardinal(winding_knots, 1.0));
  const P3 leaving = stopping.tangent_at_length(stopping.length_to_knot(2));
  CHECK(std::abs(glm::length(leaving) - 1.0) < 1e-12);
  CHECK(gap(leaving, glm::normalize(stopping.at(2.0 + 1e-5) - stopping.at(2.0))) < 1e-4);
  const double end = stopping.knot_count() - 1.0;
  CHECK(gap(stopping.tangent_at_length(stopping.length()), glm::normalize(stopping.at(end) - stopping.at(end - 1e-5))) <
        1e-4);
  const std::vector<P3> one_point(3, P3(1, 2, 3));
  CHECK(made(Curve<3>::cardinal(one_point)).tangent_at_length(0.0) == P3(0.0));
}

TEST_CASE("one-dimensional curves measure their length along the line", "[curve]") {
  const std::vector<P1> knots = {P1(1.0), P1(1.5), P1(2.5), P1(4.2)};  // no overshoot: monotone
  const Curve<1> curve = made(Curve<1>::cardinal(knots));
  CHECK(std::abs(curve.length() - 3.2) < 1e-7 * 3.2);
  for (double s = 0; s <= 3.2; s += 0.1) CHECK(std::abs(curve.at_length(s).x - (1.0 + s)) < 1e-7 * 3.2);
  CHECK(curve.tangent_at_length(1.0) == P1(1.0));
}

TEST_CASE("curve factories say what is wrong with their input", "[curve]") {
  const std::vector<P3> one = {P3(0.0)};
  const std::vector<P3> with_nan = {P3(0.0), P3(1, std::nan(""), 0), P3(2.0)};
  const std::vector<P3> three = {P3(0.0), P3(1.0), P3(2.0)};
  const std::vector<P3> two = {P3(0.0), P3(1.0)};
  CHECK(Curve<3>::cardinal(one).error() == "a curve needs at least 2 knots, got 1");
  CHECK(Curve<3>::polyline(with_nan).error() == "knot 1 is not finite");
  CHECK(Curve<3>::cardinal(three, INFINITY).error() == "tension is not finite");
  CHECK(Curve<3>::hermite(three, two).error() == "expected 3 tangents (one per knot), got 2");
  const std::vector<P3> bad_tangents = {P3(0.0), P3(0.0), P3(INFINITY)};
  CHECK(Curve<3>::hermite(three, bad_tangents).error() == "tangent 2 is not finite");
  const std::vector<KnotShape> shapes(2);
  CHECK(Curve<3>::kochanek_bartels(three, shapes).error() == "expected 3 knot shapes (one per knot), got 2");
  const std::vector<KnotShape> bad_shapes = {{}, {0, std::nan(""), 0}, {}};
  CHECK(Curve<3>::kochanek_bartels(three, bad_shapes).error() == "shape of knot 1 is not finite");
  const std::vector<P3> huge = {P3(0.0), P3(1e308), P3(-1e308)};
  CHECK(Curve<3>::cardinal(huge).error() == "the curve's length overflows: knots or tangents too large");
}
