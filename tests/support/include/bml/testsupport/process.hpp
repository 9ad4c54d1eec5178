#pragma once
// Child processes for tests that run the bmlicap binary as a user does.
#include <sys/types.h>

#include <string>
#include <vector>

namespace bml::test {

struct CommandResult {
  int code;            // exit status, -1 when killed by a signal
  std::string output;  // stdout and stderr together
};

// Runs `command` through /bin/sh with stdin from /dev/null, capturing its output.
CommandResult run_command(const std::string& command);
// Starts argv[0] with `argv` (no shell) and returns its pid.
pid_t spawn(const std::vector<std::string>& argv);
// Waits for `child`: its exit status, or -1 when a signal ended it.
int wait_exit(pid_t child);

}  // namespace bml::test
