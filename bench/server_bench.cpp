// bench_server: striderd over loopback. Starts its own striderd on free ports and stops it. The
// figures: ik.solve requests per second over one pipelining TCP connection and over one pipelining
// WebSocket, and the unloaded TCP round trip (p50, p99). Streams are not served yet.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast.hpp>

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

constexpr int window = 256;         // requests in flight while pipelining
constexpr int pipelined = 100000;   // requests per throughput run
constexpr int round_trips = 5000;   // requests of the latency run
constexpr const char* request =
    R"({"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[0.9,5.0,1.2]},"swivel":{"mode":"closest","angle":0.1}})";

struct Daemon {
  pid_t pid = -1;
  unsigned short tcp_port = 0;
  unsigned short http_port = 0;

  Daemon() {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    pid = fork();
    if (pid == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      execl(STRIDERD, STRIDERD, "--port", "0", "--log-level", "error", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    FILE* output = fdopen(out[0], "r");
    char line[256] = {};
    unsigned tcp = 0;
    unsigned web = 0;
    if (std::fgets(line, sizeof line, output) == nullptr ||
        std::sscanf(line, "striderd listening tcp=127.0.0.1:%u http=127.0.0.1:%u", &tcp, &web) != 2) {
      throw std::runtime_error("striderd did not start");
    }
    tcp_port = static_cast<unsigned short>(tcp);
    http_port = static_cast<unsigned short>(web);
  }
  ~Daemon() {
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
  }
};

// Requests per second with `window` requests kept in flight on one connection.
double tcp_throughput(unsigned short port) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect({asio::ip::make_address("127.0.0.1"), port});
  socket.set_option(tcp::no_delay(true));
  std::string burst;
  for (int i = 0; i < window; ++i) burst.append(request).push_back('\n');
  std::vector<char> chunk(1 << 20);
  const auto start = Clock::now();
  int sent = 0;
  int answered = 0;
  while (answered < pipelined) {
    if (sent - answered < window / 2 && sent < pipelined) {
      asio::write(socket, asio::buffer(burst));
      sent += window;
    }
    const std::size_t n = socket.read_some(asio::buffer(chunk));
    answered += static_cast<int>(std::count(chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(n), '\n'));
  }
  return answered / std::chrono::duration<double>(Clock::now() - start).count();
}

double ws_throughput(unsigned short port) {
  asio::io_context io;
  beast::websocket::stream<beast::tcp_stream> ws(io);
  beast::get_lowest_layer(ws).connect({asio::ip::make_address("127.0.0.1"), port});
  ws.handshake("127.0.0.1", "/ws");
  ws.text(true);
  const auto start = Clock::now();
  int sent = 0;
  int answered = 0;
  beast::flat_buffer buffer;
  while (answered < pipelined / 4) {
    while (sent - answered < window && sent < pipelined / 4) {
      ws.write(asio::buffer(std::string_view(request)));
      ++sent;
    }
    ws.read(buffer);
    buffer.consume(buffer.size());
    ++answered;
  }
  return answered / std::chrono::duration<double>(Clock::now() - start).count();
}

// Round trips of one request at a time, in microseconds, sorted.
std::vector<double> tcp_round_trips(unsigned short port) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect({asio::ip::make_address("127.0.0.1"), port});
  socket.set_option(tcp::no_delay(true));
  const std::string line = std::string(request) + "\n";
  asio::streambuf buffer;
  std::vector<double> us;
  for (int i = 0; i < round_trips; ++i) {
    const auto start = Clock::now();
    asio::write(socket, asio::buffer(line));
    const std::size_t n = asio::read_until(socket, buffer, '\n');
    buffer.consume(n);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  std::sort(us.begin(), us.end());
  return us;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

int main() {
  const Daemon daemon;
  std::vector<double> tcp_rates;
  std::vector<double> ws_rates;
  for (int run = 0; run < 3; ++run) {
    tcp_rates.push_back(tcp_throughput(daemon.tcp_port));
    ws_rates.push_back(ws_throughput(daemon.http_port));
  }
  const std::vector<double> latency = tcp_round_trips(daemon.tcp_port);
  const double p50 = latency[latency.size() / 2];
  const double p99 = latency[latency.size() * 99 / 100];
  std::printf("ik.solve over TCP, one connection, %d in flight: %.0f requests/s (median of 3 runs of %d)\n", window,
              median(tcp_rates), pipelined);
  std::printf("ik.solve over WebSocket, one connection, %d in flight: %.0f requests/s (median of 3 runs of %d)\n",
              window, median(ws_rates), pipelined / 4);
  std::printf("ik.solve over TCP one at a time: p50 %.1f us, p99 %.1f us over %d round trips\n", p50, p99, round_trips);
  std::printf("figure tcp_ik_req_per_s %.0f requests/s\n", median(tcp_rates));
  std::printf("figure tcp_ik_p50_us %.1f us\n", p50);
  std::printf("figure tcp_ik_p99_us %.1f us\n", p99);
  std::printf("figure ws_ik_req_per_s %.0f requests/s\n", median(ws_rates));
}
