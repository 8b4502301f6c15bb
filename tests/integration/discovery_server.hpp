#pragma once

// A Fast DDS Discovery Server for a test: Debian's fast-discovery-server (package fastdds-tools,
// launch_scripts/setup.sh --tests) as a child process of the test, server id 0, on a free UDP
// port of an address (127.0.0.1 by default), killed with the test.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "process.hpp"

namespace rdv::itest {

inline const char* kDiscoveryServerExe = "/usr/bin/fast-discovery-server";

/// A UDP port nobody has bound on 127.0.0.1 now (the kernel's pick for port 0).
inline std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot bind a UDP port on 127.0.0.1");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

class DiscoveryServerProcess {
 public:
  /// Starts the server (`prefix` runs it elsewhere, e.g. `ip netns exec NS`); throws when it is
  /// not installed or does not say it runs within 10 s (a port taken meanwhile: another is tried).
  explicit DiscoveryServerProcess(const std::filesystem::path& log_dir, std::string ip = "127.0.0.1",
                                  std::vector<std::string> prefix = {}, std::uint16_t port = 0)
      : ip_(std::move(ip)) {
    if (!std::filesystem::exists(kDiscoveryServerExe))
      throw std::runtime_error(std::string(kDiscoveryServerExe) +
                               " is missing: install fastdds-tools (launch_scripts/setup.sh --tests)");
    for (int attempt = 0; attempt < 5; ++attempt) {
      port_ = port != 0 ? port : free_udp_port();
      std::vector<std::string> args = prefix;
      for (const std::string& a : {std::string(kDiscoveryServerExe), std::string("-i"), std::string("0"),
                                   std::string("-l"), ip_, std::string("-p"), std::to_string(port_)})
        args.push_back(a);
      child_ = std::make_unique<Child>("discovery_server" + (attempt ? "." + std::to_string(attempt) : std::string()),
                                       args, log_dir);
      if (wait_until([&] { return child_->exited() || child_->output_contains("Server is running"); },
                     std::chrono::seconds(10)) &&
          !child_->exited())
        return;
    }
    throw std::runtime_error("fast-discovery-server did not start: " + child_->output());
  }
  /// HOST:PORT as --discovery-server takes it.
  std::string address() const { return ip_ + ":" + std::to_string(port_); }
  bool alive() { return !child_->exited(); }
  std::string output() const { return child_->output(); }

 private:
  std::string ip_;
  std::uint16_t port_ = 0;
  std::unique_ptr<Child> child_;
};

}  // namespace rdv::itest
