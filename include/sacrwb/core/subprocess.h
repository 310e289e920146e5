// Child processes (gnuplot, training processes, data-parallel ranks) started safely from a
// threaded program: the argument and environment arrays and every file name are prepared
// before fork, and the child calls only functions POSIX lists as async-signal-safe (open, dup2,
// fcntl, chdir, execve, write, _exit) until the new program runs. POSIX systems.
#pragma once

#include <sys/types.h>

#include <string>
#include <utility>
#include <vector>

namespace sacrwb::subprocess {

// Where one standard stream of the child goes.
struct Redirect {
  enum class Kind {
    kInherit,   // this process's stream
    kNull,      // /dev/null
    kFile,      // `path`: read (stdin), or created with mode 0644 and truncated
    kAppend,    // `path`: created with mode 0644 and appended to
    kFd,        // `fd`, a descriptor of this process above 2
    kToStdout,  // stderr only: wherever the child's stdout goes
  };
  Kind kind = Kind::kInherit;
  std::string path;
  int fd = -1;

  static Redirect inherit() { return {}; }
  static Redirect null() { return {Kind::kNull, "", -1}; }
  static Redirect file(std::string p) { return {Kind::kFile, std::move(p), -1}; }
  static Redirect append(std::string p) { return {Kind::kAppend, std::move(p), -1}; }
  static Redirect descriptor(int d) { return {Kind::kFd, "", d}; }
  static Redirect to_stdout() { return {Kind::kToStdout, "", -1}; }
};

struct Command {
  std::string program;            // a path; PATH is not searched (see find_on_path)
  std::vector<std::string> args;  // argv[1], argv[2], ...; argv[0] is `program`
  // Variables set for the child on top of this process's environment (replacing any of the
  // same name).
  std::vector<std::pair<std::string, std::string>> env;
  std::string cwd;  // the child's working directory; empty: this process's
  Redirect in, out, err;
};

// Starts `command` and returns its pid; the caller reaps it (waitpid). Throws Error naming the
// program and the reason when it cannot start: fork failed, a redirected file cannot be
// opened, `cwd` cannot be entered or exec failed (the child reports its errno through a
// close-on-exec pipe and exits with 127, so no half-started child is left behind).
pid_t spawn(const Command& command);

// The exit code of a waitpid status: the program's own, or 128 + the signal that ended it (the
// shell's convention).
int exit_code(int wait_status);

// Runs `command` to its end; returns its exit code (as exit_code). Throws as spawn.
int run(const Command& command);

struct Output {
  int exit_code = -1;
  std::string text;  // stdout and stderr together, in the order written
};

// Runs `command` with its stdout and stderr into one pipe (its `out` and `err` are ignored)
// and returns the exit code and everything written. Throws as spawn.
Output run_capture(const Command& command);

// The first executable PATH/PROGRAM for the directories of $PATH (an empty entry is "."), or
// "" when there is none.
std::string find_on_path(const std::string& program);

}  // namespace sacrwb::subprocess
