#pragma once
// The plane cutter's first half (internal to libdda/cut): the mass as one convex prism per OBT
// triangle, each split by every plane that crosses it into convex fragments whose faces are
// stored flat with a tag saying what surface each lies on. A new vertex is made once per (edge,
// plane) in the cut-vertex map, so that fragments that share a face share its vertices exactly.
// Pass 1 finds the prisms no plane crosses (and their labels); pass 2 emits the fragments: an
// uncut prism leaves out its sides towards uncut prisms of its label and is joined to them
// directly, a cut prism is split.
#include <cstdint>
#include <utility>
#include <vector>

#include "cut/mass_planes.h"

namespace dda::mass_cut {

// Face tags: what surface a face lies on. Faces with the same tag are coplanar by construction.
enum TagKind : std::int64_t { kTop = 0, kBottom = 1, kXLine = 2, kYLine = 3, kDiag = 4, kPlane = 5 };
constexpr int kTagShift = 56;
inline std::int64_t make_tag(std::int64_t kind, std::int64_t idx) { return (kind << kTagShift) | idx; }
inline int tag_kind(std::int64_t t) { return static_cast<int>(t >> kTagShift); }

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

/// The fragments (convex pieces) with their faces, stored flat: face f has the vertex ids
/// ids[off[f] .. off[f + 1]), the tag tag[f] and belongs to fragment frag[f].
struct Fragments {
  std::vector<int> ids, off{0}, frag;
  std::vector<std::int64_t> tag;
  std::vector<int> label;     ///< per fragment
  std::vector<double> volume;  ///< per fragment
  int faces() const { return static_cast<int>(tag.size()); }
  int count() const { return static_cast<int>(label.size()); }
};

/// The prisms over the OBT triangles of the mass: triangle t = 2 cell + k of cell c * nrows + r.
class Prisms {
 public:
  Prisms(const ObtGrid& g, const MassSurfaces& s) : g_(g), s_(s) {}
  int count() const { return static_cast<int>(g_.triangle_count()); }
  bool in_mass(int t) const { return s_.cell_in[static_cast<size_t>(t / 2)] != 0; }
  int top_id(int v) const { return 2 * v; }
  int bot_id(int v) const { return zero_thickness(v) ? 2 * v : 2 * v + 1; }
  bool zero_thickness(int v) const { return s_.bottom[static_cast<size_t>(v)] == s_.top[static_cast<size_t>(v)]; }
  void triangle_vertices(int t, int vv[3]) const;
  /// The tag of side i (edge i -> i+1) of triangle t.
  std::int64_t side_tag(int t, int i) const;
  /// The prism over triangle t: bottom, top, then the three sides (edge i -> i+1 of the triangle).
  void build(int t, Piece& p) const;
  /// The triangle of the mass across side i of triangle t, or -1.
  int neighbour(int t, int i) const;

 private:
  const ObtGrid& g_;
  const MassSurfaces& s_;
};

/// Splits convex pieces by planes, making each new vertex once. It owns the vertex pool while it
/// cuts (the pool grows with the cut vertices; release() hands it back), the cut-vertex map and
/// scratch.
class PieceSplitter {
 public:
  PieceSplitter(VertexPool pool, const Planes& planes) : pool_(std::move(pool)), planes_(planes) {}
  void reserve(size_t cuts) {
    pool_.V.reserve(pool_.V.size() + 3 * cuts);
    cut_vertices_.reserve(cuts);
  }
  const VertexPool& pool() const { return pool_; }
  const std::vector<Vec3>& vertices() const { return pool_.V; }
  VertexPool release() { return std::move(pool_); }
  /// Planes k0..k1 of a family are the candidates to cross the piece.
  void crossing_range(const Piece& p, int family, long& k0, long& k1) const;
  /// Splits a convex piece by plane k of a family into the part below (n . x < d) and above.
  /// Returns false (and leaves neg/pos unspecified) when the plane does not cut it.
  bool split(const Piece& in, int family, long k, Piece& neg, Piece& pos);

 private:
  struct CutKey {
    int a, b;
    std::uint64_t plane;
    bool operator==(const CutKey& o) const { return a == o.a && b == o.b && plane == o.plane; }
  };
  // Open-addressing hash map CutKey -> vertex id (no allocation per entry).
  class CutVertexMap {
   public:
    void reserve(size_t n);
    // The id stored for k, or -1 after reserving a slot that the caller must fill.
    int* find_or_slot(const CutKey& k);

   private:
    struct Slot {
      CutKey key{0, 0, 0};
      int value = -1;
    };
    void rehash(size_t cap);
    std::vector<Slot> slots_;
    size_t size_ = 0;
  };
  double dist(int id, const Vec3& n, double d) const { return n.dot(pool_.V[static_cast<size_t>(id)]) - d; }
  int side(int id, const Vec3& n, double d) const {
    const double s = dist(id, n, d);
    return s > pool_.eps ? 1 : (s < -pool_.eps ? -1 : 0);
  }
  bool crosses(const Piece& p, const Vec3& n, double d) const {
    bool neg = false, pos = false;
    for (int id : p.ids) {
      const int s = side(id, n, d);
      neg |= s < 0;
      pos |= s > 0;
      if (neg && pos) return true;
    }
    return false;
  }
  int cut_vertex(int a, int b, std::uint64_t pk, const Vec3& n, double d);
  // The cap of the lower part (outward +n) from its on-plane edges, into cap_; false if none.
  bool chain_cap(const Piece& neg, const Vec3& n, double d);

  VertexPool pool_;
  const Planes& planes_;
  CutVertexMap cut_vertices_;
  std::vector<int> pn_, pp_, cap_, tmp_;
  std::vector<std::pair<int, int>> cap_edges_, nxt_;
};

/// Pass 1: per triangle, -2 not in the mass (or of zero thickness), -1 cut by a plane, else the
/// label of the uncut prism; uncut prisms get the first fragment ids, in triangle order.
struct PrismClasses {
  std::vector<int> label, frag;
  long prisms = 0, prisms_cut = 0;
  int uncut = 0;
};
PrismClasses classify_prisms(const Prisms& prisms, const Planes& planes, const VertexPool& pool, Labels& labels);

/// Pass 2, uncut prisms: each emitted without its sides towards uncut prisms of its label;
/// returns those neighbours as fragment pairs to join.
std::vector<std::pair<int, int>> emit_uncut_prisms(const Prisms& prisms, const PrismClasses& classes,
                                                   const VertexPool& pool, Fragments& out);
/// Pass 2, cut prisms: each split by every plane of every family, in one global order.
void split_cut_prisms(const Prisms& prisms, const PrismClasses& classes, const Planes& planes, PieceSplitter& splitter,
                      Labels& labels, Fragments& out);

}  // namespace dda::mass_cut
