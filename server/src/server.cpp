#include "server.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <limits>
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

#include "gait_report_page.h"
#include "session.h"
#include "state.h"
#include "strider/motion/humanoid_file.h"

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

constexpr std::size_t http_body_limit = 64 * 1024;  // requests to the HTTP routes carry no body of note

auto with_error(error_code& ec) { return asio::redirect_error(asio::use_awaitable, ec); }

}  // namespace

void log(const Server::State& state, LogLevel level, const std::string& message) {
  if (level > state.options.log_level) return;
  static constexpr const char* names[] = {"error", "warning", "info", "debug"};
  std::fprintf(stderr, "striderd %s: %s\n", names[static_cast<int>(level)], message.c_str());
}

namespace {

using State = Server::State;

http::response<http::string_body> route(State& state, const http::request<http::string_body>& request) {
  http::response<http::string_body> response{http::status::ok, request.version()};
  response.set(http::field::server, "striderd");
  response.set(http::field::content_type, "text/plain; charset=utf-8");
  response.keep_alive(request.keep_alive());
  const std::string_view target = request.target();
  if (target == "/livez") {
    response.body() = "ok\n";
  } else if (target == "/readyz") {
    const bool ready = !state.shutting_down;
    response.result(ready ? http::status::ok : http::status::service_unavailable);
    response.body() = ready ? "ready\n" : "shutting down\n";
  } else if (target == "/metrics") {
    response.set(http::field::content_type, "text/plain; version=0.0.4");
    response.body() = state.metrics.text();
  } else if (const WebFile* file = state.web_files.find(target)) {
    response.set(http::field::content_type, file->content_type);
    response.set(http::field::cache_control, "no-cache");
    response.body() = file->body;
  } else {
    response.result(http::status::not_found);
    response.body() = target == "/" ? "no web viewer here: start striderd with --web-root DIR\n" : "no such route\n";
  }
  response.prepare_payload();
  return response;
}

http::response<http::string_body> method_not_allowed(const http::request<http::string_body>& request) {
  http::response<http::string_body> response{http::status::method_not_allowed, request.version()};
  response.set(http::field::server, "striderd");
  response.set(http::field::allow, "GET, HEAD");
  response.set(http::field::content_type, "text/plain; charset=utf-8");
  response.keep_alive(request.keep_alive());
  response.body() = "only GET and HEAD\n";
  response.prepare_payload();
  return response;
}

// The gait report page, built in a turn of the long-work gate (it builds and samples a walk).
awaitable<http::response<http::string_body>> gait_report(State& state, const http::request<http::string_body>& request) {
  const std::string_view target = request.target();
  const std::size_t question = target.find('?');
  const std::string query(question == std::string_view::npos ? std::string_view() : target.substr(question + 1));
  std::string reply;
  {
    const WorkGate::Turn turn = co_await state.long_work->enter();
    reply = state.answer(state.service.read(gait_report_request(query, "Little")), nullptr);
  }
  const Page page = gait_report_page(reply);
  http::response<http::string_body> response{static_cast<http::status>(page.status), request.version()};
  response.set(http::field::server, "striderd");
  response.set(http::field::content_type, page.content_type);
  response.set(http::field::cache_control, "no-cache");
  response.keep_alive(request.keep_alive());
  response.body() = page.body;
  response.prepare_payload();
  co_return response;
}

// The response refusing an HTTP client that the server cannot take on, saying why; the connection closes.
std::string busy_response(std::string_view why) {
  const std::string body = std::string(why) + "\n";
  return "HTTP/1.1 503 Service Unavailable\r\nServer: striderd\r\nContent-Type: text/plain; charset=utf-8\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}

// Waits up to idle_timeout_seconds for the next request of a kept-alive connection to begin; false
// when it does not (or the connection ends).
awaitable<bool> next_request_begins(State& state, beast::tcp_stream& stream, beast::flat_buffer& buffer) {
  if (buffer.size() > 0) co_return true;
  stream.expires_after(seconds(state.limits().idle_timeout_seconds));
  error_code ec;
  const std::size_t n = co_await stream.async_read_some(buffer.prepare(4096), with_error(ec));
  buffer.commit(n);
  co_return !ec;
}

awaitable<http::response<http::string_body>> respond(State& state, const http::request<http::string_body>& request) {
  if (request.method() != http::verb::get && request.method() != http::verb::head) co_return method_not_allowed(request);
  const std::string_view target = request.target();
  http::response<http::string_body> response;
  if (target.substr(0, target.find('?')) == "/gait-report") {
    response = co_await gait_report(state, request);
  } else {
    response = route(state, request);
  }
  if (request.method() == http::verb::head) {
    const std::size_t length = response.body().size();
    response.body().clear();
    response.content_length(length);  // a HEAD's reply says the length of the body it leaves out
  }
  co_return response;
}

// An HTTP connection, counted among max_connections: a request's header (and its little body) must
// come within header_timeout_seconds of the connection or of its first byte; a kept-alive connection
// may wait idle_timeout_seconds for its next request.
awaitable<void> http_session(std::shared_ptr<State> state, tcp::socket socket) {
  auto stream = std::make_shared<beast::tcp_stream>(std::move(socket));
  if (state->connections >= state->limits().max_connections || state->shutting_down) {
    const std::string busy = busy_response(state->shutting_down ? "shutting down" : "too many connections");
    state->metrics.connection_refused();
    stream->expires_after(std::chrono::seconds(1));
    error_code ec;
    co_await asio::async_write(*stream, asio::buffer(busy), with_error(ec));
    log(*state, LogLevel::warning, "connection limit reached: refused an HTTP client");
    co_return;
  }
  Connection connection(*state);
  connection.on_shutdown([weak = std::weak_ptr(stream)] {
    if (const auto open = weak.lock()) asio::post(open->get_executor(), [weak] {
        if (const auto still = weak.lock()) still->cancel();
      });
  });
  beast::flat_buffer buffer;
  for (bool first = true; !state->shutting_down; first = false) {
    if (!first && !co_await next_request_begins(*state, *stream, buffer)) break;
    stream->expires_after(seconds(state->limits().header_timeout_seconds));
    http::request_parser<http::string_body> parser;
    parser.body_limit(http_body_limit);
    error_code ec;
    co_await http::async_read(*stream, buffer, parser, with_error(ec));
    if (ec) break;
    http::request<http::string_body> request = parser.release();
    if (websocket::is_upgrade(request) && request.target() == "/ws") {
      connection.on_shutdown([] {});  // the stream moves on to the WebSocket session, which sets its own
      co_await serve_websocket(state, connection, std::move(*stream), std::move(request));
      co_return;
    }
    const http::response<http::string_body> response = co_await respond(*state, request);
    stream->expires_after(seconds(state->limits().idle_timeout_seconds));
    co_await http::async_write(*stream, response, with_error(ec));
    if (ec || !response.keep_alive()) break;
  }
  error_code ignored;
  stream->socket().shutdown(tcp::socket::shutdown_both, ignored);
}

using Session = awaitable<void> (*)(std::shared_ptr<State>, tcp::socket);

// Out of file descriptors, or of kernel memory: accepting again at once would fail again.
bool out_of_resources(const error_code& ec) {
  return ec == asio::error::no_descriptors || ec == boost::system::errc::too_many_files_open_in_system ||
         ec == asio::error::no_buffer_space || ec == asio::error::no_memory;
}

// While the process is out of descriptors, each waiting client is taken on the spare one and told
// why it is refused; when even that fails, the listener waits before it tries again.
awaitable<void> refuse_while_out_of_descriptors(State& state, tcp::acceptor& acceptor, std::string_view refusal,
                                                Clock::time_point& last_logged, std::uint64_t& refused) {
  if (state.spare_descriptor.refuse_one(acceptor.native_handle(), refusal)) {
    ++refused;
    state.metrics.connection_refused();
  } else {
    asio::steady_timer backoff(acceptor.get_executor(), std::chrono::milliseconds(100));
    error_code ignored;
    co_await backoff.async_wait(with_error(ignored));
  }
  if (Clock::now() - last_logged >= std::chrono::seconds(1)) {
    log(state, LogLevel::warning, "out of file descriptors: refused " + std::to_string(refused) + " clients as overloaded");
    last_logged = Clock::now();
    refused = 0;
  }
}

awaitable<void> accept_loop(std::shared_ptr<State> state, tcp::acceptor& acceptor, Session session, std::string refusal) {
  Clock::time_point last_logged{};
  std::uint64_t refused = 0;
  for (;;) {
    error_code ec;
    tcp::socket socket = co_await acceptor.async_accept(asio::make_strand(state->io), with_error(ec));
    if (ec) {
      if (ec == asio::error::operation_aborted || !acceptor.is_open()) co_return;
      if (out_of_resources(ec)) {
        co_await refuse_while_out_of_descriptors(*state, acceptor, refusal, last_logged, refused);
      } else {
        log(*state, LogLevel::warning, "accept failed: " + ec.message());
      }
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

namespace {

// Descriptors the server keeps for itself: standard streams, the event loop's, the listeners, the
// signal pipe, the spare, files being read.
constexpr rlim_t own_descriptors = 32;

// Raises the soft limit of open files to the hard one; returns how many connections it leaves room
// for, each taking one.
std::size_t connections_within_descriptors() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return std::numeric_limits<std::size_t>::max();
  if (limit.rlim_cur < limit.rlim_max) {
    rlimit raised = limit;
    raised.rlim_cur = std::min<rlim_t>(limit.rlim_max, rlim_t{1} << 20);
    if (setrlimit(RLIMIT_NOFILE, &raised) == 0) limit = raised;
  }
  if (limit.rlim_cur == RLIM_INFINITY) return std::numeric_limits<std::size_t>::max();
  return limit.rlim_cur > own_descriptors ? static_cast<std::size_t>(limit.rlim_cur - own_descriptors) : 0;
}

ServerOptions within_descriptors(ServerOptions options, std::optional<std::size_t>& lowered_from) {
  std::size_t& max_connections = options.service.limits.max_connections;
  const std::size_t room = connections_within_descriptors();
  if (max_connections > room) {
    lowered_from = max_connections;
    max_connections = room;
  }
  return options;
}

}  // namespace

Server::Server(ServerOptions options) {
  std::optional<std::size_t> lowered_from;
  state_ = std::make_shared<State>(within_descriptors(std::move(options), lowered_from));
  if (lowered_from) {
    log(*state_, LogLevel::warning,
        "max_connections " + std::to_string(*lowered_from) + " is beyond the open-file limit: serving at most " +
            std::to_string(state_->limits().max_connections));
  }
}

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
    const auto extension = entry.path().extension();
    if (extension != ".xml" && extension != ".x3d" && extension != ".bvh") continue;
    const std::string file = entry.path().filename().string();
    auto raw = motion::read_humanoid_file(entry.path().string(), motion::FileFrame::hanim());
    if (!raw) {
      log(*state_, LogLevel::warning, "models: " + raw.error().message);
      continue;
    }
    for (const std::string& note : raw.value().notes) log(*state_, LogLevel::info, "models: " + note);
    const std::string name = raw.value().name.empty() ? entry.path().stem().string() : raw.value().name;
    nlohmann::json request = {{"op", "humanoid.load"}, {"name", name}, {"file", file}};
    if (state_->options.service.token) request["token"] = *state_->options.service.token;
    const protocol::Answer answer = state_->service.answer(request.dump());
    log(*state_, answer.outcome == "ok" ? LogLevel::info : LogLevel::warning,
        "models: " + file + (answer.outcome == "ok" ? " loaded as " + name : ": " + answer.reply));
  }
  if (ec) log(*state_, LogLevel::warning, "models: cannot list " + directory->string() + ": " + ec.message());
}

namespace {

// The viewer installed beside this striderd: share/strider/web from the executable's directory.
std::filesystem::path installed_web_root() {
  std::error_code error;
  const std::filesystem::path executable = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return STRIDER_WEB_ROOT_FROM_BINARY;
  return (executable.parent_path() / STRIDER_WEB_ROOT_FROM_BINARY).lexically_normal();
}

}  // namespace

void Server::load_web_files() {
  const auto& given = state_->options.web_root;
  const std::filesystem::path root = given.value_or(installed_web_root());
  if (!given && !std::filesystem::is_directory(root)) {
    log(*state_, LogLevel::info, "no web viewer: " + root.string() + " is not there (--web-root)");
    return;
  }
  state_->web_files = WebFiles(root);
  log(*state_, LogLevel::info, "web viewer: " + std::to_string(state_->web_files.size()) + " files from " + root.string());
}

unsigned short Server::tcp_port() const { return state_->tcp_acceptor.local_endpoint().port(); }
unsigned short Server::http_port() const { return state_->http_acceptor.local_endpoint().port(); }

void Server::run() {
  const unsigned threads = state_->options.threads > 0 ? state_->options.threads : std::max(1u, std::thread::hardware_concurrency());
  state_->threads = threads;
  state_->long_work.emplace(std::max(1u, threads - 1));
  asio::co_spawn(state_->io, accept_loop(state_, state_->tcp_acceptor, serve_tcp, overloaded_line("out of file descriptors")),
                 asio::detached);
  asio::co_spawn(state_->io, accept_loop(state_, state_->http_acceptor, http_session, busy_response("out of file descriptors")),
                 asio::detached);
  asio::co_spawn(state_->io, shut_down_on_signal(state_), asio::detached);
  log(*state_, LogLevel::info,
      "serving on " + state_->options.host + " with " + std::to_string(threads) + " threads");
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back([this] { state_->io.run(); });
  state_->io.run();
  for (std::thread& thread : pool) thread.join();
  log(*state_, LogLevel::info, "stopped");
}

}  // namespace strider::server
