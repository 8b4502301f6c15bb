// The vehicles' checkpoint (rdv/dds/node_support.hpp): a journal of state changes that folds back
// into the last state saved, survives a torn last record, and restarts for another mission.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "rdv/common/error.hpp"
#include "rdv/common/journal.hpp"
#include "rdv/dds/node_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using rdv::dds::Checkpoint;

fs::path fresh_dir() {
  const fs::path d = fs::temp_directory_path() / ("rdv-checkpoint-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

json state(std::uint64_t mission, int commands, int reports) {
  json c = json::array();
  for (int i = 0; i < commands; ++i) c.push_back({{"request_id", i + 1}, {"k", i}});
  return {{"mission_id", mission}, {"commands", c}, {"reports_sent", reports}, {"finished", false}};
}

TEST(Checkpoint, FoldsBackIntoTheLastSavedStateAndAppendsOnlyTheChange) {
  const fs::path d = fresh_dir();
  {
    Checkpoint cp(d, "uav1@t");
    EXPECT_FALSE(cp.load().has_value());
    for (int i = 0; i <= 5; ++i) cp.save(state(7, i, 2 * i));
    cp.save(state(7, 5, 10));  // no change: nothing written
  }
  const auto content = rdv::common::read_journal(d / "uav1@t.checkpoint.jsonl").value();
  ASSERT_EQ(content.records.size(), 6u);
  EXPECT_TRUE(content.records[0].contains("state"));
  // Each later record holds the one new command and the new count, not the whole journal.
  EXPECT_EQ(content.records[3], json({{"push", {{"commands", {{{"request_id", 3}, {"k", 2}}}}}}, {"set", {{"reports_sent", 6}}}}));
  Checkpoint again(d, "uav1@t");
  EXPECT_EQ(again.load().value(), state(7, 5, 10));
  // A command taken back (an array that shrank) is saved whole.
  again.save(state(7, 4, 10));
  EXPECT_EQ(Checkpoint(d, "uav1@t").load().value(), state(7, 4, 10));
  fs::remove_all(d);
}

TEST(Checkpoint, ATornLastRecordLeavesTheStateBeforeIt) {
  const fs::path d = fresh_dir();
  {
    Checkpoint cp(d, "uav");
    cp.save(state(7, 1, 0));
    cp.save(state(7, 2, 0));
  }
  std::ofstream(d / "uav.checkpoint.jsonl", std::ios::app) << R"({"push":{"commands":[{"request_id")";
  Checkpoint cp(d, "uav");
  EXPECT_EQ(cp.load().value(), state(7, 2, 0));
  cp.save(state(7, 3, 0));  // appended on a line of its own
  EXPECT_EQ(Checkpoint(d, "uav").load().value(), state(7, 3, 0));
  fs::remove_all(d);
}

TEST(Checkpoint, AnotherMissionStartsANewJournalAndRemoveDeletesIt) {
  const fs::path d = fresh_dir();
  Checkpoint cp(d, "ugv");
  cp.save(state(7, 3, 1));
  Checkpoint other(d, "ugv");
  EXPECT_EQ(other.load().value().at("mission_id"), 7);
  other.save(state(8, 1, 0));  // the next mission
  EXPECT_EQ(rdv::common::read_journal(d / "ugv.checkpoint.jsonl").value().records.size(), 1u);
  EXPECT_EQ(Checkpoint(d, "ugv").load().value(), state(8, 1, 0));
  other.remove();
  EXPECT_FALSE(fs::exists(d / "ugv.checkpoint.jsonl"));
  fs::remove_all(d);
}

TEST(Checkpoint, ACorruptFileIsAnInputErrorNamingIt) {
  const fs::path d = fresh_dir();
  fs::create_directories(d);
  std::ofstream(d / "uav.checkpoint.jsonl") << "{\"set\":{\"a\":1}}\n";  // a change before any state
  Checkpoint cp(d, "uav");
  try {
    cp.load();
    FAIL() << "no error";
  } catch (const rdv::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "corrupt checkpoint " + (d / "uav.checkpoint.jsonl").string() +
                                         ": a change before the first state record");
  }
  fs::remove_all(d);
}

TEST(Checkpoint, AStateFolderThatCannotBeMadeIsAStorageError) {
  EXPECT_THROW(Checkpoint("/proc/no-such-folder/state", "uav"), rdv::StorageError);
}

}  // namespace
