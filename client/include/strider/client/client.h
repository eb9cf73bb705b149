#pragma once
// strider::client: a thin, typed client of striderd (proto/PROTOCOL.md) over TCP or WebSocket.
// Calls are synchronous; one Client is one connection and is used from one thread at a time.
// Vectors are [x, y, z] in model units and quaternions [w, x, y, z], in the H-Anim humanoid frame
// (+Y up, +Z forward, +X the humanoid's left), as the protocol gives them.

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace strider::client {

using Json = nlohmann::json;
using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // w, x, y, z

enum class Transport { tcp, websocket };

struct Endpoint {
  std::string host = "127.0.0.1";
  unsigned short port = 7600;  // the TCP port, or for WebSocket the HTTP port (path /ws)
  Transport transport = Transport::tcp;
};

// The server refused a request: its error code ("not_found", "bad_request", ...), its message, and
// the JSON path of the field at fault (always for bad_request; for not_found where a field named it).
class ServerError : public std::runtime_error {
 public:
  ServerError(std::string code, const std::string& message, std::optional<std::string> field);
  const std::string& code() const { return code_; }
  const std::optional<std::string>& field() const { return field_; }

 private:
  std::string code_;
  std::optional<std::string> field_;
};

// The connection could not be made, or broke.
class ConnectionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ServerInfo {
  int protocol = 0;
  std::string version;
  Json limits;
  std::vector<std::string> humanoids;
};

struct HumanoidSummary {
  std::string name;
  std::size_t joints = 0;
  double height = 0.0;   // model units
  std::string identity;  // a hash of its content: the same model on any server (PROTOCOL.md)
};

struct IkSolution {
  std::map<std::string, Quat> rotations;  // the chain's joints, local
  bool reached = false;
  bool limits_met = false;
  double residual = 0.0;  // model units
  double swivel = 0.0;    // radians
  std::vector<std::array<double, 2>> feasible_arcs;  // swivel intervals, radians
};

// Where a walking character's foot touches the ground: one of its heel and ball points.
struct Contact {
  Vec3 point{};       // world
  bool down = false;  // on the ground
};

// One character's pose in a stream frame.
struct CharacterPose {
  Vec3 root{};                  // root translation from its rest centre
  std::vector<Quat> rotations;  // local, in the humanoid's joint order
  std::vector<Vec3> positions;  // world, when the stream has positions
  // With positions: left heel, left ball, right heel, right ball.
  std::vector<Contact> contacts;
};

struct Frame {
  std::uint32_t stream = 0;
  std::uint64_t seq = 0;  // the frame number: time = seq / fps
  double time = 0.0;      // s
  std::vector<CharacterPose> characters;
};

// How much of each frame is decoded: every pose, or only its header (stream, seq, time), leaving
// `characters` empty, for a caller that counts and times frames (a load generator) and should not
// spend its cores on poses.
enum class FrameDecoding { poses, header };

class DeltaStream;  // a stream's delta frames, decoded up to its last

// Decodes frames as the server sends them: a JSON frame event's text, or a binary frame's bytes.
// A delta frame (PROTOCOL.md, "Delta frames") is decoded against the frame before it of its stream,
// which the decoder keeps from the stream's keyframe on; decoding a frame's header keeps nothing.
// A frame it cannot read is ConnectionError (or a JSON parse error), and its stream is forgotten.
class FrameDecoder {
 public:
  FrameDecoder();
  ~FrameDecoder();
  FrameDecoder(FrameDecoder&&) noexcept;
  FrameDecoder& operator=(FrameDecoder&&) noexcept;

  Frame decode(const std::string& message, bool binary, FrameDecoding decoding = FrameDecoding::poses);
  void forget(std::uint32_t stream);  // the stream has ended

 private:
  Frame decode_binary(const std::string& bytes, FrameDecoding decoding);

  std::map<std::uint32_t, std::unique_ptr<DeltaStream>> delta_streams_;
};

class Connection;  // the transport

// One connection and its requests, one at a time. A request that only reads (every operation but
// humanoid.load, humanoid.unload, gait.stream and stream.*) on a connection that has started no
// stream survives the connection: when it breaks (its server restarting, or behind a load balancer,
// gone) the client connects again and sends the request again, up to `reconnect_attempts` times
// (backing off from 20 ms to 200 ms), before it throws ConnectionError.
class Client {
 public:
  explicit Client(Endpoint endpoint, int reconnect_attempts = 50);  // connects, or throws ConnectionError
  ~Client();
  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;

  // Any operation: `fields` are the request's beyond "id" and "op"; the reply's result, or
  // ServerError. Frames and events of this connection's streams that come first are kept for
  // next_frame().
  Json call(const std::string& op, Json fields = Json::object());
  std::size_t reconnects() const { return reconnects_; }

  ServerInfo info();
  std::vector<HumanoidSummary> humanoids();
  Json describe(const std::string& humanoid);
  // humanoid.load of XML text; `fields` may add "frame" and "token" (and "file" instead of "xml").
  HumanoidSummary load_humanoid(const std::string& name, const std::string& xml, Json fields = Json::object());
  void unload_humanoid(const std::string& name, const std::optional<std::string>& token = std::nullopt);
  // World positions of every joint for local rotations (joints not named stay at rest).
  std::map<std::string, Vec3> forward_kinematics(const std::string& humanoid, const std::map<std::string, Quat>& rotations = {},
                                                 const Vec3& root = {});
  // One position goal for a chain ("left_arm", ...); `options` are more ik.solve fields ("swivel", ...).
  IkSolution solve_ik(const std::string& humanoid, const std::string& chain, const Vec3& position,
                      const Json& options = Json::object());
  Json sample_gait(Json fields);    // gait.sample's result
  Json sample_motion(Json fields);  // motion.sample's result
  std::string export_bvh(Json fields);

  // The next frame of any of this connection's streams, waiting for it. A stream.closed event
  // comes back as nothing, its reason in `closed`.
  std::optional<Frame> next_frame(Json* closed = nullptr, FrameDecoding decoding = FrameDecoding::poses);

 private:
  Json call_once(const std::string& op, Json fields);
  Json read_reply(std::uint64_t id);
  void reconnect();

  Endpoint endpoint_;
  int reconnect_attempts_;
  std::unique_ptr<Connection> connection_;
  bool started_streams_ = false;  // its streams would not survive a new connection
  std::size_t reconnects_ = 0;
  std::uint64_t next_id_ = 1;
  std::deque<std::pair<bool, std::string>> early_;  // frames and events read while waiting for a reply
  FrameDecoder decoder_;
};

// A stream that survives its connection: on a broken connection it reconnects and starts the
// stream again at the frame after the last one it gave, with the gait changes made so far, so the
// caller sees no gap and no duplicate (frames are a function of the request and the frame number).
//
// Humanoids its characters use that a server may not hold (uploaded with humanoid.load, which
// lives on one server only) go in `humanoids`: an object of name -> humanoid.load's fields for it
// ("xml", "bvh" or "file", "frame", "token"). Before each start the stream loads those the server
// lacks, and holds every one to the identity it had where the stream began: a server holding
// another humanoid of the name is passed over as a broken connection is (behind a load balancer,
// the next try may reach another replica).
class Stream {
 public:
  // `request` holds gait.stream's fields ("characters", "fps", "encoding", ...).
  Stream(Endpoint endpoint, Json request, int reconnect_attempts = 50, FrameDecoding decoding = FrameDecoding::poses,
         Json humanoids = Json::object());

  // The next frame; nothing once the stream has finished (its `frames` sent) or was stopped.
  std::optional<Frame> next();
  // stream.update: the new gait for every character, or for one.
  void update(const Json& gait, std::optional<std::size_t> character = std::nullopt);
  void stop();

  std::uint64_t next_frame() const { return next_frame_; }
  std::size_t reconnects() const { return reconnects_; }
  const Json& started() const { return started_; }  // gait.stream's last result

 private:
  void start();
  void provide_humanoids();

  Endpoint endpoint_;
  Json request_;
  Json humanoids_;                                    // name -> humanoid.load's fields
  std::map<std::string, std::string> identities_;  // name -> identity where the stream began
  int reconnect_attempts_;
  FrameDecoding decoding_;
  std::optional<Client> client_;
  Json started_;
  std::uint32_t id_ = 0;
  std::uint64_t next_frame_ = 0;
  std::optional<std::uint64_t> end_frame_;
  std::size_t reconnects_ = 0;
  bool done_ = false;
};

// Decodes a frame as a fresh FrameDecoder would: a delta frame only when it is a keyframe.
Frame decode_frame(const std::string& message, bool binary, FrameDecoding decoding = FrameDecoding::poses);

}  // namespace strider::client
