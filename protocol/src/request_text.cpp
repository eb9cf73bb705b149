#include "request_text.h"

#include <algorithm>
#include <string>
#include <unordered_set>
#include <vector>

#include "fault.h"

namespace strider::protocol {
namespace {

// Follows the parser through the text, knowing at each event the path of the value being read. Its
// levels are kept and reused from value to value: most requests cost it no allocation.
class PathWatch {
 public:
  explicit PathWatch(Json& id) : id_(id) {}

  void on(Json::parse_event_t event, const Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start:
        if (depth_ >= max_request_depth) reject(joined("nested deeper than ", std::to_string(max_request_depth), " levels"));
        if (depth_ == levels_.size()) levels_.emplace_back();
        levels_[depth_].enter(event == Json::parse_event_t::array_start);
        ++depth_;
        break;
      case Json::parse_event_t::key: {
        Level& level = levels_[depth_ - 1];
        level.name = parsed.get_ref<const std::string&>();
        if (!level.add_name()) reject("field given twice");
        break;
      }
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        --depth_;
        next();
        break;
      case Json::parse_event_t::value:
        if (depth_ == 1 && levels_[0].name == "id" && (parsed.is_string() || parsed.is_number())) id_ = parsed;
        next();
        break;
    }
  }

  [[noreturn]] void reject(std::string message) const { throw Fault{ErrorCode::bad_request, std::move(message), path()}; }

 private:
  struct Level {
    bool array = false;
    std::size_t index = 0;  // of the element being read, in an array
    std::string name;       // of the member being read, in an object
    std::vector<std::string> names;  // of the members read so far, while there are few of them
    std::unordered_set<std::string> many_names;  // all of them, once there are many

    void enter(bool is_array) {
      array = is_array;
      index = 0;
      name.clear();
      names.clear();
      many_names.clear();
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

  void next() {
    if (depth_ > 0 && levels_[depth_ - 1].array) ++levels_[depth_ - 1].index;
  }

  std::string path() const {
    std::string path = "$";
    for (std::size_t i = 0; i < depth_; ++i) {
      const Level& level = levels_[i];
      path = level.array ? element_path(path, level.index) : member_path(path, level.name);
    }
    return path;
  }

  std::vector<Level> levels_;
  std::size_t depth_ = 0;
  Json& id_;
};

// The parser's message without its "[json.exception...] " prefix, in ASCII: it may quote the bytes it
// stopped at, which need not be UTF-8.
std::string parser_message(std::string_view what) {
  const auto end = what.find("] ");
  std::string message(end == std::string_view::npos ? what : what.substr(end + 2));
  std::replace_if(message.begin(), message.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; }, '?');
  return message;
}

}  // namespace

Json parse_request(std::string_view text, Json& id) {
  PathWatch watch(id);
  Json request;
  try {
    request = Json::parse(text, [&watch](int, Json::parse_event_t event, Json& parsed) {
      watch.on(event, parsed);
      return true;
    });
  } catch (const Json::out_of_range& overflow) {
    watch.reject(joined("a number beyond a double: ", parser_message(overflow.what())));
  } catch (const Json::parse_error& error) {
    fail(ErrorCode::bad_json, joined("not JSON: ", parser_message(error.what())));
  }
  if (!request.is_object()) fail(ErrorCode::bad_json, joined("expected a JSON object, got ", described(request)));
  return request;
}

}  // namespace strider::protocol
