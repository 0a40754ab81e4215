// SIGINT (Ctrl-C) and SIGTERM as a request to stop. The first one only sets a flag that the command's
// loop checks, so the command ends cleanly: outputs closed, summary printed, exit 128 + the signal. A
// second one ends the process at once (the default action), so that a run stuck in a blocking read (a
// stream that hangs until its read timeout) can still be stopped -- except while an output file is
// being written (HoldStopSignals): then it lands as soon as that file is whole, so that no file is cut
// short and no hidden temporary is left behind.
#pragma once
#include <csignal>
#include <string>

namespace aquavis::cli {

// Thrown from the inner loop of a command without a frame loop (eval) once a stop signal came: the
// command then reports what it finished and ends with 128 + the signal.
struct Interrupted {
  int signal = 0;
};

class StopSignals {
 public:
  StopSignals();   // installs the handlers
  ~StopSignals();  // restores the previous ones
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  int received() const;            // the first signal's number; 0 while none came
  void throw_if_received() const;  // throws Interrupted once a signal came
  static std::string name(int signal);  // "SIGINT (Ctrl-C)", "SIGTERM"

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// While one lives, a second stop signal waits (see above); the last one to go delivers it. Cheap: two
// atomic operations, no system call. Nests.
class HoldStopSignals {
 public:
  HoldStopSignals();
  ~HoldStopSignals();
  HoldStopSignals(const HoldStopSignals&) = delete;
  HoldStopSignals& operator=(const HoldStopSignals&) = delete;
};

}  // namespace aquavis::cli
