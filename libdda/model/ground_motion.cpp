// Ground motion records and their exact integrals (model/ground_motion.h).
#include "model/ground_motion.h"

#include <algorithm>

namespace dda {

void integrate_ground_record(GroundMotionRecord& r) {
  const size_t n = r.t.size();
  r.v.assign(n, Vec3::Zero());
  r.u.assign(n, Vec3::Zero());
  for (size_t k = 0; k + 1 < n; ++k) {
    const double h = r.t[k + 1] - r.t[k];  // 0 at a jump: nothing accumulates
    r.v[k + 1] = r.v[k] + (0.5 * h) * (r.a[k] + r.a[k + 1]);
    r.u[k + 1] = r.u[k] + h * r.v[k] + (h * h / 6) * (2 * r.a[k] + r.a[k + 1]);
  }
}

namespace {

// One record at run time t: zero before its first sample; after its last, no acceleration and
// the ground goes on at its final velocity (a record that does not end at rest drifts). At a
// sample (and a jump) the value is that of the segment after it, or before it if `from_left`.
GroundState record_state(const GroundMotionRecord& r, double t, bool from_left = false) {
  GroundState g;
  if (r.t.empty() || t < r.t.front() || (from_left && t <= r.t.front())) return g;
  const size_t n = r.t.size();
  const auto at = from_left ? std::lower_bound(r.t.begin(), r.t.end(), t) : std::upper_bound(r.t.begin(), r.t.end(), t);
  const size_t k = static_cast<size_t>(at - r.t.begin()) - 1;
  if (k + 1 >= n) {
    g.velocity = r.v[n - 1];
    g.displacement = r.u[n - 1] + (t - r.t[n - 1]) * r.v[n - 1];
    return g;
  }
  const double h = r.t[k + 1] - r.t[k], s = t - r.t[k];  // h > 0: t[k] <= t < t[k+1]
  const Vec3 slope = (r.a[k + 1] - r.a[k]) / h;
  g.acceleration = r.a[k] + s * slope;
  g.velocity = r.v[k] + s * r.a[k] + (0.5 * s * s) * slope;
  g.displacement = r.u[k] + s * r.v[k] + (0.5 * s * s) * r.a[k] + (s * s * s / 6) * slope;
  return g;
}

}  // namespace

GroundState ground_state(const std::vector<GroundMotionRecord>& records, double t) {
  GroundState g;
  for (const GroundMotionRecord& r : records) {
    const GroundState s = record_state(r, t);
    g.acceleration += s.acceleration;
    g.velocity += s.velocity;
    g.displacement += s.displacement;
  }
  return g;
}

Vec3 mean_ground_acceleration(const std::vector<GroundMotionRecord>& records, double t0, double t1) {
  if (!(t1 > t0)) return ground_state(records, t0).acceleration;
  Vec3 dv = Vec3::Zero();
  for (const GroundMotionRecord& r : records) dv += record_state(r, t1).velocity - record_state(r, t0).velocity;
  return dv / (t1 - t0);
}

double ground_motion_end(const std::vector<GroundMotionRecord>& records) {
  double end = 0;
  for (const GroundMotionRecord& r : records)
    if (!r.t.empty()) end = std::max(end, r.t.back());
  return end;
}

GroundPeaks ground_peaks(const std::vector<GroundMotionRecord>& records) {
  std::vector<double> times;
  for (const GroundMotionRecord& r : records) times.insert(times.end(), r.t.begin(), r.t.end());
  std::sort(times.begin(), times.end());
  GroundPeaks p;
  for (double t : times) {  // the piecewise-linear motion's peaks are at samples, from either side
    const GroundState g = ground_state(records, t);
    Vec3 left = Vec3::Zero();
    for (const GroundMotionRecord& r : records) left += record_state(r, t, true).acceleration;
    p.acceleration = std::max({p.acceleration, g.acceleration.norm(), left.norm()});
    p.velocity = std::max(p.velocity, g.velocity.norm());
    p.displacement = std::max(p.displacement, g.displacement.norm());
  }
  p.end = ground_motion_end(records);
  return p;
}

}  // namespace dda
