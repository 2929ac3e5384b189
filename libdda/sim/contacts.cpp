#include "sim/contacts.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <tuple>

#include "contact/detector.h"
#include "contact/records.h"
#include "terrain/obt_block.h"

namespace dda {

double default_contact_tolerance(const Scene& scene, double max_displacement_ratio) {
  const ContactDetector det(scene);  // builds the OBT shape itself when the scene has none
  return default_contact_tolerance(det.default_ctl(), scene, max_displacement_ratio);
}

double default_contact_tolerance(double detector_ctl, const Scene& scene, double max_displacement_ratio) {
  return std::max(detector_ctl, 2.5 * max_displacement_ratio * characteristic_block_size(scene));
}

Polyhedron build_terrain_shape(const Terrain& t) { return build_obt_polyhedron(t.grid, t.z, t.base_z); }

namespace {

// Is the projection of p onto the plane of the convex-or-not face loop inside the polygon?
// Winding test in the face plane; on-edge points count as inside for the first face tested.
bool inside_face(const Polyhedron& poly, const std::vector<int>& loop, const Vec3& n, const Vec3& p,
                 double eps) {
  // project to the 2D plane with the dominant normal axis dropped
  int ax = 0;
  n.cwiseAbs().maxCoeff(&ax);
  const int u = (ax + 1) % 3, w = (ax + 2) % 3;
  const double sgn = n[ax] > 0 ? 1 : -1;
  // inside if on the left of (or within eps of) every edge of a convex loop; general loops by
  // crossing number
  bool all_left = true;
  for (size_t k = 0; k < loop.size(); ++k) {
    const Vec3& a = poly.vertices[loop[k]];
    const Vec3& b = poly.vertices[loop[(k + 1) % loop.size()]];
    const double ex = b[u] - a[u], ey = b[w] - a[w];
    const double len = std::hypot(ex, ey);
    const double cross = sgn * (ex * (p[w] - a[w]) - ey * (p[u] - a[u]));
    if (cross < -eps * len) { all_left = false; break; }
  }
  return all_left;
}

void vertex_vs_faces(int bi, const Polyhedron& vp, int bj, const Polyhedron& fp, bool owner_i_swapped,
                     double ctl, std::vector<ContactGeometry>& out, int face_begin, int face_end) {
  for (int v = 0; v < static_cast<int>(vp.vertices.size()); ++v) {
    const Vec3& P = vp.vertices[static_cast<size_t>(v)];
    for (int f = face_begin; f < face_end; ++f) {
      const auto& loop = fp.faces[static_cast<size_t>(f)];
      const Vec3 n = face_normal(fp, f);
      const double d = n.dot(P - fp.vertices[loop[0]]);
      if (d >= ctl || d <= -ctl) continue;
      if (!inside_face(fp, loop, n, P, 1e-9)) continue;
      ContactGeometry g;
      g.type = ContactType::VertexFace;
      if (!owner_i_swapped) {
        g.block_i = bi; g.block_j = bj;
        g.feature_i = {v, -1, false}; g.feature_j = {f, -1, true};
        g.point_i = P; g.point_j = P - d * n; g.normal = n;
      } else {  // vertex of j against face of i: n must point from j towards i
        g.block_i = bj; g.block_j = bi;
        g.plane_owner_i = true;
        g.feature_i = {f, -1, true}; g.feature_j = {v, -1, false};
        g.point_j = P; g.point_i = P - d * n; g.normal = -n;
      }
      g.d0 = d;
      out.push_back(g);
      break;  // one face per vertex
    }
  }
}

}  // namespace

std::vector<ContactGeometry> vertex_face_contacts(const Scene& scene, const std::vector<Polyhedron>& shapes,
                                                  double ctl) {
  std::vector<ContactGeometry> out;
  const int n = static_cast<int>(shapes.size());
  if (scene.terrain) {
    const Terrain& t = *scene.terrain;
    const Polyhedron& ts = t.shape;
    for (int i = 0; i < n; ++i) {
      // candidate top triangles from the block's xy box (paper eq. 6-9), all triangles tested in range
      Vec3 lo = shapes[i].vertices[0], hi = lo;
      for (const Vec3& v : shapes[i].vertices) { lo = lo.cwiseMin(v); hi = hi.cwiseMax(v); }
      const CellRange r = cell_range_1based(t.grid, lo.x(), lo.y(), hi.x(), hi.y(), ctl);
      if (r.empty()) continue;
      for (int v = 0; v < static_cast<int>(shapes[i].vertices.size()); ++v) {
        const Vec3& P = shapes[i].vertices[static_cast<size_t>(v)];
        for (int fid : candidate_faces(t.grid, r)) {
          const auto& loop = ts.faces[static_cast<size_t>(fid)];
          const Vec3 nn = face_normal(ts, fid);
          const double d = nn.dot(P - ts.vertices[loop[0]]);
          if (d >= ctl || d <= -ctl) continue;
          if (!inside_face(ts, loop, nn, P, 1e-9)) continue;
          ContactGeometry g;
          g.block_i = i; g.block_j = kTerrain;
          g.feature_i = {v, -1, false}; g.feature_j = {fid, -1, true};
          g.point_i = P; g.point_j = P - d * nn; g.normal = nn; g.d0 = d;
          out.push_back(g);
          break;
        }
      }
    }
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      vertex_vs_faces(i, shapes[i], j, shapes[j], false, ctl, out, 0, static_cast<int>(shapes[j].faces.size()));
      vertex_vs_faces(j, shapes[j], i, shapes[i], true, ctl, out, 0, static_cast<int>(shapes[i].faces.size()));
    }
  return out;
}

std::vector<ContactRecord> match_by_features(const std::vector<ContactRecord>& previous,
                                             const std::vector<ContactGeometry>& current, double tol_open) {
  using Key = std::tuple<int, int, int, int, int, bool, int, int, bool>;
  auto key = [](const ContactGeometry& g) {
    // A block vertex on the terrain keeps its record when it crosses onto the next triangle: the
    // terrain is one continuous surface, and losing the shear history there would release it.
    if (g.type == ContactType::VertexFace && g.block_j == kTerrain && !g.plane_owner_i)
      return Key{static_cast<int>(g.type), g.block_i, g.block_j, g.feature_i.a, g.feature_i.b,
                 g.feature_i.is_face, -1, -1, true};
    return Key{static_cast<int>(g.type), g.block_i, g.block_j, g.feature_i.a, g.feature_i.b,
               g.feature_i.is_face, g.feature_j.a, g.feature_j.b, g.feature_j.is_face};
  };
  std::map<Key, const ContactRecord*> old;
  for (const ContactRecord& r : previous) old[key(r.geom)] = &r;
  std::vector<ContactRecord> out;
  out.reserve(current.size());
  for (const ContactGeometry& g : current) {
    ContactRecord r;
    const auto it = old.find(key(g));
    if (it != old.end()) {
      r = *it->second;
    } else if (g.doubtful) {
      continue;  // as match_records: a doubtful contact only continues a record
    } else {
      r.history.state = g.d0 < tol_open ? ContactState::Locked : ContactState::Open;
    }
    r.geom = g;
    out.push_back(r);
  }
  return out;
}

ContactHooks default_contact_hooks(const Scene& scene) {
  auto det = std::make_shared<ContactDetector>(scene);
  ContactHooks h;
  h.detector_ctl = det->default_ctl();
  h.finder = [det](const std::vector<Polyhedron>& shapes, double ctl) {
    DetectionSettings ds;
    ds.ctl = ctl;
    // Verlet skin: a full search only after some vertex moved CTL / 4 (tens of steps when blocks
    // slide at the displacement limit); between, the recorded feature pairs are replayed.
    ds.skin = 0.5 * ctl;
    return det->detect(shapes, ds);
  };
  h.matcher = [det](const std::vector<ContactRecord>& prev, const std::vector<ContactGeometry>& cur,
                    double tol_open) { return match_records(prev, cur, tol_open, det.get()); };
  return h;
}

}  // namespace dda
