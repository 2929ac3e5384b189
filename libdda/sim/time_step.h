#pragma once
// Time-step control (formulation 5, step 4): a fixed step, or an automatic one from a maximum
// displacement per step (Shi's DDA "maximum displacement ratio"). A failed step is redone with
// dt / cut; afterwards dt grows back by `growth` per accepted step, never above dt_max.
#include <algorithm>

namespace dda {

class TimeStepControl {
 public:
  TimeStepControl(bool automatic, double dt_max, double dt_min, double growth, double cut)
      : automatic_(automatic), dt_max_(dt_max), dt_min_(dt_min), growth_(growth), cut_(cut), dt_(dt_max) {}

  /// The step to try next.
  double current() const { return dt_; }
  double max() const { return dt_max_; }
  double min() const { return dt_min_; }
  /// Continues a run whose next try was `dt` (a checkpoint's; within [min(), max()]).
  void resume(double dt) { dt_ = dt; }
  /// Whether another cut is allowed (dt would stay >= dt_min).
  bool can_cut() const { return dt_ / cut_ >= dt_min_; }
  void cut() { dt_ = std::max(dt_min_, dt_ / cut_); }

  /// After an accepted step that moved some vertex by `max_disp` (limit `disp_limit`):
  /// fixed rule: grow back towards dt_max; automatic rule: also aim at half the displacement limit.
  void accepted(double max_disp, double disp_limit) {
    double next = std::min(dt_max_, dt_ * growth_);
    if (automatic_ && max_disp > 0 && disp_limit > 0)
      next = std::min(next, std::max(dt_min_, dt_ * 0.5 * disp_limit / max_disp));
    dt_ = next;
  }

 private:
  bool automatic_;
  double dt_max_, dt_min_, growth_, cut_, dt_;
};

}  // namespace dda
