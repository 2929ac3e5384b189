// The plane cutter's first half: the prisms of the mass split by the planes into convex fragments
// (cut/prism_split.h).
#include "cut/prism_split.h"

#include <algorithm>
#include <cmath>

namespace dda::mass_cut {
namespace {

std::uint64_t plane_key(int family, long k) {
  return (static_cast<std::uint64_t>(family) << 40) | static_cast<std::uint64_t>(k + (1LL << 39));
}

double volume_of(const Piece& p, const std::vector<Vec3>& V) {
  const Vec3 o = V[static_cast<size_t>(p.ids[0])];
  double v = 0;
  for (int f = 0; f < p.faces(); ++f) {
    const int i0 = p.off[static_cast<size_t>(f)], i1 = p.off[static_cast<size_t>(f) + 1];
    const Vec3 a = V[static_cast<size_t>(p.ids[static_cast<size_t>(i0)])] - o;
    for (int i = i0 + 1; i + 1 < i1; ++i)
      v += a.dot((V[static_cast<size_t>(p.ids[static_cast<size_t>(i)])] - o)
                     .cross(V[static_cast<size_t>(p.ids[static_cast<size_t>(i) + 1])] - o));
  }
  return v / 6;
}

int label_of(const Piece& p, const std::vector<Vec3>& V, Labels& labels) {
  Vec3 c = Vec3::Zero();
  for (int id : p.ids) c += V[static_cast<size_t>(id)];
  return labels.at(c / static_cast<double>(p.ids.size()));
}

// Stores the piece as a fragment; faces whose bit is set in skip_mask (by face index) are left out.
int emit_fragment(const Piece& p, int label, const std::vector<Vec3>& V, Fragments& out, int skip_mask = 0) {
  const int frag = out.count();
  out.label.push_back(label);
  out.volume.push_back(volume_of(p, V));
  for (int f = 0; f < p.faces(); ++f) {
    if (f < 31 && (skip_mask >> f) & 1) continue;
    for (int i = p.off[static_cast<size_t>(f)]; i < p.off[static_cast<size_t>(f) + 1]; ++i) out.ids.push_back(p.ids[static_cast<size_t>(i)]);
    out.off.push_back(static_cast<int>(out.ids.size()));
    out.tag.push_back(p.tag[static_cast<size_t>(f)]);
    out.frag.push_back(frag);
  }
  return frag;
}

struct CutKeyHash {
  template <class K>
  size_t operator()(const K& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.a)) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.b)) + 0x632BE59BD9B4E019ULL + (h << 6) + (h >> 2);
    h ^= k.plane * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

}  // namespace

// ---- Prisms -------------------------------------------------------------------------------------

void Prisms::triangle_vertices(int t, int vv[3]) const {
  const int cell = t / 2, k = t % 2;
  const int c = cell / g_.nrows, r = cell % g_.nrows;
  const int v00 = g_.vertex_id(c, r), v10 = g_.vertex_id(c + 1, r), v11 = g_.vertex_id(c + 1, r + 1),
            v01 = g_.vertex_id(c, r + 1);
  if (k == 0) { vv[0] = v00; vv[1] = v10; vv[2] = v11; }
  else { vv[0] = v00; vv[1] = v11; vv[2] = v01; }
}

// k = 0: south (y-line r), east (x-line c+1), diagonal; k = 1: diagonal, north (y-line r+1), west (x-line c).
std::int64_t Prisms::side_tag(int t, int i) const {
  const int cell = t / 2, k = t % 2;
  const int c = cell / g_.nrows, r = cell % g_.nrows;
  if (k == 0) return i == 0 ? make_tag(kYLine, r) : i == 1 ? make_tag(kXLine, c + 1) : make_tag(kDiag, cell);
  return i == 0 ? make_tag(kDiag, cell) : i == 1 ? make_tag(kYLine, r + 1) : make_tag(kXLine, c);
}

void Prisms::build(int t, Piece& p) const {
  p.clear();
  int vv[3];
  triangle_vertices(t, vv);
  const int b[3] = {bot_id(vv[0]), bot_id(vv[1]), bot_id(vv[2])};
  const int u[3] = {top_id(vv[0]), top_id(vv[1]), top_id(vv[2])};
  const int bottom[3] = {b[0], b[2], b[1]};
  p.add(bottom, 3, make_tag(kBottom, t));
  p.add(u, 3, make_tag(kTop, t));
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const int q[4] = {b[i], b[j], u[j], u[i]};
    p.add(q, 4, side_tag(t, i));
  }
}

int Prisms::neighbour(int t, int i) const {
  const int cell = t / 2, k = t % 2;
  const int c = cell / g_.nrows, r = cell % g_.nrows;
  int nc = c, nr = r, nk;
  if (k == 0) {
    if (i == 0) { nr = r - 1; nk = 1; }
    else if (i == 1) { nc = c + 1; nk = 1; }
    else return 2 * cell + 1;
  } else {
    if (i == 0) return 2 * cell;
    if (i == 1) { nr = r + 1; nk = 0; }
    else { nc = c - 1; nk = 0; }
  }
  if (!dda::mass_cut::in_mass(g_, s_, nc, nr)) return -1;
  return 2 * (nc * g_.nrows + nr) + nk;
}

// ---- Splitting ----------------------------------------------------------------------------------

void PieceSplitter::CutVertexMap::reserve(size_t n) {
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  if (cap > slots_.size()) rehash(cap);
}

int* PieceSplitter::CutVertexMap::find_or_slot(const CutKey& k) {
  if (2 * (size_ + 1) > slots_.size()) rehash(std::max<size_t>(16, 2 * slots_.size()));
  size_t i = CutKeyHash{}(k) & (slots_.size() - 1);
  while (slots_[i].value >= 0) {
    if (slots_[i].key == k) return &slots_[i].value;
    i = (i + 1) & (slots_.size() - 1);
  }
  slots_[i].key = k;
  ++size_;
  return &slots_[i].value;  // value -1: new
}

void PieceSplitter::CutVertexMap::rehash(size_t cap) {
  std::vector<Slot> old;
  old.swap(slots_);
  slots_.assign(cap, Slot{});
  size_ = 0;
  for (const Slot& s : old)
    if (s.value >= 0) *find_or_slot(s.key) = s.value;
}

void PieceSplitter::crossing_range(const Piece& p, int family, long& k0, long& k1) const {
  const PlaneFamily& f = planes_.families[static_cast<size_t>(family)];
  double lo = 1e300, hi = -1e300;
  for (int id : p.ids) {
    const double v = f.n.dot(pool_.V[static_cast<size_t>(id)]);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  k0 = static_cast<long>(std::floor((lo - f.d0) / f.spacing)) - 1;  // +-1: planes may have moved a little
  k1 = static_cast<long>(std::ceil((hi - f.d0) / f.spacing)) + 1;
}

int PieceSplitter::cut_vertex(int a, int b, std::uint64_t pk, const Vec3& n, double d) {
  if (a > b) std::swap(a, b);
  int* slot = cut_vertices_.find_or_slot(CutKey{a, b, pk});
  if (*slot >= 0) return *slot;
  std::vector<Vec3>& V = pool_.V;
  const Vec3 A = V[static_cast<size_t>(a)], B = V[static_cast<size_t>(b)];
  const double sa = n.dot(A) - d, sb = n.dot(B) - d;
  const double t = sa / (sa - sb);
  V.push_back(A + t * (B - A));
  *slot = static_cast<int>(V.size()) - 1;
  return *slot;
}

bool PieceSplitter::split(const Piece& in, int family, long k, Piece& neg, Piece& pos) {
  const Vec3 n = planes_.families[static_cast<size_t>(family)].n;
  const double d = planes_.value(family, k);
  if (!crosses(in, n, d)) return false;
  const std::uint64_t pk = plane_key(family, k);
  const std::int64_t ptag = make_tag(kPlane, static_cast<std::int64_t>(pk));
  neg.clear();
  pos.clear();
  cap_edges_.clear();
  for (int f = 0; f < in.faces(); ++f) {
    const int* loop = in.ids.data() + in.off[static_cast<size_t>(f)];
    const int m = in.off[static_cast<size_t>(f) + 1] - in.off[static_cast<size_t>(f)];
    pn_.clear();
    pp_.clear();
    bool has_neg = false, has_pos = false;
    for (int i = 0; i < m; ++i) {
      const int a = loop[i], b = loop[(i + 1) % m];
      const int sa = side(a, n, d), sb = side(b, n, d);
      has_neg |= sa < 0;
      has_pos |= sa > 0;
      if (sa <= 0) pn_.push_back(a);
      if (sa >= 0) pp_.push_back(a);
      if (sa * sb < 0) {
        const int c = cut_vertex(a, b, pk, n, d);
        pn_.push_back(c);
        pp_.push_back(c);
      }
    }
    const std::int64_t t = in.tag[static_cast<size_t>(f)];
    if (!has_neg && !has_pos) {  // the face lies in the plane: it bounds the side it faces away from
      Vec3 nf = Vec3::Zero();
      for (int i = 0; i < m; ++i)
        nf += pool_.V[static_cast<size_t>(loop[i])].cross(pool_.V[static_cast<size_t>(loop[(i + 1) % m])]);
      (nf.dot(n) > 0 ? neg : pos).add(loop, m, t);
      continue;
    }
    if (has_neg) {
      const int before = neg.faces();
      neg.add(pn_.data(), static_cast<int>(pn_.size()), t);
      if (neg.faces() > before) {  // on-plane edges of the new loop are on the cap
        const int* q = neg.ids.data() + neg.off[static_cast<size_t>(before)];
        const int qn = neg.off[static_cast<size_t>(before) + 1] - neg.off[static_cast<size_t>(before)];
        for (int i = 0; i < qn; ++i) {
          const int a = q[i], b = q[(i + 1) % qn];
          if (side(a, n, d) == 0 && side(b, n, d) == 0) cap_edges_.emplace_back(a, b);
        }
      }
    }
    if (has_pos) pos.add(pp_.data(), static_cast<int>(pp_.size()), t);
  }
  if (!chain_cap(neg, n, d)) return false;
  neg.add(cap_.data(), static_cast<int>(cap_.size()), ptag);
  std::reverse(cap_.begin(), cap_.end());
  pos.add(cap_.data(), static_cast<int>(cap_.size()), ptag);
  return neg.faces() >= 4 && pos.faces() >= 4;
}

// The cap of the lower part: its on-plane edges (cap_edges_) reversed, chained into one loop
// (outward +n); else every on-plane vertex of it, sorted by angle about +n (the cap of a convex
// piece is convex). False when fewer than 3 such vertices remain.
bool PieceSplitter::chain_cap(const Piece& neg, const Vec3& n, double d) {
  const std::vector<Vec3>& V = pool_.V;
  std::sort(cap_edges_.begin(), cap_edges_.end());
  tmp_.clear();  // indices of edges to keep (no reverse present)
  for (size_t i = 0; i < cap_edges_.size(); ++i) {
    const auto rev = std::make_pair(cap_edges_[i].second, cap_edges_[i].first);
    if (!std::binary_search(cap_edges_.begin(), cap_edges_.end(), rev)) tmp_.push_back(static_cast<int>(i));
  }
  cap_.clear();
  bool chained = tmp_.size() >= 3;
  if (chained) {
    // next[v] = u for the reversed edge (u -> v): the cap goes v -> u.
    std::vector<std::pair<int, int>>& nxt = nxt_;
    nxt.clear();
    for (int i : tmp_) nxt.emplace_back(cap_edges_[static_cast<size_t>(i)].second, cap_edges_[static_cast<size_t>(i)].first);
    std::sort(nxt.begin(), nxt.end());
    for (size_t i = 1; i < nxt.size() && chained; ++i)
      if (nxt[i].first == nxt[i - 1].first) chained = false;  // two ways on: not a simple loop
    if (chained) {
      const int start = nxt[0].first;
      int v = start;
      for (size_t step = 0; step <= nxt.size(); ++step) {
        cap_.push_back(v);
        auto it = std::lower_bound(nxt.begin(), nxt.end(), std::make_pair(v, -1));
        if (it == nxt.end() || it->first != v) { chained = false; break; }
        v = it->second;
        if (v == start) break;
      }
      if (v != start || cap_.size() != nxt.size()) chained = false;
    }
  }
  if (chained) return true;
  cap_.clear();
  for (int f = 0; f < neg.faces(); ++f)
    for (int i = neg.off[static_cast<size_t>(f)]; i < neg.off[static_cast<size_t>(f) + 1]; ++i)
      if (side(neg.ids[static_cast<size_t>(i)], n, d) == 0) cap_.push_back(neg.ids[static_cast<size_t>(i)]);
  std::sort(cap_.begin(), cap_.end());
  cap_.erase(std::unique(cap_.begin(), cap_.end()), cap_.end());
  if (cap_.size() < 3) return false;
  Vec3 c = Vec3::Zero();
  for (int id : cap_) c += V[static_cast<size_t>(id)];
  c /= static_cast<double>(cap_.size());
  const Vec3 e1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  const Vec3 e2 = n.cross(e1);
  std::sort(cap_.begin(), cap_.end(), [&](int a, int b) {
    const Vec3 pa = V[static_cast<size_t>(a)] - c, pb = V[static_cast<size_t>(b)] - c;
    return std::atan2(pa.dot(e2), pa.dot(e1)) < std::atan2(pb.dot(e2), pb.dot(e1));
  });
  return true;
}

// ---- The passes ---------------------------------------------------------------------------------

PrismClasses classify_prisms(const Prisms& prisms, const Planes& planes, const VertexPool& pool, Labels& labels) {
  const int ntri = prisms.count();
  const std::vector<Vec3>& V = pool.V;
  PrismClasses pc;
  pc.label.assign(static_cast<size_t>(ntri), -2);
  pc.frag.assign(static_cast<size_t>(ntri), -1);
  for (int t = 0; t < ntri; ++t) {
    if (!prisms.in_mass(t)) continue;
    int vv[3];
    prisms.triangle_vertices(t, vv);
    if (prisms.zero_thickness(vv[0]) && prisms.zero_thickness(vv[1]) && prisms.zero_thickness(vv[2])) continue;
    ++pc.prisms;
    const Vec3* P[6];
    for (int i = 0; i < 3; ++i) {
      P[i] = &V[static_cast<size_t>(prisms.top_id(vv[i]))];
      P[3 + i] = &V[static_cast<size_t>(prisms.bot_id(vv[i]))];
    }
    bool cut = false;
    for (size_t f = 0; f < planes.families.size() && !cut; ++f) {
      const PlaneFamily& pf = planes.families[f];
      double pr[6], lo = 1e300, hi = -1e300;
      for (int i = 0; i < 6; ++i) {
        pr[i] = pf.n.dot(*P[i]);
        lo = std::min(lo, pr[i]);
        hi = std::max(hi, pr[i]);
      }
      const long k0 = static_cast<long>(std::floor((lo - pf.d0) / pf.spacing)) - 1;
      const long k1 = static_cast<long>(std::ceil((hi - pf.d0) / pf.spacing)) + 1;
      for (long k = k0; k <= k1 && !cut; ++k) {
        const double d = planes.value(static_cast<int>(f), k);
        cut = lo - d < -pool.eps && hi - d > pool.eps;  // the same test as side() on each vertex
      }
    }
    if (cut) {
      pc.label[static_cast<size_t>(t)] = -1;
      ++pc.prisms_cut;
    } else {
      Vec3 c = Vec3::Zero();
      for (int i = 0; i < 6; ++i) c += *P[i];
      pc.label[static_cast<size_t>(t)] = labels.at(c / 6.0);
    }
  }
  // Fragment ids of the uncut prisms come first, so that neighbours can be joined as they are met.
  for (int t = 0; t < ntri; ++t)
    if (pc.label[static_cast<size_t>(t)] >= 0) pc.frag[static_cast<size_t>(t)] = pc.uncut++;
  return pc;
}

std::vector<std::pair<int, int>> emit_uncut_prisms(const Prisms& prisms, const PrismClasses& classes,
                                                   const VertexPool& pool, Fragments& out) {
  std::vector<std::pair<int, int>> joins;
  Piece prism;
  for (int t = 0; t < prisms.count(); ++t) {
    const int L = classes.label[static_cast<size_t>(t)];
    if (L < 0) continue;
    prisms.build(t, prism);
    int mask = 0;
    for (int i = 0; i < 3; ++i) {
      const int u = prisms.neighbour(t, i);
      if (u < 0 || classes.label[static_cast<size_t>(u)] != L) continue;
      int vv[3];
      prisms.triangle_vertices(t, vv);
      const int a = vv[i], b = vv[(i + 1) % 3];
      if (prisms.zero_thickness(a) && prisms.zero_thickness(b)) continue;  // they only touch along an edge
      // The side's face index (a side with both ends at zero thickness is dropped, shifting the rest).
      const std::int64_t want = prisms.side_tag(t, i);
      for (int f = 0; f < prism.faces(); ++f)
        if (prism.tag[static_cast<size_t>(f)] == want) mask |= 1 << f;
      if (u > t) joins.emplace_back(classes.frag[static_cast<size_t>(t)], classes.frag[static_cast<size_t>(u)]);
    }
    emit_fragment(prism, L, pool.V, out, mask);
  }
  return joins;
}

void split_cut_prisms(const Prisms& prisms, const PrismClasses& classes, const Planes& planes, PieceSplitter& splitter,
                      Labels& labels, Fragments& out) {
  const std::vector<Vec3>& V = splitter.vertices();  // grows with the cuts
  // Pieces live in a pool whose vectors keep their capacity: no allocation per split.
  std::vector<Piece> store;
  std::vector<int> free_slots, pieces, next_pieces;
  auto take = [&]() {
    if (free_slots.empty()) {
      store.emplace_back();
      return static_cast<int>(store.size()) - 1;
    }
    const int i = free_slots.back();
    free_slots.pop_back();
    return i;
  };
  for (int t = 0; t < prisms.count(); ++t) {
    if (classes.label[static_cast<size_t>(t)] != -1) continue;
    pieces.assign(1, take());
    prisms.build(t, store[static_cast<size_t>(pieces[0])]);
    for (size_t f = 0; f < planes.families.size(); ++f) {
      long k0 = 1L << 40, k1 = -(1L << 40);
      for (int pi : pieces) {
        long a, b;
        splitter.crossing_range(store[static_cast<size_t>(pi)], static_cast<int>(f), a, b);
        k0 = std::min(k0, a);
        k1 = std::max(k1, b);
      }
      for (long k = k0; k <= k1; ++k) {
        next_pieces.clear();
        for (int pi : pieces) {
          const int a = take(), b = take();
          if (splitter.split(store[static_cast<size_t>(pi)], static_cast<int>(f), k, store[static_cast<size_t>(a)],
                             store[static_cast<size_t>(b)])) {
            next_pieces.push_back(a);
            next_pieces.push_back(b);
            free_slots.push_back(pi);
          } else {
            next_pieces.push_back(pi);
            free_slots.push_back(a);
            free_slots.push_back(b);
          }
        }
        pieces.swap(next_pieces);
      }
    }
    for (int pi : pieces) {
      const Piece& p = store[static_cast<size_t>(pi)];
      emit_fragment(p, label_of(p, V, labels), V, out);
      free_slots.push_back(pi);
    }
  }
}

}  // namespace dda::mass_cut
