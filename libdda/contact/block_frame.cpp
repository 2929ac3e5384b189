#include "contact/block_frame.h"

namespace dda {

void BlockFrame::prepare(const Polyhedron& p, const Topology& t) {
  shape = &p;
  topo = &t;
  const size_t nf = p.faces.size();
  face_n.resize(nf);
  face_off.resize(nf);
  face_lo.resize(nf);
  face_hi.resize(nf);
  for (size_t f = 0; f < nf; ++f) {
    const auto& loop = p.faces[f];
    Vec3 n = Vec3::Zero(), c = Vec3::Zero();
    Vec3 lo = p.vertices[loop[0]], hi = lo;
    const size_t m = loop.size();
    for (size_t k = 0; k < m; ++k) {
      const Vec3& a = p.vertices[loop[k]];
      const Vec3& b = p.vertices[loop[(k + 1) % m]];
      n += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                (a.x() - b.x()) * (a.y() + b.y()));
      c += a;
      lo = lo.cwiseMin(a);
      hi = hi.cwiseMax(a);
    }
    const double len = n.norm();
    face_n[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
    face_off[f] = face_n[f].dot(c / static_cast<double>(m));
    face_lo[f] = lo;
    face_hi[f] = hi;
  }
  side_c.resize(t.face_edges.size());
  side_l.resize(t.face_edges.size());
  for (size_t f = 0; f < nf; ++f) {
    const auto& loop = p.faces[f];
    const size_t m = loop.size();
    const int off = t.face_offset[f];
    for (size_t k = 0; k < m; ++k) {
      const Vec3 ab = p.vertices[loop[(k + 1) % m]] - p.vertices[loop[k]];
      side_c[off + k] = face_n[f].cross(ab);
      side_l[off + k] = ab.norm();
    }
  }
  const int ne = t.num_edges();
  edge_lo.resize(ne);
  edge_hi.resize(ne);
  edge_w1.resize(ne);
  edge_w2.resize(ne);
  for (int e = 0; e < ne; ++e) {
    const Vec3& a = p.vertices[t.edge_v[e][0]];
    const Vec3& b = p.vertices[t.edge_v[e][1]];
    edge_lo[e] = a.cwiseMin(b);
    edge_hi[e] = a.cwiseMax(b);
    const Vec3 ev = b - a;
    edge_w1[e] = face_n[t.edge_f[e][0]].cross(ev).normalized();
    edge_w2[e] = ev.cross(face_n[t.edge_f[e][1]]).normalized();
  }
  if (!p.vertices.empty()) {
    lo = hi = p.vertices[0];
    for (const Vec3& x : p.vertices) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  }
}

}  // namespace dda
