#include "stop_signals.hpp"

#include <atomic>

namespace aquavis::cli {
namespace {

// Shared with the handler, which may run on any thread (TBB's workers do not block signals), so
// lock-free atomics rather than a per-thread signal mask.
std::atomic<int> received_signal{0};  // the first stop signal; 0: none yet
std::atomic<int> held_writes{0};      // HoldStopSignals alive
std::atomic<int> held_signal{0};      // a second signal that came during a held write

static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

void end_with(int signal) {  // the default action: the process ends by the signal
  struct sigaction action {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  sigaction(signal, &action, nullptr);
  raise(signal);
}

extern "C" void on_stop_signal(int signal) {
  int none = 0;
  if (received_signal.compare_exchange_strong(none, signal)) return;  // the first: a request to stop
  if (held_writes.load() > 0) {
    held_signal.store(signal);  // delivered when the file being written is whole
    return;
  }
  end_with(signal);
}

}  // namespace

StopSignals::StopSignals() {
  received_signal = 0;
  held_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int StopSignals::received() const { return received_signal; }

void StopSignals::throw_if_received() const {
  if (const int signal = received_signal) throw Interrupted{signal};
}

std::string StopSignals::name(int signal) {
  if (signal == SIGINT) return "SIGINT (Ctrl-C)";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

HoldStopSignals::HoldStopSignals() { ++held_writes; }

HoldStopSignals::~HoldStopSignals() {
  if (--held_writes == 0)
    if (const int signal = held_signal.exchange(0)) end_with(signal);
}

}  // namespace aquavis::cli
