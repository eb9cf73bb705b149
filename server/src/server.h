#pragma once
// striderd's network layer: moves bytes between clients and the protocol service. A raw TCP port
// speaks newline-delimited JSON; an HTTP port serves /livez, /readyz, /metrics and the web viewer's
// files at / and upgrades /ws to WebSocket, one JSON request per text message. Both default to
// loopback.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "metrics.h"
#include "strider/protocol/service.h"

namespace strider::server {

enum class LogLevel { error = 0, warning = 1, info = 2, debug = 3 };

struct ServerOptions {
  std::string host = "127.0.0.1";
  unsigned short tcp_port = 7600;   // 0: any free port
  unsigned short http_port = 7601;  // 0: any free port
  unsigned threads = 0;             // 0: one per core
  std::chrono::seconds drain_timeout{4};  // how long shutdown waits for in-flight replies
  LogLevel log_level = LogLevel::info;
  // The files served at /, the web viewer; without it the installed viewer, if there is one.
  std::optional<std::filesystem::path> web_root;
  protocol::ServiceOptions service;
};

class Server {
 public:
  explicit Server(ServerOptions options);
  ~Server();

  // Binds both listeners; afterwards tcp_port() and http_port() are the bound ports. Throws
  // boost::system::system_error when a port cannot be bound.
  void listen();
  // Loads every humanoid file (*.xml, the H-Anim frame) of the models directory under the name the
  // file gives it; a name already taken, such as the embedded Little's, is left as it is.
  void load_models();
  // Reads the web root's files into memory. Throws std::runtime_error for a web root given that
  // cannot be read; the installed viewer's absence is only logged.
  void load_web_files();
  // Serves until SIGTERM or SIGINT, then shuts down gracefully and returns.
  void run();

  unsigned short tcp_port() const;
  unsigned short http_port() const;

  struct State;  // shared with the sessions

 private:
  std::shared_ptr<State> state_;
};

void log(const Server::State& state, LogLevel level, const std::string& message);

}  // namespace strider::server
