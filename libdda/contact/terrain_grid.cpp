// The OBT held as a grid (contact/terrain_grid.h). One concept over ~500 lines: the OBT
// polyhedron's ids, classification and adjacency computed from the grid, and the patches that
// show the narrow phase part of it; every function answers "what would the polyhedron say".
#include "contact/terrain_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "model/scene.h"

namespace dda {

namespace {
constexpr int kSouth = 0, kEast = 1, kNorth = 2, kWest = 3, kBase = 4;  // wall f = triangles + k
constexpr int kAlongX = 0, kAlongY = 1, kDiagonal = 2;  // top edges from vertex (c, r): to (c+1, r), (c, r+1), (c+1, r+1)

template <class T>
size_t held(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace

TerrainGrid::TerrainGrid(const Terrain& t, double flat_length, double eps_ang)
    : grid_(t.grid), z_(t.z), base_z_(t.base_z) {
  const ObtGrid& g = grid_;
  if (g.first_top_vertex != 0 || g.start_fid != 0)
    throw std::invalid_argument("TerrainGrid: expects first_top_vertex = start_fid = 0");
  const std::string size_problem = grid_size_problem(g);
  if (!size_problem.empty()) throw std::invalid_argument("TerrainGrid: " + size_problem);
  if (static_cast<long long>(z_.size()) != g.vertex_count())
    throw std::invalid_argument("TerrainGrid: elevation count does not match the grid");
  if (!(flat_length > 0)) throw std::invalid_argument("TerrainGrid: flat_length must be > 0");
  const int C = g.ncols, R = g.nrows;
  nv_top_ = g.vertex_count();
  nf_top_ = g.triangle_count();
  ne_top_ = 3LL * C * R + C + R;
  if (num_edges() > std::numeric_limits<int>::max())
    throw std::invalid_argument("TerrainGrid: grid of " + std::to_string(C) + " x " + std::to_string(R) +
                                " cells has more than 2^31 - 1 edges");

  std::vector<int> loop;
  for (int k = 0; k < 5; ++k) {
    face_loop(static_cast<int>(nf_top_) + k, loop);
    auto at = [&](size_t i) { return vertex(loop[i]); };
    wall_normal_[k] = loop_normal(loop.size(), at);
    wall_convex_[k] = loop_convex(loop.size(), at, wall_normal_[k]);
  }

  // Edge kinds (build_topology's classify_edge), vertex kinds from them.
  edge_kind_.assign(static_cast<size_t>(num_edges()), EdgeKind::Flat);
  vertex_kind_.assign(static_cast<size_t>(num_vertices()), VertexKind::Flat);
  shortest_edge_ = 1e300;
  convex_ = true;
  std::vector<int> la, lb;
  auto record = [&](long long e, int a, int b, EdgeKind kind) {
    edge_kind_[static_cast<size_t>(e)] = kind;
    if (kind == EdgeKind::Flat) return;
    if (kind == EdgeKind::Reflex) convex_ = false;
    for (int v : {a, b}) {
      VertexKind& vk = vertex_kind_[static_cast<size_t>(v)];
      if (kind == EdgeKind::Reflex) vk = VertexKind::Concave;
      else if (vk == VertexKind::Flat) vk = VertexKind::Convex;
    }
  };
  // The normals of the triangles of columns c - 1 and c (the edges of vertex column c lie in them).
  std::vector<Vec3> prev_n(2 * static_cast<size_t>(R)), cur_n(2 * static_cast<size_t>(R));
  int cur_c = -1;
  auto normal = [&](int f, std::vector<int>& l) {
    if (f < nf_top_) {
      const int c = f / (2 * R);
      if (c == cur_c) return cur_n[static_cast<size_t>(f - 2 * R * c)];
      if (c == cur_c - 1) return prev_n[static_cast<size_t>(f - 2 * R * c)];
    }
    return face_normal_of(f, l);
  };
  auto classify = [&](int a, int b) {
    std::array<int, 2> f{};
    edge_faces(a, b, f);
    const long long e = edge_id(a, b);
    const Vec3 xa = vertex(std::min(a, b)), xb = vertex(std::max(a, b));
    shortest_edge_ = std::min(shortest_edge_, (xb - xa).norm());
    const Vec3 n1 = normal(f[0], la), n2 = normal(f[1], lb);
    // A top triangle's reach first: a wall's costs a pass over its side.
    const bool swap = f[0] >= nf_top_;
    const EdgeKind kind = classify_edge(xa, xb, n1, n2, eps_ang, flat_length, [&](int s) {
      std::vector<int>& l = s == 0 ? la : lb;
      face_loop(f[static_cast<size_t>(swap ? 1 - s : s)], l);
      return reach_across(l.size(), [&](size_t k) { return vertex(l[k]); }, xa, xb);
    });
    record(e, a, b, kind);
  };
  // An edge between two top triangles: classify's arithmetic, with the faces (edge_faces' rule:
  // t0 the one whose loop runs from a to b), their normals and vertices (face_loop's order) known
  // from the cell, without the id arithmetic (most of the build on a big OBT).
  // classify_edge asks reach(s) only for kink * reach(s) < flat_length. A triangle's reach_across
  // is the distance of its third vertex from the edge's line up to rounding (~1e-14 of the longest
  // edge L of a top triangle): estimated from one cross product, the answer is certain unless
  // kink * reach is within 1e-12 L of flat_length; 0 or infinity then give classify_edge that
  // answer, reach_across itself the close ones. The same kinds, at a third of the cost.
  using Tri = std::array<Vec3, 3>;
  double shortest2 = HUGE_VAL;  // of the top-triangle edges classified below: min norm = sqrt(min squaredNorm)
  const auto [zlo, zhi] = std::minmax_element(z_.begin(), z_.end());
  const double reach_slack = 1e-12 * std::sqrt(2 * g.cell_size * g.cell_size + (*zhi - *zlo) * (*zhi - *zlo)) + 1e-300;
  auto classify_top = [&](long long e, int a, int b, const Vec3& xa, const Vec3& xb, const Vec3& n1, const Vec3& n2,
                          const Tri& t0, int third0, const Tri& t1, int third1) {
    const Vec3 ev = xb - xa;
    const double e2 = ev.squaredNorm();
    shortest2 = std::min(shortest2, e2);
    const double kink = n1.cross(n2).norm();  // as classify_edge computes it
    const EdgeKind kind = classify_edge(xa, xb, n1, n2, eps_ang, flat_length, [&](int s) {
      const Tri& t = s == 0 ? t0 : t1;
      const double d = std::sqrt((t[s == 0 ? third0 : third1] - xa).cross(ev).squaredNorm() / e2);
      if (kink * (d + reach_slack) < flat_length) return 0.0;
      if (kink * (d - reach_slack) >= flat_length) return HUGE_VAL;
      return reach_across(t.size(), [&](size_t k) { return t[k]; }, xa, xb);
    });
    record(e, a, b, kind);
  };
  auto at = [&](int c, int r) { return Vec3(g.vertex_x(c), g.vertex_y(r), z_[static_cast<size_t>(top(c, r))]); };
  auto tri = [&](int c, int r, int k) {  // face_loop of face_id(c, r, k)
    return k == 0 ? Tri{at(c, r), at(c + 1, r), at(c + 1, r + 1)} : Tri{at(c, r), at(c + 1, r + 1), at(c, r + 1)};
  };
  for (int c = 0; c <= C; ++c) {
    std::swap(prev_n, cur_n);
    cur_c = -1;  // while it is filled
    if (c < C)  // face_normal_of(face_id(c, r, k)), from the cell's vertices
      for (int r = 0; r < R; ++r)
        for (int k = 0; k < 2; ++k) {
          const Tri t = tri(c, r, k);
          cur_n[2 * static_cast<size_t>(r) + static_cast<size_t>(k)] = loop_normal(t.size(), [&](size_t i) { return t[i]; });
        }
    cur_c = c;
    for (int r = 0; r <= R; ++r) {
      const int v = top(c, r);
      const Vec3 xv = at(c, r);
      if (c < C) {  // along x: faces (c, r, 0) and (c, r - 1, 1)
        if (r > 0 && r < R)
          classify_top(top_edge_id(c, r, kAlongX), v, top(c + 1, r), xv, at(c + 1, r), cur_n[2 * static_cast<size_t>(r)],
                       cur_n[2 * static_cast<size_t>(r - 1) + 1], tri(c, r, 0), 2, tri(c, r - 1, 1), 0);
        else
          classify(v, top(c + 1, r));
      }
      if (r < R) {  // along y: faces (c - 1, r, 0) and (c, r, 1)
        if (c > 0 && c < C)
          classify_top(top_edge_id(c, r, kAlongY), v, top(c, r + 1), xv, at(c, r + 1), prev_n[2 * static_cast<size_t>(r)],
                       cur_n[2 * static_cast<size_t>(r) + 1], tri(c - 1, r, 0), 0, tri(c, r, 1), 1);
        else
          classify(v, top(c, r + 1));
      }
      if (c < C && r < R)  // the diagonal: faces (c, r, 1) and (c, r, 0)
        classify_top(top_edge_id(c, r, kDiagonal), v, top(c + 1, r + 1), xv, at(c + 1, r + 1), cur_n[2 * static_cast<size_t>(r) + 1],
                     cur_n[2 * static_cast<size_t>(r)], tri(c, r, 1), 2, tri(c, r, 0), 1);
    }
  }
  cur_c = -1;
  shortest_edge_ = std::min(shortest_edge_, std::sqrt(shortest2));
  const int V = static_cast<int>(nv_top_);
  const int b00 = V, b10 = V + 1, b11 = V + 2, b01 = V + 3;
  for (const auto& ab : {std::make_pair(b00, b10), std::make_pair(top(C, 0), b10), std::make_pair(top(0, 0), b00),
                         std::make_pair(b10, b11), std::make_pair(top(C, R), b11), std::make_pair(b11, b01),
                         std::make_pair(top(0, R), b01), std::make_pair(b00, b01)})
    classify(ab.first, ab.second);

  // Coplanar clusters over flat edges, numbered by their lowest face (build_topology): the
  // union-find's roots are the lowest faces of their sets, then each face gets its root's number.
  const int F = num_faces();
  cluster_.resize(static_cast<size_t>(F));
  std::iota(cluster_.begin(), cluster_.end(), 0);
  auto join = [&](int a, int b) {
    if (edge_kind_[static_cast<size_t>(edge_id(a, b))] != EdgeKind::Flat) return;
    std::array<int, 2> f{};
    edge_faces(a, b, f);
    const int x = cluster_root(cluster_, f[0]), y = cluster_root(cluster_, f[1]);
    if (x != y) cluster_[std::max(x, y)] = std::min(x, y);
  };
  auto join_top = [&](long long e, int f0, int f1) {  // join's rule, the faces known from the cell
    if (edge_kind_[static_cast<size_t>(e)] != EdgeKind::Flat) return;
    const int x = cluster_root(cluster_, f0), y = cluster_root(cluster_, f1);
    if (x != y) cluster_[std::max(x, y)] = std::min(x, y);
  };
  for (int c = 0; c <= C; ++c)
    for (int r = 0; r <= R; ++r) {
      if (c < C) {
        if (r > 0 && r < R) join_top(top_edge_id(c, r, kAlongX), g.face_id(c, r, 0), g.face_id(c, r - 1, 1));
        else join(top(c, r), top(c + 1, r));
      }
      if (r < R) {
        if (c > 0 && c < C) join_top(top_edge_id(c, r, kAlongY), g.face_id(c - 1, r, 0), g.face_id(c, r, 1));
        else join(top(c, r), top(c, r + 1));
      }
      if (c < C && r < R) join_top(top_edge_id(c, r, kDiagonal), g.face_id(c, r, 1), g.face_id(c, r, 0));
    }
  for (const auto& ab : {std::make_pair(b00, b10), std::make_pair(top(C, 0), b10), std::make_pair(top(0, 0), b00),
                         std::make_pair(b10, b11), std::make_pair(top(C, R), b11), std::make_pair(b11, b01),
                         std::make_pair(top(0, R), b01), std::make_pair(b00, b01)})
    join(ab.first, ab.second);
  for (int f = 0; f < F; ++f) cluster_[f] = cluster_[f] == f ? f : cluster_root(cluster_, cluster_[f]);  // roots
  int next = 0;
  for (int f = 0; f < F; ++f) {
    const int root = cluster_[f];  // < f, already numbered, unless f is a root
    cluster_[f] = root == f ? next++ : cluster_[root];
  }
}

Vec3 TerrainGrid::vertex(int v) const {
  const ObtGrid& g = grid_;
  if (v < nv_top_) {
    const int c = v / (g.nrows + 1), r = v % (g.nrows + 1);
    return Vec3(g.vertex_x(c), g.vertex_y(r), z_[static_cast<size_t>(v)]);
  }
  switch (v - nv_top_) {
    case 0: return Vec3(g.x0, g.y0, base_z_);
    case 1: return Vec3(g.x1(), g.y0, base_z_);
    case 2: return Vec3(g.x1(), g.y1(), base_z_);
    default: return Vec3(g.x0, g.y1(), base_z_);
  }
}

void TerrainGrid::face_loop(int f, std::vector<int>& out) const {
  const int C = grid_.ncols, R = grid_.nrows;
  out.clear();
  if (f < nf_top_) {
    const int cell = f / 2, c = cell / R, r = cell % R;
    if (f % 2 == 0) out.insert(out.end(), {top(c, r), top(c + 1, r), top(c + 1, r + 1)});
    else out.insert(out.end(), {top(c, r), top(c + 1, r + 1), top(c, r + 1)});
    return;
  }
  const int V = static_cast<int>(nv_top_);
  const int b00 = V, b10 = V + 1, b11 = V + 2, b01 = V + 3;
  switch (f - nf_top_) {
    case kSouth:
      out.insert(out.end(), {b00, b10});
      for (int c = C; c >= 0; --c) out.push_back(top(c, 0));
      break;
    case kEast:
      out.insert(out.end(), {b10, b11});
      for (int r = R; r >= 0; --r) out.push_back(top(C, r));
      break;
    case kNorth:
      out.insert(out.end(), {b11, b01});
      for (int c = 0; c <= C; ++c) out.push_back(top(c, R));
      break;
    case kWest:
      out.insert(out.end(), {b01, b00});
      for (int r = 0; r <= R; ++r) out.push_back(top(0, r));
      break;
    default: out.insert(out.end(), {b00, b01, b11, b10}); break;
  }
}

Vec3 TerrainGrid::face_normal_of(int f, std::vector<int>& loop) const {
  if (f >= nf_top_) return wall_normal_[static_cast<size_t>(f - nf_top_)];
  face_loop(f, loop);
  return loop_normal(loop.size(), [&](size_t k) { return vertex(loop[k]); });
}

long long TerrainGrid::edge_id(int a, int b) const {
  if (a > b) std::swap(a, b);
  const int C = grid_.ncols, R = grid_.nrows;
  const int V = static_cast<int>(nv_top_);
  if (a < 0 || b >= V + 4 || a == b) return -1;
  if (b < V) {
    const int ca = a / (R + 1), ra = a % (R + 1), cb = b / (R + 1), rb = b % (R + 1);
    if (cb == ca && rb == ra + 1) return top_edge_id(ca, ra, kAlongY);
    if (cb == ca + 1 && rb == ra) return top_edge_id(ca, ra, kAlongX);
    if (cb == ca + 1 && rb == ra + 1) return top_edge_id(ca, ra, kDiagonal);
    return -1;
  }
  const int b00 = V, b10 = V + 1, b11 = V + 2, b01 = V + 3;
  const long long E = ne_top_;
  if (a == b00 && b == b10) return E;
  if (a == top(C, 0) && b == b10) return E + 1;
  if (a == top(0, 0) && b == b00) return E + 2;
  if (a == b10 && b == b11) return E + 3;
  if (a == top(C, R) && b == b11) return E + 4;
  if (a == b11 && b == b01) return E + 5;
  if (a == top(0, R) && b == b01) return E + 6;
  if (a == b00 && b == b01) return E + 7;
  return -1;
}

long long TerrainGrid::top_edge_id(int c, int r, int dir) const {
  const int R = grid_.nrows;
  // First edge of cell (c, r) in build_topology's order: cells before it add 3 edges, one more
  // on row 0 (the bottom edge) and on column 0 (the left edge).
  auto base = [&](long long cc, long long rr) {
    return (cc == 0 ? 4 * rr : 4LL * R + 1 + (cc - 1) * (3LL * R + 1) + 3 * rr) + (rr > 0 ? 1 : 0);
  };
  auto bottom = [](int rr) { return rr == 0 ? 1LL : 0LL; };
  if (dir == kAlongY)  // the left edge of (0, r) or the right edge of (c - 1, r)
    return c == 0 ? base(0, r) + bottom(r) + 3 : base(c - 1, r) + bottom(r);
  if (dir == kAlongX)  // the bottom edge of (c, 0) or the top edge of (c, r - 1)
    return r == 0 ? base(c, 0) : base(c, r - 1) + bottom(r - 1) + 2;
  return base(c, r) + bottom(r) + 1;  // the diagonal
}

bool TerrainGrid::edge_faces(int a, int b, std::array<int, 2>& f) const {
  if (a > b) std::swap(a, b);
  if (edge_id(a, b) < 0) return false;
  const int C = grid_.ncols, R = grid_.nrows;
  const int V = static_cast<int>(nv_top_), T = static_cast<int>(nf_top_);
  if (b < V) {
    const int ca = a / (R + 1), ra = a % (R + 1), cb = b / (R + 1), rb = b % (R + 1);
    if (cb == ca && rb == ra + 1)
      f = {ca > 0 ? grid_.face_id(ca - 1, ra, 0) : T + kWest, ca < C ? grid_.face_id(ca, ra, 1) : T + kEast};
    else if (rb == ra)
      f = {ra < R ? grid_.face_id(ca, ra, 0) : T + kNorth, ra > 0 ? grid_.face_id(ca, ra - 1, 1) : T + kSouth};
    else
      f = {grid_.face_id(ca, ra, 1), grid_.face_id(ca, ra, 0)};
    return true;
  }
  switch (edge_id(a, b) - ne_top_) {
    case 0: f = {T + kSouth, T + kBase}; break;
    case 1: f = {T + kEast, T + kSouth}; break;
    case 2: f = {T + kSouth, T + kWest}; break;
    case 3: f = {T + kEast, T + kBase}; break;
    case 4: f = {T + kNorth, T + kEast}; break;
    case 5: f = {T + kNorth, T + kBase}; break;
    case 6: f = {T + kWest, T + kNorth}; break;
    default: f = {T + kBase, T + kWest}; break;
  }
  return true;
}

std::int64_t TerrainGrid::face_key(int f) const {
  // The lowest vertex of the loop and the one after it: for a top triangle its first vertex
  // v00; for a wall the lowest top vertex of its side (the base corners come last).
  const int C = grid_.ncols, R = grid_.nrows;
  auto key = [](int v, int next) { return (static_cast<std::int64_t>(v) << 32) | static_cast<std::int64_t>(next); };
  if (f < nf_top_) {
    const int cell = f / 2, c = cell / R, r = cell % R;
    return key(top(c, r), f % 2 == 0 ? top(c + 1, r) : top(c + 1, r + 1));
  }
  const int V = static_cast<int>(nv_top_);
  switch (f - nf_top_) {
    case kSouth: return key(top(0, 0), V);                // ..., v(0,0), b00
    case kEast: return key(top(C, 0), V + 1);             // ..., v(C,0), b10
    case kNorth: return key(top(0, R), top(1, R));
    case kWest: return key(top(0, 0), top(0, 1));
    default: return key(V, V + 3);                        // b00, b01
  }
}

int TerrainGrid::star_faces(int v, std::array<int, 10>& out) const {
  const int C = grid_.ncols, R = grid_.nrows, T = static_cast<int>(nf_top_);
  int n = 0;
  if (v >= nv_top_) {
    switch (v - nv_top_) {
      case 0: out[n++] = T + kSouth; out[n++] = T + kWest; break;
      case 1: out[n++] = T + kSouth; out[n++] = T + kEast; break;
      case 2: out[n++] = T + kEast; out[n++] = T + kNorth; break;
      default: out[n++] = T + kNorth; out[n++] = T + kWest; break;
    }
    out[n++] = T + kBase;
    return n;
  }
  const int c = v / (R + 1), r = v % (R + 1);
  if (c > 0 && r > 0) {
    out[n++] = grid_.face_id(c - 1, r - 1, 0);
    out[n++] = grid_.face_id(c - 1, r - 1, 1);
  }
  if (c > 0 && r < R) out[n++] = grid_.face_id(c - 1, r, 0);
  if (c < C && r > 0) out[n++] = grid_.face_id(c, r - 1, 1);
  if (c < C && r < R) {
    out[n++] = grid_.face_id(c, r, 0);
    out[n++] = grid_.face_id(c, r, 1);
  }
  if (r == 0) out[n++] = T + kSouth;
  if (c == C) out[n++] = T + kEast;
  if (r == R) out[n++] = T + kNorth;
  if (c == 0) out[n++] = T + kWest;
  return n;
}

double TerrainGrid::zmax(int c0, int c1, int r0, int r1) const {
  double z = -std::numeric_limits<double>::infinity();
  for (int c = c0; c <= c1; ++c)
    for (int r = r0; r <= r1; ++r) z = std::max(z, z_[static_cast<size_t>(top(c, r))]);
  return z;
}

bool TerrainGrid::face_has_vertex(int f, int v) const {
  if (v < 0 || v >= num_vertices()) return false;
  std::array<int, 10> s{};
  const int n = star_faces(v, s);
  return std::find(s.begin(), s.begin() + n, f) != s.begin() + n;
}

bool TerrainGrid::face_touches_edge(int f, int a, int b) const {
  std::array<int, 2> ef{};
  if (f < 0 || f >= num_faces() || a < 0 || b < 0 || a >= num_vertices() || b >= num_vertices() || !edge_faces(a, b, ef)) return false;
  return ef[0] == f || ef[1] == f || cluster(ef[0]) == cluster(f) || cluster(ef[1]) == cluster(f);
}

bool TerrainGrid::faces_adjacent(int f, int g) const {
  if (f < 0 || g < 0 || f >= num_faces() || g >= num_faces()) return false;
  if (cluster(f) == cluster(g)) return true;
  std::vector<int> loop;
  face_loop(f, loop);
  std::array<int, 2> ef{};
  for (size_t k = 0; k < loop.size(); ++k)
    if (edge_faces(loop[k], loop[(k + 1) % loop.size()], ef) && (ef[0] == g || ef[1] == g)) return true;
  return false;
}

void TerrainGrid::build_patch(const std::vector<int>& faces, TerrainPatch& p) const {
  p.window = faces;
  std::vector<int>& loop = p.loop;
  // The window's vertices, every face of their stars, the vertices of those faces.
  std::vector<int>& wverts = p.verts;  // global for now
  wverts.clear();
  for (int f : faces) {
    face_loop(f, loop);
    wverts.insert(wverts.end(), loop.begin(), loop.end());
  }
  std::sort(wverts.begin(), wverts.end());
  wverts.erase(std::unique(wverts.begin(), wverts.end()), wverts.end());
  std::vector<int>& pf = p.face_global;
  pf.assign(faces.begin(), faces.end());
  std::array<int, 10> star{};
  for (int v : wverts) {
    const int n = star_faces(v, star);
    pf.insert(pf.end(), star.begin(), star.begin() + n);
  }
  std::sort(pf.begin(), pf.end());
  pf.erase(std::unique(pf.begin(), pf.end()), pf.end());
  std::vector<int>& pv = p.vertex_global;
  pv.clear();
  Polyhedron& P = p.shape;
  P.faces.resize(pf.size());
  for (size_t k = 0; k < pf.size(); ++k) {
    face_loop(pf[k], P.faces[k]);
    pv.insert(pv.end(), P.faces[k].begin(), P.faces[k].end());
  }
  std::sort(pv.begin(), pv.end());
  pv.erase(std::unique(pv.begin(), pv.end()), pv.end());
  auto local_vertex = [&](int v) { return static_cast<int>(std::lower_bound(pv.begin(), pv.end(), v) - pv.begin()); };
  auto local_face = [&](int f) { return static_cast<int>(std::lower_bound(pf.begin(), pf.end(), f) - pf.begin()); };
  P.vertices.resize(pv.size());
  for (size_t k = 0; k < pv.size(); ++k) P.vertices[k] = vertex(pv[k]);

  // Edges in global order, then the topology in local ids with the global classification.
  Topology& t = p.topo;
  using GlobalEdge = TerrainPatch::EdgeRef;
  std::vector<GlobalEdge>& ge = p.edge_refs;
  ge.clear();
  auto by_id = [](const GlobalEdge& x, const GlobalEdge& y) { return x.id < y.id; };
  for (const auto& l : P.faces)
    for (size_t k = 0; k < l.size(); ++k) {
      const int a = std::min(l[k], l[(k + 1) % l.size()]), b = std::max(l[k], l[(k + 1) % l.size()]);
      ge.push_back({edge_id(a, b), a, b});
    }
  std::sort(ge.begin(), ge.end(), by_id);
  ge.erase(std::unique(ge.begin(), ge.end(), [](const GlobalEdge& x, const GlobalEdge& y) { return x.id == y.id; }),
           ge.end());
  const int ne = static_cast<int>(ge.size());
  t.num_vertices = static_cast<int>(pv.size());
  t.num_faces = static_cast<int>(pf.size());
  t.edge_v.resize(ne);
  t.edge_f.assign(ne, {-1, -1});
  t.edge_kind.resize(ne);
  for (int e = 0; e < ne; ++e) {
    t.edge_v[e] = {local_vertex(ge[e].a), local_vertex(ge[e].b)};
    t.edge_kind[e] = edge_kind(ge[e].id);
  }
  t.face_offset.assign(pf.size() + 1, 0);
  t.face_edges.clear();
  t.face_convex.resize(pf.size());
  t.face_key.resize(pf.size());
  t.cluster.resize(pf.size());
  t.cluster_min_face.clear();
  for (size_t f = 0; f < pf.size(); ++f) {
    const std::vector<int>& gl = P.faces[f];  // still global
    for (size_t k = 0; k < gl.size(); ++k) {
      const int a = gl[k], b = gl[(k + 1) % gl.size()];
      const long long id = edge_id(a, b);
      const int e = static_cast<int>(std::lower_bound(ge.begin(), ge.end(), GlobalEdge{id, 0, 0}, by_id) - ge.begin());
      t.edge_f[e][a < b ? 0 : 1] = static_cast<int>(f);
      t.face_edges.push_back(e);
    }
    t.face_offset[f + 1] = static_cast<int>(t.face_edges.size());
    if (pf[f] < nf_top_) {
      auto at = [&](size_t k) { return vertex(gl[k]); };
      t.face_convex[f] = loop_convex(gl.size(), at, loop_normal(gl.size(), at));
    } else {
      t.face_convex[f] = wall_convex_[static_cast<size_t>(pf[f] - nf_top_)];
    }
    t.face_key[f] = face_key(pf[f]);
    t.cluster[f] = cluster(pf[f]);
  }
  // Edges on the patch's outline have one face here: both slots name it (only the window's
  // features and their stars are read, and their edges have both faces in the patch).
  for (auto& ef : t.edge_f) {
    if (ef[0] < 0) ef[0] = ef[1];
    if (ef[1] < 0) ef[1] = ef[0];
  }
  for (auto& l : P.faces)
    for (int& v : l) v = local_vertex(v);
  // Vertex stars: edges in increasing id, faces in increasing id (build_topology's order).
  const int nv = t.num_vertices;
  t.vedge_offset.assign(nv + 1, 0);
  t.vface_offset.assign(nv + 1, 0);
  for (const auto& ev : t.edge_v) {
    ++t.vedge_offset[ev[0] + 1];
    ++t.vedge_offset[ev[1] + 1];
  }
  for (const auto& l : P.faces)
    for (int v : l) ++t.vface_offset[v + 1];
  for (int v = 0; v < nv; ++v) {
    t.vedge_offset[v + 1] += t.vedge_offset[v];
    t.vface_offset[v + 1] += t.vface_offset[v];
  }
  t.vedges.resize(static_cast<size_t>(t.vedge_offset[nv]));
  t.vfaces.resize(static_cast<size_t>(t.vface_offset[nv]));
  std::vector<int>& fill = p.fill;
  fill.assign(t.vedge_offset.begin(), t.vedge_offset.end() - 1);
  for (int e = 0; e < ne; ++e) {
    t.vedges[fill[t.edge_v[e][0]]++] = e;
    t.vedges[fill[t.edge_v[e][1]]++] = e;
  }
  fill.assign(t.vface_offset.begin(), t.vface_offset.end() - 1);
  for (size_t f = 0; f < P.faces.size(); ++f)
    for (int v : P.faces[f]) t.vfaces[fill[v]++] = static_cast<int>(f);
  t.vertex_kind.resize(nv);
  for (int v = 0; v < nv; ++v) t.vertex_kind[v] = vertex_kind(pv[v]);
  t.shortest_edge = shortest_edge_;
  t.size = 0;  // not used for the OBT
  t.convex = convex_;
  t.part = true;
  p.frame.prepare(P, t);

  // The window in local ids.
  for (int& v : wverts) v = local_vertex(v);
  p.faces.clear();
  p.edges.clear();
  for (int f : faces) {
    const int lf = local_face(f);
    p.faces.push_back(lf);
    p.edges.insert(p.edges.end(), t.face_edges.begin() + t.face_offset[lf], t.face_edges.begin() + t.face_offset[lf + 1]);
  }
  std::sort(p.edges.begin(), p.edges.end());
  p.edges.erase(std::unique(p.edges.begin(), p.edges.end()), p.edges.end());
}

void TerrainGrid::build_full_patch(TerrainPatch& p) const {
  std::vector<int> all(static_cast<size_t>(num_faces()));
  std::iota(all.begin(), all.end(), 0);
  build_patch(all, p);
}

size_t TerrainGrid::bytes() const {
  return sizeof(*this) + held(z_) + held(edge_kind_) + held(vertex_kind_) + held(cluster_);
}

size_t TerrainPatch::bytes() const {
  size_t n = sizeof(*this) + held(shape.vertices) + held(shape.faces);
  for (const auto& l : shape.faces) n += held(l);
  const Topology& t = topo;
  n += held(t.edge_v) + held(t.edge_f) + held(t.edge_kind) + held(t.face_offset) + held(t.face_edges) +
       held(t.face_convex) + held(t.face_key) + held(t.vedge_offset) + held(t.vedges) + held(t.vface_offset) +
       held(t.vfaces) + held(t.vertex_kind) + held(t.cluster) + held(t.cluster_min_face);
  const BlockFrame& f = frame;
  n += held(f.face_n) + held(f.face_off) + held(f.face_lo) + held(f.face_hi) + held(f.edge_lo) + held(f.edge_hi) +
       held(f.edge_w1) + held(f.edge_w2) + held(f.side_c) + held(f.side_l);
  return n + held(vertex_global) + held(face_global) + held(faces) + held(verts) + held(edges) + held(window) +
         held(edge_refs) + held(loop) + held(fill);
}

void TerrainPatch::to_global(std::vector<ContactGeometry>& out, size_t from) const {
  for (size_t k = from; k < out.size(); ++k) {
    ContactGeometry& g = out[k];
    if (g.block_j != kTerrain) continue;
    Feature& f = g.feature_j;
    if (f.is_face) {
      f.a = face_global[static_cast<size_t>(f.a)];
    } else {
      f.a = vertex_global[static_cast<size_t>(f.a)];
      if (f.b >= 0) f.b = vertex_global[static_cast<size_t>(f.b)];
    }
  }
}

}  // namespace dda
