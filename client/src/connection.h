#pragma once
// The client's transports: newline-delimited JSON over TCP (binary frames prefixed by 0x00 and a u32
// length) or WebSocket messages. Blocking; failures are ConnectionError.

#include <memory>
#include <string>
#include <utility>

#include "strider/client/client.h"

namespace strider::client {

class Connection {
 public:
  static std::unique_ptr<Connection> open(const Endpoint& endpoint);
  virtual ~Connection() = default;

  virtual void send(const std::string& text) = 0;
  // The next message: whether it is a binary frame, and its bytes.
  virtual std::pair<bool, std::string> receive() = 0;
};

}  // namespace strider::client
