#pragma once
// Counters for GET /metrics, in Prometheus's text format. Updated from any thread.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace strider::server {

class Metrics {
 public:
  explicit Metrics(std::size_t memory_budget_bytes) : memory_budget_bytes_(memory_budget_bytes) {}

  // One request answered: its operation ("" when unreadable), its outcome ("ok" or an error code)
  // and how long the service took.
  void request(const std::string& op, const std::string& outcome, std::chrono::nanoseconds took);
  void connection_opened() { ++connections_; }
  void connection_closed() { --connections_; }
  void connection_refused() { ++connections_refused_; }
  void queued(std::int64_t bytes) { queued_bytes_ += bytes; }
  void stream_memory(std::int64_t bytes) { stream_bytes_ += bytes; }
  // What the running streams and every connection's queued bytes hold.
  std::int64_t memory_held() const { return stream_bytes_.load() + queued_bytes_.load(); }
  void stream_started() { ++streams_; }
  void stream_ended() { --streams_; }
  void frame_sent() { ++frames_sent_; }
  void frames_dropped(std::uint64_t count) { frames_dropped_ += count; }
  void late_tick() { ++late_ticks_; }
  void slow_reader_closed() { ++slow_readers_closed_; }
  void long_request_waiting(std::int64_t change) { long_requests_waiting_ += change; }

  std::string text() const;

 private:
  // Latency buckets, microseconds; the last one is +Inf.
  static constexpr std::array<double, 12> bucket_bounds_us = {5, 10, 25, 50, 100, 250, 500, 1000, 2500, 5000, 10000, 50000};

  mutable std::mutex mutex_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> requests_;  // (op, outcome)
  std::array<std::uint64_t, bucket_bounds_us.size() + 1> latency_buckets_{};
  double latency_sum_seconds_ = 0.0;
  std::uint64_t latency_count_ = 0;
  std::atomic<std::int64_t> connections_{0};
  std::atomic<std::uint64_t> connections_refused_{0};
  std::atomic<std::int64_t> queued_bytes_{0};
  std::atomic<std::int64_t> stream_bytes_{0};
  const std::size_t memory_budget_bytes_;
  std::atomic<std::int64_t> streams_{0};
  std::atomic<std::uint64_t> frames_sent_{0};
  std::atomic<std::uint64_t> frames_dropped_{0};
  std::atomic<std::uint64_t> late_ticks_{0};
  std::atomic<std::uint64_t> slow_readers_closed_{0};
  std::atomic<std::int64_t> long_requests_waiting_{0};
};

}  // namespace strider::server
