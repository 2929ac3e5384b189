#pragma once
// Contact detection for a scene: broad phase (sweep and prune between landslide blocks, the OBT
// cell-index window of paper eq. 6-9 for block-terrain) followed by the narrow phase.
#include <memory>
#include <vector>

#include "contact/contact.h"
#include "contact/topology.h"
#include "geom/polyhedron.h"
#include "model/scene.h"

namespace dda {

struct DetectionSettings {
  double ctl = 0;  // contact tolerance, m; 0 = derive from block sizes (default_ctl)
  bool prune = true;  // exact early-outs of the narrow phase (NarrowTolerances::prune); off for tests
  /// Verlet skin (m), 0 = off. With a skin, detect() records the feature pairs within CTL + skin
  /// and, while no block vertex has moved more than skin / 2 since, looks only at those: the same
  /// contacts for a fraction of the work when blocks move little per step.
  double skin = 0;
  /// Per landslide block contact tolerance (m); empty = `ctl` for every block. A pair of blocks
  /// uses the smaller of the two (a block and the terrain: the block's), so a small block beside a
  /// large one is not looked at from the large one's distance (docs/departures.md, "Block sizes").
  std::vector<double> block_ctl;
  /// With it > 0, each block's Verlet skin is this fraction of its own CTL (instead of `skin`).
  double skin_ratio = 0;
  /// Threads of the narrow phase (one candidate pair per item, each pair's contacts into its own
  /// slot, the slots joined in pair order: the same output for any count). Not a search setting:
  /// the Verlet list stays valid when it changes.
  int threads = 1;
};

/// How often detect() searched in full and how often it replayed recorded pairs.
struct DetectionCounters {
  long full_searches = 0, replays = 0;
  /// Block-block pairs sent to the narrow phase, and the wall time of the block-block broad and
  /// narrow phases (s): none at all in a scene of one block.
  long block_pairs = 0;
  double block_block_seconds = 0;
};

/// What detect() carries from call to call, owned by its caller: the Verlet list (the feature
/// pairs recorded by the last full search, the block vertices and settings then), the counters,
/// and scratch (block frames, OBT window, sweep, narrow phase). A detector is read-only in
/// detect(), so callers that each own a cache (threads) can share one detector. A cache serves one
/// detector (given another, it searches in full).
class DetectionCache {
 public:
  DetectionCache();
  ~DetectionCache();
  DetectionCache(DetectionCache&&) noexcept;
  DetectionCache& operator=(DetectionCache&&) noexcept;

  const DetectionCounters& counters() const;

 private:
  friend class ContactDetector;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class TerrainGrid;

/// A block's default contact tolerance from its topology: min(0.05 L_b, 0.25 h_b, and 0.25 h of
/// the terrain top when terrain_cell_size > 0), section 2; ContactDetector::default_block_ctl
/// without building a detector (whose OBT costs seconds on a big DEM).
double default_block_ctl(const Topology& block, double terrain_cell_size);

/// Up to this many triangles the detector holds the whole OBT as one patch (polyhedron, topology
/// and frame, ~1.3 kB per top vertex: 80,000 triangles in 50 MiB) and looks at each block's window
/// in it; above, it holds the OBT as a grid (~20 bytes per top vertex) and builds each window's
/// patch when it looks at it (contact/terrain_grid.h; docs/performance.md, "terrain memory").
constexpr long long kWholeTerrainMaxTriangles = 1LL << 17;

class ContactDetector {
 public:
  /// Precomputes topology for every landslide block and the terrain (OBT kinds and clusters
  /// once). The same contacts whatever whole_terrain_max_triangles (tests set it to 0 and huge).
  explicit ContactDetector(const Scene& scene, long long whole_terrain_max_triangles = kWholeTerrainMaxTriangles);
  ~ContactDetector();
  ContactDetector(ContactDetector&&) noexcept;
  ContactDetector& operator=(ContactDetector&&) noexcept;

  /// Contacts at the start of a step, given the current vertex positions of the landslide blocks
  /// (same topology as scene.blocks[k].shape; terrain fixed). Block pairs by sweep and prune on
  /// enlarged AABBs; block-terrain via the OBT cell window with the bmin.z > Zmax early exit.
  /// Output sorted by (block_i, block_j, type, features). `cache` holds the Verlet list from the
  /// previous call and scratch: one cache per sequence of calls (per thread).
  std::vector<ContactGeometry> detect(const std::vector<Polyhedron>& blocks, const DetectionSettings& settings,
                                      DetectionCache& cache) const;
  /// The same into `out` (cleared first; its storage and the cache's are reused, so a replay of
  /// the Verlet list allocates nothing once the sizes are steady).
  void detect(const std::vector<Polyhedron>& blocks, const DetectionSettings& settings, DetectionCache& cache,
              std::vector<ContactGeometry>& out) const;
  /// The same with the detector's own cache.
  std::vector<ContactGeometry> detect(const std::vector<Polyhedron>& blocks, const DetectionSettings& settings);
  /// Counters of the detector's own cache.
  const DetectionCounters& counters() const;
  /// Reference: all block pairs, and every terrain face. Same contacts as detect(). Uses only the
  /// scratch of `cache`.
  std::vector<ContactGeometry> detect_plain(const std::vector<Polyhedron>& blocks, const DetectionSettings& settings,
                                            DetectionCache& cache) const;
  std::vector<ContactGeometry> detect_plain(const std::vector<Polyhedron>& blocks, const DetectionSettings& settings);
  /// min over blocks of min(0.05 L_b, 0.25 h_b) (and 0.25 h of the terrain top), section 2.
  double default_ctl() const;
  /// Block b's own: min(0.05 L_b, 0.25 h_b, 0.25 h of the terrain top).
  double default_block_ctl(int b) const;

  /// b = kTerrain for the OBT: only when it is held whole (std::out_of_range if held as a grid).
  const Topology& block_topology(int b) const;
  /// The OBT as a grid (ids, kinds, clusters, adjacency), or null without terrain.
  const TerrainGrid* terrain_grid() const;
  /// Bytes the detector holds for the OBT (the grid, and the whole-OBT patch if it has one).
  size_t terrain_bytes() const;
  /// Coplanar cluster of face f of block b (b = kTerrain for the OBT).
  int face_cluster(int b, int f) const;

 private:
  friend class DetectionCache;
  struct Impl;
  std::unique_ptr<Impl> impl_;  // fixed after construction
  DetectionCache cache_;        // for the two-argument detect / detect_plain
};

}  // namespace dda
