#include "strider/motion/timed_curve.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

using namespace strider::motion;

namespace {

using P1 = CurvePoint<1>;
using P2 = CurvePoint<2>;
using P3 = CurvePoint<3>;

constexpr double pi = std::numbers::pi;

template <class T>
T made(Result<T, std::string> result) {
  REQUIRE(result.ok());
  return std::move(result).value();
}

template <int N>
double gap(const CurvePoint<N>& a, const CurvePoint<N>& b) {
  return glm::length(a - b);
}

// Unevenly spaced keys.
const std::vector<double> key_times = {0.0, 0.4, 1.5, 1.7, 3.0};
const std::vector<P3> key_values = {{0, 0, 0}, {1, 2, 0}, {2, 1, 1}, {2.5, 1.5, 0.5}, {4, 0, 0}};

// The rotation that turns a into b, as an angle: 0 when a and b are the same rotation.
double angle_between(const glm::dquat& a, const glm::dquat& b) {
  return 2.0 * std::acos(std::min(1.0, std::abs(glm::dot(a, b))));
}

// Angular velocity (body frame) from a to b over dt.
glm::dvec3 angular_velocity(const glm::dquat& a, const glm::dquat& b, double dt) {
  const glm::dquat step = glm::conjugate(a) * b;
  const glm::dvec3 v(step.x, step.y, step.z);
  const double sine = glm::length(v);
  return sine > 0.0 ? v * (2.0 * std::atan2(sine, step.w) / sine / dt) : glm::dvec3(0.0);
}

// How much the angular velocity jumps at `time`, relative to its size.
double angular_velocity_jump(const RotationTrack& track, double time) {
  const double dt = 1e-6;
  const glm::dvec3 before = angular_velocity(track.at(time - dt), track.at(time), dt);
  const glm::dvec3 after = angular_velocity(track.at(time), track.at(time + dt), dt);
  return glm::length(after - before) / glm::length(after);
}

std::vector<glm::dquat> random_rotations(std::size_t count) {
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal;
  std::vector<glm::dquat> rotations;
  for (std::size_t i = 0; i < count; ++i) {
    rotations.push_back(glm::normalize(glm::dquat(normal(random), normal(random), normal(random), normal(random))));
  }
  return rotations;
}

glm::dquat about_y(double angle) { return glm::angleAxis(angle, glm::dvec3(0, 1, 0)); }

}  // namespace

TEST_CASE("a timed cardinal curve hits its keys", "[curve]") {
  const auto curve = made(TimedCurve<3>::cardinal(key_times, key_values, 0.3));
  for (std::size_t i = 0; i < key_times.size(); ++i) CHECK(gap(curve.at(key_times[i]), key_values[i]) < 1e-12);
  CHECK(curve.start_time() == 0.0);
  CHECK(curve.end_time() == 3.0);
}

TEST_CASE("a timed cardinal curve is C1 at its keys, with tangents for their uneven spacing", "[curve]") {
  const double tension = 0.3;
  const auto curve = made(TimedCurve<3>::cardinal(key_times, key_values, tension));
  const auto& t = key_times;
  const auto& p = key_values;
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    const P3 expected = (1 - tension) * (p[i + 1] - p[i - 1]) / (t[i + 1] - t[i - 1]);
    CHECK(gap(curve.derivative(t[i]), expected) < 1e-12);
    CHECK(gap(curve.derivative(t[i] - 1e-9), expected) < 1e-6);
  }
  CHECK(gap(curve.derivative(t[0]), (1 - tension) * (p[1] - p[0]) / (t[1] - t[0])) < 1e-12);
  CHECK(gap(curve.derivative(t[4]), (1 - tension) * (p[4] - p[3]) / (t[4] - t[3])) < 1e-12);
  // The derivative is d/dt: a finite difference in time agrees.
  CHECK(gap(curve.derivative(0.9), (curve.at(0.9 + 1e-6) - curve.at(0.9 - 1e-6)) / 2e-6) < 1e-6);
}

TEST_CASE("a timed curve holds its end values outside its keys, with zero derivative", "[curve]") {
  const auto curve = made(TimedCurve<3>::cardinal(key_times, key_values));
  CHECK(curve.at(-1.0) == key_values.front());
  CHECK(curve.at(10.0) == key_values.back());
  CHECK(curve.derivative(-1.0) == P3(0.0));
  CHECK(curve.derivative(10.0) == P3(0.0));
}

TEST_CASE("a linear timed curve moves at constant velocity between keys", "[curve]") {
  const auto curve = made(TimedCurve<3>::linear(key_times, key_values));
  const P3 velocity = (key_values[2] - key_values[1]) / (key_times[2] - key_times[1]);
  for (const double time : {0.5, 1.0, 1.4}) {
    CHECK(gap(curve.at(time), key_values[1] + (time - 0.4) * velocity) < 1e-12);
    CHECK(gap(curve.derivative(time), velocity) < 1e-12);
  }
}

TEST_CASE("a timed Hermite curve reproduces its derivatives", "[curve]") {
  const std::vector<double> times = {1.0, 2.0, 4.0};
  const std::vector<P2> values = {{0, 0}, {1, 1}, {0, 3}};
  const std::vector<P2> derivatives = {{1, 0}, {0, 2}, {-1, -1}};
  const auto curve = made(TimedCurve<2>::hermite(times, values, derivatives));
  for (std::size_t i = 0; i < times.size(); ++i) {
    CHECK(gap(curve.at(times[i]), values[i]) < 1e-12);
    CHECK(gap(curve.derivative(times[i]), derivatives[i]) < 1e-12);
  }
}

TEST_CASE("distance from a velocity triangle (ease in, ease out) is its analytic integral", "[curve]") {
  const std::vector<double> times = {0.0, 1.0, 3.0};
  const std::vector<double> velocities = {0.0, 2.0, 0.0};
  const DistanceCurve s = made(DistanceCurve::from_velocity(times, velocities));
  const auto exact = [](double t) { return t <= 1.0 ? t * t : 1.0 + 2.0 * (t - 1.0) - 0.5 * (t - 1.0) * (t - 1.0); };
  const auto exact_velocity = [](double t) { return t <= 1.0 ? 2.0 * t : 2.0 - (t - 1.0); };
  for (double t = 0.0; t <= 3.0; t += 0.125) {
    CHECK(std::abs(s.distance(t) - exact(t)) < 1e-12);
    CHECK(std::abs(s.velocity(t) - exact_velocity(t)) < 1e-12);
  }
  CHECK(s.distance(-1.0) == 0.0);
  CHECK(std::abs(s.distance(5.0) - 3.0) < 1e-12);
  CHECK(s.velocity(5.0) == 0.0);
  CHECK(s.start_time() == 0.0);
  CHECK(s.end_time() == 3.0);
}

TEST_CASE("a distance curve given as S(t) is kept as given", "[curve]") {
  const std::vector<double> times = {0.0, 1.0, 2.0};
  const std::vector<P1> distances = {P1(0.0), P1(0.5), P1(2.0)};
  const DistanceCurve s = DistanceCurve::from_distance(made(TimedCurve<1>::cardinal(times, distances)));
  CHECK(s.distance(1.0) == 0.5);
  CHECK(std::abs(s.velocity(1.0) - 1.0) < 1e-12);  // (2 - 0) / (2 - 0)
}

TEST_CASE("the double interpolant at constant velocity takes equal steps along the path", "[curve]") {
  // Uneven collinear knots: equal steps in u would be very unequal steps along the line.
  const P3 start(1, 0, 2);
  const P3 direction = glm::normalize(P3(2, 1, 1));
  std::vector<P3> knots;
  for (const double along : {0.0, 0.5, 3.0, 4.0, 8.0}) knots.push_back(start + along * direction);
  const Curve<3> path = made(Curve<3>::cardinal(knots));
  REQUIRE(glm::length(path.derivative(1.5)) > 2 * glm::length(path.derivative(0.5)));
  const double speed = 2.0;  // units per second, over the path's 8 units in 4 s
  const std::vector<double> times = {0.0, 4.0};
  const std::vector<double> velocities = {speed, speed};
  const DoubleInterpolant motion(path, made(DistanceCurve::from_velocity(times, velocities)));
  for (double t = 0.0; t <= 4.0; t += 0.25) {
    CHECK(std::abs(glm::distance(motion.position(t), start) - speed * t) < 1e-7 * 8.0);
    CHECK(gap(motion.direction(t), direction) < 1e-9);
  }
}

TEST_CASE("the double interpolant stays on the path when S runs past its ends", "[curve]") {
  const std::vector<P3> knots = {{0, 0, 0}, {1, 0, 1}, {2, 0, 0}};
  const Curve<3> path = made(Curve<3>::cardinal(knots));
  const std::vector<double> times = {0.0, 1.0};
  const std::vector<P1> distances = {P1(-1.0), P1(path.length() + 5.0)};
  const DoubleInterpolant motion(path, DistanceCurve::from_distance(made(TimedCurve<1>::linear(times, distances))));
  CHECK(motion.position(0.0) == knots.front());
  CHECK(motion.position(1.0) == knots.back());
  CHECK(motion.path().knot_count() == 3);
  CHECK(motion.distance().end_time() == 1.0);
}

TEST_CASE("a slerp track hits its keys and stays unit length", "[curve]") {
  const std::vector<glm::dquat> keys = random_rotations(key_times.size());
  const RotationTrack track = made(RotationTrack::make(key_times, keys, RotationTrack::Interpolation::slerp));
  for (std::size_t i = 0; i < keys.size(); ++i) CHECK(angle_between(track.at(key_times[i]), keys[i]) < 1e-7);
  for (double t = -0.5; t <= 3.5; t += 0.05) CHECK(std::abs(glm::length(track.at(t)) - 1.0) < 1e-12);
  CHECK(track.at(-1.0) == track.at(0.0));
  // Constant angular velocity between keys: halfway in time is halfway in angle.
  const double whole = angle_between(keys[1], keys[2]);
  CHECK(std::abs(angle_between(keys[1], track.at(0.5 * (key_times[1] + key_times[2]))) - 0.5 * whole) < 1e-9);
}

TEST_CASE("a rotation track takes the shorter way between keys", "[curve]") {
  const std::vector<double> times = {0.0, 1.0};
  // -about_y(pi/2) is the same rotation as about_y(pi/2), but 270 degrees away as a quaternion.
  const std::vector<glm::dquat> keys = {about_y(0.0), -about_y(pi / 2)};
  for (const auto interpolation : {RotationTrack::Interpolation::slerp, RotationTrack::Interpolation::squad}) {
    const RotationTrack track = made(RotationTrack::make(times, keys, interpolation));
    CHECK(angle_between(track.at(0.5), about_y(pi / 4)) < 1e-9);
  }
}

TEST_CASE("squad is smooth at interior keys where slerp has a kink", "[curve]") {
  const std::vector<glm::dquat> keys = {about_y(0.0), glm::angleAxis(0.8, glm::normalize(glm::dvec3(1, 1, 0))),
                                        glm::angleAxis(1.5, glm::dvec3(0, 0, 1)),
                                        glm::angleAxis(2.0, glm::normalize(glm::dvec3(0, 1, 1))),
                                        glm::angleAxis(1.0, glm::dvec3(1, 0, 0))};
  const RotationTrack squad = made(RotationTrack::make(key_times, keys, RotationTrack::Interpolation::squad));
  const RotationTrack slerp = made(RotationTrack::make(key_times, keys, RotationTrack::Interpolation::slerp));
  for (std::size_t i = 1; i + 1 < keys.size(); ++i) {
    CHECK(angle_between(squad.at(key_times[i]), keys[i]) < 1e-7);
    CHECK(angular_velocity_jump(squad, key_times[i]) < 1e-4);
    CHECK(angular_velocity_jump(slerp, key_times[i]) > 1e-2);
  }
  for (double t = 0.0; t <= 3.0; t += 0.05) CHECK(std::abs(glm::length(squad.at(t)) - 1.0) < 1e-12);
}

TEST_CASE("timed curves work in one and two dimensions", "[curve]") {
  const std::vector<double> times = {0.0, 1.0, 3.0};
  const std::vector<P1> angles = {P1(0.0), P1(0.5), P1(-0.2)};
  const auto angle = made(TimedCurve<1>::cardinal(times, angles));
  CHECK(angle.at(1.0) == P1(0.5));
  CHECK(std::abs(angle.derivative(1.0).x - (-0.2 - 0.0) / 3.0) < 1e-12);
  const std::vector<P2> points = {{0, 0}, {1, 2}, {3, 2}};
  const auto planar = made(TimedCurve<2>::cardinal(times, points));
  CHECK(gap(planar.derivative(1.0), P2(1.0, 2.0 / 3.0)) < 1e-12);
}

TEST_CASE("track factories say what is wrong with their keys", "[curve]") {
  const std::vector<double> one_time = {0.0};
  const std::vector<double> times = {0.0, 1.0, 1.0};
  const std::vector<double> good_times = {0.0, 1.0, 2.0};
  const std::vector<double> nan_time = {0.0, std::nan(""), 2.0};
  const std::vector<P3> one_value = {P3(0.0)};
  const std::vector<P3> two_values = {P3(0.0), P3(1.0)};
  const std::vector<P3> values = {P3(0.0), P3(1.0), P3(2.0)};
  const std::vector<P3> nan_value = {P3(0.0), P3(std::nan("")), P3(2.0)};
  CHECK(TimedCurve<3>::linear(one_time, one_value).error() == "a track needs at least 2 keys, got 1");
  CHECK(TimedCurve<3>::cardinal(good_times, two_values).error() == "expected 3 values (one per time), got 2");
  CHECK(TimedCurve<3>::cardinal(times, values).error() ==
        "times are not strictly increasing: time 2 is not after time 1");
  CHECK(TimedCurve<3>::cardinal(nan_time, values).error() == "time 1 is not finite");
  CHECK(TimedCurve<3>::linear(good_times, nan_value).error() == "value 1 is not finite");
  CHECK(TimedCurve<3>::cardinal(good_times, values, NAN).error() == "tension is not finite");
  CHECK(TimedCurve<3>::hermite(good_times, values, two_values).error() ==
        "expected 3 derivatives (one per time), got 2");
  const std::vector<double> velocities = {1.0, INFINITY, 0.0};
  CHECK(DistanceCurve::from_velocity(good_times, velocities).error() == "velocity 1 is not finite");
  const std::vector<glm::dquat> rotations = {about_y(0.0), glm::dquat(2, 0, 0, 0), about_y(1.0)};
  CHECK(RotationTrack::make(good_times, rotations, RotationTrack::Interpolation::squad).error() ==
        "rotation 1 is not a unit quaternion");
  CHECK(RotationTrack::make(good_times, std::vector<glm::dquat>(2), RotationTrack::Interpolation::slerp).error() ==
        "expected 3 rotations (one per time), got 2");
}
