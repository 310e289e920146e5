// fork/exec with everything prepared in the parent. Between fork and exec the child of a
// threaded parent may only call async-signal-safe functions: another thread may have held the
// allocator's lock at the fork, so a malloc (std::string, std::vector, setenv) could deadlock.
#include "sacrwb/core/subprocess.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string_view>

#include "sacrwb/core/error.h"

extern char** environ;

namespace sacrwb::subprocess {
namespace {

// The step the child failed at, sent to the parent together with errno.
enum class Step : int { kStdin, kStdout, kStderr, kCwd, kExec };

struct ChildFailure {
  Step step;
  int error;
};

// One standard stream of the child, resolved in the parent.
struct StreamPlan {
  int target = 0;  // 0, 1 or 2
  Redirect::Kind kind = Redirect::Kind::kInherit;
  const char* path = nullptr;  // kNull, kFile, kAppend (owned by the Command)
  int flags = 0;
  int fd = -1;  // kFd
};

const char* stream_name(int target) {
  return target == 0 ? "stdin" : target == 1 ? "stdout" : "stderr";
}

StreamPlan plan_stream(const Command& c, int target, const Redirect& r) {
  StreamPlan p;
  p.target = target;
  p.kind = r.kind;
  p.fd = r.fd;
  const bool input = target == 0;
  switch (r.kind) {
    case Redirect::Kind::kInherit:
      break;
    case Redirect::Kind::kNull:
      p.path = "/dev/null";
      p.flags = input ? O_RDONLY : O_WRONLY;
      break;
    case Redirect::Kind::kFile:
      p.path = r.path.c_str();
      p.flags = input ? O_RDONLY : O_WRONLY | O_CREAT | O_TRUNC;
      break;
    case Redirect::Kind::kAppend:
      if (input) throw Error("cannot start " + c.program + ": stdin cannot be appended to");
      p.path = r.path.c_str();
      p.flags = O_WRONLY | O_CREAT | O_APPEND;
      break;
    case Redirect::Kind::kFd:
      if (r.fd < 0)
        throw Error("cannot start " + c.program + ": no descriptor given for its " +
                    stream_name(target));
      break;
    case Redirect::Kind::kToStdout:
      if (target != 2) throw Error("cannot start " + c.program + ": only stderr can go to stdout");
      break;
  }
  if (p.path && p.path[0] == '\0')
    throw Error("cannot start " + c.program + ": no file name given for its " +
                stream_name(target));
  // The descriptor opened in the child must not outlive the exec unless it is the stream.
  p.flags |= O_CLOEXEC;
  return p;
}

// In the child: async-signal-safe calls only.
bool apply_in_child(const StreamPlan& p) {
  int fd = -1;
  switch (p.kind) {
    case Redirect::Kind::kInherit:
      return true;
    case Redirect::Kind::kNull:
    case Redirect::Kind::kFile:
    case Redirect::Kind::kAppend:
      fd = ::open(p.path, p.flags, 0644);
      if (fd < 0) return false;
      break;
    case Redirect::Kind::kFd:
      fd = p.fd;
      break;
    case Redirect::Kind::kToStdout:
      fd = 1;
      break;
  }
  // dup2 clears close-on-exec on the copy; a descriptor that already is the stream keeps its
  // flag, so it is cleared by hand.
  if (fd == p.target) return ::fcntl(fd, F_SETFD, 0) == 0;
  return ::dup2(fd, p.target) >= 0;
}

[[noreturn]] void fail_in_child(int report_fd, Step step) {
  const ChildFailure f{step, errno};
  // A pipe write of a few bytes is atomic; nothing more can be done if it fails.
  [[maybe_unused]] const ssize_t n = ::write(report_fd, &f, sizeof f);
  ::_exit(127);
}

std::string failure_message(const Command& c, const ChildFailure& f) {
  std::string what;
  const auto stream = [&](const Redirect& r, int target) {
    if (r.kind == Redirect::Kind::kFile || r.kind == Redirect::Kind::kAppend)
      return "cannot open " + r.path + " for its " + stream_name(target) + ": ";
    if (r.kind == Redirect::Kind::kNull)
      return std::string("cannot open /dev/null for its ") + stream_name(target) + ": ";
    return std::string("cannot redirect its ") + stream_name(target) + ": ";
  };
  switch (f.step) {
    case Step::kStdin:
      what = stream(c.in, 0);
      break;
    case Step::kStdout:
      what = stream(c.out, 1);
      break;
    case Step::kStderr:
      what = stream(c.err, 2);
      break;
    case Step::kCwd:
      what = "cannot enter the directory " + c.cwd + ": ";
      break;
    case Step::kExec:
      break;
  }
  return "cannot start " + c.program + ": " + what + std::strerror(f.error);
}

// "NAME=value" for the child: this process's environment with `env` set on top.
std::vector<std::string> child_environment(const Command& c) {
  for (const auto& [name, value] : c.env)
    if (name.empty() || name.find('=') != std::string::npos)
      throw Error("cannot start " + c.program + ": '" + name +
                  "' is not an environment variable name");
  const auto overridden = [&](std::string_view name) {
    for (const auto& [n, v] : c.env)
      if (n == name) return true;
    return false;
  };
  std::vector<std::string> out;
  for (char** e = environ; e && *e; ++e) {
    const std::string_view entry(*e);
    if (!overridden(entry.substr(0, entry.find('=')))) out.emplace_back(entry);
  }
  for (std::size_t i = 0; i < c.env.size(); ++i) {
    bool later = false;  // the last of several settings of one name wins
    for (std::size_t j = i + 1; j < c.env.size(); ++j)
      later = later || c.env[j].first == c.env[i].first;
    if (!later) out.push_back(c.env[i].first + "=" + c.env[i].second);
  }
  return out;
}

pid_t wait_for(pid_t pid, int* status) {
  pid_t r;
  while ((r = ::waitpid(pid, status, 0)) < 0 && errno == EINTR) {
  }
  return r;
}

void close_quietly(int fd) {
  if (fd >= 0) ::close(fd);
}

}  // namespace

pid_t spawn(const Command& c) {
  if (c.program.empty()) throw Error("cannot start a process: no program given");
  // Everything the child touches, made before fork.
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(c.program.c_str()));
  for (const auto& a : c.args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::vector<std::string> env = child_environment(c);
  std::vector<char*> envp;
  for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  const StreamPlan streams[] = {plan_stream(c, 0, c.in), plan_stream(c, 1, c.out),
                                plan_stream(c, 2, c.err)};
  const Step stream_steps[] = {Step::kStdin, Step::kStdout, Step::kStderr};
  const char* const program = c.program.c_str();
  const char* const cwd = c.cwd.empty() ? nullptr : c.cwd.c_str();

  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0)
    throw Error("cannot start " + c.program + ": cannot create a pipe: " + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    close_quietly(report[0]);
    close_quietly(report[1]);
    throw Error("cannot start " + c.program + ": fork failed: " + std::strerror(err));
  }
  if (pid == 0) {  // the child
    ::close(report[0]);
    for (int i = 0; i < 3; ++i)
      if (!apply_in_child(streams[i])) fail_in_child(report[1], stream_steps[i]);
    if (cwd && ::chdir(cwd) != 0) fail_in_child(report[1], Step::kCwd);
    ::execve(program, argv.data(), envp.data());
    fail_in_child(report[1], Step::kExec);
  }
  ::close(report[1]);
  ChildFailure failure{};
  ssize_t n;
  while ((n = ::read(report[0], &failure, sizeof failure)) < 0 && errno == EINTR) {
  }
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof failure)) {  // the exec did not happen
    int status = 0;
    wait_for(pid, &status);
    throw Error(failure_message(c, failure));
  }
  return pid;
}

int exit_code(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  return 128 + (WIFSIGNALED(wait_status) ? WTERMSIG(wait_status) : 0);
}

int run(const Command& c) {
  const pid_t pid = spawn(c);
  int status = 0;
  if (wait_for(pid, &status) < 0)
    throw Error("waiting for " + c.program + " failed: " + std::strerror(errno));
  return exit_code(status);
}

Output run_capture(const Command& command) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw Error("cannot start " + command.program +
                ": cannot create a pipe: " + std::strerror(errno));
  Command c = command;
  c.out = Redirect::descriptor(fds[1]);
  c.err = Redirect::to_stdout();
  pid_t pid = -1;
  try {
    pid = spawn(c);
  } catch (...) {
    close_quietly(fds[0]);
    close_quietly(fds[1]);
    throw;
  }
  ::close(fds[1]);  // the child's copies remain: EOF when it has exited
  Output r;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0)
      r.text.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR)
      break;
  }
  ::close(fds[0]);
  int status = 0;
  if (wait_for(pid, &status) < 0)
    throw Error("waiting for " + c.program + " failed: " + std::strerror(errno));
  r.exit_code = exit_code(status);
  return r;
}

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream dirs(path);
  std::string d;
  while (std::getline(dirs, d, ':')) {
    if (d.empty()) d = ".";
    const std::string candidate = d + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

}  // namespace sacrwb::subprocess
