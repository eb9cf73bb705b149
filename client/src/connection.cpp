#include "connection.h"

#include <cstdint>
#include <cstring>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

namespace strider::client {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

template <class Action>
auto guarded(const char* what, Action&& action) {
  try {
    return action();
  } catch (const boost::system::system_error& error) {
    throw ConnectionError(std::string(what).append(": ").append(error.code().message()));
  }
}

tcp::endpoint resolve(asio::io_context& io, const Endpoint& endpoint) {
  tcp::resolver resolver(io);
  return *resolver.resolve(endpoint.host, std::to_string(endpoint.port)).begin();
}

class TcpConnection final : public Connection {
 public:
  explicit TcpConnection(const Endpoint& endpoint) : socket_(io_) {
    guarded("connect", [&] {
      socket_.connect(resolve(io_, endpoint));
      socket_.set_option(tcp::no_delay(true));
    });
  }

  void send(const std::string& text) override {
    guarded("send", [&] { asio::write(socket_, std::array{asio::buffer(text), asio::buffer("\n", 1)}); });
  }

  std::pair<bool, std::string> receive() override {
    return guarded("receive", [&] {
      if (buffer_.size() == 0) asio::read(socket_, buffer_, asio::transfer_at_least(1));
      if (*asio::buffers_begin(buffer_.data()) == '\0') {
        if (buffer_.size() < 5) asio::read(socket_, buffer_, asio::transfer_at_least(5 - buffer_.size()));
        std::uint32_t length = 0;
        asio::buffer_copy(asio::buffer(&length, sizeof length), buffer_.data() + 1);
        buffer_.consume(5);
        if (buffer_.size() < length) asio::read(socket_, buffer_, asio::transfer_at_least(length - buffer_.size()));
        std::string bytes(asio::buffers_begin(buffer_.data()), asio::buffers_begin(buffer_.data()) + length);
        buffer_.consume(length);
        return std::pair{true, std::move(bytes)};
      }
      const std::size_t n = asio::read_until(socket_, buffer_, '\n');
      std::string line(asio::buffers_begin(buffer_.data()), asio::buffers_begin(buffer_.data()) + static_cast<std::ptrdiff_t>(n - 1));
      buffer_.consume(n);
      return std::pair{false, std::move(line)};
    });
  }

 private:
  asio::io_context io_;
  tcp::socket socket_;
  asio::streambuf buffer_;
};

class WebSocketConnection final : public Connection {
 public:
  explicit WebSocketConnection(const Endpoint& endpoint) : ws_(io_) {
    guarded("connect", [&] {
      beast::get_lowest_layer(ws_).connect(resolve(io_, endpoint));
      ws_.read_message_max(256u << 20);
      ws_.handshake(endpoint.host, "/ws");
    });
  }

  void send(const std::string& text) override {
    guarded("send", [&] {
      ws_.text(true);
      ws_.write(asio::buffer(text));
    });
  }

  std::pair<bool, std::string> receive() override {
    return guarded("receive", [&] {
      beast::flat_buffer buffer;
      ws_.read(buffer);
      return std::pair{!ws_.got_text(), beast::buffers_to_string(buffer.data())};
    });
  }

 private:
  asio::io_context io_;
  websocket::stream<beast::tcp_stream> ws_;
};

}  // namespace

std::unique_ptr<Connection> Connection::open(const Endpoint& endpoint) {
  if (endpoint.transport == Transport::websocket) return std::make_unique<WebSocketConnection>(endpoint);
  return std::make_unique<TcpConnection>(endpoint);
}

}  // namespace strider::client
