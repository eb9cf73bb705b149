// gait.stream, stream.update and stream.stop through the service, with a stand-in for the
// connection that keeps the streams; and the JSON and binary frame encodings.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include <catch2/catch.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "strider/client/client.h"
#include "strider/protocol/service.h"
#include "strider/protocol/stream.h"

using namespace strider::protocol;
using json = nlohmann::json;

namespace {

// Keeps streams as a connection would, its clock advanced by hand.
class Host final : public StreamHost {
 public:
  std::size_t stream_count() const override { return streams.size(); }
  std::optional<std::uint32_t> start(std::unique_ptr<WalkStream> stream) override {
    const std::uint32_t id = next_id++;
    next_frame[id] = stream->timing().first_frame;
    streams.emplace(id, std::move(stream));
    return id;
  }
  std::optional<Running> find(std::uint32_t id) override {
    const auto found = streams.find(id);
    if (found == streams.end()) return std::nullopt;
    return Running{found->second.get(), next_frame[id]};
  }
  std::optional<StreamTotals> stop(std::uint32_t id) override {
    if (streams.erase(id) == 0) return std::nullopt;
    return StreamTotals{next_frame[id], 0, next_frame[id]};
  }

  // The stream's frame `frame`, as the connection would send it.
  std::string frame(std::uint32_t id, std::uint64_t frame) {
    std::string out;
    streams.at(id)->write_frame(id, frame, out);
    return out;
  }

  std::map<std::uint32_t, std::unique_ptr<WalkStream>> streams;
  std::map<std::uint32_t, std::uint64_t> next_frame;
  std::uint32_t next_id = 7;
};

json call(Service& service, Host& host, const json& request) {
  const Answer answer = service.answer(request.dump(), &host);
  INFO(answer.reply);
  return json::parse(answer.reply);
}

json result_of(Service& service, Host& host, const json& request) {
  const json reply = call(service, host, request);
  INFO(reply.dump());
  REQUIRE(reply.at("ok") == true);
  return reply.at("result");
}

json error_of(Service& service, Host& host, const json& request) {
  const json reply = call(service, host, request);
  INFO(reply.dump());
  REQUIRE(reply.at("ok") == false);
  return reply.at("error");
}

json stream_request(json characters = json::array({{{"humanoid", "Little"}}})) {
  return {{"id", 1}, {"op", "gait.stream"}, {"fps", 60}, {"characters", std::move(characters)}};
}

template <class T>
T read_at(const std::string& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof value);
  return value;
}

// A binary frame's rotation at `offset`, as PROTOCOL.md says to decode it.
glm::dquat decode_rotation(const std::string& bytes, std::size_t offset) {
  std::uint64_t bits = 0;
  for (int i = 0; i < 6; ++i) bits |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  const int largest = static_cast<int>(bits & 3u);
  double c[4] = {};
  double sum = 0.0;
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double unit = static_cast<double>((bits >> shift) & 0x7fffu) / 32767.0 * 2.0 - 1.0;
    c[i] = unit * std::sqrt(0.5);
    sum += c[i] * c[i];
    shift += 15;
  }
  c[largest] = std::sqrt(std::max(0.0, 1.0 - sum));
  return {c[0], c[1], c[2], c[3]};
}

json without_stream(const std::string& frame) {
  json parsed = json::parse(frame);
  parsed.erase("stream");
  return parsed;
}

}  // namespace

TEST_CASE("gait.stream starts a stream whose frames are the walk's poses at frame / fps", "[protocol][stream]") {
  Service service;
  Host host;
  const json started = result_of(service, host, stream_request());
  CHECK(started.at("stream") == 7);
  CHECK(started.at("start_frame") == 0);
  CHECK(started.at("encoding") == "json");
  CHECK(started.at("humanoids").at("Little").at("joints").size() == 25);
  REQUIRE(started.at("characters").size() == 1);

  const json sampled = result_of(service, host,
                                 {{"op", "gait.sample"}, {"humanoid", "Little"}, {"from", 0.5}, {"to", 0.5}, {"fps", 60}});
  const json frame = json::parse(host.frame(7, 30));
  CHECK(frame.at("event") == "frame");
  CHECK(frame.at("stream") == 7);
  CHECK(frame.at("seq") == 30);
  CHECK(frame.at("time").get<double>() == Approx(0.5));
  const json& expected = sampled.at("frames")[0];
  const json& character = frame.at("characters")[0];
  for (int axis = 0; axis < 3; ++axis) {
    CHECK(character.at("root")[axis].get<double>() == Approx(expected.at("root")[axis].get<double>()).margin(1e-6));
  }
  REQUIRE(character.at("rotations").size() == 25);
  for (std::size_t joint = 0; joint < 25; ++joint) {
    for (int i = 0; i < 4; ++i) {
      CHECK(character.at("rotations")[joint][i].get<double>() ==
            Approx(expected.at("rotations")[joint][i].get<double>()).margin(1e-6));
    }
  }
}

TEST_CASE("a stream started at frame N sends the same frames as one running from 0", "[protocol][stream]") {
  Service service;
  Host host;
  const json characters = json::array({{{"humanoid", "Little"}, {"path", {{0, 0}, {0, 5}, {4, 9}}}},
                                       {{"humanoid", "Little"}, {"gait", {{"velocity", 4}}}, {"from_standing", true}}});
  result_of(service, host, stream_request(characters));
  json resumed = stream_request(characters);
  resumed["start_frame"] = 90;
  resumed["encoding"] = "binary";
  json unbroken = stream_request(characters);
  unbroken["encoding"] = "binary";
  result_of(service, host, resumed);
  result_of(service, host, unbroken);
  for (std::uint64_t frame : {90u, 91u, 150u}) {
    const std::string a = host.frame(8, frame);
    const std::string b = host.frame(9, frame);
    CHECK(a.substr(12) == b.substr(12));  // all but the magic, version, flags and stream id
  }
  // And frames may be taken in any order.
  const std::string later = host.frame(9, 150);
  host.frame(9, 3);
  CHECK(host.frame(9, 150) == later);
}

TEST_CASE("binary frames carry the JSON frame's values, rotations within their quantisation", "[protocol][stream]") {
  Service service;
  Host host;
  json request = stream_request(json::array({{{"humanoid", "Little"}}, {{"humanoid", "Little"}, {"path", {{3, 0}, {3, 1}}}}}));
  request["positions"] = true;
  result_of(service, host, request);
  request["encoding"] = "binary";
  result_of(service, host, request);
  const json text = json::parse(host.frame(7, 41));
  const std::string binary = host.frame(8, 41);

  REQUIRE(binary.size() == 32 + 2 * (2 + 12 + 25 * 6 + 25 * 12 + 4 * 12 + 1));
  CHECK(binary.substr(0, 4) == "STRF");
  CHECK(read_at<std::uint16_t>(binary, 4) == 1);
  CHECK(read_at<std::uint16_t>(binary, 6) == 3);  // positions and contacts
  CHECK(read_at<std::uint32_t>(binary, 8) == 8);
  CHECK(read_at<std::uint32_t>(binary, 12) == 2);
  CHECK(read_at<std::uint64_t>(binary, 16) == 41);
  CHECK(read_at<double>(binary, 24) == Approx(41.0 / 60.0));
  std::size_t at = 32;
  for (const json& character : text.at("characters")) {
    REQUIRE(read_at<std::uint16_t>(binary, at) == 25);
    at += 2;
    for (int axis = 0; axis < 3; ++axis, at += 4) {
      CHECK(read_at<float>(binary, at) == Approx(character.at("root")[axis].get<double>()).margin(1e-5));
    }
    for (std::size_t joint = 0; joint < 25; ++joint, at += 6) {
      const json& r = character.at("rotations")[joint];
      const glm::dquat expected(r[0].get<double>(), r[1].get<double>(), r[2].get<double>(), r[3].get<double>());
      const glm::dquat decoded = decode_rotation(binary, at);
      CHECK(std::abs(glm::dot(expected, decoded)) == Approx(1.0).margin(1e-8));  // within about 1e-4 rad
    }
    for (std::size_t joint = 0; joint < 25; ++joint) {
      for (int axis = 0; axis < 3; ++axis, at += 4) {
        CHECK(read_at<float>(binary, at) == Approx(character.at("positions")[joint][axis].get<double>()).margin(1e-5));
      }
    }
    const json& contacts = character.at("contacts");
    std::uint8_t down = 0;
    int bit = 0;
    for (const char* point : {"l_heel", "l_ball", "r_heel", "r_ball"}) {
      for (int axis = 0; axis < 3; ++axis, at += 4) {
        CHECK(read_at<float>(binary, at) == Approx(contacts.at(point)[axis].get<double>()).margin(1e-5));
      }
      const json& named = contacts.at("down");
      if (std::find(named.begin(), named.end(), point) != named.end()) down = static_cast<std::uint8_t>(down | (1u << bit));
      ++bit;
    }
    CHECK(read_at<std::uint8_t>(binary, at) == down);
    at += 1;
  }
  CHECK(at == binary.size());
}

TEST_CASE("stream.update changes the gait from the next frame on, without a jump", "[protocol][stream]") {
  Service service;
  Host host;
  json request = stream_request();
  request["fps"] = 100;
  const double old_velocity = result_of(service, host, request).at("characters")[0].at("gait").at("velocity").get<double>();
  host.next_frame[7] = 150;
  const json updated = result_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"gait", {{"velocity", 7.5}}}});
  CHECK(updated.at("next_frame") == 150);
  REQUIRE(updated.at("changes").size() == 1);
  const double change_time = updated.at("changes")[0].at("time").get<double>();
  CHECK(change_time == Approx(1.5));

  const auto root_z = [&](std::uint64_t frame) {
    return json::parse(host.frame(7, frame)).at("characters")[0].at("root")[2].get<double>();
  };
  const double old_speed = (root_z(140) - root_z(100)) / 0.4;
  double fastest_step = 0.0;
  for (std::uint64_t frame = 140; frame < 400; ++frame) fastest_step = std::max(fastest_step, root_z(frame + 1) - root_z(frame));
  CHECK(fastest_step < 1.5 * 7.5 / 100.0);  // no frame jumps further than the faster walk's stride allows
  const double new_speed = (root_z(600) - root_z(400)) / 2.0;
  CHECK(old_speed == Approx(old_velocity).epsilon(0.05));
  CHECK(new_speed == Approx(7.5).epsilon(0.05));

  // A stream started with the change replays the updated one.
  json replay = stream_request(json::array({{{"humanoid", "Little"}, {"changes", {{{"time", change_time}, {"gait", {{"velocity", 7.5}}}}}}}}));
  replay["fps"] = 100;
  const json replayed = result_of(service, host, replay);
  for (std::uint64_t frame : {100u, 170u, 300u}) {
    CHECK(without_stream(host.frame(replayed.at("stream").get<std::uint32_t>(), frame)) == without_stream(host.frame(7, frame)));
  }
}

// Runs the pieces on two threads, the odd ones on a second, as a transport's pool might.
class TwoThreads final : public Workers {
 public:
  void run(std::size_t count, const std::function<void(std::size_t)>& piece) override {
    std::thread odd([&] {
      for (std::size_t k = 1; k < count; k += 2) piece(k);
    });
    for (std::size_t k = 0; k < count; k += 2) piece(k);
    odd.join();
    pieces += count;
  }
  std::size_t pieces = 0;
};

json crowd_of_own_walks(int characters) {
  json crowd = json::array();
  for (int c = 0; c < characters; ++c) {
    crowd.push_back({{"humanoid", "Little"}, {"start", {3 * c, 0}}, {"gait", {{"velocity", 4.0 + 0.01 * (c % 50)}}}});
  }
  return crowd;
}

TEST_CASE("frames made ahead on two threads are the frames made when written", "[protocol][stream]") {
  Service service;
  Host host;
  TwoThreads workers;
  for (const char* encoding : {"json", "binary", "delta"}) {
    INFO(encoding);
    json request = stream_request(crowd_of_own_walks(100));  // 50 walks, in pieces
    request["encoding"] = encoding;
    const auto written = result_of(service, host, request).at("stream").get<std::uint32_t>();
    const auto ahead = result_of(service, host, request).at("stream").get<std::uint32_t>();
    const auto frame_of = [&](std::uint32_t id, std::uint64_t frame) {
      std::string out;
      host.streams.at(id)->write_frame(written, frame, out);  // both under one id: the same bytes
      return out;
    };
    for (std::uint64_t frame : {0u, 1u, 2u, 5u, 6u, 90u}) {
      host.streams.at(ahead)->write_ahead(written, frame, workers);
      CHECK(frame_of(ahead, frame) == frame_of(written, frame));
    }
  }
  CHECK(workers.pieces > 0);
}

TEST_CASE("a frame made ahead is forgotten when the characters change or another frame is written", "[protocol][stream]") {
  Service service;
  Host host;
  TwoThreads workers;
  // Made ahead for frame 91, then the first character's gait changed: the third, which shared its
  // walk, now has a walk of its own, sampled for frame 91 as in the stream not made ahead.
  for (const char* encoding : {"json", "binary", "delta"}) {
    INFO(encoding);
    json request = stream_request(json::array({{{"humanoid", "Little"}}, {{"humanoid", "Little"}, {"gait", {{"velocity", 5.0}}}},
                                               {{"humanoid", "Little"}, {"start", {3, 0}}}}));
    request["encoding"] = encoding;
    const auto written = result_of(service, host, request).at("stream").get<std::uint32_t>();
    const auto ahead = result_of(service, host, request).at("stream").get<std::uint32_t>();
    std::string out;
    for (const std::uint32_t id : {written, ahead}) host.streams.at(id)->write_frame(written, 90, out);
    host.streams.at(ahead)->write_ahead(written, 91, workers);
    for (const std::uint32_t id : {written, ahead}) {
      host.next_frame[id] = 91;
      result_of(service, host, {{"op", "stream.update"}, {"stream", id}, {"character", 0}, {"gait", {{"velocity", 8.0}}}});
    }
    std::string from_written;
    host.streams.at(written)->write_frame(written, 91, from_written);
    host.streams.at(ahead)->write_frame(written, 91, out);
    CHECK(out == from_written);
  }
  // Delta frames: frame 11 made ahead but frame 12 written instead. Frame 12 is a keyframe, and
  // the frames sent decode as the binary frames do.
  json request = stream_request(crowd_of_own_walks(3));
  request["encoding"] = "delta";
  const auto delta = result_of(service, host, request).at("stream").get<std::uint32_t>();
  request["encoding"] = "binary";
  const auto binary = result_of(service, host, request).at("stream").get<std::uint32_t>();
  strider::client::FrameDecoder decoder;
  for (std::uint64_t frame = 0; frame < 14; ++frame) {
    if (frame == 11) {
      host.streams.at(delta)->write_ahead(delta, frame, workers);
      continue;
    }
    const std::string sent = host.frame(delta, frame);
    CHECK(((read_at<std::uint16_t>(sent, 6) & 4u) != 0) == (frame == 0 || frame == 12));
    const strider::client::Frame decoded = decoder.decode(sent, true);
    const strider::client::Frame expected = strider::client::decode_frame(host.frame(binary, frame), true);
    REQUIRE(decoded.characters.size() == expected.characters.size());
    for (std::size_t c = 0; c < expected.characters.size(); ++c) {
      CHECK(decoded.characters[c].rotations == expected.characters[c].rotations);
    }
  }
}

// memory_bytes counts each character's own walk (its curves, and the walks of its gait changes),
// its walk spec, poses and encoded rotations, and two frames (one made ahead); not the shared skeletons.
TEST_CASE("a stream's memory is about one walk's per character, and grows with its gait changes", "[protocol][stream][memory]") {
  Service service;
  Host host;
  result_of(service, host, stream_request());
  const std::size_t one = host.streams.at(7)->memory_bytes();
  CHECK(one > 1000);
  constexpr int count = 8;
  json distinct = json::array();
  for (int i = 0; i < count; ++i) distinct.push_back({{"humanoid", "Little"}, {"gait", {{"step_frequency", 90 + 5 * i}}}});
  result_of(service, host, stream_request(distinct));
  const double ratio = static_cast<double>(host.streams.at(8)->memory_bytes()) / static_cast<double>(one);
  CHECK(ratio > 0.8 * count);
  CHECK(ratio < 1.2 * count);

  // Characters of one walk share it: they hold little more than their poses each.
  json same = json::array();
  for (int i = 0; i < count; ++i) same.push_back({{"humanoid", "Little"}, {"start", {2.0 * i, 0.0}}});
  result_of(service, host, stream_request(same));
  CHECK(static_cast<double>(host.streams.at(9)->memory_bytes()) / static_cast<double>(one) < 0.6 * count);

  for (int i = 0; i < 4; ++i) {
    host.next_frame[7] = 120 * (i + 1);
    result_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"gait", {{"step_frequency", 120 - 5 * i}}}});
  }
  // Each change adds a walk; the character's poses and frames (about half a walk) stay one.
  const double changed = static_cast<double>(host.streams.at(7)->memory_bytes()) / static_cast<double>(one);
  CHECK(changed > 3.2);
  CHECK(changed < 6.5);
}

TEST_CASE("a stream updated max_gait_changes times sends the frames of a stream started with those changes", "[protocol][stream]") {
  Service service;
  Host host;
  result_of(service, host, stream_request());
  constexpr int updates = 256;  // Limits::max_gait_changes
  json changes = json::array();
  for (int i = 0; i < updates; ++i) {
    host.next_frame[7] = 20 * static_cast<std::uint64_t>(i);  // a third of a second on: most changes wait for the one before
    const json gait = {{"step_frequency", i % 3 == 0 ? 125 : 95 + i % 7}};
    const json updated = result_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"gait", gait}});
    changes.push_back({{"time", updated.at("changes")[0].at("time")}, {"gait", gait}});
  }
  CHECK(error_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"gait", json::object()}}).at("code") == "limit_exceeded");

  // A client resuming elsewhere gives gait.stream the same changes and gets the same frames.
  const std::uint32_t replay =
      result_of(service, host, stream_request(json::array({{{"humanoid", "Little"}, {"changes", changes}}}))).at("stream");
  const double last_change = changes.back().at("time").get<double>();
  int differing = 0;
  int compared = 0;
  for (std::uint64_t frame = 0; frame < static_cast<std::uint64_t>((last_change + 3.0) * 60.0); frame += 7, ++compared) {
    if (without_stream(host.frame(replay, frame)) != without_stream(host.frame(7, frame))) ++differing;
  }
  CHECK(compared > 1000);
  CHECK(differing == 0);
}

TEST_CASE("stream.update and stream.stop name a running stream; a failed update changes nothing", "[protocol][stream]") {
  Service service;
  Host host;
  result_of(service, host, stream_request());
  const std::string before = host.frame(7, 300);
  const json unknown = error_of(service, host, {{"op", "stream.update"}, {"stream", 99}, {"gait", json::object()}});
  CHECK(unknown.at("code") == "not_found");
  CHECK(unknown.at("field") == "$.stream");
  const json refused = error_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"gait", {{"velocity", -1}}}});
  CHECK(refused.at("code") == "bad_request");
  CHECK(refused.at("field") == "$.gait");
  CHECK(error_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"character", 1}, {"gait", json::object()}})
            .at("field") == "$.character");
  CHECK(host.frame(7, 300) == before);

  // A number past 32 bits is no stream, not the stream it would be cut to.
  const json wrapped = error_of(service, host, {{"op", "stream.stop"}, {"stream", 7 + 4294967296.0}});
  CHECK(wrapped.at("code") == "not_found");
  CHECK(wrapped.at("field") == "$.stream");
  CHECK(error_of(service, host, {{"op", "stream.update"}, {"stream", 7 + 4294967296.0}, {"gait", json::object()}})
            .at("code") == "not_found");
  CHECK(host.streams.size() == 1);

  host.next_frame[7] = 12;
  const json stopped = result_of(service, host, {{"op", "stream.stop"}, {"stream", 7}});
  CHECK(stopped.at("stream") == 7);
  CHECK(stopped.at("next_frame") == 12);
  CHECK(host.streams.empty());
  const json stopped_twice = error_of(service, host, {{"op", "stream.stop"}, {"stream", 7}});
  CHECK(stopped_twice.at("code") == "not_found");
  CHECK(stopped_twice.at("field") == "$.stream");
}

TEST_CASE("gait.stream refuses bad characters, rates and encodings, and streams without a connection", "[protocol][stream]") {
  Limits limits;
  limits.max_characters_per_stream = 2;
  limits.max_streams_per_connection = 1;
  Service service(ServiceOptions{limits, std::nullopt, std::nullopt});
  Host host;
  const auto refused = [&](json request) { return error_of(service, host, request); };

  const json nobody = refused(stream_request(json::array({{{"humanoid", "Nobody"}}})));
  CHECK(nobody.at("code") == "not_found");
  CHECK(nobody.at("field") == "$.characters[0].humanoid");
  CHECK(refused(stream_request(json::array())).at("field") == "$.characters");
  CHECK(refused(stream_request(json::array({{{"humanoid", "Little"}, {"legs", 3}}}))).at("field") == "$.characters[0].legs");
  CHECK(refused(stream_request(json::array({{{"humanoid", "Little"}, {"path", {{0, 0}}}}}))).at("field") ==
        "$.characters[0].path");
  CHECK(refused(stream_request(json::array({{{"humanoid", "Little"}}, {{"humanoid", "Little"}}, {{"humanoid", "Little"}}})))
            .at("code") == "limit_exceeded");
  json request = stream_request();
  request["fps"] = 1000;
  CHECK(refused(request).at("code") == "limit_exceeded");
  // Rates whose frame times would leave the stream clock's range: below a frame every 100 s.
  for (double slow : {0.0099, 1e-12, 5e-324}) {
    request["fps"] = slow;
    const json too_slow = refused(request);
    CHECK(too_slow.at("code") == "bad_request");
    CHECK(too_slow.at("field") == "$.fps");
  }
  CHECK(host.streams.empty());
  request["fps"] = 0.01;
  CHECK(result_of(service, host, request).at("fps") == 0.01);
  host.streams.clear();
  request["fps"] = 60;
  request["encoding"] = "xml";
  CHECK(refused(request).at("field") == "$.encoding");
  request["encoding"] = "binary";
  request["start_frame"] = 1.5;
  CHECK(refused(request).at("field") == "$.start_frame");
  request.erase("start_frame");
  request["frames"] = 0;
  CHECK(refused(request).at("field") == "$.frames");
  CHECK(host.streams.empty());

  request.erase("frames");
  result_of(service, host, request);
  CHECK(refused(request).at("code") == "limit_exceeded");  // one stream per connection here
  const json without_connection = json::parse(service.handle(stream_request().dump()));
  CHECK(without_connection.at("error").at("code") == "bad_request");
}

TEST_CASE("a character's start and heading place its walk on the ground", "[protocol][stream]") {
  Service service;
  Host host;
  json request = stream_request(json::array({{{"humanoid", "Little"}},
                                             {{"humanoid", "Little"}, {"start", {5, -2}}, {"heading", std::acos(-1.0) / 2}}}));
  request["positions"] = true;
  result_of(service, host, request);
  for (std::uint64_t frame : {0u, 45u}) {
    const json characters = json::parse(host.frame(7, frame)).at("characters");
    const json& here = characters[0].at("positions");
    const json& there = characters[1].at("positions");
    for (std::size_t j = 0; j < here.size(); ++j) {
      CHECK(there[j][0].get<double>() == Approx(here[j][2].get<double>() + 5).margin(2e-6));
      CHECK(there[j][1].get<double>() == Approx(here[j][1].get<double>()).margin(2e-6));
      CHECK(there[j][2].get<double>() == Approx(-here[j][0].get<double>() - 2).margin(2e-6));
    }
  }
  // Both walk the same walk, changed alike.
  const json updated = result_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"gait", {{"velocity", 4}}}});
  CHECK(updated.at("changes").size() == 2);
  host.next_frame[7] = 200;
  const json later = json::parse(host.frame(7, 200)).at("characters");
  CHECK(later[1].at("positions")[0][0].get<double>() == Approx(later[0].at("positions")[0][2].get<double>() + 5).margin(2e-6));
  CHECK(error_of(service, host, stream_request(json::array({{{"humanoid", "Little"}, {"start", {1}}}}))).at("field") ==
        "$.characters[0].start");
}

namespace {

std::string cmu_walk_bvh() {
  std::ifstream file(std::string(STRIDER_TEST_DATA_DIR) + "/cmu_07_04_walk.bvh", std::ios::binary);
  REQUIRE(file);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_CASE("a stream plays a clip looped, on its own humanoid or retargeted, beside a walking character", "[protocol][stream][clip]") {
  Service service;
  Host host;
  result_of(service, host, {{"op", "humanoid.load"}, {"name", "CMU"}, {"bvh", cmu_walk_bvh()}, {"first_frame", 1}});
  json request = stream_request(json::array({{{"humanoid", "CMU"}, {"clip", "CMU"}},
                                             {{"humanoid", "Little"}, {"clip", "CMU"}, {"start", {2.0, 0.0}}},
                                             {{"humanoid", "Little"}}}));
  request["positions"] = true;
  const json started = result_of(service, host, request);
  CHECK(started.at("characters")[0].at("clip").at("humanoid") == "CMU");
  CHECK(started.at("characters")[1].at("clip").at("humanoid") == "CMU");
  CHECK(started.at("characters")[2].contains("gait"));
  CHECK(started.at("humanoids").at("CMU").at("joints").size() == 31);

  // The CMU character's frames are motion.sample's of its clip; past the clip's end it goes on.
  const json sampled = result_of(service, host, {{"op", "motion.sample"}, {"humanoid", "CMU"}, {"clip", "CMU"}, {"fps", 60},
                                                 {"from", 0.0}, {"to", 1.0}})
                           .at("frames");
  for (std::uint64_t frame : {0u, 30u, 60u}) {
    const json event = json::parse(host.frame(7, frame));
    const json& clip_character = event.at("characters")[0];
    const json& rotations = clip_character.at("rotations");
    REQUIRE(rotations.size() == sampled[frame].at("rotations").size());
    for (std::size_t j = 0; j < rotations.size(); ++j) {
      for (std::size_t k = 0; k < 4; ++k) {
        CHECK(rotations[j][k].get<double>() == Approx(sampled[frame].at("rotations")[j][k].get<double>()).margin(1e-6));
      }
    }
    CHECK(clip_character.at("contacts").at("down").empty());  // a capture does not say which points bear weight
  }
  const double duration = started.at("characters")[0].at("clip").at("duration").get<double>();
  const auto root_z = [&](std::uint64_t frame) { return json::parse(host.frame(7, frame)).at("characters")[0].at("root")[2].get<double>(); };
  const auto end_frame = static_cast<std::uint64_t>(std::ceil(duration * 60));
  CHECK(root_z(end_frame + 60) > root_z(end_frame));  // looped on forward

  // A clip has no gait to change: an update of all changes the walkers only; of the clip, refused.
  const json update = result_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"gait", {{"step_frequency", 100}}}});
  CHECK(update.at("changes").size() == 1);
  CHECK(update.at("changes")[0].at("character") == 2);
  CHECK(error_of(service, host, {{"op", "stream.update"}, {"stream", 7}, {"character", 0}, {"gait", json::object()}})
            .at("field") == "$.character");

  CHECK(error_of(service, host, stream_request(json::array({{{"humanoid", "Little"}, {"clip", "CMU"}, {"gait", json::object()}}})))
            .at("field") == "$.characters[0].gait");
  CHECK(error_of(service, host, stream_request(json::array({{{"humanoid", "Little"}, {"clip", "Little"}}}))).at("field") ==
        "$.characters[0].clip");
}

// Delta frames, decoded by the client library's FrameDecoder as a client would.
namespace {

using strider::client::FrameDecoder;

json delta_crowd_request(const char* encoding) {
  json characters = json::array();
  for (int i = 0; i < 4; ++i) {
    const double x = 3.0 * i;
    characters.push_back({{"humanoid", "Little"}, {"gait", {{"velocity", 4.0 + 0.5 * i}}}, {"path", {{x, 0}, {x, 10}, {x + 5, 15}}}});
  }
  characters.push_back({{"humanoid", "Little"}, {"start", {-4, 2}}, {"heading", 0.5}});
  characters.push_back({{"humanoid", "Little"}, {"start", {-8, 2}}, {"heading", -0.5}});  // the same walk
  json request = stream_request(std::move(characters));
  request["encoding"] = encoding;
  if (std::string(encoding) == "delta") request["keyframe_interval"] = 25;
  return request;
}

bool is_keyframe(const std::string& frame) { return (read_at<std::uint16_t>(frame, 6) & 4u) != 0; }

}  // namespace

TEST_CASE("delta frames decode to the binary frames' rotations exactly and their roots within 2^-17 model units", "[protocol][stream][delta]") {
  Service service;
  Host host;
  const json started = result_of(service, host, delta_crowd_request("delta"));
  CHECK(started.at("encoding") == "delta");
  CHECK(started.at("keyframe_interval") == 25);
  result_of(service, host, delta_crowd_request("binary"));
  FrameDecoder delta_decoder;
  FrameDecoder binary_decoder;
  for (std::uint64_t n = 0; n < 400; ++n) {
    if (n == 130) {
      for (std::uint32_t id : {7u, 8u}) {
        host.next_frame[id] = n;
        result_of(service, host, {{"op", "stream.update"}, {"stream", id}, {"character", 2}, {"gait", {{"velocity", 7.0}}}});
      }
    }
    const std::string bytes = host.frame(7, n);
    CHECK(is_keyframe(bytes) == (n < 130 ? n % 25 == 0 : (n - 130) % 25 == 0));  // the update makes one
    const auto delta = delta_decoder.decode(bytes, true);
    const auto binary = binary_decoder.decode(host.frame(8, n), true);
    CHECK(delta.seq == n);
    REQUIRE(delta.characters.size() == binary.characters.size());
    for (std::size_t c = 0; c < delta.characters.size(); ++c) {
      const auto& got = delta.characters[c];
      const auto& expected = binary.characters[c];
      CHECK(got.rotations == expected.rotations);
      for (std::size_t axis = 0; axis < 3; ++axis) {
        // The binary root is a float: within 2^-24 of its size, beside the delta's 2^-17.
        const double margin = std::ldexp(1.0, -17) + std::ldexp(std::abs(expected.root[axis]), -24);
        CHECK(got.root[axis] == Approx(expected.root[axis]).margin(margin));
      }
    }
  }
}

TEST_CASE("a delta frame is against the frame written before it, whatever its number; a decoder without that frame refuses it", "[protocol][stream][delta]") {
  Service service;
  Host host;
  result_of(service, host, delta_crowd_request("delta"));
  WalkStream& stream = *host.streams.at(7);
  result_of(service, host, delta_crowd_request("binary"));
  FrameDecoder decoder;
  FrameDecoder binary_decoder;
  std::string frame;
  const auto send = [&](std::uint64_t n) {
    stream.write_frame(7, n, frame);
    return is_keyframe(frame);
  };
  CHECK(send(0));
  CHECK_FALSE(send(1));
  CHECK_THROWS_AS(decoder.decode(frame, true), strider::client::ConnectionError);  // without frame 0
  for (std::uint64_t n = 2; n < 25; ++n) CHECK_FALSE(send(n));
  CHECK(send(25));  // the 25th frame written after the keyframe
  decoder.decode(frame, true);
  for (const std::uint64_t n : {26u, 31u, 32u, 40u}) {  // frames skipped between
    CHECK_FALSE(send(n));
    CHECK(read_at<std::uint64_t>(frame, 32) == (n == 26 ? 25 : n == 31 ? 26 : n == 32 ? 31 : 32));
    const auto decoded = decoder.decode(frame, true);
    const auto expected = binary_decoder.decode(host.frame(8, n), true);
    CHECK(decoded.seq == n);
    for (std::size_t c = 0; c < decoded.characters.size(); ++c) {
      CHECK(decoded.characters[c].rotations == expected.characters[c].rotations);
    }
  }
  CHECK_FALSE(send(41));
  CHECK_FALSE(send(42));
  CHECK_THROWS_AS(decoder.decode(frame, true), strider::client::ConnectionError);  // without frame 41
}

TEST_CASE("delta frames of a crowd on its own walks take under 64 bytes a character, keyframes included", "[protocol][stream][delta]") {
  Service service;
  Host host;
  json characters = json::array();
  for (int i = 0; i < 20; ++i) {
    const double x = 2.0 * i;
    characters.push_back({{"humanoid", "Little"},
                          {"gait", {{"velocity", 3.0 + 0.2 * i}}},
                          {"path", {{x, 0}, {x + 0.5 * i, 20}, {x - 10, 40}}}});
  }
  json request = stream_request(characters);
  request["encoding"] = "delta";
  result_of(service, host, request);
  request["encoding"] = "binary";
  result_of(service, host, request);
  std::size_t delta_bytes = 0;
  std::size_t binary_bytes = 0;
  for (std::uint64_t n = 0; n < 600; ++n) {
    delta_bytes += host.frame(7, n).size();
    binary_bytes += host.frame(8, n).size();
  }
  const double per_character_frame = static_cast<double>(delta_bytes) / (600.0 * 20.0);
  CHECK(binary_bytes == 600 * (32 + 20 * 164));
  CAPTURE(per_character_frame);
  CHECK(per_character_frame < 64.0);
  CHECK(per_character_frame > 20.0);  // a walk's joints move: it is a coding, not a copy
}

TEST_CASE("gait.stream refuses delta frames with positions, and keyframe intervals out of range or without delta frames", "[protocol][stream][delta]") {
  Service service;
  Host host;
  json request = stream_request();
  request["encoding"] = "delta";
  request["positions"] = true;
  CHECK(error_of(service, host, request).at("field") == "$.positions");
  request.erase("positions");
  for (const json& interval : {json(0), json(3601), json(2.5), json("60")}) {
    request["keyframe_interval"] = interval;
    CHECK(error_of(service, host, request).at("field") == "$.keyframe_interval");
  }
  request["keyframe_interval"] = 3600;
  CHECK(result_of(service, host, request).at("keyframe_interval") == 3600);
  request["encoding"] = "binary";
  CHECK(error_of(service, host, request).at("field") == "$.keyframe_interval");
  CHECK(host.streams.size() == 1);
}

// The Little at 10^5 times its size, a frame a second along a curving path: its root moves by more
// than 2^31 steps of 2^-16 units off its prediction.
TEST_CASE("a delta frame sends a root whole when it moves too far off its prediction, and it decodes", "[protocol][stream][delta]") {
  Service service;
  Host host;
  std::ifstream file(std::string(STRIDER_MODELS_DIR) + "/little.xml");
  const std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  result_of(service, host, {{"op", "humanoid.load"}, {"name", "Giant"}, {"xml", xml}, {"frame", {{"scale", 1e5}}}});
  json request = stream_request(json::array({{{"humanoid", "Giant"}, {"path", {{0, 0}, {0, 4e6}, {3e6, 6e6}}}}}));
  request["fps"] = 1;
  request["encoding"] = "delta";
  result_of(service, host, request);
  request["encoding"] = "binary";
  result_of(service, host, request);
  FrameDecoder delta_decoder;
  FrameDecoder binary_decoder;
  int roots_whole = 0;
  for (std::uint64_t n = 0; n < 12; ++n) {
    const std::string bytes = host.frame(7, n);
    if (!is_keyframe(bytes) && (bytes[32] & 1) != 0) ++roots_whole;
    const auto delta = delta_decoder.decode(bytes, true);
    const auto binary = binary_decoder.decode(host.frame(8, n), true);
    CHECK(delta.characters[0].rotations == binary.characters[0].rotations);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const double expected = binary.characters[0].root[axis];
      CHECK(delta.characters[0].root[axis] == Approx(expected).margin(std::ldexp(1.0, -17) + std::ldexp(std::abs(expected), -24)));
    }
  }
  CHECK(roots_whole > 0);
}
