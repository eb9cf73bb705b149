// game_server [HOST [PORT [CHARACTERS [SECONDS]]]]: a game server's loop. N characters walk at
// speeds of their own in one grouped stream of delta frames at 60 fps; each second it prints the frames it
// got, the sequence gaps (frames lost), and how late frames came against their due times.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <strider/client/client.h>

int main(int argc, char** argv) {
  using namespace strider::client;
  using Clock = std::chrono::steady_clock;
  const Endpoint endpoint{argc > 1 ? argv[1] : "127.0.0.1", static_cast<unsigned short>(argc > 2 ? std::atoi(argv[2]) : 7600),
                          Transport::tcp};
  const int characters = argc > 3 ? std::atoi(argv[3]) : 100;
  const int seconds = argc > 4 ? std::atoi(argv[4]) : 10;
  constexpr double fps = 60.0;

  Json walkers = Json::array();
  for (int c = 0; c < characters; ++c) {
    walkers.push_back({{"humanoid", "Little"},
                       {"start", {3.0 * (c % 20), 10.0 * (c / 20)}},
                       {"gait", {{"velocity", 3.0 + 0.03 * (c % 100)}}}});  // model units per second
  }
  try {
    Stream stream(endpoint, {{"fps", fps}, {"frames", static_cast<int>(seconds * fps)}, {"encoding", "delta"}, {"characters", walkers}});
    std::printf("stream %u: %d characters at %.0f fps\n", stream.started().at("stream").get<unsigned>(), characters, fps);
    const auto begun = Clock::now();
    std::uint64_t expected = stream.next_frame();
    int second = 1;
    int frames = 0;
    std::uint64_t gaps = 0;
    std::vector<double> lag_ms;  // arrival against the first frame's pace
    std::optional<double> offset;
    int total_frames = 0;
    while (const auto frame = stream.next()) {
      const double since = std::chrono::duration<double>(Clock::now() - begun).count();
      const double lag = since - frame->time;
      offset = std::min(offset.value_or(lag), lag);
      lag_ms.push_back(1000.0 * (lag - *offset));
      gaps += frame->seq - expected;
      expected = frame->seq + 1;
      ++frames;
      ++total_frames;
      if (since >= second) {
        std::sort(lag_ms.begin(), lag_ms.end());
        std::printf("second %d: %d frames, %llu gaps, lag p50 %.2f ms, max %.2f ms\n", second, frames,
                    static_cast<unsigned long long>(gaps), lag_ms[lag_ms.size() / 2], lag_ms.back());
        ++second;
        frames = 0;
        lag_ms.clear();
      }
    }
    std::printf("done: %d frames, %llu gaps, %zu reconnects\n", total_frames, static_cast<unsigned long long>(gaps),
                stream.reconnects());
    return 0;
  } catch (const ServerError& error) {
    std::fprintf(stderr, "game_server: the server refused: %s\n", error.what());
  } catch (const ConnectionError& error) {
    std::fprintf(stderr, "game_server: %s\n", error.what());
  }
  return 1;
}
