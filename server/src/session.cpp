#include "session.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/websocket.hpp>

#include "helping_workers.h"

namespace strider::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using asio::awaitable;
using boost::system::error_code;
using Clock = std::chrono::steady_clock;
using State = Server::State;

auto with_error(error_code& ec) { return asio::redirect_error(asio::use_awaitable, ec); }

constexpr auto late_tick = std::chrono::milliseconds(5);
// A connection's run of brief requests gives the other connections' work (stream ticks above all) a
// turn of its thread this often.
constexpr auto work_slice = std::chrono::microseconds(500);
// A request text this long may take milliseconds to read alone, so it is read in a long-work turn.
constexpr std::size_t large_request_bytes = 64 * 1024;
constexpr auto slow_reader_grace = std::chrono::seconds(1);  // to send a slow reader its closed events

enum class Payload { text, binary };

// Why a connection ends: the client left, or the server winds it down.
enum class Ending { client, shutdown, slow_reader, idle };

// What the streams' closed events say when the server ends a connection; nothing for a client
// gone (none would read it) or an idle connection (it has no stream).
std::optional<std::string_view> closed_reason_of(Ending ending) {
  if (ending == Ending::shutdown) return "shutdown";
  if (ending == Ending::slow_reader) return "slow_reader";
  return std::nullopt;
}

struct StreamState {
  StreamState(const asio::any_io_executor& executor, std::uint32_t stream_id, std::unique_ptr<protocol::WalkStream> walk)
      : id(stream_id), stream(std::move(walk)), next_frame(stream->timing().first_frame), ticker(executor) {}

  // A frame waiting for the writer has been made, so counts as sent unless a newer one replaces it.
  protocol::StreamTotals totals() const { return {sent + (queued ? 1u : 0u), dropped, next_frame}; }

  std::uint32_t id;
  std::unique_ptr<protocol::WalkStream> stream;
  std::size_t charged_bytes = 0;  // of the server's memory budget
  std::uint64_t next_frame;
  Clock::time_point first_due;  // when the first frame was sent: frame k is due (k - first) / fps later
  std::string pending;          // the newest frame, waiting for the writer while `queued`
  std::string writing;          // the frame being written; the two swap, so frames allocate nothing
  bool queued = false;
  bool ended = false;
  // The tick waits for the frame it sent to be written before it makes the next (write_ahead): the
  // writer wakes it, saying it was `written`.
  bool make_next_when_written = false;
  bool written = false;
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;
  asio::steady_timer ticker;
};

// A reply or event (text), or the frame waiting in a stream.
struct Outgoing {
  std::string text;
  std::shared_ptr<StreamState> frame;
};

// Waits until woken: a timer that never expires by itself, cancelled to wake its waiter.
class Signal {
 public:
  explicit Signal(const asio::any_io_executor& executor) : timer_(executor, Clock::time_point::max()) {}
  awaitable<void> wait() {
    timer_.expires_at(Clock::time_point::max());
    error_code ignored;
    co_await timer_.async_wait(with_error(ignored));
  }
  void notify() { timer_.cancel(); }

 private:
  asio::steady_timer timer_;
};

class Session : public protocol::StreamHost, public std::enable_shared_from_this<Session> {
 public:
  Session(std::shared_ptr<State> state, asio::any_io_executor executor)
      : state_(std::move(state)),
        executor_(std::move(executor)),
        wake_writer_(executor_),
        room_(executor_),
        writer_finished_(executor_),
        idle_timer_(executor_),
        hard_deadline_(executor_),
        last_activity_(Clock::now()) {}
  ~Session() override = default;

  // Serves the connection, counted by `connection`, until it ends.
  awaitable<void> run(Connection& connection) {
    const std::shared_ptr<Session> self = shared_from_this();
    connection.on_shutdown([weak = weak_from_this(), executor = executor_] {
      asio::post(executor, [weak] {
        if (const auto session = weak.lock()) session->wind_down(Ending::shutdown);
      });
    });
    if (state_->shutting_down) wind_down(Ending::shutdown);
    asio::co_spawn(executor_, [](std::shared_ptr<Session> session) -> awaitable<void> { co_await session->write_messages(); }(self),
                   asio::detached);
    asio::co_spawn(executor_, [](std::shared_ptr<Session> session) -> awaitable<void> { co_await session->watch_idle(); }(self),
                   asio::detached);
    co_await read_requests();
    wind_down(Ending::client);
    while (!writer_done_) co_await writer_finished_.wait();
    hard_deadline_.cancel();
    idle_timer_.cancel();
  }

  std::size_t stream_count() const override { return streams_.size(); }

  std::optional<std::uint32_t> start(std::unique_ptr<protocol::WalkStream> walk) override {
    const std::size_t bytes = walk->memory_bytes();
    if (!state_->charge_stream(bytes)) return std::nullopt;
    const std::uint32_t id = state_->next_stream++;
    auto stream = std::make_shared<StreamState>(executor_, id, std::move(walk));
    stream->charged_bytes = bytes;
    streams_.emplace(id, stream);
    state_->metrics.stream_started();
    asio::co_spawn(executor_,
                   [](std::shared_ptr<Session> session, std::shared_ptr<StreamState> s) -> awaitable<void> {
                     co_await session->tick(std::move(s));
                   }(shared_from_this(), stream),
                   asio::detached);
    return id;
  }

  std::optional<Running> find(std::uint32_t id) override {
    const auto found = streams_.find(id);
    if (found == streams_.end()) return std::nullopt;
    return Running{found->second->stream.get(), found->second->next_frame};
  }

  std::optional<protocol::StreamTotals> stop(std::uint32_t id) override {
    const auto found = streams_.find(id);
    if (found == streams_.end()) return std::nullopt;
    const protocol::StreamTotals totals = found->second->totals();
    end_stream(*found->second, std::nullopt);  // the reply to stream.stop is its last word
    return totals;
  }

 protected:
  // Reads and answers requests until the client leaves or the connection winds down.
  virtual awaitable<void> read_requests() = 0;
  virtual awaitable<error_code> write(std::string_view message, Payload payload) = 0;
  // After everything queued is written: ends the connection in its transport's way.
  virtual awaitable<void> close(Ending ending) = 0;
  // Ends the connection at once, failing whatever is pending on it.
  virtual void abort() = 0;

  State& state() { return *state_; }
  bool winding_down() const { return ending_.has_value(); }

  // Answers one request's text. A large text is read, and a request that may work long answered, in
  // a turn of the long-work gate; the latter is refused while the server's memory budget is spent.
  awaitable<std::string> answer(std::string_view text) {
    std::optional<WorkGate::Turn> turn;
    if (text.size() > large_request_bytes) turn.emplace(co_await long_work_turn());
    protocol::Request request = state_->service.read(text);
    if (request.may_work_long()) {
      if (!turn) turn.emplace(co_await long_work_turn());
      if (state_->memory_spent()) {
        co_return state_->refuse(request, "the server's streams and queued bytes hold its memory budget (max_memory_bytes); try again later");
      }
    }
    const bool changes_streams = request.op() == "stream.update";
    std::string reply = state_->answer(std::move(request), this);
    if (changes_streams) recharge_streams();
    last_activity_ = Clock::now();
    co_return reply;
  }

  // The replies to pipelined requests, in order, one per line. They are answered on this connection's
  // strand, which gives its thread to others' work every work_slice, so that a long batch of brief
  // requests keeps one thread only now and then.
  awaitable<std::string> answer_all(const std::vector<std::string_view>& lines) {
    std::string replies;
    auto slice_began = Clock::now();
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (i > 0) replies.push_back('\n');
      replies.append(co_await answer(lines[i]));
      if (Clock::now() - slice_began > work_slice) {
        co_await asio::post(executor_, asio::use_awaitable);
        slice_began = Clock::now();
      }
    }
    co_return replies;
  }

  // Queues a reply or an event; these are never dropped.
  void send(std::string message) {
    reply_bytes_ += message.size();
    queued(static_cast<std::int64_t>(message.size()));
    enqueue({std::move(message), nullptr});
  }

  // Writes a reply at once when nothing else waits or is being written (as a lone request's reply
  // usually finds it: no hand-over to the writer, no wake-up of another thread), else queues it.
  awaitable<void> reply(std::string message) {
    if (writing_ || !queue_.empty() || ending_) {
      send(std::move(message));
      co_return;
    }
    writing_ = true;
    if (!behind_since_) behind_since_ = Clock::now();
    const error_code ec = co_await write(message, Payload::text);
    writing_ = false;
    if (ec) {
      fail_writing();
      co_return;
    }
    if (!queue_.empty() || ending_) wake_writer_.notify();
    if (queue_.empty()) {
      behind_since_.reset();
      start_waiting_streams();
    }
  }

  // Waits while too many reply bytes wait to be written; false when the connection winds down.
  awaitable<bool> wait_for_room() {
    while (reply_bytes_ > state_->limits().max_queued_bytes && !ending_) co_await room_.wait();
    co_return !ending_;
  }

 private:
  awaitable<WorkGate::Turn> long_work_turn() {
    state_->metrics.long_request_waiting(1);
    WorkGate::Turn turn = co_await state_->long_work->enter();
    state_->metrics.long_request_waiting(-1);
    co_return turn;
  }

  // After a change of streams' walks: what they hold, charged anew (running streams keep going,
  // whatever the budget).
  void recharge_streams() {
    for (auto& [id, stream] : streams_) {
      const std::size_t bytes = stream->stream->memory_bytes();
      state_->metrics.stream_memory(static_cast<std::int64_t>(bytes) - static_cast<std::int64_t>(stream->charged_bytes));
      stream->charged_bytes = bytes;
    }
  }

  void enqueue(Outgoing outgoing) {
    if (!behind_since_) behind_since_ = Clock::now();
    queue_.push_back(std::move(outgoing));
    wake_writer_.notify();
  }

  void queued(std::int64_t bytes) {
    queued_bytes_ += bytes;
    state_->metrics.queued(bytes);
  }

  void fail_writing() {
    broken_ = true;
    wind_down(Ending::client);
    abort();
    wake_writer_.notify();
  }

  awaitable<void> write_messages() {
    for (;;) {
      if (broken_) break;
      if (writing_ || queue_.empty()) {  // a reply being written at once, or nothing to write
        if (!writing_) {
          behind_since_.reset();
          start_waiting_streams();
        }
        if (ending_ && !writing_) break;
        co_await wake_writer_.wait();
        continue;
      }
      Outgoing next = std::move(queue_.front());
      queue_.pop_front();
      writing_ = true;
      error_code ec;
      if (next.frame) {
        StreamState& stream = *next.frame;
        stream.writing.swap(stream.pending);
        stream.queued = false;
        ++stream.sent;  // from now on: a stream that ends while it is written counts it (its client gets it)
        const bool binary = stream.stream->encoding() != protocol::FrameEncoding::json;
        ec = co_await write(stream.writing, binary ? Payload::binary : Payload::text);
        queued(-static_cast<std::int64_t>(stream.writing.size()));
        if (!ec) state_->metrics.frame_sent();
        if (std::exchange(stream.make_next_when_written, false)) {
          stream.written = true;
          stream.ticker.cancel();
        }
      } else {
        ec = co_await write(next.text, Payload::text);
        reply_bytes_ -= next.text.size();
        queued(-static_cast<std::int64_t>(next.text.size()));
        room_.notify();
      }
      writing_ = false;
      if (ec) {
        fail_writing();
        break;
      }
    }
    if (!broken_) co_await close(*ending_);
    queued(-queued_bytes_);
    writer_done_ = true;
    writer_finished_.notify();
  }

  // Streams begin once everything queued before them, the reply that started them among it, is
  // written: a big reply does not make their first frames late.
  void start_waiting_streams() {
    for (const auto& stream : waiting_to_start_) stream->ticker.cancel();
    waiting_to_start_.clear();
  }

  // Sends the stream's frames at their times until it ends. A tick later than a whole frame skips
  // to the frame now due: a stream keeps to the clock, which begins at its first frame, and what it
  // skips counts as dropped.
  awaitable<void> tick(std::shared_ptr<StreamState> stream) {
    const protocol::StreamTiming& timing = stream->stream->timing();
    co_await asio::post(executor_, asio::use_awaitable);  // co_spawn ran this inline: let the reply be made first
    if (writing_ || !queue_.empty()) {
      waiting_to_start_.push_back(stream);
      stream->ticker.expires_at(Clock::time_point::max());
      error_code ec;
      co_await stream->ticker.async_wait(with_error(ec));
      if (stream->ended) co_return;
    }
    write_ahead(*stream);  // the clock begins at the first frame, which is made before
    stream->first_due = Clock::now();
    for (;;) {
      const auto due = stream->first_due + seconds(static_cast<double>(stream->next_frame - timing.first_frame) / timing.fps);
      stream->ticker.expires_at(due);
      error_code ec;
      co_await stream->ticker.async_wait(with_error(ec));
      if (stream->ended) co_return;
      stream->make_next_when_written = false;
      if (std::exchange(stream->written, false)) {
        write_ahead(*stream);
        continue;
      }
      if (timing.end_frame && stream->next_frame >= *timing.end_frame) {
        end_stream(*stream, "finished");
        co_return;
      }
      const auto now = Clock::now();
      if (stream->next_frame == timing.first_frame) {
        stream->first_due = now;  // the clock begins at the first frame, so it is never skipped
      } else {
        skip_overdue(*stream, now - due);
      }
      push_frame(*stream);
      ++stream->next_frame;
      stream->make_next_when_written = true;
      if (close_if_behind(now)) co_return;
    }
  }

  // The next frame, made in the wait before it is due once the writer has written the frame before
  // (its write not held up by the making): its tick then only hands it over, so a crowd's frames
  // leave on time. Made on every thread of the pool that is free to help.
  void write_ahead(StreamState& stream) {
    const protocol::StreamTiming& timing = stream.stream->timing();
    if (timing.end_frame && stream.next_frame >= *timing.end_frame) return;
    if (!workers_) workers_ = std::make_shared<HelpingWorkers>(state_->io.get_executor(), state_->threads - 1);
    stream.stream->write_ahead(stream.id, stream.next_frame, *workers_);
  }

  void skip_overdue(StreamState& stream, Clock::duration late) {
    const protocol::StreamTiming& timing = stream.stream->timing();
    if (late > late_tick) state_->metrics.late_tick();
    auto overdue = static_cast<std::uint64_t>(std::chrono::duration<double>(late).count() * timing.fps);
    if (timing.end_frame) overdue = std::min(overdue, *timing.end_frame - 1 - stream.next_frame);
    if (overdue == 0) return;
    stream.next_frame += overdue;
    stream.dropped += overdue;
    state_->metrics.frames_dropped(overdue);
  }

  // A connection with streams whose output has not been idle for slow_reader_seconds is closed.
  bool close_if_behind(Clock::time_point now) {
    if (streams_.empty() || !behind_since_ || now - *behind_since_ <= seconds(state_->limits().slow_reader_seconds)) {
      return false;
    }
    log(*state_, LogLevel::warning, "closing a connection that stayed behind its streams");
    state_->metrics.slow_reader_closed();
    wind_down(Ending::slow_reader);
    return true;
  }

  void push_frame(StreamState& stream) {
    if (stream.queued && stream.stream->encoding() == protocol::FrameEncoding::delta) {
      ++stream.dropped;  // a delta frame is against the one before it, which must go out: this one is not sent
      state_->metrics.frames_dropped(1);
      return;
    }
    const auto stale = static_cast<std::int64_t>(stream.queued ? stream.pending.size() : 0);
    stream.stream->write_frame(stream.id, stream.next_frame, stream.pending);
    queued(static_cast<std::int64_t>(stream.pending.size()) - stale);
    if (stream.queued) {
      ++stream.dropped;  // the stale frame is replaced where it waits
      state_->metrics.frames_dropped(1);
      return;
    }
    stream.queued = true;
    enqueue({{}, streams_.at(stream.id)});
  }

  // Ends a stream, its closed event (when there is one to send) saying why.
  void end_stream(StreamState& stream, std::optional<std::string_view> reason) {
    if (stream.ended) return;
    stream.ended = true;
    stream.ticker.cancel();
    if (reason) send(protocol::stream_closed_event(stream.id, *reason, stream.totals()));
    state_->metrics.stream_ended();
    state_->metrics.stream_memory(-static_cast<std::int64_t>(stream.charged_bytes));
    last_activity_ = Clock::now();
    const std::uint32_t id = stream.id;
    streams_.erase(id);  // may destroy `stream`
  }

  // Starts winding the connection down: its streams end, the writer sends what is queued and then
  // closes, and whatever is still pending is cut off after a deadline.
  void wind_down(Ending ending) {
    if (ending_) return;
    ending_ = ending;
    const auto reason = closed_reason_of(ending);
    while (!streams_.empty()) end_stream(*streams_.begin()->second, reason);
    wake_writer_.notify();
    room_.notify();
    idle_timer_.cancel();
    hard_deadline_.expires_after(ending == Ending::slow_reader ? slow_reader_grace : state_->options.drain_timeout);
    hard_deadline_.async_wait([self = shared_from_this()](error_code ec) {
      if (!ec && !self->writer_done_) self->abort();
    });
  }

  // A connection with no request and no stream for idle_timeout_seconds is closed, and one with
  // streams that stays behind them even when none of them ticks (a reply it does not read).
  awaitable<void> watch_idle() {
    const auto idle = seconds(state_->limits().idle_timeout_seconds);
    const auto check = std::min(idle, seconds(state_->limits().slow_reader_seconds));
    while (!ending_) {
      idle_timer_.expires_at(std::min(last_activity_ + idle, Clock::now() + check));
      error_code ec;
      co_await idle_timer_.async_wait(with_error(ec));
      if (ending_) break;
      if (!streams_.empty()) {
        last_activity_ = Clock::now();
        close_if_behind(Clock::now());
      } else if (Clock::now() - last_activity_ >= idle) {
        log(*state_, LogLevel::debug, "closing an idle connection");
        wind_down(Ending::idle);
      }
    }
  }

  std::shared_ptr<State> state_;
  asio::any_io_executor executor_;
  std::deque<Outgoing> queue_;
  std::size_t reply_bytes_ = 0;    // of replies and events in the queue
  std::int64_t queued_bytes_ = 0;  // of everything waiting, frames too
  std::map<std::uint32_t, std::shared_ptr<StreamState>> streams_;
  std::vector<std::shared_ptr<StreamState>> waiting_to_start_;
  std::optional<Clock::time_point> behind_since_;  // since when the writer has had work without a break
  std::optional<Ending> ending_;
  bool broken_ = false;   // a write failed
  bool writing_ = false;  // a write is under way: the writer's, or a reply's at once
  bool writer_done_ = false;
  Signal wake_writer_;
  Signal room_;
  Signal writer_finished_;
  std::shared_ptr<HelpingWorkers> workers_;  // making the streams' frames ahead; made with the first
  asio::steady_timer idle_timer_;
  asio::steady_timer hard_deadline_;
  Clock::time_point last_activity_;
};


class TcpSession final : public Session {
 public:
  TcpSession(std::shared_ptr<State> state, tcp::socket socket)
      : Session(std::move(state), socket.get_executor()), socket_(std::move(socket)) {}

 private:
  awaitable<void> read_requests() override {
    const std::size_t limit = state().limits().max_message_bytes;
    std::string pending;
    bool discarding = false;  // within a line already refused as too long
    std::vector<char> chunk(64 * 1024);
    while (co_await wait_for_room()) {
      error_code ec;
      const std::size_t n = co_await socket_.async_read_some(asio::buffer(chunk), with_error(ec));
      if (ec) {
        if (ec != asio::error::eof && ec != asio::error::operation_aborted && !winding_down()) {
          log(state(), LogLevel::debug, "TCP connection ended: " + ec.message());
        }
        co_return;
      }
      pending.append(chunk.data(), n);
      std::vector<std::string_view> lines;
      std::size_t start = 0;
      for (std::size_t end; (end = pending.find('\n', start)) != std::string::npos; start = end + 1) {
        if (discarding) {
          discarding = false;
          continue;
        }
        std::string_view line(pending.data() + start, end - start);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line.find_first_not_of(" \t") != std::string_view::npos) lines.push_back(line);
      }
      // The replies to every whole line read so far go out as one message: pipelined requests cost
      // one system call per read, not one per request.
      if (!lines.empty()) co_await reply(co_await answer_all(lines));
      pending.erase(0, start);
      if (pending.size() > limit) {
        pending.clear();
        if (!discarding) {
          discarding = true;
          log(state(), LogLevel::warning, "a TCP request over the message limit was refused");
          send(error_reply("limit_exceeded", "a request line is over the limit of " + std::to_string(limit) + " bytes"));
        }
      }
    }
  }

  awaitable<error_code> write(std::string_view message, Payload payload) override {
    error_code ec;
    if (payload == Payload::text) {
      const std::array<asio::const_buffer, 2> line = {asio::buffer(message), asio::buffer("\n", 1)};
      co_await asio::async_write(socket_, line, with_error(ec));
    } else {
      std::array<char, 5> prefix{};
      const auto length = static_cast<std::uint32_t>(message.size());
      std::memcpy(prefix.data() + 1, &length, sizeof length);  // little-endian, as frames are
      const std::array<asio::const_buffer, 2> frame = {asio::buffer(prefix), asio::buffer(message)};
      co_await asio::async_write(socket_, frame, with_error(ec));
    }
    co_return ec;
  }

  awaitable<void> close(Ending) override {
    error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_send, ignored);
    socket_.close(ignored);
    co_return;
  }

  void abort() override {
    error_code ignored;
    socket_.close(ignored);
  }

  tcp::socket socket_;
};

class WebSocketSession final : public Session {
 public:
  WebSocketSession(std::shared_ptr<State> state, websocket::stream<beast::tcp_stream> ws)
      : Session(std::move(state), ws.get_executor()), ws_(std::move(ws)) {}

 private:
  awaitable<void> read_requests() override {
    const std::size_t limit = state().limits().max_message_bytes;
    beast::flat_buffer buffer;
    while (co_await wait_for_room()) {
      error_code ec;
      const bool whole = co_await read_message(buffer, limit, ec);
      if (ec) {
        if (ec != websocket::error::closed && ec != asio::error::operation_aborted && !winding_down()) {
          log(state(), LogLevel::debug, "WebSocket connection ended: " + ec.message());
        }
        co_return;
      }
      if (!whole) {
        log(state(), LogLevel::warning, "a WebSocket request over the message limit was refused");
        send(error_reply("limit_exceeded", "a request message is over the limit of " + std::to_string(limit) + " bytes"));
      } else if (!ws_.got_text()) {
        send(error_reply("bad_json", "requests are text messages"));
      } else {
        co_await reply(co_await answer(std::string_view(static_cast<const char*>(buffer.data().data()), buffer.size())));
      }
    }
  }

  // Reads the next message into `buffer`; false when it is longer than `limit`, read to its end but
  // not kept, so that the connection goes on with the next.
  awaitable<bool> read_message(beast::flat_buffer& buffer, std::size_t limit, error_code& ec) {
    buffer.clear();
    bool whole = true;
    do {
      co_await ws_.async_read_some(buffer, limit + 1 - buffer.size(), with_error(ec));
      if (ec) co_return false;
      if (buffer.size() > limit) {
        whole = false;
        buffer.clear();
      }
    } while (!ws_.is_message_done());
    co_return whole;
  }

  awaitable<error_code> write(std::string_view message, Payload payload) override {
    ws_.text(payload == Payload::text);
    error_code ec;
    co_await ws_.async_write(asio::buffer(message), with_error(ec));
    co_return ec;
  }

  awaitable<void> close(Ending ending) override {
    websocket::close_reason reason(websocket::close_code::normal);
    if (ending == Ending::shutdown) reason = websocket::close_reason(websocket::close_code::going_away, "shutdown");
    if (ending == Ending::slow_reader) reason = websocket::close_reason(websocket::close_code::policy_error, "slow_reader");
    if (ending == Ending::idle) reason = websocket::close_reason(websocket::close_code::normal, "idle");
    error_code ec;
    if (ws_.is_open()) co_await ws_.async_close(reason, with_error(ec));
  }

  void abort() override {
    error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

  websocket::stream<beast::tcp_stream> ws_;
};

}  // namespace

std::string error_reply(std::string_view code, std::string_view message) {
  std::string reply = R"({"id":null,"ok":false,"error":{"code":")";
  reply.append(code).append(R"(","message":")").append(message).append(R"("}})");
  return reply;
}

awaitable<void> serve_tcp(std::shared_ptr<State> state, tcp::socket socket) {
  if (state->connections >= state->limits().max_connections || state->shutting_down) {
    error_code ec;
    const std::string refusal = overloaded_line(state->shutting_down ? "shutting down" : "too many connections");
    state->metrics.connection_refused();
    co_await asio::async_write(socket, asio::buffer(refusal), with_error(ec));
    log(*state, LogLevel::warning, "connection limit reached: refused a TCP client");
    co_return;
  }
  Connection connection(*state);
  co_await std::make_shared<TcpSession>(std::move(state), std::move(socket))->run(connection);
}

awaitable<void> serve_websocket(std::shared_ptr<State> state, Connection& connection, beast::tcp_stream stream,
                                http::request<http::string_body> request) {
  websocket::stream<beast::tcp_stream> ws(std::move(stream));
  beast::get_lowest_layer(ws).expires_never();
  websocket::stream_base::timeout timeout = websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeout.keep_alive_pings = true;  // a client that only reads a stream sends nothing, but answers pings
  ws.set_option(timeout);
  ws.read_message_max(0);  // no limit of Beast's: read_message() keeps max_message_bytes, and answers it
  error_code ec;
  co_await ws.async_accept(request, with_error(ec));
  if (ec) co_return;
  co_await std::make_shared<WebSocketSession>(std::move(state), std::move(ws))->run(connection);
}

}  // namespace strider::server
