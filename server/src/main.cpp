// striderd: the strider motion server. Exit codes: 0 after a clean shutdown, 1 when it cannot start,
// 2 for bad arguments.

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <span>
#include <string>
#include <string_view>

#include <boost/system/system_error.hpp>
#include <nlohmann/json.hpp>

#include "server.h"

namespace {

using strider::server::LogLevel;
using strider::server::ServerOptions;

constexpr const char* version = "0.1.0";

constexpr const char* help = R"(usage: striderd [options]

Serves the strider protocol (proto/PROTOCOL.md): newline-delimited JSON on a TCP port, and on an HTTP
port GET /livez, /readyz, /metrics, the web viewer at / and WebSocket at /ws. Starts with the
embedded Little humanoid.

options:
  --host ADDRESS            listen address (default 127.0.0.1)
  --port N                  TCP port (default 7600); 0 picks free ports for both listeners
  --http-port N             HTTP and WebSocket port (default 7601; 0: a free port)
  --threads N               worker threads (default: one per core)
  --models DIR              humanoid files humanoid.load may name; each .xml, .x3d and .bvh there
                            is also loaded at start (a .bvh with its clip)
  --web-root DIR            the files served at /: the web viewer (default: ../share/strider/web
                            from the striderd executable, the installed one)
  --token T                 required by humanoid.load and humanoid.unload (or STRIDER_TOKEN)
  --config FILE             a JSON object of these options, by their names without "--"
  --max-connections N       (default 1024)
  --idle-timeout S          seconds a connection without requests or streams stays open (default 300)
  --max-streams-per-connection N (default 16)
  --max-characters-per-stream N  (default 10000)
  --max-gait-changes N      stream.update calls per character of a stream (default 256)
  --max-queued-bytes N      replies a connection may have waiting; reading pauses beyond (default 8388608)
  --slow-reader-seconds S   how long a connection may stay behind its streams (default 5)
  --max-message-bytes N     (default 1048576)
  --max-request-depth N     nesting of a request's arrays and objects (default 32)
  --max-object-members N    members of one object of a request (default 1024)
  --max-request-values N    values of one request, members and elements (default 262144)
  --max-memory-bytes N      what all streams and queued bytes may hold; beyond it work that may
                            take memory is refused as overloaded (default 1073741824)
  --header-timeout S        seconds for an HTTP request's header to arrive (default 10)
  --max-humanoid-xml-bytes N (default 4194304)
  --max-humanoids N         (default 64)
  --max-batch N             goals per ik.solve (default 1024)
  --max-frames-per-sample N (default 10000)
  --max-fps F               (default 240)
  --max-seconds S           longest sampled time span (default 3600)
  --log-level LEVEL         error, warning, info or debug (default info)
  --version, --help
On start it prints one line: "striderd listening tcp=HOST:PORT http=HOST:PORT".
)";

struct UsageError {
  std::string message;
};

template <class T>
T number(std::string_view option, const std::string& text) {
  T value{};
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (status != std::errc() || end != text.data() + text.size()) {
    throw UsageError{std::string(option).append(": \"").append(text).append("\" is not a valid number")};
  }
  return value;
}

double positive(std::string_view option, double value) {
  if (!(value > 0.0)) throw UsageError{std::string(option).append(": expected a number of seconds above 0")};
  return value;
}

void apply(ServerOptions& options, std::string_view name, const std::string& value) {
  auto& limits = options.service.limits;
  if (name == "host") options.host = value;
  else if (name == "port") options.tcp_port = number<unsigned short>(name, value);
  else if (name == "http-port") options.http_port = number<unsigned short>(name, value);
  else if (name == "threads") options.threads = number<unsigned>(name, value);
  else if (name == "models") options.service.models_directory = value;
  else if (name == "web-root") options.web_root = value;
  else if (name == "token") options.service.token = value;
  else if (name == "max-connections") limits.max_connections = number<std::size_t>(name, value);
  else if (name == "idle-timeout") limits.idle_timeout_seconds = positive(name, number<double>(name, value));
  else if (name == "max-streams-per-connection") limits.max_streams_per_connection = number<std::size_t>(name, value);
  else if (name == "max-characters-per-stream") limits.max_characters_per_stream = number<std::size_t>(name, value);
  else if (name == "max-gait-changes") limits.max_gait_changes = number<std::size_t>(name, value);
  else if (name == "max-queued-bytes") limits.max_queued_bytes = number<std::size_t>(name, value);
  else if (name == "slow-reader-seconds") limits.slow_reader_seconds = positive(name, number<double>(name, value));
  else if (name == "max-message-bytes") limits.max_message_bytes = number<std::size_t>(name, value);
  else if (name == "max-request-depth") limits.max_request_depth = number<std::size_t>(name, value);
  else if (name == "max-object-members") limits.max_object_members = number<std::size_t>(name, value);
  else if (name == "max-request-values") limits.max_request_values = number<std::size_t>(name, value);
  else if (name == "max-memory-bytes") limits.max_memory_bytes = number<std::size_t>(name, value);
  else if (name == "header-timeout") limits.header_timeout_seconds = positive(name, number<double>(name, value));
  else if (name == "max-humanoid-xml-bytes") limits.max_humanoid_xml_bytes = number<std::size_t>(name, value);
  else if (name == "max-humanoids") limits.max_humanoids = number<std::size_t>(name, value);
  else if (name == "max-batch") limits.max_batch = number<std::size_t>(name, value);
  else if (name == "max-frames-per-sample") limits.max_frames_per_sample = number<std::size_t>(name, value);
  else if (name == "max-fps") limits.max_fps = number<double>(name, value);
  else if (name == "max-seconds") limits.max_seconds = number<double>(name, value);
  else if (name == "log-level") {
    static constexpr std::pair<std::string_view, LogLevel> levels[] = {
        {"error", LogLevel::error}, {"warning", LogLevel::warning}, {"info", LogLevel::info}, {"debug", LogLevel::debug}};
    bool known = false;
    for (const auto& [level_name, level] : levels) {
      if (value == level_name) options.log_level = level, known = true;
    }
    if (!known) throw UsageError{"log-level: \"" + value + "\" is not error, warning, info or debug"};
  } else {
    throw UsageError{std::string("unknown option \"--").append(name).append("\"")};
  }
}

void apply_config(ServerOptions& options, const std::string& path) {
  std::ifstream file(path);
  if (!file) throw UsageError{"config: cannot read " + path};
  nlohmann::json config;
  try {
    config = nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& error) {
    throw UsageError{"config: " + path + ": " + error.what()};
  }
  if (!config.is_object()) throw UsageError{"config: " + path + ": expected a JSON object"};
  for (const auto& [name, value] : config.items()) apply(options, name, value.is_string() ? value.get<std::string>() : value.dump());
}

ServerOptions parse(std::span<char*> args, bool& exit_now) {
  ServerOptions options;
  if (const char* token = std::getenv("STRIDER_TOKEN"); token != nullptr && *token != '\0') options.service.token = token;
  bool http_port_given = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view arg = args[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << help;
      exit_now = true;
      return options;
    }
    if (arg == "--version") {
      std::cout << "striderd " << version << "\n";
      exit_now = true;
      return options;
    }
    if (!arg.starts_with("--")) throw UsageError{"unexpected argument \"" + std::string(arg) + "\""};
    const auto equals = arg.find('=');
    const std::string name(arg.substr(2, equals == std::string_view::npos ? std::string_view::npos : equals - 2));
    std::string value;
    if (equals != std::string_view::npos) {
      value = std::string(arg.substr(equals + 1));
    } else {
      if (i + 1 == args.size()) throw UsageError{"--" + name + ": missing value"};
      value = args[++i];
    }
    if (name == "config") {
      apply_config(options, value);
      continue;
    }
    apply(options, name, value);
    http_port_given = http_port_given || name == "http-port";
  }
  if (options.tcp_port == 0 && !http_port_given) options.http_port = 0;
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  ServerOptions options;
  try {
    bool exit_now = false;
    options = parse(std::span<char*>(argv + 1, static_cast<std::size_t>(argc - 1)), exit_now);
    if (exit_now) return 0;
  } catch (const UsageError& error) {
    std::cerr << "striderd: " << error.message << "\nrun \"striderd --help\" for usage\n";
    return 2;
  }
  try {
    strider::server::Server server(options);
    server.load_models();
    server.load_web_files();
    server.listen();
    std::printf("striderd listening tcp=%s:%u http=%s:%u\n", options.host.c_str(), server.tcp_port(),
                options.host.c_str(), server.http_port());
    std::fflush(stdout);
    server.run();
  } catch (const boost::system::system_error& error) {
    std::cerr << "striderd: cannot listen: " << error.what() << "\n";
    return 1;
  } catch (const std::exception& error) {
    std::cerr << "striderd: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
