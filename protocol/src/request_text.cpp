#include "request_text.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "fault.h"

namespace strider::protocol {
namespace {

// Follows the parser through the text, knowing at each event the path of the value being read.
class PathWatch {
 public:
  explicit PathWatch(Json& id) : id_(id) {}

  void on(Json::parse_event_t event, const Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start:
        if (levels_.size() >= max_request_depth) {
          reject(joined("nested deeper than ", std::to_string(max_request_depth), " levels"));
        }
        levels_.push_back({event == Json::parse_event_t::array_start, 0, {}, {}});
        break;
      case Json::parse_event_t::key: {
        Level& level = levels_.back();
        level.name = parsed.get<std::string>();
        if (!level.names.insert(level.name).second) reject("field given twice");
        break;
      }
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        levels_.pop_back();
        next();
        break;
      case Json::parse_event_t::value:
        if (levels_.size() == 1 && levels_[0].name == "id" && (parsed.is_string() || parsed.is_number())) id_ = parsed;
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
    std::set<std::string, std::less<>> names;
  };

  void next() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
  }

  std::string path() const {
    std::string path = "$";
    for (const Level& level : levels_) {
      path = level.array ? element_path(path, level.index) : member_path(path, level.name);
    }
    return path;
  }

  std::vector<Level> levels_;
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
