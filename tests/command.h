#pragma once
// Running the torsomorph command from end-to-end tests.

#include <cstdlib>
#include <stdlib.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace torsomorph::test {

struct CommandResult {
  int code;            ///< exit code, -1 when the command did not exit normally
  std::string output;  ///< standard output and standard error
};

/// Runs `torsomorph ARGS` (a shell command line after the executable) with no input, and
/// returns its exit code and output. One log per process: CTest runs tests in parallel.
/// The template cache is the test run's (in the build folder), unless a test set its own.
inline CommandResult run_torsomorph(const std::string& args) {
  namespace fs = std::filesystem;
  ::setenv("XDG_CACHE_HOME", TORSOMORPH_TEST_CACHE_DIR "/xdg", 0);
  const fs::path log = fs::temp_directory_path() / ("torsomorph_test_command_" + std::to_string(::getpid()) + ".log");
  const int status = std::system((std::string(TORSOMORPH_EXE) + " " + args + " > " + log.string() + " 2>&1 < /dev/null").c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  fs::remove(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, s.str()};
}

}  // namespace torsomorph::test
