// The one progress line of long work (a large render's tiles, the frames of an orbit, a sequence
// or a video) on stderr: "LABEL k/N  elapsed 12.3 s  ETA 4.5 s", rewritten in place. By default
// it shows only when stderr is a terminal, so scripts and logs stay quiet.
#pragma once
#include <chrono>
#include <string>

namespace vr {

enum class ProgressMode {
  automatic,  // when stderr is a terminal
  always,     // --progress
  never,      // --quiet
};

class Progress {
 public:
  Progress(std::string label, int total, ProgressMode mode);
  ~Progress();  // ends the line, if one was printed
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  // `done` of the total are finished.
  void update(int done);
  bool shown() const { return shown_; }

 private:
  std::string label_;
  int total_;
  bool shown_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace vr
