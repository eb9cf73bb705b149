// Runs the real striderd on free loopback ports and talks to it over TCP, HTTP and WebSocket.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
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

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

// A striderd child process on free ports; SIGTERM and a wait when it goes out of scope.
class Daemon {
 public:
  explicit Daemon(std::vector<std::string> extra = {}) {
    int out[2];
    REQUIRE(pipe(out) == 0);
    pid_ = fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      std::vector<std::string> args = {STRIDERD, "--port", "0", "--log-level", "error"};
      args.insert(args.end(), extra.begin(), extra.end());
      std::vector<char*> argv;
      for (std::string& arg : args) argv.push_back(arg.data());
      argv.push_back(nullptr);
      execv(STRIDERD, argv.data());
      _exit(127);
    }
    close(out[1]);
    output_ = fdopen(out[0], "r");
    char line[256] = {};
    REQUIRE(std::fgets(line, sizeof line, output_) != nullptr);
    unsigned tcp = 0;
    unsigned web = 0;
    REQUIRE(std::sscanf(line, "striderd listening tcp=127.0.0.1:%u http=127.0.0.1:%u", &tcp, &web) == 2);
    tcp_port_ = static_cast<unsigned short>(tcp);
    http_port_ = static_cast<unsigned short>(web);
  }
  ~Daemon() {
    if (pid_ > 0) stop();
    if (output_ != nullptr) std::fclose(output_);
  }

  // SIGTERM; the exit status, or -1 if it did not exit within `patience`.
  int stop(std::chrono::milliseconds patience = std::chrono::milliseconds(5000)) {
    kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + patience;
    int status = 0;
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        pid_ = -1;
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  unsigned short tcp_port() const { return tcp_port_; }
  unsigned short http_port() const { return http_port_; }

 private:
  pid_t pid_ = -1;
  FILE* output_ = nullptr;
  unsigned short tcp_port_ = 0;
  unsigned short http_port_ = 0;
};

class TcpClient {
 public:
  explicit TcpClient(unsigned short port) : socket_(io_) { socket_.connect({asio::ip::make_address("127.0.0.1"), port}); }
  void send(const std::string& text) { asio::write(socket_, asio::buffer(text)); }
  json read() {
    const std::size_t n = asio::read_until(socket_, buffer_, '\n');
    std::string line(asio::buffers_begin(buffer_.data()), asio::buffers_begin(buffer_.data()) + static_cast<std::ptrdiff_t>(n));
    buffer_.consume(n);
    return json::parse(line);
  }
  json call(const json& request) {
    send(request.dump() + "\n");
    return read();
  }

 private:
  asio::io_context io_;
  tcp::socket socket_;
  asio::streambuf buffer_;
};

class WebSocketClient {
 public:
  explicit WebSocketClient(unsigned short port) : ws_(io_) {
    beast::get_lowest_layer(ws_).connect({asio::ip::make_address("127.0.0.1"), port});
    ws_.handshake("127.0.0.1", "/ws");
  }
  json call(const json& request) {
    ws_.text(true);
    ws_.write(asio::buffer(request.dump()));
    beast::flat_buffer buffer;
    ws_.read(buffer);
    return json::parse(beast::buffers_to_string(buffer.data()));
  }
  websocket::stream<beast::tcp_stream>& stream() { return ws_; }

 private:
  asio::io_context io_;
  websocket::stream<beast::tcp_stream> ws_;
};

http::response<http::string_body> get(unsigned short port, const std::string& target) {
  asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect({asio::ip::make_address("127.0.0.1"), port});
  http::request<http::empty_body> request{http::verb::get, target, 11};
  request.set(http::field::host, "127.0.0.1");
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(stream, buffer, response);
  return response;
}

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
  CHECK(get(daemon.http_port(), "/livez").result() == http::status::ok);
  CHECK(get(daemon.http_port(), "/readyz").result() == http::status::ok);
  CHECK(get(daemon.http_port(), "/nothing").result() == http::status::not_found);
  const std::string metrics = get(daemon.http_port(), "/metrics").body();
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_requests_total{op=\"server.info\",outcome=\"ok\"} 1"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_requests_total{op=\"humanoid.describe\",outcome=\"not_found\"} 1"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_request_duration_seconds_count 2"));
  CHECK_THAT(metrics, Catch::Matchers::Contains("strider_connections 1"));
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
    file << "<Humanoid><name>Stick</name><Joint name=\"HumanoidRoot\" center=\"0 1 0\">"
            "<Joint name=\"skullbase\" center=\"0 1.7 0\"/></Joint></Humanoid>\n";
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
