// The OBT held as a grid (contact/terrain_grid.h): its ids, kinds, clusters and adjacency are those
// of build_topology on the OBT polyhedron (the triangle list); its patches give the narrow phase the
// same contacts as the whole polyhedron; and it costs tens of bytes per top vertex.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <string>

#include "contact/detector.h"
#include "contact/narrow_phase.h"
#include "contact/terrain_grid.h"
#include "model/obt_block.h"
#include "../obt_height.h"

using namespace dda;

namespace {

/// A random DEM: waves, noise, a flat terrace (coplanar clusters, flat vertices) and an exactly
/// planar strip (a cluster reaching far), ncols x nrows cells of dl.
Terrain random_dem(std::mt19937& rng, int ncols, int nrows, double dl) {
  std::uniform_real_distribution<double> U(0, 1);
  Terrain t;
  t.grid.ncols = ncols;
  t.grid.nrows = nrows;
  t.grid.cell_size = dl;
  t.grid.x0 = 3.25;
  t.grid.y0 = -7.5;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (int c = 0; c <= ncols; ++c)
    for (int r = 0; r <= nrows; ++r) {
      double z = 0.8 * dl * std::sin(0.7 * c) * std::cos(0.5 * r) + 0.3 * dl * (U(rng) - 0.5);
      if (c >= 2 && c <= ncols / 2 && r >= 2 && r <= nrows / 2) z = 0.3 * dl;         // terrace
      if (r == nrows - 1 || r == nrows) z = 0.1 * dl * c;                              // planar strip
      if (U(rng) < 0.05) z += 1e-6 * dl;                                              // tiny kinks
      t.z[t.grid.vertex_id(c, r)] = z;
    }
  t.base_z = -3 * dl;
  return t;
}

/// The terrain's detector flat length for blocks of CTL `ctl` (detector.cpp: 0.1 CTL).
constexpr double kFlatFraction = 0.1;

Polyhedron box(double lx, double ly, double lz) {
  Polyhedron p;
  p.vertices = {{0, 0, 0}, {lx, 0, 0}, {lx, ly, 0}, {0, ly, 0}, {0, 0, lz}, {lx, 0, lz}, {lx, ly, lz}, {0, ly, lz}};
  p.faces = {{3, 2, 1, 0}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (Vec3& v : p.vertices) v -= Vec3(lx / 2, ly / 2, lz / 2);
  return p;
}

double top_z(const Terrain& t, double x, double y) { return obt_top_z(t, x, y); }

bool identical(const ContactGeometry& a, const ContactGeometry& b) {
  return a.block_i == b.block_i && a.block_j == b.block_j && a.type == b.type && a.plane_owner_i == b.plane_owner_i &&
         a.feature_i == b.feature_i && a.feature_j == b.feature_j && a.point_i == b.point_i &&
         a.point_j == b.point_j && a.normal == b.normal && a.d0 == b.d0 && a.area == b.area && a.ctl == b.ctl &&
         a.doubtful == b.doubtful;
}

std::string text(const ContactGeometry& c) {
  auto f = [](const Feature& x) {
    return (x.is_face ? "f" : (x.b >= 0 ? "e" : "v")) + std::to_string(x.a) + (x.b >= 0 ? "-" + std::to_string(x.b) : "");
  };
  return std::to_string(c.block_i) + "/" + std::to_string(c.block_j) + " type " + std::to_string(static_cast<int>(c.type)) +
         " " + f(c.feature_i) + " " + f(c.feature_j) + " d0 " + std::to_string(c.d0);
}

void require_identical(const std::vector<ContactGeometry>& a, const std::vector<ContactGeometry>& b) {
  REQUIRE(a.size() == b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    INFO(text(a[k]) << " vs " << text(b[k]));
    REQUIRE(identical(a[k], b[k]));
  }
}

}  // namespace

TEST_CASE("TerrainGrid: ids, edge faces, kinds, clusters and face keys are build_topology's on the OBT polyhedron",
          "[contact][terrain_grid]") {
  std::mt19937 rng(20261220u);
  for (const auto& size : {std::make_pair(1, 1), std::make_pair(1, 4), std::make_pair(5, 1), std::make_pair(9, 7),
                           std::make_pair(16, 11)}) {
    const Terrain t = random_dem(rng, size.first, size.second, 0.5);
    const double flat = kFlatFraction * 0.25 * 0.5 * 0.3;  // a small CTL: some edges flat, most not
    const Polyhedron P = build_obt_polyhedron(t.grid, t.z, t.base_z);
    const Topology T = build_topology(P, 1e-6, flat);
    const TerrainGrid G(t, flat);
    INFO(size.first << " x " << size.second);
    REQUIRE(G.num_vertices() == T.num_vertices);
    REQUIRE(G.num_faces() == T.num_faces);
    REQUIRE(G.num_edges() == T.num_edges());
    for (int v = 0; v < T.num_vertices; ++v) {
      REQUIRE(G.vertex(v) == P.vertices[v]);
      REQUIRE(G.vertex_kind(v) == T.vertex_kind[v]);
    }
    int flat_edges = 0, reflex = 0;
    for (int e = 0; e < T.num_edges(); ++e) {
      const int a = T.edge_v[e][0], b = T.edge_v[e][1];
      INFO("edge " << e << " " << a << "-" << b);
      REQUIRE(G.edge_id(a, b) == e);
      REQUIRE(G.edge_id(b, a) == e);
      std::array<int, 2> f{};
      REQUIRE(G.edge_faces(a, b, f));
      REQUIRE(f[0] == T.edge_f[e][0]);
      REQUIRE(f[1] == T.edge_f[e][1]);
      REQUIRE(G.edge_kind(e) == T.edge_kind[e]);
      flat_edges += T.edge_kind[e] == EdgeKind::Flat;
      reflex += T.edge_kind[e] == EdgeKind::Reflex;
    }
    std::vector<int> loop;
    for (int f = 0; f < T.num_faces; ++f) {
      G.face_loop(f, loop);
      REQUIRE(loop == P.faces[f]);
      REQUIRE(G.cluster(f) == T.cluster[f]);
      REQUIRE(G.face_key(f) == T.face_key[f]);
    }
    REQUIRE(G.edge_id(0, G.num_vertices() - 2) == -1);  // v(0,0) and b11: no edge
    REQUIRE(G.convex() == T.convex);
    REQUIRE(G.shortest_edge() == T.shortest_edge);
    if (size.first > 4 && size.second > 4) {  // not vacuous: every kind occurs
      CHECK(flat_edges > 0);
      CHECK(reflex > 0);
    }
  }
}

TEST_CASE("TerrainGrid: kinds and clusters are build_topology's with the flat length right at an edge's kink x reach",
          "[contact][terrain_grid]") {
  // The grid classifies an edge between top triangles from an estimate of each triangle's reach,
  // exact only for the close calls: flat lengths equal to some edges' kink x reach, and the
  // doubles either side of it, are all close calls.
  std::mt19937 rng(7u);
  const Terrain t = random_dem(rng, 9, 7, 0.5);
  const Polyhedron P = build_obt_polyhedron(t.grid, t.z, t.base_z);
  const Topology T0 = build_topology(P, 1e-6, 0.01);
  auto at = [&](const std::vector<int>& l) { return [&](size_t k) { return P.vertices[static_cast<size_t>(l[k])]; }; };
  auto normal = [&](int f) { const auto& l = P.faces[static_cast<size_t>(f)]; return loop_normal(l.size(), at(l)); };
  std::vector<double> lengths;
  for (int e = 0; e < T0.num_edges(); e += 5) {
    const int f0 = T0.edge_f[e][0], f1 = T0.edge_f[e][1];
    const Vec3 xa = P.vertices[static_cast<size_t>(T0.edge_v[e][0])], xb = P.vertices[static_cast<size_t>(T0.edge_v[e][1])];
    const double kink = normal(f0).cross(normal(f1)).norm();
    for (int f : {f0, f1}) {
      const auto& l = P.faces[static_cast<size_t>(f)];
      const double x = kink * reach_across(l.size(), at(l), xa, xb);
      if (x > 0 && x < 1) lengths.insert(lengths.end(), {x, std::nextafter(x, 0.0), std::nextafter(x, 1.0)});
    }
  }
  REQUIRE(lengths.size() > 60);
  int differ = 0;  // flat lengths whose kinds differ from T0's: the test moves edges across the line
  for (double flat : lengths) {
    const Topology T = build_topology(P, 1e-6, flat);
    const TerrainGrid G(t, flat);
    INFO("flat length " << flat);
    bool same = true;
    for (int e = 0; e < T.num_edges(); ++e) {
      REQUIRE(G.edge_kind(e) == T.edge_kind[e]);
      same = same && T.edge_kind[e] == T0.edge_kind[e];
    }
    for (int v = 0; v < T.num_vertices; ++v) REQUIRE(G.vertex_kind(v) == T.vertex_kind[v]);
    for (int f = 0; f < T.num_faces; ++f) REQUIRE(G.cluster(f) == T.cluster[f]);
    differ += !same;
  }
  CHECK(differ > 0);
}

TEST_CASE("TerrainGrid: the whole-OBT patch is the polyhedron with build_topology's topology and frame",
          "[contact][terrain_grid]") {
  std::mt19937 rng(7u);
  const Terrain t = random_dem(rng, 12, 9, 1.0);
  const double flat = 0.002;
  const Polyhedron P = build_obt_polyhedron(t.grid, t.z, t.base_z);
  const Topology T = build_topology(P, 1e-6, flat);
  BlockFrame F;
  F.prepare(P, T);
  const TerrainGrid G(t, flat);
  TerrainPatch w;
  G.build_full_patch(w);
  REQUIRE(w.shape.vertices == P.vertices);
  REQUIRE(w.shape.faces == P.faces);
  const Topology& U = w.topo;
  CHECK(U.edge_v == T.edge_v);
  CHECK(U.edge_f == T.edge_f);
  CHECK(U.edge_kind == T.edge_kind);
  CHECK(U.face_offset == T.face_offset);
  CHECK(U.face_edges == T.face_edges);
  CHECK(U.face_convex == T.face_convex);
  CHECK(U.face_key == T.face_key);
  CHECK(U.vedge_offset == T.vedge_offset);
  CHECK(U.vedges == T.vedges);
  CHECK(U.vface_offset == T.vface_offset);
  CHECK(U.vfaces == T.vfaces);
  CHECK(U.vertex_kind == T.vertex_kind);
  CHECK(U.cluster == T.cluster);
  CHECK(w.frame.face_n == F.face_n);
  CHECK(w.frame.face_off == F.face_off);
  CHECK(w.frame.side_c == F.side_c);
  CHECK(w.frame.edge_w1 == F.edge_w1);
  CHECK(w.frame.edge_w2 == F.edge_w2);
}

TEST_CASE("TerrainGrid: adjacency of faces, edges and vertices is the topology's", "[contact][terrain_grid]") {
  std::mt19937 rng(99u);
  const Terrain t = random_dem(rng, 6, 5, 1.0);
  const double flat = 0.002;
  const Polyhedron P = build_obt_polyhedron(t.grid, t.z, t.base_z);
  const Topology T = build_topology(P, 1e-6, flat);
  const TerrainGrid G(t, flat);
  int adjacent = 0;
  for (int f = 0; f < T.num_faces; ++f) {
    for (int g = 0; g < T.num_faces; ++g) {
      bool shares = T.cluster[f] == T.cluster[g];
      for (int k = T.face_offset[f]; k < T.face_offset[f + 1]; ++k)
        shares = shares || T.edge_f[T.face_edges[k]][0] == g || T.edge_f[T.face_edges[k]][1] == g;
      REQUIRE(G.faces_adjacent(f, g) == shares);
      adjacent += shares;
    }
    for (int e = 0; e < T.num_edges(); ++e) {
      const auto& ef = T.edge_f[e];
      const bool touches = ef[0] == f || ef[1] == f || T.cluster[ef[0]] == T.cluster[f] || T.cluster[ef[1]] == T.cluster[f];
      REQUIRE(G.face_touches_edge(f, T.edge_v[e][0], T.edge_v[e][1]) == touches);
    }
    for (int v = 0; v < T.num_vertices; ++v) REQUIRE(G.face_has_vertex(f, v) == T.face_has_vertex(P, f, v));
  }
  CHECK(adjacent > T.num_faces);
}

TEST_CASE("grid-held OBT: the same contacts as the narrow phase on the OBT polyhedron's cell window, random DEM",
          "[contact][terrain_grid]") {
  // The reference is the triangle list: build_obt_polyhedron, build_topology, the frame, the
  // candidate faces of paper eq. 6-9 with their vertices and edges, one narrow phase per block.
  std::mt19937 rng(31337u);
  std::uniform_real_distribution<double> U(0, 1);
  const double dl = 1.0;
  const int nc = 40, nr = 30;
  Scene scene;
  scene.terrain = random_dem(rng, nc, nr, dl);
  const Polyhedron cube = box(1.7, 1.3, 1.1);
  const int nb = 24;
  for (int k = 0; k < nb; ++k) {
    Block b;
    b.name = "b" + std::to_string(k);
    b.shape = cube;
    scene.blocks.push_back(b);
  }
  const ContactDetector grid_held(scene, 0);       // every window its own patch
  const ContactDetector whole(scene, 1LL << 40);   // the whole OBT as one patch
  REQUIRE_THROWS(grid_held.block_topology(kTerrain));
  const double ctl = grid_held.default_ctl();
  REQUIRE(whole.default_ctl() == ctl);
  const Terrain& tr = *scene.terrain;
  const Polyhedron P = build_obt_polyhedron(tr.grid, tr.z, tr.base_z);
  const Topology T = build_topology(P, 1e-6, kFlatFraction * ctl);
  BlockFrame TF;
  TF.prepare(P, T);
  DetectionCache cache_g, cache_w;
  long terrain_contacts = 0, deep = 0;
  for (int pose = 0; pose < 60; ++pose) {
    std::vector<Polyhedron> cur;
    for (int k = 0; k < nb; ++k) {
      Eigen::Quaterniond q(1 + 2 * U(rng), U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
      if (U(rng) < 0.3) q = Eigen::Quaterniond(Eigen::AngleAxisd(6.3 * U(rng), Vec3::UnitZ()));
      q.normalize();
      // Some blocks over the OBT's edges (walls in the window), most inside.
      const double x = tr.grid.x0 + (U(rng) < 0.15 ? (U(rng) < 0.5 ? 0.2 : nc * dl - 0.2) : 2 + U(rng) * (nc * dl - 4));
      const double y = tr.grid.y0 + 2 + U(rng) * (nr * dl - 4);
      Polyhedron p = cube;
      for (Vec3& v : p.vertices) v = q.toRotationMatrix() * v + Vec3(x, y, 0);
      double gap = 1e300;
      for (const Vec3& v : p.vertices) gap = std::min(gap, v.z() - top_z(tr, v.x(), v.y()));
      const double mode = U(rng);
      const double target = mode < 0.6 ? (U(rng) * 2.5 - 1.0) * ctl : mode < 0.85 ? (1 + 3 * U(rng)) * ctl : -0.3;
      for (Vec3& v : p.vertices) v.z() += target - gap;
      cur.push_back(p);
    }
    DetectionSettings set;
    const auto got = grid_held.detect(cur, set, cache_g);
    require_identical(got, whole.detect(cur, set, cache_w));
    // The triangle-list reference, block by block (no two cubes are compared here: only terrain).
    std::vector<ContactGeometry> ref;
    NarrowScratch scratch;
    for (int b = 0; b < nb; ++b) {
      const Topology tb = build_topology(cur[b]);
      BlockFrame fb;
      fb.prepare(cur[b], tb);
      const CellRange r = cell_range_1based(tr.grid, fb.lo.x(), fb.lo.y(), fb.hi.x(), fb.hi.y(), ctl);
      if (r.empty()) continue;
      std::vector<int> faces = candidate_faces(tr.grid, r), verts, edges;
      double zmax = -1e300;
      for (int f : faces)
        for (int v : P.faces[f]) zmax = std::max(zmax, P.vertices[v].z());
      if (fb.lo.z() - ctl > zmax) continue;
      const ObtGrid& g = tr.grid;
      if (fb.lo.x() - ctl <= g.x0 || fb.lo.y() - ctl <= g.y0 || fb.hi.x() + ctl >= g.x1() || fb.hi.y() + ctl >= g.y1())
        for (int k = 0; k < 5; ++k) faces.push_back(static_cast<int>(g.triangle_count()) + k);
      for (int f : faces) {  // the loops' vertices and the edges between them
        const std::vector<int>& l = P.faces[f];
        verts.insert(verts.end(), l.begin(), l.end());
        for (size_t k = 0; k < l.size(); ++k) edges.push_back(T.find_edge(l[k], l[(k + 1) % l.size()]));
      }
      std::sort(edges.begin(), edges.end());
      edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
      std::sort(verts.begin(), verts.end());
      verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
      FeatureSubset sub{&faces, &verts, &edges};
      const size_t from = ref.size();
      narrow_phase(fb, TF, sub, NarrowTolerances::from_ctl(ctl), b, kTerrain, scratch, ref);
      for (size_t k = from; k < ref.size(); ++k) ref[k].ctl = ctl;
    }
    std::vector<ContactGeometry> got_terrain;
    for (const auto& c : got)
      if (c.block_j == kTerrain) got_terrain.push_back(c);
    INFO("pose " << pose);
    require_identical(got_terrain, ref);
    terrain_contacts += static_cast<long>(ref.size());
    for (const auto& c : ref) deep += c.d0 < -0.05 * ctl;
  }
  // Not vacuous: many terrain contacts, some deep (the depth judgement reads neighbour faces).
  CHECK(terrain_contacts > 500);
  CHECK(deep > 10);
  WARN("grid-held == triangle list: " << terrain_contacts << " terrain contacts (" << deep << " deep)");
}

TEST_CASE("grid-held OBT: Verlet replays over each block's own patch give the plain search's contacts",
          "[contact][terrain_grid]") {
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> U(0, 1);
  Scene scene;
  scene.terrain = random_dem(rng, 20, 16, 0.5);
  const Polyhedron cube = box(0.9, 0.7, 0.6);
  for (int k = 0; k < 4; ++k) {
    Block b;
    b.name = "b" + std::to_string(k);
    b.shape = cube;
    scene.blocks.push_back(b);
  }
  ContactDetector det(scene, 0);
  const double ctl = det.default_ctl();
  const Terrain& tr = *scene.terrain;
  std::vector<Polyhedron> cur;
  std::vector<Vec3> vel;
  for (int k = 0; k < 4; ++k) {
    Polyhedron p = cube;
    for (Vec3& v : p.vertices) v += Vec3(tr.grid.x0 + 3 + 1.2 * k, tr.grid.y0 + 4 + 0.5 * k, 0);
    double gap = 1e300;
    for (const Vec3& v : p.vertices) gap = std::min(gap, v.z() - top_z(tr, v.x(), v.y()));
    for (Vec3& v : p.vertices) v.z() += ctl - gap;
    cur.push_back(p);
    vel.push_back(0.02 * ctl * Vec3(U(rng) + 0.5, U(rng), -0.1));
  }
  DetectionSettings set;
  set.skin = 0.5 * ctl;
  DetectionSettings plain;
  plain.prune = false;
  long contacts = 0;
  for (int s = 0; s < 600; ++s) {
    for (size_t k = 0; k < cur.size(); ++k) {
      double gap = 1e300;
      for (const Vec3& v : cur[k].vertices) gap = std::min(gap, v.z() - top_z(tr, v.x(), v.y()));
      vel[k].z() = std::clamp(0.05 * (ctl * (1 + 1.5 * std::sin(s / 50.0 + k)) - gap), -0.01 * ctl, 0.01 * ctl);
      for (Vec3& v : cur[k].vertices) v += vel[k];
    }
    const auto fast = det.detect(cur, set);
    INFO("step " << s);
    require_identical(fast, det.detect_plain(cur, plain));
    contacts += static_cast<long>(fast.size());
  }
  CHECK(contacts > 600);
  CHECK(det.counters().replays > 300);
  CHECK(det.counters().full_searches > 5);
}

TEST_CASE("grid-held OBT: the detector holds tens of bytes per top vertex", "[contact][terrain_grid]") {
  // 200 x 250 cells (10^5 triangles): over the whole-OBT threshold when it is 0.
  Terrain t;
  t.grid.ncols = 200;
  t.grid.nrows = 250;
  t.grid.cell_size = 2;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (size_t k = 0; k < t.z.size(); ++k) t.z[k] = 0.01 * static_cast<double>(k % 97) + 0.3 * std::sin(0.01 * k);
  t.base_z = -10;
  Scene scene;
  scene.terrain = t;
  Block b;
  b.name = "b";
  b.shape = box(1, 1, 1);
  scene.blocks.push_back(b);
  const double nodes = static_cast<double>(t.grid.vertex_count());
  const ContactDetector grid_held(scene, 0);
  const double per_node = static_cast<double>(grid_held.terrain_bytes()) / nodes;
  CHECK(per_node <= 32);
  // The whole-OBT patch (what the detector held for every OBT before) costs far more.
  const ContactDetector whole(scene, 1LL << 40);
  const double whole_per_node = static_cast<double>(whole.terrain_bytes()) / nodes;
  CHECK(whole_per_node > 20 * per_node);
  WARN("terrain bytes per top vertex: grid " << per_node << ", whole patch " << whole_per_node);
}
