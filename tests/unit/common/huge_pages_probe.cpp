// Calls reexec_with_huge_pages, then prints the process id and GLIBC_TUNABLES as it runs with:
// the probe of test_huge_pages.cpp. RDV_PROBE_PID keeps the id the first run had.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "rdv/common/huge_pages.hpp"

int main(int argc, char** argv) {
  const char* before = std::getenv("RDV_PROBE_PID");
  if (!before) {
    char pid[32];
    std::snprintf(pid, sizeof pid, "%d", static_cast<int>(getpid()));
    setenv("RDV_PROBE_PID", pid, 1);
  }
  rdv::common::reexec_with_huge_pages(argv);
  const char* t = std::getenv("GLIBC_TUNABLES");
  std::printf("%s %d %s %d\n", std::getenv("RDV_PROBE_PID"), static_cast<int>(getpid()), t ? t : "-", argc);
  return 0;
}
