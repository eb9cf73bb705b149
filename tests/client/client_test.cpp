// strider::client against the real striderd: typed calls over both transports, typed errors,
// frames in both encodings, and a stream that outlives a server restart.
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "../daemon.h"
#include "strider/client/client.h"

using namespace strider::client;
using strider::testing::Daemon;
using strider::testing::free_port;

namespace {

Endpoint tcp_of(const Daemon& daemon) { return {"127.0.0.1", daemon.tcp_port(), Transport::tcp}; }
Endpoint ws_of(const Daemon& daemon) { return {"127.0.0.1", daemon.http_port(), Transport::websocket}; }

Json walkers(int count) {
  Json characters = Json::array();
  for (int c = 0; c < count; ++c) characters.push_back({{"humanoid", "Little"}, {"start", {3.0 * c, 0}}});
  return characters;
}

}  // namespace

TEST_CASE("the client's typed calls answer over TCP and WebSocket", "[client]") {
  Daemon daemon;
  for (const Endpoint& endpoint : {tcp_of(daemon), ws_of(daemon)}) {
    Client client(endpoint);
    const ServerInfo info = client.info();
    CHECK(info.protocol == 1);
    CHECK(info.humanoids == std::vector<std::string>{"Little"});
    CHECK(info.limits.at("max_fps") == 240);
    const auto humanoids = client.humanoids();
    REQUIRE(humanoids.size() == 1);
    CHECK(humanoids[0].joints == 25);
    CHECK(humanoids[0].height == Approx(7.3858).margin(1e-4));
    CHECK(client.describe("Little").at("joints").size() == 25);

    const auto rest = client.forward_kinematics("Little");
    const auto moved = client.forward_kinematics("Little", {}, {1.0, 0.0, 0.0});
    CHECK(moved.at("l_wrist")[0] == Approx(rest.at("l_wrist")[0] + 1.0));

    const IkSolution solution = client.solve_ik("Little", "left_arm", {1.1, 5.8, 1.4});
    CHECK(solution.reached);
    CHECK(solution.residual < 1e-9);
    CHECK(solution.rotations.size() == 3);
    // The solved rotations put the wrist on the goal.
    const auto solved = client.forward_kinematics("Little", solution.rotations);
    CHECK(solved.at("l_wrist")[0] == Approx(1.1).margin(1e-6));
    CHECK(solved.at("l_wrist")[1] == Approx(5.8).margin(1e-6));
    CHECK(solved.at("l_wrist")[2] == Approx(1.4).margin(1e-6));

    CHECK(client.export_bvh({{"humanoid", "Little"}, {"to", 0.1}, {"fps", 10}}).rfind("HIERARCHY", 0) == 0);
    CHECK(client.sample_gait({{"humanoid", "Little"}, {"to", 0.1}, {"fps", 10}}).at("frames").size() == 2);
  }
}

TEST_CASE("the client loads and unloads humanoids, with the server's token", "[client]") {
  Daemon daemon({"--token", "secret"});
  Client client(tcp_of(daemon));
  const std::string stick = "<Humanoid><name>Stick</name><Joint name=\"HumanoidRoot\" center=\"0 1 0\">"
                            "<Joint name=\"skullbase\" center=\"0 1.7 0\"/></Joint></Humanoid>";
  try {
    client.load_humanoid("Stick", stick);
    FAIL("loaded without the token");
  } catch (const ServerError& error) {
    CHECK(error.code() == "unauthorized");
  }
  const HumanoidSummary loaded = client.load_humanoid("Stick", stick, {{"token", "secret"}});
  CHECK(loaded.joints == 2);
  CHECK(loaded.height == Approx(0.7));
  CHECK(client.humanoids().size() == 2);
  client.unload_humanoid("Stick", "secret");
  CHECK(client.humanoids().size() == 1);
}

TEST_CASE("a refused request is a ServerError with the server's code and field", "[client]") {
  Daemon daemon;
  Client client(tcp_of(daemon));
  try {
    client.solve_ik("Little", "left_arm", {1.0, std::nan(""), 0.0});
    FAIL("no error");
  } catch (const ServerError& error) {
    CHECK(error.code() == "bad_request");
  }
  try {
    client.describe("Nobody");
    FAIL("no error");
  } catch (const ServerError& error) {
    CHECK(error.code() == "not_found");
    REQUIRE(error.field());
    CHECK(*error.field() == "$.humanoid");
  }
  try {
    client.call("pose.fk", {{"humanoid", "Little"}, {"root", {0, "x", 0}}});
    FAIL("no error");
  } catch (const ServerError& error) {
    CHECK(error.code() == "bad_request");
    CHECK(error.field() == "$.root[1]");
  }
  CHECK(client.info().protocol == 1);  // the connection goes on
  try {
    client.call("server.info", {{"padding", std::string(2u << 20, 'x')}});  // over the 1 MiB limit: not read
    FAIL("no error");
  } catch (const ServerError& error) {
    CHECK(error.code() == "limit_exceeded");
  }
  CHECK(client.info().protocol == 1);
  CHECK_THROWS_AS(Client(Endpoint{"127.0.0.1", free_port(), Transport::tcp}), ConnectionError);
}

TEST_CASE("binary frames decode to the JSON frames' poses", "[client]") {
  Daemon daemon;
  Client client(ws_of(daemon));
  const Json request = {{"fps", 60}, {"frames", 6}, {"start_frame", 30}, {"positions", true}, {"characters", walkers(2)}};
  client.call("gait.stream", request);
  Json binary_request = request;
  binary_request["encoding"] = "binary";
  client.call("gait.stream", binary_request);
  std::map<std::uint64_t, Frame> json_frames;
  std::map<std::uint64_t, Frame> binary_frames;
  std::uint64_t dropped[2] = {0, 0};  // a late tick on a busy machine may drop a frame; it is counted
  for (int ended = 0; ended < 2;) {
    Json closed;
    std::optional<Frame> frame = client.next_frame(&closed);
    if (!frame) {
      dropped[closed.at("stream").get<int>() - 1] = closed.at("frames_dropped").get<std::uint64_t>();
      ++ended;
      continue;
    }
    (frame->stream == 1 ? json_frames : binary_frames)[frame->seq] = *frame;
  }
  REQUIRE(json_frames.size() + dropped[0] == 6);
  REQUIRE(binary_frames.size() + dropped[1] == 6);
  std::size_t compared = 0;
  for (const auto& [seq, frame] : json_frames) {
    const auto same_seq = binary_frames.find(seq);
    if (same_seq == binary_frames.end()) continue;
    ++compared;
    const Frame& other = same_seq->second;
    CHECK(frame.time == Approx(seq / 60.0));
    REQUIRE(other.characters.size() == 2);
    for (std::size_t c = 0; c < 2; ++c) {
      for (std::size_t j = 0; j < 25; ++j) {
        const Quat& a = frame.characters[c].rotations[j];
        const Quat& b = other.characters[c].rotations[j];
        CHECK(std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]) == Approx(1.0).margin(1e-8));
        CHECK(other.characters[c].positions[j][0] == Approx(frame.characters[c].positions[j][0]).margin(1e-5));
      }
      REQUIRE(frame.characters[c].contacts.size() == 4);
      REQUIRE(other.characters[c].contacts.size() == 4);
      for (std::size_t point = 0; point < 4; ++point) {
        CHECK(other.characters[c].contacts[point].down == frame.characters[c].contacts[point].down);
        CHECK(other.characters[c].contacts[point].point[2] == Approx(frame.characters[c].contacts[point].point[2]).margin(1e-5));
      }
      // A walk always has a foot down; the balls are the Little's midtarsal joints.
      const auto& contacts = frame.characters[c].contacts;
      CHECK((contacts[0].down || contacts[1].down || contacts[2].down || contacts[3].down));
      CHECK(contacts[1].point[1] == Approx(frame.characters[c].positions[5][1]).margin(1e-6));
    }
  }
  CHECK(compared > 0);
}

TEST_CASE("header-only decoding gives each frame's stream, number and time and no poses", "[client]") {
  Daemon daemon;
  for (const char* encoding : {"json", "binary", "delta"}) {
    const Json request = {{"fps", 60}, {"frames", 4}, {"start_frame", 12}, {"encoding", encoding}, {"characters", walkers(3)}};
    Stream full(ws_of(daemon), request);
    Stream header(ws_of(daemon), request, 50, FrameDecoding::header);
    for (std::uint64_t seq = 12; seq < 16; ++seq) {
      const std::optional<Frame> posed = full.next();
      const std::optional<Frame> counted = header.next();
      REQUIRE(posed);
      REQUIRE(counted);
      CHECK(counted->stream == header.started().at("stream").get<std::uint32_t>());
      CHECK(counted->seq == seq);
      CHECK(counted->time == posed->time);
      CHECK(posed->characters.size() == 3);
      CHECK(counted->characters.empty());
    }
    CHECK_FALSE(header.next());  // the closed event is still read: the stream has finished
  }
}

// The reader stops for longer than the socket's buffers take to fill: the server does not make the
// frames due while one waits behind it, and the frame after is against the one that waited.
TEST_CASE("a delta stream read slowly, frames dropped behind it, decodes to the binary frames' poses", "[client]") {
  Daemon daemon({"--slow-reader-seconds", "20"});
  const Json crowd = {{"fps", 60}, {"frames", 300}, {"encoding", "delta"}, {"keyframe_interval", 3600}, {"characters", walkers(2000)}};
  const Json reference = {{"fps", 60}, {"frames", 300}, {"encoding", "binary"}, {"characters", walkers(1)}};
  Stream slow(tcp_of(daemon), crowd);
  Stream unbroken(tcp_of(daemon), reference);
  std::map<std::uint64_t, Frame> expected;
  std::vector<Frame> received;
  for (int read = 0; auto frame = slow.next(); ++read) {
    if (read == 10) std::this_thread::sleep_for(std::chrono::seconds(2));
    REQUIRE(frame->characters.size() == 2000);
    frame->characters.resize(1);
    received.push_back(std::move(*frame));
  }
  while (auto frame = unbroken.next()) expected[frame->seq] = std::move(*frame);
  std::size_t gaps = 0;
  for (std::size_t i = 0; i < received.size(); ++i) {
    if (i > 0 && received[i].seq != received[i - 1].seq + 1) ++gaps;
    const auto same = expected.find(received[i].seq);
    if (same == expected.end()) continue;
    CHECK(received[i].characters[0].rotations == same->second.characters[0].rotations);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      CHECK(received[i].characters[0].root[axis] == Approx(same->second.characters[0].root[axis]).margin(1e-4));
    }
  }
  CHECK(gaps > 0);
  CHECK(received.back().seq <= 299);
  CHECK(slow.reconnects() == 0);  // no frame it could not decode
}

TEST_CASE("a frame that claims more than its bytes hold, or a stream beyond 32 bits, is refused", "[client]") {
  // A binary header (PROTOCOL.md, "Binary frames") claiming 2^32 - 1 characters in 32 bytes.
  std::string binary = "STRF";
  for (const unsigned value : {1u, 0u}) binary.append({static_cast<char>(value), '\0'});
  binary.append({'\1', '\0', '\0', '\0', '\xff', '\xff', '\xff', '\xff'});
  binary.append(16, '\0');
  CHECK_THROWS_AS(decode_frame(binary, true), ConnectionError);
  CHECK(decode_frame(binary, true, FrameDecoding::header).stream == 1);
  // One character of 2^16 - 1 joints, in 14 bytes.
  binary.replace(12, 4, std::string({'\1', '\0', '\0', '\0'}));
  binary.append({'\xff', '\xff'});
  binary.append(12, '\0');
  CHECK_THROWS_AS(decode_frame(binary, true), ConnectionError);
  for (const char* stream : {"1e300", "-1", "4294967296"}) {
    const std::string json = std::string(R"({"event":"frame","stream":)") + stream + R"(,"seq":0,"time":0,"characters":[]})";
    CHECK_THROWS_AS(decode_frame(json, false), ConnectionError);
  }
}

TEST_CASE("a stream resumes across a server restart with no gap and no duplicate", "[client]") {
  const unsigned short port = free_port();
  const std::vector<std::string> on_port = {"--port", std::to_string(port), "--http-port", "0"};
  const Json request = {{"fps", 60}, {"frames", 90}, {"characters", walkers(2)}};
  // Frames by number: a late tick on a busy machine may drop one (the server counts it); what the
  // reconnect must not do is lose or repeat any.
  std::map<std::uint64_t, Frame> unbroken;
  {
    Daemon reference;
    Stream stream(tcp_of(reference), request);
    while (auto frame = stream.next()) unbroken[frame->seq] = *frame;
  }
  REQUIRE(unbroken.count(89) == 1);

  std::vector<Frame> resumed;
  auto first = std::make_unique<Daemon>(on_port);
  Stream stream(Endpoint{"127.0.0.1", port, Transport::tcp}, request);
  for (int i = 0; i < 30; ++i) resumed.push_back(*stream.next());
  stream.update({{"velocity", 4}}, 1);
  CHECK(first->stop() == 0);  // every stream ends "shutdown"
  first.reset();
  const Daemon second(on_port);
  // The frames the first server sent before it stopped come first; then the second server's, from
  // the frame after the last one received (whose first tick may be late and drop it).
  std::size_t first_resumed = 0;
  std::uint64_t resumed_at = 0;
  while (auto frame = stream.next()) {
    if (first_resumed == 0 && stream.reconnects() > 0) {
      first_resumed = resumed.size();
      resumed_at = stream.started().at("start_frame").get<std::uint64_t>();
    }
    resumed.push_back(*frame);
  }
  CHECK(stream.reconnects() >= 1);
  REQUIRE(first_resumed >= 30);
  CHECK(resumed_at == resumed[first_resumed - 1].seq + 1);
  CHECK(resumed[first_resumed].seq >= resumed_at);
  CHECK(resumed.back().seq == 89);
  for (std::size_t i = 1; i < resumed.size(); ++i) CHECK(resumed[i].seq > resumed[i - 1].seq);
  for (const Frame& frame : resumed) {
    const auto same = unbroken.find(frame.seq);
    if (same == unbroken.end()) continue;
    // The first character walks as in the unbroken stream; the second changed speed.
    CHECK(frame.characters[0].root[2] == Approx(same->second.characters[0].root[2]).margin(1e-6));
  }
  CHECK(resumed.back().characters[1].root[2] < unbroken.at(89).characters[1].root[2] - 0.1);  // slower, as updated
}

TEST_CASE("a client sends a request that only reads again after a server restart, and no other", "[client]") {
  const unsigned short port = free_port();
  const std::vector<std::string> on_port = {"--port", std::to_string(port), "--http-port", "0"};
  const Endpoint endpoint{"127.0.0.1", port, Transport::tcp};
  auto server = std::make_unique<Daemon>(on_port);
  Client reader(endpoint);
  Client loader(endpoint);
  Client streamer(endpoint);
  CHECK(reader.info().protocol == 1);
  CHECK(loader.info().protocol == 1);
  streamer.call("gait.stream", {{"fps", 10}, {"frames", 1}, {"characters", walkers(1)}});
  CHECK(server->stop() == 0);
  server = std::make_unique<Daemon>(on_port);

  CHECK(reader.humanoids().size() == 1);  // on a new connection, from the new server
  CHECK(reader.reconnects() == 1);
  const std::string stick = "<Humanoid><name>Stick</name><Joint name=\"HumanoidRoot\" center=\"0 1 0\"/></Humanoid>";
  CHECK_THROWS_AS(loader.load_humanoid("Stick", stick), ConnectionError);  // it may have been loaded: not sent twice
  CHECK_THROWS_AS(streamer.info(), ConnectionError);  // a new connection would not have its streams
  CHECK(loader.reconnects() == 0);
  CHECK(streamer.reconnects() == 0);
}
