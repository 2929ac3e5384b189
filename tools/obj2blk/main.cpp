// obj2blk: terrain OBJ (+ landslide blocks) -> BLK. See docs/obj2blk.md.
//   obj2blk terrain.obj [--blocks blocks.obj] -o site.blk [options]
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>
#include <vector>

#include "io/blk.h"
#include "terrain/obj_blocks.h"
#include "io/option_values.h"
#include "io/grid_sidecar.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/tool_main.h"

namespace {

// "BLOCK:x,y,z" or, with a force, "BLOCK:x,y,z:fx,fy,fz".
dda::PointSpec parse_point(const std::string& s, bool with_force, const std::string& what) {
  const std::string form = with_force ? "BLOCK:x,y,z:fx,fy,fz" : "BLOCK:x,y,z";
  const size_t a = s.find(':');
  if (a == std::string::npos || a == 0) throw dda::InputError(what + ": expected " + form + ", got '" + s + "'");
  dda::PointSpec p;
  p.block = s.substr(0, a);
  const size_t b = s.find(':', a + 1);
  if (with_force != (b != std::string::npos)) throw dda::InputError(what + ": expected " + form + ", got '" + s + "'");
  p.position = dda::parse_vec3_option(s.substr(a + 1, with_force ? b - a - 1 : std::string::npos), what);
  if (with_force) p.force = dda::parse_vec3_option(s.substr(b + 1), what);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "obj2blk: the terrain OBJ written by asc2obj (possibly edited and re-saved by Blender, MeshLab, "
      "3ds Max...) plus landslide blocks -> a BLK block file. The ordered grid is recovered from the "
      "geometry; every object other than the terrain is a landslide block. See docs/obj2blk.md.",
      "obj2blk"};
  dda::ObjToBlkOptions o;
  std::string output, reader = "auto";
  std::vector<std::string> materials, fixed, loads, measured;
  std::string default_material, velocity, angular_velocity;
  bool no_sidecar = false, no_merge = false, verbose = false;
  app.add_option("terrain", o.terrain_path, "terrain mesh (OBJ, or any format assimp reads; - = stdin)")->required();
  app.add_option("--blocks", o.blocks_path, "a second mesh file whose objects are landslide blocks (- = stdin)");
  app.add_option("-o,--output", output, "output BLK file (- = stdout); written whole or not at all")->required();
  app.add_option("--grid", o.grid_path, "grid sidecar JSON (default: the OBJ's dda- comments, else <terrain>.grid.json)");
  app.add_flag("--no-sidecar", no_sidecar, "do not look for <terrain>.grid.json beside the terrain file");
  app.add_flag("--no-georef", o.no_georef,
               "accept a terrain whose georeference is lost (object terrain@NAME, sidecar NAME missing): "
               "model coordinates, origin 0 0 0, no CRS");
  app.add_flag("--y-up", o.read.y_up, "the files are Y-up (Blender's default OBJ export): model (x, y, z) = (x, -z, y) of the file");
  app.add_option("--reader", reader, "auto (native OBJ parser for .obj, assimp otherwise), native or assimp")
      ->check(CLI::IsMember({"auto", "native", "assimp"}));
  app.add_option("--format", o.read.format_hint, "format (file extension) of a file read from stdin; default obj");
  app.add_option("--terrain-object", o.terrain_object, "name of the terrain object (default: the one named terrain*, or the only one)");
  app.add_option("--cell-size", o.recovery.cell_size, "cell size when the file has no grid descriptor (default: from the top edges)")
      ->check(dda::positive_number());
  app.add_option("--tolerance", o.recovery.tolerance, "how far a top vertex may be from its grid node, in cells (default 1e-3)")
      ->check(dda::number_in_range(1e-9, 0.49));
  app.add_flag("--resample", o.recovery.resample, "re-sample an edited top surface onto the grid by vertical ray casting");
  app.add_option("--material", materials, "NAME=density,E,nu: properties of the usemtl material NAME (kg/m^3, Pa, -); repeatable");
  app.add_option("--default-material", default_material, "density,E,nu for blocks without a --material (default 2500,5e9,0.3)");
  app.add_option("--terrain-material", o.terrain_material, "material name of the terrain when it has no usemtl (default terrain)");
  app.add_option("--friction-angle", o.contact.friction_angle_deg, "contact friction angle, degrees (default 15)");
  app.add_option("--cohesion", o.contact.cohesion, "contact cohesion, Pa (default 0)");
  app.add_option("--normal-stiffness", o.contact.normal_stiffness, "contact normal spring stiffness, N/m (default 2e10)");
  app.add_option("--shear-stiffness", o.contact.shear_stiffness, "contact shear spring stiffness, N/m (default 0 = same as normal)");
  std::vector<std::string> contact_pairs, obstacle_prefixes{"obstacle", "fixed"};
  app.add_option("--contact-pair", contact_pairs,
                 "A,B,key=value[,key=value...]: joint properties of the contacts between materials A and B "
                 "(keys friction_angle, cohesion, normal_stiffness, shear_stiffness; the rest from the options "
                 "above); repeatable");
  app.add_option("--obstacle-prefix", obstacle_prefixes,
                 "objects whose name starts with this (case-insensitive) are fixed obstacles, not landslide "
                 "blocks (default: obstacle and fixed; '' for none); repeatable")
      ->capture_default_str();
  app.add_option("--obstacle-material", o.obstacle_materials,
                 "objects of this material (usemtl) are fixed obstacles; repeatable");
  app.add_option("--fixed-point", fixed, "BLOCK:x,y,z (model coordinates); repeatable");
  app.add_option("--load-point", loads, "BLOCK:x,y,z:fx,fy,fz (model coordinates, N); repeatable");
  app.add_option("--measured-point", measured, "BLOCK:x,y,z (model coordinates); repeatable");
  app.add_option("--velocity", velocity, "vx,vy,vz: initial velocity of every landslide block (m/s; default at rest)");
  app.add_option("--angular-velocity", angular_velocity,
                 "wx,wy,wz: initial angular velocity of every landslide block about its centroid (rad/s)");
  app.add_flag("-v,--verbose", verbose, "say on stderr how the terrain was read (in one pass, or the general reader and why)");
  app.add_flag("--no-merge", no_merge, "keep the blocks' triangles (default: merge coplanar neighbours into polygons)");

  return dda::run_tool(app, argc, argv, [&] {
    dda::refuse_overwrite(output, {o.terrain_path, o.blocks_path, o.grid_path,
                                   no_sidecar || o.terrain_path == "-" ? std::string() : dda::grid_sidecar_path(o.terrain_path)});
    o.auto_sidecar = !no_sidecar;
    o.merge_coplanar = !no_merge;
    o.build_terrain_shape = false;  // write_blk needs grid, z and base_z only
    o.read.reader = reader == "native" ? dda::MeshReaderKind::Native
                    : reader == "assimp" ? dda::MeshReaderKind::Assimp : dda::MeshReaderKind::Auto;
    for (const std::string& m : materials) {
      const size_t eq = m.find('=');
      if (eq == std::string::npos || eq == 0)
        throw dda::InputError("--material: expected NAME=density,E,nu, got '" + m + "'");
      o.materials.push_back(dda::parse_material_values(m.substr(0, eq), m.substr(eq + 1), "--material " + m.substr(0, eq)));
    }
    if (!default_material.empty())
      o.default_material = dda::parse_material_values("default", default_material, "--default-material");
    o.obstacle_prefixes = obstacle_prefixes;
    for (const auto& s : contact_pairs) o.contact_pairs.push_back(dda::parse_contact_pair_option(s, "--contact-pair"));
    for (const auto& s : fixed) o.fixed_points.push_back(parse_point(s, false, "--fixed-point"));
    for (const auto& s : loads) o.load_points.push_back(parse_point(s, true, "--load-point"));
    for (const auto& s : measured) o.measured_points.push_back(parse_point(s, false, "--measured-point"));
    std::vector<std::string> notes;
    std::string terrain_read;
    dda::Scene scene = dda::obj_to_scene(o, &notes, &terrain_read);
    if (verbose) std::cerr << "obj2blk: terrain " << o.terrain_path << ": " << terrain_read << "\n";
    for (const std::string& n : notes) std::cerr << "obj2blk: note: " << n << "\n";
    for (dda::Block& b : scene.blocks) {
      if (!velocity.empty()) b.velocity = dda::parse_vec3_option(velocity, "--velocity");
      if (!angular_velocity.empty()) b.angular_velocity = dda::parse_vec3_option(angular_velocity, "--angular-velocity");
    }
    dda::write_blk_file(scene, output);
  });
}
