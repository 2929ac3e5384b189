#include "contact/records.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "contact/detector.h"
#include "contact/terrain_grid.h"

namespace dda {

namespace {

constexpr double kEpsAdm = 1e-3;

/// Canonical key (section 7): V-F faces by coplanar cluster, V-V without plane owner.
struct Key {
  int bi, bj, type, owner;
  int fa, fb, ga, gb;
  bool operator==(const Key& o) const {
    return bi == o.bi && bj == o.bj && type == o.type && owner == o.owner && fa == o.fa && fb == o.fb &&
           ga == o.ga && gb == o.gb;
  }
  std::array<int, 8> packed() const { return {bi, bj, type, owner, fa, fb, ga, gb}; }
  static Key unpack(const std::array<int, 8>& a) { return {a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]}; }
};

std::uint64_t key_hash(const std::array<int, 8>& key) {  // FNV-1a over the eight fields
  std::uint64_t h = 1469598103934665603ull;
  for (int v : key) {
    h ^= static_cast<std::uint64_t>(static_cast<unsigned>(v));
    h *= 1099511628211ull;
  }
  return h;
}

int cluster_of(const ContactDetector* det, int block, int face) {
  if (!det) return face;
  const int c = det->face_cluster(block, face);
  return c >= 0 ? c : face;
}

Key make_key(const ContactGeometry& g, const ContactDetector* det) {
  Key k{g.block_i, g.block_j, static_cast<int>(g.type), g.plane_owner_i ? 1 : 0,
        g.feature_i.a, g.feature_i.b, g.feature_j.a, g.feature_j.b};
  if (g.type == ContactType::VertexFace) {
    if (g.plane_owner_i) {
      k.fa = cluster_of(det, g.block_i, g.feature_i.a);
    } else {
      k.ga = cluster_of(det, g.block_j, g.feature_j.a);
    }
  }
  if (g.type == ContactType::VertexVertex) k.owner = 0;
  return k;
}

/// The vertex roles of a contact: (side 0 = vertex of i, 1 = vertex of j; vertex id; the other
/// feature on the other side).
struct Role {
  int side, vertex;
  Feature other;
};
int roles(const ContactGeometry& g, Role out[2]) {
  switch (g.type) {
    case ContactType::VertexFace:
    case ContactType::VertexEdge:
      if (g.plane_owner_i) {
        out[0] = {1, g.feature_j.a, g.feature_i};
      } else {
        out[0] = {0, g.feature_i.a, g.feature_j};
      }
      return 1;
    case ContactType::VertexVertex:
      out[0] = {0, g.feature_i.a, g.feature_j};
      out[1] = {1, g.feature_j.a, g.feature_i};
      return 2;
    default:
      return 0;
  }
}

bool edge_has(const Feature& e, int v) { return !e.is_face && e.b >= 0 && (e.a == v || e.b == v); }

/// Are features f and g of block `block` (different ones) adjacent in the sense of rule 2?
bool adjacent(const Feature& f, const Feature& g, int block, const ContactDetector* det) {
  const bool fv = !f.is_face && f.b < 0, gv = !g.is_face && g.b < 0;
  const bool fe = !f.is_face && f.b >= 0, ge = !g.is_face && g.b >= 0;
  if (fe && gv) return edge_has(f, g.a);
  if (fv && ge) return edge_has(g, f.a);
  if (!det) return false;
  if (block == kTerrain) {  // the OBT, held as a grid
    const TerrainGrid& tg = *det->terrain_grid();
    if (f.is_face && g.is_face) return tg.faces_adjacent(f.a, g.a);
    if (f.is_face && ge) return tg.face_touches_edge(f.a, g.a, g.b);
    if (fe && g.is_face) return tg.face_touches_edge(g.a, f.a, f.b);
    if (f.is_face && gv) return tg.face_has_vertex(f.a, g.a);
    if (fv && g.is_face) return tg.face_has_vertex(g.a, f.a);
    return false;
  }
  const Topology& t = det->block_topology(block);
  auto face_touches_edge = [&](int face, const Feature& e) {
    const int id = t.find_edge(e.a, e.b);
    if (id < 0) return false;
    return t.edge_f[id][0] == face || t.edge_f[id][1] == face ||
           t.cluster[t.edge_f[id][0]] == t.cluster[face] || t.cluster[t.edge_f[id][1]] == t.cluster[face];
  };
  if (f.is_face && g.is_face) {
    if (t.cluster[f.a] == t.cluster[g.a]) return true;
    for (int k = t.face_offset[f.a]; k < t.face_offset[f.a + 1]; ++k) {
      const int e = t.face_edges[k];
      if (t.edge_f[e][0] == g.a || t.edge_f[e][1] == g.a) return true;
    }
    return false;
  }
  if (f.is_face && ge) return face_touches_edge(f.a, g);
  if (fe && g.is_face) return face_touches_edge(g.a, f);
  Polyhedron dummy;
  if (f.is_face && gv) return t.face_has_vertex(dummy, f.a, g.a);
  if (fv && g.is_face) return t.face_has_vertex(dummy, g.a, f.a);
  return false;
}

/// Rule 2 / rule 3 relation between a previous and a current contact of the same block pair.
bool related(const ContactGeometry& p, const ContactGeometry& c, const ContactDetector* det) {
  if (p.block_i != c.block_i || p.block_j != c.block_j) return false;
  Role rp[2], rc[2];
  const int np = roles(p, rp), nc = roles(c, rc);
  for (int a = 0; a < np; ++a)
    for (int b = 0; b < nc; ++b) {
      if (rp[a].side != rc[b].side || rp[a].vertex != rc[b].vertex) continue;
      if (rp[a].other == rc[b].other) continue;  // same key up to the owner: exact rule handles it
      const int other_block = rp[a].side == 0 ? p.block_j : p.block_i;
      if (adjacent(rp[a].other, rc[b].other, other_block, det)) return true;
    }
  // Rule 3: E-E <-> V-E of an end vertex on the same other edge.
  auto ee_ve = [](const ContactGeometry& ee, const ContactGeometry& ve) {
    if (ee.type != ContactType::EdgeEdge || ve.type != ContactType::VertexEdge) return false;
    if (!ve.plane_owner_i) return edge_has(ee.feature_i, ve.feature_i.a) && ee.feature_j == ve.feature_j;
    return edge_has(ee.feature_j, ve.feature_j.a) && ee.feature_i == ve.feature_i;
  };
  return ee_ve(p, c) || ee_ve(c, p);
}

Vec3 rotate_shear(const Vec3& s0, const Vec3& n_old, const Vec3& n_new) {
  if (n_old.dot(n_new) < 1 - kEpsAdm) return Vec3::Zero();
  const Vec3 s = s0 - s0.dot(n_new) * n_new;
  const double l = s.norm(), l0 = s0.norm();
  return l > 0 ? Vec3(s * (l0 / l)) : Vec3::Zero();
}

void carry(ContactRecord& to, const ContactRecord& from, bool exact) {
  to.history = from.history;
  if (!exact) to.history.shear = rotate_shear(from.history.shear, from.geom.normal, to.geom.normal);
}

/// Indices of contacts by block pair (in increasing order): rules 2-4 only ever relate contacts
/// of the same pair, so they search one pair's contacts instead of all. Sorted (pair, index)
/// entries in the caller's storage: nothing allocated once its size is steady.
class PairIndex {
 public:
  struct Range {
    const std::pair<long long, int>* b;
    const std::pair<long long, int>* e;
    const std::pair<long long, int>* begin() const { return b; }
    const std::pair<long long, int>* end() const { return e; }
  };
  template <class Get>
  PairIndex(size_t n, Get geom, std::vector<std::pair<long long, int>>& storage) : entries_(storage) {
    entries_.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const ContactGeometry& g = geom(k);
      entries_[k] = {key(g.block_i, g.block_j), static_cast<int>(k)};
    }
    std::sort(entries_.begin(), entries_.end());
  }
  Range of(int bi, int bj) const {
    const long long k = key(bi, bj);
    const auto lo = std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(k, std::numeric_limits<int>::min()));
    const auto hi = std::upper_bound(lo, entries_.end(), std::make_pair(k, std::numeric_limits<int>::max()));
    const std::pair<long long, int>* base = entries_.data();
    return {base + (lo - entries_.begin()), base + (hi - entries_.begin())};
  }

 private:
  static long long key(int bi, int bj) { return (static_cast<long long>(bi) << 32) ^ static_cast<unsigned>(bj); }
  std::vector<std::pair<long long, int>>& entries_;
};

}  // namespace

std::vector<ContactRecord> match_records(const std::vector<ContactRecord>& previous,
                                         const std::vector<ContactGeometry>& current, double tol_open,
                                         const ContactDetector* detector) {
  MatchScratch scratch;
  std::vector<ContactRecord> out;
  match_records(previous, current, tol_open, detector, scratch, out);
  return out;
}

void match_records(const std::vector<ContactRecord>& previous, const std::vector<ContactGeometry>& current,
                   double tol_open, const ContactDetector* detector, MatchScratch& S,
                   std::vector<ContactRecord>& out) {
  out.resize(current.size());
  std::vector<char>& got = S.got;
  std::vector<char>& used = S.used;
  got.assign(current.size(), 0);
  used.assign(previous.size(), 0);
  for (size_t k = 0; k < current.size(); ++k) {
    out[k].geom = current[k];
    out[k].history = ContactHistory{};
  }
  // 1. Exact key match. Both lists come in the detector's order and mostly hold the same contacts,
  // so walk them side by side and hash only when they disagree (keys are unique within a step).
  std::vector<std::array<int, 8>>& prev_keys = S.prev_keys;
  prev_keys.resize(previous.size());
  for (size_t p = 0; p < previous.size(); ++p) prev_keys[p] = make_key(previous[p].geom, detector).packed();
  // The index: an open-addressing hash table of the previous records' indices (linear probing),
  // filled in index order without replacing, so a key finds its first record.
  std::vector<int>& table = S.table;
  size_t mask = 0;
  bool indexed = false;
  size_t next = 0;  // the previous record expected to match current[k]
  for (size_t k = 0; k < current.size(); ++k) {
    const Key key = make_key(current[k], detector);
    size_t p = previous.size();
    if (next < previous.size() && Key::unpack(prev_keys[next]) == key) {
      p = next;
    } else {
      if (!indexed) {
        size_t cap = 16;
        while (cap < 2 * previous.size()) cap *= 2;
        table.assign(cap, -1);
        mask = cap - 1;
        for (size_t q = 0; q < previous.size(); ++q) {
          size_t h = static_cast<size_t>(key_hash(prev_keys[q])) & mask;
          while (table[h] >= 0 && prev_keys[static_cast<size_t>(table[h])] != prev_keys[q]) h = (h + 1) & mask;
          if (table[h] < 0) table[h] = static_cast<int>(q);
        }
        indexed = true;
      }
      const std::array<int, 8> packed = key.packed();
      for (size_t h = static_cast<size_t>(key_hash(packed)) & mask; table[h] >= 0; h = (h + 1) & mask)
        if (prev_keys[static_cast<size_t>(table[h])] == packed) {
          p = static_cast<size_t>(table[h]);
          break;
        }
    }
    if (p == previous.size() || used[p]) continue;
    next = p + 1;
    used[p] = 1;
    got[k] = 1;
    carry(out[k], previous[p], true);
  }
  // A doubtful contact (contact.h) lives on only as the continuation of a record of its features.
  std::vector<char>& drop = S.drop;
  drop.assign(current.size(), 0);
  for (size_t k = 0; k < current.size(); ++k)
    if (current[k].doubtful && !got[k]) drop[k] = got[k] = 1;
  // 2./3. Same vertex on an adjacent feature; E-E <-> V-E. Nearest previous point first.
  std::optional<PairIndex> prev_by_pair;  // built only if some contact is still unmatched
  for (size_t k = 0; k < current.size(); ++k) {
    if (got[k]) continue;
    if (!prev_by_pair)
      prev_by_pair.emplace(previous.size(), [&](size_t p) -> const ContactGeometry& { return previous[p].geom; },
                           S.prev_pairs);
    size_t best = previous.size();
    double bd = std::numeric_limits<double>::infinity();
    for (const auto& entry : prev_by_pair->of(current[k].block_i, current[k].block_j)) {
      const size_t p = static_cast<size_t>(entry.second);
      if (used[p] || !related(previous[p].geom, current[k], detector)) continue;
      const double d = (previous[p].geom.point_i - current[k].point_i).norm();
      if (d < bd) {
        bd = d;
        best = p;
      }
    }
    if (best == previous.size()) continue;
    used[best] = 1;
    got[k] = 1;
    carry(out[k], previous[best], false);
  }
  // 5. New records. One found deeper than the band has its spring at rest at that depth.
  for (size_t k = 0; k < current.size(); ++k) {
    if (got[k]) {
      out[k].history.found_depth = std::min(out[k].history.found_depth, std::max(0.0, -current[k].d0));
      continue;
    }
    out[k].history.state = current[k].d0 < tol_open ? ContactState::Locked : ContactState::Open;
    out[k].history.found_depth = current[k].d0 < -tol_open ? -current[k].d0 : 0.0;
  }
  // 4. A lost record with shear history passes it to the nearest new point of the same pair and
  // normal, only if that point has none.
  std::vector<char>& gift = S.gift;
  gift.assign(current.size(), 0);
  std::optional<PairIndex> cur_by_pair;
  for (size_t p = 0; p < previous.size(); ++p) {
    if (used[p] || previous[p].history.shear.squaredNorm() == 0) continue;
    if (!cur_by_pair)
      cur_by_pair.emplace(current.size(), [&](size_t k) -> const ContactGeometry& { return current[k]; }, S.cur_pairs);
    const ContactGeometry& g = previous[p].geom;
    size_t best = current.size();
    double bd = std::numeric_limits<double>::infinity();
    for (const auto& entry : cur_by_pair->of(g.block_i, g.block_j)) {
      const size_t k = static_cast<size_t>(entry.second);
      if (gift[k] || drop[k]) continue;
      if (current[k].normal.dot(g.normal) < 1 - kEpsAdm) continue;
      if (out[k].history.shear.squaredNorm() > 0) continue;
      const double d = (current[k].point_i - g.point_i).norm();
      if (d < bd) {
        bd = d;
        best = k;
      }
    }
    if (best == current.size()) continue;
    gift[best] = 1;
    out[best].history.shear = rotate_shear(previous[p].history.shear, g.normal, current[best].normal);
  }
  if (std::find(drop.begin(), drop.end(), 1) != drop.end()) {
    size_t w = 0;
    for (size_t k = 0; k < out.size(); ++k)
      if (!drop[k]) out[w++] = std::move(out[k]);
    out.resize(w);
  }
  for (ContactRecord& r : out) r.geom.d0 += r.history.found_depth;
}

}  // namespace dda
