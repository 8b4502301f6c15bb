#include "rdv/common/huge_pages.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace rdv::common {

void reexec_with_huge_pages(char** argv) {
  static constexpr const char* kTunable = "glibc.malloc.hugetlb";
  const char* off = std::getenv("RDV_HUGE_PAGES");
  if (off && std::strcmp(off, "0") == 0) return;
  const char* current = std::getenv("GLIBC_TUNABLES");
  if (current && std::strstr(current, kTunable)) return;  // set by the user, or re-executed already
  const std::string old = current ? current : "";
  const std::string value = (old.empty() ? "" : old + ":") + kTunable + "=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: the exec failed; run on without huge pages.
  if (current) {
    setenv("GLIBC_TUNABLES", old.c_str(), 1);
  } else {
    unsetenv("GLIBC_TUNABLES");
  }
}

}  // namespace rdv::common
