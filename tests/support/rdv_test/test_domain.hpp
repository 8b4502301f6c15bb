#pragma once

// A DDS domain of its own for each test process. Tests run in parallel (ctest -j), and two
// test processes on one domain see each other's traffic: a planner logs the other mission's
// messages as rejected, a reader counts foreign samples, discovery doubles. A domain drawn
// from the pid (`200 + pid % 32`) collides for 1 pair in 32; here each process takes the first
// free domain of [kFirstTestDomain, kLastTestDomain] by holding an exclusive flock on
// `<tmp>/rdv-test-domains/<d>.lock` for its lifetime. The lock file's descriptor is inherited by
// the processes a test starts, so a domain stays taken while any of them still runs, and the
// kernel releases it when the last one exits, however it exits.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rdv::test {

inline constexpr std::uint32_t kFirstTestDomain = 100;
inline constexpr std::uint32_t kLastTestDomain = 199;

/// This process's test domain (the same on every call).
inline std::uint32_t unique_test_domain() {
  static const std::uint32_t domain = [] {
    const auto dir = std::filesystem::temp_directory_path() / "rdv-test-domains";
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::uint32_t n = kLastTestDomain - kFirstTestDomain + 1;
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t d = kFirstTestDomain + (static_cast<std::uint32_t>(::getpid()) + i) % n;
      const std::string lock = (dir / (std::to_string(d) + ".lock")).string();
      const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0666);  // kept open (and inherited): the lock
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return d;
      ::close(fd);
    }
    throw std::runtime_error("no free DDS test domain in [100, 199]: every lock in " + dir.string() + " is held");
  }();
  return domain;
}

}  // namespace rdv::test
