#pragma once

#include <stdexcept>
#include <string>

namespace rdv {

/// Base of every exception the project throws for misuse or bad input.
/// Caught at `main`, printed as one line, mapped to a non-zero exit code.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A scenario file that is missing, unreadable or invalid. The message names the
/// JSON path and the problem, e.g. `ugv.task_nodes[2]: unknown road node "r99"`.
class ScenarioError : public Error {
 public:
  using Error::Error;
};

/// Any other invalid input: a bad CLI value, a malformed policy file or situation.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A file that cannot be written (disk full, read-only, quota, no such folder): the message
/// names the file and the system's reason.
class StorageError : public Error {
 public:
  using Error::Error;
};

}  // namespace rdv
