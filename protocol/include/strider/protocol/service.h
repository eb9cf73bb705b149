#pragma once
// The operations of strider protocol v1, transport-neutral: one request's JSON text in, its reply's
// JSON text out. Sockets and connections belong to the server, which keeps each
// connection's streams (stream.h).

#include <string>
#include <string_view>

#include "strider/protocol/humanoid_registry.h"
#include "strider/protocol/options.h"
#include "strider/protocol/stream.h"

namespace strider::protocol {

// One request's reply, and what it was, for the server's metrics and logs.
struct Answer {
  std::string reply;    // a single JSON object, without a trailing newline
  std::string op;       // the operation, "" when the request names none the protocol has
  std::string outcome;  // "ok", or the reply's error code
};

class Service {
 public:
  explicit Service(ServiceOptions options = {});

  // The answer to one request. Never throws: a fault of the service itself is an "internal" error
  // reply. Safe to call from many threads at once. The stream operations act on `streams`, the
  // connection's; without it they are refused.
  Answer answer(std::string_view request_json, StreamHost* streams = nullptr);
  // The reply alone.
  std::string handle(std::string_view request_json) { return answer(request_json).reply; }

  // The reply refusing a request because the server is too busy to take it (code "overloaded"), with
  // the request's id when it can be read: for the transport, which decides when that is. Never throws.
  std::string overloaded(std::string_view request_json) const;

  const Limits& limits() const { return options_.limits; }

 private:
  ServiceOptions options_;
  HumanoidRegistry humanoids_;
};

}  // namespace strider::protocol
