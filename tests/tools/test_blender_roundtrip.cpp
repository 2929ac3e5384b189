// asc2obj's OBJ through a 3D tool and back into obj2blk's default reader (issue 12 section 2):
// Blender's default import + export (Y-up axis conversion in float32 with its 4.4e-8 term), the
// georeference found again from the object name Blender keeps, map coordinates that float32 cannot
// hold, a moved top vertex named by its index in the edited file. The last test runs real Blender.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/grid_sidecar.h"
#include "terrain/obj_blocks.h"
#include "io/obj_terrain_writer.h"
#include "../tool_test_util.h"
#include "util/error.h"

using namespace dda;
namespace fs = std::filesystem;

namespace {

/// A 60 x 40 cell terrain of 10 m cells centred on the model origin (asc2obj's "centre" origin),
/// elevations on asc2obj's 0.1 mm lattice.
Terrain local_terrain(double x0 = -300, double y0 = -200, double z_offset = 0) {
  Terrain t;
  t.grid.ncols = 60;
  t.grid.nrows = 40;
  t.grid.cell_size = 10;
  t.grid.x0 = x0;
  t.grid.y0 = y0;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (int c = 0; c <= t.grid.ncols; ++c)
    for (int r = 0; r <= t.grid.nrows; ++r)
      t.z[static_cast<size_t>(t.grid.vertex_id(c, r))] =
          z_offset + std::round(1e4 * (20 * std::sin(0.11 * c) * std::cos(0.07 * r) + 0.4 * c + 0.1234 * r)) / 1e4;
  t.base_z = z_offset - 36.1;
  return t;
}

/// What asc2obj writes: the OBJ (object "terrain@<sidecar name>") and the sidecar beside it.
void write_asc2obj_pair(const Terrain& terrain, const GeoReference& geo, const fs::path& obj) {
  Terrain t = terrain;
  const fs::path sidecar = grid_sidecar_path(obj.string());
  t.name = "terrain@" + sidecar.filename().string();
  {
    std::ofstream out(obj, std::ios::binary);
    write_obt_obj(t, geo, out, "test");
  }
  GridSidecar s;
  s.grid = t.grid;
  s.base_z = t.base_z;
  s.geo = geo;
  write_grid_sidecar(s, sidecar.string());
}

/// Blender 3.4's default OBJ import + export, reproduced: vertices parsed to float; the importer's
/// axis conversion (forward -Z, up Y) becomes the object's Euler rotation of 90 degrees about x,
/// whose matrix holds cos(pi/2) in float = -4.371139e-8; the exporter multiplies by that matrix
/// and its own exact axis conversion in float (net: y' = y + c z, z' = z - c y) and prints "%f".
/// Comments are dropped; the object name is kept. `edit` changes a vertex (1-based) in Blender.
std::string blender_roundtrip(const std::string& obj_text, int edit_vertex = 0, double dz = 0, double dx = 0) {
  const float c = std::cos(static_cast<float>(M_PI / 2));  // -4.371139e-8
  std::istringstream in(obj_text);
  std::string line, out = "# Blender 3.4.1\n# www.blender.org\nmtllib edited.mtl\n";
  int v = 0;
  while (std::getline(in, line)) {
    if (line.rfind("o ", 0) == 0 || line.rfind("f ", 0) == 0) {
      out += line + "\n";
    } else if (line.rfind("v ", 0) == 0) {
      ++v;
      double x = 0, y = 0, z = 0;
      std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z);
      float xf = static_cast<float>(x), yf = static_cast<float>(y), zf = static_cast<float>(z);
      if (v == edit_vertex) {  // the user's edit, in Blender's own (float) coordinates
        zf = static_cast<float>(zf + dz);
        xf = static_cast<float>(xf + dx);
      }
      const float yo = yf + c * zf;
      const float zo = -c * yf + zf;
      char buf[128];
      std::snprintf(buf, sizeof buf, "v %f %f %f\n", static_cast<double>(xf), static_cast<double>(yo),
                    static_cast<double>(zo));
      out += buf;
    }
  }
  return out;
}

std::string read(const fs::path& p) { return dda_test::file_content(p); }
void write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

Scene convert(const fs::path& obj, bool no_georef = false, std::vector<std::string>* notes = nullptr) {
  ObjToBlkOptions o;
  o.terrain_path = obj.string();
  o.no_georef = no_georef;
  return obj_to_scene(o, notes);
}

std::string error_of(const fs::path& obj, bool no_georef = false) {
  try {
    convert(obj, no_georef);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("blender: the reproduced transform moves z by up to 1.3e-5 m, as the issue saw", "[obj2blk][blender]") {
  const fs::path d = dda_test::scratch_dir("blender_emul");
  const Terrain t = local_terrain(-300, -300);  // y from -300 to 100
  write_asc2obj_pair(t, GeoReference{}, d / "terrain.obj");
  std::istringstream a(read(d / "terrain.obj")), b(blender_roundtrip(read(d / "terrain.obj")));
  std::vector<double> za, zb;
  for (std::string l; std::getline(a, l);)
    if (l.rfind("v ", 0) == 0) za.push_back(std::stod(l.substr(l.find_last_of(' '))));
  for (std::string l; std::getline(b, l);)
    if (l.rfind("v ", 0) == 0) zb.push_back(std::stod(l.substr(l.find_last_of(' '))));
  REQUIRE(za.size() == zb.size());
  double worst = 0;
  for (size_t i = 0; i < za.size(); ++i) worst = std::max(worst, std::abs(za[i] - zb[i]));
  CHECK(worst > 1.2e-5);  // 4.37e-8 x 300 m, plus float rounding
  CHECK(worst < 2e-5);
  // The base corner (-300, -300, -36.1): real Blender 3.4.1 writes -36.100010 for it (checked).
  CHECK(zb[zb.size() - 4] == -36.10001);
}

TEST_CASE("blender: a default import + export is accepted by the default reader: grid, base, top come back",
          "[obj2blk][blender]") {
  const fs::path d = dda_test::scratch_dir("blender_rt");
  const Terrain t = local_terrain();
  GeoReference geo;
  geo.origin = Vec3(1756400, 5916300, 0);
  geo.crs_wkt = "PROJCS[\"NZGD2000 / New Zealand Transverse Mercator 2000\"]";
  write_asc2obj_pair(t, geo, d / "terrain.obj");
  // Saved under a new name: no header, no sidecar of its own; the object name is kept.
  write(d / "edited.obj", blender_roundtrip(read(d / "terrain.obj")));
  std::vector<std::string> notes;
  const Scene s = convert(d / "edited.obj", false, &notes);
  REQUIRE(s.terrain);
  CHECK(s.terrain->grid.x0 == t.grid.x0);
  CHECK(s.terrain->grid.y0 == t.grid.y0);
  CHECK(s.terrain->grid.cell_size == t.grid.cell_size);
  CHECK(s.terrain->grid.ncols == t.grid.ncols);
  CHECK(s.terrain->grid.nrows == t.grid.nrows);
  CHECK(s.terrain->base_z == t.base_z);
  CHECK(s.terrain->name == "terrain");
  double worst = 0;
  for (size_t i = 0; i < t.z.size(); ++i) worst = std::max(worst, std::abs(s.terrain->z[i] - t.z[i]));
  CHECK(worst <= 1e-3);  // the issue's bound; on the 0.1 mm lattice it is exact
  CHECK(worst == 0);
  // The georeference came back from the sidecar the object name points to, and that was said.
  CHECK(s.geo.origin == geo.origin);
  CHECK(s.geo.crs_wkt == geo.crs_wkt);
  REQUIRE(notes.size() == 1);
  CHECK(notes[0].find("terrain.obj.grid.json") != std::string::npos);

  // The same file without the sidecar the name points to (copied elsewhere): refused, naming the options.
  const fs::path other = dda_test::scratch_dir("blender_rt_elsewhere");
  fs::copy_file(d / "edited.obj", other / "edited.obj");
  const std::string err = error_of(other / "edited.obj");
  INFO(err);
  CHECK(err.find("--grid FILE") != std::string::npos);
  CHECK(err.find("--no-georef") != std::string::npos);
  CHECK(err.find("terrain.obj.grid.json") != std::string::npos);
  // --no-georef: model coordinates, said by the option, not silently.
  const Scene n = convert(other / "edited.obj", true);
  CHECK(n.geo.origin == Vec3::Zero());
  CHECK(n.terrain->grid.ncols == 60);
  // And the binary: exit 1 with the options named; exit 0 with --no-georef.
  auto r = dda_test::run_tool_binary("obj2blk", (other / "edited.obj").string() + " -o " + (other / "s.blk").string(), other);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("--no-georef") != std::string::npos);
  r = dda_test::run_tool_binary("obj2blk", (other / "edited.obj").string() + " --no-georef -o " + (other / "s.blk").string(), other);
  CHECK(r.exit_code == 0);
}

TEST_CASE("blender: an edit in z shows exactly and a top vertex moved in xy is named by its index in the edited file",
          "[obj2blk][blender]") {
  const fs::path d = dda_test::scratch_dir("blender_edit");
  const Terrain t = local_terrain();
  write_asc2obj_pair(t, GeoReference{}, d / "terrain.obj");
  const int node = t.grid.vertex_id(20, 13);  // OBJ vertex node + 1
  write(d / "raised.obj", blender_roundtrip(read(d / "terrain.obj"), node + 1, 2.5));
  const Scene s = convert(d / "raised.obj");
  for (size_t i = 0; i < t.z.size(); ++i) {
    if (static_cast<int>(i) == node)
      CHECK(s.terrain->z[i] == Approx(t.z[i] + 2.5).margin(1e-9));
    else
      CHECK(s.terrain->z[i] == t.z[i]);
  }
  // Moved 4 m in x (0.4 cells): refused with its file index, line and coordinates.
  write(d / "moved.obj", blender_roundtrip(read(d / "terrain.obj"), node + 1, 0, 4));
  const std::string e = error_of(d / "moved.obj");
  INFO(e);
  CHECK(e.find("vertex " + std::to_string(node + 1) + " (line " + std::to_string(node + 5) + ") at (-96 ") !=
        std::string::npos);
  CHECK(e.find("not on the 10 m grid") != std::string::npos);
  // Moved 7 m (nearer the next node): the face that no longer spans one cell names the vertex too.
  write(d / "moved7.obj", blender_roundtrip(read(d / "terrain.obj"), node + 1, 0, 7));
  const std::string e7 = error_of(d / "moved7.obj");
  INFO(e7);
  CHECK(e7.find("vertex " + std::to_string(node + 1) + " (line ") != std::string::npos);
}

TEST_CASE("blender: map coordinates re-saved in float32 are refused saying precision was lost",
          "[obj2blk][blender]") {
  const fs::path d = dda_test::scratch_dir("blender_map");
  // asc2obj --origin zero: model = map coordinates (NZTM2000 near Auckland).
  const Terrain t = local_terrain(1756100, 5916100, 100);
  write_asc2obj_pair(t, GeoReference{}, d / "terrain.obj");
  CHECK_NOTHROW(convert(d / "terrain.obj"));  // as asc2obj wrote it: fine
  write(d / "edited.obj", blender_roundtrip(read(d / "terrain.obj")));
  const std::string e = error_of(d / "edited.obj");
  INFO(e);
  CHECK(e.find("single precision") != std::string::npos);
  CHECK(e.find("local coordinates") != std::string::npos);
}

TEST_CASE("blender: real Blender's default OBJ import + export of asc2obj's output goes through obj2blk",
          "[slow][blender]") {
  // Needs Blender (scripts/install-deps.sh --with-tools); fails when it is missing.
  REQUIRE(std::system("blender --version > /dev/null 2>&1") == 0);
  const fs::path d = dda_test::scratch_dir("blender_real");
  const Terrain t = local_terrain();
  GeoReference geo;
  geo.origin = Vec3(1756400, 5916300, 0);
  write_asc2obj_pair(t, geo, d / "terrain.obj");
  const fs::path py = d / "roundtrip.py";
  write(py,
        "import bpy, sys\n"
        "a = sys.argv[sys.argv.index('--') + 1:]\n"
        "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
        "bpy.ops.wm.obj_import(filepath=a[0])\n"
        "bpy.ops.wm.obj_export(filepath=a[1])\n");
  const std::string cmd = "blender -b --factory-startup --python " + py.string() + " -- " + (d / "terrain.obj").string() +
                          " " + (d / "edited.obj").string() + " > " + (d / "blender.log").string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  REQUIRE(fs::exists(d / "edited.obj"));
  const std::string text = read(d / "edited.obj");
  REQUIRE(text.find("dda-grid") == std::string::npos);  // Blender dropped the comments
  const Scene s = convert(d / "edited.obj");
  REQUIRE(s.terrain);
  CHECK(s.terrain->grid.ncols == t.grid.ncols);
  CHECK(s.terrain->grid.x0 == t.grid.x0);
  CHECK(s.terrain->base_z == t.base_z);
  double worst = 0;
  for (size_t i = 0; i < t.z.size(); ++i) worst = std::max(worst, std::abs(s.terrain->z[i] - t.z[i]));
  CHECK(worst <= 1e-3);
  CHECK(s.geo.origin == geo.origin);
}
