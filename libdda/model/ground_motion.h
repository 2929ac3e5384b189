#pragma once
// Ground motion on the OBT (docs/ground-motion.md): acceleration records of the terrain, as plain
// data, and their exact integrals. Each record is piecewise linear in time between its samples
// (zero before its first and after its last sample); the run's ground acceleration is the sum of
// its records. The run applies it as the inertial load -m a_g on every block in the terrain's
// frame (sim/step.h StepParams::ground_acceleration), so block motion in the results is relative
// to the terrain; the ground's own velocity and displacement (these integrals) make it absolute.
#include <cstdint>
#include <string>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

/// One `ground_motion` line of the run control and the record it read.
struct GroundMotionRecord {
  std::string file;         // as written in the run control (resolved against its folder when read)
  std::string format;       // "csv" (t ax ay az, or t a) or "at2" (PEER NGA, one component)
  std::string units;        // "g" or "m/s2": of the file's values
  double scale = 1;         // factor on the file's values
  double start = 0;         // s: run time of the record's time 0
  bool one_component = false;
  Vec3 direction = Vec3::UnitX();  // unit vector of a one-component record
  std::uint64_t digest = 0;        // FNV-1a of the file's bytes (a restart checks the record is the same)
  // The record in run time and model axes, scaled, m/s^2: t[k] = start + the file's time.
  // Equal consecutive times are a jump (a rectangular pulse).
  std::vector<double> t;
  std::vector<Vec3> a;
  // Exact integrals of the piecewise-linear a at the samples: velocity and displacement (from 0
  // at t[0]); filled by integrate_ground_record.
  std::vector<Vec3> v, u;
};

/// Fills r.v and r.u from r.t and r.a (trapezoid and its exact double integral per segment).
void integrate_ground_record(GroundMotionRecord& r);

/// The ground's acceleration, velocity and displacement at run time t: the sum over records.
struct GroundState {
  Vec3 acceleration = Vec3::Zero(), velocity = Vec3::Zero(), displacement = Vec3::Zero();
};
GroundState ground_state(const std::vector<GroundMotionRecord>& records, double t);

/// The mean ground acceleration over [t0, t1] (the exact impulse per unit mass divided by
/// t1 - t0): what one DDA step of that span applies (docs/ground-motion.md, "When in the step").
/// t1 == t0 gives the acceleration at t0.
Vec3 mean_ground_acceleration(const std::vector<GroundMotionRecord>& records, double t0, double t1);

/// Run time of the last sample of any record (s; 0 without records): the ground moves until then.
double ground_motion_end(const std::vector<GroundMotionRecord>& records);

/// Peak |a|, |v|, |u| of the summed motion over its samples (and the end of the last record).
struct GroundPeaks {
  double acceleration = 0, velocity = 0, displacement = 0;  // m/s^2, m/s, m
  double end = 0;                                             // s: run time of the last sample
};
GroundPeaks ground_peaks(const std::vector<GroundMotionRecord>& records);

}  // namespace dda
