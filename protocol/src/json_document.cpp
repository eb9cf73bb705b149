#include "json_document.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace strider::protocol {
namespace {

// An object of more members is left to the general reader, whose check for a name given twice is
// linear in the members (this one's is quadratic, and cheaper for the few members a request has).
constexpr std::size_t most_members = 16;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void append_utf8(std::string& out, std::uint32_t code_point) {
  if (code_point < 0x80) {
    out.push_back(static_cast<char>(code_point));
  } else if (code_point < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (code_point >> 6)));
    out.push_back(static_cast<char>(0x80 | (code_point & 0x3F)));
  } else if (code_point < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (code_point >> 12)));
    out.push_back(static_cast<char>(0x80 | ((code_point >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (code_point & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (code_point >> 18)));
    out.push_back(static_cast<char>(0x80 | ((code_point >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((code_point >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (code_point & 0x3F)));
  }
}

}  // namespace

class JsonDocument::Reader {
 public:
  Reader(JsonDocument& document, std::string_view text, const Limits& limits)
      : values_(document.values_), decoded_(document.decoded_), names_(document.names_),
        at_(text.data()), end_(text.data() + text.size()), limits_(limits) {}

  bool object_text() {
    skip_space();
    if (at_ == end_ || *at_ != '{') return false;
    if (!value({}, 0)) return false;
    skip_space();
    return at_ == end_;
  }

 private:
  // The value at at_, named `name` in its object, `open` containers around it.
  bool value(std::string_view name, std::size_t open) {
    if (++value_count_ > limits_.max_request_values) return false;
    const auto index = static_cast<std::uint32_t>(values_.size());
    values_.emplace_back();
    values_[index].name = name;
    if (at_ == end_) return false;
    bool read = false;
    switch (*at_) {
      case '{': read = open < limits_.max_request_depth && object(index, open + 1); break;
      case '[': read = open < limits_.max_request_depth && array(index, open + 1); break;
      case '"': {
        std::string_view text;
        read = string(text);
        values_[index].kind = Kind::string;
        values_[index].text = text;
        break;
      }
      case 't':
        read = literal("true", Kind::boolean, index);
        values_[index].truth = true;
        break;
      case 'f': read = literal("false", Kind::boolean, index); break;
      case 'n': read = literal("null", Kind::null, index); break;
      default: read = number(values_[index]);
    }
    values_[index].end = static_cast<std::uint32_t>(values_.size());
    return read;
  }

  bool object(std::uint32_t index, std::size_t open) {
    values_[index].kind = Kind::object;
    ++at_;
    skip_space();
    if (at_ != end_ && *at_ == '}') {
      ++at_;
      return true;
    }
    const std::size_t first_name = names_.size();
    for (;;) {
      if (names_.size() - first_name >= std::min(most_members, limits_.max_object_members)) return false;
      std::string_view name;
      if (at_ == end_ || *at_ != '"' || !string(name)) return false;
      if (std::find(names_.begin() + static_cast<std::ptrdiff_t>(first_name), names_.end(), name) != names_.end()) return false;
      names_.push_back(name);
      skip_space();
      if (at_ == end_ || *at_ != ':') return false;
      ++at_;
      skip_space();
      if (!value(name, open)) return false;
      ++values_[index].size;
      skip_space();
      if (at_ == end_) return false;
      if (*at_ == '}') break;
      if (*at_ != ',') return false;
      ++at_;
      skip_space();
    }
    ++at_;
    names_.resize(first_name);
    return true;
  }

  bool array(std::uint32_t index, std::size_t open) {
    values_[index].kind = Kind::array;
    ++at_;
    skip_space();
    if (at_ != end_ && *at_ == ']') {
      ++at_;
      return true;
    }
    for (;;) {
      if (!value({}, open)) return false;
      ++values_[index].size;
      skip_space();
      if (at_ == end_) return false;
      if (*at_ == ']') break;
      if (*at_ != ',') return false;
      ++at_;
      skip_space();
    }
    ++at_;
    return true;
  }

  bool literal(std::string_view word, Kind kind, std::uint32_t index) {
    if (static_cast<std::size_t>(end_ - at_) < word.size() || std::string_view(at_, word.size()) != word) return false;
    at_ += word.size();
    values_[index].kind = kind;
    return true;
  }

  // RFC 8259's number, as nlohmann-json reads it: a whole number that fits an int64 as that integer
  // (so -0 is 0), any other as the nearest double, which must be finite and not underflow to 0.
  bool number(Value& value) {
    const char* start = at_;
    if (at_ != end_ && *at_ == '-') ++at_;
    if (at_ == end_ || !is_digit(*at_)) return false;
    if (*at_ == '0') {
      ++at_;
    } else {
      while (at_ != end_ && is_digit(*at_)) ++at_;
    }
    bool whole = true;
    if (at_ != end_ && *at_ == '.') {
      whole = false;
      ++at_;
      if (at_ == end_ || !is_digit(*at_)) return false;
      while (at_ != end_ && is_digit(*at_)) ++at_;
    }
    if (at_ != end_ && (*at_ == 'e' || *at_ == 'E')) {
      whole = false;
      ++at_;
      if (at_ != end_ && (*at_ == '+' || *at_ == '-')) ++at_;
      if (at_ == end_ || !is_digit(*at_)) return false;
      while (at_ != end_ && is_digit(*at_)) ++at_;
    }
    value.kind = Kind::number;
    if (whole) {
      const auto [stop, error] = std::from_chars(start, at_, value.whole);
      // A whole number beyond an int64 is an unsigned or a double to nlohmann-json: the general reader's.
      if (error != std::errc() || stop != at_) return false;
      value.integer = true;
      value.number = static_cast<double>(value.whole);
      return true;
    }
    const auto [stop, error] = std::from_chars(start, at_, value.number);
    return error == std::errc() && stop == at_ && std::isfinite(value.number);
  }

  // The string at at_ (its opening quote), decoded: a view of the text where it has no escape.
  bool string(std::string_view& out) {
    ++at_;
    const char* start = at_;
    bool escaped = false;
    while (at_ != end_ && *at_ != '"') {
      const auto byte = static_cast<unsigned char>(*at_);
      if (byte == '\\') {
        escaped = true;
        if (end_ - at_ < 2) return false;
        at_ += 2;
      } else if (byte < 0x20) {
        return false;
      } else if (byte < 0x80) {
        ++at_;
      } else if (!utf8_sequence()) {
        return false;
      }
    }
    if (at_ == end_) return false;
    const std::string_view raw(start, static_cast<std::size_t>(at_ - start));
    ++at_;
    if (!escaped) {
      out = raw;
      return true;
    }
    const std::size_t begin = decoded_.size();
    if (!decode(raw)) return false;
    out = std::string_view(decoded_).substr(begin);
    return true;
  }

  // One well-formed UTF-8 sequence of two to four bytes at at_ (RFC 3629), stepped over.
  bool utf8_sequence() {
    const auto lead = static_cast<unsigned char>(*at_);
    int length = 0;
    unsigned char low = 0x80;
    unsigned char high = 0xBF;
    if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      if (lead == 0xE0) low = 0xA0;
      if (lead == 0xED) high = 0x9F;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      if (lead == 0xF0) low = 0x90;
      if (lead == 0xF4) high = 0x8F;
    } else {
      return false;
    }
    if (end_ - at_ < length) return false;
    for (int i = 1; i < length; ++i) {
      const auto byte = static_cast<unsigned char>(at_[i]);
      if (byte < low || byte > high) return false;
      low = 0x80;
      high = 0xBF;
    }
    at_ += length;
    return true;
  }

  // The escapes of a string's raw text resolved, appended to decoded_ (whose capacity read() made
  // enough for every string of the text: a string decodes to no more bytes than its raw text).
  bool decode(std::string_view raw) {
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '\\') {
        decoded_.push_back(raw[i]);
        continue;
      }
      const char kind = raw[++i];
      switch (kind) {
        case '"': case '\\': case '/': decoded_.push_back(kind); break;
        case 'b': decoded_.push_back('\b'); break;
        case 'f': decoded_.push_back('\f'); break;
        case 'n': decoded_.push_back('\n'); break;
        case 'r': decoded_.push_back('\r'); break;
        case 't': decoded_.push_back('\t'); break;
        case 'u': {
          std::uint32_t code_point = 0;
          if (!code_unit(raw, i, code_point)) return false;
          if (code_point >= 0xDC00 && code_point <= 0xDFFF) return false;  // a low surrogate first
          if (code_point >= 0xD800 && code_point <= 0xDBFF) {
            std::uint32_t low = 0;
            if (i + 2 >= raw.size() || raw[i + 1] != '\\' || raw[i + 2] != 'u') return false;
            i += 2;
            if (!code_unit(raw, i, low) || low < 0xDC00 || low > 0xDFFF) return false;
            code_point = 0x10000 + ((code_point - 0xD800) << 10) + (low - 0xDC00);
          }
          append_utf8(decoded_, code_point);
          break;
        }
        default: return false;
      }
    }
    return true;
  }

  // The four hex digits after raw[i] == 'u', i left on the last of them.
  static bool code_unit(std::string_view raw, std::size_t& i, std::uint32_t& unit) {
    if (i + 4 >= raw.size()) return false;
    unit = 0;
    for (int k = 0; k < 4; ++k) {
      const int digit = hex_digit(raw[++i]);
      if (digit < 0) return false;
      unit = (unit << 4) | static_cast<std::uint32_t>(digit);
    }
    return true;
  }

  void skip_space() {
    while (at_ != end_ && is_space(*at_)) ++at_;
  }

  std::vector<Value>& values_;
  std::string& decoded_;
  std::vector<std::string_view>& names_;
  const char* at_;
  const char* end_;
  const Limits& limits_;
  std::size_t value_count_ = 0;
};

bool JsonDocument::read(std::string_view text, const Limits& limits) {
  values_.clear();
  names_.clear();
  decoded_.clear();
  decoded_.reserve(text.size());
  Reader reader(*this, text, limits);
  return reader.object_text();
}

}  // namespace strider::protocol
