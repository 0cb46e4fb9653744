// Runs one of our programs from a test, as a user would from a shell: its
// stdout captured (stderr dropped), its exit code. For CLI tests of
// stance-stand, stance-sim and the like.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace stance::testing {

struct Outcome {
  int code = -1;     ///< Exit code; −1 when the program did not exit normally.
  std::string out;   ///< Everything it wrote to stdout.
};

/// `binary args 2>/dev/null` through the shell.
inline Outcome Execute(const std::string& binary, const std::string& args) {
  const std::string command = binary + " " + args + " 2>/dev/null";
  Outcome run;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) run.out += buffer;
  const int status = pclose(pipe);
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

/// Writes `text` to a file `name` in the test's temporary folder; returns its path.
inline std::string WriteTempFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace stance::testing
