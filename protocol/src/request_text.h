#pragma once
// A request's text as JSON, checked for what the parsed value can no longer show.

#include <string_view>

#include "fields.h"

namespace strider::protocol {

// The format nests a motion document (itself at most 16 deep) one level in; deeper text is no request.
inline constexpr int max_request_depth = 32;

// Parses one request. Throws a Fault: bad_json for text that is not JSON or not an object;
// bad_request, with the field, for a field given twice, nesting deeper than max_request_depth, or a
// number beyond a double (the one way JSON text can give a non-finite number). Sets `id` to the
// request's "id" (a string or a number) as soon as it is read, so that a fault further on in the
// text can still be answered with it.
Json parse_request(std::string_view text, Json& id);

}  // namespace strider::protocol
