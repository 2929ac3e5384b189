// VTK XML PolyData (.vtp, binary: appended raw data, each array zlib-compressed) frames, a .pvd
// time collection, centroid paths, the terrain, the obstacles, and a ParaView state file.
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "post/post_internal.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/number_format.h"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the VTK writer stores the host's bytes as LittleEndian"
#endif

namespace dda::post {
namespace {

struct Array {
  std::string name, type;  // type Float64 / Int32 / Int64
  int components = 1;
  std::vector<double> values;
};

struct Poly {
  std::vector<Vec3> points;
  std::vector<std::vector<long>> cells;  // polygons, or polylines if `lines`
  bool lines = false;
  std::vector<Array> cell_data, point_data;
};

/// The values as the bytes of their VTK type.
std::string raw_bytes(const Array& a) {
  std::string out;
  for (double v : a.values) {
    char b[8];
    size_t n = 8;
    if (a.type == "Int32") {
      const int32_t i = static_cast<int32_t>(v);
      std::memcpy(b, &i, n = 4);
    } else if (a.type == "Int64") {
      const int64_t i = static_cast<int64_t>(v);
      std::memcpy(b, &i, n);
    } else {
      std::memcpy(b, &v, n);
    }
    out.append(b, n);
  }
  return out;
}

/// One appended array as vtkZLibDataCompressor writes it: a UInt64 header [number of blocks,
/// block size, size of the last block, compressed size of each block], then the blocks. One
/// block per array (an array of a few MB compresses as well in one piece).
std::string compressed(const std::string& raw, const std::string& path) {
  std::vector<uint64_t> header;
  std::string body;
  if (raw.empty()) {
    header = {0, 0, 0};
  } else {
    uLongf n = compressBound(raw.size());
    body.resize(n);
    if (compress2(reinterpret_cast<Bytef*>(&body[0]), &n, reinterpret_cast<const Bytef*>(raw.data()), raw.size(),
                  Z_DEFAULT_COMPRESSION) != Z_OK)
      throw InputError(path + ": zlib compression failed");
    body.resize(n);
    header = {1, raw.size(), raw.size(), n};
  }
  return std::string(reinterpret_cast<const char*>(header.data()), header.size() * 8) + body;
}

/// Writes the DataArray tag of `a` (appended at the current end of `blob`) and appends its data.
void add_array(std::ostream& s, const Array& a, std::string& blob, const std::string& path) {
  s << "        <DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
    << "\" format=\"appended\" offset=\"" << blob.size() << "\"/>\n";
  blob += compressed(raw_bytes(a), path);
}

void write_vtp(const std::string& path, const Poly& p, PostReport& rep) {
  AtomicOutput out(path, StaleTemporaries::Keep);  // write_vtk swept the folder once
  std::ostream& s = out.stream();
  std::string blob;
  s << "<?xml version=\"1.0\"?>\n"
       "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
       "compressor=\"vtkZLibDataCompressor\">\n"
       "  <PolyData>\n"
    << "    <Piece NumberOfPoints=\"" << p.points.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\""
    << (p.lines ? p.cells.size() : 0) << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << (p.lines ? 0 : p.cells.size())
    << "\">\n";
  s << "      <PointData>\n";
  for (const Array& a : p.point_data) add_array(s, a, blob, path);
  s << "      </PointData>\n      <CellData>\n";
  for (const Array& a : p.cell_data) add_array(s, a, blob, path);
  s << "      </CellData>\n      <Points>\n";
  Array pts{"Points", "Float64", 3, {}};
  pts.values.reserve(p.points.size() * 3);
  for (const Vec3& v : p.points) pts.values.insert(pts.values.end(), {v.x(), v.y(), v.z()});
  add_array(s, pts, blob, path);
  const char* section = p.lines ? "Lines" : "Polys";
  s << "      </Points>\n      <" << section << ">\n";
  Array conn{"connectivity", "Int64", 1, {}}, offsets{"offsets", "Int64", 1, {}};
  size_t off = 0;
  for (const auto& c : p.cells) {
    for (long i : c) conn.values.push_back(static_cast<double>(i));
    off += c.size();
    offsets.values.push_back(static_cast<double>(off));
  }
  add_array(s, conn, blob, path);
  add_array(s, offsets, blob, path);
  s << "      </" << section << ">\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  s.write(blob.data(), static_cast<std::streamsize>(blob.size()));
  s << "\n  </AppendedData>\n</VTKFile>\n";
  out.commit();
  rep.written.push_back(path);
}

double von_mises(const Vec6& s) {  // Voigt [sx sy sz tyz tzx txy]
  const double a = s(0) - s(1), b = s(1) - s(2), c = s(2) - s(0);
  return std::sqrt(0.5 * (a * a + b * b + c * c) + 3 * (s(3) * s(3) + s(4) * s(4) + s(5) * s(5)));
}

/// A ParaView property element list: <Property name=... number_of_elements=n> with Element values.
std::string property(int id, const std::string& name, const std::vector<std::string>& values) {
  std::string s = "      <Property name=\"" + name + "\" id=\"" + std::to_string(id) + "." + name +
                  "\" number_of_elements=\"" + std::to_string(values.size()) + "\">";
  for (size_t i = 0; i < values.size(); ++i)
    s += "<Element index=\"" + std::to_string(i) + "\" value=\"" + values[i] + "\"/>";
  return s + "</Property>\n";
}

std::string proxy_property(int id, const std::string& name, const std::vector<int>& proxies, bool port = false) {
  std::string s = "      <Property name=\"" + name + "\" id=\"" + std::to_string(id) + "." + name +
                  "\" number_of_elements=\"" + std::to_string(proxies.size()) + "\">";
  for (int p : proxies) s += "<Proxy value=\"" + std::to_string(p) + "\"" + (port ? " output_port=\"0\"" : "") + "/>";
  return s + "</Property>\n";
}

std::vector<std::string> nums(std::initializer_list<double> v) {
  std::vector<std::string> out;
  for (double x : v) out.push_back(format_double(x));
  return out;
}

/// Lookup table `id` over [lo, hi] through the colours (r, g, b at evenly spaced values).
std::string lookup_table(int id, double lo, double hi, const std::vector<Vec3>& colours) {
  if (!(hi > lo)) hi = lo + 1;
  std::vector<std::string> pts;
  for (size_t k = 0; k < colours.size(); ++k) {
    const double x = lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(colours.size() - 1);
    for (double v : {x, colours[k].x(), colours[k].y(), colours[k].z()}) pts.push_back(format_double(v));
  }
  return "    <Proxy group=\"lookup_tables\" type=\"PVLookupTable\" id=\"" + std::to_string(id) +
         "\" servers=\"21\">\n" + property(id, "RGBPoints", pts) + property(id, "ColorSpace", {"0"}) +
         property(id, "AutomaticRescaleRangeMode", {"-1"}) + property(id, "ScalarRangeInitialized", {"1"}) +
         "    </Proxy>\n";
}

std::string representation(int id, int input, bool cells, const std::string& array, int lut) {
  return "    <Proxy group=\"representations\" type=\"GeometryRepresentation\" id=\"" + std::to_string(id) +
         "\" servers=\"21\">\n" + proxy_property(id, "Input", {input}, true) +
         property(id, "ColorArrayName", {"", "", "", cells ? "1" : "0", array}) +
         proxy_property(id, "LookupTable", {lut}) + property(id, "Visibility", {"1"}) + "    </Proxy>\n";
}

}  // namespace

void write_paraview_state(const std::string& dir, bool with_terrain, double zmin, double zmax, double vmax,
                          const Vec3& lo, const Vec3& hi, PostReport& rep, double obstacle_force_max) {
  // ids: 100 blocks.pvd, 200 terrain.vtp, 250 obstacles.vtp, 300/400/450 lookup tables,
  // 500/600/650 representations, 700 view, 800 time keeper, 900 animation scene, 1000 layout
  const bool with_obstacles = obstacle_force_max >= 0;
  std::vector<int> sources = {100}, shown = {500};
  if (with_terrain) sources.push_back(200), shown.push_back(600);
  if (with_obstacles) sources.push_back(250), shown.push_back(650);
  const Vec3 centre = 0.5 * (lo + hi);
  const double size = std::max((hi - lo).norm(), 1.0);
  const Vec3 eye = centre + 2.0 * size * Vec3(0.45, -0.65, 0.6).normalized();  // from the south-east, above
  std::string x = "<?xml version=\"1.0\"?>\n<ParaView>\n  <ServerManagerState version=\"5.11.0\">\n";
  x += "    <Proxy group=\"sources\" type=\"PVDReader\" id=\"100\" servers=\"1\">\n" +
       property(100, "FileName", {"blocks.pvd"}) + "    </Proxy>\n";
  if (with_terrain)
    x += "    <Proxy group=\"sources\" type=\"XMLPolyDataReader\" id=\"200\" servers=\"1\">\n" +
         property(200, "FileName", {"terrain.vtp"}) + "    </Proxy>\n";
  // speed: dark blue - magenta - orange - yellow (as matplotlib's plasma); elevation: green - tan - white
  x += lookup_table(300, 0, vmax, {{0.05, 0.03, 0.53}, {0.49, 0.01, 0.66}, {0.80, 0.28, 0.47}, {0.97, 0.59, 0.25},
                                   {0.94, 0.98, 0.13}});
  x += representation(500, 100, true, "speed", 300);
  if (with_terrain) {
    x += lookup_table(400, zmin, zmax, {{0.18, 0.38, 0.20}, {0.52, 0.60, 0.34}, {0.76, 0.68, 0.50}, {0.95, 0.94, 0.91}});
    x += representation(600, 200, false, "elevation", 400);
  }
  if (with_obstacles) {  // by their peak force: grey (none) to dark red
    x += "    <Proxy group=\"sources\" type=\"XMLPolyDataReader\" id=\"250\" servers=\"1\">\n" +
         property(250, "FileName", {"obstacles.vtp"}) + "    </Proxy>\n";
    x += lookup_table(450, 0, obstacle_force_max, {{0.60, 0.60, 0.60}, {0.85, 0.45, 0.30}, {0.55, 0.05, 0.05}});
    x += representation(650, 250, true, "peak_force", 450);
  }
  x += "    <Proxy group=\"views\" type=\"RenderView\" id=\"700\" servers=\"21\">\n" +
       proxy_property(700, "Representations", shown) +
       property(700, "CameraPosition", nums({eye.x(), eye.y(), eye.z()})) +
       property(700, "CameraFocalPoint", nums({centre.x(), centre.y(), centre.z()})) +
       property(700, "CameraViewUp", {"0", "0", "1"}) + "    </Proxy>\n";
  x += "    <Proxy group=\"misc\" type=\"TimeKeeper\" id=\"800\" servers=\"16\">\n" +
       proxy_property(800, "Views", {700}) +
       proxy_property(800, "TimeSources", sources) +
       "    </Proxy>\n";
  x += "    <Proxy group=\"animation\" type=\"AnimationScene\" id=\"900\" servers=\"16\">\n" +
       proxy_property(900, "TimeKeeper", {800}) + proxy_property(900, "ViewModules", {700}) +
       property(900, "PlayMode", {"2"}) + "    </Proxy>\n";  // 2: snap to the frames' times
  x += "    <Proxy group=\"misc\" type=\"ViewLayout\" id=\"1000\" servers=\"20\">\n"
       "      <Layout number_of_elements=\"1\"><Item direction=\"0\" fraction=\"0.5\" view=\"700\"/></Layout>\n"
       "    </Proxy>\n";
  x += std::string("    <ProxyCollection name=\"sources\"><Item id=\"100\" name=\"blocks\"/>") +
       (with_terrain ? "<Item id=\"200\" name=\"terrain\"/>" : "") +
       (with_obstacles ? "<Item id=\"250\" name=\"obstacles\"/>" : "") + "</ProxyCollection>\n";
  x += std::string("    <ProxyCollection name=\"lookup_tables\"><Item id=\"300\" name=\"speed.PVLookupTable\"/>") +
       (with_terrain ? "<Item id=\"400\" name=\"elevation.PVLookupTable\"/>" : "") +
       (with_obstacles ? "<Item id=\"450\" name=\"peak_force.PVLookupTable\"/>" : "") + "</ProxyCollection>\n";
  x += std::string("    <ProxyCollection name=\"representations\"><Item id=\"500\" name=\"blocks-display\"/>") +
       (with_terrain ? "<Item id=\"600\" name=\"terrain-display\"/>" : "") +
       (with_obstacles ? "<Item id=\"650\" name=\"obstacles-display\"/>" : "") + "</ProxyCollection>\n";
  x += "    <ProxyCollection name=\"views\"><Item id=\"700\" name=\"RenderView1\"/></ProxyCollection>\n"
       "    <ProxyCollection name=\"timekeeper\"><Item id=\"800\" name=\"TimeKeeper\"/></ProxyCollection>\n"
       "    <ProxyCollection name=\"animation\"><Item id=\"900\" name=\"AnimationScene1\"/></ProxyCollection>\n"
       "    <ProxyCollection name=\"layouts\"><Item id=\"1000\" name=\"Layout #1\"/></ProxyCollection>\n"
       "  </ServerManagerState>\n</ParaView>\n";
  const std::string path = dir + "/landslide.pvsm";
  AtomicOutput out(path);
  out.stream() << x;
  out.commit();
  rep.written.push_back(path);
}

void write_vtk(const Results& r, const Tracks& t, const std::vector<size_t>& sel, const Terrain* terrain,
               const Vec3& terrain_origin, bool map_coords, const std::string& dir, PostReport& rep) {
  remove_stale_temporaries_in(dir);
  const Vec3 shift = map_coords ? r.origin : Vec3::Zero();
  const size_t nb = r.blocks.size();
  bool rebuilt_note = false;
  std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (size_t f : sel) {
    const ResultsFrame& fr = r.frames[f];
    if (!frame_shapes_exact(r, fr)) rebuilt_note = true;  // a deformable block's strain is missing
    Poly p;
    Array id{"block_id", "Int32", 1, {}}, speed{"speed", "Float64", 1, {}}, vel{"velocity", "Float64", 3, {}},
        disp{"displacement", "Float64", 3, {}}, stress{"stress", "Float64", 6, {}}, vm{"von_mises", "Float64", 1, {}};
    for (size_t b = 0; b < nb; ++b) {
      const long base = static_cast<long>(p.points.size());
      for (const Vec3& v : frame_vertices(r, fr, b)) p.points.push_back(v + shift);
      const ResultsBlockFrame& bf = fr.blocks[b];
      const Vec3 d = bf.centroid - r.blocks[b].centroid;
      for (const auto& face : r.blocks[b].faces) {
        std::vector<long> c;
        for (int i : face) c.push_back(base + i);
        p.cells.push_back(std::move(c));
        id.values.push_back(static_cast<double>(b));
        speed.values.push_back(t.speed[b][f]);
        vel.values.insert(vel.values.end(), {bf.velocity(0), bf.velocity(1), bf.velocity(2)});
        disp.values.insert(disp.values.end(), {d.x(), d.y(), d.z()});
        for (int k = 0; k < 6; ++k) stress.values.push_back(bf.stress(k));
        vm.values.push_back(von_mises(bf.stress));
      }
    }
    p.cell_data = {id, speed, vel, disp, stress, vm};
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06ld.vtp", fr.frame);
    write_vtp(dir + "/" + name, p, rep);
    pvd += "    <DataSet timestep=\"" + format_double(fr.time) + "\" group=\"\" part=\"0\" file=\"" + name + "\"/>\n";
  }
  pvd += "  </Collection>\n</VTKFile>\n";
  {
    AtomicOutput out(dir + "/blocks.pvd");
    out.stream() << pvd;
    out.commit();
    rep.written.push_back(dir + "/blocks.pvd");
  }
  if (rebuilt_note)
    rep.warnings.push_back(dir + ": some frames have no vertices in the results: block shapes rebuilt rigidly from "
                           "the start shape, centroid and rotation (strain not shown)");
  if (!r.frames.empty()) {  // centroid paths, one polyline per block, all frames
    Poly p;
    p.lines = true;
    Array id{"block_id", "Int32", 1, {}}, speed{"speed", "Float64", 1, {}}, time{"time", "Float64", 1, {}};
    for (size_t b = 0; b < nb; ++b) {
      std::vector<long> c;
      for (size_t f = 0; f < r.frames.size(); ++f) {
        c.push_back(static_cast<long>(p.points.size()));
        p.points.push_back(t.centroid[b][f] + shift);
        speed.values.push_back(t.speed[b][f]);
        time.values.push_back(r.frames[f].time);
      }
      p.cells.push_back(std::move(c));
      id.values.push_back(static_cast<double>(b));
    }
    p.cell_data = {id};
    p.point_data = {speed, time};
    write_vtp(dir + "/trajectories.vtp", p, rep);
  }
  if (terrain) {  // top surface of the OBT
    const ObtGrid& g = terrain->grid;
    const Vec3 ts = map_coords ? terrain_origin : Vec3::Zero();
    Poly p;
    Array elev{"elevation", "Float64", 1, {}};
    for (int c = 0; c <= g.ncols; ++c)
      for (int q = 0; q <= g.nrows; ++q) {
        const double z = terrain->z[static_cast<size_t>(c) * (g.nrows + 1) + q];
        p.points.push_back(Vec3(g.vertex_x(c), g.vertex_y(q), z) + ts);
        elev.values.push_back(z + terrain_origin.z());
      }
    auto v = [&](int c, int q) { return static_cast<long>(c) * (g.nrows + 1) + q; };
    for (int c = 0; c < g.ncols; ++c)
      for (int q = 0; q < g.nrows; ++q) {
        p.cells.push_back({v(c, q), v(c + 1, q), v(c + 1, q + 1)});
        p.cells.push_back({v(c, q), v(c + 1, q + 1), v(c, q + 1)});
      }
    p.point_data = {elev};
    write_vtp(dir + "/terrain.vtp", p, rep);
  }
  double obstacle_force_max = -1;  // < 0: no obstacles
  if (!r.obstacles.empty()) {  // fixed blocks: their shape, and what they took from the landslide
    obstacle_force_max = 0;
    Poly p;
    Array id{"obstacle_id", "Int32", 1, {}}, peak{"peak_force", "Float64", 1, {}},
        peak_time{"peak_time", "Float64", 1, {}}, impulse{"impulse", "Float64", 3, {}},
        impulse_mag{"impulse_magnitude", "Float64", 1, {}}, struck{"blocks_struck", "Int32", 1, {}};
    for (size_t k = 0; k < r.obstacles.size(); ++k) {
      const ResultsObstacleInfo& info = r.obstacles[k];
      std::string over;
      const ResultsObstacleLoad l = obstacle_totals(r, k, over);
      obstacle_force_max = std::max(obstacle_force_max, l.peak_force);
      const long base = static_cast<long>(p.points.size());
      for (const Vec3& v : info.vertices) p.points.push_back(v + shift);
      for (const auto& face : info.faces) {
        std::vector<long> c;
        for (int i : face) c.push_back(base + i);
        p.cells.push_back(std::move(c));
        id.values.push_back(static_cast<double>(k));
        peak.values.push_back(l.peak_force);
        peak_time.values.push_back(l.peak_time);
        impulse.values.insert(impulse.values.end(), {l.impulse.x(), l.impulse.y(), l.impulse.z()});
        impulse_mag.values.push_back(l.impulse.norm());
        struck.values.push_back(r.has_obstacle_loads ? static_cast<double>(l.struck_by.size()) : -1.0);
      }
    }
    p.cell_data = {id, peak, peak_time, impulse, impulse_mag, struck};
    write_vtp(dir + "/obstacles.vtp", p, rep);
  }
  // landslide.pvsm: the view's extent is the terrain's, or the blocks' at the first and last frame
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
  double zmin = HUGE_VAL, zmax = -HUGE_VAL, vmax = 0;
  if (terrain) {
    const ObtGrid& g = terrain->grid;
    const Vec3 ts = map_coords ? terrain_origin : Vec3::Zero();
    for (int c = 0; c <= g.ncols; ++c)
      for (int q = 0; q <= g.nrows; ++q) {
        const double z = terrain->z[static_cast<size_t>(c) * (g.nrows + 1) + q];
        const Vec3 v = Vec3(g.vertex_x(c), g.vertex_y(q), z) + ts;
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
        zmin = std::min(zmin, z + terrain_origin.z());
        zmax = std::max(zmax, z + terrain_origin.z());
      }
  }
  for (size_t b = 0; b < nb; ++b) {
    for (double v : t.speed[b]) vmax = std::max(vmax, v);
    if (!terrain && !r.frames.empty())
      for (const ResultsFrame* f : {&r.frames.front(), &r.frames.back()})
        for (const Vec3& v : frame_vertices(r, *f, b)) {
          lo = lo.cwiseMin(v + shift);
          hi = hi.cwiseMax(v + shift);
        }
  }
  if (lo.x() <= hi.x())
    write_paraview_state(dir, terrain != nullptr, zmin, zmax, vmax, lo, hi, rep, obstacle_force_max);
}

}  // namespace dda::post
