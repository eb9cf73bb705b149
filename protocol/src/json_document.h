#pragma once
// A request's JSON text read once into one flat array of values: no tree of nodes, no copy of a
// string that has no escapes (its value is a view of the text), no allocation once a thread's
// document has held a request of the size. For the requests whose cost matters (ik.solve, pose.fk);
// the general reader (request_text.h) stays the one that says what is wrong with a text: this one
// only tells whether the text is a JSON object within the limits, and reads it if so.
//
// Values are in the text's order. A container's members or elements follow it, each value knowing
// the index just past itself and everything within it, so that stepping over a value costs nothing.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "strider/protocol/options.h"

namespace strider::protocol {

class JsonDocument {
 public:
  enum class Kind : std::uint8_t { null, boolean, number, string, array, object };

  struct Value {
    Kind kind = Kind::null;
    bool truth = false;       // a boolean's
    bool integer = false;     // a number written without fraction or exponent that fits an int64
    std::uint32_t size = 0;   // an array's elements, an object's members
    std::uint32_t end = 0;    // the index just past this value and all within it
    double number = 0.0;
    std::int64_t whole = 0;   // the number, where `integer`
    std::string_view name;    // as a member of an object, its name, decoded
    std::string_view text;    // a string's value, decoded
  };

  // Reads `text` as RFC 8259 JSON (as nlohmann-json reads it, less a leading byte-order mark): true
  // when it is one object, no object names a member twice, every number is a finite double, and it
  // keeps the limits of max_request_depth, max_object_members and max_request_values. The views of
  // the values are valid while `text` and this document are, until the next read.
  bool read(std::string_view text, const Limits& limits);

  const Value& root() const { return values_.front(); }
  const Value& at(std::uint32_t index) const { return values_[index]; }
  // The index of a container's first member or element; the next is at(i).end.
  static std::uint32_t first_within(std::uint32_t container) { return container + 1; }

 private:
  class Reader;

  std::vector<Value> values_;
  // Strings with escapes, decoded; read() reserves room for all of them up front, so that views
  // into it stay valid.
  std::string decoded_;
  std::vector<std::string_view> names_;  // a reader's scratch: the names of the objects being read
};

}  // namespace strider::protocol
