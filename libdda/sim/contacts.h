#pragma once
// How the simulation gets its contacts: the default finder and matcher (libdda's contact
// detector), the derived default contact tolerance, and a simple vertex-face reference finder.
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

/// Reference finder, vertex-face only: block vertices against the terrain's top triangles and
/// against the faces of other blocks (both ways). Enough for blocks resting on faces; it has no
/// edge-edge, vertex-edge or vertex-vertex contacts.
std::vector<ContactGeometry> vertex_face_contacts(const Scene& scene, const std::vector<Polyhedron>& shapes,
                                                  double ctl);
/// Reference matcher: same type, blocks and features keep state, shear history, N and t;
/// a new contact starts locked if d0 < tol_open, else open.
std::vector<ContactRecord> match_by_features(const std::vector<ContactRecord>& previous,
                                             const std::vector<ContactGeometry>& current, double tol_open);

}  // namespace dda
