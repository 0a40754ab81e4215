// SIGINT (Ctrl-C) and SIGTERM as a request to stop. The first one only sets a flag that the frame loop
// checks, so the run ends cleanly: outputs closed, summary printed, exit 128 + the signal. SA_RESETHAND
// puts the default action back, so a second one ends a run stuck in a blocking read (a stream that
// hangs until its read timeout) at once.
#pragma once
#include <csignal>
#include <string>

namespace aquavis::cli {

class StopSignals {
 public:
  StopSignals();   // installs the handlers
  ~StopSignals();  // restores the previous ones
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  int received() const;  // the first signal's number; 0 while none came
  static std::string name(int signal);  // "SIGINT (Ctrl-C)", "SIGTERM"

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace aquavis::cli
