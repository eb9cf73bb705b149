#pragma once
// The real striderd as a child process of a test, on free loopback ports (or those given).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

namespace strider::testing {

// A loopback TCP port that nothing listens on now (the kernel's pick; free until somebody takes it).
inline unsigned short free_port() {
  const int socket_fd = socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(socket_fd >= 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  const bool bound = bind(socket_fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0 &&
                     getsockname(socket_fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  close(socket_fd);
  REQUIRE(bound);
  return ntohs(address.sin_port);
}

// A striderd child process on free ports; SIGTERM and a wait when it goes out of scope.
class Daemon {
 public:
  // With `open_files`, the child's limit of open files (soft and hard) is that.
  explicit Daemon(std::vector<std::string> extra = {}, std::optional<rlim_t> open_files = std::nullopt) {
    int out[2];
    REQUIRE(pipe(out) == 0);
    pid_ = fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      if (open_files) {
        const rlimit limit{*open_files, *open_files};
        setrlimit(RLIMIT_NOFILE, &limit);
      }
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
  pid_t pid() const { return pid_; }
  unsigned short http_port() const { return http_port_; }

 private:
  pid_t pid_ = -1;
  FILE* output_ = nullptr;
  unsigned short tcp_port_ = 0;
  unsigned short http_port_ = 0;
};


}  // namespace strider::testing
