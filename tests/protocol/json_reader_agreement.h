#pragma once
// The lean request reader (JsonDocument) held to the general one (parse_request): whatever the lean
// reader reads, the general reads to the same values; whatever the general reads within the lean
// reader's scope, the lean reads too. For json_document_test and the lean_reader fuzz target.

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "fault.h"
#include "json_document.h"
#include "request_text.h"

namespace strider::protocol::testing {

// The document's value at `index` as the general reader's tree, numbers as it types them; none when
// a container's size is not the count of what it holds.
inline std::optional<Json> tree_of(const JsonDocument& document, std::uint32_t index) {
  const JsonDocument::Value& value = document.at(index);
  switch (value.kind) {
    case JsonDocument::Kind::null: return Json(nullptr);
    case JsonDocument::Kind::boolean: return Json(value.truth);
    case JsonDocument::Kind::number: return value.integer ? Json(value.whole) : Json(value.number);
    case JsonDocument::Kind::string: return Json(std::string(value.text));
    case JsonDocument::Kind::array:
    case JsonDocument::Kind::object: {
      const bool object = value.kind == JsonDocument::Kind::object;
      Json container = object ? Json::object() : Json::array();
      for (std::uint32_t i = JsonDocument::first_within(index); i < value.end; i = document.at(i).end) {
        std::optional<Json> within = tree_of(document, i);
        if (!within) return std::nullopt;
        if (object) {
          container[std::string(document.at(i).name)] = std::move(*within);
        } else {
          container.push_back(std::move(*within));
        }
      }
      if (container.size() != value.size) return std::nullopt;
      return container;
    }
  }
  return std::nullopt;
}

inline std::optional<Json> general_read(std::string_view text, const Limits& limits) {
  try {
    return parse_request(text, limits);
  } catch (const Fault&) {
    return std::nullopt;
  }
}

// Equal values with equal number types: integers as integers, doubles bit for bit.
inline bool same(const Json& a, const Json& b) {
  if (a.is_number() && b.is_number()) {
    if (a.is_number_integer() != b.is_number_integer()) return false;
    if (a.is_number_integer()) return a.get<std::int64_t>() == b.get<std::int64_t>();
    const double x = a.get<double>();
    const double y = b.get<double>();
    return x == y && std::signbit(x) == std::signbit(y);
  }
  if (a.type() != b.type() || a.size() != b.size()) return false;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key()) || !same(it.value(), b.at(it.key()))) return false;
    }
    return true;
  }
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!same(a[i], b[i])) return false;
    }
    return true;
  }
  return a == b;
}

// What the lean reader leaves to the general one though it is JSON within the limits: an object of
// more than 16 members, a whole number beyond an int64 (the general reader's unsigned, or its double
// when negative: any whole double of that size, since the tree no longer says how it was written),
// a number that underflows to zero, a byte-order mark.
inline bool beyond_lean_scope(const Json& value, std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) return true;
  if (value.is_object() && value.size() > 16) return true;
  if (value.is_number_unsigned() && value.get<std::uint64_t>() > std::uint64_t{INT64_MAX}) return true;
  if (value.is_number_float() && std::abs(value.get<double>()) >= 0x1p63 &&
      std::trunc(value.get<double>()) == value.get<double>()) {
    return true;
  }
  if (value.is_number_float() && value.get<double>() == 0.0 && text.find_first_of("eE") != std::string_view::npos) return true;
  if (value.is_structured()) {
    for (const Json& within : value) {
      if (beyond_lean_scope(within, text)) return true;
    }
  }
  return false;
}

// Whether the two readers agree on `text`.
inline bool readers_agree(std::string_view text, const Limits& limits) {
  JsonDocument document;
  const bool lean = document.read(text, limits);
  const std::optional<Json> general = general_read(text, limits);
  if (lean) {
    if (!general) return false;
    const std::optional<Json> tree = tree_of(document, 0);
    return tree && same(*tree, *general);
  }
  return !general || beyond_lean_scope(*general, text);
}

// The same ik.solve for the general reader: an empty "pose" added ({} is the rest pose, as no "pose"
// is), a field the lean reader leaves to the general one. ik.solve reads "pose" last, so it changes
// no fault either.
inline std::string with_empty_pose(std::string_view request) {
  std::string general(request);
  const auto brace = general.find('{');
  if (brace != std::string::npos) general.insert(brace + 1, R"("pose":{},)");
  return general;
}

}  // namespace strider::protocol::testing
