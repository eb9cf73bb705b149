// Hostile clients against the real striderd: each case gets its structured error or a clean close,
// and meanwhile two healthy clients' streams, TCP and WebSocket, keep their frame rate.
#include <sys/resource.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <cstdint>
#include <fstream>
#include <memory>
#include <sstream>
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
using Clock = std::chrono::steady_clock;

constexpr double healthy_fps = 60.0;

// A client's 60 fps stream of one walker, read on a thread of its own, its frames counted.
class CountedStream {
 public:
  explicit CountedStream(std::unique_ptr<Client> client, int native_socket)
      : client_(std::move(client)), socket_(native_socket) {
    REQUIRE(client_->call(stream_request(static_cast<int>(healthy_fps)))["ok"] == true);
    reader_ = std::thread([this] {
      try {
        for (;;) {
          const Message message = client_->next();
          if (message.bytes.find(R"("event":"frame")") != std::string::npos) ++frames_;
        }
      } catch (const std::exception&) {
        // The test is over: the socket was shut down.
      }
    });
  }
  ~CountedStream() {
    ::shutdown(socket_, SHUT_RDWR);
    reader_.join();
  }
  std::uint64_t frames() const { return frames_; }

 private:
  std::unique_ptr<Client> client_;
  int socket_;
  std::atomic<std::uint64_t> frames_{0};
  std::thread reader_;
};

// A sanitized striderd does each request's work 10 to 40 times as slowly, longer than a frame, so a
// tick queued behind one is late by whole frames and skips them: a lower bar, still far above a
// stall, and less of the work that takes minutes there.
constexpr double kept_fraction = sanitized ? 0.5 : 0.8;
constexpr int pipelined_requests = sanitized ? 1000 : 5000;

// Two healthy clients, each with a stream: one over TCP, one over WebSocket.
class HealthyStreams {
 public:
  explicit HealthyStreams(const Daemon& daemon) {
    auto tcp = std::make_unique<TcpClient>(daemon.tcp_port());
    const int tcp_socket = tcp->socket().native_handle();
    auto ws = std::make_unique<WebSocketClient>(daemon.http_port());
    const int ws_socket = beast::get_lowest_layer(ws->stream()).socket().native_handle();
    streams_.push_back(std::make_unique<CountedStream>(std::move(tcp), tcp_socket));
    streams_.push_back(std::make_unique<CountedStream>(std::move(ws), ws_socket));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // their first frames
    began_ = Clock::now();
    for (const auto& stream : streams_) counted_at_start_.push_back(stream->frames());
  }

  // Both streams sent at least kept_fraction of the frames due since they began (a late tick or
  // two count as frames: the server skips none unless a whole frame late).
  void check_kept_their_rate() const {
    const double seconds = std::chrono::duration<double>(Clock::now() - began_).count();
    const double due = seconds * healthy_fps;
    for (std::size_t i = 0; i < streams_.size(); ++i) {
      const auto received = static_cast<double>(streams_[i]->frames() - counted_at_start_[i]);
      INFO("stream " << i << ": " << received << " frames in " << seconds << " s");
      CHECK(received >= kept_fraction * due - 2.0);
    }
  }

 private:
  std::vector<std::unique_ptr<CountedStream>> streams_;
  std::vector<std::uint64_t> counted_at_start_;
  Clock::time_point began_;
};

// The reply to one raw line, sent as it is.
json reply_to_line(TcpClient& client, const std::string& line) {
  client.send(line);
  return client.read();
}

std::string object_of_keys(std::size_t keys, const std::string& op) {
  std::string text = R"({"op":")" + op + '"';
  for (std::size_t i = 0; i < keys; ++i) text += ",\"k" + std::to_string(i) + "\":0";
  return text + "}\n";
}

// The process's processor time so far, seconds (user and system).
double processor_seconds(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string field;
  for (int i = 3; i < 14; ++i) fields >> field;  // state ... cmajflt
  double user = 0;
  double system = 0;
  fields >> user >> system;
  return (user + system) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

bool closed_by_server(tcp::socket& socket) {
  boost::system::error_code ec;
  std::array<char, 4096> sink{};
  for (int reads = 0; reads < 1000 && !ec; ++reads) socket.read_some(asio::buffer(sink), ec);
  return ec == asio::error::eof || ec == asio::error::connection_reset;
}

}  // namespace

TEST_CASE("a frame rate below 0.01 fps is refused, and streams go on", "[hardening]") {
  Daemon daemon;
  const HealthyStreams healthy(daemon);
  TcpClient hostile(daemon.tcp_port());
  for (const char* fps : {"1e-12", "5e-324", "0.009"}) {
    const json reply = reply_to_line(hostile, std::string(R"({"id":1,"op":"gait.stream","fps":)") + fps +
                                                  R"(,"characters":[{"humanoid":"Little"}]})" + "\n");
    CHECK(reply["error"]["code"] == "bad_request");
    CHECK(reply["error"]["field"] == "$.fps");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  healthy.check_kept_their_rate();
}

TEST_CASE("objects of many keys are refused at max_object_members in linear time, and streams go on", "[hardening]") {
  Daemon daemon;
  const HealthyStreams healthy(daemon);
  TcpClient hostile(daemon.tcp_port());
  const json reply = reply_to_line(hostile, object_of_keys(60000, "server.info"));
  CHECK(reply["error"]["code"] == "limit_exceeded");
  CHECK_THAT(reply["error"]["message"].get<std::string>(), Catch::Matchers::Contains("max_object_members (1024)"));
  CHECK(reply_to_line(hostile, object_of_keys(1000, "server.info"))["error"]["field"] == "$.k0");  // read, then refused as unknown

  // Two connections sending 80,000-key objects as fast as they are answered, while a third asks.
  const std::string many = object_of_keys(80000, "server.info");
  std::atomic<bool> done{false};
  std::vector<std::thread> floods;
  for (int i = 0; i < 2; ++i) {
    floods.emplace_back([&, port = daemon.tcp_port()] {
      TcpClient flood(port);
      while (!done) CHECK(reply_to_line(flood, many)["error"]["code"] == "limit_exceeded");
    });
  }
  TcpClient asking(daemon.tcp_port());
  for (int i = 0; i < 20; ++i) {
    CHECK(asking.call({{"id", i}, {"op", "server.info"}})["ok"] == true);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  done = true;
  for (std::thread& flood : floods) flood.join();
  healthy.check_kept_their_rate();
}

TEST_CASE("requests past max_request_values or max_request_depth are refused as over a limit", "[hardening]") {
  Daemon daemon({"--max-request-values", "1000", "--max-request-depth", "8"});
  TcpClient client(daemon.tcp_port());
  std::string values = R"({"id":1,"op":"server.info","x":[)";
  for (int i = 0; i < 1000; ++i) values += i == 0 ? "0" : ",0";
  const json too_many = reply_to_line(client, values + "]}\n");
  CHECK(too_many["error"]["code"] == "limit_exceeded");
  CHECK(too_many["id"].is_null());
  CHECK_THAT(too_many["error"]["message"].get<std::string>(), Catch::Matchers::Contains("max_request_values (1000)"));
  const json too_deep = reply_to_line(client, R"({"op":"server.info","x":[[[[[[[[0]]]]]]]]})" "\n");
  CHECK(too_deep["error"]["code"] == "limit_exceeded");
  CHECK_THAT(too_deep["error"]["message"].get<std::string>(), Catch::Matchers::Contains("max_request_depth (8)"));
  const json limits = client.call({{"id", 2}, {"op", "server.info"}})["result"]["limits"];
  CHECK(limits["max_request_values"] == 1000);
  CHECK(limits["max_request_depth"] == 8);
  CHECK(limits["max_object_members"] == 1024);
}

TEST_CASE("an operation named with JSON escapes is the operation: long work takes its turn, and streams go on",
          "[hardening][alone]") {
  Daemon daemon({"--threads", "2"});
  const HealthyStreams healthy(daemon);
  // Two crowds of characters of their own walks, the operation's name escaped.
  json crowd = json::array();
  for (int i = 0; i < (sanitized ? 200 : 800); ++i) crowd.push_back({{"humanoid", "Little"}, {"gait", {{"velocity", 3.0 + 0.004 * i}}}});
  json request = stream_request(1, crowd);
  request["frames"] = 1;
  std::string text = request.dump();
  text.replace(text.find("gait.stream"), 11, R"(gait.\u0073tream)");
  TcpClient first(daemon.tcp_port());
  TcpClient second(daemon.tcp_port());
  first.send(text + "\n");
  second.send(text + "\n");
  CHECK(first.read()["ok"] == true);
  CHECK(second.read()["ok"] == true);
  healthy.check_kept_their_rate();
}

TEST_CASE("a stream started in a pipelined batch is served, the batch answered in order", "[hardening]") {
  Daemon daemon;
  TcpClient client(daemon.tcp_port());
  std::string batch;
  for (int i = 0; i < 20; ++i) batch += json({{"id", i}, {"op", "humanoid.list"}}).dump() + "\n";
  json stream = stream_request(30);
  stream["id"] = 20;
  stream["frames"] = 3;
  batch += stream.dump() + "\n" + json({{"id", 21}, {"op", "server.info"}}).dump() + "\n";
  client.send(batch);
  int replies = 0;
  int frames = 0;
  while (replies < 22 || frames < 3) {
    const json message = client.read();
    if (message.contains("event")) {
      frames += message["event"] == "frame" ? 1 : 0;
      continue;
    }
    CHECK(message["id"] == replies);
    CHECK(message["ok"] == true);
    ++replies;
  }
}

TEST_CASE("a connection pipelining thousands of requests gets every reply in order, and streams go on", "[hardening][alone]") {
  Daemon daemon({"--threads", "2"});
  const HealthyStreams healthy(daemon);
  std::vector<std::thread> pipeliners;
  for (int c = 0; c < 2; ++c) {
    pipeliners.emplace_back([port = daemon.tcp_port()] {
      TcpClient client(port);
      std::string batch;
      for (int i = 0; i < pipelined_requests; ++i) {
        batch += json({{"id", i}, {"op", "humanoid.describe"}, {"humanoid", "Little"}}).dump() + "\n";
      }
      std::thread writer([&] { client.send(batch); });
      int in_order = 0;
      for (int i = 0; i < pipelined_requests; ++i) in_order += client.read()["id"] == i ? 1 : 0;
      writer.join();
      CHECK(in_order == pipelined_requests);
    });
  }
  for (std::thread& pipeliner : pipeliners) pipeliner.join();
  healthy.check_kept_their_rate();
}

// A new client, kept in `clients` (on one io_context: the test's own descriptors are limited too),
// and the reply to its humanoid.list numbered `id`.
json reply_to_new_client(asio::io_context& io, std::vector<std::unique_ptr<tcp::socket>>& clients, unsigned short port, int id) {
  clients.push_back(std::make_unique<tcp::socket>(io));
  clients.back()->connect({asio::ip::make_address("127.0.0.1"), port});
  asio::write(*clients.back(), asio::buffer(json({{"id", id}, {"op", "humanoid.list"}}).dump() + "\n"));
  asio::streambuf line;
  asio::read_until(*clients.back(), line, '\n');
  return json::parse(std::string(asio::buffers_begin(line.data()), asio::buffers_end(line.data())));
}

TEST_CASE("out of file descriptors, clients past the room get overloaded and the server does not spin", "[hardening]") {
  Daemon daemon({}, 128);  // max_connections 1024 by default: lowered to what 128 descriptors allow
  const HealthyStreams healthy(daemon);
  asio::io_context io;
  std::vector<std::unique_ptr<tcp::socket>> clients;
  int overloaded = 0;
  for (int i = 0; i < 150; ++i) {
    const json reply = reply_to_new_client(io, clients, daemon.tcp_port(), i);
    if (reply["ok"] == false) {
      CHECK(reply["error"]["code"] == "overloaded");
      ++overloaded;
    }
  }
  CHECK(overloaded >= 150 - (128 - 32) + 2);  // two of the room are the healthy streams'
  const double before = processor_seconds(daemon.pid());
  std::this_thread::sleep_for(std::chrono::seconds(1));
  CHECK(processor_seconds(daemon.pid()) - before < 0.3);  // two streams at 60 fps, no accept loop spinning
  clients.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  TcpClient after(daemon.tcp_port());
  CHECK(after.call({{"id", 1}, {"op", "server.info"}})["result"]["limits"]["max_connections"] == 128 - 32);
  healthy.check_kept_their_rate();
}

// The descriptors a process has open, from /proc.
int open_descriptors(pid_t pid) {
  int count = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd")) {
    ++count;
  }
  return count;
}

TEST_CASE("when the process runs out of descriptors below max_connections, each client is told overloaded and "
          "the accept loop does not spin", "[hardening]") {
  Daemon daemon;
  const HealthyStreams healthy(daemon);
  // The soft limit lowered under the running server (as `prlimit` does), so that accept fails with
  // EMFILE long before max_connections: room for eight more clients.
  rlimit original{};
  REQUIRE(prlimit(daemon.pid(), RLIMIT_NOFILE, nullptr, &original) == 0);
  const rlimit lowered{static_cast<rlim_t>(open_descriptors(daemon.pid()) + 8), original.rlim_max};
  REQUIRE(prlimit(daemon.pid(), RLIMIT_NOFILE, &lowered, nullptr) == 0);
  asio::io_context io;
  std::vector<std::unique_ptr<tcp::socket>> clients;
  int served = 0;
  int told_why = 0;
  for (int i = 0; i < 40; ++i) {
    const json reply = reply_to_new_client(io, clients, daemon.tcp_port(), i);
    if (reply["ok"] == true) {
      ++served;
    } else if (reply["error"]["code"] == "overloaded" &&
               reply["error"]["message"].get<std::string>().find("file descriptors") != std::string::npos) {
      ++told_why;
    }
  }
  CHECK(served >= 1);
  CHECK(served <= 8 + 2);  // and any descriptor the server had open for a moment when they were counted
  CHECK(served + told_why == 40);
  const double before = processor_seconds(daemon.pid());
  std::this_thread::sleep_for(std::chrono::seconds(1));
  CHECK(processor_seconds(daemon.pid()) - before < 0.3);  // two streams at 60 fps, no accept loop spinning
  // The limit back before the served clients' sessions end: UndefinedBehaviorSanitizer checks an
  // object's type through a pipe it opens, and with no descriptor left takes a live session for a
  // bad one as it is destroyed.
  REQUIRE(prlimit(daemon.pid(), RLIMIT_NOFILE, &original, nullptr) == 0);
  clients.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  TcpClient after(daemon.tcp_port());
  CHECK(after.call({{"id", 1}, {"op", "server.info"}})["ok"] == true);
  CHECK_THAT(get(daemon.http_port(), "/metrics").body(), !Catch::Matchers::Contains("strider_connections_refused_total 0\n"));
  healthy.check_kept_their_rate();
}

TEST_CASE("past the memory budget new streams are overloaded, running ones keep going, and /metrics shows it",
          "[hardening]") {
  // Some six streams of the crowd fit in the budget (a walk holds some 20 KB).
  const std::string budget = sanitized ? "8000000" : "40000000";
  const int crowd_size = sanitized ? 60 : 300;
  Daemon daemon({"--max-memory-bytes", budget});
  const HealthyStreams healthy(daemon);
  TcpClient client(daemon.tcp_port());
  json crowd = json::array();
  for (int i = 0; i < crowd_size; ++i) crowd.push_back({{"humanoid", "Little"}, {"gait", {{"velocity", 3.0 + 0.004 * i}}}});
  json request = stream_request(1, crowd);
  std::vector<std::uint32_t> started;
  json refused;
  for (int i = 0; i < 40 && refused.is_null(); ++i) {
    request["id"] = i;
    const json reply = client.call_past_frames(request);
    if (reply["ok"] == true) {
      started.push_back(reply["result"]["stream"]);
    } else {
      refused = reply;
    }
  }
  REQUIRE_FALSE(refused.is_null());
  CHECK(refused["error"]["code"] == "overloaded");
  CHECK_FALSE(started.empty());
  const std::string metrics = get(daemon.http_port(), "/metrics").body();
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_memory_budget_bytes " + budget));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_requests_total{op=\"gait.stream\",outcome=\"overloaded\"}"));
  CHECK_THAT(metrics, !Catch::Matchers::Contains("strider_stream_memory_bytes 0\n"));
  // Brief requests are still answered; a stopped stream frees its room.
  CHECK(client.call_past_frames({{"id", "list"}, {"op", "humanoid.list"}})["ok"] == true);
  CHECK(client.call_past_frames({{"id", "stop"}, {"op", "stream.stop"}, {"stream", started.front()}})["ok"] == true);
  request["id"] = "again";
  CHECK(client.call_past_frames(request)["ok"] == true);
  healthy.check_kept_their_rate();
}

TEST_CASE("text that is no request is answered with a null id, a NUL byte included", "[hardening]") {
  Daemon daemon;
  TcpClient client(daemon.tcp_port());
  const json cut = reply_to_line(client, R"({"id":7,"op":"server.info",)" "\n");
  CHECK(cut["error"]["code"] == "bad_json");
  CHECK(cut["id"].is_null());
  std::string with_nul = R"({"id":8,"op":"server.info"})";
  with_nul += '\0';
  with_nul += "{\"whatever\": 1}\n";
  const json nul = reply_to_line(client, with_nul);
  CHECK(nul["error"]["code"] == "bad_json");
  CHECK(nul["id"].is_null());
  CHECK_THAT(nul["error"]["message"].get<std::string>(), Catch::Matchers::Contains("NUL"));
  CHECK(client.call({{"id", 9}, {"op", "server.info"}})["id"] == 9);
}

TEST_CASE("a stream number past 32 bits names no stream, and the stream it would cut to goes on", "[hardening]") {
  Daemon daemon;
  TcpClient client(daemon.tcp_port());
  const json started = client.call(stream_request(30));
  const std::uint64_t id = started["result"]["stream"];
  const json stop = client.call_past_frames({{"id", 1}, {"op", "stream.stop"}, {"stream", id + (std::uint64_t{1} << 32)}});
  CHECK(stop["error"]["code"] == "not_found");
  CHECK(stop["error"]["field"] == "$.stream");
  int frames = 0;
  for (int i = 0; i < 5; ++i) frames += client.read()["event"] == "frame" ? 1 : 0;
  CHECK(frames == 5);
}

TEST_CASE("a humanoid with joints beyond 1e9 units is refused, and nothing is loaded", "[hardening]") {
  Daemon daemon;
  TcpClient client(daemon.tcp_port());
  const std::string far =
      "<Humanoid><name>Far</name><Joint name=\"HumanoidRoot\" center=\"0 1e308 0\">"
      "<Joint name=\"skullbase\" center=\"0 -1e308 0\"/></Joint></Humanoid>";
  const json reply = client.call({{"id", 1}, {"op", "humanoid.load"}, {"name", "Far"}, {"xml", far}});
  CHECK(reply["error"]["code"] == "bad_request");
  CHECK(reply["error"]["field"] == "$.xml");
  CHECK(client.call({{"id", 2}, {"op", "humanoid.list"}})["result"]["humanoids"].size() == 1);
}

TEST_CASE("a WebSocket message over max_message_bytes gets limit_exceeded, and the connection goes on", "[hardening]") {
  Daemon daemon({"--max-message-bytes", "1000"});
  const HealthyStreams healthy(daemon);
  WebSocketClient client(daemon.http_port());
  const json reply = client.call({{"id", 1}, {"op", "server.info"}, {"pad", std::string(5000, 'x')}});
  CHECK(reply["error"]["code"] == "limit_exceeded");
  CHECK(reply["id"].is_null());
  CHECK(client.call({{"id", 2}, {"op", "server.info"}})["id"] == 2);
  healthy.check_kept_their_rate();
}

TEST_CASE("HEAD answers without a body and keeps the connection, and other methods get 405 with Allow", "[hardening]") {
  Daemon daemon;
  asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect({asio::ip::make_address("127.0.0.1"), daemon.http_port()});
  beast::flat_buffer buffer;
  for (const http::verb verb : {http::verb::head, http::verb::get, http::verb::post, http::verb::get}) {
    http::request<http::string_body> request{verb, "/livez", 11};
    request.set(http::field::host, "127.0.0.1");
    request.prepare_payload();
    http::write(stream, request);
    http::response_parser<http::string_body> parser;
    parser.skip(verb == http::verb::head);  // a HEAD's reply has a length but no body
    http::read(stream, buffer, parser);
    const auto& response = parser.get();
    CHECK(response.keep_alive());
    if (verb == http::verb::post) {
      CHECK(response.result() == http::status::method_not_allowed);
      CHECK(response[http::field::allow] == "GET, HEAD");
    } else {
      CHECK(response.result() == http::status::ok);
      CHECK(response[http::field::content_length] == "3");
      CHECK(response.body() == (verb == http::verb::head ? "" : "ok\n"));
    }
  }
}

TEST_CASE("an unknown operation's long name is not echoed back whole", "[hardening]") {
  Daemon daemon;
  TcpClient client(daemon.tcp_port());
  const json reply = client.call({{"id", 1}, {"op", std::string(800000, 'o')}});
  CHECK(reply["error"]["code"] == "unknown_op");
  CHECK(reply.dump().size() < 300);
  const json field = client.call({{"id", 2}, {"op", "server.info"}, {std::string(100000, 'k'), 1}});
  CHECK(field["error"]["code"] == "bad_request");
  CHECK(field.dump().size() < 400);
}

TEST_CASE("256 stream.update requests on one character are answered, and streams go on", "[hardening][alone]") {
  Daemon daemon;
  const HealthyStreams healthy(daemon);
  TcpClient client(daemon.tcp_port());
  const std::uint64_t id = client.call(stream_request(30))["result"]["stream"];
  for (int i = 0; i < 256; ++i) {
    const json reply = client.call_past_frames(
        {{"id", i}, {"op", "stream.update"}, {"stream", id}, {"gait", {{"velocity", 3.0 + 0.01 * (i % 50)}}}});
    REQUIRE(reply["ok"] == true);
  }
  const json one_more = client.call_past_frames({{"id", "more"}, {"op", "stream.update"}, {"stream", id}, {"gait", {{"velocity", 3.0}}}});
  CHECK(one_more["error"]["code"] == "limit_exceeded");
  healthy.check_kept_their_rate();
}

TEST_CASE("HTTP connections count among max_connections, and a slow header is cut off", "[hardening]") {
  Daemon daemon({"--max-connections", "40", "--header-timeout", "1"});
  const HealthyStreams healthy(daemon);
  asio::io_context io;
  std::vector<std::unique_ptr<tcp::socket>> slow;
  for (int i = 0; i < 45; ++i) {
    slow.push_back(std::make_unique<tcp::socket>(io));
    slow.back()->connect({asio::ip::make_address("127.0.0.1"), daemon.http_port()});
    asio::write(*slow.back(), asio::buffer(std::string("GET /livez HTTP/1.1\r\nHost: x\r\n")));  // never ends
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  TcpClient refused(daemon.tcp_port());
  CHECK(refused.read()["error"]["code"] == "overloaded");
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  int closed = 0;
  for (auto& socket : slow) closed += closed_by_server(*socket) ? 1 : 0;
  CHECK(closed == 45);  // the first 38 after the header timeout, the rest at once with a 503
  TcpClient later(daemon.tcp_port());
  CHECK(later.call({{"id", 1}, {"op", "server.info"}})["ok"] == true);
  healthy.check_kept_their_rate();
}
