#include "util/progress.h"

#include <cstdio>

#include <unistd.h>

namespace vr {

Progress::Progress(std::string label, int total, ProgressMode mode)
    : label_(std::move(label)),
      total_(total),
      shown_(mode == ProgressMode::always || (mode == ProgressMode::automatic && ::isatty(STDERR_FILENO))),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
  if (printed_) std::fputc('\n', stderr);
}

void Progress::update(int done) {
  if (!shown_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char eta[32] = "ETA -";
  if (done > 0) std::snprintf(eta, sizeof(eta), "ETA %.1f s", elapsed / done * (total_ - done));
  // Trailing spaces clear what a longer previous line left behind.
  std::fprintf(stderr, "\r%s %d/%d  elapsed %.1f s  %s   ", label_.c_str(), done, total_, elapsed, eta);
  std::fflush(stderr);
  printed_ = true;
}

}  // namespace vr
