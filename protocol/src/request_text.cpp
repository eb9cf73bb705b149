#include "request_text.h"

#include <algorithm>
#include <string>
#include <type_traits>
#include <unordered_set>
#include <vector>

#include "fault.h"

namespace strider::protocol {
namespace {

// The parser's message without its "[json.exception...] " prefix, in ASCII: it may quote the bytes it
// stopped at, which need not be UTF-8.
std::string parser_message(std::string_view what) {
  const auto end = what.find("] ");
  std::string message(end == std::string_view::npos ? what : what.substr(end + 2));
  std::replace_if(message.begin(), message.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; }, '?');
  return message;
}

// One object or array being read, the request's or one within it.
struct BuildLevel {
  static constexpr std::size_t kept_buckets = 1024;

  bool array = false;
  std::size_t index = 0;  // of the element being read, in an array
  std::string name;       // of the member being read, in an object
  std::vector<std::string> names;  // of the members read so far, while there are few of them
  std::unordered_set<std::string> many_names;  // all of them, once there are many
  Json* value = nullptr;  // the object or array being filled

  void enter(bool is_array, Json* container) {
    array = is_array;
    index = 0;
    name.clear();
    names.clear();
    if (many_names.bucket_count() > kept_buckets) {
      many_names = {};  // a thread keeps its levels: not the table of an object of many members
    } else {
      many_names.clear();
    }
    value = container;
  }
  // False when the object already has a member of `name`.
  bool add_name() {
    constexpr std::size_t few = 16;
    if (many_names.empty() && names.size() < few) {
      if (std::find(names.begin(), names.end(), name) != names.end()) return false;
      names.push_back(name);
      return true;
    }
    if (many_names.empty()) many_names.insert(names.begin(), names.end());
    return many_names.insert(name).second;
  }
};

// Builds the request's value from the parser's events, knowing at each the path of the value being
// read; rejects a name given twice in an object and a request beyond the limits of its shape. Its
// levels are the thread's, kept from request to request, so that most requests cost it no
// allocation beyond the value's own.
class RequestBuilder {
 public:
  RequestBuilder(Json& root, const Limits& limits, std::vector<BuildLevel>& levels)
      : root_(root), limits_(limits), levels_(levels) {}

  bool null() { return add(nullptr); }
  bool boolean(bool value) { return add(value); }
  bool number_integer(Json::number_integer_t value) { return add(value); }
  bool number_unsigned(Json::number_unsigned_t value) { return add(value); }
  bool number_float(Json::number_float_t value, const std::string&) { return add(value); }
  bool string(std::string& value) { return add(std::move(value)); }
  bool binary(Json::binary_t&) { return false; }  // JSON text has none

  bool start_object(std::size_t) { return open(false, Json::object()); }
  bool start_array(std::size_t) { return open(true, Json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(std::string& name) {
    BuildLevel& level = levels_[depth_ - 1];
    level.name = name;
    if (level.value->size() >= limits_.max_object_members) {
      exceed(joined("an object of more than max_object_members (", std::to_string(limits_.max_object_members), ") members"));
    }
    if (!level.add_name()) reject("field given twice");
    return true;
  }

  template <class Exception>
  bool parse_error(std::size_t, const std::string&, const Exception& error) {
    if constexpr (std::is_same_v<Exception, Json::out_of_range>) {
      reject(joined("a number beyond a double: ", parser_message(error.what())));
    }
    fail(ErrorCode::bad_json, joined("not JSON: ", parser_message(error.what())));
  }

  [[noreturn]] void reject(std::string message) const { throw Fault{ErrorCode::bad_request, std::move(message), path()}; }

 private:
  [[noreturn]] void exceed(std::string_view what) const {
    fail(ErrorCode::limit_exceeded, joined(path(), ": ", what));
  }


  // Puts a value where the text has it: the root, the next element, or the member just named.
  template <class Value>
  Json* place(Value&& value) {
    if (depth_ == 0) {
      root_ = Json(std::forward<Value>(value));
      return &root_;
    }
    BuildLevel& level = levels_[depth_ - 1];
    if (level.array) {
      level.value->push_back(Json(std::forward<Value>(value)));
      return &level.value->back();
    }
    // The name is new (key() saw to it): appended, not looked up, which would make an object quadratic.
    auto& members = static_cast<Json::object_t::Container&>(level.value->get_ref<Json::object_t&>());
    members.emplace_back(level.name, Json(std::forward<Value>(value)));
    return &members.back().second;
  }

  void count_value() {
    if (++values_ > limits_.max_request_values) {
      exceed(joined("more than max_request_values (", std::to_string(limits_.max_request_values), ") values in the request"));
    }
  }

  template <class Value>
  bool add(Value&& value) {
    count_value();
    place(std::forward<Value>(value));
    next();
    return true;
  }

  // A value of the level being filled is complete: an array's next element comes.
  void next() {
    if (depth_ > 0 && levels_[depth_ - 1].array) ++levels_[depth_ - 1].index;
  }

  bool open(bool is_array, Json empty) {
    if (depth_ >= limits_.max_request_depth) {
      exceed(joined("nested deeper than max_request_depth (", std::to_string(limits_.max_request_depth), ")"));
    }
    count_value();
    Json* container = place(std::move(empty));
    if (depth_ == levels_.size()) levels_.emplace_back();
    levels_[depth_].enter(is_array, container);
    ++depth_;
    return true;
  }

  bool close() {
    --depth_;
    next();
    return true;
  }

  std::string path() const {
    std::string path = "$";
    for (std::size_t i = 0; i < depth_; ++i) {
      const BuildLevel& level = levels_[i];
      path = level.array ? element_path(path, level.index) : member_path(path, level.name);
    }
    return path;
  }

  Json& root_;
  const Limits& limits_;
  std::vector<BuildLevel>& levels_;
  std::size_t depth_ = 0;
  std::size_t values_ = 0;
};

}  // namespace

Json parse_request(std::string_view text, const Limits& limits) {
  if (const auto nul = text.find('\0'); nul != std::string_view::npos) {
    fail(ErrorCode::bad_json, joined("not JSON: a NUL byte at byte ", std::to_string(nul)));
  }
  thread_local std::vector<BuildLevel> levels;
  Json request;
  RequestBuilder builder(request, limits, levels);
  Json::sax_parse(text, &builder);
  if (!request.is_object()) fail(ErrorCode::bad_json, joined("expected a JSON object, got ", described(request)));
  return request;
}

}  // namespace strider::protocol
