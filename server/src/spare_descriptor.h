#pragma once
// One file descriptor held back for when the process has none left: given up for a moment, it lets a
// listener take one waiting client and tell it why it is refused, rather than leave it unanswered
// while the listener's readiness spins the event loop.

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <mutex>
#include <string_view>

namespace strider::server {

class SpareDescriptor {
 public:
  SpareDescriptor() { hold(); }
  ~SpareDescriptor() {
    if (descriptor_ >= 0) ::close(descriptor_);
  }
  SpareDescriptor(const SpareDescriptor&) = delete;
  SpareDescriptor& operator=(const SpareDescriptor&) = delete;

  // Takes one client waiting on `listener` (a socket's descriptor), sends it `refusal` and closes it;
  // false when there was no client or no descriptor to spare.
  bool refuse_one(int listener, std::string_view refusal) {
    const std::lock_guard lock(mutex_);
    if (descriptor_ < 0) hold();
    if (descriptor_ < 0) return false;
    ::close(descriptor_);
    const int client = ::accept4(listener, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (client >= 0) {
      std::array<char, 4096> request{};  // what it sent already, read so that closing is no reset
      [[maybe_unused]] const auto read = ::recv(client, request.data(), request.size(), MSG_DONTWAIT);
      [[maybe_unused]] const auto sent = ::send(client, refusal.data(), refusal.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(client);
    }
    hold();
    return client >= 0;
  }

 private:
  void hold() { descriptor_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC); }

  std::mutex mutex_;
  int descriptor_ = -1;
};

}  // namespace strider::server
