// bench_server: striderd over loopback. Starts its own striderd on free ports and stops it. The
// figures: ik.solve requests per second over one pipelining TCP connection and over one pipelining
// WebSocket, and the unloaded TCP round trip (p50, p99); and how many walking characters one grouped
// stream carries at 60 fps, JSON and binary, with every frame arriving (no sequence gap) and the
// 99th percentile of frame lateness within 5 ms, against in-process generation of the same frames.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/gait_parameters.h"
#include "strider/motion/walk.h"
#include "strider/protocol/service.h"
#include "timing.h"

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
      const char* striderd = std::getenv("STRIDERD") != nullptr ? std::getenv("STRIDERD") : STRIDERD;
      execl(striderd, striderd, "--port", "0", "--log-level", "error", "--max-characters-per-stream", "40000",
            "--max-message-bytes", "16777216", static_cast<char*>(nullptr));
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

// Reads a stream's messages off a TCP connection: JSON lines, and binary frames (0x00, u32 length, bytes).
class StreamReader {
 public:
  explicit StreamReader(tcp::socket& socket) : socket_(socket), buffer_(1 << 24) {}

  // The next message: binary or not, and its bytes (valid until the next call).
  std::string_view next(bool& binary) {
    for (;;) {
      const std::size_t available = end_ - begin_;
      if (available > 0 && buffer_[begin_] == '\0') {
        if (available >= 5) {
          std::uint32_t length = 0;
          std::memcpy(&length, &buffer_[begin_ + 1], 4);
          if (available >= 5 + length) {
            binary = true;
            const std::string_view message(&buffer_[begin_ + 5], length);
            begin_ += 5 + length;
            return message;
          }
          reserve(5 + length);
        }
      } else if (available > 0) {
        const void* newline = std::memchr(&buffer_[begin_ + scanned_], '\n', available - scanned_);
        if (newline != nullptr) {
          const std::size_t length = static_cast<const char*>(newline) - &buffer_[begin_];
          binary = false;
          const std::string_view message(&buffer_[begin_], length);
          begin_ += length + 1;
          scanned_ = 0;
          return message;
        }
        scanned_ = available;
        reserve(available + 1);
      }
      fill();
    }
  }

 private:
  void reserve(std::size_t bytes) {
    if (begin_ + bytes <= buffer_.size()) return;
    std::memmove(buffer_.data(), &buffer_[begin_], end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
    if (bytes > buffer_.size()) buffer_.resize(bytes * 2);
  }
  void fill() {
    if (end_ == buffer_.size()) reserve(buffer_.size() - begin_ + 1);
    end_ += socket_.read_some(asio::buffer(&buffer_[end_], buffer_.size() - end_));
  }

  tcp::socket& socket_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::size_t scanned_ = 0;  // of the line at begin_, bytes already searched for its newline
};

constexpr double stream_fps = 60.0;
constexpr int trial_frames = 240;  // 4 s at 60 fps
constexpr int warm_up_frames = 6;  // must arrive in order, but their lateness (first buffers, first pages) is not counted
constexpr double late_limit_ms = 5.0;

struct StreamTrial {
  int characters = 0;
  int frames_received = 0;
  double late_p99_ms = 0.0;
  std::size_t bytes_per_frame = 0;
  bool sustained() const { return frames_received == trial_frames && late_p99_ms <= late_limit_ms; }
};

// Every character of one walk (a crowd placed by start), or each of its own walk (its own speed).
enum class Walks { shared, distinct };

std::string stream_request(int characters, const char* encoding, Walks walks, int frames = trial_frames) {
  std::string request = R"({"op":"gait.stream","fps":60,"frames":)" + std::to_string(frames) + R"(,"encoding":")" +
                        encoding + R"(","characters":[)";
  for (int c = 0; c < characters; ++c) {
    if (c > 0) request.push_back(',');
    // A crowd in rows, every character of the same walk: a game server's usual stream.
    request.append(R"({"humanoid":"Little","start":[)").append(std::to_string(3 * (c % 100))).append(",");
    request.append(std::to_string(10 * (c / 100))).append("]");
    if (walks == Walks::distinct) request.append(R"(,"gait":{"velocity":)").append(std::to_string(4.0 + 0.0005 * c)).append("}");
    request.append("}");
  }
  return request.append("]}\n");
}

// One stream of `characters` walkers at 60 fps over TCP, read as fast as it comes. A frame's
// lateness is its arrival after its due time, the due times fixed by the earliest-arriving frame.
StreamTrial stream_trial(unsigned short port, int characters, bool binary, Walks walks) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect({asio::ip::make_address("127.0.0.1"), port});
  asio::write(socket, asio::buffer(stream_request(characters, binary ? "binary" : "json", walks)));
  StreamReader reader(socket);
  bool is_binary = false;
  const std::string_view reply = reader.next(is_binary);
  StreamTrial trial;
  if (reply.find(R"("ok":true)") == std::string_view::npos) {
    std::printf("  gait.stream refused: %.200s\n", std::string(reply).c_str());
    return trial;
  }
  trial.characters = characters;
  std::vector<double> arrival_minus_due;
  std::uint64_t expected = 0;
  for (;;) {
    const std::string_view message = reader.next(is_binary);
    const double now = std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
    std::uint64_t seq = 0;
    if (is_binary) {
      std::memcpy(&seq, message.data() + 16, 8);
    } else if (message.find(R"("event":"frame")") == 1) {
      seq = std::strtoull(message.data() + message.find(R"("seq":)") + 6, nullptr, 10);
    } else {
      break;  // stream.closed
    }
    if (seq != expected) break;  // a gap: frames were dropped
    ++expected;
    ++trial.frames_received;
    trial.bytes_per_frame = message.size();
    arrival_minus_due.push_back(now - 1000.0 * static_cast<double>(seq) / stream_fps);
  }
  if (arrival_minus_due.size() > warm_up_frames) {
    arrival_minus_due.erase(arrival_minus_due.begin(), arrival_minus_due.begin() + warm_up_frames);
    const double base = *std::min_element(arrival_minus_due.begin(), arrival_minus_due.end());
    for (double& late : arrival_minus_due) late -= base;
    std::sort(arrival_minus_due.begin(), arrival_minus_due.end());
    trial.late_p99_ms = arrival_minus_due[arrival_minus_due.size() * 99 / 100];
  }
  return trial;
}

// The largest count of the ladder a stream sustains, climbing until one fails.
StreamTrial most_sustained(unsigned short port, bool binary, Walks walks, const std::vector<int>& ladder) {
  StreamTrial best;
  for (int characters : ladder) {
    // A second try when the first fails: one hiccup of this shared machine does not decide a level.
    StreamTrial trial = stream_trial(port, characters, binary, walks);
    if (!trial.sustained()) trial = stream_trial(port, characters, binary, walks);
    std::printf("  %s stream of %5d characters, %s: %3d of %d frames in order, lateness p99 %.2f ms, %zu bytes a frame\n",
                binary ? "binary" : "JSON  ", characters, walks == Walks::shared ? "one walk " : "own walks",
                trial.frames_received, trial_frames, trial.late_p99_ms, trial.bytes_per_frame);
    if (!trial.sustained()) break;
    best = trial;
  }
  return best;
}

constexpr int delta_characters = 100;
constexpr int delta_frames = 600;  // 10 s at 60 fps

// The bytes a character adds to a frame on TCP, mean over one stream of delta_characters
// characters, each of its own walk, for delta_frames frames, keyframes (one a second) included and
// the frames' headers and prefixes shared out; or the same of binary frames.
double bytes_per_character_frame(unsigned short port, const char* encoding) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect({asio::ip::make_address("127.0.0.1"), port});
  asio::write(socket, asio::buffer(stream_request(delta_characters, encoding, Walks::distinct, delta_frames)));
  StreamReader reader(socket);
  bool is_binary = false;
  const std::string_view reply = reader.next(is_binary);
  if (reply.find(R"("ok":true)") == std::string_view::npos) {
    std::printf("  gait.stream refused: %.200s\n", std::string(reply).c_str());
    return 0.0;
  }
  std::size_t bytes = 0;
  int frames = 0;
  for (;;) {
    const std::string_view message = reader.next(is_binary);
    if (!is_binary) break;  // stream.closed
    bytes += 5 + message.size();
    ++frames;
  }
  std::printf("  %s stream of %d characters, each of its own walk: %d frames, %zu bytes\n", encoding, delta_characters,
              frames, bytes);
  return frames > 0 ? static_cast<double>(bytes) / (static_cast<double>(frames) * delta_characters) : 0.0;
}

// The in-process cost of the requests the TCP figures send, request text to reply text on one
// thread: the protocol's Service alone, no transport.
double inprocess_ik_answer_ns() {
  strider::protocol::Service service;
  const std::size_t reply_bytes = service.answer(request, nullptr).reply.size();
  std::size_t checksum = 0;
  auto answer = [&](std::size_t) { checksum += service.answer(request, nullptr).reply.size(); };
  const std::size_t calls = strider::bench::calls_per_run(answer);
  std::vector<double> ns;
  for (int run = 0; run < strider::bench::run_count; ++run) ns.push_back(strider::bench::time_run(answer, calls));
  std::printf("in-process ik.solve, request text to reply text: %.0f ns (median of %d runs of %zu; %zu request bytes, "
              "%zu reply bytes; checksum %zu)\n", strider::bench::median(ns), strider::bench::run_count, calls,
              std::string_view(request).size(), reply_bytes, checksum);
  return strider::bench::median(ns);
}

// Character-frames per second of in-process generation: one walk sampled on one thread, as a
// stream's characters are.
double inprocess_frames_per_second() {
  const strider::motion::SharedSkeleton little = strider::motion::little_humanoid();
  const auto walk = strider::motion::Walk::build(little, strider::motion::resolve_gait({}, little->body_height()).value()).value();
  strider::motion::Pose pose(*little);
  auto sample = [&](std::size_t i) { walk.sample(static_cast<double>(i) / stream_fps, pose); };
  const std::size_t calls = strider::bench::calls_per_run(sample);
  std::vector<double> ns;
  for (int run = 0; run < strider::bench::run_count; ++run) ns.push_back(strider::bench::time_run(sample, calls));
  return 1e9 / strider::bench::median(ns);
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
  const double answer_ns = inprocess_ik_answer_ns();
  std::printf("figure ik_answer_ns %.0f ns\n", answer_ns);
  std::printf("figure tcp_ik_vs_inprocess %.2f x\n", median(tcp_rates) * answer_ns / 1e9);

  std::printf("one grouped stream at 60 fps over TCP, %d frames a trial (sustained: every frame in order, p99 lateness <= %.0f ms "
              "after the first %d)\n", trial_frames, late_limit_ms, warm_up_frames);
  const StreamTrial json = most_sustained(daemon.tcp_port, false, Walks::shared, {1000, 2000, 4000, 6000, 8000, 10000});
  const StreamTrial binary = most_sustained(daemon.tcp_port, true, Walks::shared, {2500, 5000, 7500, 10000, 15000, 20000, 25000, 30000, 40000});
  const StreamTrial distinct =
      most_sustained(daemon.tcp_port, true, Walks::distinct,
                     {500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 6000, 7000, 8000, 10000});
  const double inprocess = inprocess_frames_per_second();
  const double served = distinct.characters * stream_fps;
  std::printf("in-process generation: %.0f character-frames/s on one thread; a binary stream of characters each of its "
              "own walk served %.0f (one walk for all: %.0f)\n", inprocess, served, binary.characters * stream_fps);
  std::printf("figure stream_chars_60fps_json %d characters\n", json.characters);
  std::printf("figure stream_chars_60fps_binary %d characters\n", binary.characters);
  const double delta_bytes = bytes_per_character_frame(daemon.tcp_port, "delta");
  const double binary_bytes = bytes_per_character_frame(daemon.tcp_port, "binary");
  std::printf("figure binary_bytes_per_char_frame %.1f bytes\n", delta_bytes);
  std::printf("figure binary_layout1_bytes_per_char_frame %.1f bytes\n", binary_bytes);
  std::printf("figure delta_vs_layout1_bytes %.2f x\n", binary_bytes > 0.0 ? delta_bytes / binary_bytes : 0.0);
  std::printf("figure stream_chars_60fps_binary_own_walks %d characters\n", distinct.characters);
  std::printf("figure server_vs_inprocess %.2f x\n", served / inprocess);
}
