#include "fault.h"

namespace strider::protocol {

std::string_view code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::bad_json: return "bad_json";
    case ErrorCode::bad_request: return "bad_request";
    case ErrorCode::unknown_op: return "unknown_op";
    case ErrorCode::not_found: return "not_found";
    case ErrorCode::limit_exceeded: return "limit_exceeded";
    case ErrorCode::unauthorized: return "unauthorized";
    case ErrorCode::overloaded: return "overloaded";
    case ErrorCode::internal: return "internal";
  }
  return "internal";
}

void fail(ErrorCode code, std::string message) { throw Fault{code, std::move(message), std::nullopt}; }

}  // namespace strider::protocol
