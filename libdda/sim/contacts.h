#pragma once
// How the simulation gets its contacts: the default finder and matcher (libdda's contact
// detector) and the derived default contact tolerance.
#include <vector>

#include "contact/contact.h"
#include "model/scene.h"
#include "sim/simulation.h"

namespace dda {

class ContactDetector;

/// Default contact tolerance CTL of each block (m): the detector's own for it (0.05 of its size,
/// a quarter of its shortest edge and of the terrain cell), but at least 2.5 x the displacement
/// it is allowed per step (max_displacement_ratio x its size), so that a contact that can close
/// during a step is detected at its start (both sides may move). A pair of blocks uses the
/// smaller of its two (contact/detector.h DetectionSettings::block_ctl).
std::vector<double> default_block_tolerances(const Scene& scene, double max_displacement_ratio);
/// The same from a detector already at hand (building one costs seconds on 10^6 triangles).
std::vector<double> default_block_tolerances(const ContactDetector& det, const Scene& scene,
                                             double max_displacement_ratio);
/// Every block's CTL under the run control: its `contact_tolerance` for all, or the defaults.
std::vector<double> block_tolerances(const Scene& scene, const RunControl& rc);

/// The terrain polyhedron from its grid and elevations (model/obt_block.h).
Polyhedron build_terrain_shape(const Terrain& t);

/// libdda's contact detector (contact/detector.h) and record matcher (contact/records.h) over
/// the scene, sharing one detector (the matcher uses its adjacency and OBT clusters).
struct ContactHooks {
  ContactFinder finder;
  RecordMatcher matcher;
  std::vector<double> default_block_ctl;  // default_block_tolerances from the shared detector
  /// How many full searches the finder's cache has made (the rest replayed its Verlet list): a
  /// run notes the pose of each, so that a resumed run can record the same list again.
  std::function<long()> full_searches;
  /// The finder's block-block broad and narrow phases so far: wall time (s) and pairs looked at.
  std::function<double()> block_block_seconds;
  std::function<long()> block_pairs;
};
/// `max_displacement_ratio` sets the default per-block tolerances (default_block_tolerances);
/// the finder's narrow phase runs on `threads` threads (the same contacts for any count).
ContactHooks default_contact_hooks(const Scene& scene, double max_displacement_ratio, int threads = 1);

}  // namespace dda
