#include "cut/mass_cutter.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "cut/block_check.h"
#include "util/error.h"

namespace dda {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Face tags: what surface a face lies on. Faces with the same tag are coplanar by construction.
enum TagKind : std::int64_t { kTop = 0, kBottom = 1, kXLine = 2, kYLine = 3, kDiag = 4, kPlane = 5 };
constexpr int kTagShift = 56;
std::int64_t make_tag(std::int64_t kind, std::int64_t idx) { return (kind << kTagShift) | idx; }
int tag_kind(std::int64_t t) { return static_cast<int>(t >> kTagShift); }
std::uint64_t plane_key(int family, long k) {
  return (static_cast<std::uint64_t>(family) << 40) | static_cast<std::uint64_t>(k + (1LL << 39));
}

struct UnionFind {
  std::vector<int> p;
  UnionFind() = default;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int add() { p.push_back(static_cast<int>(p.size())); return p.back(); }
  int find(int x) {
    while (p[static_cast<size_t>(x)] != x) {
      p[static_cast<size_t>(x)] = p[static_cast<size_t>(p[static_cast<size_t>(x)])];
      x = p[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    p[static_cast<size_t>(a)] = b;  // the smaller index is the root: deterministic
  }
};

struct CutKey {
  int a, b;
  std::uint64_t plane;
  bool operator==(const CutKey& o) const { return a == o.a && b == o.b && plane == o.plane; }
};
struct CutKeyHash {
  size_t operator()(const CutKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.a)) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.b)) + 0x632BE59BD9B4E019ULL + (h << 6) + (h >> 2);
    h ^= k.plane * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

// Open-addressing hash map CutKey -> vertex id (no allocation per entry).
class CutVertexMap {
 public:
  void reserve(size_t n) {
    size_t cap = 16;
    while (cap < 2 * n) cap <<= 1;
    if (cap > slots_.size()) rehash(cap);
  }
  // The id stored for k, or -1 after reserving a slot that `set` must fill.
  int* find_or_slot(const CutKey& k) {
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

 private:
  struct Slot {
    CutKey key{0, 0, 0};
    int value = -1;
  };
  void rehash(size_t cap) {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(cap, Slot{});
    size_ = 0;
    for (const Slot& s : old)
      if (s.value >= 0) *find_or_slot(s.key) = s.value;
  }
  std::vector<Slot> slots_;
  size_t size_ = 0;
};

struct LabelKey {
  std::uint64_t a, b;
  bool operator==(const LabelKey& o) const { return a == o.a && b == o.b; }
};
struct LabelKeyHash {
  size_t operator()(const LabelKey& k) const {
    std::uint64_t h = k.a * 0x9E3779B97F4A7C15ULL ^ (k.b + 0x632BE59BD9B4E019ULL + (k.a << 6) + (k.a >> 2));
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

// A convex piece while it is being split: face loops of global vertex ids, with tags.
struct Piece {
  std::vector<int> ids, off{0};
  std::vector<std::int64_t> tag;
  void clear() {
    ids.clear();
    off.assign(1, 0);
    tag.clear();
  }
  int faces() const { return static_cast<int>(tag.size()); }
  // Adds a loop, dropping repeated (welded) consecutive vertices; ignored if fewer than 3 remain.
  void add(const int* v, int n, std::int64_t t) {
    const size_t start = ids.size();
    for (int i = 0; i < n; ++i)
      if (ids.size() == start || ids.back() != v[i]) ids.push_back(v[i]);
    while (ids.size() > start + 1 && ids.back() == ids[start]) ids.pop_back();
    if (ids.size() - start < 3) {
      ids.resize(start);
      return;
    }
    off.push_back(static_cast<int>(ids.size()));
    tag.push_back(t);
  }
};

// A block whose pieces meet along an edge only, besides meeting face to face elsewhere (the mass
// pinched to nothing along an edge of zero thickness, or a source whose cells touch corner to
// corner), has edges of 4 (or 6, ...) faces. Around such an edge the faces are paired into the
// sheets that bound one wedge of rock each; then either an end vertex of the edge gets one copy per
// sheet (when the sheets' faces around it do not meet elsewhere: cells touching corner to corner),
// or each further sheet gets its own vertex at the edge's midpoint (the rock continues around the
// ends: a slip surface touching the ground along the edge). No geometry changes and every edge
// belongs to two faces. Returns the vertices added.
int split_pinched_edges(Polyhedron& P) {
  struct Use { int u, w, f, k; };  // directed edge u -> w of face f at position k
  std::vector<Use> uses;
  std::vector<int> first_use(P.faces.size() + 1, 0);
  for (int f = 0; f < static_cast<int>(P.faces.size()); ++f) {
    const auto& l = P.faces[static_cast<size_t>(f)];
    for (int k = 0; k < static_cast<int>(l.size()); ++k) uses.push_back({l[static_cast<size_t>(k)], l[(static_cast<size_t>(k) + 1) % l.size()], f, k});
    first_use[static_cast<size_t>(f) + 1] = static_cast<int>(uses.size());
  }
  auto key = [](const Use& e) {
    return (static_cast<std::uint64_t>(std::min(e.u, e.w)) << 32) | static_cast<std::uint32_t>(std::max(e.u, e.w));
  };
  std::vector<size_t> order(uses.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return key(uses[x]) < key(uses[y]); });
  struct Pinch { int a, b; std::vector<std::pair<int, int>> sheets; };  // sheet: the two uses bounding one wedge
  std::vector<Pinch> pinches;
  for (size_t i = 0; i < order.size();) {
    size_t j = i + 1;
    while (j < order.size() && key(uses[order[j]]) == key(uses[order[i]])) ++j;
    if (j - i > 2) {
      const Use& e0 = uses[order[i]];
      Pinch pc{std::min(e0.u, e0.w), std::max(e0.u, e0.w), {}};
      const Vec3 e = (P.vertices[static_cast<size_t>(pc.b)] - P.vertices[static_cast<size_t>(pc.a)]).normalized();
      const Vec3 r = (std::abs(e.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(e).normalized();
      struct Around { double angle; int sign; int use; };
      std::vector<Around> around;
      for (size_t q = i; q < j; ++q) {
        const Use& x = uses[order[q]];
        const Vec3 n = face_normal(P, x.f);
        const Vec3 d = n.cross(x.u == pc.a ? e : Vec3(-e));  // from the edge into the face
        around.push_back({std::atan2(e.cross(r).dot(d), r.dot(d)), n.dot(e.cross(d)) > 0 ? 1 : -1, static_cast<int>(order[q])});
      }
      std::sort(around.begin(), around.end(), [](const Around& p, const Around& q) { return p.angle < q.angle; });
      // The rock lies on the side of increasing angle of a face whose normal points the other way.
      const size_t m = around.size();
      for (size_t q = 0; q < m; ++q)
        if (around[q].sign < 0) {
          if (around[(q + 1) % m].sign < 0) return 0;  // not a fan of sheets: left to the validity check
          pc.sheets.emplace_back(around[q].use, around[(q + 1) % m].use);
        }
      if (pc.sheets.size() * 2 != m) return 0;
      pinches.push_back(std::move(pc));
    }
    i = j;
  }
  if (pinches.empty()) return 0;
  // Face corners (corner id = use index: the corner at the use's start) joined through the edges
  // their faces share: manifold edges, and the two faces of each sheet.
  UnionFind uf(uses.size());
  auto corner_at = [&](const Use& x, int v) {
    const int n = static_cast<int>(P.faces[static_cast<size_t>(x.f)].size());
    return first_use[static_cast<size_t>(x.f)] + (v == x.u ? x.k : (x.k + 1) % n);
  };
  auto join = [&](const Use& x, const Use& y) {
    uf.unite(corner_at(x, x.u), corner_at(y, x.u));
    uf.unite(corner_at(x, x.w), corner_at(y, x.w));
  };
  for (size_t i = 0; i < order.size();) {
    size_t j = i + 1;
    while (j < order.size() && key(uses[order[j]]) == key(uses[order[i]])) ++j;
    if (j - i == 2) join(uses[order[i]], uses[order[i + 1]]);
    i = j;
  }
  for (const Pinch& pc : pinches)
    for (const auto& sh : pc.sheets) join(uses[static_cast<size_t>(sh.first)], uses[static_cast<size_t>(sh.second)]);
  // Vertex copies where the sheets' corners fall in distinct classes at an end of the edge;
  // midpoints where they do not at either end.
  std::vector<char> split_vertex(P.vertices.size(), 0);
  std::vector<const Pinch*> midpoint;
  for (const Pinch& pc : pinches) {
    bool separated = false;
    for (int v : {pc.a, pc.b}) {
      std::vector<int> cls;
      for (const auto& sh : pc.sheets) cls.push_back(uf.find(corner_at(uses[static_cast<size_t>(sh.first)], v)));
      std::sort(cls.begin(), cls.end());
      if (std::adjacent_find(cls.begin(), cls.end()) == cls.end()) {
        split_vertex[static_cast<size_t>(v)] = 1;
        separated = true;
        break;
      }
    }
    if (!separated) midpoint.push_back(&pc);
  }
  int added = 0;
  std::vector<int> class_vertex(uses.size(), -1);
  std::vector<char> kept(P.vertices.size(), 0);
  for (int f = 0; f < static_cast<int>(P.faces.size()); ++f) {
    auto& l = P.faces[static_cast<size_t>(f)];
    for (int k = 0; k < static_cast<int>(l.size()); ++k) {
      const int v = l[static_cast<size_t>(k)];
      if (!split_vertex[static_cast<size_t>(v)]) continue;
      const int c = uf.find(first_use[static_cast<size_t>(f)] + k);
      if (class_vertex[static_cast<size_t>(c)] < 0) {
        if (!kept[static_cast<size_t>(v)]) {
          kept[static_cast<size_t>(v)] = 1;
          class_vertex[static_cast<size_t>(c)] = v;
        } else {
          P.vertices.push_back(P.vertices[static_cast<size_t>(v)]);
          class_vertex[static_cast<size_t>(c)] = static_cast<int>(P.vertices.size()) - 1;
          ++added;
        }
      }
      l[static_cast<size_t>(k)] = class_vertex[static_cast<size_t>(c)];
    }
  }
  // Midpoints: insert after position k of each face of every sheet but the first (positions from
  // the highest down, so that earlier insertions do not shift later ones).
  std::vector<std::pair<int, int>> inserts;  // (face, k), vertex id in ins_vertex
  std::vector<int> ins_vertex;
  for (const Pinch* pc : midpoint) {
    const Vec3 mid = 0.5 * (P.vertices[static_cast<size_t>(pc->a)] + P.vertices[static_cast<size_t>(pc->b)]);
    for (size_t s2 = 1; s2 < pc->sheets.size(); ++s2) {
      P.vertices.push_back(mid);
      ++added;
      for (int ui : {pc->sheets[s2].first, pc->sheets[s2].second}) {
        inserts.emplace_back(uses[static_cast<size_t>(ui)].f, uses[static_cast<size_t>(ui)].k);
        ins_vertex.push_back(static_cast<int>(P.vertices.size()) - 1);
      }
    }
  }
  std::vector<size_t> io(inserts.size());
  std::iota(io.begin(), io.end(), 0);
  std::sort(io.begin(), io.end(), [&](size_t x, size_t y) { return inserts[x] > inserts[y]; });
  for (size_t i : io) {
    auto& l = P.faces[static_cast<size_t>(inserts[i].first)];
    l.insert(l.begin() + inserts[i].second + 1, ins_vertex[i]);
  }
  return added;
}

// Faces are fanned from their first vertex (mass properties, find_defect's triangles). A face
// that keeps vertices on a straight edge (corners of a neighbour) would get a fan triangle of zero
// area, whose normal is noise, if it started next to them: start it at a corner whose neighbours
// are corners too, if there is one (the sharpest such).
void start_at_corner(const std::vector<Vec3>& V, std::vector<int>& loop, std::vector<double>& sine) {
  const size_t m = loop.size();
  if (m <= 3) return;
  sine.resize(m);
  for (size_t i = 0; i < m; ++i) {
    const Vec3 a = V[static_cast<size_t>(loop[i])] - V[static_cast<size_t>(loop[(i + m - 1) % m])];
    const Vec3 b = V[static_cast<size_t>(loop[(i + 1) % m])] - V[static_cast<size_t>(loop[i])];
    const double d = a.norm() * b.norm();
    sine[i] = d > 0 ? a.cross(b).norm() / d : 0;
  }
  size_t best = 0;
  double best_score = -1;
  for (size_t i = 0; i < m; ++i) {
    const double score = std::min({sine[(i + m - 1) % m], sine[i], sine[(i + 1) % m]});
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  if (best_score < 1e-8) {  // no corner with corner neighbours: the sharpest corner
    for (size_t i = 0; i < m; ++i)
      if (sine[i] > sine[best]) best = i;
  }
  std::rotate(loop.begin(), loop.begin() + static_cast<long>(best), loop.end());
}

class Cutter {
 public:
  Cutter(const ObtGrid& g, const MassSurfaces& s, const MassCutOptions& o) : g_(g), s_(s), o_(o) {}
  MassCutResult run();

 private:
  const ObtGrid& g_;
  const MassSurfaces& s_;
  const MassCutOptions& o_;
  double eps_ = 0;  // distance within which a vertex lies on a plane
  std::vector<Vec3> V_;
  CutVertexMap cut_vertices_;
  // Label dimensions: one per plane family, two for the column grid.
  std::vector<long> kmin_;
  // Emitted faces.
  std::vector<int> fids_, foff_{0}, ffrag_;
  std::vector<std::int64_t> ftag_;
  // Fragments (convex pieces).
  std::vector<int> frag_label_;
  std::vector<double> frag_vol_;
  std::unordered_map<LabelKey, int, LabelKeyHash> labels_;
  // Split scratch.
  std::vector<int> pn_, pp_, cap_, tmp_;
  std::vector<std::pair<int, int>> cap_edges_, nxt_;

  bool in_cell(int c, int r) const {
    return c >= 0 && r >= 0 && c < g_.ncols && r < g_.nrows && s_.cell_in[static_cast<size_t>(c) * g_.nrows + r];
  }
  int top_id(int v) const { return 2 * v; }
  int bot_id(int v) const { return s_.bottom[static_cast<size_t>(v)] == s_.top[static_cast<size_t>(v)] ? 2 * v : 2 * v + 1; }
  bool zero_thickness(int v) const { return s_.bottom[static_cast<size_t>(v)] == s_.top[static_cast<size_t>(v)]; }
  void triangle_vertices(int t, int vv[3]) const;
  void build_prism(int t, Piece& p) const;
  // Tag of side i (edge i -> i+1) of triangle t: k = 0: south (y-line r), east (x-line c+1),
  // diagonal; k = 1: diagonal, north (y-line r+1), west (x-line c).
  std::int64_t side_tag(int t, int i) const {
    const int cell = t / 2, k = t % 2;
    const int c = cell / g_.nrows, r = cell % g_.nrows;
    if (k == 0) return i == 0 ? make_tag(kYLine, r) : i == 1 ? make_tag(kXLine, c + 1) : make_tag(kDiag, cell);
    return i == 0 ? make_tag(kDiag, cell) : i == 1 ? make_tag(kYLine, r + 1) : make_tag(kXLine, c);
  }
  // Plane k of a family: n . x = d0 + k spacing, moved where it passed too near an OBT vertex.
  std::vector<std::vector<double>> dvals_;
  double plane_value(int family, long k) const {
    const PlaneFamily& f = o_.families[static_cast<size_t>(family)];
    const auto& dv = dvals_[static_cast<size_t>(family)];
    const long i = k - kmin_[static_cast<size_t>(family)];
    if (i >= 0 && i < static_cast<long>(dv.size())) return dv[static_cast<size_t>(i)];
    return f.d0 + static_cast<double>(k) * f.spacing;
  }
  void place_planes(MassCutResult& res);
  double dist(int id, const Vec3& n, double d) const { return n.dot(V_[static_cast<size_t>(id)]) - d; }
  int side(int id, const Vec3& n, double d) const {
    const double s = dist(id, n, d);
    return s > eps_ ? 1 : (s < -eps_ ? -1 : 0);
  }
  // Planes of a family strictly crossing the piece: k in [k0, k1] candidates.
  void crossing_range(const Piece& p, int family, long& k0, long& k1) const;
  bool crosses(const Piece& p, const Vec3& n, double d) const;
  int cut_vertex(int a, int b, std::uint64_t pk, const Vec3& n, double d);
  bool split(const Piece& in, int family, long k, Piece& neg, Piece& pos);
  int label_of(const Piece& p);
  int label_at(const Vec3& c);
  double volume_of(const Piece& p) const;
  int emit_fragment(const Piece& p, int label, int skip_mask = 0);
};

void Cutter::triangle_vertices(int t, int vv[3]) const {
  const int cell = t / 2, k = t % 2;
  const int c = cell / g_.nrows, r = cell % g_.nrows;
  const int v00 = g_.vertex_id(c, r), v10 = g_.vertex_id(c + 1, r), v11 = g_.vertex_id(c + 1, r + 1),
            v01 = g_.vertex_id(c, r + 1);
  if (k == 0) { vv[0] = v00; vv[1] = v10; vv[2] = v11; }
  else { vv[0] = v00; vv[1] = v11; vv[2] = v01; }
}

// The prism over triangle t: bottom, top, then the three sides (edge i -> i+1 of the triangle).
void Cutter::build_prism(int t, Piece& p) const {
  p.clear();
  int vv[3];
  triangle_vertices(t, vv);
  const int b[3] = {bot_id(vv[0]), bot_id(vv[1]), bot_id(vv[2])};
  const int u[3] = {top_id(vv[0]), top_id(vv[1]), top_id(vv[2])};
  const int bottom[3] = {b[0], b[2], b[1]};
  p.add(bottom, 3, make_tag(kBottom, t));
  p.add(u, 3, make_tag(kTop, t));
  // Side tags: k = 0: south (y-line r), east (x-line c+1), diagonal; k = 1: diagonal, north, west.
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const int q[4] = {b[i], b[j], u[j], u[i]};
    p.add(q, 4, side_tag(t, i));
  }
}

void Cutter::crossing_range(const Piece& p, int family, long& k0, long& k1) const {
  const PlaneFamily& f = o_.families[static_cast<size_t>(family)];
  double lo = 1e300, hi = -1e300;
  for (int id : p.ids) {
    const double v = f.n.dot(V_[static_cast<size_t>(id)]);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  k0 = static_cast<long>(std::floor((lo - f.d0) / f.spacing)) - 1;  // +-1: planes may have moved a little
  k1 = static_cast<long>(std::ceil((hi - f.d0) / f.spacing)) + 1;
}

bool Cutter::crosses(const Piece& p, const Vec3& n, double d) const {
  bool neg = false, pos = false;
  for (int id : p.ids) {
    const int s = side(id, n, d);
    neg |= s < 0;
    pos |= s > 0;
    if (neg && pos) return true;
  }
  return false;
}

int Cutter::cut_vertex(int a, int b, std::uint64_t pk, const Vec3& n, double d) {
  if (a > b) std::swap(a, b);
  int* slot = cut_vertices_.find_or_slot(CutKey{a, b, pk});
  if (*slot >= 0) return *slot;
  const Vec3 A = V_[static_cast<size_t>(a)], B = V_[static_cast<size_t>(b)];
  const double sa = n.dot(A) - d, sb = n.dot(B) - d;
  const double t = sa / (sa - sb);
  V_.push_back(A + t * (B - A));
  *slot = static_cast<int>(V_.size()) - 1;
  return *slot;
}

// Splits a convex piece by plane k of a family into the part below (n . x < d) and above.
// Returns false (and leaves neg/pos unspecified) when the plane does not cut it.
bool Cutter::split(const Piece& in, int family, long k, Piece& neg, Piece& pos) {
  const Vec3 n = o_.families[static_cast<size_t>(family)].n;
  const double d = plane_value(family, k);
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
        nf += V_[static_cast<size_t>(loop[i])].cross(V_[static_cast<size_t>(loop[(i + 1) % m])]);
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
  // The cap of the lower part: its on-plane edges reversed, chained into one loop (outward +n).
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
  if (!chained) {
    // Fallback: every on-plane vertex, sorted by angle about +n (the cap of a convex piece is convex).
    cap_.clear();
    for (int f = 0; f < neg.faces(); ++f)
      for (int i = neg.off[static_cast<size_t>(f)]; i < neg.off[static_cast<size_t>(f) + 1]; ++i)
        if (side(neg.ids[static_cast<size_t>(i)], n, d) == 0) cap_.push_back(neg.ids[static_cast<size_t>(i)]);
    std::sort(cap_.begin(), cap_.end());
    cap_.erase(std::unique(cap_.begin(), cap_.end()), cap_.end());
    if (cap_.size() < 3) return false;
    Vec3 c = Vec3::Zero();
    for (int id : cap_) c += V_[static_cast<size_t>(id)];
    c /= static_cast<double>(cap_.size());
    const Vec3 e1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
    const Vec3 e2 = n.cross(e1);
    std::sort(cap_.begin(), cap_.end(), [&](int a, int b) {
      const Vec3 pa = V_[static_cast<size_t>(a)] - c, pb = V_[static_cast<size_t>(b)] - c;
      return std::atan2(pa.dot(e2), pa.dot(e1)) < std::atan2(pb.dot(e2), pb.dot(e1));
    });
  }
  neg.add(cap_.data(), static_cast<int>(cap_.size()), ptag);
  std::reverse(cap_.begin(), cap_.end());
  pos.add(cap_.data(), static_cast<int>(cap_.size()), ptag);
  return neg.faces() >= 4 && pos.faces() >= 4;
}

// A plane that passes within a small distance of a vertex of the mass (but not through it) would
// cut off pieces with sub-millimetre faces, which are not valid polyhedra. Such a plane is moved
// along its normal, by the smallest multiple of that distance that clears every vertex.
void Cutter::place_planes(MassCutResult& res) {
  const double clear = 1e-4 * g_.cell_size;
  constexpr int kSteps = 100;                // moves of up to kSteps * clear
  const double window = (kSteps + 1) * clear;  // points farther from a plane never matter to it
  dvals_.assign(o_.families.size(), {});
  for (size_t fi = 0; fi < o_.families.size(); ++fi) {
    const PlaneFamily& f = o_.families[fi];
    double hi = -1e300;
    for (int c = 0; c < g_.ncols; ++c)
      for (int r = 0; r < g_.nrows; ++r) {
        if (!in_cell(c, r)) continue;
        for (int dc = 0; dc <= 1; ++dc)
          for (int dr = 0; dr <= 1; ++dr)
            for (int z = 0; z < 2; ++z) hi = std::max(hi, f.n.dot(V_[static_cast<size_t>(2 * g_.vertex_id(c + dc, r + dr) + z)]));
      }
    const long k1 = static_cast<long>(std::ceil((hi - f.d0) / f.spacing)) + 1;
    const long nk = k1 - kmin_[fi] + 1;
    // Projections near each nominal plane: the mass's vertices ...
    std::vector<std::vector<double>> near(static_cast<size_t>(nk));
    auto note = [&](double p) {
      const long ka = std::max(kmin_[fi], static_cast<long>(std::ceil((p - window - f.d0) / f.spacing)));
      const long kb = std::min(k1, static_cast<long>(std::floor((p + window - f.d0) / f.spacing)));
      for (long k = ka; k <= kb; ++k) near[static_cast<size_t>(k - kmin_[fi])].push_back(p);
    };
    for (int c = 0; c < g_.ncols; ++c)
      for (int r = 0; r < g_.nrows; ++r) {
        if (!in_cell(c, r)) continue;
        for (int dc = 0; dc <= 1; ++dc)
          for (int dr = 0; dr <= 1; ++dr) {
            const int v = g_.vertex_id(c + dc, r + dr);
            for (int z = 0; z < 2; ++z) note(f.n.dot(V_[static_cast<size_t>(2 * v + z)]));
          }
      }
    // ... and the points where the planes of the sets placed before cross the prisms' edges (two
    // planes crossing an edge a hair apart would leave a sub-millimetre face there).
    for (size_t e = 0; e < fi; ++e) {
      const PlaneFamily& fe = o_.families[e];
      auto edge = [&](int a, int b) {
        const Vec3 &A = V_[static_cast<size_t>(a)], &B = V_[static_cast<size_t>(b)];
        const double pa = fe.n.dot(A), pb = fe.n.dot(B);
        const long k0 = static_cast<long>(std::floor((std::min(pa, pb) - fe.d0) / fe.spacing)) - 1;
        const long k1e = static_cast<long>(std::ceil((std::max(pa, pb) - fe.d0) / fe.spacing)) + 1;
        for (long k = k0; k <= k1e; ++k) {
          const double d = plane_value(static_cast<int>(e), k);
          const double sa = pa - d, sb = pb - d;
          if (!((sa > eps_ && sb < -eps_) || (sa < -eps_ && sb > eps_))) continue;
          note(f.n.dot(A + (sa / (sa - sb)) * (B - A)));
        }
      };
      for (int c = 0; c < g_.ncols; ++c)
        for (int r = 0; r < g_.nrows; ++r) {
          if (!in_cell(c, r)) continue;
          const int q[4] = {g_.vertex_id(c, r), g_.vertex_id(c + 1, r), g_.vertex_id(c + 1, r + 1), g_.vertex_id(c, r + 1)};
          for (int z = 0; z < 2; ++z) {
            for (int i = 0; i < 4; ++i) edge(2 * q[i] + z, 2 * q[(i + 1) % 4] + z);  // cell edges
            edge(2 * q[0] + z, 2 * q[2] + z);                                          // diagonal
          }
          for (int i = 0; i < 4; ++i) edge(2 * q[i], 2 * q[i] + 1);  // vertical edges
        }
    }
    auto& dv = dvals_[fi];
    for (long k = kmin_[fi]; k <= k1; ++k) {
      std::vector<double>& pts = near[static_cast<size_t>(k - kmin_[fi])];
      std::sort(pts.begin(), pts.end());
      auto nearest = [&](double d) {  // distance from d to the nearest point
        auto it = std::lower_bound(pts.begin(), pts.end(), d);
        double best = 1e300;
        if (it != pts.end()) best = *it - d;
        if (it != pts.begin()) best = std::min(best, d - *(it - 1));
        return best;
      };
      const double d = f.d0 + static_cast<double>(k) * f.spacing;
      double chosen = d;
      const double gap = nearest(d);
      if (gap > eps_ && gap < clear) {
        for (int t = 1; t <= kSteps; ++t) {
          if (nearest(d + t * clear) >= clear) { chosen = d + t * clear; break; }
          if (nearest(d - t * clear) >= clear) { chosen = d - t * clear; break; }
        }
      }
      if (chosen != d) {
        ++res.planes_moved;
        res.largest_move = std::max(res.largest_move, std::abs(chosen - d));
      }
      dv.push_back(chosen);
    }
  }
}

int Cutter::label_at(const Vec3& c) {
  // Up to 5 dimensions of 24 bits: plane families, then the column grid.
  std::uint64_t a = 0, b = 0;
  int dim = 0;
  auto put = [&](long idx) {
    if (idx < 0 || idx >= (1L << 24)) throw InputError("cutblocks: too many planes or columns across the source (more than 16 million)");
    if (dim < 2) a |= static_cast<std::uint64_t>(idx) << (24 * dim);
    else b |= static_cast<std::uint64_t>(idx) << (24 * (dim - 2));
    ++dim;
  };
  for (size_t f = 0; f < o_.families.size(); ++f) {
    const PlaneFamily& pf = o_.families[f];
    const double p = pf.n.dot(c);
    long k = static_cast<long>(std::floor((p - pf.d0) / pf.spacing));
    // the planes may have moved a little: step to the slab between the actual planes k and k + 1
    while (plane_value(static_cast<int>(f), k) > p) --k;
    while (plane_value(static_cast<int>(f), k + 1) <= p) ++k;
    put(k - kmin_[f]);
  }
  if (o_.column_cells > 0) {
    const double w = o_.column_cells * g_.cell_size;
    put(static_cast<long>(std::floor((c.x() - g_.x0) / w)));
    put(static_cast<long>(std::floor((c.y() - g_.y0) / w)));
  }
  const auto it = labels_.emplace(LabelKey{a, b}, static_cast<int>(labels_.size())).first;
  return it->second;
}

int Cutter::label_of(const Piece& p) {
  Vec3 c = Vec3::Zero();
  for (int id : p.ids) c += V_[static_cast<size_t>(id)];
  return label_at(c / static_cast<double>(p.ids.size()));
}

double Cutter::volume_of(const Piece& p) const {
  const Vec3 o = V_[static_cast<size_t>(p.ids[0])];
  double v = 0;
  for (int f = 0; f < p.faces(); ++f) {
    const int i0 = p.off[static_cast<size_t>(f)], i1 = p.off[static_cast<size_t>(f) + 1];
    const Vec3 a = V_[static_cast<size_t>(p.ids[static_cast<size_t>(i0)])] - o;
    for (int i = i0 + 1; i + 1 < i1; ++i)
      v += a.dot((V_[static_cast<size_t>(p.ids[static_cast<size_t>(i)])] - o)
                     .cross(V_[static_cast<size_t>(p.ids[static_cast<size_t>(i) + 1])] - o));
  }
  return v / 6;
}

// Stores the piece as a fragment; faces whose bit is set in skip_mask (by face index) are left out.
int Cutter::emit_fragment(const Piece& p, int label, int skip_mask) {
  const int frag = static_cast<int>(frag_label_.size());
  frag_label_.push_back(label);
  frag_vol_.push_back(volume_of(p));
  for (int f = 0; f < p.faces(); ++f) {
    if (f < 31 && (skip_mask >> f) & 1) continue;
    for (int i = p.off[static_cast<size_t>(f)]; i < p.off[static_cast<size_t>(f) + 1]; ++i) fids_.push_back(p.ids[static_cast<size_t>(i)]);
    foff_.push_back(static_cast<int>(fids_.size()));
    ftag_.push_back(p.tag[static_cast<size_t>(f)]);
    ffrag_.push_back(frag);
  }
  return frag;
}

MassCutResult Cutter::run() {
  MassCutResult res;
  const auto t0 = Clock::now();
  // Stage times on stderr with DDA_CUT_TIMES set (for the benchmark).
  const bool show_times = std::getenv("DDA_CUT_TIMES") != nullptr;
  auto t_stage = Clock::now();
  std::clock_t c_stage = std::clock();
  auto stage = [&](const char* finished) {
    if (show_times)
      std::fprintf(stderr, "cut_mass: %-16s %6.2f s wall %6.2f s cpu\n", finished, since(t_stage),
                   static_cast<double>(std::clock() - c_stage) / CLOCKS_PER_SEC);
    t_stage = Clock::now();
    c_stage = std::clock();
  };
  const int ntri = static_cast<int>(g_.triangle_count());
  const int nv = static_cast<int>(g_.vertex_count());
  if (static_cast<int>(s_.top.size()) != nv || static_cast<int>(s_.bottom.size()) != nv ||
      static_cast<int>(s_.cell_in.size()) != g_.ncols * g_.nrows)
    throw std::logic_error("cut_mass: surfaces do not match the grid");
  if (o_.families.size() + (o_.column_cells > 0 ? 2 : 0) > 5)
    throw InputError("cutblocks: at most 5 joint sets (3 with a column grid)");
  for (const PlaneFamily& f : o_.families)
    if (!(f.spacing > 0) || std::abs(f.n.norm() - 1) > 1e-9) throw std::logic_error("cut_mass: bad plane family");

  // Vertex pool: top and bottom of every OBT vertex of the mass.
  V_.assign(static_cast<size_t>(2) * nv, Vec3::Zero());
  double zlo = 1e300, zhi = -1e300;
  bool any = false;
  for (int c = 0; c < g_.ncols; ++c)
    for (int r = 0; r < g_.nrows; ++r) {
      if (!in_cell(c, r)) continue;
      for (int dc = 0; dc <= 1; ++dc)
        for (int dr = 0; dr <= 1; ++dr) {
          const int v = g_.vertex_id(c + dc, r + dr);
          const double zt = s_.top[static_cast<size_t>(v)], zb = s_.bottom[static_cast<size_t>(v)];
          if (!(zb <= zt)) throw std::logic_error("cut_mass: bottom above top");
          V_[static_cast<size_t>(2 * v)] = Vec3(g_.vertex_x(c + dc), g_.vertex_y(r + dr), zt);
          V_[static_cast<size_t>(2 * v + 1)] = Vec3(g_.vertex_x(c + dc), g_.vertex_y(r + dr), zb);
          zlo = std::min(zlo, zb);
          zhi = std::max(zhi, zt);
          any = true;
        }
    }
  if (!any) throw InputError("cutblocks: the source area selects no OBT cell");
  eps_ = 1e-9 * std::max(g_.cell_size, zhi - zlo);
  // Smallest plane index of each family over the mass (label offsets).
  kmin_.clear();
  for (const PlaneFamily& f : o_.families) {
    double lo = 1e300;
    for (int c = 0; c < g_.ncols; ++c)
      for (int r = 0; r < g_.nrows; ++r) {
        if (!in_cell(c, r)) continue;
        for (int dc = 0; dc <= 1; ++dc)
          for (int dr = 0; dr <= 1; ++dr)
            for (int z = 0; z < 2; ++z) lo = std::min(lo, f.n.dot(V_[static_cast<size_t>(2 * g_.vertex_id(c + dc, r + dr) + z)]));
      }
    kmin_.push_back(static_cast<long>(std::floor((lo - f.d0) / f.spacing)) - 1);
  }
  place_planes(res);

  stage("setup");
  // Pass 1: which prisms no plane crosses, and their labels.
  std::vector<int> tri_label(static_cast<size_t>(ntri), -2);  // -2 not in the mass, -1 cut
  std::vector<int> tri_frag(static_cast<size_t>(ntri), -1);
  Piece prism;
  for (int t = 0; t < ntri; ++t) {
    const int cell = t / 2;
    if (!s_.cell_in[static_cast<size_t>(cell)]) continue;
    int vv[3];
    triangle_vertices(t, vv);
    if (zero_thickness(vv[0]) && zero_thickness(vv[1]) && zero_thickness(vv[2])) continue;
    ++res.prisms;
    const Vec3* P[6];
    for (int i = 0; i < 3; ++i) {
      P[i] = &V_[static_cast<size_t>(top_id(vv[i]))];
      P[3 + i] = &V_[static_cast<size_t>(bot_id(vv[i]))];
    }
    bool cut = false;
    for (size_t f = 0; f < o_.families.size() && !cut; ++f) {
      const PlaneFamily& pf = o_.families[f];
      double pr[6], lo = 1e300, hi = -1e300;
      for (int i = 0; i < 6; ++i) {
        pr[i] = pf.n.dot(*P[i]);
        lo = std::min(lo, pr[i]);
        hi = std::max(hi, pr[i]);
      }
      const long k0 = static_cast<long>(std::floor((lo - pf.d0) / pf.spacing)) - 1;
      const long k1 = static_cast<long>(std::ceil((hi - pf.d0) / pf.spacing)) + 1;
      for (long k = k0; k <= k1 && !cut; ++k) {
        const double d = plane_value(static_cast<int>(f), k);
        cut = lo - d < -eps_ && hi - d > eps_;  // the same test as side() on each vertex
      }
    }
    if (cut) {
      tri_label[static_cast<size_t>(t)] = -1;
      ++res.prisms_cut;
    } else {
      Vec3 c = Vec3::Zero();
      for (int i = 0; i < 6; ++i) c += *P[i];
      tri_label[static_cast<size_t>(t)] = label_at(c / 6.0);
    }
  }
  {
    const size_t est_faces = static_cast<size_t>(2 * res.prisms + 14 * res.prisms_cut);
    fids_.reserve(est_faces * 4);
    foff_.reserve(est_faces + 1);
    ftag_.reserve(est_faces);
    ffrag_.reserve(est_faces);
    V_.reserve(V_.size() + static_cast<size_t>(6 * res.prisms_cut));
    cut_vertices_.reserve(static_cast<size_t>(2 * res.prisms_cut));
  }
  // Fragment ids of the uncut prisms come first, so that neighbours can be joined as they are met.
  {
    int next = 0;
    for (int t = 0; t < ntri; ++t)
      if (tri_label[static_cast<size_t>(t)] >= 0) tri_frag[static_cast<size_t>(t)] = next++;
    frag_label_.reserve(static_cast<size_t>(next));
  }
  UnionFind frag_uf;

  stage("pass1");
  // Pass 2: emit the pieces. An uncut prism leaves out its sides towards uncut prisms of the same
  // label (those faces would cancel) and is joined to them directly.
  auto neighbour = [&](int t, int i) -> int {  // the triangle across side i of triangle t, or -1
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
    if (!in_cell(nc, nr)) return -1;
    return 2 * (nc * g_.nrows + nr) + nk;
  };
  std::vector<std::pair<int, int>> joins;
  // Uncut prisms first (their fragment ids are 0..n-1 in triangle order).
  for (int t = 0; t < ntri; ++t) {
    const int L = tri_label[static_cast<size_t>(t)];
    if (L < 0) continue;
    build_prism(t, prism);
    int mask = 0;
    for (int i = 0; i < 3; ++i) {
      const int u = neighbour(t, i);
      if (u < 0 || tri_label[static_cast<size_t>(u)] != L) continue;
      int vv[3];
      triangle_vertices(t, vv);
      const int a = vv[i], b = vv[(i + 1) % 3];
      if (zero_thickness(a) && zero_thickness(b)) continue;  // they only touch along an edge
      // The side's face index (a side with both ends at zero thickness is dropped, shifting the rest).
      const std::int64_t want = side_tag(t, i);
      for (int f = 0; f < prism.faces(); ++f)
        if (prism.tag[static_cast<size_t>(f)] == want) mask |= 1 << f;
      if (u > t) joins.emplace_back(tri_frag[static_cast<size_t>(t)], tri_frag[static_cast<size_t>(u)]);
    }
    emit_fragment(prism, L, mask);
  }
  stage("pass2-uncut");
  // Cut prisms.
  // Pieces live in a pool whose vectors keep their capacity: no allocation per split.
  std::vector<Piece> pool;
  std::vector<int> free_slots, pieces, next_pieces;
  auto take = [&]() {
    if (free_slots.empty()) {
      pool.emplace_back();
      return static_cast<int>(pool.size()) - 1;
    }
    const int i = free_slots.back();
    free_slots.pop_back();
    return i;
  };
  for (int t = 0; t < ntri; ++t) {
    if (tri_label[static_cast<size_t>(t)] != -1) continue;
    pieces.assign(1, take());
    build_prism(t, pool[static_cast<size_t>(pieces[0])]);
    for (size_t f = 0; f < o_.families.size(); ++f) {
      long k0 = 1L << 40, k1 = -(1L << 40);
      for (int pi : pieces) {
        long a, b;
        crossing_range(pool[static_cast<size_t>(pi)], static_cast<int>(f), a, b);
        k0 = std::min(k0, a);
        k1 = std::max(k1, b);
      }
      for (long k = k0; k <= k1; ++k) {
        next_pieces.clear();
        for (int pi : pieces) {
          const int a = take(), b = take();
          if (split(pool[static_cast<size_t>(pi)], static_cast<int>(f), k, pool[static_cast<size_t>(a)], pool[static_cast<size_t>(b)])) {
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
      emit_fragment(pool[static_cast<size_t>(pi)], label_of(pool[static_cast<size_t>(pi)]));
      free_slots.push_back(pi);
    }
  }
  res.fragments = static_cast<long>(frag_label_.size());
  res.seconds_split = since(t0);
  const auto t1 = Clock::now();

  stage("cut");
  // Twin faces: the same vertex set in two fragments. Within a label they cancel and join the
  // fragments; between labels they are faces shared by two blocks.
  const int nfaces = static_cast<int>(ftag_.size());
  std::vector<int> twin(static_cast<size_t>(nfaces), -1);
  {
    // An order-free hash of each face's vertex set (a sum of mixed ids), sorted; faces of equal
    // hash are compared as sets.
    auto mix = [](std::uint64_t x) {
      x += 0x9E3779B97F4A7C15ULL;
      x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
      x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
      return x ^ (x >> 31);
    };
    size_t nkeys = 0;
    for (int f = 0; f < nfaces; ++f) {
      const int kind = tag_kind(ftag_[static_cast<size_t>(f)]);
      nkeys += kind != kTop && kind != kBottom;
    }
    std::vector<std::pair<std::uint64_t, int>> keys;
    keys.reserve(nkeys);
    for (int f = 0; f < nfaces; ++f) {
      const int kind = tag_kind(ftag_[static_cast<size_t>(f)]);
      if (kind == kTop || kind == kBottom) continue;
      const int i0 = foff_[static_cast<size_t>(f)], i1 = foff_[static_cast<size_t>(f) + 1];
      std::uint64_t h = mix(static_cast<std::uint64_t>(i1 - i0) << 40);
      for (int i = i0; i < i1; ++i) h += mix(static_cast<std::uint32_t>(fids_[static_cast<size_t>(i)]));
      keys.emplace_back(h, f);
    }
    std::sort(keys.begin(), keys.end());
    auto same_set = [&](int f, int g) {
      const int a0 = foff_[static_cast<size_t>(f)], a1 = foff_[static_cast<size_t>(f) + 1];
      const int b0 = foff_[static_cast<size_t>(g)], b1 = foff_[static_cast<size_t>(g) + 1];
      if (a1 - a0 != b1 - b0) return false;
      for (int i = a0; i < a1; ++i) {  // loops have distinct vertices
        bool found = false;
        for (int j = b0; j < b1 && !found; ++j) found = fids_[static_cast<size_t>(j)] == fids_[static_cast<size_t>(i)];
        if (!found) return false;
      }
      return true;
    };
    for (size_t i = 0; i < keys.size();) {
      size_t j = i + 1;
      while (j < keys.size() && keys[j].first == keys[i].first) ++j;
      for (size_t a2 = i; a2 < j; ++a2) {
        if (twin[static_cast<size_t>(keys[a2].second)] >= 0) continue;
        for (size_t b2 = a2 + 1; b2 < j; ++b2) {
          if (twin[static_cast<size_t>(keys[b2].second)] >= 0) continue;
          if (!same_set(keys[a2].second, keys[b2].second)) continue;
          twin[static_cast<size_t>(keys[a2].second)] = keys[b2].second;
          twin[static_cast<size_t>(keys[b2].second)] = keys[a2].second;
          break;
        }
      }
      i = j;
    }
  }
  const int nfrag = static_cast<int>(frag_label_.size());
  frag_uf = UnionFind(static_cast<size_t>(nfrag));
  for (const auto& j : joins) frag_uf.unite(j.first, j.second);
  for (int f = 0; f < nfaces; ++f) {
    const int tw = twin[static_cast<size_t>(f)];
    if (tw > f && frag_label_[static_cast<size_t>(ffrag_[static_cast<size_t>(f)])] ==
                      frag_label_[static_cast<size_t>(ffrag_[static_cast<size_t>(tw)])])
      frag_uf.unite(ffrag_[static_cast<size_t>(f)], ffrag_[static_cast<size_t>(tw)]);
  }
  stage("twins");
  // Pieces: connected fragments of one label.
  std::vector<int> piece_of(static_cast<size_t>(nfrag), -1);
  std::vector<int> root_piece(static_cast<size_t>(nfrag), -1);
  std::vector<double> piece_vol;
  int npieces = 0;
  for (int fr = 0; fr < nfrag; ++fr) {
    const int root = frag_uf.find(fr);
    int& p = root_piece[static_cast<size_t>(root)];
    if (p < 0) {
      p = npieces++;
      piece_vol.push_back(0);
    }
    piece_of[static_cast<size_t>(fr)] = p;
    piece_vol[static_cast<size_t>(p)] += frag_vol_[static_cast<size_t>(fr)];
  }
  res.pieces_before_merge = npieces;

  // Face areas for the shared faces (neighbour choice of sliver merging).
  auto face_area = [&](int f) {
    const int i0 = foff_[static_cast<size_t>(f)], i1 = foff_[static_cast<size_t>(f) + 1];
    const Vec3 o = V_[static_cast<size_t>(fids_[static_cast<size_t>(i0)])];
    Vec3 n = Vec3::Zero();
    for (int i = i0 + 1; i + 1 < i1; ++i)
      n += (V_[static_cast<size_t>(fids_[static_cast<size_t>(i)])] - o).cross(V_[static_cast<size_t>(fids_[static_cast<size_t>(i) + 1])] - o);
    return 0.5 * n.norm();
  };
  UnionFind block_uf(static_cast<size_t>(npieces));
  // Pieces that share faces, with the shared area.
  std::vector<std::vector<std::pair<int, double>>> adj(static_cast<size_t>(npieces));
  for (int f = 0; f < nfaces; ++f) {
    const int tw = twin[static_cast<size_t>(f)];
    if (tw < 0) continue;
    const int a = piece_of[static_cast<size_t>(ffrag_[static_cast<size_t>(f)])];
    const int b = piece_of[static_cast<size_t>(ffrag_[static_cast<size_t>(tw)])];
    if (a != b) adj[static_cast<size_t>(a)].emplace_back(b, face_area(f));
  }
  std::vector<std::vector<int>> members(static_cast<size_t>(npieces));
  for (int p = 0; p < npieces; ++p) members[static_cast<size_t>(p)] = {p};
  std::vector<double> vol = piece_vol;
  // Merges the block whose root is rs into the neighbour it shares the largest face area with;
  // false if it has no neighbour.
  std::unordered_map<int, double> share;
  auto merge_into_neighbour = [&](int rs) {
    share.clear();
    for (int m : members[static_cast<size_t>(rs)])
      for (const auto& e : adj[static_cast<size_t>(m)]) {
        const int rn = block_uf.find(e.first);
        if (rn != rs) share[rn] += e.second;
      }
    int best = -1;
    double best_area = -1;
    for (const auto& kv : share)
      if (kv.second > best_area || (kv.second == best_area && kv.first < best)) {
        best = kv.first;
        best_area = kv.second;
      }
    if (best < 0) return false;
    block_uf.unite(rs, best);
    const int root = block_uf.find(rs);
    const int other = root == rs ? best : rs;
    vol[static_cast<size_t>(root)] += vol[static_cast<size_t>(other)];
    auto& mr = members[static_cast<size_t>(root)];
    auto& mo = members[static_cast<size_t>(other)];
    mr.insert(mr.end(), mo.begin(), mo.end());
    mo.clear();
    return true;
  };
  {
    const double floor_volume = 1e-9 * g_.cell_size * g_.cell_size * g_.cell_size;  // degenerate pieces, always merged
    const double threshold = std::max(o_.min_volume, floor_volume);
    std::vector<int> slivers;
    for (int p = 0; p < npieces; ++p)
      if (piece_vol[static_cast<size_t>(p)] < threshold) slivers.push_back(p);
    std::stable_sort(slivers.begin(), slivers.end(), [&](int a, int b) { return piece_vol[static_cast<size_t>(a)] < piece_vol[static_cast<size_t>(b)]; });
    for (int sl : slivers) {
      const int rs = block_uf.find(sl);
      if (vol[static_cast<size_t>(rs)] >= threshold) continue;
      if (merge_into_neighbour(rs)) ++res.slivers_merged;
      else ++res.isolated_slivers;
    }
  }

  stage("pieces+slivers");
  // Assembly, then validation; a block that is not a valid polyhedron (a face of sub-millimetre
  // size where a plane passes next to a vertex made by another plane) is merged into its
  // neighbour and the blocks are assembled again.
  for (int round = 0;; ++round) {
  res.blocks.clear();
  res.pinch_copies = 0;
  // Final blocks, in the order of their first piece.
  // Final blocks, in the order of their first piece.
  std::vector<int> block_of_piece(static_cast<size_t>(npieces), -1);
  int nblocks = 0;
  {
    std::vector<int> root_block(static_cast<size_t>(npieces), -1);
    for (int p = 0; p < npieces; ++p) {
      int& b = root_block[static_cast<size_t>(block_uf.find(p))];
      if (b < 0) b = nblocks++;
      block_of_piece[static_cast<size_t>(p)] = b;
    }
  }
  auto block_of_face = [&](int f) {
    return block_of_piece[static_cast<size_t>(piece_of[static_cast<size_t>(ffrag_[static_cast<size_t>(f)])])];
  };
  // Faces of each block: those whose twin is not in the same block.
  std::vector<int> bstart(static_cast<size_t>(nblocks) + 1, 0), bfaces;
  {
    std::vector<int> keep;
    keep.reserve(static_cast<size_t>(nfaces));
    for (int f = 0; f < nfaces; ++f) {
      const int tw = twin[static_cast<size_t>(f)];
      if (tw >= 0 && block_of_face(tw) == block_of_face(f)) continue;
      keep.push_back(f);
      ++bstart[static_cast<size_t>(block_of_face(f)) + 1];
    }
    for (int b = 0; b < nblocks; ++b) bstart[static_cast<size_t>(b) + 1] += bstart[static_cast<size_t>(b)];
    bfaces.resize(keep.size());
    std::vector<int> fill(bstart.begin(), bstart.end() - 1);
    for (int f : keep) bfaces[static_cast<size_t>(fill[static_cast<size_t>(block_of_face(f))]++)] = f;
  }

  // Merge coplanar faces of each block into single polygons. Loops of all blocks are stored flat:
  // block b has loops bloop[b] .. bloop[b + 1] - 1, loop l the ids lids[loff[l] .. loff[l + 1]).
  const double tol = 1e-9 * std::max(g_.cell_size, zhi - zlo);
  std::vector<int> lids, loff{0}, bloop{0};
  std::vector<char> maybe_pinched(static_cast<size_t>(nblocks), 0);  // an edge of more than two faces
  lids.reserve(fids_.size());
  auto push_loop = [&](const int* l, int n) {
    for (int i = 0; i < n; ++i) lids.push_back(l[i]);
    loff.push_back(static_cast<int>(lids.size()));
  };
  {
    std::vector<std::pair<int, int>> dir, bnd, order, bucket;
    std::vector<int> local(V_.size(), -1), touched, bstart_e, fill_e;
    std::vector<int> merged;
    std::vector<Vec3> fn;
    UnionFind uf;
    for (int b = 0; b < nblocks; ++b) {
      const int* F = bfaces.data() + bstart[static_cast<size_t>(b)];
      const int nf = bstart[static_cast<size_t>(b) + 1] - bstart[static_cast<size_t>(b)];
      auto loop_of = [&](int i, int& n) {
        const int f = F[i];
        n = foff_[static_cast<size_t>(f) + 1] - foff_[static_cast<size_t>(f)];
        return fids_.data() + foff_[static_cast<size_t>(f)];
      };
      fn.assign(static_cast<size_t>(nf), Vec3::Zero());
      for (int i = 0; i < nf; ++i) {
        int n;
        const int* l = loop_of(i, n);
        const Vec3 o = V_[static_cast<size_t>(l[0])];
        Vec3 sn = Vec3::Zero();
        for (int k = 1; k + 1 < n; ++k)
          sn += (V_[static_cast<size_t>(l[k])] - o).cross(V_[static_cast<size_t>(l[k + 1])] - o);
        const double len = sn.norm();
        fn[static_cast<size_t>(i)] = len > 0 ? Vec3(sn / len) : Vec3(Vec3::Zero());
      }
      // Edges bucketed by their smaller end (block-local vertex numbers): the two faces of an edge
      // meet in one small bucket, no sort.
      touched.clear();
      for (int i = 0; i < nf; ++i) {
        int n;
        const int* l = loop_of(i, n);
        for (int k = 0; k < n; ++k) {
          int& li = local[static_cast<size_t>(l[k])];
          if (li < 0) {
            li = static_cast<int>(touched.size());
            touched.push_back(l[k]);
          }
        }
      }
      const int nloc = static_cast<int>(touched.size());
      bstart_e.assign(static_cast<size_t>(nloc) + 1, 0);
      for (int i = 0; i < nf; ++i) {
        int n;
        const int* l = loop_of(i, n);
        for (int k = 0; k < n; ++k)
          ++bstart_e[static_cast<size_t>(std::min(local[static_cast<size_t>(l[k])], local[static_cast<size_t>(l[(k + 1) % n])])) + 1];
      }
      for (int v = 0; v < nloc; ++v) bstart_e[static_cast<size_t>(v) + 1] += bstart_e[static_cast<size_t>(v)];
      bucket.resize(static_cast<size_t>(bstart_e[static_cast<size_t>(nloc)]));
      fill_e.assign(bstart_e.begin(), bstart_e.end() - 1);
      for (int i = 0; i < nf; ++i) {
        int n;
        const int* l = loop_of(i, n);
        for (int k = 0; k < n; ++k) {
          const int a2 = local[static_cast<size_t>(l[k])], b2 = local[static_cast<size_t>(l[(k + 1) % n])];
          bucket[static_cast<size_t>(fill_e[static_cast<size_t>(std::min(a2, b2))]++)] = {std::max(a2, b2), i};
        }
      }
      for (int v : touched) local[static_cast<size_t>(v)] = -1;
      uf.p.resize(static_cast<size_t>(nf));
      std::iota(uf.p.begin(), uf.p.end(), 0);
      auto coplanar = [&](int i, int j) {
        if (ftag_[static_cast<size_t>(F[i])] == ftag_[static_cast<size_t>(F[j])]) return true;
        if (fn[static_cast<size_t>(i)].dot(fn[static_cast<size_t>(j)]) < 1 - 1e-12) return false;
        for (int pass = 0; pass < 2; ++pass) {
          const int a2 = pass ? j : i, c = pass ? i : j;
          int na, nc;
          const int* la = loop_of(a2, na);
          const int* lc = loop_of(c, nc);
          const Vec3 o = V_[static_cast<size_t>(la[0])];
          for (int k = 0; k < nc; ++k)
            if (std::abs(fn[static_cast<size_t>(a2)].dot(V_[static_cast<size_t>(lc[k])] - o)) > tol) return false;
        }
        return true;
      };
      for (int v = 0; v < nloc; ++v) {
        const int e0 = bstart_e[static_cast<size_t>(v)], e1 = bstart_e[static_cast<size_t>(v) + 1];
        for (int e = e0; e < e1; ++e) {
          // the edge's other use: exactly one more entry with the same far end
          int other = -1, uses = 0;
          for (int e2 = e0; e2 < e1; ++e2)
            if (bucket[static_cast<size_t>(e2)].first == bucket[static_cast<size_t>(e)].first) {
              ++uses;
              if (e2 > e) other = e2;
            }
          if (uses > 2) maybe_pinched[static_cast<size_t>(b)] = 1;
          if (uses != 2 || other < 0) continue;
          const int fa = bucket[static_cast<size_t>(e)].second, fb = bucket[static_cast<size_t>(other)].second;
          if (fa != fb && coplanar(fa, fb)) uf.unite(fa, fb);
        }
      }
      order.clear();
      for (int i = 0; i < nf; ++i) order.emplace_back(uf.find(i), i);
      std::sort(order.begin(), order.end());
      for (size_t g0 = 0; g0 < order.size();) {
        size_t g1 = g0 + 1;
        while (g1 < order.size() && order[g1].first == order[g0].first) ++g1;
        if (g1 - g0 == 1) {
          int n;
          const int* l = loop_of(order[g0].second, n);
          push_loop(l, n);
          g0 = g1;
          continue;
        }
        dir.clear();
        for (size_t gi = g0; gi < g1; ++gi) {
          int n;
          const int* l = loop_of(order[gi].second, n);
          for (int k = 0; k < n; ++k) dir.emplace_back(l[k], l[(k + 1) % n]);
        }
        std::sort(dir.begin(), dir.end());
        bnd.clear();
        for (const auto& e : dir)
          if (!std::binary_search(dir.begin(), dir.end(), std::make_pair(e.second, e.first))) bnd.push_back(e);
        bool ok = bnd.size() >= 3;
        for (size_t k = 1; k < bnd.size() && ok; ++k)
          if (bnd[k].first == bnd[k - 1].first) ok = false;
        merged.clear();
        if (ok) {
          const int start = bnd[0].first;
          int v = start;
          do {
            merged.push_back(v);
            auto it = std::lower_bound(bnd.begin(), bnd.end(), std::make_pair(v, -1));
            if (it == bnd.end() || it->first != v) { ok = false; break; }
            v = it->second;
          } while (v != start && merged.size() <= bnd.size());
          if (v != start || merged.size() != bnd.size()) ok = false;
        }
        if (ok) {
          push_loop(merged.data(), static_cast<int>(merged.size()));
        } else {
          for (size_t gi = g0; gi < g1; ++gi) {
            int n;
            const int* l = loop_of(order[gi].second, n);
            push_loop(l, n);
          }
        }
        g0 = g1;
      }
      bloop.push_back(static_cast<int>(loff.size()) - 1);
    }
  }
  const int nloops = static_cast<int>(loff.size()) - 1;

  stage("merge-faces");
  // Vertices on a straight edge in every block that has them are dropped (none is a corner).
  {
    std::vector<std::uint8_t> state(V_.size(), 0);  // 0 unseen, 1 straight so far, 2 a corner somewhere
    // In a closed block, a vertex in exactly two faces has two neighbours: its predecessor and
    // successor in either face. It is straight if it lies between them on a line.
    std::vector<int> count(V_.size(), 0), touched;
    for (int b = 0; b < nblocks; ++b) {
      touched.clear();
      for (int l = bloop[static_cast<size_t>(b)]; l < bloop[static_cast<size_t>(b) + 1]; ++l)
        for (int i = loff[static_cast<size_t>(l)]; i < loff[static_cast<size_t>(l) + 1]; ++i) {
          const int v = lids[static_cast<size_t>(i)];
          if (count[static_cast<size_t>(v)]++ == 0) touched.push_back(v);
        }
      for (int l = bloop[static_cast<size_t>(b)]; l < bloop[static_cast<size_t>(b) + 1]; ++l) {
        const int i0 = loff[static_cast<size_t>(l)], n = loff[static_cast<size_t>(l) + 1] - i0;
        for (int k = 0; k < n; ++k) {
          const int v = lids[static_cast<size_t>(i0 + k)];
          int& cnt = count[static_cast<size_t>(v)];
          if (cnt == 0) continue;  // decided already (from its other face)
          std::uint8_t& st = state[static_cast<size_t>(v)];
          bool straight = false;
          if (cnt == 2) {
            const Vec3& p = V_[static_cast<size_t>(v)];
            const Vec3& a2 = V_[static_cast<size_t>(lids[static_cast<size_t>(i0 + (k + n - 1) % n)])];
            const Vec3& c = V_[static_cast<size_t>(lids[static_cast<size_t>(i0 + (k + 1) % n)])];
            const Vec3 u = a2 - p, w = c - p;
            const double ac = (c - a2).norm();
            straight = ac > 0 && u.dot(w) < 0 && u.cross(w).norm() / ac < tol;
          }
          st = straight && st != 2 ? 1 : 2;
          cnt = 0;
        }
      }
      for (int v : touched) count[static_cast<size_t>(v)] = 0;
    }
    for (bool changed = true; changed;) {
      changed = false;
      for (int l = 0; l < nloops; ++l) {
        int keep = 0;
        for (int i = loff[static_cast<size_t>(l)]; i < loff[static_cast<size_t>(l) + 1]; ++i) keep += state[static_cast<size_t>(lids[static_cast<size_t>(i)])] != 1;
        if (keep >= 3) continue;
        for (int i = loff[static_cast<size_t>(l)]; i < loff[static_cast<size_t>(l) + 1]; ++i)
          if (state[static_cast<size_t>(lids[static_cast<size_t>(i)])] == 1) {
            state[static_cast<size_t>(lids[static_cast<size_t>(i)])] = 2;
            changed = true;
          }
      }
    }
    // Compact the loops in place.
    int w = 0;
    int start = 0;
    for (int l = 0; l < nloops; ++l) {
      const int i1 = loff[static_cast<size_t>(l) + 1];
      for (int i = start; i < i1; ++i)
        if (state[static_cast<size_t>(lids[static_cast<size_t>(i)])] != 1) lids[static_cast<size_t>(w++)] = lids[static_cast<size_t>(i)];
      start = i1;
      loff[static_cast<size_t>(l) + 1] = w;
    }
    lids.resize(static_cast<size_t>(w));
  }

  stage("collinear");
  // Polyhedra with their own vertex numbering.
  res.blocks.resize(static_cast<size_t>(nblocks));
  res.pinched.assign(static_cast<size_t>(nblocks), 0);
  {
    std::vector<int> local(V_.size(), -1), touched;
    std::vector<double> sine_scratch;
    for (int b = 0; b < nblocks; ++b) {
      Polyhedron& P = res.blocks[static_cast<size_t>(b)];
      touched.clear();
      P.faces.reserve(static_cast<size_t>(bloop[static_cast<size_t>(b) + 1] - bloop[static_cast<size_t>(b)]));
      P.vertices.reserve(static_cast<size_t>(loff[static_cast<size_t>(bloop[static_cast<size_t>(b) + 1])] -
                                             loff[static_cast<size_t>(bloop[static_cast<size_t>(b)])]) / 2 + 8);
      for (int l = bloop[static_cast<size_t>(b)]; l < bloop[static_cast<size_t>(b) + 1]; ++l) {
        std::vector<int> face;
        face.reserve(static_cast<size_t>(loff[static_cast<size_t>(l) + 1] - loff[static_cast<size_t>(l)]));
        for (int i = loff[static_cast<size_t>(l)]; i < loff[static_cast<size_t>(l) + 1]; ++i) {
          const int v = lids[static_cast<size_t>(i)];
          int& li = local[static_cast<size_t>(v)];
          if (li < 0) {
            li = static_cast<int>(P.vertices.size());
            P.vertices.push_back(V_[static_cast<size_t>(v)]);
            touched.push_back(v);
          }
          face.push_back(li);
        }
        start_at_corner(P.vertices, face, sine_scratch);
        P.faces.push_back(std::move(face));
      }
      for (int v : touched) local[static_cast<size_t>(v)] = -1;
      const int added = maybe_pinched[static_cast<size_t>(b)] ? split_pinched_edges(P) : 0;
      res.pinch_copies += added;
      res.pinched[static_cast<size_t>(b)] = added > 0;
    }
  }
  stage("compact");
  res.seconds_assemble += since(t1);
  const auto t2 = Clock::now();
  res.volumes.resize(res.blocks.size());
  size_t total_faces = 0;
  for (const Polyhedron& P : res.blocks) total_faces += P.faces.size();
  res.full_check = o_.check == MassCutOptions::Check::Full ||
                   (o_.check == MassCutOptions::Check::Auto && total_faces <= 200000);
  std::vector<int> invalid;
  std::string first_defect;
  for (size_t b = 0; b < res.blocks.size(); ++b) {
    res.volumes[b] = mass_properties(res.blocks[b]).volume;
    {
      // A pinched block's sheets touch along the pinch; find_defect's crossing test takes touching
      // for crossing, so such a block gets the basic check (its sheets bound interior-disjoint rock).
      const bool full = res.full_check && !res.pinched[b];
      if (auto d = full ? find_defect(res.blocks[b]) : find_defect_basic(res.blocks[b])) {
        if (invalid.empty()) first_defect = "block " + std::to_string(b + 1) + ": " + *d;
        invalid.push_back(static_cast<int>(b));
        if (round < 3) continue;
        if (const char* dbg = std::getenv("DDA_CUT_DEBUG")) {
          std::FILE* fo = std::fopen(dbg, "w");
          for (const Vec3& v : res.blocks[b].vertices) std::fprintf(fo, "v %.17g %.17g %.17g\n", v.x(), v.y(), v.z());
          for (const auto& f : res.blocks[b].faces) {
            std::fprintf(fo, "f");
            for (int i : f) std::fprintf(fo, " %d", i + 1);
            std::fprintf(fo, "\n");
          }
          std::fclose(fo);
        }
        throw std::runtime_error("cutblocks: internal error: block " + std::to_string(b + 1) + " is not a valid polyhedron (" + *d + ")");
      }
    }
  }
  res.seconds_validate += since(t2);
  if (invalid.empty()) break;
  // Block b's root piece: the block of each piece is known from this round's numbering.
  std::vector<int> root_of_block(static_cast<size_t>(nblocks), -1);
  for (int p = 0; p < npieces; ++p) root_of_block[static_cast<size_t>(block_of_piece[static_cast<size_t>(p)])] = block_uf.find(p);
  for (int b : invalid) {
    const int rs = block_uf.find(root_of_block[static_cast<size_t>(b)]);
    if (!merge_into_neighbour(rs))
      throw std::runtime_error("cutblocks: internal error: " + first_defect + ", and it has no neighbour to merge into");
    ++res.invalid_merged;
  }
  }  // assembly rounds
  res.mass_volume = mass_volume(g_, s_);
  return res;
}

}  // namespace

double mass_volume(const ObtGrid& g, const MassSurfaces& s) {
  double v = 0;
  const double a = 0.5 * g.cell_size * g.cell_size;
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      if (!s.cell_in[static_cast<size_t>(c) * g.nrows + r]) continue;
      auto d = [&](int dc, int dr) {
        const size_t id = static_cast<size_t>(g.vertex_id(c + dc, r + dr));
        return s.top[id] - s.bottom[id];
      };
      v += a * (d(0, 0) + d(1, 0) + d(1, 1)) / 3 + a * (d(0, 0) + d(1, 1) + d(0, 1)) / 3;
    }
  return v;
}

MassCutResult cut_mass(const ObtGrid& grid, const MassSurfaces& surfaces, const MassCutOptions& options) {
  Cutter c(grid, surfaces, options);
  return c.run();
}

}  // namespace dda
