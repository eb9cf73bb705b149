#pragma once
// Reading a request's JSON: each value travels with its JSON path ("$.goal.position[1]"), so that every
// fault names the field at fault. A wrong type, a missing field or an unknown field is bad_request.

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace strider::protocol {

// Requests and replies keep their fields in the order written.
using Json = nlohmann::ordered_json;

class Object;

class Field {
 public:
  Field(const Json& value, std::string path) : value_(&value), path_(std::move(path)) {}

  const Json& value() const { return *value_; }
  const std::string& path() const { return path_; }

  double number() const;
  bool boolean() const;
  const std::string& string() const;
  // Exactly out.size() numbers.
  void numbers(std::span<double> out) const;
  std::vector<Field> elements() const;
  // An object whose members may only be `names`.
  Object object(std::initializer_list<std::string_view> names) const;
  Object object(std::span<const std::string_view> names) const;
  // An object with any member names, such as joint names; in the order written.
  std::vector<std::pair<std::string_view, Field>> members() const;

  // Fails the request: bad_request naming this field.
  [[noreturn]] void reject(std::string_view message) const;
  // Fails the request: not_found, of what this field names.
  [[noreturn]] void not_found(std::string_view message) const;

 private:
  const Json* value_;
  std::string path_;
};

class Object {
 public:
  // Rejects the first member that is not among `names`.
  Object(Field field, std::span<const std::string_view> names);

  std::optional<Field> optional(std::string_view name) const;
  Field required(std::string_view name) const;
  double number_or(std::string_view name, double fallback) const;
  bool boolean_or(std::string_view name, bool fallback) const;
  // Rejects the first of `names` that is present, saying why: `conflict`, such as "is only for pose goals".
  void forbid(std::initializer_list<std::string_view> names, std::string_view conflict) const;

 private:
  Field field_;
};

// A name as a JSON string, for a message or a path: its first 64 bytes, "..." marking a cut, so that a
// reply never echoes a long text back.
std::string quote(std::string_view name);

// The path of member `name` of the value at `path`: path.name, or path["name"] for other names.
std::string member_path(std::string_view path, std::string_view name);
std::string element_path(std::string_view path, std::size_t index);

// "the string \"x\"", "an array of 2", ...: what a value is, for messages.
std::string described(const Json& value);

}  // namespace strider::protocol
