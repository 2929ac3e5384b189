#pragma once
// Readers of ground-motion records (docs/ground-motion.md): CSV `t ax ay az` (three components)
// or `t a` (one component), and the PEER NGA `.AT2` format (one component). Errors are
// InputError "file:line: what" (util/error.h).
#include <string>

#include "model/ground_motion.h"

namespace dda {

/// How a `ground_motion` run control line asks for a record. `units` empty = the file's (AT2:
/// its header; CSV: m/s2).
struct GroundMotionRequest {
  std::string path;  // the file to read (already resolved against the run control's folder)
  std::string units;
  double scale = 1, start = 0;
  bool has_direction = false;
  Vec3 direction = Vec3::UnitX();
};

/// Parses a record from `text` (the file's bytes), named `name` in messages; the format follows
/// the name's extension (.at2, any case: AT2; else CSV). Returns it in run time and model axes,
/// scaled, in m/s^2, integrated (integrate_ground_record); `file` is left to the caller. The
/// direction is normalised.
GroundMotionRecord parse_ground_motion(const std::string& text, const std::string& name,
                                       const GroundMotionRequest& request);
/// Reads request.path and parses it.
GroundMotionRecord read_ground_motion(const GroundMotionRequest& request);

/// Standard gravity (m/s^2) for records in g.
constexpr double kStandardGravity = 9.80665;

}  // namespace dda
