// The loads on the obstacles after each step (sim/obstacle_loads.h).
#include "sim/obstacle_loads.h"

#include <algorithm>

namespace dda {

void add_obstacle_loads(std::vector<ObstacleLoad>& loads, const std::vector<ContactRecord>& records, size_t n,
                        const StepParams& p, double time, double dt) {
  if (loads.empty()) return;
  for (ObstacleLoad& o : loads) o.force.setZero();
  for (const ContactRecord& c : records) {
    if (c.geom.block_j < static_cast<int>(n) || c.history.state == ContactState::Open) continue;
    ObstacleLoad& o = loads[static_cast<size_t>(c.geom.block_j) - n];
    // The force on the block is N n - k_s s (n from the obstacle towards the block; s the shear
    // spring's elastic elongation, which sits on the cone while sliding): the obstacle takes minus it.
    o.force += law_of(c, p).shear_stiffness * c.history.shear - c.history.normal_force * c.geom.normal;
    auto at = std::lower_bound(o.struck_by.begin(), o.struck_by.end(), c.geom.block_i);
    if (at == o.struck_by.end() || *at != c.geom.block_i) o.struck_by.insert(at, c.geom.block_i);
  }
  for (ObstacleLoad& o : loads) {
    o.impulse += dt * o.force;  // the step's momentum balance takes the end-of-step forces (3.6)
    if (o.force.norm() > o.peak_force) {
      o.peak_force = o.force.norm();
      o.peak_time = time + dt;
    }
  }
}

}  // namespace dda
