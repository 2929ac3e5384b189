#pragma once
// Wall time per stage of a step: a few clock reads per step.
#include <chrono>

namespace dda {

/// Adds the wall time since the last lap to a stage total.
class StageClock {
 public:
  StageClock() : t_(std::chrono::steady_clock::now()) {}
  void lap(double& total) {
    const auto now = std::chrono::steady_clock::now();
    total += std::chrono::duration<double>(now - t_).count();
    t_ = now;
  }

 private:
  std::chrono::steady_clock::time_point t_;
};

}  // namespace dda
