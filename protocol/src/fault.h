#pragma once
// Why a request fails: one error code per fault, as the protocol's replies name them.

#include <optional>
#include <string>
#include <string_view>

namespace strider::protocol {

enum class ErrorCode { bad_json, bad_request, unknown_op, not_found, limit_exceeded, unauthorized, overloaded, internal };

std::string_view code_name(ErrorCode code);

// Thrown while a request is handled, caught where its reply is made: the first fault ends the request.
struct Fault {
  ErrorCode code;
  std::string message;
  std::optional<std::string> field;  // the JSON path of the offending field: bad_request, or not_found of what a field names
};

[[noreturn]] void fail(ErrorCode code, std::string message);

// Joins the parts: messages are built so, not with +, which GCC 12 misreads (-Wrestrict).
template <class... Parts>
std::string joined(const Parts&... parts) {
  std::string text;
  (text.append(std::string_view(parts)), ...);
  return text;
}

}  // namespace strider::protocol
