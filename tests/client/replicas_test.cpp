// Replicas of striderd behind nginx, configured by docker/nginx.conf: a stream through nginx
// outlives the replica that served it, and a rolling restart loses no frame and no request.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "../daemon.h"
#include "../server/striderd_clients.h"
#include "strider/client/client.h"

using namespace strider::client;
using strider::testing::Daemon;
using strider::testing::free_port;

namespace {

bool accepts(unsigned short port) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::socket socket(io);
  boost::system::error_code ec;
  socket.connect({boost::asio::ip::make_address("127.0.0.1"), port}, ec);
  return !ec;
}

// Debian's nginx on a free loopback port with docker/nginx.conf, its upstream the replicas' HTTP
// ports; stopped (SIGTERM: at once, its connections closed) when it goes out of scope.
class Nginx {
 public:
  explicit Nginx(const std::vector<std::unique_ptr<Daemon>>& replicas)
      : directory_(std::filesystem::temp_directory_path() / ("strider_nginx_" + std::to_string(getpid()))),
        port_(free_port()) {
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
    std::filesystem::copy_file(NGINX_CONF, directory_ / "nginx.conf");
    std::ofstream upstream(directory_ / "replicas.conf");
    upstream << "upstream striderd {\n";
    for (const auto& replica : replicas) {
      upstream << "  server 127.0.0.1:" << replica->http_port() << " max_fails=0;\n";
    }
    upstream << "}\n";
    // The name docker/nginx.conf proxies to: that upstream.
    upstream << "map $host $striderd {\n  default striderd;\n}\n";
    upstream.close();
    std::ofstream(directory_ / "listen.conf") << "listen 127.0.0.1:" << port_ << ";\n";
    pid_ = fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      const std::string prefix = directory_.string() + "/";
      const std::string conf = (directory_ / "nginx.conf").string();
      execl(NGINX, NGINX, "-p", prefix.c_str(), "-c", conf.c_str(), "-g", "daemon off;", static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 200 && !accepts(port_); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
    REQUIRE(accepts(port_));
  }
  ~Nginx() {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    std::filesystem::remove_all(directory_);
  }
  Nginx(const Nginx&) = delete;
  Nginx& operator=(const Nginx&) = delete;

  unsigned short port() const { return port_; }

 private:
  std::filesystem::path directory_;
  unsigned short port_;
  pid_t pid_ = -1;
};

// The replica whose /metrics counts a running stream, of those that are not `gone`.
std::size_t streaming_replica(const std::vector<std::unique_ptr<Daemon>>& replicas, std::size_t gone = SIZE_MAX) {
  for (std::size_t i = 0; i < replicas.size(); ++i) {
    if (i == gone) continue;
    const std::string metrics = strider::testing::get(replicas[i]->http_port(), "/metrics").body();
    if (metrics.find("\nstrider_streams 1\n") != std::string::npos) return i;
  }
  FAIL("no replica streams");
  return gone;
}

// The frames of an unbroken stream of `request`, straight from a replica.
std::map<std::uint64_t, Frame> unbroken_frames(const Daemon& replica, const Json& request, const Json& humanoids = Json::object()) {
  std::map<std::uint64_t, Frame> frames;
  Stream direct(Endpoint{"127.0.0.1", replica.http_port(), Transport::websocket}, request, 50, FrameDecoding::poses, humanoids);
  while (auto frame = direct.next()) frames[frame->seq] = *frame;
  return frames;
}

// Frames 0, 1, 2, ... each as in the unbroken stream.
void check_unbroken(const std::vector<Frame>& seen, const std::map<std::uint64_t, Frame>& unbroken) {
  REQUIRE(seen.size() == unbroken.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    CHECK(seen[i].seq == i);
    const Frame& same = unbroken.at(seen[i].seq);
    REQUIRE(seen[i].characters.size() == same.characters.size());
    for (std::size_t c = 0; c < same.characters.size(); ++c) {
      CHECK(seen[i].characters[c].root == same.characters[c].root);
      CHECK(seen[i].characters[c].rotations == same.characters[c].rotations);
    }
  }
}

Json crowd(int count) {
  Json characters = Json::array();
  for (int c = 0; c < count; ++c) {
    characters.push_back({{"humanoid", "Little"}, {"start", {3.0 * c, 0}}, {"gait", {{"velocity", 3.0 + 0.5 * c}}}});
  }
  return characters;
}

}  // namespace

TEST_CASE("a stream through nginx resumes on another replica when its replica is lost", "[client][replicas]") {
  std::vector<std::unique_ptr<Daemon>> replicas;
  for (int i = 0; i < 3; ++i) replicas.push_back(std::make_unique<Daemon>());
  const Nginx nginx(replicas);
  // 20 fps: a tick would have to be 50 ms late to drop a frame, so every frame is expected.
  const Json request = {{"fps", 20}, {"frames", 60}, {"encoding", "binary"}, {"characters", crowd(3)}};
  const auto unbroken = unbroken_frames(*replicas[0], request);
  REQUIRE(unbroken.size() == 60);

  Stream stream(Endpoint{"127.0.0.1", nginx.port(), Transport::websocket}, request);
  std::vector<Frame> seen;
  for (int i = 0; i < 20; ++i) seen.push_back(*stream.next());
  const std::size_t lost = streaming_replica(replicas);
  kill(replicas[lost]->pid(), SIGKILL);  // a lost server: no shutdown, no last word
  while (stream.reconnects() == 0 || seen.size() < 25) seen.push_back(*stream.next());
  CHECK(streaming_replica(replicas, lost) != lost);
  while (auto frame = stream.next()) seen.push_back(*frame);

  CHECK(stream.reconnects() == 1);
  check_unbroken(seen, unbroken);
}

TEST_CASE("a stream of an uploaded humanoid resumes on a replica that lacked it, which it loads there", "[client][replicas]") {
  std::vector<std::unique_ptr<Daemon>> replicas;
  for (int i = 0; i < 3; ++i) replicas.push_back(std::make_unique<Daemon>());
  const Nginx nginx(replicas);
  std::ifstream file(LITTLE_XML);
  const std::string little((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  // The Little's file, in its own frame, under a name no replica has: humanoid.load's fields.
  const Json humanoids = {{"Uploaded", {{"xml", little}, {"frame", {{"up", "-z"}, {"forward", "+x"}}}}}};
  Json characters = crowd(2);
  for (Json& character : characters) character["humanoid"] = "Uploaded";
  const Json request = {{"fps", 20}, {"frames", 40}, {"encoding", "binary"}, {"characters", characters}};
  const Daemon elsewhere;
  const auto unbroken = unbroken_frames(elsewhere, request, humanoids);

  Stream stream(Endpoint{"127.0.0.1", nginx.port(), Transport::websocket}, request, 50, FrameDecoding::poses, humanoids);
  std::vector<Frame> seen;
  for (int i = 0; i < 10; ++i) seen.push_back(*stream.next());
  const std::size_t lost = streaming_replica(replicas);
  kill(replicas[lost]->pid(), SIGKILL);
  while (stream.reconnects() == 0 || seen.size() < 15) seen.push_back(*stream.next());
  const std::size_t resumed = streaming_replica(replicas, lost);
  Client check(Endpoint{"127.0.0.1", replicas[resumed]->tcp_port(), Transport::tcp});
  const auto held = check.humanoids();
  REQUIRE(held.size() == 2);  // the Little, and the stream's humanoid it loaded there
  CHECK(held[1].name == "Uploaded");
  CHECK(held[1].identity == held[0].identity);  // the same model as the embedded Little
  while (auto frame = stream.next()) seen.push_back(*frame);
  CHECK(stream.reconnects() == 1);
  check_unbroken(seen, unbroken);
}

TEST_CASE("a rolling restart behind nginx loses no frame of a stream and leaves no request unanswered", "[client][replicas]") {
  std::vector<std::vector<std::string>> ports;
  std::vector<std::unique_ptr<Daemon>> replicas;
  for (int i = 0; i < 3; ++i) {
    ports.push_back({"--port", std::to_string(free_port()), "--http-port", std::to_string(free_port())});
    replicas.push_back(std::make_unique<Daemon>(ports.back()));
  }
  const Nginx nginx(replicas);
  const Endpoint through_nginx{"127.0.0.1", nginx.port(), Transport::websocket};
  const Json request = {{"fps", 20}, {"frames", 160}, {"encoding", "binary"}, {"characters", crowd(2)}};
  const auto unbroken = unbroken_frames(*replicas[0], request);

  std::vector<Frame> seen;
  std::size_t stream_reconnects = 0;
  std::thread streaming([&] {
    Stream stream(through_nginx, request);
    while (auto frame = stream.next()) seen.push_back(*frame);
    stream_reconnects = stream.reconnects();
  });
  std::atomic<bool> restarting = true;
  std::uint64_t answered = 0;
  std::vector<std::string> failures;
  std::size_t ik_reconnects = 0;
  std::thread solving([&] {
    Client client(through_nginx);
    while (restarting) {
      try {
        if (client.solve_ik("Little", "left_arm", {1.1, 5.8, 1.4}).reached) ++answered;
      } catch (const std::exception& error) {
        failures.emplace_back(error.what());
      }
    }
    ik_reconnects = client.reconnects();
  });

  // Each replica in turn: SIGTERM, and a new one on its ports, ready (listening) before the next.
  for (std::size_t i = 0; i < replicas.size(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    CHECK(replicas[i]->stop() == 0);
    replicas[i] = std::make_unique<Daemon>(ports[i]);
    REQUIRE(strider::testing::get(replicas[i]->http_port(), "/readyz").result_int() == 200);
  }
  restarting = false;
  solving.join();
  streaming.join();

  CHECK(failures.empty());
  CHECK(answered > 100);
  CHECK(ik_reconnects >= 1);
  CHECK(stream_reconnects >= 1);
  check_unbroken(seen, unbroken);
}
