#pragma once
// How the simulation gets its contacts: the default finder and matcher (libdda's contact
// detector) and the derived default contact tolerance.
#include <vector>

#include "contact/contact.h"
#include "model/scene.h"
#include "sim/simulation.h"

namespace dda {

/// Default contact tolerance CTL (m): the detector's default_ctl (0.05 of the smallest block size),
/// but at least 2.5 x the largest displacement allowed per step, so that a contact that can close
/// during a step is detected at its start (both sides may move).
double default_contact_tolerance(const Scene& scene, double max_displacement_ratio);
/// The same from a detector's default_ctl already at hand (building a detector costs seconds on
/// a terrain of 10^6 triangles).
double default_contact_tolerance(double detector_ctl, const Scene& scene, double max_displacement_ratio);

/// The terrain polyhedron from its grid and elevations (terrain/obt_block.h).
Polyhedron build_terrain_shape(const Terrain& t);

/// libdda's contact detector (contact/detector.h) and record matcher (contact/records.h) over
/// the scene, sharing one detector (the matcher uses its adjacency and OBT clusters).
struct ContactHooks {
  ContactFinder finder;
  RecordMatcher matcher;
  double detector_ctl = 0;  // the shared detector's default_ctl()
};
ContactHooks default_contact_hooks(const Scene& scene);

}  // namespace dda
