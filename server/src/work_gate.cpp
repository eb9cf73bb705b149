#include "work_gate.h"

#include <array>
#include <chrono>
#include <utility>

#include <boost/asio/post.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/this_coro.hpp>
#include <boost/asio/use_awaitable.hpp>

namespace strider::server {

namespace asio = boost::asio;

asio::awaitable<WorkGate::Turn> WorkGate::enter() {
  const auto wake = std::make_shared<asio::steady_timer>(co_await asio::this_coro::executor,
                                                         asio::steady_timer::time_point::max());
  {
    const std::lock_guard lock(mutex_);
    if (free_ > 0) {
      --free_;
      co_return Turn(this);
    }
    waiting_.push_back(wake);
  }
  // leave() expires the timer on this coroutine's strand, so not before this coroutine waits here;
  // the turn it hands over is already counted as taken.
  boost::system::error_code woken;
  co_await wake->async_wait(asio::redirect_error(asio::use_awaitable, woken));
  co_return Turn(this);
}

void WorkGate::leave() {
  std::shared_ptr<asio::steady_timer> next;
  {
    const std::lock_guard lock(mutex_);
    if (waiting_.empty()) {
      ++free_;
      return;
    }
    next = std::move(waiting_.front());
    waiting_.pop_front();
  }
  asio::post(next->get_executor(), [next] { next->expires_at(asio::steady_timer::time_point::min()); });
}

bool may_work_long(std::string_view request) {
  static constexpr std::array<std::string_view, 8> long_ops = {"gait.stream", "stream.update", "gait.sample",
                                                               "gait.report", "motion.sample", "export.bvh",
                                                               "export.gltf", "humanoid.load"};
  for (const std::string_view op : long_ops) {
    if (request.find(op) != std::string_view::npos) return true;
  }
  return false;
}

}  // namespace strider::server
