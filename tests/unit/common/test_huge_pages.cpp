// reexec_with_huge_pages: the program runs again, same process and arguments, with glibc's
// huge-page tunable added to (never replacing) the user's GLIBC_TUNABLES; RDV_HUGE_PAGES=0 and
// an explicit setting are left alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>

namespace {

struct Probe {
  std::string pid_before, pid_after, tunables;
  int argc = 0;
};

Probe run_probe(const std::string& env) {
  const std::string cmd = "env -u GLIBC_TUNABLES -u RDV_HUGE_PAGES -u RDV_PROBE_PID " + env + " " +
                          RDV_HUGE_PAGES_PROBE + " one two";
  FILE* f = popen(cmd.c_str(), "r");
  EXPECT_NE(f, nullptr);
  char buf[512] = {};
  const bool got = f && std::fgets(buf, sizeof buf, f);
  if (f) {
    EXPECT_EQ(pclose(f), 0) << cmd;
  }
  EXPECT_TRUE(got) << cmd;
  Probe p;
  std::istringstream in(buf);
  in >> p.pid_before >> p.pid_after >> p.tunables >> p.argc;
  return p;
}

TEST(HugePages, ReexecutesOnceWithTheTunableInTheSameProcess) {
  const Probe p = run_probe("");
  EXPECT_EQ(p.tunables, "glibc.malloc.hugetlb=1");
  EXPECT_EQ(p.pid_before, p.pid_after);  // execv keeps the process
  EXPECT_EQ(p.argc, 3);                  // and its arguments
}

TEST(HugePages, AddsToTheUsersTunables) {
  EXPECT_EQ(run_probe("GLIBC_TUNABLES=glibc.malloc.arena_max=2").tunables,
            "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
}

TEST(HugePages, LeavesAnExplicitSettingAndTheOptOutAlone) {
  EXPECT_EQ(run_probe("GLIBC_TUNABLES=glibc.malloc.hugetlb=0").tunables, "glibc.malloc.hugetlb=0");
  EXPECT_EQ(run_probe("RDV_HUGE_PAGES=0").tunables, "-");
}

}  // namespace
