#pragma once

#include <chrono>

namespace facecap {

// Wall-clock time since construction or the last Restart(), for the per-stage times that
// summary.json reports. Benchmarks use Google Benchmark, not this.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  void Restart() { start_ = std::chrono::steady_clock::now(); }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace facecap
