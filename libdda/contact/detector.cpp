// The contact detector: broad phase (sweep and prune, the OBT cell window), the narrow phase per
// candidate pair (serial or on threads, joined in pair order), the Verlet list and its replays,
// and the plain reference beside them. It is one concept: every part reads the same per-call
// frames and cache, and the reference must see exactly what the fast path sees.
#include "contact/detector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>

#include "contact/narrow_phase.h"
#include "contact/terrain_grid.h"
#include "util/parallel.h"

namespace dda {

namespace {
constexpr double kTerrainFlatFraction = 0.1;  // of the detector's CTL (docs/departures.md)
}  // namespace

/// The detector's fixed data: topologies, the OBT as a grid (contact/terrain_grid.h) and, for a
/// small or convex OBT, the whole of it as one patch.
struct ContactDetector::Impl {
  std::vector<Topology> topo;  // landslide blocks
  bool has_terrain = false;
  ObtGrid grid;
  std::unique_ptr<TerrainGrid> terrain;
  std::unique_ptr<TerrainPatch> full;  // the whole OBT (local ids = global ids), or null
  double ctl_default = 0;
  // Position of each landslide block in an order that does not depend on the order of the blocks
  // in the scene (their vertex counts, then their start vertices; see canonical_ranks).
  std::vector<int> rank;

  double ctl_of(const DetectionSettings& s) const { return s.ctl > 0 ? s.ctl : ctl_default; }

  /// The roles in which the narrow phase looks at the pair of blocks i < j (or j = kTerrain): the
  /// block first in the canonical order plays i (its vertices first, V-V and E-E from its side),
  /// so that the contacts found do not depend on which of the two comes first in the scene. A
  /// landslide block always plays i against the terrain.
  std::pair<int, int> roles(int i, int j) const {
    return (j == kTerrain || rank[i] < rank[j]) ? std::make_pair(i, j) : std::make_pair(j, i);
  }

  /// Terrain candidate faces for block frame f (paper eq. 6-9), global ids; false if the early
  /// exit applies. `reach` is CTL, or CTL + skin while recording.
  bool terrain_window(const BlockFrame& f, double reach, std::vector<int>& faces) const;
  /// The vertices and edges of `faces` in the whole-OBT patch.
  void window_features(const std::vector<int>& faces, std::vector<int>& verts, std::vector<int>& edges) const;
};

struct DetectionCache::Impl {
  const ContactDetector::Impl* detector = nullptr;  // the detector the Verlet list belongs to

  // Scratch, rebuilt by every call.
  std::vector<BlockFrame> frames;        // per landslide block, current pose
  std::vector<int> faces, verts, edges;  // OBT window of one block
  // Per landslide block, the patch of its last OBT window (kept while the window stays the same;
  // the Verlet list's terrain pairs refer to it), for a detector without a whole-OBT patch.
  std::vector<std::unique_ptr<TerrainPatch>> block_patch;
  const ContactDetector::Impl* block_patch_of = nullptr;
  std::unique_ptr<TerrainPatch> full_patch;  // the whole OBT for detect_plain (when the detector has none)
  const ContactDetector::Impl* full_patch_of = nullptr;
  struct Box {
    double lo, hi;
    int b;
  };
  std::vector<Box> sweep;
  std::vector<int> active;
  NarrowScratch narrow;
  // The narrow phase on several threads: per thread its scratch and OBT window, per candidate
  // pair (in the order of the serial search) its contacts, joined in that order.
  struct ThreadScratch {
    NarrowScratch narrow;
    std::vector<int> faces, verts, edges;
    double block_block_seconds = 0;  // time in block-block narrow phases (a counter, not a result)
  };
  std::vector<ThreadScratch> per_thread;
  struct Job {
    int i, j;  // i < j, or j = kTerrain
  };
  std::vector<Job> jobs;
  std::vector<std::vector<ContactGeometry>> slots;
  void prepare_threads(int threads, size_t njobs) {
    if (per_thread.size() < static_cast<size_t>(threads)) per_thread.resize(static_cast<size_t>(threads));
    for (ThreadScratch& t : per_thread) t.block_block_seconds = 0;
    if (slots.size() < njobs) slots.resize(njobs);
  }
  /// out = the slots of the first n jobs, in job order.
  void join(size_t n, std::vector<ContactGeometry>& out) const {
    for (size_t k = 0; k < n; ++k) out.insert(out.end(), slots[k].begin(), slots[k].end());
  }
  double threads_block_block_seconds() const {
    double s = 0;
    for (const ThreadScratch& t : per_thread) s += t.block_block_seconds;
    return s;
  }

  // Verlet list (DetectionSettings::skin): the pairs recorded by the last full search and the
  // block vertices and settings at that time.
  struct PairRecord {
    int i = 0, j = kTerrain;  // in the roles of the narrow phase (ContactDetector::Impl::roles)
    double ctl = 0;           // the pair's contact tolerance
    RecordedPairs pairs;
  };
  std::vector<PairRecord> recorded;
  size_t n_recorded = 0;
  std::vector<std::vector<Vec3>> recorded_pose;
  bool recorded_valid = false;
  double recorded_ctl = 0, recorded_skin = 0, recorded_skin_ratio = 0;
  std::vector<double> recorded_block_ctl;
  bool recorded_prune = true;

  DetectionCounters counters;

  // Per landslide block, the largest distance a vertex moved since the recording (set by
  // replayable; the replay skips the recorded pairs it cannot have brought within CTL).
  std::vector<double> moved;

  /// True if the recorded pairs may be replayed: same detector and settings, and every vertex of
  /// block b within half its skin of where it was at the recording. Sets `moved`.
  template <class Skin>
  bool replayable(const ContactDetector::Impl* det, const std::vector<Polyhedron>& blocks, double ctl,
                  const DetectionSettings& s, const Skin& skin_of) {
    if (!recorded_valid || detector != det || recorded_ctl != ctl || recorded_skin != s.skin ||
        recorded_skin_ratio != s.skin_ratio || recorded_block_ctl != s.block_ctl || recorded_prune != s.prune)
      return false;
    if (recorded_pose.size() != blocks.size()) return false;
    moved.resize(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) {
      const double r = 0.5 * skin_of(static_cast<int>(b)), r2 = r * r;
      const auto& now = blocks[b].vertices;
      const auto& then = recorded_pose[b];
      if (now.size() != then.size()) return false;
      double m2 = 0;
      for (size_t v = 0; v < now.size(); ++v) m2 = std::max(m2, (now[v] - then[v]).squaredNorm());
      if (m2 > r2) return false;
      moved[b] = std::sqrt(m2);
    }
    return true;
  }

  void prepare_frames(const ContactDetector::Impl& det, const std::vector<Polyhedron>& blocks) {
    prepare_frames(det, blocks, 1);
  }
  void prepare_frames(const ContactDetector::Impl& det, const std::vector<Polyhedron>& blocks, int threads) {
    if (blocks.size() != det.topo.size())
      throw std::invalid_argument("ContactDetector: block count differs from the scene");
    frames.resize(blocks.size());
    parallel_for(static_cast<long>(blocks.size()), threads, 32, [&](long b) {
      frames[static_cast<size_t>(b)].prepare(blocks[static_cast<size_t>(b)], det.topo[static_cast<size_t>(b)]);
    });
  }

  /// Sizes block_patch for `det` (before the narrow phase's threads fill its entries).
  void prepare_block_patches(const ContactDetector::Impl& det) {
    if (block_patch_of != &det || block_patch.size() != det.topo.size()) {
      block_patch.clear();
      block_patch.resize(det.topo.size());
      block_patch_of = &det;
    }
  }

  /// Block b's patch of the OBT window `faces` (global ids): rebuilt only when the window changed.
  /// One block's entry only: threads may build the patches of different blocks at once.
  const TerrainPatch& window_patch(const ContactDetector::Impl& det, int b, const std::vector<int>& faces) {
    std::unique_ptr<TerrainPatch>& p = block_patch[static_cast<size_t>(b)];
    if (!p) p = std::make_unique<TerrainPatch>();
    if (p->window != faces || p->face_global.empty()) det.terrain->build_patch(faces, *p);
    return *p;
  }

  /// The whole OBT as one patch: the detector's, or one built once in this cache.
  const TerrainPatch& whole_terrain(const ContactDetector::Impl& det) {
    if (det.full) return *det.full;
    if (!full_patch || full_patch_of != &det) {
      full_patch = std::make_unique<TerrainPatch>();
      det.terrain->build_full_patch(*full_patch);
      full_patch_of = &det;
    }
    return *full_patch;
  }

  /// Runs the narrow phase of the pair i < j (or j = kTerrain, with its frame fj) in its roles;
  /// with a skin, records its feature pairs into `r` (left empty if there are none).
  void pair_phase(const ContactDetector::Impl& det, int i, int j, const BlockFrame& fj, const FeatureSubset& sub,
                  const NarrowTolerances& tol, double skin, NarrowScratch& scratch, PairRecord* r,
                  std::vector<ContactGeometry>& out) const {
    const auto [a, b] = det.roles(i, j);
    const BlockFrame& fb = b == kTerrain ? fj : frames[b];
    if (skin <= 0) {
      narrow_phase(frames[a], fb, sub, tol, a, b, scratch, out);
      return;
    }
    narrow_phase(frames[a], fb, sub, tol, a, b, scratch, out, &r->pairs, skin);
    r->i = a;
    r->j = b;
    r->ctl = tol.ctl;
  }
};

DetectionCache::DetectionCache() : impl_(std::make_unique<Impl>()) {}
DetectionCache::~DetectionCache() = default;
DetectionCache::DetectionCache(DetectionCache&&) noexcept = default;
DetectionCache& DetectionCache::operator=(DetectionCache&&) noexcept = default;
const DetectionCounters& DetectionCache::counters() const { return impl_->counters; }

bool ContactDetector::Impl::terrain_window(const BlockFrame& f, double reach, std::vector<int>& faces) const {
  faces.clear();
  const CellRange r = cell_range_1based(grid, f.lo.x(), f.lo.y(), f.hi.x(), f.hi.y(), reach);
  if (r.empty()) return false;
  // The highest corner of the window's cells (their per-cell maxima, paper section 4.3).
  const double zmax = terrain->zmax(r.xcell_min - 1, r.xcell_max, r.ycell_min - 1, r.ycell_max);
  if (f.lo.z() - reach > zmax) return false;  // bmin.z > Zmax (seed section 4.3)
  faces = candidate_faces(grid, r);
  // Side walls (and base) when the enlarged box reaches the OBT's outline.
  if (f.lo.x() - reach <= grid.x0 || f.lo.y() - reach <= grid.y0 || f.hi.x() + reach >= grid.x1() ||
      f.hi.y() + reach >= grid.y1())
    for (int k = 0; k < 5; ++k) faces.push_back(static_cast<int>(grid.triangle_count()) + k);
  return true;
}

void ContactDetector::Impl::window_features(const std::vector<int>& faces, std::vector<int>& verts,
                                            std::vector<int>& edges) const {
  verts.clear();
  edges.clear();
  const Topology& T = full->topo;
  for (int fc : faces) {
    for (int k = T.face_offset[fc]; k < T.face_offset[fc + 1]; ++k) {
      const int e = T.face_edges[k];
      edges.push_back(e);
      verts.push_back(T.edge_v[e][0]);
      verts.push_back(T.edge_v[e][1]);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
}

namespace {

/// Rank of every landslide block in an order of the blocks by their vertex counts, then their
/// vertices' coordinates (x, y, z, vertex by vertex): it does not depend on the order of the
/// blocks in the scene nor on the order of their faces. Blocks with equal vertex lists keep their
/// scene order.
std::vector<int> canonical_ranks(const Scene& scene) {
  const int n = static_cast<int>(scene.blocks.size());
  std::vector<int> order(n), rank(n);
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    const auto& va = scene.blocks[a].shape.vertices;
    const auto& vb = scene.blocks[b].shape.vertices;
    if (va.size() != vb.size()) return va.size() < vb.size();
    return std::lexicographical_compare(va.begin(), va.end(), vb.begin(), vb.end(), [](const Vec3& x, const Vec3& y) {
      return std::make_tuple(x.x(), x.y(), x.z()) < std::make_tuple(y.x(), y.y(), y.z());
    });
  };
  std::stable_sort(order.begin(), order.end(), less);
  for (int k = 0; k < n; ++k) rank[order[k]] = k;
  return rank;
}

}  // namespace

ContactDetector::ContactDetector(const Scene& scene, long long whole_terrain_max_triangles)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  double ctl = std::numeric_limits<double>::infinity();
  m.topo.reserve(scene.blocks.size());
  for (const Block& b : scene.blocks) {
    m.topo.push_back(build_topology(b.shape));
    const Topology& t = m.topo.back();
    if (!(t.size > 0))
      throw std::invalid_argument("ContactDetector: block " + b.name + ": volume is not positive");
    ctl = std::min({ctl, 0.05 * t.size, 0.25 * t.shortest_edge});
  }
  if (scene.terrain) {
    const Terrain& tr = *scene.terrain;
    m.has_terrain = true;
    m.grid = tr.grid;
    ctl = std::min(ctl, 0.25 * tr.grid.cell_size);
    // Terrain kinks that lift the surface by less than a tenth of the contact tolerance are flat.
    m.terrain = std::make_unique<TerrainGrid>(tr, kTerrainFlatFraction * ctl);
    // A convex OBT's "inside" test asks every face (point_location.cpp): the whole OBT is one patch.
    if (m.grid.triangle_count() <= whole_terrain_max_triangles || m.terrain->convex()) {
      m.full = std::make_unique<TerrainPatch>();
      m.terrain->build_full_patch(*m.full);
    }
  }
  m.ctl_default = std::isfinite(ctl) ? ctl : 0;
  m.rank = canonical_ranks(scene);
}

ContactDetector::~ContactDetector() = default;
ContactDetector::ContactDetector(ContactDetector&&) noexcept = default;
ContactDetector& ContactDetector::operator=(ContactDetector&&) noexcept = default;

double ContactDetector::default_ctl() const { return impl_->ctl_default; }

double default_block_ctl(const Topology& t, double terrain_cell_size) {
  double ctl = std::min(0.05 * t.size, 0.25 * t.shortest_edge);
  if (terrain_cell_size > 0) ctl = std::min(ctl, 0.25 * terrain_cell_size);
  return ctl;
}

double ContactDetector::default_block_ctl(int b) const {
  return dda::default_block_ctl(impl_->topo.at(static_cast<size_t>(b)), impl_->has_terrain ? impl_->grid.cell_size : 0);
}

const Topology& ContactDetector::block_topology(int b) const {
  if (b == kTerrain) {
    if (!impl_->has_terrain) throw std::out_of_range("ContactDetector: no terrain");
    if (!impl_->full) throw std::out_of_range("ContactDetector: the terrain is held as a grid (terrain_grid())");
    return impl_->full->topo;
  }
  return impl_->topo.at(static_cast<size_t>(b));
}

int ContactDetector::face_cluster(int b, int f) const {
  if (b == kTerrain) {
    if (!impl_->has_terrain) throw std::out_of_range("ContactDetector: no terrain");
    return (f >= 0 && f < impl_->terrain->num_faces()) ? impl_->terrain->cluster(f) : -1;
  }
  const Topology& t = block_topology(b);
  return (f >= 0 && f < t.num_faces) ? t.cluster[f] : -1;
}

const TerrainGrid* ContactDetector::terrain_grid() const { return impl_->terrain.get(); }

size_t ContactDetector::terrain_bytes() const {
  const Impl& m = *impl_;
  if (!m.terrain) return 0;
  size_t n = m.terrain->bytes();
  if (m.full) n += m.full->bytes();
  return n;
}

namespace {
bool sort_less(const ContactGeometry& a, const ContactGeometry& b) {
  auto key = [](const ContactGeometry& g) {
    return std::make_tuple(g.block_i, g.block_j, static_cast<int>(g.type), g.plane_owner_i, g.feature_i.a,
                           g.feature_i.b, g.feature_i.is_face, g.feature_j.a, g.feature_j.b, g.feature_j.is_face);
  };
  // Terrain (block_j = -1) after the block pairs of the same block_i.
  const int ja = a.block_j == kTerrain ? std::numeric_limits<int>::max() : a.block_j;
  const int jb = b.block_j == kTerrain ? std::numeric_limits<int>::max() : b.block_j;
  if (a.block_i != b.block_i) return a.block_i < b.block_i;
  if (ja != jb) return ja < jb;
  return key(a) < key(b);
}
}  // namespace

const DetectionCounters& ContactDetector::counters() const { return cache_.counters(); }

std::vector<ContactGeometry> ContactDetector::detect(const std::vector<Polyhedron>& blocks,
                                                     const DetectionSettings& settings) {
  return detect(blocks, settings, cache_);
}

std::vector<ContactGeometry> ContactDetector::detect_plain(const std::vector<Polyhedron>& blocks,
                                                           const DetectionSettings& settings) {
  return detect_plain(blocks, settings, cache_);
}

namespace {

/// Each block's contact tolerance and Verlet skin under `settings`, and those of a pair.
struct Reach {
  const DetectionSettings& s;
  double ctl;
  double ctl_of(int b) const { return s.block_ctl.empty() || b == kTerrain ? ctl : s.block_ctl[static_cast<size_t>(b)]; }
  double skin_of(int b) const { return s.skin_ratio > 0 ? s.skin_ratio * ctl_of(b) : std::max(s.skin, 0.0); }
  bool verlet() const { return s.skin > 0 || s.skin_ratio > 0; }
  /// A pair of blocks: the smaller CTL; the skin covers both blocks' allowed moves (half of each
  /// one's skin). A block and the terrain: the block's own.
  double pair_ctl(int i, int j) const { return j == kTerrain ? ctl_of(i) : std::min(ctl_of(i), ctl_of(j)); }
  double pair_skin(int i, int j) const { return j == kTerrain ? skin_of(i) : 0.5 * (skin_of(i) + skin_of(j)); }
  NarrowTolerances tolerances(int i, int j) const {
    NarrowTolerances t = NarrowTolerances::from_ctl(pair_ctl(i, j));
    t.prune = s.prune;
    return t;
  }
};

/// The contacts appended since `from` were found with tolerance `ctl`.
void stamp_ctl(std::vector<ContactGeometry>& out, size_t from, double ctl) {
  for (size_t k = from; k < out.size(); ++k) out[k].ctl = ctl;
}

}  // namespace

std::vector<ContactGeometry> ContactDetector::detect(const std::vector<Polyhedron>& blocks,
                                                     const DetectionSettings& settings, DetectionCache& cache) const {
  std::vector<ContactGeometry> out;
  detect(blocks, settings, cache, out);
  return out;
}

void ContactDetector::detect(const std::vector<Polyhedron>& blocks, const DetectionSettings& settings,
                             DetectionCache& cache, std::vector<ContactGeometry>& out) const {
  const Impl& d = *impl_;
  DetectionCache::Impl& m = *cache.impl_;
  const int threads = std::max(1, settings.threads);
  m.prepare_frames(d, blocks, threads);
  const Reach rch{settings, d.ctl_of(settings)};
  if (!settings.block_ctl.empty() && settings.block_ctl.size() != blocks.size())
    throw std::invalid_argument("ContactDetector: block_ctl has " + std::to_string(settings.block_ctl.size()) +
                                " values for " + std::to_string(blocks.size()) + " blocks");
  out.clear();
  using Clock = std::chrono::steady_clock;
  if (rch.verlet() && m.replayable(&d, blocks, rch.ctl, settings, [&](int b) { return rch.skin_of(b); })) {
    // Replay: no block moved more than half its skin, every contact is among the recorded pairs.
    ++m.counters.replays;
    m.prepare_threads(threads, m.n_recorded);
    parallel_for_dynamic(static_cast<long>(m.n_recorded), threads, 8, 4, [&](long k) {
      const DetectionCache::Impl::PairRecord& r = m.recorded[static_cast<size_t>(k)];
      DetectionCache::Impl::ThreadScratch& ts = m.per_thread[static_cast<size_t>(thread_index())];
      std::vector<ContactGeometry>& slot = m.slots[static_cast<size_t>(k)];
      slot.clear();
      NarrowTolerances tol = NarrowTolerances::from_ctl(r.ctl);
      tol.prune = settings.prune;
      // How far the pair's vertices moved since the recording, at most: the terrain stays.
      const double moved = m.moved[static_cast<size_t>(r.i)] + (r.j != kTerrain ? m.moved[static_cast<size_t>(r.j)] : 0.0);
      if (recorded_out_of_reach(r.pairs, tol, moved)) return;  // no recorded pair can be within CTL
      // A terrain pair's feature ids are those of the block's patch at the recording (kept).
      const TerrainPatch* patch = r.j == kTerrain && !d.full ? m.block_patch[static_cast<size_t>(r.i)].get() : nullptr;
      const BlockFrame& fj = r.j != kTerrain ? m.frames[r.j] : patch ? patch->frame : d.full->frame;
      const bool block_block = r.j != kTerrain;
      const auto t0 = block_block ? Clock::now() : Clock::time_point{};
      narrow_phase_recorded(m.frames[r.i], fj, r.pairs, tol, r.i, r.j, ts.narrow, slot, moved);
      if (patch) patch->to_global(slot, 0);
      if (block_block) ts.block_block_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      stamp_ctl(slot, 0, r.ctl);
    });
    m.join(m.n_recorded, out);
    for (size_t k = 0; k < m.n_recorded; ++k)
      if (m.recorded[k].j != kTerrain) ++m.counters.block_pairs;
    m.counters.block_block_seconds += m.threads_block_block_seconds();
    // The pairs are kept in output order and each pair's contacts come sorted: usually no sort.
    if (!std::is_sorted(out.begin(), out.end(), sort_less)) std::sort(out.begin(), out.end(), sort_less);
    return;
  }
  ++m.counters.full_searches;
  m.n_recorded = 0;
  m.recorded_valid = false;
  // Boxes and windows look as far as CTL + skin while recording: per block, reach / 2 each side.
  const int nb = static_cast<int>(blocks.size());
  auto half = [&](int b) { return 0.5 * (rch.ctl_of(b) + rch.skin_of(b)); };
  const auto sweep_start = Clock::now();
  m.sweep.clear();
  for (int b = 0; b < nb; ++b) m.sweep.push_back({m.frames[b].lo.x() - half(b), m.frames[b].hi.x() + half(b), b});
  using Box = DetectionCache::Impl::Box;
  std::sort(m.sweep.begin(), m.sweep.end(), [](const Box& a, const Box& b) { return a.lo < b.lo; });
  // The candidate pairs in the order of the serial search: block pairs by sweep and prune, then
  // each block against the terrain.
  m.jobs.clear();
  m.active.clear();
  for (const Box& s : m.sweep) {
    size_t w = 0;
    for (size_t k = 0; k < m.active.size(); ++k) {
      const int a = m.active[k];
      if (m.frames[a].hi.x() + half(a) < s.lo) continue;  // left the sweep
      m.active[w++] = a;
      const BlockFrame& fa = m.frames[a];
      const BlockFrame& fb = m.frames[s.b];
      const double reach = half(a) + half(s.b);
      if (fa.lo.y() > fb.hi.y() + reach || fb.lo.y() > fa.hi.y() + reach || fa.lo.z() > fb.hi.z() + reach ||
          fb.lo.z() > fa.hi.z() + reach)
        continue;
      m.jobs.push_back({std::min(a, s.b), std::max(a, s.b)});
      ++m.counters.block_pairs;
    }
    m.active.resize(w);
    m.active.push_back(s.b);
  }
  if (nb >= 2)  // one block has no block-block stage (the sweep of one box is no work)
    m.counters.block_block_seconds += std::chrono::duration<double>(Clock::now() - sweep_start).count();
  if (d.has_terrain)  // block-terrain via the OBT cell window
    for (int b = 0; b < nb; ++b) m.jobs.push_back({b, kTerrain});
  const size_t njobs = m.jobs.size();
  m.prepare_threads(threads, njobs);
  if (d.has_terrain && !d.full) m.prepare_block_patches(d);
  const bool verlet = rch.verlet();
  if (verlet && m.recorded.size() < njobs) m.recorded.resize(njobs);
  parallel_for_dynamic(static_cast<long>(njobs), threads, 8, 2, [&](long k) {
    const auto [i, j] = m.jobs[static_cast<size_t>(k)];
    DetectionCache::Impl::ThreadScratch& ts = m.per_thread[static_cast<size_t>(thread_index())];
    std::vector<ContactGeometry>& slot = m.slots[static_cast<size_t>(k)];
    slot.clear();
    DetectionCache::Impl::PairRecord* rec = verlet ? &m.recorded[static_cast<size_t>(k)] : nullptr;
    if (rec) rec->pairs.clear();
    if (j != kTerrain) {
      const auto t0 = Clock::now();
      m.pair_phase(d, i, j, m.frames[j], FeatureSubset{}, rch.tolerances(i, j), verlet ? rch.pair_skin(i, j) : 0.0,
                   ts.narrow, rec, slot);
      stamp_ctl(slot, 0, rch.pair_ctl(i, j));
      ts.block_block_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      return;
    }
    if (!d.terrain_window(m.frames[i], rch.ctl_of(i) + rch.skin_of(i), ts.faces)) return;
    FeatureSubset sub;
    const BlockFrame* fj = nullptr;
    const TerrainPatch* patch = nullptr;
    if (d.full) {
      d.window_features(ts.faces, ts.verts, ts.edges);
      sub = {&ts.faces, &ts.verts, &ts.edges};
      fj = &d.full->frame;
    } else {
      patch = &m.window_patch(d, i, ts.faces);
      sub = {&patch->faces, &patch->verts, &patch->edges};
      fj = &patch->frame;
    }
    m.pair_phase(d, i, kTerrain, *fj, sub, rch.tolerances(i, kTerrain), verlet ? rch.pair_skin(i, kTerrain) : 0.0,
                 ts.narrow, rec, slot);
    if (patch) patch->to_global(slot, 0);
    stamp_ctl(slot, 0, rch.pair_ctl(i, kTerrain));
  });
  m.join(njobs, out);
  m.counters.block_block_seconds += m.threads_block_block_seconds();
  if (verlet) {
    // Keep the pairs that recorded something, in job order (swapped down: storage is reused).
    using PairRecord = DetectionCache::Impl::PairRecord;
    size_t w = 0;
    for (size_t k = 0; k < njobs; ++k) {
      const PairRecord& r = m.recorded[k];
      if (r.pairs.empty()) continue;
      if (w != k) std::swap(m.recorded[w], m.recorded[k]);
      ++w;
    }
    m.n_recorded = w;
    // Pair order of the output (block_i, then block_j with the terrain last), for the replay.
    auto rank = [](const PairRecord& r) {
      if (r.j == kTerrain) return std::make_pair(r.i, std::numeric_limits<int>::max());
      return std::make_pair(std::min(r.i, r.j), std::max(r.i, r.j));
    };
    std::sort(m.recorded.begin(), m.recorded.begin() + static_cast<long>(m.n_recorded),
              [&](const PairRecord& a, const PairRecord& b) { return rank(a) < rank(b); });
    m.recorded_valid = true;
    m.detector = &d;
    m.recorded_ctl = rch.ctl;
    m.recorded_skin = settings.skin;
    m.recorded_skin_ratio = settings.skin_ratio;
    m.recorded_block_ctl = settings.block_ctl;
    m.recorded_prune = settings.prune;
    m.recorded_pose.resize(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) m.recorded_pose[b] = blocks[b].vertices;
  }
  std::sort(out.begin(), out.end(), sort_less);
}

std::vector<ContactGeometry> ContactDetector::detect_plain(const std::vector<Polyhedron>& blocks,
                                                           const DetectionSettings& settings,
                                                           DetectionCache& cache) const {
  const Impl& d = *impl_;
  DetectionCache::Impl& m = *cache.impl_;
  m.prepare_frames(d, blocks);
  // The frames are rebuilt, but the recorded pairs stay valid: they are bound to the recorded pose.
  const Reach rch{settings, d.ctl_of(settings)};
  std::vector<ContactGeometry> out;
  const int nb = static_cast<int>(blocks.size());
  for (int i = 0; i < nb; ++i)
    for (int j = i + 1; j < nb; ++j) {
      const auto [a, b] = d.roles(i, j);
      const size_t from = out.size();
      narrow_phase(m.frames[a], m.frames[b], FeatureSubset{}, rch.tolerances(i, j), a, b, m.narrow, out);
      stamp_ctl(out, from, rch.pair_ctl(i, j));
    }
  if (d.has_terrain)
    for (int b = 0; b < nb; ++b) {
      const size_t from = out.size();
      narrow_phase(m.frames[b], m.whole_terrain(d).frame, FeatureSubset{}, rch.tolerances(b, kTerrain), b, kTerrain,
                   m.narrow, out);
      stamp_ctl(out, from, rch.pair_ctl(b, kTerrain));
    }
  std::sort(out.begin(), out.end(), sort_less);
  return out;
}

}  // namespace dda
