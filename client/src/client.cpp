#include "strider/client/client.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>
#include <string_view>
#include <utility>

#include "binary_frames.h"
#include "connection.h"

namespace strider::client {
namespace {

template <std::size_t N>
std::array<double, N> numbers_of(const Json& value) {
  std::array<double, N> numbers{};
  for (std::size_t i = 0; i < N; ++i) numbers[i] = value.at(i).get<double>();
  return numbers;
}

// An event's top-level "event", "stream", "seq" and "time", read by a SAX parse that stops at a
// frame's "characters": a frame's header for the cost of its first few bytes.
class EventHeaderReader final : public nlohmann::json_sax<Json> {
 public:
  std::string event;
  Frame frame;
  bool stopped = false;  // at "characters", not at a parse error

  bool key(string_t& name) override {
    if (depth_ != 1) return true;
    if (name == "characters") {
      stopped = true;
      return false;
    }
    member_ = name;
    return true;
  }
  bool string(string_t& value) override {
    if (depth_ == 1 && member_ == "event") event = value;
    return true;
  }
  bool number_unsigned(number_unsigned_t value) override {
    if (depth_ != 1) return true;
    if (member_ == "stream") frame.stream = static_cast<std::uint32_t>(value);
    if (member_ == "seq") frame.seq = value;
    if (member_ == "time") frame.time = static_cast<double>(value);
    return true;
  }
  bool number_integer(number_integer_t value) override { return number_unsigned(static_cast<number_unsigned_t>(value)); }
  bool number_float(number_float_t value, const string_t&) override {
    if (depth_ == 1 && member_ == "time") frame.time = value;
    return true;
  }
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return ++depth_, true; }
  bool end_object() override { return --depth_, true; }
  bool start_array(std::size_t) override { return ++depth_, true; }
  bool end_array() override { return --depth_, true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& error) override {
    throw ConnectionError(std::string("a server message is not JSON: ").append(error.what()));
  }

 private:
  int depth_ = 0;
  std::string member_;
};

// A frame event's stream or seq: an unsigned integer that fits T (converting a float or a negative
// number that does not would be undefined).
template <class T>
T counter_of(const Json& event, const char* name) {
  const Json& value = event.at(name);
  if (!value.is_number_unsigned() || value.get<std::uint64_t>() > std::numeric_limits<T>::max()) {
    throw ConnectionError(std::string("a frame's \"") + name + "\" is not an unsigned integer of " +
                          std::to_string(8 * sizeof(T)) + " bits");
  }
  return value.get<T>();
}

Frame decode_json(const Json& event) {
  Frame frame;
  frame.stream = counter_of<std::uint32_t>(event, "stream");
  frame.seq = counter_of<std::uint64_t>(event, "seq");
  frame.time = event.at("time").get<double>();
  for (const Json& character : event.at("characters")) {
    CharacterPose pose;
    pose.root = numbers_of<3>(character.at("root"));
    for (const Json& rotation : character.at("rotations")) pose.rotations.push_back(numbers_of<4>(rotation));
    if (const auto positions = character.find("positions"); positions != character.end()) {
      for (const Json& position : *positions) pose.positions.push_back(numbers_of<3>(position));
    }
    if (const auto contacts = character.find("contacts"); contacts != character.end()) {
      const Json& down = contacts->at("down");
      for (const char* name : {"l_heel", "l_ball", "r_heel", "r_ball"}) {
        pose.contacts.push_back({numbers_of<3>(contacts->at(name)), std::find(down.begin(), down.end(), name) != down.end()});
      }
    }
    frame.characters.push_back(std::move(pose));
  }
  return frame;
}

}  // namespace

ServerError::ServerError(std::string code, const std::string& message, std::optional<std::string> field)
    : std::runtime_error(code + ": " + message), code_(std::move(code)), field_(std::move(field)) {}

FrameDecoder::FrameDecoder() = default;
FrameDecoder::~FrameDecoder() = default;
FrameDecoder::FrameDecoder(FrameDecoder&&) noexcept = default;
FrameDecoder& FrameDecoder::operator=(FrameDecoder&&) noexcept = default;

Frame FrameDecoder::decode(const std::string& message, bool binary, FrameDecoding decoding) {
  if (binary) return decode_binary(message, decoding);
  if (decoding == FrameDecoding::header) {
    EventHeaderReader header;
    Json::sax_parse(message, &header);
    return header.frame;
  }
  return decode_json(Json::parse(message));
}

void FrameDecoder::forget(std::uint32_t stream) { delta_streams_.erase(stream); }

Frame FrameDecoder::decode_binary(const std::string& bytes, FrameDecoding decoding) {
  Frame frame;
  try {
    const BinaryHeader header = read_binary_header(bytes, frame);
    if (decoding == FrameDecoding::header) return frame;
    if (header.version == 1) {
      read_binary_characters(bytes, header, frame);
      return frame;
    }
    auto& stream = delta_streams_[frame.stream];
    if ((header.flags & 4u) != 0) {
      stream = std::make_unique<DeltaStream>(bytes, header, frame);
    } else {
      if (!stream) throw ConnectionError("a delta frame before its stream's keyframe");
      stream->read_delta(bytes, header, frame);
    }
  } catch (...) {
    forget(frame.stream);
    throw;
  }
  return frame;
}

Frame decode_frame(const std::string& message, bool binary, FrameDecoding decoding) {
  return FrameDecoder().decode(message, binary, decoding);
}

namespace {

// Whether a request only reads what the server holds, so that sending it twice is as sending it once.
bool only_reads(std::string_view op) {
  return op != "humanoid.load" && op != "humanoid.unload" && op != "gait.stream" && !op.starts_with("stream.");
}

void back_off(int attempt) { std::this_thread::sleep_for(std::chrono::milliseconds(20 * std::min(attempt, 10))); }

}  // namespace

Client::Client(Endpoint endpoint, int reconnect_attempts)
    : endpoint_(std::move(endpoint)), reconnect_attempts_(reconnect_attempts), connection_(Connection::open(endpoint_)) {}
Client::~Client() = default;
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;

Json Client::call(const std::string& op, Json fields) {
  if (op == "gait.stream") started_streams_ = true;
  for (int attempt = 1;; ++attempt) {
    try {
      if (attempt > 1) reconnect();
      return call_once(op, fields);
    } catch (const ConnectionError&) {
      if (started_streams_ || !only_reads(op) || attempt > reconnect_attempts_) throw;
      back_off(attempt);
    }
  }
}

Json Client::call_once(const std::string& op, Json fields) {
  const std::uint64_t id = next_id_++;
  fields["id"] = id;
  fields["op"] = op;
  connection_->send(fields.dump());
  return read_reply(id);
}

void Client::reconnect() {
  connection_ = Connection::open(endpoint_);
  early_.clear();
  ++reconnects_;
}

Json Client::read_reply(std::uint64_t id) {
  for (;;) {
    auto [binary, bytes] = connection_->receive();
    if (binary) {
      early_.emplace_back(true, std::move(bytes));
      continue;
    }
    Json message = Json::parse(bytes);
    if (message.contains("event")) {
      early_.emplace_back(false, std::move(bytes));
      continue;
    }
    // One request is outstanding at a time: a reply without an id (to a request the server could
    // not read, such as one over its size limit) is its reply too.
    const Json replied = message.value("id", Json());
    if (!replied.is_null() && replied != Json(id)) continue;
    if (message.at("ok").get<bool>()) return std::move(message.at("result"));
    const Json& error = message.at("error");
    throw ServerError(error.at("code").get<std::string>(), error.at("message").get<std::string>(),
                      error.contains("field") ? std::optional(error.at("field").get<std::string>()) : std::nullopt);
  }
}

std::optional<Frame> Client::next_frame(Json* closed, FrameDecoding decoding) {
  for (;;) {
    std::pair<bool, std::string> message;
    if (!early_.empty()) {
      message = std::move(early_.front());
      early_.pop_front();
    } else {
      message = connection_->receive();
    }
    if (message.first) return decoder_.decode(message.second, true, decoding);
    if (decoding == FrameDecoding::header) {
      EventHeaderReader header;
      Json::sax_parse(message.second, &header);
      if (header.stopped && header.event == "frame") return header.frame;
    }
    Json event = Json::parse(message.second);
    const std::string kind = event.value("event", "");
    if (kind == "frame") return decode_json(event);
    if (kind == "stream.closed") {
      if (const auto stream = event.find("stream"); stream != event.end() && stream->is_number_unsigned()) {
        decoder_.forget(static_cast<std::uint32_t>(stream->get<std::uint64_t>()));
      }
      if (closed != nullptr) *closed = std::move(event);
      return std::nullopt;
    }
  }
}

ServerInfo Client::info() {
  const Json result = call("server.info");
  return {result.at("protocol").get<int>(), result.at("version").get<std::string>(), result.at("limits"),
          result.at("humanoids").get<std::vector<std::string>>()};
}

namespace {

HumanoidSummary summary_of(const Json& summary) {
  return {summary.at("name").get<std::string>(), summary.at("joints").get<std::size_t>(), summary.at("height").get<double>(),
          summary.at("identity").get<std::string>()};
}

}  // namespace

std::vector<HumanoidSummary> Client::humanoids() {
  std::vector<HumanoidSummary> list;
  const Json result = call("humanoid.list");
  for (const Json& humanoid : result.at("humanoids")) list.push_back(summary_of(humanoid));
  return list;
}

Json Client::describe(const std::string& humanoid) { return call("humanoid.describe", {{"humanoid", humanoid}}); }

HumanoidSummary Client::load_humanoid(const std::string& name, const std::string& xml, Json fields) {
  fields["name"] = name;
  if (!fields.contains("file")) fields["xml"] = xml;
  return summary_of(call("humanoid.load", std::move(fields)));
}

void Client::unload_humanoid(const std::string& name, const std::optional<std::string>& token) {
  Json fields = {{"humanoid", name}};
  if (token) fields["token"] = *token;
  call("humanoid.unload", std::move(fields));
}

std::map<std::string, Vec3> Client::forward_kinematics(const std::string& humanoid, const std::map<std::string, Quat>& rotations,
                                                       const Vec3& root) {
  Json fields = {{"humanoid", humanoid}, {"root", root}, {"rotations", Json::object()}};
  for (const auto& [joint, rotation] : rotations) fields["rotations"][joint] = rotation;
  std::map<std::string, Vec3> positions;
  const Json result = call("pose.fk", std::move(fields));
  for (const auto& [joint, position] : result.at("positions").items()) {
    positions[joint] = numbers_of<3>(position);
  }
  return positions;
}

IkSolution Client::solve_ik(const std::string& humanoid, const std::string& chain, const Vec3& position, const Json& options) {
  Json fields = options;
  fields["humanoid"] = humanoid;
  fields["chain"] = chain;
  fields["goal"] = {{"kind", "position"}, {"position", position}};
  const Json solution = call("ik.solve", std::move(fields)).at("solution");
  IkSolution result;
  for (const auto& [joint, rotation] : solution.at("rotations").items()) result.rotations[joint] = numbers_of<4>(rotation);
  result.reached = solution.at("reached").get<bool>();
  result.limits_met = solution.at("limits_met").get<bool>();
  result.residual = solution.at("residual").get<double>();
  result.swivel = solution.at("swivel").get<double>();
  if (const auto arcs = solution.find("feasible_arcs"); arcs != solution.end()) {
    for (const Json& arc : *arcs) result.feasible_arcs.push_back(numbers_of<2>(arc));
  }
  return result;
}

Json Client::sample_gait(Json fields) { return call("gait.sample", std::move(fields)); }
Json Client::sample_motion(Json fields) { return call("motion.sample", std::move(fields)); }
std::string Client::export_bvh(Json fields) { return call("export.bvh", std::move(fields)).at("bvh").get<std::string>(); }

Stream::Stream(Endpoint endpoint, Json request, int reconnect_attempts, FrameDecoding decoding, Json humanoids)
    : endpoint_(std::move(endpoint)),
      request_(std::move(request)),
      humanoids_(std::move(humanoids)),
      reconnect_attempts_(reconnect_attempts),
      decoding_(decoding) {
  next_frame_ = request_.value("start_frame", std::uint64_t{0});
  if (request_.contains("frames")) end_frame_ = next_frame_ + request_.at("frames").get<std::uint64_t>();
  start();
}

// (Re)starts the stream at next_frame_ on a new connection.
void Stream::start() {
  client_.emplace(endpoint_);
  if (!humanoids_.empty()) provide_humanoids();
  Json fields = request_;
  fields["start_frame"] = next_frame_;
  if (end_frame_) fields["frames"] = *end_frame_ - next_frame_;
  started_ = client_->call("gait.stream", std::move(fields));
  id_ = started_.at("stream").get<std::uint32_t>();
}

// The stream's own humanoids on this connection's server: loaded where missing, each the one the
// stream began with.
void Stream::provide_humanoids() {
  std::map<std::string, std::string> held;
  for (const HumanoidSummary& humanoid : client_->humanoids()) held[humanoid.name] = humanoid.identity;
  for (const auto& [name, load] : humanoids_.items()) {
    if (!held.contains(name)) {
      Json fields = load;
      fields["name"] = name;
      try {
        held[name] = summary_of(client_->call("humanoid.load", std::move(fields))).identity;
      } catch (const ServerError& error) {
        if (error.field() != "$.name") throw;  // else loaded meanwhile, by another client
        for (const HumanoidSummary& humanoid : client_->humanoids()) held[humanoid.name] = humanoid.identity;
      }
    }
    const auto found = held.find(name);
    if (found == held.end()) throw ConnectionError("the server lost the humanoid \"" + name + "\" as it was loaded");
    const auto [began, first] = identities_.try_emplace(name, found->second);
    if (!first && began->second != found->second) {
      throw ConnectionError("the server's humanoid \"" + name + "\" is not the one the stream began with");
    }
  }
}

std::optional<Frame> Stream::next() {
  for (;;) {
    if (done_ || (end_frame_ && next_frame_ >= *end_frame_)) return std::nullopt;
    try {
      Json closed;
      std::optional<Frame> frame = client_->next_frame(&closed, decoding_);
      if (frame) {
        if (frame->stream != id_ || frame->seq < next_frame_) continue;  // an earlier connection's
        next_frame_ = frame->seq + 1;
        return frame;
      }
      if (closed.value("stream", 0u) != id_) continue;
      if (closed.value("reason", "") == "finished") {
        done_ = true;
        return std::nullopt;
      }
      throw ConnectionError("stream closed: " + closed.value("reason", std::string("?")));  // shutdown, slow_reader
    } catch (const ConnectionError&) {
      for (int attempt = 1;; ++attempt) {
        back_off(attempt);
        try {
          start();
          ++reconnects_;
          break;
        } catch (const ConnectionError&) {
          if (attempt >= reconnect_attempts_) throw;
        }
      }
    }
  }
}

void Stream::update(const Json& gait, std::optional<std::size_t> character) {
  Json fields = {{"stream", id_}, {"gait", gait}};
  if (character) fields["character"] = *character;
  const Json result = client_->call("stream.update", std::move(fields));
  // Kept, so that a restarted stream walks as this one does.
  for (const Json& change : result.at("changes")) {
    Json& walker = request_.at("characters").at(change.at("character").get<std::size_t>());
    walker["changes"].push_back({{"time", change.at("time")}, {"gait", change.at("gait")}});
  }
}

void Stream::stop() {
  client_->call("stream.stop", {{"stream", id_}});
  done_ = true;
}

}  // namespace strider::client
