// Durable files for restart and resume (common/include/rdv/common/durable_file.hpp).

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "rdv/common/durable_file.hpp"
#include "rdv/common/error.hpp"

namespace rdv::common {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir() {
  const fs::path d = fs::temp_directory_path() / ("rdv-durable-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(DurableFile, ReplacesTheWholeFileAndLeavesNoTemporary) {
  const fs::path d = fresh_dir();
  const fs::path f = d / "checkpoint.json";
  EXPECT_FALSE(read_file_if_exists(f).has_value());
  write_file_atomically(f, std::string(10000, 'a'));
  write_file_atomically(f, "short");
  EXPECT_EQ(read_file_if_exists(f).value(), "short");  // not "short" + the old tail
  EXPECT_FALSE(fs::exists(d / "checkpoint.json.tmp"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 1u);
  fs::remove_all(d);
}

TEST(DurableFile, ATornTemporaryNeverReplacesTheCheckpoint) {
  // A process killed while writing leaves at most a stray temporary: the checkpoint itself is
  // the last complete version, and the next write replaces the temporary.
  const fs::path d = fresh_dir();
  const fs::path f = d / "c.json";
  write_file_atomically(f, "{\"v\":1}");
  std::ofstream(d / "c.json.tmp") << "{\"v\":";
  EXPECT_EQ(read_file_if_exists(f).value(), "{\"v\":1}");
  write_file_atomically(f, "{\"v\":2}");
  EXPECT_EQ(read_file_if_exists(f).value(), "{\"v\":2}");
  EXPECT_FALSE(fs::exists(d / "c.json.tmp"));
  fs::remove_all(d);
}

TEST(DurableFile, UnwritableFolderThrowsStorageError) {
  EXPECT_THROW(write_file_atomically("/proc/no-such-folder/x.json", "x"), StorageError);
}

}  // namespace
}  // namespace rdv::common
