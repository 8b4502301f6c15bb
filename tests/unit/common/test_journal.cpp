// Append-only journals (common/include/rdv/common/journal.hpp): whole records, a torn last line
// dropped and cut off, failed writes named and never left half-written.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "rdv/common/durable_file.hpp"
#include "rdv/common/error.hpp"
#include "rdv/common/journal.hpp"

namespace rdv::common {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir() {
  const fs::path d = fs::temp_directory_path() / ("rdv-journal-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Journal, AppendsWholeLinesThatAReaderSeesAtOnce) {
  const fs::path d = fresh_dir();
  const fs::path f = d / "log.jsonl";
  EXPECT_FALSE(read_journal(f).has_value());
  {
    Journal j(f, Journal::Mode::kAppend);
    j.append(nlohmann::json{{"kind", "a"}, {"n", 1}});
    // Visible to another reader before any sync or close (a kill now keeps it).
    const auto c = read_journal(f);
    ASSERT_TRUE(c.has_value());
    ASSERT_EQ(c->records.size(), 1u);
    EXPECT_EQ(c->records[0].at("n"), 1);
    j.append(std::string(R"({"kind":"b"})"));
    j.sync();
  }
  {
    Journal j(f, Journal::Mode::kAppend);  // reopened: appends after what is there
    j.append(nlohmann::json{{"kind", "c"}});
  }
  const auto c = read_journal(f).value();
  ASSERT_EQ(c.records.size(), 3u);
  EXPECT_EQ(c.lines[1], R"({"kind":"b"})");
  EXPECT_EQ(c.records[2].at("kind"), "c");
  EXPECT_EQ(c.torn_bytes, 0u);
  EXPECT_EQ(c.valid_bytes, fs::file_size(f));
  fs::remove_all(d);
}

TEST(Journal, ATornLastLineIsNotARecordAndIsCutOffBeforeTheNextAppend) {
  const fs::path d = fresh_dir();
  const fs::path f = d / "log.jsonl";
  std::ofstream(f) << "{\"n\":1}\n{\"n\":2}\n{\"n\":";  // a crash in the middle of the third write
  const auto torn = read_journal(f).value();
  EXPECT_EQ(torn.records.size(), 2u);
  EXPECT_EQ(torn.torn_bytes, 5u);
  EXPECT_EQ(torn.valid_bytes, 16u);
  {
    Journal j(f, Journal::Mode::kAppend);
    j.append(nlohmann::json{{"n", 3}});
  }
  const auto c = read_journal(f).value();
  ASSERT_EQ(c.records.size(), 3u);
  EXPECT_EQ(c.records[2].at("n"), 3);
  EXPECT_EQ(c.torn_bytes, 0u);
  fs::remove_all(d);
}

TEST(Journal, TruncateModeStartsEmpty) {
  const fs::path d = fresh_dir();
  const fs::path f = d / "log.jsonl";
  std::ofstream(f) << "{\"old\":1}\n";
  {
    Journal j(f, Journal::Mode::kTruncate);
    j.append(nlohmann::json{{"new", 1}});
  }
  const auto c = read_journal(f).value();
  ASSERT_EQ(c.records.size(), 1u);
  EXPECT_TRUE(c.records[0].contains("new"));
  fs::remove_all(d);
}

TEST(Journal, AnInvalidCompleteLineIsAnErrorNamingTheByte) {
  const fs::path d = fresh_dir();
  const fs::path f = d / "log.jsonl";
  std::ofstream(f) << "{\"n\":1}\nnot json\n";
  try {
    read_journal(f);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), f.string() + " has an invalid line at byte 8");
  }
  fs::remove_all(d);
}

TEST(Journal, AFileThatCannotBeOpenedIsAStorageError) {
  try {
    Journal j("/proc/no-such-folder/log.jsonl", Journal::Mode::kAppend);
    FAIL() << "no error";
  } catch (const StorageError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open /proc/no-such-folder/log.jsonl: No such file or directory");
  }
}

TEST(Journal, AFullDeviceIsAStorageErrorAndLeavesNoPartialRecord) {
  // /dev/full accepts opens and fails every write with ENOSPC.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  Journal j("/dev/full", Journal::Mode::kAppend);
  try {
    j.append(nlohmann::json{{"n", 1}});
    FAIL() << "no error";
  } catch (const StorageError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write /dev/full: No space left on device");
  }
}

}  // namespace
}  // namespace rdv::common
