#pragma once
// Clients of the real striderd for its tests: TCP and WebSocket, HTTP GETs, what a frame's header
// says, and the process's memory.
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <string>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

namespace strider::testing {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

// With STRIDER_TRAFFIC_LOG set, every JSON message sent and received is appended to that file, one
// {"transport", "kind", "op", "message"} per line, for proto/check_traffic.py to hold against the
// schemas. Binary frames are decoded by the tests themselves.
class Traffic {
 public:
  static void record(const char* transport, const char* kind, const json& op, const json& message) {
    static const char* path = std::getenv("STRIDER_TRAFFIC_LOG");
    if (path == nullptr) return;
    const std::string line =
        json({{"transport", transport}, {"kind", kind}, {"op", op}, {"message", message}}).dump() + "\n";
    static std::mutex mutex;
    const std::lock_guard lock(mutex);
    const int fd = ::open(path, O_WRONLY | O_APPEND | O_CREAT, 0644);
    if (fd < 0) return;
    [[maybe_unused]] const auto written = ::write(fd, line.data(), line.size());  // one write: whole lines
    ::close(fd);
  }
};

// A message from the server: a JSON text, or a binary frame.
struct Message {
  bool binary = false;
  std::string bytes;
  json text() const { return json::parse(bytes); }
};

// What both transports do: send requests, read replies, events and frames in the order they come.
class Client {
 public:
  virtual ~Client() = default;
  virtual void send(const std::string& text) = 0;
  virtual Message next() = 0;

  void send_request(const json& request) {
    if (request.contains("id") && request.contains("op")) ops_[request["id"].dump()] = request["op"];
    send(request.dump() + (line_framed() ? "\n" : ""));
  }
  // The next message, which must be JSON; recorded as a reply of its request's operation, or an event.
  json read() {
    const Message message = next();
    REQUIRE_FALSE(message.binary);
    json value = message.text();
    if (value.contains("event")) {
      if (recorded_events_++ < 40 || value["event"] != "frame") Traffic::record(name(), "event", nullptr, value);
    } else {
      const auto op = value.contains("id") ? ops_.find(value["id"].dump()) : ops_.end();
      Traffic::record(name(), "reply", op == ops_.end() ? json(nullptr) : op->second, value);
    }
    return value;
  }
  json call(const json& request) {
    send_request(request);
    return read();
  }
  // The reply to `request`, reading past any stream frames and events before it.
  json call_past_frames(const json& request) {
    send_request(request);
    for (;;) {
      const Message message = next();
      if (message.binary) continue;
      json value = message.text();
      if (value.contains("event")) continue;
      const auto op = ops_.find(value["id"].dump());
      Traffic::record(name(), "reply", op == ops_.end() ? json(nullptr) : op->second, value);
      return value;
    }
  }

 protected:
  virtual const char* name() const = 0;
  virtual bool line_framed() const = 0;

 private:
  std::map<std::string, json> ops_;
  int recorded_events_ = 0;
};

class TcpClient final : public Client {
 public:
  explicit TcpClient(unsigned short port) : socket_(io_) { socket_.connect({asio::ip::make_address("127.0.0.1"), port}); }
  void send(const std::string& text) override { asio::write(socket_, asio::buffer(text)); }
  Message next() override {
    if (buffer_.size() == 0) asio::read(socket_, buffer_, asio::transfer_at_least(1));
    const char first = *asio::buffers_begin(buffer_.data());
    if (first == '\0') {
      if (buffer_.size() < 5) asio::read(socket_, buffer_, asio::transfer_at_least(5 - buffer_.size()));
      std::uint32_t length = 0;
      asio::buffer_copy(asio::buffer(&length, 4), buffer_.data() + 1);
      buffer_.consume(5);
      if (buffer_.size() < length) asio::read(socket_, buffer_, asio::transfer_at_least(length - buffer_.size()));
      Message message{true, std::string(asio::buffers_begin(buffer_.data()), asio::buffers_begin(buffer_.data()) + length)};
      buffer_.consume(length);
      return message;
    }
    const std::size_t n = asio::read_until(socket_, buffer_, '\n');
    Message message{false, std::string(asio::buffers_begin(buffer_.data()),
                                       asio::buffers_begin(buffer_.data()) + static_cast<std::ptrdiff_t>(n - 1))};
    buffer_.consume(n);
    return message;
  }
  tcp::socket& socket() { return socket_; }

 private:
  const char* name() const override { return "tcp"; }
  bool line_framed() const override { return true; }

  asio::io_context io_;
  tcp::socket socket_;
  asio::streambuf buffer_;
};

class WebSocketClient final : public Client {
 public:
  explicit WebSocketClient(unsigned short port) : ws_(io_) {
    beast::get_lowest_layer(ws_).connect({asio::ip::make_address("127.0.0.1"), port});
    ws_.handshake("127.0.0.1", "/ws");
  }
  void send(const std::string& text) override {
    ws_.text(true);
    ws_.write(asio::buffer(text));
  }
  Message next() override {
    beast::flat_buffer buffer;
    ws_.read(buffer);
    return {!ws_.got_text(), beast::buffers_to_string(buffer.data())};
  }
  websocket::stream<beast::tcp_stream>& stream() { return ws_; }

 private:
  const char* name() const override { return "websocket"; }
  bool line_framed() const override { return false; }

  asio::io_context io_;
  websocket::stream<beast::tcp_stream> ws_;
};

// The header fields of a binary frame (PROTOCOL.md, "Binary frames").
struct BinaryFrame {
  std::uint32_t stream = 0;
  std::uint32_t characters = 0;
  std::uint64_t seq = 0;
  double time = 0.0;
};

inline BinaryFrame binary_frame(const Message& message) {
  REQUIRE(message.binary);
  REQUIRE(message.bytes.size() >= 32);
  REQUIRE(message.bytes.substr(0, 4) == "STRF");
  BinaryFrame frame;
  std::memcpy(&frame.stream, message.bytes.data() + 8, 4);
  std::memcpy(&frame.characters, message.bytes.data() + 12, 4);
  std::memcpy(&frame.seq, message.bytes.data() + 16, 8);
  std::memcpy(&frame.time, message.bytes.data() + 24, 8);
  return frame;
}

inline http::response<http::string_body> get(unsigned short port, const std::string& target) {
  asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect({asio::ip::make_address("127.0.0.1"), port});
  http::request<http::empty_body> request{http::verb::get, target, 11};
  request.set(http::field::host, "127.0.0.1");
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(stream, buffer, response);
  return response;
}

// The process's resident memory, KiB.
inline long resident_kib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

inline json little_walkers(int count) {
  json characters = json::array();
  for (int i = 0; i < count; ++i) characters.push_back({{"humanoid", "Little"}, {"path", {{3.0 * i, 0}, {3.0 * i, 1}}}});
  return characters;
}

inline json stream_request(int fps, json characters = little_walkers(1)) {
  return {{"id", "stream"}, {"op", "gait.stream"}, {"fps", fps}, {"characters", std::move(characters)}};
}

}  // namespace strider::testing
