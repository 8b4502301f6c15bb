#pragma once

// The rule of a team or vehicle id, one implementation: the command-line check
// (common::identifier() in cli_checks.hpp) and the vehicle ids of a fleet scenario
// (docs/scenario.md, "Fleets") both use it.

#include <cctype>
#include <cstddef>
#include <cstdio>
#include <string>

namespace rdv::common {

/// The longest team or vehicle id: with "planner@" it names a DDS participant, and it keys
/// every message (docs/distributed.md, "Teams").
inline constexpr std::size_t kMaxIdLength = 64;

/// Why `text` is not a team or vehicle id ("" when it is): 1 to kMaxIdLength characters of
/// A-Z a-z 0-9 _ . - (ASCII: ids become participant names, message keys and file names of
/// checkpoints and credentials).
inline std::string identifier_problem(const std::string& text) {
  if (text.empty() || text.size() > kMaxIdLength)
    return "must be 1 to " + std::to_string(kMaxIdLength) + " characters, got " + std::to_string(text.size());
  for (const unsigned char c : text)
    if (!(c < 0x80 && std::isalnum(c)) && c != '_' && c != '.' && c != '-') {
      char what[32];
      if (c < 0x20 || c >= 0x7f)
        std::snprintf(what, sizeof what, "byte 0x%02X", c);
      else
        std::snprintf(what, sizeof what, "\"%c\"", c);
      return std::string("may hold only A-Z a-z 0-9 _ . - (got ") + what + ")";
    }
  return {};
}

}  // namespace rdv::common
