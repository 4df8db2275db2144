// StopToken: how long work is asked to stop (a Ctrl-C). It reads a flag that a signal handler
// (or another thread) sets to the signal's number; work polls it between its steps and stops
// at the next one, saying which signal stopped it. An empty token never stops.
#pragma once

#include <csignal>

namespace baleka {

class StopToken {
 public:
  StopToken() = default;
  explicit StopToken(const volatile std::sig_atomic_t* flag) : flag_(flag) {}
  // 0: go on; else the number of the signal that asked to stop (SIGINT, SIGTERM).
  int signal() const { return flag_ ? static_cast<int>(*flag_) : 0; }
  bool requested() const { return signal() != 0; }

 private:
  const volatile std::sig_atomic_t* flag_ = nullptr;
};

}  // namespace baleka
