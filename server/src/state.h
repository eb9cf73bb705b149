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
#include "web_files.h"
#include "work_gate.h"

namespace strider::server {

struct Server::State {
  explicit State(ServerOptions o) : options(std::move(o)), service(options.service) {}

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

  // What shutdown calls to wind each open connection down, by connection number.
  std::mutex closers_mutex;
  std::map<std::uint64_t, std::function<void()>> closers;
  std::uint64_t next_connection = 0;

  const protocol::Limits& limits() const { return service.limits(); }

  // Answers one request for a connection whose streams are `streams`, and counts it.
  std::string answer(std::string_view request, protocol::StreamHost* streams) {
    const auto start = std::chrono::steady_clock::now();
    protocol::Answer answer = service.answer(request, streams);
    metrics.request(answer.op, answer.outcome, std::chrono::steady_clock::now() - start);
    if (answer.outcome == "limit_exceeded") {
      log(*this, LogLevel::warning, std::string("a request went beyond a limit: ").append(answer.reply));
    }
    return std::move(answer.reply);
  }
};

// Counts a connection while it lives and registers how shutdown winds it down.
class Connection {
 public:
  Connection(Server::State& state, std::function<void()> close) : state_(state) {
    ++state_.connections;
    state_.metrics.connection_opened();
    const std::lock_guard lock(state_.closers_mutex);
    id_ = state_.next_connection++;
    state_.closers.emplace(id_, std::move(close));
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

 private:
  Server::State& state_;
  std::uint64_t id_ = 0;
};

}  // namespace strider::server
