#include "strider/motion/timed_curve.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

namespace strider::motion {
namespace {

struct TimeLocation {
  std::size_t piece = 0;
  double x = 0.0;  // in [0, 1] along the piece
};

// Where `time` falls among strictly increasing `times`, clamped to the first and last.
TimeLocation locate(std::span<const double> times, double time) {
  if (!(time > times.front())) return {0, 0.0};  // NaN too
  if (time >= times.back()) return {times.size() - 2, 1.0};
  const auto after = std::upper_bound(times.begin() + 1, times.end(), time);
  const auto piece = static_cast<std::size_t>(after - times.begin()) - 1;
  return {piece, (time - times[piece]) / (times[piece + 1] - times[piece])};
}

std::string indexed(const char* what, std::size_t index, const char* problem) {
  return std::string(what).append(" ").append(std::to_string(index)).append(" ").append(problem);
}

// Why `times` cannot key `value_count` values (named `values`), or nothing.
std::optional<std::string> keys_error(std::span<const double> times, std::size_t value_count, const char* values) {
  if (times.size() < 2) return std::string("a track needs at least 2 keys, got ").append(std::to_string(times.size()));
  if (value_count != times.size()) {
    return std::string("expected ")
        .append(std::to_string(times.size()))
        .append(" ")
        .append(values)
        .append(" (one per time), got ")
        .append(std::to_string(value_count));
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) return indexed("time", i, "is not finite");
    if (i > 0 && !(times[i] > times[i - 1])) {
      return std::string("times are not strictly increasing: ")
          .append(indexed("time", i, "is not after time "))
          .append(std::to_string(i - 1));
    }
  }
  return std::nullopt;
}

template <int N>
std::optional<std::string> keys_error(std::span<const double> times, std::span<const CurvePoint<N>> values,
                                      const char* plural = "values", const char* singular = "value") {
  if (auto error = keys_error(times, values.size(), plural)) return error;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!detail::is_finite(values[i])) return indexed(singular, i, "is not finite");
  }
  return std::nullopt;
}

// The rotation vector of unit q, half-angle convention: q = exp(log_of(q)).
glm::dvec3 log_of(const glm::dquat& q) {
  const glm::dvec3 v(q.x, q.y, q.z);
  const double sine = glm::length(v);
  return sine > 0.0 ? v * (std::atan2(sine, q.w) / sine) : v;
}

glm::dquat exp_of(const glm::dvec3& v) {
  const double angle = glm::length(v);
  if (angle == 0.0) return {1.0, 0.0, 0.0, 0.0};
  const glm::dvec3 axis_part = v * (std::sin(angle) / angle);
  return {std::cos(angle), axis_part.x, axis_part.y, axis_part.z};
}

// Along the great arc from a to b as given, with no hemisphere flip (keys are aligned up front).
glm::dquat slerp(const glm::dquat& a, const glm::dquat& b, double x) {
  return a * exp_of(x * log_of(glm::conjugate(a) * b));
}

// Squad's inner point at key i, the neighbours' rotation vectors weighted by the keys' spacing so
// that angular velocity is continuous through the key (timed_curve.h).
glm::dquat quadrangle_point(std::span<const double> times, std::span<const glm::dquat> keys, std::size_t i) {
  if (i == 0 || i + 1 == keys.size()) return keys[i];
  const glm::dquat inverse = glm::conjugate(keys[i]);
  const glm::dvec3 to_next = log_of(inverse * keys[i + 1]);
  const glm::dvec3 to_previous = log_of(inverse * keys[i - 1]);
  const double before = times[i] - times[i - 1];
  const double after = times[i + 1] - times[i];
  return keys[i] * exp_of(-(before * to_next + after * to_previous) / (2.0 * (before + after)));
}

}  // namespace

template <int N>
TimedCurve<N>::TimedCurve(std::vector<double> times, std::vector<detail::CubicPiece<N>> pieces)
    : times_(std::move(times)), pieces_(std::move(pieces)) {}

template <int N>
TimedCurve<N> TimedCurve<N>::from_derivatives(std::span<const double> times, std::span<const Point> values,
                                              std::span<const Point> derivatives) {
  std::vector<detail::CubicPiece<N>> pieces;
  pieces.reserve(times.size() - 1);
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    const double duration = times[i + 1] - times[i];
    pieces.push_back(detail::CubicPiece<N>::hermite(values[i], values[i + 1], duration * derivatives[i],
                                                    duration * derivatives[i + 1]));
  }
  return TimedCurve(std::vector<double>(times.begin(), times.end()), std::move(pieces));
}

template <int N>
Result<TimedCurve<N>, std::string> TimedCurve<N>::cardinal(std::span<const double> times,
                                                           std::span<const Point> values, double tension) {
  if (auto error = keys_error<N>(times, values)) return *std::move(error);
  if (!std::isfinite(tension)) return std::string("tension is not finite");
  const std::size_t last = times.size() - 1;
  std::vector<Point> derivatives(times.size());
  for (std::size_t i = 0; i <= last; ++i) {
    // The end rule's phantoms: p[-1] = 2 p[0] - p[1], t[-1] = 2 t[0] - t[1], likewise past the end.
    const Point previous = i > 0 ? values[i - 1] : 2.0 * values[0] - values[1];
    const Point next = i < last ? values[i + 1] : 2.0 * values[last] - values[last - 1];
    const double previous_time = i > 0 ? times[i - 1] : 2.0 * times[0] - times[1];
    const double next_time = i < last ? times[i + 1] : 2.0 * times[last] - times[last - 1];
    derivatives[i] = (1.0 - tension) * (next - previous) / (next_time - previous_time);
  }
  return from_derivatives(times, values, derivatives);
}

template <int N>
Result<TimedCurve<N>, std::string> TimedCurve<N>::linear(std::span<const double> times,
                                                         std::span<const Point> values) {
  if (auto error = keys_error<N>(times, values)) return *std::move(error);
  std::vector<detail::CubicPiece<N>> pieces;
  pieces.reserve(times.size() - 1);
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    pieces.push_back(detail::CubicPiece<N>::line(values[i], values[i + 1]));
  }
  return TimedCurve(std::vector<double>(times.begin(), times.end()), std::move(pieces));
}

template <int N>
Result<TimedCurve<N>, std::string> TimedCurve<N>::hermite(std::span<const double> times,
                                                          std::span<const Point> values,
                                                          std::span<const Point> derivatives) {
  if (auto error = keys_error<N>(times, values)) return *std::move(error);
  if (auto error = keys_error<N>(times, derivatives, "derivatives", "derivative")) return *std::move(error);
  return from_derivatives(times, values, derivatives);
}

template <int N>
typename TimedCurve<N>::Point TimedCurve<N>::at(double time) const {
  const TimeLocation here = locate(times_, time);
  return pieces_[here.piece].at(here.x);
}

template <int N>
typename TimedCurve<N>::Point TimedCurve<N>::derivative(double time) const {
  if (!(time >= start_time() && time <= end_time())) return Point(0.0);
  const TimeLocation here = locate(times_, time);
  return pieces_[here.piece].derivative(here.x) / (times_[here.piece + 1] - times_[here.piece]);
}

template class TimedCurve<1>;
template class TimedCurve<2>;
template class TimedCurve<3>;

DistanceCurve DistanceCurve::from_distance(TimedCurve<1> distance) { return DistanceCurve(std::move(distance)); }

// A cubic Hermite piece with S's values and slopes V at both ends reproduces a quadratic S exactly.
Result<DistanceCurve, std::string> DistanceCurve::from_velocity(std::span<const double> times,
                                                                std::span<const double> velocities) {
  std::vector<glm::dvec1> v(velocities.begin(), velocities.end());
  if (auto error = keys_error<1>(times, v, "velocities", "velocity")) return *std::move(error);
  std::vector<glm::dvec1> s(times.size(), glm::dvec1(0.0));
  for (std::size_t i = 1; i < times.size(); ++i) s[i] = s[i - 1] + 0.5 * (times[i] - times[i - 1]) * (v[i - 1] + v[i]);
  return DistanceCurve(std::move(TimedCurve<1>::hermite(times, s, v)).value());
}

RotationTrack::RotationTrack(std::vector<double> times, std::vector<glm::dquat> keys, Interpolation interpolation)
    : times_(std::move(times)), keys_(std::move(keys)), interpolation_(interpolation) {
  if (interpolation_ != Interpolation::squad) return;
  controls_.reserve(keys_.size());
  for (std::size_t i = 0; i < keys_.size(); ++i) controls_.push_back(quadrangle_point(times_, keys_, i));
}

Result<RotationTrack, std::string> RotationTrack::make(std::span<const double> times,
                                                       std::span<const glm::dquat> rotations,
                                                       Interpolation interpolation) {
  if (auto error = keys_error(times, rotations.size(), "rotations")) return *std::move(error);
  std::vector<glm::dquat> keys;
  keys.reserve(rotations.size());
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    const glm::dquat& q = rotations[i];
    if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) {
      return indexed("rotation", i, "is not finite");
    }
    if (std::abs(glm::length(q) - 1.0) > 1e-6) return indexed("rotation", i, "is not a unit quaternion");
    const glm::dquat unit = glm::normalize(q);
    keys.push_back(i > 0 && glm::dot(keys.back(), unit) < 0.0 ? -unit : unit);
  }
  return RotationTrack(std::vector<double>(times.begin(), times.end()), std::move(keys), interpolation);
}

glm::dquat RotationTrack::at(double time) const {
  const TimeLocation here = locate(times_, time);
  const std::size_t i = here.piece;
  glm::dquat q = slerp(keys_[i], keys_[i + 1], here.x);
  if (interpolation_ == Interpolation::squad) {
    q = slerp(q, slerp(controls_[i], controls_[i + 1], here.x), 2.0 * here.x * (1.0 - here.x));
  }
  return glm::normalize(q);
}

}  // namespace strider::motion
