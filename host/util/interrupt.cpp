#include "util/interrupt.h"

#include <csignal>

#include "util/error.h"

namespace vr {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_sigint(int) {
  g_interrupted = 1;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}
}  // namespace

void install_interrupt_handler() { std::signal(SIGINT, on_sigint); }
bool interrupt_requested() noexcept { return g_interrupted != 0; }
void throw_if_interrupted() {
  if (g_interrupted) throw Error(kExitInterrupted, "interrupted");
}

}  // namespace vr
