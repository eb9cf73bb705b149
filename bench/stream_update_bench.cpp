// bench_stream_update: max_gait_changes (256) successive stream.update requests on one walking
// character of a stream, through the protocol's Service with an in-process stand-in for the
// connection, the stream's clock moved on a second between updates. The figures: the whole run, and
// the first and the last update, which should cost about the same (one gait's build), however many
// changes came before. One run each: the figures are as noisy as the machine.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "strider/protocol/service.h"
#include "strider/protocol/stream.h"

namespace {

namespace protocol = strider::protocol;
using Clock = std::chrono::steady_clock;

constexpr int updates = 256;       // Limits::max_gait_changes
constexpr std::uint64_t fps = 60;  // the stream's, and its clock's step between updates

class Host final : public protocol::StreamHost {
 public:
  std::size_t stream_count() const override { return stream ? 1 : 0; }
  std::optional<std::uint32_t> start(std::unique_ptr<protocol::WalkStream> started) override {
    stream = std::move(started);
    return 1;
  }
  std::optional<Running> find(std::uint32_t id) override {
    if (id != 1 || !stream) return std::nullopt;
    return Running{stream.get(), next_frame};
  }
  std::optional<protocol::StreamTotals> stop(std::uint32_t) override { return std::nullopt; }

  std::unique_ptr<protocol::WalkStream> stream;
  std::uint64_t next_frame = 0;
};

double milliseconds_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

int main() {
  protocol::Service service;
  Host host;
  const auto started = service.answer(R"({"op":"gait.stream","fps":60,"characters":[{"humanoid":"Little"}]})", &host);
  if (!host.stream) {
    std::printf("gait.stream failed: %s\n", started.reply.c_str());
    return 1;
  }
  double first_ms = 0.0;
  double last_ms = 0.0;
  const auto run_start = Clock::now();
  for (int i = 0; i < updates; ++i) {
    host.next_frame += fps;
    const std::string request = R"({"op":"stream.update","stream":1,"gait":{"step_frequency":)" +
                                std::to_string(i % 2 == 0 ? 120 : 100) + "}}";
    const auto start = Clock::now();
    const auto answer = service.answer(request, &host);
    const double ms = milliseconds_since(start);
    if (answer.reply.find(R"("ok":true)") == std::string::npos) {
      std::printf("update %d failed: %s\n", i + 1, answer.reply.c_str());
      return 1;
    }
    if (i == 0) first_ms = ms;
    last_ms = ms;
  }
  const double total_ms = milliseconds_since(run_start);
  std::printf("%d stream.update requests on one character: %.0f ms; the first %.2f ms, the last %.2f ms\n", updates,
              total_ms, first_ms, last_ms);
  std::printf("stream memory after them: %zu bytes\n", host.stream->memory_bytes());
  std::printf("figure stream_updates_ms %.0f ms\n", total_ms);
  std::printf("figure stream_update_first_ms %.2f ms\n", first_ms);
  std::printf("figure stream_update_last_ms %.2f ms\n", last_ms);
  return 0;
}
