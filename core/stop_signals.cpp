#include "core/stop_signals.hpp"

#include <string.h>  // sigabbrev_np (GNU)

namespace hilt {

namespace {
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void hilt_on_stop_signal(int sig) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, sig);
}
}  // namespace

std::string signal_name(int number) {
  if (const char* abbrev = ::sigabbrev_np(number)) return std::string("SIG") + abbrev;
  return "signal " + std::to_string(number);
}

std::string interrupted_by(int number) { return "interrupted by " + signal_name(number); }

ScopedStopSignals::ScopedStopSignals(StopSignalOptions options) {
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = hilt_on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = options.second_signal_kills ? SA_RESETHAND : 0;
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, &old_pipe_);
}

ScopedStopSignals::~ScopedStopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
  sigaction(SIGPIPE, &old_pipe_, nullptr);
}

const std::atomic<int>& ScopedStopSignals::received() const noexcept { return g_signal; }

void ScopedStopSignals::throw_if_requested() const {
  if (const int number = signal(); number != 0) throw Interrupted(interrupted_by(number));
}

void ScopedStopSignals::request(int number) noexcept { hilt_on_stop_signal(number); }

}  // namespace hilt
