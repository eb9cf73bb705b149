// Requests to the protocol's Service, one a line as on TCP (the first max_requests of them),
// answered in turn by a fresh service with a connection's stream host, whose streams write a frame
// after each request. Every reply must be one JSON object with "id" and a boolean "ok", and none an
// "internal" fault of the service; every JSON frame must be JSON, every binary frame start with STRF.
//
// The limits are small so that one input stays cheap; the token is PROTOCOL.md's examples'; the
// models directory is a copy of the repository's models and test humanoids (fuzz/CMakeLists.txt).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "finding.h"
#include "strider/protocol/service.h"
#include "strider/protocol/stream.h"

namespace {

using namespace strider::protocol;
using Json = nlohmann::json;

// The requests of one input that are answered, the rest ignored: enough for any sequence the
// service's state can tell apart (load, stream, update, stop), few enough that a campaign of 10^7
// inputs is hours, not days.
constexpr int max_requests = 8;

ServiceOptions small_service() {
  ServiceOptions options;
  options.limits.max_message_bytes = 64u << 10;
  options.limits.max_humanoid_xml_bytes = 1u << 20;
  options.limits.max_humanoids = 4;
  options.limits.max_batch = 8;
  options.limits.max_frames_per_sample = 8;
  options.limits.max_seconds = 60.0;
  options.limits.max_streams_per_connection = 2;
  options.limits.max_characters_per_stream = 2;
  options.limits.max_gait_changes = 4;
  options.token = "change-me";
  options.models_directory = STRIDER_FUZZ_MODELS_DIR;
  return options;
}

// A connection's streams, each writing its next frame when asked.
class Connection final : public StreamHost {
 public:
  std::size_t stream_count() const override { return streams_.size(); }
  std::optional<std::uint32_t> start(std::unique_ptr<WalkStream> stream) override {
    const std::uint64_t first = stream->timing().first_frame;
    streams_.emplace(next_id_, Running{std::move(stream), first});
    return next_id_++;
  }
  std::optional<StreamHost::Running> find(std::uint32_t id) override {
    const auto found = streams_.find(id);
    if (found == streams_.end()) return std::nullopt;
    return StreamHost::Running{found->second.stream.get(), found->second.next_frame};
  }
  std::optional<StreamTotals> stop(std::uint32_t id) override {
    const auto found = streams_.find(id);
    if (found == streams_.end()) return std::nullopt;
    const std::uint64_t next = found->second.next_frame;
    streams_.erase(found);
    return StreamTotals{next, 0, next};
  }

  // Each unfinished stream's next frame, as a tick would send it.
  void tick() {
    for (auto& [id, running] : streams_) {
      const auto& end = running.stream->timing().end_frame;
      if (end && running.next_frame >= *end) continue;
      running.stream->write_frame(id, running.next_frame++, frame_);
      check_frame(running.stream->encoding());
    }
  }

 private:
  struct Running {
    std::unique_ptr<WalkStream> stream;
    std::uint64_t next_frame = 0;
  };

  void check_frame(FrameEncoding encoding) const {
    if (encoding != FrameEncoding::json) {
      if (!frame_.starts_with("STRF")) strider::fuzz::finding("a binary frame does not start with STRF");
      return;
    }
    if (!Json::accept(frame_)) strider::fuzz::finding("a JSON frame is not JSON", frame_);
  }

  std::map<std::uint32_t, Running> streams_;
  std::uint32_t next_id_ = 1;
  std::string frame_;
};

// What a reply's top level holds, read without building it: an object with "id" and a boolean "ok".
class ReplyShape final : public Json::json_sax_t {
 public:
  bool object = false;
  bool id = false;
  bool boolean_ok = false;

  bool null() override { return value(false); }
  bool boolean(bool /*value*/) override { return value(true); }
  bool number_integer(std::int64_t /*value*/) override { return value(false); }
  bool number_unsigned(std::uint64_t /*value*/) override { return value(false); }
  bool number_float(double /*value*/, const std::string& /*text*/) override { return value(false); }
  bool string(std::string& /*value*/) override { return value(false); }
  bool binary(Json::binary_t& /*value*/) override { return value(false); }
  bool start_object(std::size_t /*size*/) override { return open(true); }
  bool end_object() override { return close(); }
  bool start_array(std::size_t /*size*/) override { return open(false); }
  bool end_array() override { return close(); }
  bool key(std::string& name) override {
    if (depth_ == 1) key_ = name == "id" ? Key::id : name == "ok" ? Key::ok : Key::other;
    return true;
  }
  bool parse_error(std::size_t /*position*/, const std::string& /*token*/, const nlohmann::detail::exception& /*error*/) override {
    return false;
  }

 private:
  enum class Key { other, id, ok };

  bool value(bool is_boolean) {
    if (depth_ == 1) take(is_boolean);
    return true;
  }
  bool open(bool is_object) {
    if (depth_ == 0) object = is_object;
    if (depth_ == 1) take(false);
    ++depth_;
    return true;
  }
  bool close() {
    --depth_;
    return true;
  }
  void take(bool is_boolean) {
    id = id || key_ == Key::id;
    if (key_ == Key::ok) boolean_ok = is_boolean;
  }

  int depth_ = 0;
  Key key_ = Key::other;
};

void check_reply(const Answer& answer) {
  ReplyShape shape;
  if (!Json::sax_parse(answer.reply, &shape)) strider::fuzz::finding("a reply is not JSON", answer.reply);
  if (!shape.object || !shape.id || !shape.boolean_ok) {
    strider::fuzz::finding("a reply is not an object with \"id\" and a boolean \"ok\"", answer.reply);
  }
  if (answer.outcome == "internal") strider::fuzz::finding("a request fails inside the service", answer.reply);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ServiceOptions options = small_service();
  Service service(options);
  Connection connection;
  std::string_view requests(reinterpret_cast<const char*>(data), size);
  for (int answered = 0; !requests.empty() && answered < max_requests; ++answered) {
    const std::size_t end = std::min(requests.find('\n'), requests.size());
    check_reply(service.answer(requests.substr(0, end), &connection));
    connection.tick();
    requests.remove_prefix(std::min(end + 1, requests.size()));
  }
  return 0;
}
