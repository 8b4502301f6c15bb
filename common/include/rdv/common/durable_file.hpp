#pragma once

// Durable files for restart and resume (docs/distributed.md, "Lifecycle and recovery"): a
// checkpoint is replaced atomically (write a temporary file in the same folder, fsync, rename),
// so a process killed at any instant leaves either the old or the new checkpoint, never a
// torn one.

#include <filesystem>
#include <optional>
#include <string>

namespace rdv::common {

/// Replaces `path` by `text` atomically. Throws InputError when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

/// The content of `path`, or nullopt when it does not exist. Throws InputError when it
/// exists but cannot be read.
std::optional<std::string> read_file_if_exists(const std::filesystem::path& path);

}  // namespace rdv::common
