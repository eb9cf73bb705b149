#pragma once
// What every connection of a server shares: its options, the protocol service, the metrics, the
// event loop and what shutdown needs to wind the connections down.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>

#include "server.h"
#include "spare_descriptor.h"
#include "web_files.h"
#include "work_gate.h"

namespace strider::server {

// A limit given in seconds (ServerLimits), as a duration of the clock that the server's timers use.
inline std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

struct Server::State {
  explicit State(ServerOptions o)
      : options(std::move(o)), service(options.service), metrics(options.service.limits.max_memory_bytes) {}

  ServerOptions options;
  protocol::Service service;
  Metrics metrics;
  WebFiles web_files;
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor tcp_acceptor{io};
  boost::asio::ip::tcp::acceptor http_acceptor{io};
  std::optional<boost::asio::signal_set> signals;  // made before the ports are announced, so no signal is missed
  std::atomic<bool> shutting_down{false};
  std::atomic<std::size_t> connections{0};
  std::atomic<std::uint32_t> next_stream{1};
  unsigned threads = 1;  // of the pool serving `io`
  std::optional<WorkGate> long_work;  // all threads but one, once `threads` is known
  SpareDescriptor spare_descriptor;

  // What shutdown calls to wind each open connection down, by connection number.
  std::mutex closers_mutex;
  std::map<std::uint64_t, std::function<void()>> closers;
  std::uint64_t next_connection = 0;

  const protocol::Limits& limits() const { return service.limits(); }

  // Answers one request for a connection whose streams are `streams`, and counts it.
  std::string answer(protocol::Request request, protocol::StreamHost* streams) {
    const auto start = std::chrono::steady_clock::now();
    protocol::Answer answer = service.answer(std::move(request), streams);
    metrics.request(answer.op, answer.outcome, std::chrono::steady_clock::now() - start);
    if (answer.outcome == "limit_exceeded") {
      log(*this, LogLevel::warning, std::string("a request went beyond a limit: ").append(answer.reply));
    }
    return std::move(answer.reply);
  }

  // Refuses a request as overloaded, saying why, and counts it.
  std::string refuse(const protocol::Request& request, std::string_view why) {
    metrics.request(std::string(request.op()), "overloaded", {});
    return service.overloaded(request, why);
  }

  // Whether the streams and queued bytes hold the memory budget, so that work that may take more
  // memory is refused.
  bool memory_spent() const { return metrics.memory_held() >= static_cast<std::int64_t>(limits().max_memory_bytes); }

  // Charges a stream's bytes to the memory budget; false, nothing charged, when they do not fit.
  // Connections charge at once without a lock, so together they may pass it by a stream or so.
  bool charge_stream(std::size_t bytes) {
    if (metrics.memory_held() + static_cast<std::int64_t>(bytes) > static_cast<std::int64_t>(limits().max_memory_bytes)) {
      return false;
    }
    metrics.stream_memory(static_cast<std::int64_t>(bytes));
    return true;
  }
};

// Counts a connection while it lives, HTTP, TCP or WebSocket, and holds how shutdown winds it down.
class Connection {
 public:
  explicit Connection(Server::State& state) : state_(state) {
    ++state_.connections;
    state_.metrics.connection_opened();
    const std::lock_guard lock(state_.closers_mutex);
    id_ = state_.next_connection++;
  }
  ~Connection() {
    {
      const std::lock_guard lock(state_.closers_mutex);
      state_.closers.erase(id_);
    }
    state_.metrics.connection_closed();
    --state_.connections;
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // What shutdown calls, from any thread, to wind the connection down; replaces what was set before.
  void on_shutdown(std::function<void()> close) {
    const std::lock_guard lock(state_.closers_mutex);
    state_.closers.insert_or_assign(id_, std::move(close));
  }

 private:
  Server::State& state_;
  std::uint64_t id_ = 0;
};

}  // namespace strider::server
