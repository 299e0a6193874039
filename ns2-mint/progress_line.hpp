#pragma once
// One progress line for a run longer than a few seconds of wall clock: the
// simulated time reached and the moves done, rewritten in place ("\r") at
// most every half second. Only on a terminal; MINT_QUIET (./mint run -q)
// silences it.
#include <chrono>
#include <cstdio>
#include <string>

namespace mint::ns2 {

class ProgressLine {
 public:
  // enabled: stdout is a terminal and the user did not ask for quiet.
  explicit ProgressLine(bool enabled, std::FILE* out = stdout) : enabled_(enabled), out_(out) {}
  ~ProgressLine() { end(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void update(double sim_s, long moves_done, long moves) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < std::chrono::seconds(3) || now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(out_, "\rmint: t = %.1f s simulated (%.1f s wall), %ld of %ld moves done ", sim_s, wall, moves_done,
                 moves);
    std::fflush(out_);
    shown_ = true;
  }
  // Ends the line so that what follows starts on its own.
  void end() {
    if (!shown_) return;
    std::fputc('\n', out_);
    std::fflush(out_);
    shown_ = false;
  }

 private:
  bool enabled_;
  std::FILE* out_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace mint::ns2
