#include "terrain/grid_recovery.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "model/obt_block.h"
#include "util/error.h"

namespace dda {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// The shortest decimal within `tol` of v (grid parameters are usually round numbers; assimp
/// hands them over in single precision).
double nice(double v, double tol) {
  for (int p = 1; p <= 17; ++p) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    const double w = std::strtod(buf, nullptr);
    if (std::abs(w - v) <= tol) return w;
  }
  return v;
}

enum FaceClass : uint8_t { kTop, kBase, kSouth, kEast, kNorth, kWest, kIgnored };

struct Context {
  const Mesh& mesh;
  const MeshObject& o;
  InputError at_vertex(int v, const std::string& what) const {
    return InputError(mesh.source + ": " + mesh.describe_vertex(o, v) + ": " + what);
  }
  InputError at_face(int f, const std::string& what) const {
    return InputError(mesh.source + ": " + mesh.describe_face(o, f) + ": " + what);
  }
  InputError general(const std::string& what) const {
    return InputError(mesh.source + ": object " + o.name + ": " + what);
  }
};

const char* side_name(int s) {
  static const char* names[] = {"top", "base", "south", "east", "north", "west"};
  return names[s];
}

}  // namespace

RecoveredGrid recover_grid(const Mesh& mesh, const MeshObject& o, const GridRecoveryOptions& opt) {
  const Context cx{mesh, o};
  const int nf = o.face_count();
  if (nf == 0) throw cx.general("no faces");
  if (!(opt.tolerance > 0 && opt.tolerance < 0.5)) throw cx.general("tolerance must be in (0, 0.5) cells");

  // Bounding box of the vertices used by faces.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int v : o.face_vertices) {
    lo = lo.cwiseMin(o.vertices[static_cast<size_t>(v)]);
    hi = hi.cwiseMax(o.vertices[static_cast<size_t>(v)]);
  }
  const double L = (hi - lo).maxCoeff();
  const double maxabs = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  const double prec = std::max(mesh.relative_precision, std::numeric_limits<double>::epsilon());
  const double eps_c = 2 * prec * maxabs + 1e-12 * L;  // "the same coordinate"
  if (!(L > 0)) throw cx.general("degenerate: all vertices coincide");
  const double side_tol = eps_c + (opt.grid ? opt.tolerance * opt.grid->cell_size : 0);

  // Classify the faces: side walls (all vertices on one side of the box), top (facing up),
  // base (facing down, on the lowest level).
  std::vector<uint8_t> cls(static_cast<size_t>(nf), kIgnored);
  double side_area[6] = {0, 0, 0, 0, 0, 0};
  int top_count = 0, first_zero = -1, zero_count = 0;
  for (int f = 0; f < nf; ++f) {
    const int* fv = o.face(f);
    const int k = o.face_size(f);
    Vec3 A = Vec3::Zero();
    bool on[6] = {false, false, true, true, true, true};
    bool at_base = true;
    double e2 = 0;
    for (int i = 0; i < k; ++i) {
      const Vec3 a = o.vertices[static_cast<size_t>(fv[i])] - lo;
      const Vec3 b = o.vertices[static_cast<size_t>(fv[(i + 1) % k])] - lo;
      A += 0.5 * a.cross(b);
      e2 = std::max(e2, (b - a).squaredNorm());
      on[kSouth] = on[kSouth] && a.y() <= side_tol;
      on[kEast] = on[kEast] && (hi.x() - lo.x()) - a.x() <= side_tol;
      on[kNorth] = on[kNorth] && (hi.y() - lo.y()) - a.y() <= side_tol;
      on[kWest] = on[kWest] && a.x() <= side_tol;
      at_base = at_base && a.z() <= eps_c;
    }
    // Zero area relative to the face's own size (rounding of the coordinates included).
    const double area_eps = 1e-12 * e2 + 2 * eps_c * std::sqrt(e2);
    if (A.norm() <= area_eps) {
      if (first_zero < 0) first_zero = f;
      ++zero_count;
      continue;
    }
    int side = -1;
    for (int s = kSouth; s <= kWest; ++s)
      if (on[s]) side = s;
    if (side >= 0) {
      const double out = side == kSouth ? -A.y() : side == kEast ? A.x() : side == kNorth ? A.y() : -A.x();
      if (out < -area_eps && !opt.resample)
        throw cx.at_face(f, std::string("inverted face: the ") + side_name(side) +
                                " side wall faces inwards (fix the face orientation / normals)");
      cls[static_cast<size_t>(f)] = static_cast<uint8_t>(side);
      side_area[side] += out;
      continue;
    }
    if (A.z() > area_eps) {
      cls[static_cast<size_t>(f)] = kTop;
      ++top_count;
    } else if (A.z() < -area_eps && at_base) {
      cls[static_cast<size_t>(f)] = kBase;
      side_area[kBase] += -A.z();
    } else if (A.z() < -area_eps) {
      throw cx.at_face(f, "face points downwards but is not part of the flat base: inverted face or "
                          "overhang (fix the face orientation / normals)");
    } else if (!opt.resample) {
      throw cx.at_face(f, "vertical face inside the terrain (not on a side wall): the topology was "
                          "changed; use --resample");
    }
  }
  if (zero_count == nf) throw cx.general("degenerate: all " + std::to_string(nf) + " faces have zero area");
  if (first_zero >= 0 && !opt.resample) throw cx.at_face(first_zero, "degenerate face (zero area)");
  if (top_count == 0) throw cx.general("no upward-facing top faces: not a terrain (inverted normals?)");

  // Top vertices: bounding box, cell size estimate from the top edges.
  double tx0 = std::numeric_limits<double>::infinity(), ty0 = tx0, tx1 = -tx0, ty1 = -tx0;
  std::vector<double> edge_len;
  for (int f = 0; f < nf; ++f) {
    if (cls[static_cast<size_t>(f)] != kTop) continue;
    const int* fv = o.face(f);
    const int k = o.face_size(f);
    for (int i = 0; i < k; ++i) {
      const Vec3& a = o.vertices[static_cast<size_t>(fv[i])];
      tx0 = std::min(tx0, a.x());
      tx1 = std::max(tx1, a.x());
      ty0 = std::min(ty0, a.y());
      ty1 = std::max(ty1, a.y());
      if (edge_len.size() < 4096) {
        const Vec3& b = o.vertices[static_cast<size_t>(fv[(i + 1) % k])];
        edge_len.push_back(std::max(std::abs(b.x() - a.x()), std::abs(b.y() - a.y())));
      }
    }
  }

  ObtGrid g;
  if (opt.grid) {
    g = *opt.grid;
    g.first_top_vertex = 0;
    g.start_fid = 0;
  } else {
    double dl = opt.cell_size;
    if (!(dl > 0)) {
      std::nth_element(edge_len.begin(), edge_len.begin() + static_cast<long>(edge_len.size() / 2), edge_len.end());
      dl = edge_len[edge_len.size() / 2];
      if (!(dl > eps_c)) throw cx.general("cannot infer the cell size from the top faces; pass --cell-size");
    }
    const double wx = tx1 - tx0, wy = ty1 - ty0;
    const double cx_ = wx / dl, cy_ = wy / dl;
    if (!(cx_ < 2e9 && cy_ < 2e9))  // before the casts to int below
      throw cx.general("top surface " + num(wx) + " x " + num(wy) + " is more than 2e9 cells of size " + num(dl));
    g.ncols = static_cast<int>(opt.resample ? std::floor(cx_ + opt.tolerance) : std::lround(cx_));
    g.nrows = static_cast<int>(opt.resample ? std::floor(cy_ + opt.tolerance) : std::lround(cy_));
    if (g.ncols < 1 || g.nrows < 1)
      throw cx.general("top surface " + num(wx) + " x " + num(wy) + " is smaller than one cell of size " + num(dl));
    if (!opt.resample && (std::abs(cx_ - g.ncols) > opt.tolerance || std::abs(cy_ - g.nrows) > opt.tolerance))
      throw cx.general("top surface " + num(wx) + " x " + num(wy) + " is not a whole number of cells of size " +
                       num(dl) + "; pass --cell-size or --grid FILE");
    if (opt.cell_size > 0 || opt.resample) {
      g.cell_size = dl;
    } else {
      const double dl_fit = wx / g.ncols;  // average over the whole width: more precise
      g.cell_size = nice(dl_fit, 2 * prec * maxabs / g.ncols + 1e-15 * dl_fit);
    }
    g.x0 = nice(tx0, 2 * prec * std::abs(tx0));
    g.y0 = nice(ty0, 2 * prec * std::abs(ty0));
  }
  // A grid descriptor is a claim of the file: check it against the vertices present before
  // anything of its size is allocated (a 1 KB OBJ must not ask for 2e9 nodes).
  if (const std::string why = grid_size_problem(g); !why.empty()) throw cx.general("grid: " + why);
  const long long have = static_cast<long long>(o.vertices.size());
  const long long limit = opt.resample ? 64 * have + 1000000 : have;  // resampling may refine
  if (g.vertex_count() > limit)
    throw cx.general("the grid of " + std::to_string(g.ncols) + " x " + std::to_string(g.nrows) + " cells needs " +
                     std::to_string(g.vertex_count()) + " top vertices but the terrain has only " +
                     std::to_string(have) + " vertices (wrong grid descriptor?)");
  const double dl = g.cell_size;
  const double tol = opt.tolerance * dl + eps_c;
  const int ncols = g.ncols, nrows = g.nrows;
  const size_t nodes = static_cast<size_t>(g.vertex_count());
  RecoveredGrid out;
  out.z.assign(nodes, std::numeric_limits<double>::quiet_NaN());
  const double eps_z = 4 * prec * maxabs + 1e-12 * L;

  if (!opt.resample) {
    std::vector<int> src(nodes, -1);
    std::vector<uint8_t> quarters(static_cast<size_t>(ncols) * nrows, 0);
    const std::string hint = "; use --resample to re-sample the edited surface onto the grid";
    for (int f = 0; f < nf; ++f) {
      if (cls[static_cast<size_t>(f)] != kTop) continue;
      const int* fv = o.face(f);
      const int k = o.face_size(f);
      if (k > 4)
        throw cx.at_face(f, "top face with " + std::to_string(k) +
                                " vertices: top faces must be triangles or quads of one grid cell" + hint);
      int cc[4], rr[4];
      for (int i = 0; i < k; ++i) {
        const int v = fv[i];
        const Vec3& p = o.vertices[static_cast<size_t>(v)];
        const double fc = (p.x() - g.x0) / dl, fr = (p.y() - g.y0) / dl;
        const long c = std::lround(fc), r = std::lround(fr);
        const double ex = p.x() - g.vertex_x(static_cast<int>(c)), ey = p.y() - g.vertex_y(static_cast<int>(r));
        if (c < 0 || c > ncols || r < 0 || r > nrows)
          throw cx.at_vertex(v, "top vertex outside the " + std::to_string(ncols) + " x " + std::to_string(nrows) +
                                    " grid (x " + num(g.x0) + ".." + num(g.x1()) + ", y " + num(g.y0) + ".." +
                                    num(g.y1()) + ")" + hint);
        if (std::abs(ex) > tol || std::abs(ey) > tol)
          throw cx.at_vertex(v, "top vertex not on the " + num(dl) + " m grid: nearest node col " + std::to_string(c) +
                                    " row " + std::to_string(r) + " at (" + num(g.vertex_x(static_cast<int>(c))) + " " +
                                    num(g.vertex_y(static_cast<int>(r))) + ") is " + num(std::hypot(ex, ey)) +
                                    " away (moved in xy?)" + hint);
        cc[i] = static_cast<int>(c);
        rr[i] = static_cast<int>(r);
        const size_t node = static_cast<size_t>(g.vertex_id(cc[i], rr[i]));
        const double z = p.z();
        if (src[node] < 0) {
          src[node] = v;
          out.z[node] = z;
        } else if (std::abs(out.z[node] - z) > eps_z) {
          throw cx.at_vertex(v, "grid node col " + std::to_string(c) + " row " + std::to_string(r) +
                                    " has two elevations, " + num(z) + " here and " + num(out.z[node]) + " at " +
                                    mesh.describe_vertex(o, src[node]) + hint);
        }
      }
      const int c0 = *std::min_element(cc, cc + k), r0 = *std::min_element(rr, rr + k);
      const int c1 = *std::max_element(cc, cc + k), r1 = *std::max_element(rr, rr + k);
      if (c1 - c0 != 1 || r1 - r0 != 1)
        throw cx.at_face(f, "top face does not span exactly one grid cell (cols " + std::to_string(c0) + ".." +
                                std::to_string(c1) + ", rows " + std::to_string(r0) + ".." + std::to_string(r1) + ")" + hint);
      int corner[4], twice_area = 0;
      for (int i = 0; i < k; ++i) {
        const int dc = cc[i] - c0, dr = rr[i] - r0;
        corner[i] = dr == 0 ? dc : 3 - dc;  // 0 = v00, 1 = v10, 2 = v11, 3 = v01
        const int j = (i + 1) % k;
        twice_area += (cc[i] - c0) * (rr[j] - r0) - (cc[j] - c0) * (rr[i] - r0);
      }
      unsigned mask = 0, seen = 0;
      for (int i = 0; i < k; ++i) {
        if (seen & (1u << corner[i])) throw cx.at_face(f, "top face uses the same grid node twice" + hint);
        seen |= 1u << corner[i];
      }
      if (twice_area != (k == 4 ? 2 : 1))
        throw cx.at_face(f, k == 4 ? "top quad is self-intersecting or inverted" + hint
                                   : "top triangle is inverted (fix the face orientation / normals)");
      if (k == 4) {
        mask = 0xF;
      } else {
        int missing = 0;
        while (seen & (1u << missing)) ++missing;
        mask = (1u << ((missing + 1) % 4)) | (1u << ((missing + 2) % 4));
      }
      uint8_t& q = quarters[static_cast<size_t>(c0) * nrows + r0];
      if (q & mask)
        throw cx.at_face(f, "top face overlaps another top face in grid cell col " + std::to_string(c0) + " row " +
                                std::to_string(r0) + hint);
      q = static_cast<uint8_t>(q | mask);
    }
    for (int c = 0; c < ncols; ++c)
      for (int r = 0; r < nrows; ++r)
        if (quarters[static_cast<size_t>(c) * nrows + r] != 0xF)
          throw cx.general("grid cell col " + std::to_string(c) + " row " + std::to_string(r) + " (x " +
                           num(g.vertex_x(c)) + ".." + num(g.vertex_x(c + 1)) + ", y " + num(g.vertex_y(r)) + ".." +
                           num(g.vertex_y(r + 1)) + ") is not covered by top faces: hole in the top surface" + hint);
  } else {
    // Vertical ray casting at every lattice node onto the (fan-triangulated) top faces; the
    // highest hit wins.
    const double inf = std::numeric_limits<double>::infinity();
    std::fill(out.z.begin(), out.z.end(), -inf);
    for (int f = 0; f < nf; ++f) {
      if (cls[static_cast<size_t>(f)] != kTop) continue;
      const int* fv = o.face(f);
      const int k = o.face_size(f);
      const Vec3& a = o.vertices[static_cast<size_t>(fv[0])];
      for (int i = 1; i + 1 < k; ++i) {
        const Vec3& b = o.vertices[static_cast<size_t>(fv[i])];
        const Vec3& c = o.vertices[static_cast<size_t>(fv[i + 1])];
        const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
        const double e2 = std::max({(b - a).head<2>().squaredNorm(), (c - a).head<2>().squaredNorm(), (c - b).head<2>().squaredNorm()});
        if (std::abs(det) <= 2e-12 * e2 + 4 * eps_c * std::sqrt(e2)) continue;
        const double bx0 = std::min({a.x(), b.x(), c.x()}), bx1 = std::max({a.x(), b.x(), c.x()});
        const double by0 = std::min({a.y(), b.y(), c.y()}), by1 = std::max({a.y(), b.y(), c.y()});
        const int ca = std::max(0, static_cast<int>(std::ceil((bx0 - g.x0 - tol) / dl)));
        const int cb = std::min(ncols, static_cast<int>(std::floor((bx1 - g.x0 + tol) / dl)));
        const int ra = std::max(0, static_cast<int>(std::ceil((by0 - g.y0 - tol) / dl)));
        const int rb = std::min(nrows, static_cast<int>(std::floor((by1 - g.y0 + tol) / dl)));
        const double wtol = 1e-9;
        for (int cc = ca; cc <= cb; ++cc)
          for (int rr = ra; rr <= rb; ++rr) {
            const double px = g.vertex_x(cc), py = g.vertex_y(rr);
            const double u = ((px - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (py - a.y())) / det;
            const double w = ((b.x() - a.x()) * (py - a.y()) - (px - a.x()) * (b.y() - a.y())) / det;
            if (u < -wtol || w < -wtol || u + w > 1 + wtol) continue;
            const double z = a.z() + u * (b.z() - a.z()) + w * (c.z() - a.z());
            double& zn = out.z[static_cast<size_t>(g.vertex_id(cc, rr))];
            zn = std::max(zn, z);
          }
      }
    }
    for (int c = 0; c <= ncols; ++c)
      for (int r = 0; r <= nrows; ++r)
        if (out.z[static_cast<size_t>(g.vertex_id(c, r))] == -inf)
          throw cx.general("--resample: grid node col " + std::to_string(c) + " row " + std::to_string(r) + " at (" +
                           num(g.vertex_x(c)) + " " + num(g.vertex_y(r)) +
                           ") is not under the top surface (hole, or the surface does not reach the grid edge)");
    out.resampled = true;
  }

  // The base, and closedness by areas: every side wall must cover the area between the top
  // boundary and the base, the base the whole grid.
  const double mesh_base = lo.z();
  double base_z = mesh_base;
  if (opt.base_z && std::abs(*opt.base_z - mesh_base) <= eps_z) base_z = *opt.base_z;
  double top_min = std::numeric_limits<double>::infinity();
  for (double z : out.z) top_min = std::min(top_min, z);
  if (!(base_z < top_min))
    throw cx.general("the base (z = " + num(base_z) + ") is not below the top surface (lowest top z = " + num(top_min) +
                     "): the terrain needs a flat base under the whole grid");
  const double rel = std::max(1e-9, 100 * prec);
  const double W = ncols * dl, H = nrows * dl;
  auto check = [&](int s, double expected) {
    const double got = side_area[s];
    const double slack = rel * std::max(expected, W * H / std::max(W, H)) + 1e-12 * L * L;
    const bool ok = opt.resample ? got > 0.5 * expected : std::abs(got - expected) <= slack;
    if (!ok)
      throw cx.general(std::string("open mesh: the ") + side_name(s) +
                       (s == kBase ? " (flat, at the lowest z)" : " side wall") + " is missing or incomplete (faces cover " +
                       num(got) + " m2 of " + num(expected) + " m2)");
  };
  auto wall = [&](auto zat, int n) {
    double a = 0;
    for (int i = 0; i < n; ++i) a += 0.5 * (zat(i) + zat(i + 1)) - base_z;
    return a * dl;
  };
  check(kBase, W * H);
  check(kSouth, wall([&](int c) { return out.z[static_cast<size_t>(g.vertex_id(c, 0))]; }, ncols));
  check(kNorth, wall([&](int c) { return out.z[static_cast<size_t>(g.vertex_id(c, nrows))]; }, ncols));
  check(kWest, wall([&](int r) { return out.z[static_cast<size_t>(g.vertex_id(0, r))]; }, nrows));
  check(kEast, wall([&](int r) { return out.z[static_cast<size_t>(g.vertex_id(ncols, r))]; }, nrows));

  out.grid = g;
  out.base_z = base_z;
  return out;
}

Terrain recover_terrain(const Mesh& mesh, const MeshObject& o, const GridRecoveryOptions& opt) {
  RecoveredGrid r = recover_grid(mesh, o, opt);
  Terrain t;
  t.name = o.name;
  t.grid = r.grid;
  t.z = std::move(r.z);
  t.base_z = r.base_z;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  return t;
}

}  // namespace dda
