#include "sim/contacts.h"

#include <algorithm>
#include <memory>

#include "contact/detector.h"
#include "contact/records.h"
#include "terrain/obt_block.h"

namespace dda {

double default_contact_tolerance(const Scene& scene, double max_displacement_ratio) {
  const ContactDetector det(scene);  // builds the OBT shape itself when the scene has none
  return default_contact_tolerance(det.default_ctl(), scene, max_displacement_ratio);
}

double default_contact_tolerance(double detector_ctl, const Scene& scene, double max_displacement_ratio) {
  return std::max(detector_ctl, 2.5 * max_displacement_ratio * characteristic_block_size(scene));
}

Polyhedron build_terrain_shape(const Terrain& t) { return build_obt_polyhedron(t.grid, t.z, t.base_z); }

ContactHooks default_contact_hooks(const Scene& scene) {
  auto det = std::make_shared<const ContactDetector>(scene);
  auto cache = std::make_shared<DetectionCache>();  // the finder's Verlet list and scratch
  ContactHooks h;
  h.detector_ctl = det->default_ctl();
  h.finder = [det, cache](const std::vector<Polyhedron>& shapes, double ctl) {
    DetectionSettings ds;
    ds.ctl = ctl;
    // Verlet skin: a full search only after some vertex moved CTL / 4 (tens of steps when blocks
    // slide at the displacement limit); between, the recorded feature pairs are replayed.
    ds.skin = 0.5 * ctl;
    return det->detect(shapes, ds, *cache);
  };
  h.matcher = [det](const std::vector<ContactRecord>& prev, const std::vector<ContactGeometry>& cur,
                    double tol_open) { return match_records(prev, cur, tol_open, det.get()); };
  return h;
}

}  // namespace dda
