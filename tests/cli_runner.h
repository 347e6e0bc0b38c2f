#pragma once
// Runs the real blobcast binary as a user would, for the tests of the command line: its
// stdout and stderr together go to a log file, which is read back.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bc::test {

struct CliRun {
  int exit_code;  // -1 when the process did not exit normally
  std::string output;
};

// Any shell command, its stdout and stderr together in `log`.
inline CliRun run_logged(const std::string& command, const std::filesystem::path& log)
{
  int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  std::ifstream in(log, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, s.str()};
}

// `env`: words placed before the command (VAR=value ..., or `env -u VAR`).
inline CliRun run_blobcast_logged(const std::string& args, const std::filesystem::path& log, const std::string& env = "")
{
  return run_logged(env + " " + BLOBCAST_BINARY + " " + args, log);
}

// A log path in `dir` named after the running test (parameterised names keep no slashes).
inline std::filesystem::path test_log(const std::filesystem::path& dir, const std::string& prefix)
{
  std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  for (char& c : name)
    if (c == '/') c = '_';
  return dir / (prefix + name + ".log");
}

}  // namespace bc::test
