#pragma once
// A request's text as JSON, checked for what the parsed value can no longer show.

#include <string_view>

#include "fields.h"
#include "strider/protocol/options.h"

namespace strider::protocol {

// Parses one request, in time linear in its text. Throws a Fault: bad_json for text that is not JSON
// (a NUL byte included: the JSON reader would end the text there) or not an object; bad_request,
// with the field, for a field given twice or a number beyond a double (the one way JSON text can give
// a non-finite number); limit_exceeded for nesting deeper than max_request_depth, an object of more
// than max_object_members or more than max_request_values values in all.
Json parse_request(std::string_view text, const Limits& limits);

}  // namespace strider::protocol
