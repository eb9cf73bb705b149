#pragma once
// Pieces of a stream's posing run on the pool's other threads as well as the connection's own. The
// connection's thread offers the pieces to the pool and runs them itself too, each piece taken once
// by whichever thread comes first; it then waits only for pieces another thread has taken (one at
// most per helper), never for a helper to start: a pool busy with other work costs nothing but the
// offer, and the stream is posed on one thread as before.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

#include <boost/asio/any_io_executor.hpp>

#include "strider/protocol/stream.h"

namespace strider::server {

class HelpingWorkers final : public protocol::Workers, public std::enable_shared_from_this<HelpingWorkers> {
 public:
  // `pool` runs the helpers: the io_context's executor (not a strand), served by `helpers` threads
  // besides the caller's.
  HelpingWorkers(boost::asio::any_io_executor pool, unsigned helpers) : pool_(std::move(pool)), helpers_(helpers) {}

  void run(std::size_t count, const std::function<void(std::size_t)>& piece) override;

 private:
  void help(std::uint32_t round, std::uint32_t count);

  boost::asio::any_io_executor pool_;
  unsigned helpers_;
  // The round (high 32 bits) and its next piece (low 32 bits), taken together: a helper that comes
  // after its round ended takes nothing of the next.
  std::atomic<std::uint64_t> ticket_{0};
  std::atomic<std::uint32_t> done_{0};  // pieces of the round run
  std::uint32_t round_ = 0;
  const std::function<void(std::size_t)>* piece_ = nullptr;  // the round's; read only by who took a piece
};

}  // namespace strider::server
