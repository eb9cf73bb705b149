#include "metrics.h"

#include <cstdio>

namespace strider::server {

void Metrics::request(const std::string& op, const std::string& outcome, std::chrono::nanoseconds took) {
  const double us = std::chrono::duration<double, std::micro>(took).count();
  std::size_t bucket = 0;
  while (bucket < bucket_bounds_us.size() && us > bucket_bounds_us[bucket]) ++bucket;
  const std::lock_guard lock(mutex_);
  ++requests_[{op, outcome}];
  ++latency_buckets_[bucket];
  latency_sum_seconds_ += us * 1e-6;
  ++latency_count_;
}

std::string Metrics::text() const {
  std::string out;
  char line[512];
  const std::lock_guard lock(mutex_);
  out += "# HELP strider_requests_total Requests answered, by operation and outcome.\n";
  out += "# TYPE strider_requests_total counter\n";
  for (const auto& [key, count] : requests_) {
    std::snprintf(line, sizeof line, "strider_requests_total{op=\"%s\",outcome=\"%s\"} %llu\n", key.first.c_str(),
                  key.second.c_str(), static_cast<unsigned long long>(count));
    out += line;
  }
  out += "# HELP strider_request_duration_seconds Time the service took per request.\n";
  out += "# TYPE strider_request_duration_seconds histogram\n";
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < latency_buckets_.size(); ++i) {
    cumulative += latency_buckets_[i];
    if (i < bucket_bounds_us.size()) {
      std::snprintf(line, sizeof line, "strider_request_duration_seconds_bucket{le=\"%g\"} %llu\n",
                    bucket_bounds_us[i] * 1e-6, static_cast<unsigned long long>(cumulative));
    } else {
      std::snprintf(line, sizeof line, "strider_request_duration_seconds_bucket{le=\"+Inf\"} %llu\n",
                    static_cast<unsigned long long>(cumulative));
    }
    out += line;
  }
  std::snprintf(line, sizeof line, "strider_request_duration_seconds_sum %.9f\nstrider_request_duration_seconds_count %llu\n",
                latency_sum_seconds_, static_cast<unsigned long long>(latency_count_));
  out += line;
  std::snprintf(line, sizeof line,
                "# HELP strider_connections Open connections.\n# TYPE strider_connections gauge\nstrider_connections %lld\n"
                "# HELP strider_connections_refused_total Clients refused: too many connections, or no file descriptor left.\n"
                "# TYPE strider_connections_refused_total counter\nstrider_connections_refused_total %llu\n"
                "# HELP strider_queued_bytes Reply, event and frame bytes waiting to be sent.\n"
                "# TYPE strider_queued_bytes gauge\nstrider_queued_bytes %lld\n",
                static_cast<long long>(connections_.load()), static_cast<unsigned long long>(connections_refused_.load()),
                static_cast<long long>(queued_bytes_.load()));
  out += line;
  std::snprintf(line, sizeof line,
                "# HELP strider_stream_memory_bytes What the running streams hold (their walks, poses and frames).\n"
                "# TYPE strider_stream_memory_bytes gauge\nstrider_stream_memory_bytes %lld\n"
                "# HELP strider_memory_budget_bytes max_memory_bytes: what streams and queued bytes may hold together.\n"
                "# TYPE strider_memory_budget_bytes gauge\nstrider_memory_budget_bytes %zu\n",
                static_cast<long long>(stream_bytes_.load()), memory_budget_bytes_);
  out += line;
  std::snprintf(line, sizeof line,
                "# HELP strider_streams Running streams.\n# TYPE strider_streams gauge\nstrider_streams %lld\n"
                "# HELP strider_frames_sent_total Stream frames written.\n# TYPE strider_frames_sent_total counter\n"
                "strider_frames_sent_total %llu\n",
                static_cast<long long>(streams_.load()), static_cast<unsigned long long>(frames_sent_.load()));
  out += line;
  std::snprintf(line, sizeof line,
                "# HELP strider_frames_dropped_total Stream frames not sent: stale behind a slow reader, or overdue.\n"
                "# TYPE strider_frames_dropped_total counter\nstrider_frames_dropped_total %llu\n"
                "# HELP strider_late_ticks_total Stream ticks more than 5 ms after their frame was due.\n"
                "# TYPE strider_late_ticks_total counter\nstrider_late_ticks_total %llu\n",
                static_cast<unsigned long long>(frames_dropped_.load()), static_cast<unsigned long long>(late_ticks_.load()));
  out += line;
  std::snprintf(line, sizeof line,
                "# HELP strider_slow_readers_closed_total Connections closed for staying behind their streams.\n"
                "# TYPE strider_slow_readers_closed_total counter\nstrider_slow_readers_closed_total %llu\n"
                "# HELP strider_long_requests_waiting Requests that may work long waiting for a turn (all threads but one).\n"
                "# TYPE strider_long_requests_waiting gauge\nstrider_long_requests_waiting %lld\n",
                static_cast<unsigned long long>(slow_readers_closed_.load()), static_cast<long long>(long_requests_waiting_.load()));
  out += line;
  return out;
}

}  // namespace strider::server
