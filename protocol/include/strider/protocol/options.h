#pragma once
// What a service is configured with: its limits, its token and where it may load humanoid files from.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace strider::protocol {

// The limits a request must keep, as server.info reports them.
struct Limits {
  std::size_t max_message_bytes = 1u << 20;       // one request's text
  std::size_t max_request_depth = 32;             // nesting of a request's arrays and objects
  std::size_t max_object_members = 1024;          // members of one object of a request
  std::size_t max_request_values = 1u << 18;      // values of a request, every member and element counted
  std::size_t max_humanoid_xml_bytes = 4u << 20;  // humanoid.load's XML, inline or from a file
  std::size_t max_humanoids = 64;                 // loaded at once, the built-in one included
  std::size_t max_batch = 1024;                   // goals of one ik.solve
  std::size_t max_frames_per_sample = 10000;      // frames of one gait.sample, motion.sample, export.bvh or export.gltf
  double max_fps = 240.0;                         // frames per second
  double max_seconds = 3600.0;                    // the latest time sampled, and a motion's duration
  std::size_t max_connections = 1024;             // open at once, TCP and WebSocket together
  double idle_timeout_seconds = 300.0;            // a connection with no request and no stream is closed
  std::size_t max_streams_per_connection = 16;
  std::size_t max_characters_per_stream = 10000;
  std::size_t max_gait_changes = 256;             // per character of a stream, over its life
  std::size_t max_queued_bytes = 8u << 20;        // replies waiting to be written; reading pauses beyond
  double slow_reader_seconds = 5.0;               // a connection that stays behind its streams so long is closed
  std::size_t max_memory_bytes = std::size_t{1} << 30;  // held by every stream and queued byte of the server
  double header_timeout_seconds = 10.0;           // for an HTTP request's header, once its first byte came
};

struct ServiceOptions {
  Limits limits;
  std::optional<std::string> token;                        // when set, humanoid.load and .unload need it
  std::optional<std::filesystem::path> models_directory;   // the only place humanoid.load reads files from
};

}  // namespace strider::protocol
