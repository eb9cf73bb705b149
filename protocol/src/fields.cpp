#include "fields.h"

#include <algorithm>

#include "fault.h"

namespace strider::protocol {
namespace {

bool is_identifier(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string expected(std::string_view what, const Json& value) {
  return joined("expected ", what, ", got ", described(value));
}

constexpr std::size_t max_quoted_bytes = 64;

}  // namespace

std::string quote(std::string_view name) {
  if (name.size() <= max_quoted_bytes) return Json(name).dump(-1, ' ', false, Json::error_handler_t::replace);
  std::size_t cut = max_quoted_bytes;
  while (cut > 0 && (static_cast<unsigned char>(name[cut]) & 0xC0) == 0x80) --cut;  // not within a UTF-8 character
  std::string text = Json(name.substr(0, cut)).dump(-1, ' ', false, Json::error_handler_t::replace);
  text.insert(text.size() - 1, "...");
  return text;
}

std::string member_path(std::string_view path, std::string_view name) {
  if (is_identifier(name) && name.size() <= max_quoted_bytes) return joined(path, ".", name);
  return joined(path, "[", quote(name), "]");
}

std::string element_path(std::string_view path, std::size_t index) {
  return joined(path, "[", std::to_string(index), "]");
}

std::string described(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return value.get<bool>() ? "true" : "false";
    case Json::value_t::string: return joined("the string ", quote(value.get_ref<const std::string&>()));
    case Json::value_t::array: return joined("an array of ", std::to_string(value.size()));
    case Json::value_t::object: return "an object";
    default: return joined("the number ", value.dump());
  }
}

double Field::number() const {
  if (!value_->is_number()) reject(expected("a number", *value_));
  return value_->get<double>();
}

bool Field::boolean() const {
  if (!value_->is_boolean()) reject(expected("true or false", *value_));
  return value_->get<bool>();
}

const std::string& Field::string() const {
  if (!value_->is_string()) reject(expected("a string", *value_));
  return value_->get_ref<const std::string&>();
}

void Field::numbers(std::span<double> out) const {
  if (!value_->is_array() || value_->size() != out.size()) {
    reject(expected(joined("an array of ", std::to_string(out.size()), " numbers"), *value_));
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Field((*value_)[i], element_path(path_, i)).number();
}

std::vector<Field> Field::elements() const {
  if (!value_->is_array()) reject(expected("an array", *value_));
  std::vector<Field> elements;
  elements.reserve(value_->size());
  for (std::size_t i = 0; i < value_->size(); ++i) elements.emplace_back((*value_)[i], element_path(path_, i));
  return elements;
}

Object Field::object(std::initializer_list<std::string_view> names) const {
  return Object(*this, std::span(names.begin(), names.size()));
}

Object Field::object(std::span<const std::string_view> names) const { return Object(*this, names); }

std::vector<std::pair<std::string_view, Field>> Field::members() const {
  if (!value_->is_object()) reject(expected("an object", *value_));
  std::vector<std::pair<std::string_view, Field>> members;
  members.reserve(value_->size());
  for (const auto& [name, value] : value_->items()) members.emplace_back(name, Field(value, member_path(path_, name)));
  return members;
}

void Field::reject(std::string_view message) const { throw Fault{ErrorCode::bad_request, std::string(message), path_}; }

void Field::not_found(std::string_view message) const { throw Fault{ErrorCode::not_found, std::string(message), path_}; }

Object::Object(Field field, std::span<const std::string_view> names) : field_(std::move(field)) {
  const Json& value = field_.value();
  if (!value.is_object()) field_.reject(expected("an object", value));
  for (const auto& [name, member] : value.items()) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      Field(member, member_path(field_.path(), name)).reject(joined("unknown field ", quote(name)));
    }
  }
}

std::optional<Field> Object::optional(std::string_view name) const {
  const Json& value = field_.value();
  const auto member = value.find(name);
  if (member == value.end()) return std::nullopt;
  return Field(*member, member_path(field_.path(), name));
}

Field Object::required(std::string_view name) const {
  if (auto member = optional(name)) return std::move(*member);
  throw Fault{ErrorCode::bad_request, joined("missing field ", quote(name)), member_path(field_.path(), name)};
}

double Object::number_or(std::string_view name, double fallback) const {
  const auto member = optional(name);
  return member ? member->number() : fallback;
}

bool Object::boolean_or(std::string_view name, bool fallback) const {
  const auto member = optional(name);
  return member ? member->boolean() : fallback;
}

void Object::forbid(std::initializer_list<std::string_view> names, std::string_view conflict) const {
  for (const std::string_view name : names) {
    if (const auto member = optional(name)) member->reject(joined(quote(name), " ", conflict));
  }
}

}  // namespace strider::protocol
