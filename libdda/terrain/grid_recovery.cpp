// Recovering the OBT grid from a terrain mesh (terrain/grid_recovery.h). One concept over ~500
// lines: every phase below serves that single judgement of a re-saved mesh (which faces are top,
// walls and base; which lattice; whether float32 noise or an edit moved the vertices).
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

// recover_grid in named phases (issue 9): measure the mesh and set the tolerances, classify the
// faces, find the lattice, put the top vertices on it (or re-sample), check that the walls and
// base close the block. Each phase is a function of explicit inputs.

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

/// Single precision: the spacing of floats relative to their size (2^-23).
constexpr double kFloatUlp = 1.0 / 8388608.0;
/// Coordinates whose float32 step exceeds 1 mm (above 8,389 m; asc2obj's automatic origin keeps
/// model coordinates below 8 km) cannot survive a single-precision tool.
constexpr double kFloatStepLimit = 1e-3;

/// The extent of the mesh and the tolerances derived from it.
struct Measure {
  Vec3 lo, hi;
  double L = 0;        // largest extent
  double maxabs = 0;   // largest coordinate magnitude
  double prec = 0;     // relative precision of the coordinates as read
  double eps_c = 0;    // "the same coordinate" at the file's own precision
  double eps_z = 0;    // "the same elevation" at the file's own precision
  double noise = 0;    // what a float32 3D tool may move a coordinate by: two roundings to float
                       // (import, export), Blender's axis-matrix term of 4.4e-8 x the other
                       // coordinate, 6-decimal printing; capped at 1e-4 of the extent
  double side_tol = 0; // how far a wall / base vertex may sit from its plane
};

Measure measure(const Context& cx, const GridRecoveryOptions& opt) {
  const Mesh& mesh = cx.mesh;
  const MeshObject& o = cx.o;
  Measure m;
  m.lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  m.hi = -m.lo;
  for (int v : o.face_vertices) {
    m.lo = m.lo.cwiseMin(o.vertices[static_cast<size_t>(v)]);
    m.hi = m.hi.cwiseMax(o.vertices[static_cast<size_t>(v)]);
  }
  m.L = (m.hi - m.lo).maxCoeff();
  m.maxabs = std::max(m.lo.cwiseAbs().maxCoeff(), m.hi.cwiseAbs().maxCoeff());
  m.prec = std::max(mesh.relative_precision, std::numeric_limits<double>::epsilon());
  m.eps_c = 2 * m.prec * m.maxabs + 1e-12 * m.L;
  if (!(m.L > 0)) throw cx.general("degenerate: all vertices coincide");
  m.eps_z = 4 * m.prec * m.maxabs + 1e-12 * m.L;
  m.noise = std::max(m.eps_c, std::min(2.5 * kFloatUlp * m.maxabs + 1e-6, 1e-4 * m.L));
  m.side_tol = m.noise + (opt.grid ? opt.tolerance * opt.grid->cell_size : 0);
  return m;
}

struct FaceClasses {
  std::vector<uint8_t> cls;
  double side_area[6] = {0, 0, 0, 0, 0, 0};
  int top_count = 0;
  double base_zmin = std::numeric_limits<double>::infinity(), base_zmax = -base_zmin;  // base vertices
};

/// Side walls (all vertices on one side of the box), top (facing up), base (facing down, on the
/// lowest level, within float32 noise).
FaceClasses classify_faces(const Context& cx, const Measure& m, const GridRecoveryOptions& opt) {
  const MeshObject& o = cx.o;
  const int nf = o.face_count();
  FaceClasses fc;
  fc.cls.assign(static_cast<size_t>(nf), kIgnored);
  int first_zero = -1, zero_count = 0;
  const Vec3& lo = m.lo;
  const Vec3& hi = m.hi;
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
      on[kSouth] = on[kSouth] && a.y() <= m.side_tol;
      on[kEast] = on[kEast] && (hi.x() - lo.x()) - a.x() <= m.side_tol;
      on[kNorth] = on[kNorth] && (hi.y() - lo.y()) - a.y() <= m.side_tol;
      on[kWest] = on[kWest] && a.x() <= m.side_tol;
      at_base = at_base && a.z() <= 2 * m.noise;
    }
    // Zero area relative to the face's own size (rounding of the coordinates included).
    const double area_eps = 1e-12 * e2 + 2 * m.eps_c * std::sqrt(e2);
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
      fc.cls[static_cast<size_t>(f)] = static_cast<uint8_t>(side);
      fc.side_area[side] += out;
      continue;
    }
    if (A.z() > area_eps) {
      fc.cls[static_cast<size_t>(f)] = kTop;
      ++fc.top_count;
    } else if (A.z() < -area_eps && at_base) {
      fc.cls[static_cast<size_t>(f)] = kBase;
      fc.side_area[kBase] += -A.z();
      for (int i = 0; i < k; ++i) {
        const double z = o.vertices[static_cast<size_t>(fv[i])].z();
        fc.base_zmin = std::min(fc.base_zmin, z);
        fc.base_zmax = std::max(fc.base_zmax, z);
      }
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
  if (fc.top_count == 0) throw cx.general("no upward-facing top faces: not a terrain (inverted normals?)");
  return fc;
}

/// True when the base is flat only within float32 noise: a 3D tool re-saved the file in single
/// precision (and maybe through an axis matrix). Rounding tolerances then widen to the noise.
bool is_noisy(const FaceClasses& fc, const Measure& m) {
  return fc.base_zmax >= fc.base_zmin && fc.base_zmax - fc.base_zmin > m.eps_z;
}

/// The lattice: the given descriptor, or inferred from the top faces' extent and edges.
ObtGrid find_lattice(const Context& cx, const Measure& m, const FaceClasses& fc, bool noisy,
                     const GridRecoveryOptions& opt) {
  const MeshObject& o = cx.o;
  ObtGrid g;
  if (opt.grid) {
    g = *opt.grid;
    g.first_top_vertex = 0;
    g.start_fid = 0;
    return g;
  }
  double tx0 = std::numeric_limits<double>::infinity(), ty0 = tx0, tx1 = -tx0, ty1 = -tx0;
  std::vector<double> edge_len;
  for (int f = 0; f < o.face_count(); ++f) {
    if (fc.cls[static_cast<size_t>(f)] != kTop) continue;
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
  double dl = opt.cell_size;
  if (!(dl > 0)) {
    std::nth_element(edge_len.begin(), edge_len.begin() + static_cast<long>(edge_len.size() / 2), edge_len.end());
    dl = edge_len[edge_len.size() / 2];
    if (!(dl > m.eps_c)) throw cx.general("cannot infer the cell size from the top faces; pass --cell-size");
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
  // How far a grid parameter may be from the round number it was written as.
  const double round_tol = noisy ? m.noise : 2 * m.prec * m.maxabs;
  if (opt.cell_size > 0 || opt.resample) {
    g.cell_size = dl;
  } else {
    const double dl_fit = wx / g.ncols;  // average over the whole width: more precise
    g.cell_size = nice(dl_fit, round_tol / g.ncols + 1e-15 * dl_fit);
  }
  g.x0 = nice(tx0, noisy ? m.noise : 2 * m.prec * std::abs(tx0));
  g.y0 = nice(ty0, noisy ? m.noise : 2 * m.prec * std::abs(ty0));
  return g;
}

/// A grid descriptor is a claim of the file: check it against the vertices present before
/// anything of its size is allocated (a 1 KB OBJ must not ask for 2e9 nodes).
void check_lattice_size(const Context& cx, const ObtGrid& g, const GridRecoveryOptions& opt) {
  if (const std::string why = grid_size_problem(g); !why.empty()) throw cx.general("grid: " + why);
  const long long have = static_cast<long long>(cx.o.vertices.size());
  const long long limit = opt.resample ? 64 * have + 1000000 : have;  // resampling may refine
  if (g.vertex_count() > limit)
    throw cx.general("the grid of " + std::to_string(g.ncols) + " x " + std::to_string(g.nrows) + " cells needs " +
                     std::to_string(g.vertex_count()) + " top vertices but the terrain has only " +
                     std::to_string(have) + " vertices (wrong grid descriptor?)");
}

/// Every top vertex on its lattice node, every cell covered exactly once by top faces; fills z.
void place_top_vertices(const Context& cx, const ObtGrid& g, const FaceClasses& fc, double tol, double eps_z,
                        std::vector<double>& z_out) {
  const MeshObject& o = cx.o;
  const double dl = g.cell_size;
  const int ncols = g.ncols, nrows = g.nrows;
  std::vector<int> src(z_out.size(), -1);
  std::vector<uint8_t> quarters(static_cast<size_t>(ncols) * nrows, 0);
  const std::string hint = "; use --resample to re-sample the edited surface onto the grid";
  for (int f = 0; f < o.face_count(); ++f) {
    if (fc.cls[static_cast<size_t>(f)] != kTop) continue;
    const int* fv = o.face(f);
    const int k = o.face_size(f);
    if (k > 4)
      throw cx.at_face(f, "top face with " + std::to_string(k) +
                              " vertices: top faces must be triangles or quads of one grid cell" + hint);
    int cc[4], rr[4];
    for (int i = 0; i < k; ++i) {
      const int v = fv[i];
      const Vec3& p = o.vertices[static_cast<size_t>(v)];
      const double fcol = (p.x() - g.x0) / dl, frow = (p.y() - g.y0) / dl;
      const long c = std::lround(fcol), r = std::lround(frow);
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
        z_out[node] = z;
      } else if (std::abs(z_out[node] - z) > eps_z) {
        throw cx.at_vertex(v, "grid node col " + std::to_string(c) + " row " + std::to_string(r) +
                                  " has two elevations, " + num(z) + " here and " + num(z_out[node]) + " at " +
                                  cx.mesh.describe_vertex(o, src[node]) + hint);
      }
    }
    const int c0 = *std::min_element(cc, cc + k), r0 = *std::min_element(rr, rr + k);
    const int c1 = *std::max_element(cc, cc + k), r1 = *std::max_element(rr, rr + k);
    if (c1 - c0 != 1 || r1 - r0 != 1) {
      // Name the vertex that is farthest from the face's others: the one a user moved.
      int far = 0;
      double far_d = -1;
      for (int i = 0; i < k; ++i) {
        double d = 0;
        for (int j = 0; j < k; ++j) d += std::abs(cc[i] - cc[j]) + std::abs(rr[i] - rr[j]);
        if (d > far_d) far_d = d, far = i;
      }
      throw cx.at_face(f, "top face does not span exactly one grid cell (cols " + std::to_string(c0) + ".." +
                              std::to_string(c1) + ", rows " + std::to_string(r0) + ".." + std::to_string(r1) +
                              "; moved in xy? " + cx.mesh.describe_vertex(o, fv[far]) + ")" + hint);
    }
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
}

/// --resample: vertical ray casting at every lattice node onto the (fan-triangulated) top faces;
/// the highest hit wins.
void resample_top(const Context& cx, const ObtGrid& g, const FaceClasses& fc, double tol, double eps_c,
                  std::vector<double>& z_out) {
  const MeshObject& o = cx.o;
  const double dl = g.cell_size;
  const int ncols = g.ncols, nrows = g.nrows;
  const double inf = std::numeric_limits<double>::infinity();
  std::fill(z_out.begin(), z_out.end(), -inf);
  for (int f = 0; f < o.face_count(); ++f) {
    if (fc.cls[static_cast<size_t>(f)] != kTop) continue;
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
          double& zn = z_out[static_cast<size_t>(g.vertex_id(cc, rr))];
          zn = std::max(zn, z);
        }
    }
  }
  for (int c = 0; c <= ncols; ++c)
    for (int r = 0; r <= nrows; ++r)
      if (z_out[static_cast<size_t>(g.vertex_id(c, r))] == -inf)
        throw cx.general("--resample: grid node col " + std::to_string(c) + " row " + std::to_string(r) + " at (" +
                         num(g.vertex_x(c)) + " " + num(g.vertex_y(r)) +
                         ") is not under the top surface (hole, or the surface does not reach the grid edge)");
}

/// Elevations a float32 tool moved go back to the 0.1 mm lattice asc2obj writes
/// (terrain/obt_from_dem.h): the original comes back, and an edit shows to 0.1 mm.
double to_elevation_lattice(double z) { return std::round(z * 10000.0) / 10000.0; }

/// The base z: the descriptor's when the mesh agrees, else the mesh's lowest level.
double find_base(const Measure& m, const FaceClasses& fc, bool noisy, const GridRecoveryOptions& opt) {
  const double mesh_base = m.lo.z();
  const double agree = noisy ? 2 * m.noise : m.eps_z;
  if (opt.base_z && std::abs(*opt.base_z - mesh_base) <= agree) return *opt.base_z;
  if (noisy) return nice(0.5 * (fc.base_zmin + fc.base_zmax), m.noise);
  return mesh_base;
}

/// Closedness by areas: every side wall must cover the area between the top boundary and the
/// base, the base the whole grid.
void check_closed(const Context& cx, const Measure& m, const FaceClasses& fc, const ObtGrid& g,
                  const std::vector<double>& z, double base_z, bool noisy, const GridRecoveryOptions& opt) {
  double top_min = std::numeric_limits<double>::infinity();
  for (double v : z) top_min = std::min(top_min, v);
  if (!(base_z < top_min))
    throw cx.general("the base (z = " + num(base_z) + ") is not below the top surface (lowest top z = " + num(top_min) +
                     "): the terrain needs a flat base under the whole grid");
  const double rel = std::max(1e-9, 100 * m.prec);
  const double dl = g.cell_size;
  const int ncols = g.ncols, nrows = g.nrows;
  const double W = ncols * dl, H = nrows * dl;
  const double noise_area = noisy ? 8 * m.noise * (W + H) : 0;  // each edge moved by the noise
  auto check = [&](int s, double expected) {
    const double got = fc.side_area[s];
    const double slack = rel * std::max(expected, W * H / std::max(W, H)) + 1e-12 * m.L * m.L + noise_area;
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
  check(kSouth, wall([&](int c) { return z[static_cast<size_t>(g.vertex_id(c, 0))]; }, ncols));
  check(kNorth, wall([&](int c) { return z[static_cast<size_t>(g.vertex_id(c, nrows))]; }, ncols));
  check(kWest, wall([&](int r) { return z[static_cast<size_t>(g.vertex_id(0, r))]; }, nrows));
  check(kEast, wall([&](int r) { return z[static_cast<size_t>(g.vertex_id(ncols, r))]; }, nrows));
}

/// True if every coordinate the faces use is a float32 value and the coordinates are so large
/// that float32 cannot keep 0.1 mm: a single-precision tool saved map coordinates.
bool map_coordinates_in_float32(const MeshObject& o, double maxabs) {
  if (!(maxabs * kFloatUlp > kFloatStepLimit)) return false;
  for (int v : o.face_vertices) {
    const Vec3& p = o.vertices[static_cast<size_t>(v)];
    for (int k = 0; k < 3; ++k)
      if (static_cast<double>(static_cast<float>(p[k])) != p[k]) return false;
  }
  return true;
}

/// The spacing of floats at |v|.
double float_step(double v) {
  const float f = static_cast<float>(std::abs(v));
  return static_cast<double>(std::nextafter(f, std::numeric_limits<float>::infinity()) - f);
}

std::string float32_story(const Context& cx, double maxabs) {
  return cx.mesh.source + ": coordinates up to " + num(maxabs) +
         " m were saved in single precision (float32, as Blender and most 3D tools keep meshes): float32 keeps "
         "about 7 digits, steps of " + num(float_step(maxabs)) +
         " m here, so the terrain moved (Blender's axis conversion adds up to 4.4e-8 x the coordinate). "
         "Write the terrain in local coordinates (asc2obj without --origin zero) before editing it in a 3D tool";
}

RecoveredGrid recover_grid_phases(const Context& cx, const GridRecoveryOptions& opt) {
  if (cx.o.face_count() == 0) throw cx.general("no faces");
  if (!(opt.tolerance > 0 && opt.tolerance < 0.5)) throw cx.general("tolerance must be in (0, 0.5) cells");
  const Measure m = measure(cx, opt);
  const FaceClasses fc = classify_faces(cx, m, opt);
  const bool noisy = is_noisy(fc, m);
  if (noisy && m.maxabs * kFloatUlp > kFloatStepLimit)
    throw InputError(float32_story(cx, m.maxabs) + " (the base is flat only to " +
                     num(fc.base_zmax - fc.base_zmin) + " m)");
  const ObtGrid g = find_lattice(cx, m, fc, noisy, opt);
  check_lattice_size(cx, g, opt);
  const double tol = opt.tolerance * g.cell_size + m.eps_c;
  RecoveredGrid out;
  out.z.assign(static_cast<size_t>(g.vertex_count()), std::numeric_limits<double>::quiet_NaN());
  if (!opt.resample) {
    place_top_vertices(cx, g, fc, tol, noisy ? 2 * m.noise : m.eps_z, out.z);
  } else {
    resample_top(cx, g, fc, tol, m.eps_c, out.z);
    out.resampled = true;
  }
  if (noisy)
    for (double& z : out.z) z = to_elevation_lattice(z);
  const double base_z = find_base(m, fc, noisy, opt);
  check_closed(cx, m, fc, g, out.z, base_z, noisy, opt);
  out.grid = g;
  out.base_z = base_z;
  return out;
}

}  // namespace

RecoveredGrid recover_grid(const Mesh& mesh, const MeshObject& o, const GridRecoveryOptions& opt) {
  const Context cx{mesh, o};
  try {
    return recover_grid_phases(cx, opt);
  } catch (const InputError& e) {
    // A float32 tool that re-saved map coordinates: say that first, the symptom after.
    double maxabs = 0;
    for (int v : o.face_vertices) maxabs = std::max(maxabs, o.vertices[static_cast<size_t>(v)].cwiseAbs().maxCoeff());
    const std::string what = e.what();
    if (what.find("single precision") == std::string::npos && map_coordinates_in_float32(o, maxabs))
      throw InputError(float32_story(cx, maxabs) + " (what it broke: " + what + ")");
    throw;
  }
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
