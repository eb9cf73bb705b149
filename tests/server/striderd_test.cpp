// Runs the real striderd on free loopback ports and talks to it over TCP, HTTP and WebSocket.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "../daemon.h"
#include "../sanitized.h"
#include "striderd_clients.h"

namespace {

using namespace strider::testing;

const std::string stick_xml =
    "<Humanoid><name>Stick</name><Joint name=\"HumanoidRoot\" center=\"0 1 0\">"
    "<Joint name=\"skullbase\" center=\"0 1.7 0\"/></Joint></Humanoid>";

// Two legs captured over two frames, in CMU's names: a humanoid with feet and a clip.
const std::string legs_bvh = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 10 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT LeftUpLeg
  {
    OFFSET 1 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT LeftLeg
    {
      OFFSET 0 -4.5 0.2
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT LeftFoot
      {
        OFFSET 0 -4.5 -0.2
        CHANNELS 3 Zrotation Yrotation Xrotation
        JOINT LeftToeBase
        {
          OFFSET 0 -0.8 1.5
          CHANNELS 3 Zrotation Yrotation Xrotation
          End Site
          {
            OFFSET 0 0 0.5
          }
        }
      }
    }
  }
  JOINT RightUpLeg
  {
    OFFSET -1 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT RightLeg
    {
      OFFSET 0 -4.5 0.2
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT RightFoot
      {
        OFFSET 0 -4.5 -0.2
        CHANNELS 3 Zrotation Yrotation Xrotation
        JOINT RightToeBase
        {
          OFFSET 0 -0.8 1.5
          CHANNELS 3 Zrotation Yrotation Xrotation
          End Site
          {
            OFFSET 0 0 0.5
          }
        }
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 10 0 0 0 0 0 0 -20 0 0 30 0 0 -10 0 0 0 0 0 20 0 0 5 0 0 0 0 0 0
0 10 1 0 0 0 0 0 20 0 0 5 0 0 0 0 0 0 0 0 -20 0 0 30 0 0 -10 0 0 0
)";

int run(const std::string& arguments) {
  const int status = std::system((std::string(STRIDERD) + " " + arguments + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("striderd answers over TCP and over WebSocket alike", "[server]") {
  Daemon daemon;
  TcpClient tcp(daemon.tcp_port());
  WebSocketClient ws(daemon.http_port());
  const json request = {{"id", 7}, {"op", "server.info"}};
  for (const json& reply : {tcp.call(request), ws.call(request)}) {
    CHECK(reply["id"] == 7);
    CHECK(reply["ok"] == true);
    CHECK(reply["result"]["protocol"] == 1);
    CHECK(reply["result"]["humanoids"] == json::array({"Little"}));
  }
}

TEST_CASE("striderd answers pipelined requests in order", "[server]") {
  Daemon daemon;
  TcpClient tcp(daemon.tcp_port());
  std::string batch;
  for (int i = 0; i < 200; ++i) batch += json({{"id", i}, {"op", "humanoid.list"}}).dump() + "\n";
  tcp.send(batch);
  for (int i = 0; i < 200; ++i) {
    const json reply = tcp.read();
    CHECK(reply["id"] == i);
    CHECK(reply["ok"] == true);
  }
  // A load among them is answered before the requests after it.
  batch = json({{"id", "load"}, {"op", "humanoid.load"}, {"name", "Stick"}, {"xml", stick_xml}}).dump() + "\n";
  for (int i = 0; i < 40; ++i) batch += json({{"id", i}, {"op", "humanoid.describe"}, {"humanoid", "Stick"}}).dump() + "\n";
  tcp.send(batch);
  CHECK(tcp.read()["ok"] == true);
  for (int i = 0; i < 40; ++i) {
    const json reply = tcp.read();
    CHECK(reply["id"] == i);
    CHECK(reply["ok"] == true);
  }
}

TEST_CASE("bad input gets a structured error and the connection goes on", "[server]") {
  Daemon daemon({"--max-message-bytes", "1000"});
  TcpClient tcp(daemon.tcp_port());
  tcp.send("this is not json\n");
  json reply = tcp.read();
  CHECK(reply["ok"] == false);
  CHECK(reply["error"]["code"] == "bad_json");
  tcp.send(std::string(5000, 'x') + "\n");
  reply = tcp.read();
  CHECK(reply["error"]["code"] == "limit_exceeded");
  reply = tcp.call({{"id", "after"}, {"op", "server.info"}});
  CHECK(reply["id"] == "after");
  CHECK(reply["ok"] == true);
  WebSocketClient ws(daemon.http_port());
  CHECK(ws.call({{"op", "no.such.op"}})["error"]["code"] == "unknown_op");
  CHECK(ws.call({{"op", "server.info"}})["ok"] == true);
}

TEST_CASE("striderd serves liveness, readiness and metrics", "[server]") {
  Daemon daemon;
  TcpClient tcp(daemon.tcp_port());
  tcp.call({{"op", "server.info"}});
  tcp.call({{"op", "humanoid.describe"}, {"humanoid", "Nobody"}});
  const std::string metrics = get(daemon.http_port(), "/metrics").body();  // first: no other HTTP connection yet
  CHECK(get(daemon.http_port(), "/livez").result() == http::status::ok);
  CHECK(get(daemon.http_port(), "/readyz").result() == http::status::ok);
  CHECK(get(daemon.http_port(), "/nothing").result() == http::status::not_found);
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_requests_total{op=\"server.info\",outcome=\"ok\"} 1"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_requests_total{op=\"humanoid.describe\",outcome=\"not_found\"} 1"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_request_duration_seconds_count 2"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_connections 2"));  // the TCP client and this GET's
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_memory_budget_bytes 1073741824"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_long_requests_waiting 0"));
}

TEST_CASE("striderd serves the gait report page, its walk from the query string", "[server]") {
  Daemon daemon;
  // The gait report page, from the query string's humanoid and gait.
  const auto report = get(daemon.http_port(), "/gait-report?humanoid=Little&step_frequency=100&stance_knee_flexion=0.3");
  CHECK(report.result() == http::status::ok);
  CHECK(report[http::field::content_type] == "text/html; charset=utf-8");
  CHECK(report.body().find("<title>Gait report: Little</title>") != std::string::npos);
  CHECK(report.body().find("id=\"knee\"") != std::string::npos);
  const auto refused = get(daemon.http_port(), "/gait-report?step_frequency=fast");
  CHECK(refused.result() == http::status::bad_request);
  CHECK(refused.body() == "bad_request: expected a number, got the string \"fast\" (at $.gait.step_frequency)\n");
  const auto nobody = get(daemon.http_port(), "/gait-report?humanoid=No%20body");
  CHECK(nobody.result() == http::status::not_found);
  CHECK(nobody.body() == "not_found: no humanoid named \"No body\" (at $.humanoid)\n");
}

TEST_CASE("many concurrent clients get their own correct answers", "[server]") {
  Daemon daemon;
  std::vector<std::thread> clients;
  std::atomic<int> wrong{0};
  for (int c = 0; c < 8; ++c) {
    clients.emplace_back([&, c] {
      TcpClient tcp(daemon.tcp_port());
      for (int i = 0; i < 50; ++i) {
        const double x = 0.1 * (c + 1);
        const json reply = tcp.call({{"id", c * 1000 + i}, {"op", "pose.fk"}, {"humanoid", "Little"}, {"root", {x, 0.0, 0.0}}});
        const double root_x = reply["result"]["positions"]["HumanoidRoot"][0];
        if (reply["id"] != c * 1000 + i || std::abs(root_x - x) > 1e-12) ++wrong;
      }
    });
  }
  for (std::thread& client : clients) client.join();
  CHECK(wrong == 0);
}

TEST_CASE("SIGTERM closes WebSockets as going away and exits 0", "[server]") {
  Daemon daemon;
  WebSocketClient ws(daemon.http_port());
  CHECK(ws.call({{"op", "server.info"}})["ok"] == true);
  std::thread stopper([&] { CHECK(daemon.stop() == 0); });
  beast::flat_buffer buffer;
  boost::system::error_code ec;
  ws.stream().read(buffer, ec);
  stopper.join();
  CHECK(ec == websocket::error::closed);
  CHECK(ws.stream().reason().code == websocket::close_code::going_away);
}

TEST_CASE("striderd's command line", "[server]") {
  CHECK(run("--help") == 0);
  CHECK(run("--version") == 0);
  CHECK(run("--bogus 1") == 2);
  CHECK(run("--port notaport") == 2);
}

TEST_CASE("striderd loads the models directory and loads files only from it", "[server]") {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "striderd_test_models";
  std::filesystem::create_directories(directory);
  {
    std::ofstream file(directory / "stick.xml");
    file << stick_xml << "\n";
  }
  Daemon daemon({"--models", directory.string()});
  TcpClient tcp(daemon.tcp_port());
  const json list = tcp.call({{"op", "humanoid.list"}});
  REQUIRE(list["ok"] == true);
  CHECK(list["result"]["humanoids"].size() == 2);
  CHECK(tcp.call({{"op", "humanoid.describe"}, {"humanoid", "Stick"}})["result"]["height"] == Approx(0.7));
  const json escape = tcp.call({{"op", "humanoid.load"}, {"name", "x"}, {"file", "../etc/passwd"}});
  CHECK(escape["error"]["code"] == "bad_request");
  std::filesystem::remove_all(directory);
}

// As Kubernetes mounts a ConfigMap (deploy/k8s/deployment.yaml): each file a link into a
// timestamped directory, reached through the link ..data, which a new version of the map swaps.
TEST_CASE("striderd loads a models directory laid out as a Kubernetes ConfigMap volume", "[server]") {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "striderd_test_configmap_models";
  std::filesystem::remove_all(directory);
  const std::filesystem::path version = directory / "..2026_12_18_09_00_00.123456789";
  std::filesystem::create_directories(version);
  {
    std::ofstream file(version / "stick.xml");
    file << stick_xml << "\n";
  }
  std::filesystem::create_directory_symlink(version.filename(), directory / "..data");
  std::filesystem::create_symlink(std::filesystem::path("..data") / "stick.xml", directory / "stick.xml");
  Daemon daemon({"--models", directory.string()});
  TcpClient tcp(daemon.tcp_port());
  const json list = tcp.call({{"op", "humanoid.list"}});
  REQUIRE(list["ok"] == true);
  CHECK(list["result"]["humanoids"].size() == 2);  // the embedded Little and Stick, once
  CHECK(tcp.call({{"op", "humanoid.describe"}, {"humanoid", "Stick"}})["result"]["height"] == Approx(0.7));
  CHECK(tcp.call({{"op", "humanoid.load"}, {"name", "Stick2"}, {"file", "stick.xml"}})["ok"] == true);
  std::filesystem::remove_all(directory);
}

TEST_CASE("striderd serves the web root's files at /, read at start, and nothing outside it", "[server]") {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "striderd_test_web";
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory / "root" / "lib");
  const auto write = [](const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; };
  write(directory / "root" / "index.html", "<!doctype html><title>viewer</title>");
  write(directory / "root" / "lib" / "viewer.js", "export const answer = 42;");
  write(directory / "secret.txt", "outside the web root");
  Daemon daemon({"--web-root", (directory / "root").string()});

  const auto index = get(daemon.http_port(), "/");
  CHECK(index.result() == http::status::ok);
  CHECK(index[http::field::content_type] == "text/html; charset=utf-8");
  CHECK(index.body() == "<!doctype html><title>viewer</title>");
  const auto script = get(daemon.http_port(), "/lib/viewer.js?v=2");
  CHECK(script.result() == http::status::ok);
  CHECK(script[http::field::content_type] == "text/javascript; charset=utf-8");
  CHECK(script.body() == "export const answer = 42;");
  CHECK(get(daemon.http_port(), "/index.html").body() == index.body());

  CHECK(get(daemon.http_port(), "/../secret.txt").result() == http::status::not_found);
  CHECK(get(daemon.http_port(), "/lib/../../secret.txt").result() == http::status::not_found);
  CHECK(get(daemon.http_port(), "/%2e%2e/secret.txt").result() == http::status::not_found);
  write(directory / "root" / "later.js", "written after the start");
  CHECK(get(daemon.http_port(), "/later.js").result() == http::status::not_found);
  CHECK(get(daemon.http_port(), "/livez").result() == http::status::ok);
  std::filesystem::remove_all(directory);
}

TEST_CASE("striderd will not start on a web root it cannot read", "[server]") {
  CHECK(run("--web-root /no/such/web/root") == 1);
}

TEST_CASE("every operation answers over TCP and WebSocket, and each fault has its error", "[server]") {
  Daemon daemon({"--token", "secret"});
  std::ifstream wave_file(STRIDER_MODELS_DIR "/wave.motion.json");
  const json wave = json::parse(wave_file);
  TcpClient tcp(daemon.tcp_port());
  WebSocketClient ws(daemon.http_port());
  for (Client* client : {static_cast<Client*>(&tcp), static_cast<Client*>(&ws)}) {
    const auto ok = [client](const json& request) {
      const json reply = client->call_past_frames(request);
      INFO(request.dump() << " -> " << reply.dump());
      CHECK(reply["id"] == request["id"]);
      CHECK(reply["ok"] == true);
      return reply["result"];
    };
    const auto fails = [client](const json& request, const std::string& code) {
      const json reply = client->call_past_frames(request);
      INFO(request.dump() << " -> " << reply.dump());
      CHECK(reply["ok"] == false);
      CHECK(reply["error"]["code"] == code);
    };
    ok({{"id", 1}, {"op", "server.info"}});
    ok({{"id", 2}, {"op", "humanoid.list"}});
    ok({{"id", 3}, {"op", "humanoid.describe"}, {"humanoid", "Little"}});
    ok({{"id", 4}, {"op", "humanoid.load"}, {"name", "Stick"}, {"xml", stick_xml}, {"token", "secret"}});
    ok({{"id", 5}, {"op", "humanoid.unload"}, {"humanoid", "Stick"}, {"token", "secret"}});
    ok({{"id", 6}, {"op", "pose.fk"}, {"humanoid", "Little"}, {"rotations", {{"l_hip", {0.7071068, 0.7071068, 0, 0}}}}});
    ok({{"id", 7}, {"op", "ik.solve"}, {"humanoid", "Little"}, {"chain", "left_arm"},
        {"goal", {{"kind", "position"}, {"position", {1.1, 5.8, 1.4}}}}});
    ok({{"id", 8}, {"op", "gait.sample"}, {"humanoid", "Little"}, {"to", 0.2}, {"fps", 10}, {"positions", true}});
    ok({{"id", 9}, {"op", "motion.sample"}, {"humanoid", "Little"}, {"motion", wave}, {"fps", 4}});
    ok({{"id", 10}, {"op", "export.bvh"}, {"humanoid", "Little"}, {"to", 0.1}, {"fps", 10}});
    ok({{"id", 16}, {"op", "export.gltf"}, {"humanoid", "Little"}, {"to", 0.1}, {"fps", 10}});
    ok({{"id", 17}, {"op", "export.gltf"}, {"humanoid", "Little"}, {"to", 0.1}, {"fps", 10}, {"container", "gltf"}});
    const std::string legs = client == &tcp ? "LegsTcp" : "LegsWs";
    const json loaded = ok({{"id", 18}, {"op", "humanoid.load"}, {"name", legs}, {"bvh", legs_bvh}, {"token", "secret"}});
    CHECK(loaded["clip"]["frames"] == 2);
    ok({{"id", 19}, {"op", "motion.sample"}, {"humanoid", "Little"}, {"clip", legs}, {"fps", 4}, {"loop", true}, {"to", 2}});
    const json clip_stream = ok({{"id", 28}, {"op", "gait.stream"}, {"fps", 30}, {"frames", 2}, {"positions", true},
                                 {"characters", {{{"humanoid", legs}, {"clip", legs}}, {{"humanoid", "Little"}, {"clip", legs}}}}});
    CHECK(clip_stream["characters"][1]["clip"]["humanoid"] == legs);
    for (int events = 0; events < 3;) events += client->read().contains("event") ? 1 : 0;  // 2 frames, then "finished"
    ok({{"id", 15}, {"op", "gait.report"}, {"humanoid", "Little"}});
    const json started = ok({{"id", 11}, {"op", "gait.stream"}, {"fps", 30}, {"characters", little_walkers(2)}});
    ok({{"id", 12}, {"op", "stream.update"}, {"stream", started["stream"]}, {"gait", {{"velocity", 4}}}});
    ok({{"id", 13}, {"op", "stream.stop"}, {"stream", started["stream"]}});
    ok({{"id", 14}, {"op", "gait.stream"}, {"fps", 60}, {"frames", 3}, {"positions", true}, {"characters", little_walkers(1)}});
    for (int events = 0; events < 4;) events += client->read().contains("event") ? 1 : 0;  // 3 frames, then "finished"

    fails({{"id", 20}, {"op", "humanoid.describe"}, {"humanoid", "Nobody"}}, "not_found");
    fails({{"id", 21}, {"op", "pose.fk"}, {"humanoid", "Little"}, {"root", {1, "x", 0}}}, "bad_request");
    fails({{"id", 22}, {"op", "no.such.op"}}, "unknown_op");
    fails({{"id", 23}, {"op", "gait.sample"}, {"humanoid", "Little"}, {"to", 1}, {"fps", 1000}}, "limit_exceeded");
    fails({{"id", 24}, {"op", "humanoid.unload"}, {"humanoid", "Little"}}, "unauthorized");
    fails({{"id", 25}, {"op", "stream.stop"}, {"stream", 123456}}, "not_found");
    client->send(std::string("{\"id\": 26, \"op\": ") + (client == &tcp ? "\n" : ""));
    CHECK(client->read()["error"]["code"] == "bad_json");
    CHECK(client->call({{"id", 27}, {"op", "server.info"}})["ok"] == true);
  }
}

// A bounded stream's frames as they come, until its closed event: the frames' sequence numbers,
// checked to rise, to start at `start_frame` and to carry their simulation times.
std::vector<std::uint64_t> bounded_stream_frames(Client& client, const json& started, std::uint64_t start_frame,
                                                 std::uint64_t frames, bool binary, json& closed) {
  std::vector<std::uint64_t> seqs;
  for (;;) {
    const Message message = client.next();
    std::uint64_t seq = 0;
    double time = 0.0;
    if (binary && message.binary) {
      const BinaryFrame frame = binary_frame(message);
      CHECK(frame.stream == started["result"]["stream"]);
      CHECK(frame.characters == 3);
      seq = frame.seq;
      time = frame.time;
    } else {
      const json event = message.text();
      if (event["event"] == "stream.closed") {
        closed = event;
        break;
      }
      CHECK(event["event"] == "frame");
      CHECK(event["stream"] == started["result"]["stream"]);
      seq = event["seq"];
      time = event["time"];
    }
    CHECK(time == Approx(static_cast<double>(seq) / 60.0));
    CHECK(seq < start_frame + frames);
    if (seqs.empty()) CHECK(seq == start_frame);  // the first frame goes at once
    if (!seqs.empty()) CHECK(seq > seqs.back());
    seqs.push_back(seq);
  }
  return seqs;
}

TEST_CASE("a stream at 60 fps sends its frames in order at their simulation times, over TCP and WebSocket", "[server][stream]") {
  Daemon daemon;
  TcpClient tcp(daemon.tcp_port());
  json request = stream_request(60);
  request["frames"] = 30;
  const json started = tcp.call(request);
  REQUIRE(started["ok"] == true);
  const auto begun = std::chrono::steady_clock::now();
  json closed;
  const auto seqs = bounded_stream_frames(tcp, started, 0, 30, false, closed);
  // Paced by the clock: frame 29 is due 29/60 s after the first.
  CHECK(std::chrono::steady_clock::now() - begun >= std::chrono::milliseconds(29 * 1000 / 60 - 20));
  // Each frame is sent, or dropped for a late tick on a busy machine, and counted so.
  CHECK(closed["reason"] == "finished");
  CHECK(closed["frames_sent"] == seqs.size());
  CHECK(closed["frames_sent"].get<std::uint64_t>() + closed["frames_dropped"].get<std::uint64_t>() == 30);
  CHECK(closed["next_frame"] == 30);

  WebSocketClient ws(daemon.http_port());
  request["encoding"] = "binary";
  request["start_frame"] = 600;
  request["characters"] = little_walkers(3);
  const json binary = ws.call(request);
  REQUIRE(binary["ok"] == true);
  const auto binary_seqs = bounded_stream_frames(ws, binary, 600, 30, true, closed);
  CHECK(closed["reason"] == "finished");
  CHECK(closed["frames_sent"] == binary_seqs.size());
  CHECK(closed["frames_sent"].get<std::uint64_t>() + closed["frames_dropped"].get<std::uint64_t>() == 30);
}

TEST_CASE("stream.update changes a running stream's speed without a jump", "[server][stream]") {
  Daemon daemon;
  TcpClient tcp(daemon.tcp_port());
  const json started = tcp.call(stream_request(60, json::array({{{"humanoid", "Little"}}})));
  REQUIRE(started["ok"] == true);
  const double old_velocity = started["result"]["characters"][0]["gait"]["velocity"];
  std::map<std::uint64_t, double> root_z;
  const auto read_frames = [&](int count) {
    for (int i = 0; i < count;) {
      const json message = tcp.read();
      if (message.contains("event") && message["event"] == "frame") {
        root_z[message["seq"]] = message["characters"][0]["root"][2];
        ++i;
      }
    }
  };
  read_frames(20);
  tcp.send_request({{"id", "faster"}, {"op", "stream.update"}, {"stream", started["result"]["stream"]}, {"gait", {{"velocity", 2 * old_velocity}}}});
  read_frames(150);
  // The root never further ahead per frame than the faster walk allows: a frame skipped while the
  // update was built (its connection's ticks wait for it) is no jump.
  std::uint64_t previous = root_z.begin()->first;
  for (auto it = std::next(root_z.begin()); it != root_z.end(); previous = it->first, ++it) {
    const double frames = static_cast<double>(it->first - previous);
    CHECK(it->second - root_z[previous] < frames * 1.5 * 2 * old_velocity / 60.0);
    CHECK(it->second - root_z[previous] > 0.0);
  }
  const std::uint64_t last = root_z.rbegin()->first;
  CHECK((root_z[last] - root_z[last - 30]) * 2.0 == Approx(2 * old_velocity).epsilon(0.1));
  tcp.call_past_frames({{"id", "stop"}, {"op", "stream.stop"}, {"stream", started["result"]["stream"]}});
}

TEST_CASE("resuming a stream from frame N gives the frames of the unbroken stream", "[server][stream]") {
  Daemon daemon;
  const json characters = json::array({{{"humanoid", "Little"}, {"from_standing", true}},
                                       {{"humanoid", "Little"}, {"changes", {{{"time", 0.3}, {"gait", {{"velocity", 4}}}}}}}});
  // By frame number, until the closed event: a late tick on a busy machine may drop a frame.
  const auto frames_of = [](Client& client) {
    std::map<std::uint64_t, json> frames;
    for (json message = client.read(); message["event"] == "frame"; message = client.read()) {
      message.erase("stream");
      frames[message["seq"].get<std::uint64_t>()] = message;
    }
    return frames;
  };
  std::map<std::uint64_t, json> unbroken;
  {
    TcpClient tcp(daemon.tcp_port());
    json request = stream_request(120, characters);
    request["frames"] = 60;
    REQUIRE(tcp.call(request)["ok"] == true);
    unbroken = frames_of(tcp);
  }
  WebSocketClient ws(daemon.http_port());  // another connection, another transport
  json request = stream_request(120, characters);
  request["start_frame"] = 40;
  request["frames"] = 20;
  REQUIRE(ws.call(request)["ok"] == true);
  const std::map<std::uint64_t, json> resumed = frames_of(ws);
  REQUIRE(resumed.count(40) == 1);  // the first frame goes at once
  int compared = 0;
  for (const auto& [seq, frame] : resumed) {
    CHECK(seq >= 40);
    CHECK(seq < 60);
    if (!unbroken.count(seq)) continue;
    CHECK(frame == unbroken.at(seq));
    ++compared;
  }
  CHECK(compared >= 10);
}

TEST_CASE("a slow reader loses stale frames and is closed, in bounded memory, while another's stream goes on", "[server][stream]") {
  Daemon daemon({"--slow-reader-seconds", "1"});
  TcpClient slow(daemon.tcp_port());
  // Sanitized, where 2,000 walk builds take minutes, the 2,000 walk one path and share one walk.
  json walkers = little_walkers(2000);
  if (sanitized) {
    for (json& walker : walkers) walker["path"] = walkers[0]["path"];
  }
  json big = stream_request(60, walkers);
  big["encoding"] = "binary";
  REQUIRE(slow.call(big)["ok"] == true);  // about 330 kB per frame, 20 MB/s, never read
  const long memory_before = resident_kib(daemon.pid());

  WebSocketClient steady(daemon.http_port());
  json small = stream_request(60);
  small["frames"] = 60;
  REQUIRE(steady.call(small)["ok"] == true);
  json message = steady.read();
  CHECK(message["seq"] == 0);  // however busy the server, a stream's clock begins at its first frame
  for (std::uint64_t next_seq = 0; message["event"] == "frame"; message = steady.read()) {
    CHECK(message["seq"].get<std::uint64_t>() >= next_seq);  // in order; a late tick may skip one
    next_seq = message["seq"].get<std::uint64_t>() + 1;
  }
  const json& closed = message;
  CHECK(closed["reason"] == "finished");
  CHECK(closed["frames_sent"].get<std::uint64_t>() + closed["frames_dropped"].get<std::uint64_t>() == 60);
  CHECK(resident_kib(daemon.pid()) - memory_before < 64 * 1024);

  // The slow reader was closed: what it finds at the end of its stream is the reason.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::string metrics = get(daemon.http_port(), "/metrics").body();
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_slow_readers_closed_total 1"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_streams 0"));
  CHECK_THAT(metrics, !Catch::Matchers::Contains("strider_frames_dropped_total 0\n"));
  boost::system::error_code ec;
  for (int messages = 0; !ec && messages < 100000; ++messages) {
    asio::streambuf sink;
    asio::read(slow.socket(), sink, asio::transfer_at_least(1), ec);
  }
  CHECK(ec == asio::error::eof);
}

TEST_CASE("SIGTERM ends each stream with a closed event saying shutdown", "[server][stream]") {
  Daemon daemon;
  TcpClient tcp(daemon.tcp_port());
  REQUIRE(tcp.call(stream_request(30))["ok"] == true);
  CHECK(tcp.read()["event"] == "frame");
  std::thread stopper([&] { CHECK(daemon.stop() == 0); });
  json message;
  do {
    message = tcp.read();
  } while (message["event"] == "frame");
  stopper.join();
  CHECK(message["event"] == "stream.closed");
  CHECK(message["reason"] == "shutdown");
}

TEST_CASE("unloading a humanoid never breaks a stream that walks it", "[server][stream]") {
  Daemon daemon({"--models", STRIDER_MODELS_DIR});
  TcpClient tcp(daemon.tcp_port());
  REQUIRE(tcp.call({{"id", 1}, {"op", "humanoid.load"}, {"name", "Twin"}, {"file", "little.xml"},
                    {"frame", {{"up", "-z"}, {"forward", "+x"}}}})["ok"] == true);
  REQUIRE(tcp.call(stream_request(60, json::array({{{"humanoid", "Twin"}}})))["ok"] == true);
  CHECK(tcp.read()["seq"] == 0);
  CHECK(tcp.call_past_frames({{"id", 2}, {"op", "humanoid.unload"}, {"humanoid", "Twin"}})["ok"] == true);
  CHECK(tcp.call_past_frames({{"id", 3}, {"op", "humanoid.describe"}, {"humanoid", "Twin"}})["error"]["code"] == "not_found");
  std::uint64_t previous = 0;
  for (int i = 0; i < 20; ++i) {
    const json frame = tcp.read();
    REQUIRE(frame["event"] == "frame");
    CHECK(frame["seq"].get<std::uint64_t>() > previous);
    CHECK(frame["characters"][0]["rotations"].size() == 25);
    previous = frame["seq"];
  }
}

TEST_CASE("requests that build for seconds on every thread leave running streams a thread", "[server][stream][alone]") {
  Daemon daemon({"--threads", "2"});
  TcpClient watcher(daemon.tcp_port());
  REQUIRE(watcher.call(stream_request(60))["ok"] == true);
  // Two crowds of characters, each of a walk of its own: each a second or more of walk building
  // (sanitized, where a build takes some 50 times as long, fewer).
  const int crowd_size = sanitized ? 100 : 800;
  json crowd = json::array();
  for (int i = 0; i < crowd_size; ++i) crowd.push_back({{"humanoid", "Little"}, {"gait", {{"velocity", 3.0 + 0.004 * i}}}});
  json request = stream_request(1, crowd);
  request["frames"] = 1;
  TcpClient first(daemon.tcp_port());
  TcpClient second(daemon.tcp_port());
  first.send_request(request);
  second.send_request(request);
  std::atomic<bool> one_built{false};
  std::thread builds([&] {
    const Message reply = first.next();
    one_built = true;
    CHECK(reply.text()["ok"] == true);
    CHECK(second.next().text()["ok"] == true);
  });
  int frames_meanwhile = 0;
  while (!one_built) {
    watcher.next();
    ++frames_meanwhile;
  }
  builds.join();
  // With both threads building, the watcher's stream would stand still until a crowd was built.
  CHECK(frames_meanwhile >= 10);
}

TEST_CASE("an idle connection is closed, one with a stream is not", "[server][stream]") {
  Daemon daemon({"--idle-timeout", "0.5"});
  TcpClient idle_tcp(daemon.tcp_port());
  WebSocketClient idle_ws(daemon.http_port());
  TcpClient streaming(daemon.tcp_port());
  REQUIRE(streaming.call(stream_request(10))["ok"] == true);
  CHECK(idle_tcp.call({{"id", 1}, {"op", "server.info"}})["ok"] == true);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  boost::system::error_code ec;
  asio::streambuf sink;
  asio::read(idle_tcp.socket(), sink, asio::transfer_at_least(1), ec);
  CHECK(ec == asio::error::eof);
  beast::flat_buffer buffer;
  idle_ws.stream().read(buffer, ec);
  CHECK(ec == websocket::error::closed);
  int frames = 0;
  for (int i = 0; i < 15; ++i) frames += streaming.read()["event"] == "frame" ? 1 : 0;
  CHECK(frames == 15);  // 1.5 s of frames at 10 fps, the stream still running
}

TEST_CASE("striderd loads the H-Anim X3D files of its models directory", "[server]") {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "striderd_test_x3d_models";
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  std::filesystem::copy_file(STRIDER_TEST_DATA_DIR "/hanim/BoxMan.x3d", directory / "BoxMan.x3d");
  Daemon daemon({"--models", directory.string()});
  TcpClient tcp(daemon.tcp_port());
  const json list = tcp.call({{"op", "humanoid.list"}});
  REQUIRE(list["ok"] == true);
  CHECK(list["result"]["humanoids"].size() == 2);
  const json description = tcp.call({{"op", "humanoid.describe"}, {"humanoid", "Humanoid"}});
  REQUIRE(description["ok"] == true);
  CHECK(description["result"]["joints"].size() == 17);
  CHECK(description["result"]["chains"].size() == 4);
  const json again = tcp.call({{"op", "humanoid.load"}, {"name", "BoxMan2"}, {"file", "BoxMan.x3d"}});
  CHECK(again["ok"] == true);
  std::filesystem::remove_all(directory);
}
