// bench_arclength: the cost of moving along a path by arc length, Curve<3>::at_length, on a 3-D
// Cardinal spline shaped like a walking pelvis path, with plain Curve<3>::at for scale. Method:
// bench/README.md.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include "strider/motion/curve.h"

#include "timing.h"

namespace {

namespace bench = strider::bench;
namespace motion = strider::motion;
using Point = motion::CurvePoint<3>;

constexpr std::size_t query_count = 4096;  // cycled through, so that no call repeats the previous one's work
constexpr int knot_count = 16;

// A pelvis path of the Little humanoid (about 7.4 units tall) walking and slowly turning: a knot
// every half step of 1.5 units forward, swaying 0.15 to either side, bobbing 0.05, turning 0.05 rad
// per knot.
motion::Curve<3> walking_path() {
  std::vector<Point> knots;
  Point at(0.0, 4.0, 0.0);
  double heading = 0.0;
  for (int k = 0; k < knot_count; ++k) {
    const double side = k % 2 == 0 ? 1.0 : -1.0;
    const Point forward(std::sin(heading), 0.0, std::cos(heading));
    const Point left(std::cos(heading), 0.0, -std::sin(heading));
    knots.push_back(at + 0.15 * side * left + Point(0.0, 0.05 * side, 0.0));
    at += 1.5 * forward;
    heading += 0.05;
  }
  return motion::Curve<3>::cardinal(knots).value();
}

// A query over `values` (arc lengths or parameters), cycled; the checksum reads every result so
// that none can be dropped.
template <class Query>
struct Timed {
  Query query;
  std::vector<double> values;
  double checksum = 0.0;

  void operator()(std::size_t call) { checksum += query(values[call % values.size()]).x; }
};

template <class Query>
Timed<Query> timed(Query query, std::vector<double> values) {
  return {query, std::move(values), 0.0};
}

std::vector<double> uniform_values(double upper, std::mt19937& random) {
  std::uniform_real_distribution<double> uniform(0.0, upper);
  std::vector<double> values(query_count);
  for (double& value : values) value = uniform(random);
  return values;
}

void report(const char* what, const bench::Timing& timing) {
  const auto [fastest, slowest] = std::minmax_element(timing.ns_per_call.begin(), timing.ns_per_call.end());
  std::printf("%s: %.1f ns per call (median of %d runs of %zu calls; runs %.1f..%.1f)\n", what,
              bench::median(timing.ns_per_call), bench::run_count, timing.calls, *fastest, *slowest);
}

}  // namespace

int main() {
  const motion::Curve<3> path = walking_path();
  std::mt19937 random(20240611);
  auto at_length = timed([&path](double s) { return path.at_length(s); }, uniform_values(path.length(), random));
  auto at = timed([&path](double u) { return path.at(u); }, uniform_values(knot_count - 1.0, random));
  // Interleaved, alternating which goes first, so that machine noise falls on both alike.
  const auto [at_length_timing, at_timing] = bench::time_pair(at_length, at);

  std::printf("walking path: Cardinal spline (tension 0) of %zu knots, %.3f units long\n", path.knot_count(),
              path.length());
  report("Curve<3>::at_length, random arc lengths", at_length_timing);
  report("Curve<3>::at, random parameters (for scale)", at_timing);
  std::printf("checksum %.6g %.6g\n", at_length.checksum, at.checksum);
  std::printf("figure arclength_query_ns %.1f ns\n", bench::median(at_length_timing.ns_per_call));
}
