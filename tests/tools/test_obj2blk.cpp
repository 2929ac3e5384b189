// obj2blk: grid recovery from re-saved terrain OBJs, landslide blocks, bad inputs; library and binary.
#include <catch2/catch.hpp>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "geom/polyhedron.h"
#include "io/blk.h"
#include "io/mesh_reader.h"
#include "terrain/obj_blocks.h"
#include "terrain/grid_recovery.h"
#include "model/obt_block.h"
#include "util/error.h"

using namespace dda;
namespace fs = std::filesystem;

namespace {

struct TmpDir {  // removed when the test program exits
  fs::path path = fs::temp_directory_path() / ("dda_obj2blk_" + std::to_string(::getpid()));
  TmpDir() { fs::create_directories(path); }
  ~TmpDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

fs::path tmp_dir() {
  static const TmpDir d;
  return d.path;
}

std::string tmp(const std::string& name) { return (tmp_dir() / name).string(); }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A terrain whose elevations are exact in single precision (multiples of 1/256), so that a re-save
// through assimp (float) keeps them bit for bit.
Terrain make_terrain(int ncols, int nrows, double dl = 10, double x0 = 0, double y0 = 0, double base = 40) {
  Terrain t;
  t.grid.ncols = ncols;
  t.grid.nrows = nrows;
  t.grid.cell_size = dl;
  t.grid.x0 = x0;
  t.grid.y0 = y0;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (int c = 0; c <= ncols; ++c)
    for (int r = 0; r <= nrows; ++r)
      t.z[static_cast<size_t>(t.grid.vertex_id(c, r))] =
          100 + std::round(256 * (8 * std::sin(0.7 * c) * std::cos(0.45 * r) + 0.3 * c - 0.2 * r)) / 256;
  t.base_z = base;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  return t;
}

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// The asc2obj layout: header comments (optional), "o terrain", vertices, faces, 1-based.
std::string canonical_obj(const Terrain& t, bool comments = true) {
  std::string s;
  if (comments) {
    const ObtGrid& g = t.grid;
    s += "# dda-grid " + num(g.x0) + " " + num(g.y0) + " " + num(g.cell_size) + " " + std::to_string(g.ncols) + " " +
         std::to_string(g.nrows) + " 0 0 " + num(t.base_z) + "\n# dda-origin 1750000 5910000 0\n";
  }
  s += "o terrain\n";
  for (const Vec3& v : t.shape.vertices) s += "v " + num(v.x()) + " " + num(v.y()) + " " + num(v.z()) + "\n";
  for (const auto& f : t.shape.faces) {
    s += "f";
    for (int i : f) s += " " + std::to_string(i + 1);
    s += "\n";
  }
  return s;
}

std::string cube_obj(const std::string& name, Vec3 lo, double a, const std::string& mtl = "", bool invert = false,
                     int drop_face = -1) {
  // 8 corners, 12 outward triangles.
  std::string s = "o " + name + "\n";
  if (!mtl.empty()) s += "usemtl " + mtl + "\n";
  for (int k = 0; k < 8; ++k) {
    const Vec3 p = lo + a * Vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    s += "v " + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\n";
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  int face = 0;
  for (const auto& q : quads)
    for (int t = 0; t < 2; ++t, ++face) {
      if (face == drop_face) continue;
      int tri[3] = {q[0], q[1 + t], q[2 + t]};
      if (invert) std::swap(tri[1], tri[2]);
      s += "f -" + std::to_string(8 - tri[0]) + " -" + std::to_string(8 - tri[1]) + " -" + std::to_string(8 - tri[2]) + "\n";
    }
  return s;
}

/// Re-saves `in` with assimp's own OBJ exporter (as an external tool would).
void assimp_resave(const std::string& in, const std::string& out) {
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(in, 0);
  REQUIRE(s != nullptr);
  Assimp::Exporter exp;
  REQUIRE(exp.Export(s, "obj", out) == AI_SUCCESS);
}

/// A Y-up, re-indexed (shuffled), quad-faced variant with normals and UVs, without comments:
/// file (x, y, z) = model (x, z, -y). Some cells are triangles with the other diagonal.
std::string yup_shuffled_quads(const Terrain& t, unsigned seed) {
  const ObtGrid& g = t.grid;
  const int nv = static_cast<int>(t.shape.vertices.size());
  std::vector<int> perm(static_cast<size_t>(nv));  // perm[old] = new
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<Vec3> out(static_cast<size_t>(nv));
  for (int i = 0; i < nv; ++i) out[static_cast<size_t>(perm[static_cast<size_t>(i)])] = t.shape.vertices[static_cast<size_t>(i)];
  std::string s = "# Blender 3.6 OBJ File: ''\n# www.blender.org\nmtllib terrain.mtl\no terrain\n";
  for (const Vec3& v : out) s += "v " + num(v.x()) + " " + num(v.z()) + " " + num(-v.y()) + "\n";
  s += "vn 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\ns 0\nusemtl rock\n";
  auto F = [&](std::initializer_list<int> ids) {
    s += "f";
    for (int i : ids) s += " " + std::to_string(perm[static_cast<size_t>(i)] + 1) + "/" + std::to_string(1 + (i % 3)) + "/1";
    s += "\n";
  };
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      const int v00 = g.vertex_id(c, r), v10 = g.vertex_id(c + 1, r), v11 = g.vertex_id(c + 1, r + 1), v01 = g.vertex_id(c, r + 1);
      if ((c + r) % 3 == 0) {
        F({v10, v11, v01});  // the other diagonal
        F({v01, v00, v10});
      } else {
        F({v10, v11, v01, v00});  // a quad, starting at another corner
      }
    }
  // Walls and base, fan-triangulated from their first vertex.
  for (size_t f = static_cast<size_t>(g.triangle_count()); f < t.shape.faces.size(); ++f) {
    const auto& loop = t.shape.faces[f];
    for (size_t i = 1; i + 1 < loop.size(); ++i) F({loop[0], loop[i], loop[i + 1]});
  }
  return s;
}

void require_same_grid(const Terrain& got, const Terrain& want) {
  CHECK(got.grid.x0 == want.grid.x0);
  CHECK(got.grid.y0 == want.grid.y0);
  CHECK(got.grid.cell_size == want.grid.cell_size);
  CHECK(got.grid.ncols == want.grid.ncols);
  CHECK(got.grid.nrows == want.grid.nrows);
  CHECK(got.grid.first_top_vertex == 0);
  CHECK(got.grid.start_fid == 0);
  CHECK(got.base_z == want.base_z);
  REQUIRE(got.z.size() == want.z.size());
  size_t diff = 0;
  for (size_t i = 0; i < got.z.size(); ++i) diff += got.z[i] != want.z[i];
  CHECK(diff == 0);
  CHECK(got.shape.vertices.size() == want.shape.vertices.size());
  CHECK(got.shape.faces == want.shape.faces);
}

Scene convert(const std::string& terrain, const std::string& blocks = "", bool y_up = false,
              MeshReaderKind reader = MeshReaderKind::Auto) {
  ObjToBlkOptions o;
  o.terrain_path = terrain;
  o.blocks_path = blocks;
  o.read.y_up = y_up;
  o.read.reader = reader;
  return obj_to_scene(o);
}

std::string error_of(const std::string& terrain, const std::string& blocks = "", bool resample = false) {
  ObjToBlkOptions o;
  o.terrain_path = terrain;
  o.blocks_path = blocks;
  o.recovery.resample = resample;
  try {
    obj_to_scene(o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

int run_bin(const std::string& args, std::string* err = nullptr) {
  const std::string errf = tmp("stderr.txt");
  const int rc = std::system((std::string(DDA_BIN_DIR) + "/obj2blk " + args + " 2>" + errf).c_str());
  if (err) *err = read_text(errf);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("obj2blk: the asc2obj layout gives back its grid, elevations, origin", "[obj2blk]") {
  const Terrain t = make_terrain(7, 5, 2.5, 3, -4);
  const std::string f = tmp("canonical.obj");
  write_text(f, canonical_obj(t));
  for (auto reader : {MeshReaderKind::Native, MeshReaderKind::Assimp}) {
    const Scene s = convert(f, "", false, reader);
    REQUIRE(s.terrain);
    require_same_grid(*s.terrain, t);
    CHECK(s.geo.origin == Vec3(1750000, 5910000, 0));
    CHECK(s.blocks.empty());
  }
}

TEST_CASE("obj2blk: re-saved by assimp's OBJ exporter, the same grid and elevations come back", "[obj2blk]") {
  const Terrain t = make_terrain(9, 6, 10, 0, 0, 50);
  const std::string f = tmp("orig.obj"), r = tmp("resaved.obj");
  write_text(f, canonical_obj(t, false));
  assimp_resave(f, r);
  const std::string text = read_text(r);
  REQUIRE(text.find("dda-grid") == std::string::npos);
  for (auto reader : {MeshReaderKind::Native, MeshReaderKind::Assimp}) {
    const Scene s = convert(r, "", false, reader);
    REQUIRE(s.terrain);
    require_same_grid(*s.terrain, t);
  }
  // The binary, on the same file: a BLK that reads back to the same terrain.
  const std::string out = tmp("resaved.blk");
  std::string err;
  REQUIRE(run_bin(r + " -o " + out, &err) == 0);
  CHECK(err.empty());
  const Scene back = read_blk(out);
  REQUIRE(back.terrain);
  CHECK(back.terrain->z == t.z);
  CHECK(back.terrain->grid.ncols == 9);
}

TEST_CASE("obj2blk: a Y-up, shuffled, quad-faced variant with normals and UVs recovers the grid", "[obj2blk]") {
  const Terrain t = make_terrain(6, 8, 5, 10, 20, 30);
  const std::string f = tmp("yup.obj");
  write_text(f, yup_shuffled_quads(t, 7));
  const Scene s = convert(f, "", true);
  REQUIRE(s.terrain);
  require_same_grid(*s.terrain, t);
  REQUIRE(s.materials.size() == 1);
  CHECK(s.materials[0].name == "rock");
  // Without --y-up the same file is not a terrain: its "top" is a wall.
  CHECK_THROWS_AS(convert(f, "", false), InputError);
  // Through assimp as well (de-indexed, single precision).
  const Scene a = convert(f, "", true, MeshReaderKind::Assimp);
  require_same_grid(*a.terrain, t);
  // And through the binary.
  const std::string out = tmp("yup.blk");
  REQUIRE(run_bin(f + " --y-up -o " + out) == 0);
  CHECK(read_blk(out).terrain->z == t.z);
}

TEST_CASE("obj2blk: a top vertex moved in xy is named; --resample re-samples onto the grid", "[obj2blk]") {
  const Terrain t = make_terrain(6, 6, 10, 0, 0, 40);
  std::string text = canonical_obj(t);
  // Move vertex (col 3, row 2) = OBJ vertex 3 * 7 + 2 + 1 = 24 by 3 m in x.
  const int vnum = t.grid.vertex_id(3, 2) + 1;
  const Vec3 p = t.shape.vertices[static_cast<size_t>(vnum - 1)];
  const std::string old_line = "v " + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\n";
  const std::string new_line = "v " + num(p.x() + 3) + " " + num(p.y()) + " " + num(p.z()) + "\n";
  const size_t at = text.find(old_line);
  REQUIRE(at != std::string::npos);
  text.replace(at, old_line.size(), new_line);
  const std::string f = tmp("moved.obj");
  write_text(f, text);
  const std::string e = error_of(f);
  INFO(e);
  CHECK(e.find(f + ": vertex " + std::to_string(vnum) + " (line " + std::to_string(vnum + 3) + ") at (33 20 ") == 0);
  CHECK(e.find("not on the 10 m grid") != std::string::npos);
  CHECK(e.find("--resample") != std::string::npos);
  const std::string out = tmp("moved.blk");
  std::string err;
  CHECK(run_bin(f + " -o " + out, &err) == 1);
  CHECK(err.find("vertex " + std::to_string(vnum)) != std::string::npos);
  CHECK(err.find('\n') == err.size() - 1);  // one line
  CHECK_FALSE(fs::exists(out));

  ObjToBlkOptions o;
  o.terrain_path = f;
  o.recovery.resample = true;
  const Scene s = obj_to_scene(o);
  REQUIRE(s.terrain);
  const Terrain& r = *s.terrain;
  CHECK(r.grid.ncols == 6);
  CHECK(r.grid.nrows == 6);
  CHECK(r.base_z == 40);
  // Far from the moved vertex nothing changes; at its old node the surface is re-sampled.
  for (int c = 0; c <= 6; ++c)
    for (int rr = 0; rr <= 6; ++rr) {
      const size_t i = static_cast<size_t>(t.grid.vertex_id(c, rr));
      if (std::abs(c - 3) > 1 || std::abs(rr - 2) > 1) CHECK(r.z[i] == t.z[i]);
    }
  const size_t moved = static_cast<size_t>(t.grid.vertex_id(3, 2));
  CHECK(r.z[moved] != t.z[moved]);
  CHECK(r.z[moved] <= std::max({t.z[moved], t.z[static_cast<size_t>(t.grid.vertex_id(2, 2))], t.z[static_cast<size_t>(t.grid.vertex_id(2, 3))]}) + 1e-9);
  REQUIRE(run_bin(f + " --resample -o " + out) == 0);
  CHECK(fs::exists(out));
}

TEST_CASE("obj2blk: landslide blocks with materials, merged faces and points", "[obj2blk]") {
  const Terrain t = make_terrain(4, 4, 10, 0, 0, 40);
  const std::string f = tmp("withblocks.obj"), b = tmp("blocks.obj");
  write_text(f, canonical_obj(t) + cube_obj("rock one", Vec3(12, 12, 150), 2, "granite"));
  write_text(b, cube_obj("b2", Vec3(20, 20, 150), 1) + cube_obj("b3", Vec3(25, 25, 150), 1, "granite"));
  ObjToBlkOptions o;
  o.terrain_path = f;
  o.blocks_path = b;
  o.materials.push_back(parse_material_values("granite", "2700,6e10,0.25", "--material granite"));
  o.fixed_points.push_back({"b2", Vec3(20.5, 20.5, 150.5), Vec3::Zero()});
  o.load_points.push_back({"rock_one", Vec3(13, 13, 151), Vec3(0, 0, -1000)});
  o.measured_points.push_back({"2", Vec3(25.5, 25.5, 150.5), Vec3::Zero()});
  o.contact.friction_angle_deg = 10;
  const Scene s = obj_to_scene(o);
  REQUIRE(s.blocks.size() == 3);
  CHECK(s.blocks[0].name == "rock_one");
  CHECK(s.blocks[1].name == "b2");
  CHECK(s.blocks[0].shape.faces.size() == 6);  // 12 triangles merged into 6 quads
  CHECK(s.blocks[0].shape.vertices.size() == 8);
  CHECK(mass_properties(s.blocks[0].shape).volume == Approx(8));
  CHECK(mass_properties(s.blocks[2].shape).volume == Approx(1));
  CHECK(s.materials[static_cast<size_t>(s.blocks[0].material)].name == "granite");
  CHECK(s.materials[static_cast<size_t>(s.blocks[0].material)].density == 2700);
  CHECK(s.materials[static_cast<size_t>(s.blocks[1].material)].name == "default");
  CHECK(s.materials[static_cast<size_t>(s.blocks[1].material)].density == 2500);
  CHECK(s.blocks[2].material == s.blocks[0].material);
  CHECK(s.contact.friction_angle_deg == 10);
  REQUIRE(s.fixed_points.size() == 1);
  CHECK(s.fixed_points[0].block == 1);
  CHECK(s.load_points[0].block == 0);
  CHECK(s.measured_points[0].block == 2);
  // Binary with the same options; the BLK reads back.
  const std::string out = tmp("withblocks.blk");
  std::string err;
  REQUIRE(run_bin(f + " --blocks " + b + " -o " + out +
                      " --material granite=2700,6e10,0.25 --friction-angle 10 --cohesion 1000"
                      " --normal-stiffness 1e9 --fixed-point b2:20.5,20.5,150.5"
                      " --load-point rock_one:13,13,151:0,0,-1000 --measured-point b3:25.5,25.5,150.5",
                  &err) == 0);
  CHECK(err.empty());
  const Scene back = read_blk(out);
  CHECK(back.blocks.size() == 3);
  CHECK(back.contact.cohesion == 1000);
  CHECK(back.load_points.size() == 1);
  // A point outside its block, an unknown block.
  o.fixed_points[0].position = Vec3(0, 0, 0);
  CHECK_THROWS_WITH(obj_to_scene(o), Catch::Contains("outside block 'b2'"));
  o.fixed_points[0].block = "nope";
  CHECK_THROWS_WITH(obj_to_scene(o), Catch::Contains("unknown block 'nope'"));
}

TEST_CASE("obj2blk: objects named obstacle* / fixed* or of --obstacle-material are obstacles, --contact-pair sets a pair",
          "[obj2blk][obstacles][pairs]") {
  const Terrain t = make_terrain(4, 4, 10, 0, 0, 40);
  const std::string f = tmp("obstacles.obj"), out = tmp("obstacles.blk");
  // usemtl holds until the next one: the objects without one come first.
  write_text(f, canonical_obj(t) + cube_obj("rock", Vec3(25, 5, 150), 1) + cube_obj("fixed.001", Vec3(20, 20, 150), 1) +
                    cube_obj("Obstacle wall", Vec3(12, 12, 150), 2, "concrete") +
                    cube_obj("tree", Vec3(5, 25, 150), 1, "wood"));
  std::string err;
  const int rc = run_bin(f + " -o " + out + " --obstacle-material wood --contact-pair default,terrain,friction_angle=32" +
                             " --contact-pair concrete,default,cohesion=1e4,normal_stiffness=5e9",
                         &err);
  INFO("stderr: " << err);
  REQUIRE(rc == 0);
  const Scene s = read_blk(out);
  REQUIRE(s.blocks.size() == 1);
  CHECK(s.blocks[0].name == "rock");
  REQUIRE(s.obstacles.size() == 3);
  CHECK(s.obstacles[0].name == "fixed.001");
  CHECK(s.obstacles[1].name == "Obstacle_wall");
  CHECK(s.obstacles[2].name == "tree");
  REQUIRE(s.contact_pairs.size() == 2);
  CHECK(s.materials[static_cast<size_t>(s.contact_pairs[0].material_a)].name == "default");
  CHECK(s.contact_pairs[0].properties.friction_angle_deg == 32);
  CHECK(s.contact_pairs[0].properties.normal_stiffness == 2e10);  // the rest from the default set
  CHECK(s.contact_pairs[1].properties.cohesion == 1e4);
  CHECK(s.contact_pairs[1].properties.normal_stiffness == 5e9);
  // No name rule: the fixed.001 cube moves.
  REQUIRE(run_bin(f + " -o " + out + " --obstacle-prefix ''", &err) == 0);
  CHECK(read_blk(out).obstacles.empty());
  // A pair of a material the scene does not have, a bad key: refused.
  CHECK(run_bin(f + " -o " + out + " --contact-pair granite,terrain,friction_angle=30", &err) == 1);
  CHECK(err.find("no material 'granite'") != std::string::npos);
  CHECK(run_bin(f + " -o " + out + " --contact-pair default,terrain,phi=30", &err) == 1);
  CHECK(err.find("unknown key 'phi'") != std::string::npos);
}

TEST_CASE("obj2blk: bad inputs give one clear error and no output file", "[obj2blk]") {
  const Terrain t = make_terrain(4, 3, 10, 0, 0, 40);
  struct Case {
    std::string name, terrain, blocks, expect;
  };
  std::string inverted = "o terrain\n";
  for (const Vec3& v : t.shape.vertices) inverted += "v " + num(v.x()) + " " + num(v.y()) + " " + num(v.z()) + "\n";
  for (const auto& fc : t.shape.faces) {
    inverted += "f";
    for (auto it = fc.rbegin(); it != fc.rend(); ++it) inverted += " " + std::to_string(*it + 1);
    inverted += "\n";
  }
  std::string open = canonical_obj(t);
  open.erase(open.rfind("f "));  // drop the base
  std::string hole = canonical_obj(t);
  {
    const size_t a = hole.find("\nf ") + 1;  // drop the first top triangle
    hole.erase(a, hole.find('\n', a) - a + 1);
  }
  // A non-manifold block: two cubes sharing one edge, in one object.
  std::string nonmanifold = cube_obj("twin", Vec3(5, 5, 150), 1);
  {
    std::string second = cube_obj("x", Vec3(6, 6, 150), 1);
    nonmanifold += second.substr(second.find('\n') + 1);
  }
  const std::vector<Case> cases = {
      {"empty", "# nothing here\n", "", "no faces"},
      {"degenerate", "o terrain\nv 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 3 2 1\n", "", "degenerate: all 2 faces have zero area"},
      {"open", open, "", "open mesh: the base"},
      {"hole", hole, "", "not covered by top faces"},
      {"inverted", inverted, "", "inverted"},
      {"garbage", "o terrain\nv 1 2 x\n", "", ":2: bad vertex"},
      {"badindex", "o terrain\nv 0 0 0\nf 1 2 3\n", "", ":3: face refers to vertex 2"},
      {"open_block", canonical_obj(t), cube_obj("lid", Vec3(5, 5, 150), 1, "", false, 3), "object lid: not a valid block: open"},
      {"inverted_block", canonical_obj(t), cube_obj("inv", Vec3(5, 5, 150), 1, "", true), "object inv: not a valid block"},
      {"nonmanifold_block", canonical_obj(t), nonmanifold, "object twin: not a valid block"},
      {"two_objects", cube_obj("a", Vec3(0, 0, 0), 1) + cube_obj("b", Vec3(3, 0, 0), 1), "", "cannot tell which object is the terrain"},
  };
  for (const Case& c : cases) {
    SECTION(c.name) {
      const std::string f = tmp(c.name + ".obj"), b = tmp(c.name + "_blocks.obj"), out = tmp(c.name + ".blk");
      write_text(f, c.terrain);
      if (!c.blocks.empty()) write_text(b, c.blocks);
      const std::string e = error_of(f, c.blocks.empty() ? "" : b);
      INFO(e);
      CHECK(e.find(c.expect) != std::string::npos);
      std::string err;
      CHECK(run_bin(f + (c.blocks.empty() ? "" : " --blocks " + b) + " -o " + out, &err) == 1);
      CHECK(err.rfind("obj2blk: error: ", 0) == 0);
      CHECK(std::count(err.begin(), err.end(), '\n') == 1);
      CHECK_FALSE(fs::exists(out));
    }
  }
}

TEST_CASE("obj2blk binary: help, version, usage errors, stdin and stdout", "[obj2blk]") {
  CHECK(run_bin("--help > " + tmp("help.txt")) == 0);
  CHECK(read_text(tmp("help.txt")).find("--resample") != std::string::npos);
  CHECK(run_bin("--version > " + tmp("version.txt")) == 0);
  CHECK(read_text(tmp("version.txt")).find("obj2blk") != std::string::npos);
  std::string err;
  CHECK(run_bin("", &err) == 2);
  CHECK(run_bin("x.obj -o y.blk --no-such-option", &err) == 2);
  CHECK(run_bin(tmp("missing.obj") + " -o " + tmp("missing.blk"), &err) == 1);
  CHECK(err.find("cannot open") != std::string::npos);
  CHECK_FALSE(fs::exists(tmp("missing.blk")));
  const Terrain t = make_terrain(3, 3);
  const std::string f = tmp("pipe.obj");
  write_text(f, canonical_obj(t));
  REQUIRE(run_bin("- -o - < " + f + " > " + tmp("pipe.blk")) == 0);
  CHECK(read_blk(tmp("pipe.blk")).terrain->z == t.z);
  CHECK(run_bin("--reader assimp --format obj - -o - < " + f + " > " + tmp("pipe2.blk")) == 0);
  CHECK(read_text(tmp("pipe2.blk")) == read_text(tmp("pipe.blk")));
}
