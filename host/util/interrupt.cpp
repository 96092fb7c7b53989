#include "util/interrupt.h"

#include <atomic>
#include <csignal>

#include "util/error.h"

namespace vr {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;
std::atomic<InterruptPoll> g_poll{nullptr};

extern "C" void on_sigint(int) {
  g_interrupted = 1;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}
}  // namespace

void install_interrupt_handler() { std::signal(SIGINT, on_sigint); }
bool interrupt_requested() noexcept { return g_interrupted != 0; }
void set_interrupt_poll(InterruptPoll poll) noexcept { g_poll = poll; }
void throw_if_interrupted() {
  const InterruptPoll poll = g_poll;
  if (g_interrupted || (poll && poll())) throw Error(kExitInterrupted, "interrupted");
}

}  // namespace vr
