// dda-post: a hand-written results file (the JSON lines ResultsWriter writes) of two boxes on a
// flat terrain; one is translated by a known vector, the other stays. [post]
#include <cpl_vsi.h>
#include <gdal.h>
#include <zlib.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "io/blk.h"
#include "io/raster.h"
#include "post/post_process.h"
#include "../raster_test_util.h"
#include "../tool_test_util.h"
#include "sim/block_state.h"
#include "model/obt_block.h"

using dda::Vec3;
using json = nlohmann::json;
using namespace dda_test;

namespace {

const Vec3 kOrigin(500000, 4000000, 100);
const Vec3 kT(4.5, 6.5, 0);  // translation of block A over the run
const int kFrames = 11;

dda::Polyhedron box(const Vec3& lo, const Vec3& hi) {
  dda::Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return p;
}

json jv(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

const dda::Polyhedron kA = box({2, 2, 0}, {6, 6, 1});          // 4 x 4 x 1, moves by kT
const dda::Polyhedron kB = box({11.5, 1.5, 0}, {13.5, 3.5, 2});  // 2 x 2 x 2, stays

/// Writes the results file; `with_end` false = an interrupted run; `corrupt` puts a bad line inside;
/// `spin`: B turns about its vertical axis at this rate (rad/s) in frames 1-9, without moving.
void write_results(const std::string& path, bool with_end = true, bool corrupt = false, double spin = 0) {
  std::ofstream out(path);
  json h;
  h["type"] = "header";
  h["format"] = "dda-results";
  h["version"] = 1;
  h["program"] = "landslide-dda test";
  h["scene_file"] = "site.blk";
  h["control_file"] = "run.ctl";
  h["origin"] = jv(kOrigin);
  h["crs_wkt"] = "";
  json blocks = json::array();
  const dda::Polyhedron* shapes[2] = {&kA, &kB};
  const char* names[2] = {"A", "B"};
  for (int b = 0; b < 2; ++b) {
    const dda::MassProperties m = dda::mass_properties(*shapes[b]);
    json verts = json::array();
    for (const Vec3& v : shapes[b]->vertices) verts.push_back(jv(v));
    blocks.push_back({{"name", names[b]}, {"material", 0}, {"volume", m.volume}, {"mass", 2000 * m.volume},
                      {"centroid", jv(m.centroid)}, {"vertices", verts}, {"faces", shapes[b]->faces}});
  }
  h["blocks"] = blocks;
  h["terrain"] = {{"name", "terrain"}, {"x0", 0}, {"y0", 0}, {"cell_size", 1}, {"ncols", 20}, {"nrows", 20},
                  {"triangles", 800}};
  h["settings"] = {{"contact_tolerance", 0.01}};
  h["run_control"] = "";
  h["measured_points"] = json::array();
  out << h.dump() << "\n";
  for (int k = 0; k < kFrames; ++k) {
    const double s = k / 10.0, time = 0.1 * k;
    if (k > 0) {
      json st = {{"type", "step"}, {"step", k}, {"time", time}, {"dt", 0.1}, {"open_close", 2}, {"cuts", 0},
                 {"max_penetration", 1e-4 * k}, {"max_displacement", 0.01}, {"contacts", {3, 2, 1}}};
      out << st.dump() << "\n";
    }
    if (corrupt && k == 5) out << "{\"type\": \"frame\", this is not json\n";
    json f = {{"type", "frame"}, {"frame", k}, {"step", k}, {"time", time}};
    json fb = json::array();
    for (int b = 0; b < 2; ++b) {
      const Vec3 shift = b == 0 ? Vec3(s * kT) : Vec3::Zero();
      const dda::Polyhedron& p = *shapes[b];
      const Vec3 v = (b == 0 && k > 0 && k < 10) ? Vec3(kT / 1.0) : Vec3::Zero();
      json jb = {{"D", std::vector<double>(12, 0.0)},
                 {"centroid", jv(dda::mass_properties(p).centroid + shift)},
                 {"velocity", {v.x(), v.y(), v.z(), 0, 0, b == 1 && k > 0 && k < 10 ? spin : 0, 0, 0, 0, 0, 0, 0}},
                 {"rotation", {0, 0, 0}},
                 {"stress", {-1000.0 * b, 0, 0, 0, 0, 0}}};
      if (k % 2 == 0) {  // odd frames carry no vertices: rebuilt by dda-post
        json verts = json::array();
        for (const Vec3& x : p.vertices) verts.push_back(jv(x + shift));
        jb["vertices"] = verts;
      }
      fb.push_back(jb);
    }
    f["blocks"] = fb;
    f["contacts"] = {{"open", 3}, {"locked", 2}, {"sliding", 1}};
    // potential falls by 1000 J, the total drifts by +10 J (1 %)
    f["energy"] = {{"kinetic", 0}, {"potential", 1000 * (1 - s)}, {"elastic", 0}, {"contact", 0},
                   {"friction", 1000 * s}, {"damping", 0}, {"total", 1000 + 10 * s}};
    f["measured_points"] = json::array();
    out << f.dump() << "\n";
  }
  if (with_end) out << json({{"type", "end"}, {"status", "complete"}, {"steps", 10}, {"time", 1.0}, {"wall_seconds", 2.5}}).dump() << "\n";
}

void write_scene(const std::string& path) {
  dda::Scene sc;
  sc.geo.origin = kOrigin;
  sc.geo.crs_wkt = dda::crs_to_wkt("EPSG:32633");
  sc.materials.push_back({"rock", 2000, 1e9, 0.3});
  sc.contact = {30, 0, 1e9, 0};
  sc.blocks.push_back({"A", 0, kA});
  sc.blocks.push_back({"B", 0, kB});
  dda::Terrain t;
  t.grid.x0 = 0; t.grid.y0 = 0; t.grid.cell_size = 1; t.grid.ncols = 20; t.grid.nrows = 20;
  t.z.assign(static_cast<size_t>(t.grid.vertex_count()), 0.0);
  t.base_z = -5;
  t.shape = dda::build_obt_polyhedron(t.grid, t.z, t.base_z);
  sc.terrain = t;
  dda::write_blk_file(sc, path);
}

struct Vtp {
  long points = -1, polys = -1, lines = -1, conn = 0, offsets = 0;
  std::vector<double> xyz;
};

/// Minimal VTK XML PolyData reader (binary, appended raw, zlib): the Piece counts, and the
/// Points and Polys/Lines arrays decoded.
Vtp read_vtp(const std::string& text) {
  Vtp v;
  std::smatch m;
  const std::string xml = text.substr(0, text.find("<AppendedData"));
  if (std::regex_search(xml, m, std::regex("NumberOfPoints=\"(\\d+)\""))) v.points = std::stol(m[1]);
  if (std::regex_search(xml, m, std::regex("NumberOfPolys=\"(\\d+)\""))) v.polys = std::stol(m[1]);
  if (std::regex_search(xml, m, std::regex("NumberOfLines=\"(\\d+)\""))) v.lines = std::stol(m[1]);
  REQUIRE(xml.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos);
  const size_t data = text.find('_', text.find("<AppendedData")) + 1;
  auto array = [&](const std::string& after, const std::string& name) {
    std::vector<double> out;
    const size_t a = xml.find(after);
    if (a == std::string::npos) return out;
    const size_t b = xml.find("Name=\"" + name + "\"", a);
    if (b == std::string::npos) return out;
    const std::string tag = xml.substr(xml.rfind('<', b), xml.find('>', b) - xml.rfind('<', b));
    std::smatch t, o;
    REQUIRE(std::regex_search(tag, t, std::regex("type=\"(\\w+)\"")));
    REQUIRE(std::regex_search(tag, o, std::regex("offset=\"(\\d+)\"")));
    const char* p = text.data() + data + std::stoul(o[1]);
    uint64_t h[3];
    std::memcpy(h, p, sizeof h);
    if (h[0] == 0) return out;
    REQUIRE(h[0] == 1);
    uint64_t csize;
    std::memcpy(&csize, p + 24, 8);
    std::string raw(h[1], '\0');
    uLongf n = h[1];
    REQUIRE(uncompress(reinterpret_cast<Bytef*>(&raw[0]), &n, reinterpret_cast<const Bytef*>(p + 32), csize) == Z_OK);
    REQUIRE(n == h[1]);
    const std::string type = t[1];
    const size_t width = type == "Int32" ? 4 : 8;
    for (size_t k = 0; k + width <= raw.size(); k += width) {
      if (type == "Int32") { int32_t i; std::memcpy(&i, &raw[k], 4); out.push_back(i); }
      else if (type == "Int64") { int64_t i; std::memcpy(&i, &raw[k], 8); out.push_back(static_cast<double>(i)); }
      else { double d; std::memcpy(&d, &raw[k], 8); out.push_back(d); }
    }
    return out;
  };
  const bool lines = xml.find("<Lines>") != std::string::npos;
  v.conn = static_cast<long>(array(lines ? "<Lines>" : "<Polys>", "connectivity").size());
  v.offsets = static_cast<long>(array(lines ? "<Lines>" : "<Polys>", "offsets").size());
  v.xyz = array("<Points>", "Points");
  return v;
}

long count_lines(const std::string& path) {
  std::ifstream in(path);
  long n = 0;
  for (std::string s; std::getline(in, s);) ++n;
  return n;
}

struct Band {
  int w = 0, h = 0;
  double gt[6] = {0};
  std::vector<double> z;
  double nodata = 0;
  std::string wkt, description, unit;
  double at_model(double x, double y) const {  // pixel containing model (x, y)
    const int c = static_cast<int>(std::floor((x + kOrigin.x() - gt[0]) / gt[1]));
    const int r = static_cast<int>(std::floor((y + kOrigin.y() - gt[3]) / gt[5]));
    return z[static_cast<size_t>(r) * w + c];
  }
};

Band read_tif(const std::string& path) {
  GDALAllRegister();
  Band b;
  GDALDatasetH ds = GDALOpen(path.c_str(), GA_ReadOnly);
  REQUIRE(ds);
  b.w = GDALGetRasterXSize(ds);
  b.h = GDALGetRasterYSize(ds);
  GDALGetGeoTransform(ds, b.gt);
  b.wkt = GDALGetProjectionRef(ds);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  b.nodata = GDALGetRasterNoDataValue(band, nullptr);
  b.description = GDALGetDescription(band);
  b.unit = GDALGetRasterUnitType(band);
  b.z.resize(static_cast<size_t>(b.w) * b.h);
  REQUIRE(GDALRasterIO(band, GF_Read, 0, 0, b.w, b.h, b.z.data(), b.w, b.h, GDT_Float64, 0, 0) == CE_None);
  GDALClose(ds);
  return b;
}

}  // namespace

TEST_CASE("post: geometry helpers", "[post]") {
  const dda::Polyhedron p = box({0, 0, 1}, {2, 3, 4});
  CHECK(dda::vertical_thickness(p.vertices, p.faces, 1, 1, -10) == Approx(3));
  CHECK(dda::vertical_thickness(p.vertices, p.faces, 1, 1, 2.5) == Approx(1.5));
  CHECK(dda::vertical_thickness(p.vertices, p.faces, 1, 1, 5) == Approx(0));
  CHECK(dda::vertical_thickness(p.vertices, p.faces, 3, 1, -10) == Approx(0));
  // a line through a vertex / an edge is counted once
  CHECK(dda::vertical_thickness(p.vertices, p.faces, 0, 0, -10) == Approx(3));
  CHECK(dda::vertical_thickness(p.vertices, p.faces, 1, 0, -10) == Approx(3));
  CHECK(dda::footprint_edges(p.vertices, p.faces).size() == 4);

  // rebuilt vertices of a block rotated by 90 degrees about z and moved
  dda::Results r;
  dda::ResultsBlockInfo bi;
  bi.vertices = p.vertices;
  bi.faces = p.faces;
  bi.centroid = dda::mass_properties(p).centroid;
  r.blocks.push_back(bi);
  dda::ResultsFrame f;
  dda::ResultsBlockFrame bf;
  bf.centroid = bi.centroid + Vec3(10, 0, 0);
  bf.rotation = Vec3(0, 0, M_PI / 2);
  f.blocks.push_back(bf);
  const auto v = dda::frame_vertices(r, f, 0);
  const Vec3 d0 = p.vertices[1] - bi.centroid;  // (+1, -1.5, -1.5)
  CHECK((v[1] - (bf.centroid + Vec3(-d0.y(), d0.x(), d0.z()))).norm() < 1e-12);
}

TEST_CASE("post: library call on a translated box", "[post]") {
  TempDir dir;
  const std::string res = dir / "run.ddr", blk = dir / "site.blk", out = dir / "out";
  write_results(res);
  write_scene(blk);
  dda::PostOptions opt;
  opt.results = res;
  opt.outdir = out;
  opt.scene = blk;
  opt.png_max_size = 800;
  const dda::PostReport rep = dda::post_process(opt);
  INFO((rep.warnings.empty() ? std::string() : rep.warnings[0]));
  CHECK(rep.warnings.size() == 1);  // odd frames rebuilt from the start shapes

  SECTION("vtk") {
    for (int k = 0; k < kFrames; ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "/vtk/frame_%06d.vtp", k);
      const Vtp v = read_vtp(slurp(out + name));
      CHECK(v.points == 16);
      CHECK(v.polys == 12);
      CHECK(v.conn == 48);
      CHECK(v.offsets == 12);
      REQUIRE(v.xyz.size() == 48);
      // vertex 7 of block A (hi corner) at this frame, whether stored or rebuilt
      const Vec3 want = Vec3(6, 6, 1) + k / 10.0 * kT;
      CHECK(std::abs(v.xyz[21] - want.x()) < 1e-9);
      CHECK(std::abs(v.xyz[22] - want.y()) < 1e-9);
      CHECK(std::abs(v.xyz[23] - want.z()) < 1e-9);
    }
    const std::string pvd = slurp(out + "/vtk/blocks.pvd");
    long n = 0;
    for (size_t p = pvd.find("<DataSet"); p != std::string::npos; p = pvd.find("<DataSet", p + 1)) ++n;
    CHECK(n == kFrames);
    CHECK(pvd.find("timestep=\"0.5\"") != std::string::npos);
    const Vtp t = read_vtp(slurp(out + "/vtk/terrain.vtp"));
    CHECK(t.points == 21 * 21);
    CHECK(t.polys == 800);
    CHECK(t.conn == 2400);
    const Vtp tr = read_vtp(slurp(out + "/vtk/trajectories.vtp"));
    CHECK(tr.points == 2 * kFrames);
    CHECK(tr.lines == 2);
  }
  SECTION("csv") {
    CHECK(count_lines(out + "/csv/blocks.csv") == 1 + kFrames * 2);
    CHECK(count_lines(out + "/csv/energy.csv") == 1 + kFrames);
    CHECK(count_lines(out + "/csv/steps.csv") == 1 + 10);
    std::ifstream in(out + "/csv/blocks.csv");
    std::string header, first;
    std::getline(in, header);
    std::getline(in, first);
    CHECK(header == "time_s,frame,block,x_m,y_m,z_m,dx_m,dy_m,dz_m,displacement_m,horizontal_displacement_m,speed_m_s");
    CHECK(first == "0,0,A,500004,4000004,100.5,0,0,0,0,0,0");
  }
  SECTION("summary") {
    const json s = json::parse(slurp(out + "/summary.json"));
    CHECK(s["status"] == "complete");
    CHECK(s["number_of_blocks"] == 2);
    CHECK(s["steps"] == 10);
    CHECK(s["simulated_time"].get<double>() == Approx(1.0));
    CHECK(s["wall_seconds"].get<double>() == 2.5);
    const json& a = s["blocks"][0];
    CHECK(a["run_out"].get<double>() == Approx(kT.norm()).epsilon(1e-12));
    CHECK(a["max_speed"].get<double>() == Approx(kT.norm()));
    CHECK(a["max_speed_time"].get<double>() == Approx(0.1));
    CHECK(a["final_centroid"][0].get<double>() == Approx(500000 + 4 + 4.5).epsilon(1e-14));
    CHECK(a["final_centroid"][1].get<double>() == Approx(4000000 + 4 + 6.5).epsilon(1e-14));
    CHECK(a["vertical_drop"].get<double>() == Approx(0).margin(1e-12));
    CHECK(s["blocks"][1]["run_out"].get<double>() == 0);
    const json& o = s["overall"];
    CHECK(o["run_out"]["block"] == "A");
    CHECK(o["max_penetration"]["value"].get<double>() == Approx(1e-3));
    CHECK(o["max_penetration"]["step"] == 10);
    CHECK(o["energy_balance"]["drift_fraction_of_potential_drop"].get<double>() == Approx(0.01));
    CHECK(o["deposit_extent"]["xmin"].get<double>() == Approx(500000 + 6.5).epsilon(1e-14));
    CHECK(o["deposit_extent"]["xmax"].get<double>() == Approx(500000 + 13.5).epsilon(1e-14));
    CHECK(o["deposit_extent"]["ymax"].get<double>() == Approx(4000000 + 12.5).epsilon(1e-14));
    CHECK(o["deposit_raster"]["volume_above_terrain"].get<double>() == Approx(16 + 8));
  }
  SECTION("rasters") {
    // B is 2 m wide, 2 DEM cells: each DEM pixel is split into 2 x 2 for it to span 4 pixels
    const Band t = read_tif(out + "/raster/deposit_thickness.tif");
    CHECK(t.w == 42);
    CHECK(t.h == 42);
    CHECK(t.gt[0] == Approx(500000 - 0.5));
    CHECK(t.gt[1] == 0.5);
    CHECK(t.gt[3] == Approx(4000000 + 20.5));
    CHECK(t.gt[5] == -0.5);
    CHECK(t.wkt.find("UTM zone 33N") != std::string::npos);
    CHECK(t.unit == "m");
    CHECK(t.description.find("deposit thickness") != std::string::npos);
    CHECK(t.nodata == -9999);
    // block A ended on [6.5, 10.5] x [8.5, 12.5], 1 m thick; B on [11.5, 13.5] x [1.5, 3.5], 2 m
    CHECK(t.at_model(8, 10) == Approx(1));
    CHECK(t.at_model(6.6, 8.6) == Approx(1));
    CHECK(t.at_model(10.4, 12.4) == Approx(1));
    CHECK(t.at_model(6.4, 10) == 0);
    CHECK(t.at_model(12, 2) == Approx(2));
    CHECK(t.at_model(4, 4) == 0);  // where A started
    long covered = 0;
    double volume = 0;
    for (double z : t.z) {
      covered += z > 0;
      volume += z * 0.25;
    }
    CHECK(covered == 64 + 16);
    CHECK(volume == Approx(16 + 8).epsilon(1e-9));

    const Band v = read_tif(out + "/raster/peak_speed.tif");
    CHECK(v.unit == "m/s");
    CHECK(v.at_model(6.25, 7.25) == Approx(kT.norm()));
    CHECK(v.at_model(18, 18) == v.nodata);
    CHECK(v.at_model(12.6, 2.6) == 0);  // B stays
    // frames every step: the peak speed is the largest speed of the per-step record
    double vmax = 0;
    for (double z : v.z) vmax = std::max(vmax, z);
    CHECK(vmax == Approx(kT.norm()).epsilon(1e-12));

    const Band h = read_tif(out + "/raster/peak_thickness.tif");
    CHECK(h.at_model(6.25, 7.25) == Approx(1));
    CHECK(h.at_model(12, 2) == Approx(2));
    CHECK(h.at_model(18, 18) == 0);
    const Band p = read_tif(out + "/raster/peak_pressure.tif");
    CHECK(p.unit == "Pa");
    CHECK(p.at_model(6.25, 7.25) == Approx(0.5 * 2000 * kT.squaredNorm()));
    const Band e = read_tif(out + "/raster/peak_kinetic_energy.tif");
    CHECK(e.unit == "J/m2");
    CHECK(e.at_model(6.25, 7.25) == Approx(0.5 * 2000 * 1.0 * kT.squaredNorm()));  // 1 m thick
    const Band a = read_tif(out + "/raster/arrival_time.tif");
    CHECK(a.unit == "s");
    CHECK(a.at_model(3, 3) == 0);
    CHECK(a.at_model(10.25, 12.25) == Approx(1.0));  // A reaches its last corner in the last frame
    CHECK(a.at_model(18, 18) == a.nodata);
    const Band re = read_tif(out + "/raster/reach.tif");
    CHECK(re.at_model(3, 3) == 1);
    CHECK(re.at_model(8, 10) == 1);
    CHECK(re.at_model(18, 18) == 0);
  }
  SECTION("GeoPackage vectors: CRS, layers, features") {
    GDALAllRegister();
    GDALDatasetH ds = GDALOpenEx((out + "/vector/landslide.gpkg").c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr,
                                 nullptr, nullptr);
    REQUIRE(ds);
    auto layer = [&](const char* name) {
      OGRLayerH l = GDALDatasetGetLayerByName(ds, name);
      REQUIRE(l);
      OGRSpatialReferenceH srs = OGR_L_GetSpatialRef(l);
      REQUIRE(srs);
      CHECK(std::string(OSRGetAttrValue(srs, "PROJCS", 0)).find("UTM zone 33N") != std::string::npos);
      return l;
    };
    OGRLayerH traj = layer("trajectories");
    CHECK(OGR_L_GetFeatureCount(traj, TRUE) == 2);
    CHECK(OGR_GT_HasM(OGR_L_GetGeomType(traj)));
    CHECK(OGR_GT_HasZ(OGR_L_GetGeomType(traj)));
    OGRFeatureH f = OGR_L_GetNextFeature(traj);
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    CHECK(OGR_G_GetPointCount(g) == kFrames);
    CHECK(OGR_G_GetM(g, 10) == Approx(1.0));  // M = time
    CHECK(OGR_G_GetX(g, 10) == Approx(500000 + 4 + 4.5));
    CHECK(OGR_F_GetFieldAsDouble(f, OGR_F_GetFieldIndex(f, "max_speed_m_s")) == Approx(kT.norm()));
    OGR_F_Destroy(f);
    CHECK(OGR_L_GetFeatureCount(layer("trajectory_points"), TRUE) == 2 * kFrames);
    CHECK(OGR_L_GetFeatureCount(layer("start_footprints"), TRUE) == 2);
    OGRLayerH ff = layer("frame_footprints");  // every block at every frame (--every 1)
    CHECK(OGR_L_GetFeatureCount(ff, TRUE) == 2 * kFrames);
    OGR_L_SetAttributeFilter(ff, "block = 'A' AND frame = 10");
    f = OGR_L_GetNextFeature(ff);
    REQUIRE(f);
    CHECK(OGR_G_Area(OGR_F_GetGeometryRef(f)) == Approx(16));
    OGREnvelope env;
    OGR_G_GetEnvelope(OGR_F_GetGeometryRef(f), &env);
    CHECK(env.MinX == Approx(500000 + 2 + 4.5));  // A moved by kT
    CHECK(env.MinY == Approx(4000000 + 2 + 6.5));
    OGR_F_Destroy(f);
    OGRLayerH fin = layer("final_footprints");
    CHECK(OGR_L_GetFeatureCount(fin, TRUE) == 2);
    f = OGR_L_GetNextFeature(fin);
    CHECK(OGR_G_Area(OGR_F_GetGeometryRef(f)) == Approx(16));
    OGR_F_Destroy(f);
    OGRLayerH dep = layer("deposit_outline");
    CHECK(OGR_L_GetFeatureCount(dep, TRUE) == 1);
    f = OGR_L_GetNextFeature(dep);
    CHECK(OGR_F_GetFieldAsDouble(f, OGR_F_GetFieldIndex(f, "area_m2")) == Approx(16 + 4));
    OGR_F_Destroy(f);
    OGRLayerH run = layer("runout_line");
    CHECK(OGR_L_GetFeatureCount(run, TRUE) == 2);
    f = OGR_L_GetNextFeature(run);
    CHECK(std::string(OGR_F_GetFieldAsString(f, OGR_F_GetFieldIndex(f, "kind"))) == "centre_of_mass");
    CHECK(OGR_F_GetFieldAsDouble(f, OGR_F_GetFieldIndex(f, "H_over_L")) == Approx(0).margin(1e-12));  // flat
    OGR_F_Destroy(f);
    GDALClose(ds);
  }
  SECTION("QGIS project: a zip with the project XML; every layer's file exists") {
    // {} around the archive: GDAL tells zips by their extension and does not know .qgz
    const std::string qgs = "/vsizip/{" + out + "/landslide.qgz}/landslide.qgs";
    VSILFILE* f = VSIFOpenL(qgs.c_str(), "rb");
    REQUIRE(f);
    std::string xml;
    char buf[4096];
    for (size_t n; (n = VSIFReadL(buf, 1, sizeof buf, f)) > 0;) xml.append(buf, n);
    VSIFCloseL(f);
    CHECK(xml.find("<qgis ") != std::string::npos);
    CHECK(xml.find("UTM zone 33N") != std::string::npos);
    CHECK(xml.find("type=\"hillshade\"") != std::string::npos);
    CHECK(xml.find("singlebandpseudocolor") != std::string::npos);
    long layers = 0;
    const std::regex ds("<datasource>\\./([^<|]+)");
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), ds); it != std::sregex_iterator(); ++it, ++layers) {
      INFO((*it)[1]);
      CHECK(exists(out + "/" + (*it)[1].str()));
    }
    CHECK(layers == 5 + 7 + 1);
  }
  SECTION("summary.txt") {
    const std::string txt = slurp(out + "/summary.txt");
    INFO(txt);
    CHECK(txt.find("blocks: 2, volume 24.0 m3") != std::string::npos);
    CHECK(txt.find("max speed: 7.91 m/s") != std::string::npos);
    CHECK(txt.find("deposit: area 20 m2, max thickness 2.00 m") != std::string::npos);
    CHECK(txt.find("warnings: 1") != std::string::npos);
  }
}

TEST_CASE("post: peak speed of a spinning block from its rigid motion, not its centroid", "[post]") {
  TempDir dir;
  const std::string res = dir / "run.ddr", blk = dir / "site.blk", out = dir / "out";
  write_results(res, true, false, 1.0);
  write_scene(blk);
  dda::PostOptions opt;
  opt.results = res;
  opt.outdir = out;
  opt.scene = blk;
  opt.vtk = opt.png = false;
  dda::post_process(opt);
  const Band v = read_tif(out + "/raster/peak_speed.tif");
  // B (centre 12.5, 2.5) turns at 1 rad/s: speed = distance from the axis. The corner pixel
  // [13, 13.5] x [3, 3.5] holds B's vertex (13.5, 3.5), the fastest point of the block (sqrt 2 m
  // from the axis); the pixel [12.5, 13] x [2.5, 3] has no vertex and is sampled at 3 x 3 lines,
  // the farthest 5/12 m from the axis along x and y.
  CHECK(v.at_model(13.25, 3.25) == Approx(std::sqrt(2.0)).epsilon(1e-9));
  CHECK(v.at_model(12.6, 2.6) == Approx(std::hypot(5.0 / 12, 5.0 / 12)).epsilon(1e-9));
  CHECK(v.at_model(11.75, 1.75) == Approx(std::sqrt(2.0)).epsilon(1e-9));  // the opposite corner
}

/// Puts `line` into the results file just before its end line.
void insert_before_end(const std::string& path, const std::string& line) {
  std::vector<std::string> lines;
  {
    std::ifstream in(path);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  lines.insert(lines.end() - 1, line);
  std::ofstream out(path);
  for (const std::string& l : lines) out << l << "\n";
}

TEST_CASE("post: the results' per-step peaks line is preferred to the frames; --frame-peaks; a bad one is refused",
          "[post]") {
  TempDir dir;
  const std::string res = dir / "run.ddr", blk = dir / "site.blk";
  write_results(res);
  write_scene(blk);
  // the fixture's grid: 21 x 21 DEM pixels split 2 x 2 (B is 2 m wide); pixel 0 is the top-left
  const json peaks = {{"type", "peaks"}, {"split", 2}, {"cell_size", 0.5}, {"ncols", 42}, {"nrows", 42},
                      {"steps", 11}, {"line_samples", 3}, {"full_samples", 1},
                      {"pixels", {{0, 0.5, 12.5, 1000.0, 20.0, 0.3}, {43, 0.0, 1.0, 2.0, 0.0, 0.4}}}};
  insert_before_end(res, peaks.dump());
  const std::string post = bin("dda-post") + " '" + res + "' --scene '" + blk + "' --no-vtk --no-png -o ";
  const Run r = run(post + "'" + dir / "o" + "'", dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const Band v = read_tif(dir / "o/raster/peak_speed.tif");
  CHECK(v.z[0] == 12.5);
  CHECK(v.z[43] == 1.0);
  CHECK(v.at_model(8, 10) == v.nodata);  // the frames' pixels are not used
  CHECK(read_tif(dir / "o/raster/arrival_time.tif").z[43] == 0.4);
  CHECK(read_tif(dir / "o/raster/reach.tif").z[43] == 1);
  CHECK(read_tif(dir / "o/raster/peak_thickness.tif").z[0] == 0.5);
  const json s = json::parse(slurp(dir / "o/summary.json"));
  CHECK(s["overall"]["deposit_raster"]["peaks_over"] == "every step (11 states, 1 samplings of all blocks, 3 block samplings)");
  CHECK(read_tif(dir / "o/raster/deposit_thickness.tif").at_model(8, 10) == Approx(1));  // the last frame's

  const Run f = run(post + "'" + dir / "of" + "' --frame-peaks", dir);
  REQUIRE(f.code == 0);
  CHECK(read_tif(dir / "of/raster/peak_speed.tif").at_model(8, 10) == Approx(kT.norm()));

  // on another grid than --cell-size gives: the frames, with a warning
  const Run c = run(post + "'" + dir / "oc" + "' --cell-size 0.25", dir);
  REQUIRE(c.code == 0);
  CHECK(c.err.find("per-step peaks are on 2 x 2 pixels per DEM cell, not 4") != std::string::npos);

  json bad = peaks;
  bad["pixels"][1][0] = 42 * 42;
  write_results(res);
  insert_before_end(res, bad.dump());
  const Run b = run(post + "'" + dir / "ob" + "'", dir);
  CHECK(b.code == 1);
  INFO(b.err);
  CHECK(b.err.find(":23: pixels[1][0]: 1764 out of range [0, 1763]") != std::string::npos);
}

TEST_CASE("post: dda-post binary", "[post]") {
  TempDir dir;
  const std::string res = dir / "run.ddr", blk = dir / "site.blk";
  write_results(res);
  write_scene(blk);
  SECTION("complete run, every 3rd frame, map coordinates") {
    const Run r = run(bin("dda-post") + " '" + res + "' -o '" + dir / "o" + "' --scene '" + blk + "' --every 3 --map-coords --no-png", dir);
    INFO(r.err);
    CHECK(r.code == 0);
    for (const char* f : {"vtk/blocks.pvd", "vtk/terrain.vtp", "csv/blocks.csv", "csv/energy.csv", "csv/steps.csv",
                          "summary.json", "raster/deposit_thickness.tif", "raster/peak_speed.tif",
                          "raster/peak_thickness.tif", "raster/peak_pressure.tif", "raster/peak_kinetic_energy.tif",
                          "raster/arrival_time.tif", "raster/reach.tif", "raster/terrain.tif",
                          "vector/landslide.gpkg", "summary.txt"})
      CHECK(exists(dir / "o/" + f));
    CHECK(exists(dir / "o/vtk/frame_000009.vtp"));
    CHECK(exists(dir / "o/vtk/frame_000010.vtp"));  // the last frame always
    CHECK_FALSE(exists(dir / "o/vtk/frame_000001.vtp"));
    CHECK(count_lines(dir / "o/csv/blocks.csv") == 1 + 5 * 2);  // frames 0 3 6 9 10
    const Vtp v = read_vtp(slurp(dir / "o/vtk/frame_000000.vtp"));
    REQUIRE(v.xyz.size() == 48);
    CHECK(v.xyz[0] == 500002);
    CHECK(v.xyz[1] == 4000002);
  }
  SECTION("--cell-size: an exact subdivision of the DEM cell, or refused") {
    const Run r = run(bin("dda-post") + " '" + res + "' -o '" + dir / "o5" + "' --scene '" + blk +
                          "' --cell-size 0.25 --no-vtk --no-png", dir);
    INFO(r.err);
    CHECK(r.code == 0);
    const Band t = read_tif(dir / "o5/raster/deposit_thickness.tif");
    CHECK(t.w == 84);
    CHECK(t.gt[1] == 0.25);
    const Run bad = run(bin("dda-post") + " '" + res + "' -o '" + dir / "o6" + "' --scene '" + blk +
                            "' --cell-size 0.3", dir);
    CHECK(bad.code == 1);
    CHECK(bad.err.find("does not divide the DEM cell") != std::string::npos);
    CHECK_FALSE(exists(dir / "o6/summary.json"));
  }
  SECTION("no scene, no vtk") {
    const Run r = run(bin("dda-post") + " '" + res + "' -o '" + dir / "o2" + "' --no-vtk --no-png", dir);
    CHECK(r.code == 0);
    CHECK(exists(dir / "o2/summary.json"));
    CHECK_FALSE(exists(dir / "o2/png"));
    CHECK(exists(dir / "o2/vector/landslide.gpkg"));
    CHECK_FALSE(exists(dir / "o2/vtk"));
    CHECK_FALSE(exists(dir / "o2/raster"));
  }
  SECTION("interrupted run: warning, status interrupted") {
    const std::string cut = dir / "cut.ddr";
    write_results(cut, false);
    const Run r = run(bin("dda-post") + " '" + cut + "' -o '" + dir / "o3" + "' --no-png", dir);
    CHECK(r.code == 0);
    CHECK(r.err.find("warning: " + cut + ": no end line") != std::string::npos);
    const json s = json::parse(slurp(dir / "o3/summary.json"));
    CHECK(s["status"] == "interrupted");
    CHECK(s["wall_seconds"].is_null());
  }
  SECTION("corrupt results: exit 1, one line naming the file") {
    const std::string bad = dir / "bad.ddr";
    write_results(bad, true, true);
    const Run r = run(bin("dda-post") + " '" + bad + "' -o '" + dir / "o4" + "' --no-png", dir);
    CHECK(r.code == 1);
    CHECK(r.err.find("dda-post: error: " + bad + ":") == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  SECTION("usage error: exit 2") {
    const Run r = run(bin("dda-post") + " '" + res + "'", dir);
    CHECK(r.code == 2);
  }
}

TEST_CASE("post: pictures with matplotlib (needs /usr/bin/python3 with python3-matplotlib, -gdal, -pil)",
          "[post][slow]") {
  TempDir dir;
  const std::string res = dir / "run.ddr", blk = dir / "site.blk";
  write_results(res);
  write_scene(blk);
  const Run r = run(bin("dda-post") + " '" + res + "' -o '" + dir / "o" + "' --scene '" + blk +
                        "' --no-vtk --png-size 900 --site 'Test site'", dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.find("pictures failed") == std::string::npos);
  GDALAllRegister();
  for (const char* f : {"plan", "deposit_thickness", "peak_thickness", "peak_speed", "peak_pressure",
                        "peak_kinetic_energy", "arrival_time", "reach", "timeseries", "profile"}) {
    INFO(f);
    GDALDatasetH ds = GDALOpen((dir / "o/png/" + f + ".png").c_str(), GA_ReadOnly);
    REQUIRE(ds);
    CHECK(GDALGetRasterXSize(ds) >= 600);
    GDALClose(ds);
  }
  CHECK(exists(dir / "o/png/animation.gif"));
}

/// dda-post on the fixture (with the scene) into dir/o with extra options; REQUIREs success.
void post_fixture(const TempDir& dir, const std::string& options) {
  const std::string res = dir / "run.ddr", blk = dir / "site.blk";
  write_results(res);
  write_scene(blk);
  const Run r = run(bin("dda-post") + " '" + res + "' -o '" + dir / "o" + "' --scene '" + blk + "' " + options, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
}

/// Runs a Python script with /usr/bin/python3 (the Debian modules) and `args`; its stdout.
std::string python_stdout(const TempDir& dir, const std::string& code, const std::string& args) {
  {
    std::ofstream py(dir / "script.py");
    py << code;
  }
  const Run p = run("/usr/bin/python3 '" + dir / "script.py" + "' " + args + " > '" + dir / "stdout.txt" + "'", dir);
  INFO(p.err);
  REQUIRE(p.code == 0);
  return slurp(dir / "stdout.txt");
}

/// Runs a Python script with ParaView's pvpython (Debian python3-paraview; VTK's Python modules
/// come with it) in the folder `cwd`, under xvfb-run when `display` (rendering needs an X server);
/// its stdout.
std::string pvpython_stdout(const TempDir& dir, const std::string& cwd, const std::string& code,
                            const std::string& args, bool display) {
  {
    std::ofstream py(dir / "script.py");
    py << code;
  }
  const std::string x = display ? "xvfb-run -a -s '-screen 0 1280x1024x24 +extension GLX' " : "";
  const Run p = run("cd '" + cwd + "' && " + x + "pvpython '" + dir / "script.py" + "' " + args + " > '" +
                        dir / "stdout.txt" + "'",
                    dir);
  INFO(p.err);
  REQUIRE(p.code == 0);
  return slurp(dir / "stdout.txt");
}

TEST_CASE("post: VTK's own reader opens the frames, terrain and paths (needs pvpython, python3-paraview)",
          "[post][slow]") {
  TempDir dir;
  post_fixture(dir, "--no-png");
  const std::string out = pvpython_stdout(dir, dir / "o",
                                        "import sys\n"
                                        "from vtkmodules.vtkIOXML import vtkXMLPolyDataReader\n"
                                        "for name in sys.argv[1:]:\n"
                                        "    rd = vtkXMLPolyDataReader()\n"
                                        "    rd.SetFileName(name)\n"
                                        "    rd.Update()\n"
                                        "    o = rd.GetOutput()\n"
                                        "    print(o.GetNumberOfPoints(), o.GetNumberOfCells())\n",
                                        "'" + dir / "o/vtk/frame_000010.vtp" + "' '" + dir / "o/vtk/terrain.vtp" +
                                            "' '" + dir / "o/vtk/trajectories.vtp" + "'", false);
  CHECK(out == "16 12\n441 800\n22 2\n");
}

TEST_CASE("post: ParaView loads landslide.pvsm: blocks by speed, terrain by elevation, and renders it (needs "
          "pvpython, xvfb-run)", "[post][slow]") {
  TempDir dir;
  post_fixture(dir, "--no-png");
  // as the documentation opens it: from the vtk folder, the state naming the files relative to it
  const std::string png = std::string(DDA_BIN_DIR) + "/../post-pvsm-test.png";  // kept to be looked at
  std::remove(png.c_str());
  const std::string out = pvpython_stdout(
      dir, dir / "o/vtk",
      "import os, sys\n"
      "from paraview.simple import *\n"
      "LoadState(sys.argv[1])\n"
      "view = GetActiveView()\n"
      "for (name, _), s in sorted(GetSources().items()):\n"
      "    s.UpdatePipeline()\n"
      "    d = GetDisplayProperties(s, view)\n"
      "    f = s.FileName if isinstance(s.FileName, str) else s.FileName[0]\n"
      "    print(s.GetXMLName(), os.path.basename(f), s.GetDataInformation().GetNumberOfCells(),\n"
      "          d.ColorArrayName[0], d.ColorArrayName[1], d.Visibility)\n"
      "times = GetTimeKeeper().TimestepValues\n"
      "print('frames', len(times), times[-1])\n"
      "GetAnimationScene().AnimationTime = times[5]\n"
      "view.ViewSize = [800, 600]\n"
      "SaveScreenshot(sys.argv[2], view)\n",
      "landslide.pvsm '" + png + "'", true);
  CHECK(out ==
        "PVDReader blocks.pvd 12 CELLS speed 1\n"
        "XMLPolyDataReader terrain.vtp 800 POINTS elevation 1\n"
        "frames 11 1.0\n");
  // the picture: 800 x 600, not one colour (the terrain's colour ramp and the blocks over it)
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen(png.c_str(), GA_ReadOnly);
  REQUIRE(ds);
  CHECK(GDALGetRasterXSize(ds) == 800);
  CHECK(GDALGetRasterYSize(ds) == 600);
  std::vector<unsigned char> red(800 * 600);
  REQUIRE(GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Read, 0, 0, 800, 600, red.data(), 800, 600, GDT_Byte, 0, 0) ==
          CE_None);
  GDALClose(ds);
  std::sort(red.begin(), red.end());
  CHECK(std::unique(red.begin(), red.end()) - red.begin() > 20);
}

TEST_CASE("post: QGIS opens the project and every layer is valid (needs python3-qgis)", "[post][slow]") {
  TempDir dir;
  post_fixture(dir, "--no-png --no-vtk");
  bool ok = false;
  const std::string out = dda_test::qgis_project_report(dir / "o/landslide.qgz", dir.path, ok);
  INFO(out);
  REQUIRE(ok);
  // 13 layers (the GeoPackage's 5, 7 rasters and the hillshade), all valid, and the project's CRS
  CHECK(std::count(out.begin(), out.end(), '\n') == 14);
  CHECK(out.find("|False|") == std::string::npos);
  CHECK(out.find("crs|True\n") != std::string::npos);
}

/// Band 1 of a GeoTIFF, NODATA as NaN.
std::vector<double> tif_values(const std::string& path) {
  const Band b = read_tif(path);
  std::vector<double> z = b.z;
  for (double& v : z)
    if (v == b.nodata) v = std::nan("");
  return z;
}

/// The largest step `max_speed` of a results file.
double largest_step_speed(const std::string& path) {
  std::ifstream in(path);
  double v = -1;
  for (std::string l; std::getline(in, l);)
    if (l.find("\"type\":\"step\"") != std::string::npos) v = std::max(v, json::parse(l)["max_speed"].get<double>());
  return v;
}

double largest(const std::vector<double>& z) {
  double m = 0;
  for (double v : z) m = std::max(m, std::isnan(v) ? 0 : v);
  return m;
}

TEST_CASE("post: dda-run's per-step peaks on paper-simple (a frame every 20 steps) equal those of a frame every step",
          "[post][slow]") {
  // paper-simple up to 1.8 s, before the cube reaches the edge of the terrain (it leaves at 2.03 s)
  const std::string out = std::string(DDA_BIN_DIR) + "/../validation/paper-simple-peaks";
  const std::string bin = DDA_BIN_DIR;
  std::system(("rm -rf '" + out + "'").c_str());
  const std::string make = "make -s -C " + std::string(DDA_SOURCE_DIR) +
                           " -f Makefile.pipeline SITE=samples/paper-simple BIN=" + bin + " OUT=" + out +
                           " " + out + "/site.blk > /dev/null 2>&1";
  REQUIRE(std::system(make.c_str()) == 0);
  const std::string ctl = std::string(DDA_SOURCE_DIR) + "/samples/paper-simple/run.ctl";
  const std::string runs =
      "cd " + out + " && sed 's/^steps .*/steps 3600/' " + ctl + " > few.ctl && " +
      "sed 's/^output_interval .*/output_interval 1/' few.ctl > every.ctl && " + bin +
      "/dda-run site.blk few.ctl -o few.ddr -q 2>/dev/null && " + bin +
      "/dda-run site.blk every.ctl -o every.ddr -q 2>/dev/null && " + bin +
      "/dda-post few.ddr -o few --scene site.blk --no-png --no-vtk -q 2>/dev/null && " + bin +
      "/dda-post few.ddr -o few-frames --frame-peaks --scene site.blk --no-png --no-vtk -q 2>/dev/null && " + bin +
      "/dda-post every.ddr -o every --frame-peaks --scene site.blk --no-png --no-vtk -q 2>/dev/null";
  REQUIRE(std::system(runs.c_str()) == 0);
  CHECK(json::parse(slurp(out + "/few/summary.json"))["overall"]["deposit_raster"]["peaks_over"].get<std::string>().find(
            "every step (3601 states") == 0);
  CHECK(json::parse(slurp(out + "/every/summary.json"))["overall"]["deposit_raster"]["peaks_over"] ==
        "the written frames (3601)");
  auto tif = [&](const std::string& run, const char* name) { return tif_values(out + "/" + run + "/raster/" + name + ".tif"); };
  // The largest speed of any block point is at a vertex, and every step's vertices are in the
  // peaks: the peak speed map's largest value is the per-step record's, to the last bits (the
  // same formula on the same numbers; 1e-12 for the file's shortest round-trip printing).
  const double record = largest_step_speed(out + "/few.ddr");
  CHECK(record > 4);
  CHECK(largest(tif("few", "peak_speed")) == Approx(record).epsilon(1e-12));
  CHECK(largest(tif("every", "peak_speed")) == Approx(record).epsilon(1e-12));
  CHECK(largest_step_speed(out + "/every.ddr") == record);  // output_interval changes no physics
  // Against a frame every step (docs/post-outputs.md): the largest speed and pressure equal; the
  // largest kinetic energy per area and thickness within 1 %; per pixel speed and pressure within
  // 5 % and 8 % of their largest value, energy 12 %, thickness 2 % (the lines are sampled again
  // when a vertex has moved 1/6 pixel or a block's speed changed by 2 %); the same reach; arrival
  // within 0.02 s. The frames alone (every 20 steps) miss more: they are never above.
  const struct {
    const char* name;
    double largest, pixel;
  } tol[] = {{"peak_speed", 1e-9, 0.05}, {"peak_pressure", 1e-9, 0.08}, {"peak_kinetic_energy", 0.01, 0.12},
             {"peak_thickness", 0.01, 0.02}};
  for (const auto& t : tol) {
    INFO(t.name);
    const std::vector<double> a = tif("few", t.name), b = tif("every", t.name), c = tif("few-frames", t.name);
    REQUIRE(a.size() == b.size());
    const double mb = largest(b);
    CHECK(largest(a) == Approx(mb).epsilon(t.largest));
    CHECK(largest(c) <= mb * (1 + 1e-12));
    for (size_t i = 0; i < a.size(); ++i)
      if (!std::isnan(a[i]) && !std::isnan(b[i])) CHECK(std::abs(a[i] - b[i]) <= t.pixel * mb);
  }
  CHECK(tif("few", "reach") == tif("every", "reach"));
  const std::vector<double> ta = tif("few", "arrival_time"), tb = tif("every", "arrival_time");
  REQUIRE(ta.size() == tb.size());
  for (size_t i = 0; i < ta.size(); ++i) {
    CHECK(std::isnan(ta[i]) == std::isnan(tb[i]));
    if (!std::isnan(ta[i]) && !std::isnan(tb[i])) CHECK(std::abs(ta[i] - tb[i]) <= 0.02);
  }
}
