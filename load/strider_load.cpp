// strider-load: loads a striderd and measures it. Two modes, each for a bounded time:
//   strider-load ik     --rate R --connections M --seconds S   ik.solve at R requests/s in all
//   strider-load stream --connections M --characters K --fps F --seconds S [--encoding binary|delta|json] [--poses]
// Latency is measured from each request's intended send time, not from when it could be sent, so a
// stalled server shows as latency rather than as fewer requests (no coordinated omission). Frame
// lateness is a frame's arrival against its due time, the due times paced from the earliest frame.
// Frames are read to their header only (stream, number, time), so the generator spends its cores
// on counting, not on poses, unless --poses decodes every pose as a game client would.
// Prints text, or one JSON object with --json.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <strider/client/client.h>

namespace {

using namespace strider::client;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string mode;
  std::string host = "127.0.0.1";
  unsigned short port = 7600;
  Transport transport = Transport::tcp;
  int connections = 4;
  double rate = 1000.0;  // ik: requests per second, all connections together
  int characters = 100;  // stream: per connection
  double fps = 60.0;
  double seconds = 10.0;
  std::string encoding = "binary";
  FrameDecoding decoding = FrameDecoding::header;
  bool json = false;
};

constexpr const char* usage =
    "usage: strider-load ik|stream [--host H] [--port P] [--websocket] [--connections M] [--seconds S]\n"
    "                   [--rate R] (ik)  [--characters K] [--fps F] [--encoding binary|delta|json] [--poses] (stream)\n"
    "                   [--json]\n";

Options parse(int argc, char** argv) {
  if (argc < 2) throw std::invalid_argument("no mode");
  Options options;
  options.mode = argv[1];
  if (options.mode != "ik" && options.mode != "stream") throw std::invalid_argument("mode is ik or stream");
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--host") options.host = value();
    else if (arg == "--port") options.port = static_cast<unsigned short>(std::stoi(value()));
    else if (arg == "--websocket") options.transport = Transport::websocket;
    else if (arg == "--connections") options.connections = std::stoi(value());
    else if (arg == "--rate") options.rate = std::stod(value());
    else if (arg == "--characters") options.characters = std::stoi(value());
    else if (arg == "--fps") options.fps = std::stod(value());
    else if (arg == "--seconds") options.seconds = std::stod(value());
    else if (arg == "--encoding") options.encoding = value();
    else if (arg == "--poses") options.decoding = FrameDecoding::poses;
    else if (arg == "--json") options.json = true;
    else throw std::invalid_argument("unknown option " + arg);
  }
  if (options.connections < 1 || options.seconds <= 0 || options.rate <= 0 || options.characters < 1 || options.fps <= 0) {
    throw std::invalid_argument("counts, rates and times must be positive");
  }
  return options;
}

// What the connections measured, merged.
struct Tally {
  std::mutex mutex;
  std::vector<double> ms;  // latencies or lateness
  std::uint64_t done = 0;  // replies or frames
  std::uint64_t gaps = 0;
  std::uint64_t errors = 0;
  std::map<std::string, std::uint64_t> error_codes;

  void merge(const std::vector<double>& more, std::uint64_t count, std::uint64_t lost, std::uint64_t failed,
             const std::map<std::string, std::uint64_t>& codes) {
    const std::lock_guard lock(mutex);
    ms.insert(ms.end(), more.begin(), more.end());
    done += count;
    gaps += lost;
    errors += failed;
    for (const auto& [code, n] : codes) error_codes[code] += n;
  }
};

void load_ik(const Options& options, int connection, Tally& tally) {
  const Endpoint endpoint{options.host, options.port, options.transport};
  std::vector<double> latency;
  std::map<std::string, std::uint64_t> codes;
  std::uint64_t answered = 0;
  std::uint64_t failed = 0;
  try {
    Client client(endpoint);
    const double interval = options.connections / options.rate;  // s between this connection's requests
    const auto start = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(interval * connection / options.connections));
    const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.seconds));
    for (std::uint64_t n = 0;; ++n) {
      const auto intended = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(interval * n));
      if (intended >= end) break;
      std::this_thread::sleep_until(intended);
      const double x = 0.9 + 0.3 * static_cast<double>(n % 7) / 7.0;  // goals vary a little
      try {
        client.solve_ik("Little", "left_arm", {x, 5.0, 1.2});
        ++answered;
      } catch (const ServerError& error) {
        ++failed;
        ++codes[error.code()];
      }
      latency.push_back(std::chrono::duration<double, std::milli>(Clock::now() - intended).count());
    }
  } catch (const ConnectionError& error) {
    ++failed;
    ++codes["connection"];
  }
  tally.merge(latency, answered, 0, failed, codes);
}

void load_stream(const Options& options, int connection, Tally& tally) {
  const Endpoint endpoint{options.host, options.port, options.transport};
  Json characters = Json::array();
  for (int c = 0; c < options.characters; ++c) {
    characters.push_back({{"humanoid", "Little"}, {"start", {3.0 * (c % 50), 10.0 * (c / 50) + 1000.0 * connection}}});
  }
  const auto frames = static_cast<std::uint64_t>(options.seconds * options.fps);
  std::vector<double> arrival_minus_due;
  std::map<std::string, std::uint64_t> codes;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  std::uint64_t failed = 0;
  try {
    Stream stream(endpoint, {{"fps", options.fps}, {"frames", frames}, {"encoding", options.encoding}, {"characters", characters}},
                  50, options.decoding);
    const auto begun = Clock::now();
    std::uint64_t expected = stream.next_frame();
    while (const auto frame = stream.next()) {
      arrival_minus_due.push_back(1000.0 * (std::chrono::duration<double>(Clock::now() - begun).count() - frame->time));
      lost += frame->seq - expected;
      expected = frame->seq + 1;
      ++received;
    }
    if (!arrival_minus_due.empty()) {
      const double base = *std::min_element(arrival_minus_due.begin(), arrival_minus_due.end());
      for (double& late : arrival_minus_due) late -= base;
    }
  } catch (const ServerError& error) {
    ++failed;
    ++codes[error.code()];
  } catch (const ConnectionError&) {
    ++failed;
    ++codes["connection"];
  }
  tally.merge(arrival_minus_due, received, lost, failed, codes);
}

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(p * static_cast<double>(sorted.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  try {
    options = parse(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "strider-load: %s\n%s", error.what(), usage);
    return 2;
  }
  Tally tally;
  const auto begun = Clock::now();
  std::vector<std::thread> connections;
  for (int c = 0; c < options.connections; ++c) {
    connections.emplace_back(options.mode == "ik" ? load_ik : load_stream, std::cref(options), c, std::ref(tally));
  }
  for (std::thread& connection : connections) connection.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - begun).count();
  std::sort(tally.ms.begin(), tally.ms.end());
  const bool ik = options.mode == "ik";
  Json report = {{"mode", options.mode},
                 {"connections", options.connections},
                 {"seconds", elapsed},
                 {ik ? "replies" : "frames", tally.done},
                 {ik ? "replies_per_s" : "frames_per_s", static_cast<double>(tally.done) / elapsed},
                 {ik ? "latency_ms" : "lateness_ms",
                  {{"p50", percentile(tally.ms, 0.5)}, {"p99", percentile(tally.ms, 0.99)}, {"p999", percentile(tally.ms, 0.999)},
                   {"max", tally.ms.empty() ? 0.0 : tally.ms.back()}}},
                 {"gaps", tally.gaps},
                 {"errors", tally.errors},
                 {"error_codes", tally.error_codes}};
  if (ik) report["rate"] = options.rate;
  else report.update({{"characters_per_connection", options.characters}, {"fps", options.fps}, {"encoding", options.encoding},
                      {"decoded", options.decoding == FrameDecoding::poses ? "poses" : "header"}});
  if (options.json) {
    std::printf("%s\n", report.dump().c_str());
  } else {
    const Json& ms = report[ik ? "latency_ms" : "lateness_ms"];
    std::printf("%s: %d connections, %.1f s: %llu %s (%.0f/s); %s p50 %.3f ms, p99 %.3f ms, p99.9 %.3f ms, max %.3f ms; "
                "%llu gaps, %llu errors\n",
                options.mode.c_str(), options.connections, elapsed, static_cast<unsigned long long>(tally.done),
                ik ? "replies" : "frames", static_cast<double>(tally.done) / elapsed, ik ? "latency" : "lateness",
                ms["p50"].get<double>(), ms["p99"].get<double>(), ms["p999"].get<double>(), ms["max"].get<double>(),
                static_cast<unsigned long long>(tally.gaps), static_cast<unsigned long long>(tally.errors));
  }
  return tally.errors == 0 ? 0 : 1;
}
