#pragma once
// Error types shared by every module. Each maps to one exit code of the CLI:
// InputError (bad usage, config or input file) exits 2, anything else exits 1.
#include <stdexcept>
#include <string>

namespace bml {

// Where in a file something went wrong; line/col are 1-based, 0 = unknown.
struct Location {
  std::string file;
  int line = 0;
  int col = 0;
  // "file:line:col", "file:line" or "file" depending on what is known.
  std::string str() const;
};

// Bad usage, config or input data: the user can fix it. Exit code 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
  // "<file:line:col>: <what>"
  InputError(const Location& where, const std::string& what);
};

// A failure while doing valid work (I/O, disk full, numerical breakdown). Exit code 1.
class RuntimeError : public std::runtime_error {
 public:
  explicit RuntimeError(const std::string& what) : std::runtime_error(what) {}
};

// A resource cap was reached (memory, rays, points): the run stops cleanly. Exit code 1.
class ResourceError : public RuntimeError {
 public:
  explicit ResourceError(const std::string& what) : RuntimeError(what) {}
};

// Exit codes of the bmlicap binary.
enum ExitCode : int { kExitOk = 0, kExitRuntime = 1, kExitInput = 2 };

}  // namespace bml
