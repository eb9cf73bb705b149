#pragma once
// Turns for long work. Building walks (a stream of thousands of characters, each of its own walk,
// takes seconds) runs on the thread of the connection that asked for it; with every thread so
// busy, every other connection and every running stream would wait. Requests that may build or
// sample at length take turns through a gate that lets them onto all threads but one, so the rest
// of the server always has a thread. Waiters get their turn in the order they came.

#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string_view>
#include <utility>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/steady_timer.hpp>

namespace strider::server {

class WorkGate {
 public:
  explicit WorkGate(std::size_t turns) : free_(turns) {}

  // Held from enter() until destroyed: one of the gate's turns.
  class Turn {
   public:
    explicit Turn(WorkGate* gate) : gate_(gate) {}
    Turn(Turn&& other) noexcept : gate_(std::exchange(other.gate_, nullptr)) {}
    Turn(const Turn&) = delete;
    Turn& operator=(const Turn&) = delete;
    Turn& operator=(Turn&&) = delete;
    ~Turn() {
      if (gate_ != nullptr) gate_->leave();
    }

   private:
    WorkGate* gate_;
  };

  // Waits for a turn. The calling coroutine's executor must be a strand (a connection's).
  boost::asio::awaitable<Turn> enter();

 private:
  void leave();

  std::mutex mutex_;
  std::size_t free_;
  std::deque<std::shared_ptr<boost::asio::steady_timer>> waiting_;  // cancelled to wake its waiter
};

// Whether a request (by its text) is of the long kind: it may build walks or sample many frames.
bool may_work_long(std::string_view request);

}  // namespace strider::server
