// The subprocess helper: exit codes, the environment the child sees, redirections and the
// errors for a child that cannot start. Runs /bin/sh and /bin/cat (POSIX).
#include "sacrwb/core/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "sacrwb/core/error.h"

namespace sacrwb::subprocess {
namespace {
namespace fs = std::filesystem;

constexpr const char* kShell = "/bin/sh";

Command shell(const std::string& script) {
  Command c;
  c.program = kShell;
  c.args = {"-c", script};
  return c;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The message of the Error `f` throws, or "" when it throws none.
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class SubprocessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "sacrwb-subprocess-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

TEST(Subprocess, RunReturnsTheExitCode) {
  EXPECT_EQ(run(shell("exit 0")), 0);
  EXPECT_EQ(run(shell("exit 3")), 3);
  EXPECT_EQ(run(shell("exit 255")), 255);
}

TEST(Subprocess, AChildEndedByASignalIs128PlusTheSignal) {
  EXPECT_EQ(run(shell("kill -TERM $$")), 128 + SIGTERM);
}

TEST(Subprocess, SpawnReturnsAPidTheCallerWaitsFor) {
  const pid_t pid = spawn(shell("exit 7"));
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_EQ(exit_code(status), 7);
}

TEST(Subprocess, TheChildSeesTheVariablesSetForIt) {
  Command c = shell("test \"$FOO\" = bar");
  EXPECT_NE(run(c), 0);  // not set in this process
  c.env = {{"FOO", "bar"}};
  EXPECT_EQ(run(c), 0);
  EXPECT_EQ(std::getenv("FOO"), nullptr);  // this process's environment is left as it was
}

TEST(Subprocess, SetVariablesReplaceInheritedOnesAndTheRestIsInherited) {
  ASSERT_EQ(::setenv("SACRWB_TEST_REPLACED", "old", 1), 0);
  ASSERT_EQ(::setenv("SACRWB_TEST_KEPT", "kept", 1), 0);
  Command c = shell(
      "test \"$SACRWB_TEST_REPLACED\" = new && test \"$SACRWB_TEST_KEPT\" = kept && "
      "test \"$(env | grep -c '^SACRWB_TEST_REPLACED=')\" = 1");
  c.env = {{"SACRWB_TEST_REPLACED", "first"}, {"SACRWB_TEST_REPLACED", "new"}};
  EXPECT_EQ(run(c), 0);
  EXPECT_STREQ(std::getenv("SACRWB_TEST_REPLACED"), "old");
  ::unsetenv("SACRWB_TEST_REPLACED");
  ::unsetenv("SACRWB_TEST_KEPT");
}

TEST(Subprocess, ABadVariableNameIsAnError) {
  Command c = shell("true");
  c.env = {{"A=B", "x"}};
  EXPECT_NE(error_of([&] { run(c); }).find("'A=B'"), std::string::npos);
}

TEST_F(SubprocessTest, StdoutAndStderrGoToTheirFiles) {
  Command c = shell("echo hello; echo oops >&2; exit 2");
  c.out = Redirect::file((dir_ / "out.txt").string());
  c.err = Redirect::file((dir_ / "err.txt").string());
  EXPECT_EQ(run(c), 2);
  EXPECT_EQ(slurp(dir_ / "out.txt"), "hello\n");
  EXPECT_EQ(slurp(dir_ / "err.txt"), "oops\n");
  EXPECT_EQ(run(c), 2);  // a file is truncated
  EXPECT_EQ(slurp(dir_ / "out.txt"), "hello\n");
}

TEST_F(SubprocessTest, AppendAddsToTheFileAndStderrCanFollowStdout) {
  Command c = shell("echo out; echo err >&2");
  c.out = Redirect::append((dir_ / "log.txt").string());
  c.err = Redirect::to_stdout();
  EXPECT_EQ(run(c), 0);
  EXPECT_EQ(run(c), 0);
  EXPECT_EQ(slurp(dir_ / "log.txt"), "out\nerr\nout\nerr\n");
}

TEST_F(SubprocessTest, StdinComesFromAFileOrDevNull) {
  std::ofstream(dir_ / "in.txt") << "line one\nline two\n";
  Command c;
  c.program = "/bin/cat";
  c.in = Redirect::file((dir_ / "in.txt").string());
  c.out = Redirect::file((dir_ / "out.txt").string());
  EXPECT_EQ(run(c), 0);
  EXPECT_EQ(slurp(dir_ / "out.txt"), "line one\nline two\n");
  c.in = Redirect::null();
  EXPECT_EQ(run(c), 0);
  EXPECT_EQ(slurp(dir_ / "out.txt"), "");
}

TEST_F(SubprocessTest, RunsInTheWorkingDirectoryGiven) {
  Command c = shell("pwd");
  c.cwd = dir_.string();
  const Output o = run_capture(c);
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_EQ(o.text, fs::canonical(dir_).string() + "\n");
  c.cwd = (dir_ / "no-such-dir").string();
  const std::string msg = error_of([&] { run(c); });
  EXPECT_NE(msg.find("no-such-dir"), std::string::npos) << msg;
}

TEST(Subprocess, RunCaptureCollectsStdoutAndStderrInOrder) {
  const Output o = run_capture(shell("echo a; echo b >&2; echo c; exit 4"));
  EXPECT_EQ(o.exit_code, 4);
  EXPECT_EQ(o.text, "a\nb\nc\n");
}

TEST(Subprocess, AMissingProgramIsAClearError) {
  const std::string program = "/no/such/program";
  for (const auto& start : {+[](const Command& c) { spawn(c); }, +[](const Command& c) { run(c); },
                            +[](const Command& c) { run_capture(c); }}) {
    Command c;
    c.program = program;
    const std::string msg = error_of([&] { start(c); });
    EXPECT_NE(msg.find("cannot start " + program), std::string::npos) << msg;
    EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  }
  // No child is left to reap.
  int status = 0;
  EXPECT_EQ(::waitpid(-1, &status, WNOHANG), -1);
}

TEST_F(SubprocessTest, AnUnwritableRedirectNamesTheFile) {
  Command c = shell("echo x");
  c.out = Redirect::file((dir_ / "no-such-dir" / "out.txt").string());
  const std::string msg = error_of([&] { run(c); });
  EXPECT_NE(msg.find("no-such-dir/out.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stdout"), std::string::npos) << msg;
}

TEST(Subprocess, FindOnPath) {
  EXPECT_FALSE(find_on_path("sh").empty());
  EXPECT_EQ(find_on_path("sacrwb-no-such-program"), "");
}

}  // namespace
}  // namespace sacrwb::subprocess
