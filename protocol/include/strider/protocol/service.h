#pragma once
// The operations of strider protocol v1, transport-neutral: one request's JSON text in, its reply's
// JSON text out. Sockets and connections belong to the server, which keeps each
// connection's streams (stream.h).

#include <memory>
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

// A request read from its text, once: what the transport needs to know of it to decide where and when
// it is answered, and then what is answered.
class Request {
 public:
  ~Request();
  Request(Request&&) noexcept;
  Request& operator=(Request&&) noexcept;

  // The operation it names; "" when it names none the protocol has, or could not be read (its answer
  // is then the fault).
  std::string_view op() const;
  // Whether it may build walks or sample at length (gait.stream, stream.update, gait.sample,
  // gait.report, motion.sample, export.bvh, export.gltf, humanoid.load): work that may take seconds
  // and memory, which the transport gives a turn of its own.
  bool may_work_long() const;

 private:
  friend class Service;
  struct Read;
  explicit Request(std::unique_ptr<Read> read);
  std::unique_ptr<Read> read_;
};

class Service {
 public:
  explicit Service(ServiceOptions options = {});

  // Reads a request's text. Never throws: text that is no request is read as its fault.
  Request read(std::string_view request_json) const;
  // The answer to one request. Never throws: a fault of the service itself is an "internal" error
  // reply. Safe to call from many threads at once. The stream operations act on `streams`, the
  // connection's; without it they are refused.
  Answer answer(Request request, StreamHost* streams = nullptr);
  Answer answer(std::string_view request_json, StreamHost* streams = nullptr) { return answer(read(request_json), streams); }
  // The reply alone.
  std::string handle(std::string_view request_json) { return answer(request_json).reply; }

  // The reply refusing a request because the server is too busy to take it (code "overloaded",
  // message `why`), with the request's id when it was read: for the transport, which decides when
  // that is. Never throws.
  std::string overloaded(const Request& request, std::string_view why = "the server is too busy; try again later") const;

  const Limits& limits() const { return options_.limits; }

 private:
  ServiceOptions options_;
  HumanoidRegistry humanoids_;
};

}  // namespace strider::protocol
