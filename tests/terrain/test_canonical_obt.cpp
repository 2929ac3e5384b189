// obj2blk's one-pass reader of asc2obj's OBT (io/mesh_reader.h read_canonical_obt): it accepts
// exactly asc2obj's layout, and obj_to_scene gives the same scene (the same BLK, byte for byte)
// through it as through the general mesh reader and grid recovery.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "io/blk.h"
#include "io/mesh_reader.h"
#include "io/obj_terrain_writer.h"
#include "terrain/obj_blocks.h"

using namespace dda;

namespace {

Terrain random_terrain(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  Terrain t;
  t.name = "terrain";
  t.grid.ncols = 13;
  t.grid.nrows = 7;
  t.grid.cell_size = 0.5;
  t.grid.x0 = -12.5;
  t.grid.y0 = 3;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (double& z : t.z) z = std::round((20 + 5 * U(rng)) * 1e4) / 1e4;
  t.base_z = 10;
  return t;
}

std::string obj_text(const Terrain& t) {
  GeoReference geo;
  geo.origin = Vec3(1750000, 5920000, 0);
  std::ostringstream s;
  write_obt_obj(t, geo, s, "test");
  return s.str();
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / ("dda_canonical_" + name)).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string blk_of(const std::string& path, bool fast) {
  ObjToBlkOptions o;
  o.terrain_path = path;
  o.auto_sidecar = false;
  o.build_terrain_shape = false;
  o.canonical_fast_path = fast;
  std::ostringstream s;
  write_blk(obj_to_scene(o), s);
  return s.str();
}

}  // namespace

TEST_CASE("canonical OBT: asc2obj's OBJ read in one pass gives the general reader's BLK byte for byte",
          "[terrain][obj2blk]") {
  const Terrain t = random_terrain(11);
  const std::string path = write_file("plain.obj", obj_text(t));
  const std::optional<CanonicalObt> c = read_canonical_obt(path);
  REQUIRE(c.has_value());  // not vacuous: the fast path takes asc2obj's file
  CHECK(c->z == t.z);
  CHECK(c->object_name == "terrain");
  const std::string fast = blk_of(path, true), general = blk_of(path, false);
  CHECK(fast == general);
  CHECK(fast.find("terrain terrain") != std::string::npos);
  std::filesystem::remove(path);
}

TEST_CASE("canonical OBT: anything but asc2obj's layout goes to the general reader, with its result",
          "[terrain][obj2blk]") {
  const Terrain t = random_terrain(12);
  const std::string text = obj_text(t);
  // A top vertex moved within the recovery's tolerance, the faces re-ordered, a block appended,
  // a vertex comment-free but with a colour, a float-written copy: each declined, and obj2blk's
  // answer is the general path's.
  std::string moved = text;
  {
    const std::string v = "\nv -12.5 3.5 ";
    const size_t at = moved.find(v);
    REQUIRE(at != std::string::npos);
    moved.replace(at, v.size(), "\nv -12.500001 3.5 ");
  }
  std::string swapped = text;
  {
    const size_t f1 = swapped.find("\nf ");
    const size_t f2 = swapped.find('\n', f1 + 1);
    const size_t f3 = swapped.find('\n', f2 + 1);
    const std::string a = swapped.substr(f1, f2 - f1), b = swapped.substr(f2, f3 - f2);
    swapped.replace(f1, f3 - f1, b + a);
  }
  const std::string with_block = text +
                                 "o block\nv 0 4 30\nv 1 4 30\nv 1 5 30\nv 0 5 30\nv 0 4 31\nv 1 4 31\nv 1 5 31\nv 0 5 31\n"
                                 "f -8 -5 -6 -7\nf -4 -3 -2 -1\nf -8 -7 -3 -4\nf -7 -6 -2 -3\nf -6 -5 -1 -2\nf -5 -8 -4 -1\n";
  std::string coloured = text;
  {
    const size_t at = coloured.find("\nv ");
    const size_t e = coloured.find('\n', at + 1);
    coloured.insert(e, " 0.5 0.5 0.5");
  }
  int k = 0;
  for (const std::string& variant : {moved, swapped, with_block, coloured}) {
    INFO("variant " << k);
    const std::string path = write_file("variant" + std::to_string(k++) + ".obj", variant);
    CHECK_FALSE(read_canonical_obt(path).has_value());
    std::string fast, general;
    try {
      fast = blk_of(path, true);
    } catch (const std::exception& e) {
      fast = std::string("error: ") + e.what();
    }
    try {
      general = blk_of(path, false);
    } catch (const std::exception& e) {
      general = std::string("error: ") + e.what();
    }
    CHECK(fast == general);
    std::filesystem::remove(path);
  }
  // And the fast path declines --y-up and the assimp reader.
  const std::string path = write_file("plain2.obj", text);
  MeshReadOptions y_up;
  y_up.y_up = true;
  CHECK_FALSE(read_canonical_obt(path, y_up).has_value());
  MeshReadOptions assimp;
  assimp.reader = MeshReaderKind::Assimp;
  CHECK_FALSE(read_canonical_obt(path, assimp).has_value());
  CHECK(read_canonical_obt(path).has_value());
  std::filesystem::remove(path);
}

TEST_CASE("canonical OBT: why it declines (obj2blk --verbose) names the line and what is not asc2obj's layout",
          "[terrain][obj2blk]") {
  const Terrain t = random_terrain(13);
  const std::string text = obj_text(t);
  auto reason = [&](const std::string& name, const std::string& variant) {
    const std::string path = write_file(name, variant);
    std::string why;
    const bool read = read_canonical_obt(path, {}, &why).has_value();
    std::filesystem::remove(path);
    return read ? std::string("accepted") : why;
  };
  std::string moved = text;
  const size_t at = moved.find("\nv -12.5 3.5 ");
  REQUIRE(at != std::string::npos);
  moved.replace(at, 13, "\nv -12.500001 3.5 ");
  CHECK_THAT(reason("why_moved.obj", moved), Catch::Matches("line [0-9]+: top vertex 2 is not on its grid node"));
  CHECK_THAT(reason("why_block.obj", text + "o block\nv 0 4 30\n"),
             Catch::Contains("a statement after the terrain's last face"));
  CHECK_THAT(reason("why_cut.obj", text.substr(0, text.rfind("\nf ") + 1)),
             Catch::Contains("the file ends before the terrain's last face"));
  CHECK_THAT(reason("why_nohead.obj", text.substr(text.find("\no ") + 1)), Catch::Contains("no dda-grid header"));
  CHECK(reason("why_plain.obj", text) == "accepted");

  // obj_to_scene says which path the terrain took (obj2blk -v prints it).
  ObjToBlkOptions o;
  o.auto_sidecar = false;
  o.build_terrain_shape = false;
  std::string how;
  o.terrain_path = write_file("how_plain.obj", text);
  obj_to_scene(o, nullptr, &how);
  CHECK(how == "read in one pass (asc2obj's layout)");
  std::filesystem::remove(o.terrain_path);
  o.terrain_path = write_file("how_moved.obj", moved);
  obj_to_scene(o, nullptr, &how);
  CHECK_THAT(how, Catch::StartsWith("read by the general OBJ reader and the grid recovery") &&
                      Catch::Contains("top vertex 2 is not on its grid node"));
  o.recovery.resample = true;
  obj_to_scene(o, nullptr, &how);
  CHECK_THAT(how, Catch::EndsWith("(--resample given)"));
  std::filesystem::remove(o.terrain_path);
}
