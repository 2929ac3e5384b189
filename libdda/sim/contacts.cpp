#include "sim/contacts.h"

#include <algorithm>
#include <memory>

#include "contact/detector.h"
#include "contact/records.h"
#include "model/obt_block.h"

namespace dda {

namespace {

template <class BlockCtl>
std::vector<double> tolerances_of(const Scene& scene, double max_displacement_ratio, const BlockCtl& block_ctl) {
  std::vector<double> ctl(scene.blocks.size());
  for (size_t b = 0; b < ctl.size(); ++b)
    ctl[b] = std::max(block_ctl(b), 2.5 * max_displacement_ratio * block_box_size(scene.blocks[b].shape));
  return ctl;
}

}  // namespace

std::vector<double> default_block_tolerances(const ContactDetector& det, const Scene& scene,
                                             double max_displacement_ratio) {
  return tolerances_of(scene, max_displacement_ratio, [&](size_t b) { return det.default_block_ctl(static_cast<int>(b)); });
}

std::vector<double> default_block_tolerances(const Scene& scene, double max_displacement_ratio) {
  // The detector's rule without the detector: its OBT grid (seconds on a big DEM) is not needed.
  const double cell = scene.terrain ? scene.terrain->grid.cell_size : 0;
  return tolerances_of(scene, max_displacement_ratio,
                       [&](size_t b) { return default_block_ctl(build_topology(scene.blocks[b].shape), cell); });
}

std::vector<double> block_tolerances(const Scene& scene, const RunControl& rc) {
  if (rc.contact_tolerance > 0) return std::vector<double>(scene.blocks.size(), rc.contact_tolerance);
  return default_block_tolerances(scene, rc.max_displacement_ratio);
}

Polyhedron build_terrain_shape(const Terrain& t) { return build_obt_polyhedron(t.grid, t.z, t.base_z); }

ContactHooks default_contact_hooks(const Scene& scene, double max_displacement_ratio, int threads) {
  // Obstacles are blocks to the detector, after the landslide blocks (sim/simulation.h).
  std::shared_ptr<const ContactDetector> det;
  if (scene.obstacles.empty()) {
    det = std::make_shared<const ContactDetector>(scene);
  } else {
    Scene all = scene;
    all.blocks.insert(all.blocks.end(), scene.obstacles.begin(), scene.obstacles.end());
    all.obstacles.clear();
    det = std::make_shared<const ContactDetector>(all);
  }
  // What the hooks carry from call to call: the finder's Verlet list and scratch, its settings
  // (their per-block tolerances are refreshed in place) and the matcher's scratch.
  struct State {
    DetectionCache cache;
    DetectionSettings settings;
    MatchScratch match;
  };
  auto state = std::make_shared<State>();
  ContactHooks h;
  h.default_block_ctl = default_block_tolerances(*det, scene, max_displacement_ratio);
  for (size_t k = 0; k < scene.obstacles.size(); ++k)  // the obstacles' own (they do not move)
    h.default_block_ctl.push_back(det->default_block_ctl(static_cast<int>(scene.blocks.size() + k)));
  h.finder = [det, state, threads](const std::vector<Polyhedron>& shapes, const std::vector<double>& block_ctl,
                                   std::vector<ContactGeometry>& out) {
    DetectionSettings& ds = state->settings;
    ds.ctl = *std::max_element(block_ctl.begin(), block_ctl.end());
    ds.block_ctl = block_ctl;  // same size: no allocation
    // Verlet skin: a full search only after some vertex of a block moved a quarter of its CTL
    // (tens of steps when blocks slide at the displacement limit); between, the recorded feature
    // pairs are replayed.
    ds.skin_ratio = 0.5;
    ds.threads = threads;
    det->detect(shapes, ds, state->cache, out);
  };
  h.full_searches = [state] { return state->cache.counters().full_searches; };
  h.matcher = [det, state](const std::vector<ContactRecord>& prev, const std::vector<ContactGeometry>& cur,
                           double tol_open, std::vector<ContactRecord>& out) {
    match_records(prev, cur, tol_open, det.get(), state->match, out);
  };
  h.block_block_seconds = [state] { return state->cache.counters().block_block_seconds; };
  h.block_pairs = [state] { return state->cache.counters().block_pairs; };
  return h;
}

}  // namespace dda
