#include "contact/detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "contact/narrow_phase.h"
#include "terrain/obt_block.h"

namespace dda {

struct ContactDetector::Impl {
  std::vector<Topology> topo;  // landslide blocks
  bool has_terrain = false;
  ObtGrid grid;
  Polyhedron terrain_shape;
  Topology terrain_topo;
  BlockFrame terrain_frame;
  std::vector<double> cell_zmax;  // per cell (col * nrows + row)
  std::vector<int> extra_faces;   // side walls and base (faces after the top triangles)
  double ctl_default = 0;

  // Scratch (detect is not reentrant on one detector).
  mutable std::vector<BlockFrame> frames;
  mutable std::vector<int> faces, verts, edges;
  struct Box {
    double lo, hi;
    int b;
  };
  mutable std::vector<Box> sweep;
  mutable std::vector<int> active;

  // Verlet cache (DetectionSettings::skin): the pairs recorded by the last full search and the
  // block vertices at that time.
  struct PairRecord {
    int i = 0, j = kTerrain;
    RecordedPairs pairs;
  };
  mutable std::vector<PairRecord> recorded;
  mutable size_t n_recorded = 0;
  mutable std::vector<std::vector<Vec3>> recorded_pose;
  mutable bool recorded_valid = false;
  mutable double recorded_ctl = 0, recorded_skin = 0;
  mutable bool recorded_prune = true;
  mutable DetectionCounters counters;

  /// Runs the narrow phase of pair (i, j); when recording, keeps its feature pairs.
  void pair_phase(int i, int j, const FeatureSubset& sub, const NarrowTolerances& tol, double skin,
                  std::vector<ContactGeometry>& out) const {
    const BlockFrame& fj = j == kTerrain ? terrain_frame : frames[j];
    if (skin <= 0) {
      narrow_phase(frames[i], fj, sub, tol, i, j, out);
      return;
    }
    if (n_recorded == recorded.size()) recorded.emplace_back();
    PairRecord& r = recorded[n_recorded];
    narrow_phase(frames[i], fj, sub, tol, i, j, out, &r.pairs, skin);
    if (r.pairs.vi.empty() && r.pairs.vj.empty() && r.pairs.ee.empty()) return;
    r.i = i;
    r.j = j;
    ++n_recorded;
  }

  /// True if every block vertex is within `r` of where it was at the last recording.
  bool pose_within(const std::vector<Polyhedron>& blocks, double r) const {
    if (recorded_pose.size() != blocks.size()) return false;
    const double r2 = r * r;
    for (size_t b = 0; b < blocks.size(); ++b) {
      const auto& now = blocks[b].vertices;
      const auto& then = recorded_pose[b];
      if (now.size() != then.size()) return false;
      for (size_t v = 0; v < now.size(); ++v)
        if ((now[v] - then[v]).squaredNorm() > r2) return false;
    }
    return true;
  }

  void prepare_frames(const std::vector<Polyhedron>& blocks) const {
    if (blocks.size() != topo.size())
      throw std::invalid_argument("ContactDetector: block count differs from the scene");
    frames.resize(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) frames[b].prepare(blocks[b], topo[b]);
  }

  double ctl_of(const DetectionSettings& s) const { return s.ctl > 0 ? s.ctl : ctl_default; }

  /// Terrain candidate faces for block frame f (paper eq. 6-9); false if the early exit applies.
  bool terrain_window(const BlockFrame& f, double ctl) const {
    // (ctl here is the reach: CTL, or CTL + skin while recording.)
    faces.clear();
    verts.clear();
    edges.clear();
    const CellRange r = cell_range_1based(grid, f.lo.x(), f.lo.y(), f.hi.x(), f.hi.y(), ctl);
    if (r.empty()) return false;
    double zmax = -std::numeric_limits<double>::infinity();
    for (int c = r.xcell_min - 1; c < r.xcell_max; ++c)
      for (int w = r.ycell_min - 1; w < r.ycell_max; ++w) zmax = std::max(zmax, cell_zmax[c * grid.nrows + w]);
    if (f.lo.z() - ctl > zmax) return false;  // bmin.z > Zmax (seed section 4.3)
    faces = candidate_faces(grid, r);
    // Side walls (and base) when the enlarged box reaches the OBT's outline.
    if (f.lo.x() - ctl <= grid.x0 || f.lo.y() - ctl <= grid.y0 || f.hi.x() + ctl >= grid.x1() ||
        f.hi.y() + ctl >= grid.y1())
      faces.insert(faces.end(), extra_faces.begin(), extra_faces.end());
    const Topology& T = terrain_topo;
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
    return true;
  }
};

ContactDetector::ContactDetector(const Scene& scene) : impl_(std::make_unique<Impl>()) {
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
    m.terrain_shape = tr.shape;
    if (m.terrain_shape.faces.empty()) m.terrain_shape = build_obt_polyhedron(tr.grid, tr.z, tr.base_z);
    if (static_cast<int>(m.terrain_shape.faces.size()) < m.grid.start_fid + m.grid.triangle_count())
      throw std::invalid_argument("ContactDetector: terrain shape has fewer faces than its grid");
    m.terrain_topo = build_topology(m.terrain_shape);
    m.terrain_frame.prepare(m.terrain_shape, m.terrain_topo);
    const ObtGrid& g = m.grid;
    m.cell_zmax.assign(static_cast<size_t>(g.ncols) * g.nrows, -std::numeric_limits<double>::infinity());
    for (int c = 0; c < g.ncols; ++c)
      for (int r = 0; r < g.nrows; ++r) {
        double z = -std::numeric_limits<double>::infinity();
        for (int k = 0; k < 2; ++k) {
          for (int v : m.terrain_shape.faces[g.face_id(c, r, k)]) z = std::max(z, m.terrain_shape.vertices[v].z());
        }
        m.cell_zmax[c * g.nrows + r] = z;
      }
    const int ntri = g.start_fid + g.triangle_count();
    for (int f = 0; f < static_cast<int>(m.terrain_shape.faces.size()); ++f)
      if (f < g.start_fid || f >= ntri) m.extra_faces.push_back(f);
    ctl = std::min(ctl, 0.25 * g.cell_size);
  }
  m.ctl_default = std::isfinite(ctl) ? ctl : 0;
}

ContactDetector::~ContactDetector() = default;
ContactDetector::ContactDetector(ContactDetector&&) noexcept = default;
ContactDetector& ContactDetector::operator=(ContactDetector&&) noexcept = default;

double ContactDetector::default_ctl() const { return impl_->ctl_default; }

const Topology& ContactDetector::block_topology(int b) const {
  if (b == kTerrain) {
    if (!impl_->has_terrain) throw std::out_of_range("ContactDetector: no terrain");
    return impl_->terrain_topo;
  }
  return impl_->topo.at(static_cast<size_t>(b));
}

int ContactDetector::face_cluster(int b, int f) const {
  const Topology& t = block_topology(b);
  return (f >= 0 && f < t.num_faces) ? t.cluster[f] : -1;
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

const DetectionCounters& ContactDetector::counters() const { return impl_->counters; }

std::vector<ContactGeometry> ContactDetector::detect(const std::vector<Polyhedron>& blocks,
                                                     const DetectionSettings& settings) const {
  const Impl& m = *impl_;
  m.prepare_frames(blocks);
  const double ctl = m.ctl_of(settings);
  NarrowTolerances tol = NarrowTolerances::from_ctl(ctl);
  tol.prune = settings.prune;
  std::vector<ContactGeometry> out;
  const double skin = settings.skin > 0 ? settings.skin : 0;
  if (skin > 0 && m.recorded_valid && m.recorded_ctl == ctl && m.recorded_skin == skin &&
      m.recorded_prune == settings.prune && m.pose_within(blocks, 0.5 * skin)) {
    // Replay: no block moved more than skin / 2, every contact is among the recorded pairs.
    ++m.counters.replays;
    for (size_t k = 0; k < m.n_recorded; ++k) {
      const Impl::PairRecord& r = m.recorded[k];
      narrow_phase_recorded(m.frames[r.i], r.j == kTerrain ? m.terrain_frame : m.frames[r.j], r.pairs, tol, r.i,
                            r.j, out);
    }
    // The pairs are kept in output order and each pair's contacts come sorted: usually no sort.
    if (!std::is_sorted(out.begin(), out.end(), sort_less)) std::sort(out.begin(), out.end(), sort_less);
    return out;
  }
  ++m.counters.full_searches;
  m.n_recorded = 0;
  const double reach = ctl + skin;  // boxes and windows look this far while recording
  // Block pairs: sweep and prune along x on boxes enlarged by reach/2 each side.
  const int nb = static_cast<int>(blocks.size());
  m.sweep.clear();
  for (int b = 0; b < nb; ++b)
    m.sweep.push_back({m.frames[b].lo.x() - 0.5 * reach, m.frames[b].hi.x() + 0.5 * reach, b});
  std::sort(m.sweep.begin(), m.sweep.end(), [](const Impl::Box& a, const Impl::Box& b) { return a.lo < b.lo; });
  m.active.clear();
  for (const Impl::Box& s : m.sweep) {
    size_t w = 0;
    for (size_t k = 0; k < m.active.size(); ++k) {
      const int a = m.active[k];
      if (m.frames[a].hi.x() + 0.5 * reach < s.lo) continue;  // left the sweep
      m.active[w++] = a;
      const BlockFrame& fa = m.frames[a];
      const BlockFrame& fb = m.frames[s.b];
      if (fa.lo.y() > fb.hi.y() + reach || fb.lo.y() > fa.hi.y() + reach || fa.lo.z() > fb.hi.z() + reach ||
          fb.lo.z() > fa.hi.z() + reach)
        continue;
      const int i = std::min(a, s.b), j = std::max(a, s.b);
      m.pair_phase(i, j, FeatureSubset{}, tol, skin, out);
    }
    m.active.resize(w);
    m.active.push_back(s.b);
  }
  // Block-terrain via the OBT cell window.
  if (m.has_terrain) {
    for (int b = 0; b < nb; ++b) {
      if (!m.terrain_window(m.frames[b], reach)) continue;
      FeatureSubset sub;
      sub.faces = &m.faces;
      sub.vertices = &m.verts;
      sub.edges = &m.edges;
      m.pair_phase(b, kTerrain, sub, tol, skin, out);
    }
  }
  m.recorded_valid = skin > 0;
  if (m.recorded_valid) {
    // Pair order of the output (block_i, then block_j with the terrain last), for the replay.
    auto rank = [](const Impl::PairRecord& r) {
      return std::make_pair(r.i, r.j == kTerrain ? std::numeric_limits<int>::max() : r.j);
    };
    std::sort(m.recorded.begin(), m.recorded.begin() + static_cast<long>(m.n_recorded),
              [&](const Impl::PairRecord& a, const Impl::PairRecord& b) { return rank(a) < rank(b); });
    m.recorded_ctl = ctl;
    m.recorded_skin = skin;
    m.recorded_prune = settings.prune;
    m.recorded_pose.resize(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) m.recorded_pose[b] = blocks[b].vertices;
  }
  std::sort(out.begin(), out.end(), sort_less);
  return out;
}

std::vector<ContactGeometry> ContactDetector::detect_plain(const std::vector<Polyhedron>& blocks,
                                                           const DetectionSettings& settings) const {
  const Impl& m = *impl_;
  m.prepare_frames(blocks);
  const double ctl = m.ctl_of(settings);
  NarrowTolerances tol = NarrowTolerances::from_ctl(ctl);
  tol.prune = settings.prune;
  std::vector<ContactGeometry> out;
  const int nb = static_cast<int>(blocks.size());
  for (int i = 0; i < nb; ++i)
    for (int j = i + 1; j < nb; ++j) narrow_phase(m.frames[i], m.frames[j], FeatureSubset{}, tol, i, j, out);
  if (m.has_terrain)
    for (int b = 0; b < nb; ++b) narrow_phase(m.frames[b], m.terrain_frame, FeatureSubset{}, tol, b, kTerrain, out);
  std::sort(out.begin(), out.end(), sort_less);
  return out;
}

}  // namespace dda
