// Full disks (docs/distributed.md, "What is on disk when"): a small tmpfs that the test mounts
// (as root) and always unmounts, filled to the last byte, as a vehicle's --state-dir or the
// planner's --out. Each ends the mission at once with a stated outcome naming the vehicle and
// the file, and the mission log stays valid JSON lines to its last line. Without root (mount)
// the tests are skipped with the reason.

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "mission_fixture.hpp"

namespace {

using namespace rdv::itest;
using namespace std::chrono_literals;

/// A tmpfs of `size_kib` at `dir`, filled to the last byte, then `free_kib` given back.
class FullFs {
 public:
  FullFs(fs::path dir, int size_kib, int free_kib = 0) : dir_(std::move(dir)) {
    fs::create_directories(dir_);
    const std::string opts = "size=" + std::to_string(size_kib) + "k,mode=0755";
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, opts.c_str()) != 0) {
      why_ = std::string("mount tmpfs: ") + std::strerror(errno);
      return;
    }
    mounted_ = true;
    std::FILE* f = std::fopen((dir_ / "filler").c_str(), "wb");
    const std::vector<char> block(4096, 'x');
    while (f && std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
    }
    if (f) std::fclose(f);  // the last partial block: the file system is full
    for (char c = 'a'; c < 'a' + 64; ++c) {  // and the blocks a short file could still get
      std::FILE* g = std::fopen((dir_ / (std::string("fill_") + c)).c_str(), "wb");
      if (!g) break;
      while (std::fputc('x', g) != EOF && std::fflush(g) == 0) {
      }
      std::fclose(g);
    }
    if (free_kib > 0) fs::resize_file(dir_ / "filler", fs::file_size(dir_ / "filler") - 1024u * free_kib);
  }
  ~FullFs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const std::string& skip_reason() const { return why_; }
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string why_;
};

/// A tmpfs at `dir` mounted read-only (as a read-only disk or a read-only bind of one is).
class ReadOnlyFs {
 public:
  explicit ReadOnlyFs(fs::path dir) : dir_(std::move(dir)) {
    fs::create_directories(dir_);
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", MS_RDONLY, "size=64k,mode=0755") != 0) {
      why_ = std::string("mount tmpfs read-only: ") + std::strerror(errno);
      return;
    }
    mounted_ = true;
  }
  ~ReadOnlyFs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const std::string& skip_reason() const { return why_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string why_;
};

std::string root_skip_reason() { return ::geteuid() == 0 ? "" : "needs root to mount a small tmpfs (CI runs as root)"; }

/// `args` with the value of `option` replaced by `value`.
std::vector<std::string> with_option(std::vector<std::string> args, const std::string& option, const std::string& value) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == option) args[i + 1] = value;
  return args;
}

void expect_log_valid_to_the_last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    EXPECT_NO_THROW((void)json::parse(line)) << "line " << n << " of " << log;
    last = line;
  }
  EXPECT_GT(n, 0);
  EXPECT_EQ(json::parse(last).value("kind", ""), "outcome") << last;
}

class FullStateFolder : public ::testing::TestWithParam<std::string> {};

TEST_P(FullStateFolder, EndsTheMissionAsAbortedNamingTheVehicleAndTheFile) {
  const std::string role = GetParam();
  if (const std::string why = root_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  MissionSpec o = spec("toy", 1);
  const fs::path state = work_dir("_fs") / (role + "_state");
  FullFs full(state, 64);
  if (!full.skip_reason().empty()) GTEST_SKIP() << full.skip_reason();
  o.wrap = [role, state](const std::string& r, std::vector<std::string> args) {
    return r == role ? with_option(std::move(args), "--state-dir", state.string()) : args;
  };
  Mission m(o);
  m.start_all();
  const auto planner_rc = m.planner->wait_exit(30s);
  ASSERT_TRUE(planner_rc.has_value()) << "the planner did not end the mission:\n" << m.planner->output();
  EXPECT_EQ(*planner_rc, 2) << m.planner->output();  // aborted
  const std::string id = role == "uav" ? "uav1" : "ugv1";
  const json s = m.summary();
  EXPECT_EQ(s.at("outcome"), "aborted");
  const std::string reason = s.at("reason");
  EXPECT_EQ(reason.rfind("storage: " + id + ": ", 0), 0u) << reason;
  EXPECT_NE(reason.find("cannot write " + (state / (id + "@" + m.team() + ".checkpoint.jsonl")).string() + ": No space left on device"),
            std::string::npos)
      << reason;
  auto& victim = m.process(role);
  const auto victim_rc = victim->wait_exit(30s);
  ASSERT_TRUE(victim_rc.has_value()) << victim->output();
  EXPECT_EQ(*victim_rc, 1) << victim->output();
  EXPECT_NE(victim->output().find("this vehicle cannot resume after a crash; the planner is told and ends the mission"),
            std::string::npos)
      << victim->output();
  auto& other = m.process(role == "uav" ? "ugv" : "uav");
  const auto other_rc = other->wait_exit(30s);
  ASSERT_TRUE(other_rc.has_value()) << other->output();
  EXPECT_EQ(*other_rc, 0) << other->output();
  expect_log_valid_to_the_last_line(m.dir() / "mission_log.jsonl");
  std::printf("[storage] %s's --state-dir full: %s\n", role.c_str(), reason.c_str());
}

/// The planner's --out fills up mid-mission: the mission log ends at its last whole record, the
/// mission ends as aborted at once (nothing more is sent), no summary is claimed and no .tmp left.
TEST(Storage, APlannerOutFolderThatFillsUpEndsTheMissionWithTheLogWholeToItsLastRecord) {
  if (const std::string why = root_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  MissionSpec o = spec("isr_paper_short", 1);
  const fs::path out = work_dir("_fs") / "out";
  FullFs full(out, 256, 12);  // room for some records of the mission, not all
  if (!full.skip_reason().empty()) GTEST_SKIP() << full.skip_reason();
  o.wrap = [out](const std::string& r, std::vector<std::string> args) {
    return r == "planner" ? with_option(std::move(args), "--out", out.string()) : args;
  };
  Mission m(o);
  m.start_all();
  const auto rc = m.planner->wait_exit(30s);
  ASSERT_TRUE(rc.has_value()) << m.planner->output();
  EXPECT_EQ(*rc, 1) << m.planner->output();  // no summary could be written
  const std::string log = (out / "mission_log.jsonl").string();
  EXPECT_NE(m.planner->output().find("cannot write " + log + ": No space left on device"), std::string::npos)
      << m.planner->output();
  EXPECT_NE(m.planner->output().find("the mission log ends at its last whole record; ending the mission as aborted"),
            std::string::npos)
      << m.planner->output();
  EXPECT_NE(m.planner->output().find("no summary ("), std::string::npos) << m.planner->output();
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  for (const auto& e : fs::directory_iterator(out)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  std::ifstream in(log);
  std::string line;
  int n = 0;
  bool outcome = false;
  while (std::getline(in, line)) {
    ++n;
    EXPECT_NO_THROW((void)json::parse(line)) << "line " << n;
    outcome = outcome || json::parse(line).value("kind", "") == "outcome";
  }
  EXPECT_GT(n, 3) << "the log filled up before the mission started";
  EXPECT_FALSE(outcome) << "the outcome record could not have fitted";
  for (const char* role : {"uav", "ugv"}) {
    const auto vrc = m.process(role)->wait_exit(30s);
    ASSERT_TRUE(vrc.has_value()) << m.process(role)->output();
    EXPECT_EQ(*vrc, 0) << m.process(role)->output();  // told the mission is aborted
  }
  std::printf("[storage] planner --out full after %d records: exit 1, no summary, log whole\n", n);
}

// A read-only --out (the planner) or --state-dir (a vehicle) is refused before anything starts:
// one line naming the option, the folder and the reason, exit 2 (a bad command line), nothing
// written, no DDS participant made.
class ReadOnlyFolder : public ::testing::TestWithParam<std::string> {};

TEST_P(ReadOnlyFolder, IsRefusedBeforeAnythingStartsWithOneLine) {
  if (const std::string why = root_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  const std::string role = GetParam();
  const std::string option = role == "planner" ? "--out" : "--state-dir";
  const fs::path dir = work_dir("_ro_" + role) / "ro";
  ReadOnlyFs ro(dir);
  if (!ro.skip_reason().empty()) GTEST_SKIP() << ro.skip_reason();
  MissionSpec o = spec("toy", 1);
  o.wrap = [&](const std::string& r, std::vector<std::string> args) {
    return r == role ? with_option(std::move(args), option, dir.string()) : args;
  };
  Mission m(o);
  if (role == "planner") m.start_planner();
  if (role == "uav") m.start_uav();
  if (role == "ugv") m.start_ugv();
  auto& p = m.process(role);
  const auto rc = p->wait_exit(20s);
  ASSERT_TRUE(rc.has_value()) << p->output();
  EXPECT_EQ(*rc, 2) << p->output();
  const std::string line = option + ": cannot write into " + dir.string() + ": folder " + dir.string() +
                           " does not take new files (Read-only file system)";
  EXPECT_TRUE(p->output_contains(line)) << p->output();
  EXPECT_TRUE(fs::is_empty(dir));
  std::printf("[storage] %s %s read-only: exit 2, \"%s\"\n", role.c_str(), option.c_str(), line.c_str());
}

INSTANTIATE_TEST_SUITE_P(Storage, ReadOnlyFolder, ::testing::Values("planner", "uav", "ugv"),
                         [](const auto& info) { return info.param; });

INSTANTIATE_TEST_SUITE_P(Storage, FullStateFolder, ::testing::Values("uav", "ugv"),
                         [](const auto& info) { return info.param; });

}  // namespace
