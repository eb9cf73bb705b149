#include "json_text.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace strider::protocol {

void JsonText::key(std::string_view name) {
  before_value();
  append_string(name);
  out_.push_back(':');
  after_key_ = true;
}

void JsonText::number(double value) {
  before_value();
  if (!std::isfinite(value)) {
    out_.append("null");  // as the tree's printer writes what JSON has no number for
    return;
  }
  char text[32];
  char* end = std::to_chars(text, text + sizeof text, value).ptr;
  out_.append(text, end);
  if (std::none_of(text, end, [](char c) { return c == '.' || c == 'e'; })) out_.append(".0");
}

void JsonText::boolean(bool value) {
  before_value();
  out_.append(value ? "true" : "false");
}

void JsonText::string(std::string_view text) {
  before_value();
  append_string(text);
}

void JsonText::vector(const glm::dvec3& v) {
  begin_array();
  for (int i = 0; i < 3; ++i) number(v[i]);
  end_array();
}

void JsonText::rotation(const glm::dquat& q) {
  begin_array();
  for (const double component : {q.w, q.x, q.y, q.z}) number(component);
  end_array();
}

void JsonText::open(char bracket) {
  before_value();
  out_.push_back(bracket);
  ++depth_;
  written_ &= ~(std::uint64_t{1} << (depth_ % 64));
}

void JsonText::close(char bracket) {
  out_.push_back(bracket);
  --depth_;
}

// The comma before a value or a member that follows another in its container.
void JsonText::before_value() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (depth_ == 0) return;
  const std::uint64_t bit = std::uint64_t{1} << (depth_ % 64);
  if (written_ & bit) out_.push_back(',');
  written_ |= bit;
}

void JsonText::append_string(std::string_view text) {
  const bool plain = std::all_of(text.begin(), text.end(), [](char c) {
    const auto byte = static_cast<unsigned char>(c);
    return byte >= 0x20 && byte < 0x80 && c != '"' && c != '\\';
  });
  if (plain) {
    out_.push_back('"');
    out_.append(text);
    out_.push_back('"');
    return;
  }
  out_.append(Json(text).dump(-1, ' ', false, Json::error_handler_t::replace));
}

}  // namespace strider::protocol
