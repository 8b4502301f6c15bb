#pragma once

// Append-only record files (write-ahead journals) for restart and resume (docs/distributed.md,
// "What is on disk when"): the planner's mission log and the vehicles' checkpoints.
//
// Each record is one JSON line written with a single write(2) of the whole line, so:
// - once append() has returned, the record is in the kernel: a kill of this process at any later
//   instant keeps it (the page cache outlives the process), and a reader sees whole records;
// - a record is never left half-written by a failed write: a short or failed write is cut back
//   to the record before it and reported (StorageError naming the file);
// - against a crash of the whole machine, a background thread (group commit) fdatasyncs every
//   journal written to, 20 ms after the first record of a pass, off the caller's thread: a crash
//   loses at most the records of the last ~20 ms (plus the sync's own time), never a record in
//   the middle, and a torn last line is dropped on read.
//
// No fsync sits between a record and the message it precedes: a process kill cannot reorder them.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rdv::common {

/// The complete records of a journal file, in order (nullopt: no such file). A last line
/// without its newline (cut by a crash in the middle of a write) is not a record; `torn_bytes`
/// receives its length. Throws InputError on a line that is not JSON or when the file cannot
/// be read.
struct JournalContent {
  std::vector<nlohmann::json> records;
  std::vector<std::string> lines;  ///< the records as written (without the newline)
  std::size_t valid_bytes = 0;     ///< bytes up to the end of the last complete line
  std::size_t torn_bytes = 0;      ///< bytes after it (a torn last line)
};
std::optional<JournalContent> read_journal(const std::filesystem::path& path);

/// An append-only journal file. Not thread-safe (one owner thread); its background sync is.
class Journal {
 public:
  enum class Mode { kAppend, kTruncate };
  /// Opens (creating) `path` for appending; kTruncate starts it empty. A torn last line left by
  /// a crash is cut off first, so the next record starts on a line of its own. Throws
  /// StorageError when the file cannot be opened.
  Journal(const std::filesystem::path& path, Mode mode);
  ~Journal();  ///< syncs what was appended, then closes
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Appends `line` + '\n' in one write. Throws StorageError (the journal keeps its previous
  /// records, the partial one is cut off) when it cannot be written whole.
  void append(const std::string& line);
  void append(const nlohmann::json& record) { append(record.dump()); }
  /// Makes every appended record durable now (fdatasync), on the calling thread.
  void sync();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::shared_ptr<struct JournalFile> file_;  ///< shared with the background syncer
};

}  // namespace rdv::common
