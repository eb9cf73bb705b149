#pragma once
// Streams of walking frames: what gait.stream starts and stream.update changes. A stream is one or
// more characters, each a walk on a humanoid, sampled together at a fixed rate: its frame n is every
// character's pose at simulation time n / fps (s). Frames are a function of the stream's request and
// n alone, so a stream may start at any frame and a client resumes where it left off, on any server.
//
// The protocol makes streams and encodes their frames; the transport keeps them (StreamHost), sends
// a frame per tick and decides which frames a slow reader loses. Frame layouts: proto/PROTOCOL.md.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace strider::protocol {

enum class FrameEncoding { json, binary, delta };

// What a stream's frames carry. Delta frames carry no positions, and every keyframe_interval-th of
// them (at least) is a keyframe.
struct FrameLayout {
  FrameEncoding encoding = FrameEncoding::json;
  bool positions = false;
  std::uint32_t keyframe_interval = 60;
};

// How a stream's frames are laid out and when they are due.
struct StreamTiming {
  double fps = 60.0;
  std::uint64_t first_frame = 0;
  std::optional<std::uint64_t> end_frame;  // the frame at which it finishes, exclusive; none: endless
};

// Runs pieces of work independent of each other, on other threads too where it has them: the
// transport's, for posing a big crowd on every core.
class Workers {
 public:
  virtual ~Workers() = default;
  // Runs piece(0) ... piece(count - 1), each once, and returns when all have run.
  virtual void run(std::size_t count, const std::function<void(std::size_t)>& piece) = 0;
};

class WalkStream {
 public:
  struct Character;  // a humanoid, its walk, and the poses it is sampled into

  WalkStream(std::vector<Character> characters, StreamTiming timing, FrameLayout layout);
  ~WalkStream();
  WalkStream(WalkStream&&) noexcept;
  WalkStream& operator=(WalkStream&&) noexcept;

  const StreamTiming& timing() const { return timing_; }
  FrameEncoding encoding() const { return layout_.encoding; }
  std::size_t character_count() const;
  double time_of(std::uint64_t frame) const { return static_cast<double>(frame) / timing_.fps; }

  // Writes frame `frame` of the stream numbered `id` into `out`, replacing what it held: a JSON
  // object without a newline, or a binary frame. Allocates nothing once `out` has held a frame.
  // A delta frame is against the frame written before it, whatever its number: the transport must
  // send every delta frame written.
  void write_frame(std::uint32_t id, std::uint64_t frame, std::string& out);
  // Makes frame `frame` ahead of its writing, in pieces run by `workers` (posing and encoding each
  // walk): the transport does it in the wait before the frame is due, and write_frame then only
  // hands it over, so that a crowd's frames leave on time however long they take to make. A frame
  // made ahead and not written (another written instead, or the characters changed) is forgotten;
  // the delta frame after it is a keyframe, its base never having been sent.
  void write_ahead(std::uint32_t id, std::uint64_t frame, Workers& workers);

  // An estimate of the heap bytes the stream holds: its walks, each once however many characters
  // share it, with the walks of every gait of its changes; each character's walk spec, poses,
  // workspaces and encoded rotations; and two frames of their largest size, as the buffers they are
  // written into (one made ahead). Not the skeletons, clips and humanoids it shares with the server, nor allocator overheads.
  // Two walks of the stream that share the gaits before a change (a change to one character of a
  // walk) count those gaits twice.
  std::size_t memory_bytes() const;

  std::vector<Character>& characters() { return characters_; }
  // After characters' walks change: which characters share a walk, and so its samples; and the
  // frames' sizes.
  void characters_changed();

 private:
  void make_frame(std::uint32_t id, std::uint64_t frame, std::string& out, Workers* workers);
  void forget_ahead();
  void place(Character& character, const Character& source);
  bool keyframe_due() const;
  void encode_rotations(Character& source, bool keyframe) const;
  void write_json(std::uint32_t id, std::uint64_t frame, std::string& out);
  void write_binary(std::uint32_t id, std::uint64_t frame, std::string& out);
  void write_delta(std::uint32_t id, std::uint64_t frame, bool keyframe, std::string& out);

  std::vector<Character> characters_;
  std::vector<std::size_t> sample_source_;  // per character, the first character of its walk
  std::vector<std::size_t> walk_sources_;   // the first character of each walk
  std::size_t json_bound_ = 0;   // bytes a JSON frame may take at most
  std::size_t binary_size_ = 0;  // bytes of a binary frame; for delta frames, of a frame at most
  // The frame made ahead, and for which stream id.
  std::string ahead_;
  std::optional<std::pair<std::uint32_t, std::uint64_t>> ahead_of_;
  StreamTiming timing_;
  FrameLayout layout_;
  // Delta frames: the frame written last (a delta frame's base), frames since the last keyframe, and
  // whether the next must be one.
  std::uint64_t last_frame_ = 0;
  std::uint32_t frames_since_keyframe_ = 0;
  bool keyframe_next_ = true;
};

// What a stream had sent when it ended, and where a client resumes it.
struct StreamTotals {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;
  std::uint64_t next_frame = 0;
};

// The closed event of a stream: a JSON object without a newline (PROTOCOL.md, "Stream events").
// `reason` says why it ended: "finished" (its last frame sent), "shutdown" (the server is going
// down) or "slow_reader" (its connection fell behind for too long).
std::string stream_closed_event(std::uint32_t id, std::string_view reason, const StreamTotals& totals);

// The streams of one connection, kept by the transport. Every call comes from the connection's own
// sequence of events (its strand), as the stream's ticks do.
class StreamHost {
 public:
  virtual ~StreamHost() = default;

  virtual std::size_t stream_count() const = 0;
  // Takes the stream on and returns its id, unique within the server; its first frame follows the
  // reply to the request that started it. Nothing when the server has no room for it now (its
  // memory budget): the stream is dropped.
  virtual std::optional<std::uint32_t> start(std::unique_ptr<WalkStream> stream) = 0;
  // The running stream numbered `id` and the frame it sends next; nothing when there is none.
  struct Running {
    WalkStream* stream = nullptr;
    std::uint64_t next_frame = 0;
  };
  virtual std::optional<Running> find(std::uint32_t id) = 0;
  // Ends the stream (its closed event says "stopped"); nothing when there is none.
  virtual std::optional<StreamTotals> stop(std::uint32_t id) = 0;
};

}  // namespace strider::protocol
