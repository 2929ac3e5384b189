// obstacles: fixed blocks (walls, dams, piers, tree trunks) from GIS lines and points, extruded
// onto the terrain of a BLK (docs/obstacles.md).
//   obstacles site.blk --vector barriers.gpkg --height 4 --width 0.6 -o site-with-barriers.blk
#include <iostream>

#include "io/blk.h"
#include "io/vector_polygon.h"
#include "terrain/obj_blocks.h"  // parse_material_values
#include "terrain/obstacles.h"
#include "util/atomic_file.h"
#include "util/tool_main.h"

int main(int argc, char** argv) {
  CLI::App app{"obstacles: fixed blocks from the lines and points of an OGR vector file, extruded onto the\n"
               "terrain of a BLK: each line segment a wall of --width, each point a pier (or trunk) of\n"
               "--width, from --depth below the lowest ground under it to --height above the highest.\n"
               "Coordinates are map coordinates; a file in another CRS than the DEM's is reprojected\n"
               "(docs/obstacles.md).",
               "obstacles"};
  std::string in, out = "-", vector, layer, material_values;
  dda::ObstacleRequest req;
  bool quiet = false;
  app.add_option("input", in, "BLK with a terrain ('-' = stdin)")->required();
  app.add_option("-o,--output", out, "output BLK ('-' = stdout)");
  app.add_option("--vector", vector, "OGR vector file (GeoPackage, Shapefile, GeoJSON...) of lines and points")->required();
  app.add_option("--layer", layer, "only this layer of the file (default: every layer)");
  app.add_option("--height", req.height, "m above the highest ground under each obstacle")->required();
  app.add_option("--width", req.width, "m: thickness of a wall, side (or diameter) of a pier")->required();
  app.add_option("--depth", req.depth, "m of footing below the lowest ground under each obstacle")->capture_default_str();
  app.add_option("--sides", req.sides, "sides of a pier's cross-section (4: square along the axes; 8, 12...: a round trunk)")
      ->capture_default_str();
  app.add_option("--material", req.material, "material of the obstacles (a name in the BLK; default: the first)");
  app.add_option("--material-values", material_values, "define --material as DENSITY,E,NU (kg/m3, Pa, -)");
  app.add_option("--name-prefix", req.name_prefix, "prefix of the obstacle names")->capture_default_str();
  std::vector<std::string> contact_pairs;
  app.add_option("--contact-pair", contact_pairs,
                 "A,B,key=value[,key=value...]: joint properties of the contacts between materials A and B "
                 "(as cutblocks'); repeatable");
  app.add_flag("-q,--quiet", quiet, "no summary on stderr");
  return dda::run_tool(app, argc, argv, [&] {
    dda::refuse_overwrite(out, {in, vector});
    if (!material_values.empty() && req.material.empty())
      throw dda::InputError("--material-values needs --material NAME");
    if (!material_values.empty())
      req.material_values = dda::parse_material_values(req.material, material_values, "--material-values");
    std::vector<dda::ContactOverride> pairs;
    for (const std::string& s : contact_pairs) pairs.push_back(dda::parse_contact_pair_option(s, "--contact-pair"));
    dda::Scene scene = dda::read_blk(in);
    dda::VectorFeatures f = dda::read_lines_and_points(vector, layer, scene.geo.crs_wkt);
    req.lines = std::move(f.lines);
    req.points = std::move(f.points);
    const dda::ObstacleReport rep = dda::add_obstacles(scene, req);
    for (const dda::ContactOverride& p : pairs) dda::apply_contact_pair(scene, p, "--contact-pair");
    dda::write_blk_file(scene, out);
    if (!quiet) {
      for (const std::string& n : f.notes) std::cerr << "obstacles: note: " << n << "\n";
      std::cerr << "obstacles: " << rep.walls << " wall segments and " << rep.piers << " piers added ("
                << scene.obstacles.size() << " obstacles in the scene)\n";
    }
  });
}
