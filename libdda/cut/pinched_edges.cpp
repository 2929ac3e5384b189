// Pinched edges of a block built by the plane cutter: vertex copies or midpoints so that every
// edge belongs to two faces (cut/pinched_edges.h).
#include "cut/pinched_edges.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

#include "cut/union_find.h"

namespace dda::mass_cut {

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

}  // namespace dda::mass_cut
