// Test helper for processes: a shell command's exit code and what it printed.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace testing_process {

// Runs `cmd` in the shell with its standard error joined to its output; returns its exit code.
inline int run(const std::string& cmd, std::string* out = nullptr) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string s;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) s += buf;
  const int rc = pclose(p);
  if (out) *out = s;
  return WEXITSTATUS(rc);
}

}  // namespace testing_process
