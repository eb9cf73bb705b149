#include "helping_workers.h"

#include <thread>

#include <boost/asio/post.hpp>

namespace strider::server {

void HelpingWorkers::run(std::size_t count, const std::function<void(std::size_t)>& piece) {
  if (helpers_ == 0 || count < 2) {
    for (std::size_t k = 0; k < count; ++k) piece(k);
    return;
  }
  const auto pieces = static_cast<std::uint32_t>(count);
  const std::uint32_t round = ++round_;
  piece_ = &piece;
  done_.store(0, std::memory_order_relaxed);
  ticket_.store(std::uint64_t{round} << 32, std::memory_order_release);
  for (unsigned h = 0; h < helpers_ && h + 1 < pieces; ++h) {
    boost::asio::post(pool_, [self = shared_from_this(), round, pieces] { self->help(round, pieces); });
  }
  help(round, pieces);
  while (done_.load(std::memory_order_acquire) < pieces) std::this_thread::yield();
}

void HelpingWorkers::help(std::uint32_t round, std::uint32_t count) {
  for (;;) {
    std::uint64_t ticket = ticket_.load(std::memory_order_acquire);
    do {
      if (ticket >> 32 != round || static_cast<std::uint32_t>(ticket) >= count) return;
    } while (!ticket_.compare_exchange_weak(ticket, ticket + 1, std::memory_order_acq_rel, std::memory_order_acquire));
    (*piece_)(static_cast<std::uint32_t>(ticket));
    done_.fetch_add(1, std::memory_order_release);
    // Between pieces the core goes to whatever else is waiting for it, if anything: a process
    // woken meanwhile (a client reading the frame just sent) waits a piece at most, not until the
    // scheduler's next tick (4 ms at 250 Hz; making a crowd's frame on every core takes several).
    std::this_thread::yield();
  }
}

}  // namespace strider::server
