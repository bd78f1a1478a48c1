#pragma once
// Runs a shell command for the command-line tests: its exit code and combined stdout/stderr.
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace armplan::test {

struct Output {
  int code = -1;           ///< exit code, -1 if the command did not exit normally
  bool signalled = false;  ///< ended by a signal (or could not be run)
  std::string text;        ///< stdout and stderr
};

inline Output sh(const std::string& cmd) {
  Output o;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) o.text += buf;
  const int status = p ? pclose(p) : -1;
  o.signalled = !WIFEXITED(status);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return o;
}

}  // namespace armplan::test
