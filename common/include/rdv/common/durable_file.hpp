#pragma once

// Durable files for restart and resume (docs/distributed.md, "Lifecycle and recovery"): a
// file is replaced atomically (write a temporary file in the same folder, fsync, rename, fsync
// the folder), so a process killed or a machine crashed at any instant leaves either the old or
// the new file, never a torn one. Used for files written once or rarely (policy, summary); what
// is written at every event goes to a Journal (rdv/common/journal.hpp).

#include <filesystem>
#include <optional>
#include <string>

namespace rdv::common {

/// Replaces `path` by `text` atomically. Throws StorageError (naming the file and the system's
/// reason; no temporary is left) when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

/// The content of `path`, or nullopt when it does not exist. Throws InputError when it
/// exists but cannot be read.
std::optional<std::string> read_file_if_exists(const std::filesystem::path& path);

}  // namespace rdv::common
