// The timing helpers the benchmarks share: runs of about run_length each, run_count of them, the
// median run giving the figure. Method: bench/README.md.

#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <utility>
#include <vector>

namespace strider::bench {

using Clock = std::chrono::steady_clock;

inline constexpr int run_count = 31;
inline constexpr std::chrono::duration<double, std::nano> run_length = std::chrono::milliseconds(20);

// One timed run: ns per call over `calls` calls. `call(i)` makes call number i.
template <class Call>
double time_run(Call& call, std::size_t calls) {
  const auto start = Clock::now();
  for (std::size_t i = 0; i < calls; ++i) call(i);
  return std::chrono::duration<double, std::nano>(Clock::now() - start).count() / static_cast<double>(calls);
}

// The number of calls that makes a run last about run_length; also warms the caches up.
template <class Call>
std::size_t calls_per_run(Call& call) {
  std::size_t calls = 64;
  while (time_run(call, calls) * static_cast<double>(calls) < run_length.count() / 10) calls *= 2;
  return std::max<std::size_t>(1, static_cast<std::size_t>(run_length.count() / time_run(call, calls)));
}

// The middle value (of an odd count, as run_count is).
inline double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// The calls per run of one callable and the ns per call of each of its runs.
struct Timing {
  std::size_t calls = 0;
  std::vector<double> ns_per_call;
};

// run_count runs of each of `a` and `b`, interleaved, alternating which goes first, so that machine
// noise falls on both alike.
template <class A, class B>
std::pair<Timing, Timing> time_pair(A& a, B& b) {
  Timing a_timing{calls_per_run(a), {}};
  Timing b_timing{calls_per_run(b), {}};
  for (int run = 0; run < run_count; ++run) {
    if (run % 2 == 0) {
      a_timing.ns_per_call.push_back(time_run(a, a_timing.calls));
      b_timing.ns_per_call.push_back(time_run(b, b_timing.calls));
    } else {
      b_timing.ns_per_call.push_back(time_run(b, b_timing.calls));
      a_timing.ns_per_call.push_back(time_run(a, a_timing.calls));
    }
  }
  return {std::move(a_timing), std::move(b_timing)};
}

}  // namespace strider::bench
