#include "server.h"

#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <mutex>
#include <thread>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <nlohmann/json.hpp>

#include "strider/motion/humanoid_xml.h"

namespace strider::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using asio::awaitable;
using boost::system::error_code;

constexpr std::size_t http_body_limit = 64 * 1024;  // requests to the HTTP routes carry no body of note

auto with_error(error_code& ec) { return asio::redirect_error(asio::use_awaitable, ec); }

}  // namespace

struct Server::State {
  explicit State(ServerOptions o) : options(std::move(o)), service(options.service) {}

  ServerOptions options;
  protocol::Service service;
  Metrics metrics;
  asio::io_context io;
  tcp::acceptor tcp_acceptor{io};
  tcp::acceptor http_acceptor{io};
  std::optional<asio::signal_set> signals;  // made before the ports are announced, so no signal is missed
  std::atomic<bool> shutting_down{false};
  std::atomic<std::size_t> connections{0};

  // What shutdown calls to wind each open connection down, by connection number.
  std::mutex closers_mutex;
  std::map<std::uint64_t, std::function<void()>> closers;
  std::uint64_t next_connection = 0;

  // Answers one request and counts it.
  std::string answer(std::string_view request) {
    const auto start = std::chrono::steady_clock::now();
    protocol::Answer answer = service.answer(request);
    metrics.request(answer.op, answer.outcome, std::chrono::steady_clock::now() - start);
    return std::move(answer.reply);
  }
};

void log(const Server::State& state, LogLevel level, const std::string& message) {
  if (level > state.options.log_level) return;
  static constexpr const char* names[] = {"error", "warning", "info", "debug"};
  std::fprintf(stderr, "striderd %s: %s\n", names[static_cast<int>(level)], message.c_str());
}

namespace {

using State = Server::State;

// Counts a connection while it lives and registers how shutdown winds it down.
class Connection {
 public:
  Connection(State& state, std::function<void()> close) : state_(state) {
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
  State& state_;
  std::uint64_t id_ = 0;
};

std::string overloaded_reply() {
  return R"({"id":null,"ok":false,"error":{"code":"overloaded","message":"too many connections"}})";
}

std::string too_long_reply(std::size_t limit) {
  return nlohmann::json({{"id", nullptr},
                         {"ok", false},
                         {"error",
                          {{"code", "limit_exceeded"},
                           {"message", "a request line is over the limit of " + std::to_string(limit) + " bytes"}}}})
      .dump();
}

// Newline-delimited JSON over TCP: each line is a request, each reply a line, in order.
awaitable<void> tcp_session(std::shared_ptr<State> state, tcp::socket socket) {
  if (state->connections >= state->options.max_connections) {
    error_code ec;
    co_await asio::async_write(socket, asio::buffer(overloaded_reply() + "\n"), with_error(ec));
    log(*state, LogLevel::warning, "connection limit reached: refused a TCP client");
    co_return;
  }
  bool reading = false;
  bool closing = false;
  const Connection connection(*state, [&socket, &reading, &closing] {
    asio::post(socket.get_executor(), [&socket, &reading, &closing] {
      closing = true;
      if (reading) socket.cancel();  // a reply in flight is sent first
    });
  });
  const std::size_t limit = state->service.limits().max_message_bytes;
  std::string pending;
  bool discarding = false;  // within a line already refused as too long
  std::vector<char> chunk(64 * 1024);
  asio::steady_timer idle(socket.get_executor());
  while (!closing) {
    idle.expires_after(state->options.idle_timeout);
    idle.async_wait([&socket](error_code ec) {
      if (!ec) socket.close();
    });
    error_code ec;
    reading = true;
    const std::size_t n = co_await socket.async_read_some(asio::buffer(chunk), with_error(ec));
    reading = false;
    idle.cancel();
    if (ec) {
      if (ec != asio::error::eof && ec != asio::error::operation_aborted) {
        log(*state, LogLevel::debug, "TCP connection ended: " + ec.message());
      }
      break;
    }
    pending.append(chunk.data(), n);
    // The replies to every whole line read so far go out in one write: pipelined requests cost one
    // system call per read, not one per request.
    std::string replies;
    std::size_t start = 0;
    for (std::size_t end; (end = pending.find('\n', start)) != std::string::npos; start = end + 1) {
      if (discarding) {
        discarding = false;
        continue;
      }
      std::string_view line(pending.data() + start, end - start);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
      replies.append(state->answer(line)).push_back('\n');
    }
    pending.erase(0, start);
    if (!replies.empty()) {
      state->metrics.queued(static_cast<std::int64_t>(replies.size()));
      co_await asio::async_write(socket, asio::buffer(replies), with_error(ec));
      state->metrics.queued(-static_cast<std::int64_t>(replies.size()));
      if (ec) co_return;
    }
    if (pending.size() > limit) {
      pending.clear();
      if (!discarding) {
        discarding = true;
        log(*state, LogLevel::warning, "a TCP request over the message limit was refused");
        co_await asio::async_write(socket, asio::buffer(too_long_reply(limit) + "\n"), with_error(ec));
        if (ec) co_return;
      }
    }
  }
  error_code ignored;
  socket.shutdown(tcp::socket::shutdown_both, ignored);
}

http::response<http::string_body> route(State& state, const http::request<http::string_body>& request) {
  http::response<http::string_body> response{http::status::ok, request.version()};
  response.set(http::field::server, "striderd");
  response.set(http::field::content_type, "text/plain; charset=utf-8");
  response.keep_alive(request.keep_alive());
  const std::string_view target = request.target();
  if (request.method() != http::verb::get) {
    response.result(http::status::method_not_allowed);
    response.body() = "only GET\n";
  } else if (target == "/livez") {
    response.body() = "ok\n";
  } else if (target == "/readyz") {
    const bool ready = !state.shutting_down;
    response.result(ready ? http::status::ok : http::status::service_unavailable);
    response.body() = ready ? "ready\n" : "shutting down\n";
  } else if (target == "/metrics") {
    response.set(http::field::content_type, "text/plain; version=0.0.4");
    response.body() = state.metrics.text();
  } else {
    response.result(http::status::not_found);
    response.body() = "no such route\n";
  }
  response.prepare_payload();
  return response;
}

// One JSON request per text message; replies as text messages, in order.
awaitable<void> websocket_session(std::shared_ptr<State> state, beast::tcp_stream stream,
                                  http::request<http::string_body> request) {
  websocket::stream<beast::tcp_stream> ws(std::move(stream));
  beast::get_lowest_layer(ws).expires_never();
  ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws.read_message_max(state->service.limits().max_message_bytes);
  error_code ec;
  co_await ws.async_accept(request, with_error(ec));
  if (ec) co_return;
  bool reading = false;
  bool closing = false;
  const Connection connection(*state, [&ws, &reading, &closing] {
    asio::post(ws.get_executor(), [&ws, &reading, &closing] {
      closing = true;
      if (reading) ws.async_close(websocket::close_code::going_away, [](error_code) {});
    });
  });
  while (!closing) {
    beast::flat_buffer buffer;
    reading = true;
    co_await ws.async_read(buffer, with_error(ec));
    reading = false;
    if (ec) {
      if (ec != websocket::error::closed && ec != asio::error::operation_aborted) {
        log(*state, LogLevel::debug, "WebSocket connection ended: " + ec.message());
      }
      co_return;
    }
    const std::string reply = ws.got_text()
                                  ? state->answer(beast::buffers_to_string(buffer.data()))
                                  : R"({"id":null,"ok":false,"error":{"code":"bad_json","message":"requests are text messages"}})";
    ws.text(true);
    co_await ws.async_write(asio::buffer(reply), with_error(ec));
    if (ec) co_return;
  }
  co_await ws.async_close(websocket::close_code::going_away, with_error(ec));
}

awaitable<void> http_session(std::shared_ptr<State> state, tcp::socket socket) {
  beast::tcp_stream stream(std::move(socket));
  beast::flat_buffer buffer;
  for (;;) {
    stream.expires_after(state->options.idle_timeout);
    http::request_parser<http::string_body> parser;
    parser.body_limit(http_body_limit);
    error_code ec;
    co_await http::async_read(stream, buffer, parser, with_error(ec));
    if (ec) break;
    http::request<http::string_body> request = parser.release();
    if (websocket::is_upgrade(request) && request.target() == "/ws") {
      if (state->connections >= state->options.max_connections || state->shutting_down) {
        http::response<http::string_body> busy{http::status::service_unavailable, request.version()};
        busy.body() = "too many connections\n";
        busy.prepare_payload();
        co_await http::async_write(stream, busy, with_error(ec));
        break;
      }
      co_await websocket_session(state, std::move(stream), std::move(request));
      co_return;
    }
    const http::response<http::string_body> response = route(*state, request);
    co_await http::async_write(stream, response, with_error(ec));
    if (ec || !response.keep_alive()) break;
  }
  error_code ignored;
  stream.socket().shutdown(tcp::socket::shutdown_both, ignored);
}

using Session = awaitable<void> (*)(std::shared_ptr<State>, tcp::socket);

awaitable<void> accept_loop(std::shared_ptr<State> state, tcp::acceptor& acceptor, Session session) {
  for (;;) {
    error_code ec;
    tcp::socket socket = co_await acceptor.async_accept(asio::make_strand(state->io), with_error(ec));
    if (ec) {
      if (ec == asio::error::operation_aborted || !acceptor.is_open()) co_return;
      log(*state, LogLevel::warning, "accept failed: " + ec.message());
      continue;
    }
    const auto executor = socket.get_executor();
    asio::co_spawn(executor, session(state, std::move(socket)), asio::detached);
  }
}

// On SIGTERM or SIGINT: not ready, no new connections, every connection wound down after its reply
// in flight, then stop, giving up on stragglers after the drain timeout.
awaitable<void> shut_down_on_signal(std::shared_ptr<State> state) {
  error_code ec;
  const int signal = co_await state->signals->async_wait(with_error(ec));
  if (ec) co_return;
  log(*state, LogLevel::info, "shutting down on signal " + std::to_string(signal));
  state->shutting_down = true;
  state->tcp_acceptor.close(ec);
  state->http_acceptor.close(ec);
  {
    const std::lock_guard lock(state->closers_mutex);
    for (auto& [id, close] : state->closers) close();
  }
  asio::steady_timer wait(state->io);
  const auto deadline = std::chrono::steady_clock::now() + state->options.drain_timeout;
  while (state->connections > 0 && std::chrono::steady_clock::now() < deadline) {
    wait.expires_after(std::chrono::milliseconds(10));
    co_await wait.async_wait(with_error(ec));
  }
  if (state->connections > 0) log(*state, LogLevel::warning, std::to_string(state->connections) + " connections cut off");
  state->io.stop();
}

void open_listener(tcp::acceptor& acceptor, const std::string& host, unsigned short port) {
  const tcp::endpoint endpoint(asio::ip::make_address(host), port);
  acceptor.open(endpoint.protocol());
  acceptor.set_option(asio::socket_base::reuse_address(true));
  acceptor.bind(endpoint);
  acceptor.listen(asio::socket_base::max_listen_connections);
}

}  // namespace

Server::Server(ServerOptions options) : state_(std::make_shared<State>(std::move(options))) {}

Server::~Server() = default;

void Server::listen() {
  state_->signals.emplace(state_->io, SIGINT, SIGTERM);
  open_listener(state_->tcp_acceptor, state_->options.host, state_->options.tcp_port);
  open_listener(state_->http_acceptor, state_->options.host, state_->options.http_port);
}

void Server::load_models() {
  const auto& directory = state_->options.service.models_directory;
  if (!directory) return;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(*directory, ec)) {
    if (entry.path().extension() != ".xml") continue;
    const std::string file = entry.path().filename().string();
    auto raw = motion::read_humanoid_xml_file(entry.path().string(), motion::FileFrame::hanim());
    if (!raw) {
      log(*state_, LogLevel::warning, "models: " + raw.error().message);
      continue;
    }
    const std::string name = raw.value().name.empty() ? entry.path().stem().string() : raw.value().name;
    nlohmann::json request = {{"op", "humanoid.load"}, {"name", name}, {"file", file}};
    if (state_->options.service.token) request["token"] = *state_->options.service.token;
    const protocol::Answer answer = state_->service.answer(request.dump());
    log(*state_, answer.outcome == "ok" ? LogLevel::info : LogLevel::warning,
        "models: " + file + (answer.outcome == "ok" ? " loaded as " + name : ": " + answer.reply));
  }
  if (ec) log(*state_, LogLevel::warning, "models: cannot list " + directory->string() + ": " + ec.message());
}

unsigned short Server::tcp_port() const { return state_->tcp_acceptor.local_endpoint().port(); }
unsigned short Server::http_port() const { return state_->http_acceptor.local_endpoint().port(); }

void Server::run() {
  asio::co_spawn(state_->io, accept_loop(state_, state_->tcp_acceptor, tcp_session), asio::detached);
  asio::co_spawn(state_->io, accept_loop(state_, state_->http_acceptor, http_session), asio::detached);
  asio::co_spawn(state_->io, shut_down_on_signal(state_), asio::detached);
  const unsigned threads = state_->options.threads > 0 ? state_->options.threads : std::max(1u, std::thread::hardware_concurrency());
  log(*state_, LogLevel::info,
      "serving on " + state_->options.host + " with " + std::to_string(threads) + " threads");
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back([this] { state_->io.run(); });
  state_->io.run();
  for (std::thread& thread : pool) thread.join();
  log(*state_, LogLevel::info, "stopped");
}

}  // namespace strider::server
