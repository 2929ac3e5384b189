// cutblocks: cuts landslide blocks out of the OBT of a BLK (source area, slip-surface depth).
#include <iostream>
#include <sstream>

#include "io/blk.h"
#include "io/option_values.h"
#include "io/vector_polygon.h"
#include "terrain/cut_blocks.h"
#include "util/tool_main.h"

int main(int argc, char** argv) {
  CLI::App app{"cutblocks: cut landslide blocks out of the terrain (OBT) of a BLK file.\n"
               "The source area's cells become columns of blocks down to a bowl-shaped slip surface;\n"
               "the terrain under them is lowered to that surface. Coordinates are map coordinates.",
               "cutblocks"};
  std::string in, out = "-", source_vector, material = "", material_values, velocity, angular_velocity;
  std::vector<double> rect;
  dda::CutBlocksOptions opt;
  bool quiet = false;
  app.add_option("input", in, "BLK with a terrain ('-' = stdin)")->required();
  app.add_option("-o,--output", out, "output BLK ('-' = stdout)");
  app.add_option("--source", rect, "source rectangle XMIN YMIN XMAX YMAX (map coordinates)")->expected(4);
  app.add_option("--source-vector", source_vector, "source polygon: an OGR vector file (first polygon)");
  app.add_option("--depth", opt.depth, "slip-surface depth at the centre of the source (m)")->required();
  app.add_option("--rim-fraction", opt.rim_fraction, "depth at the rim as a fraction of the centre depth")->capture_default_str();
  app.add_option("--layers", opt.layers, "blocks per column")->capture_default_str();
  app.add_option("--material", material, "material of the blocks (a name in the BLK; default: the first)");
  app.add_option("--material-values", material_values, "define --material as DENSITY,E,NU (kg/m3, Pa, -)");
  app.add_option("--name-prefix", opt.name_prefix, "prefix of the block names")->capture_default_str();
  app.add_flag("--on-top", opt.on_top,
               "place the blocks on the terrain (base = terrain surface, --depth = thickness) instead of digging them out");
  app.add_option("--velocity", velocity, "vx,vy,vz: initial velocity of the cut blocks (m/s; default at rest)");
  app.add_option("--angular-velocity", angular_velocity, "wx,wy,wz: initial angular velocity of the cut blocks (rad/s)");
  app.add_flag("-q,--quiet", quiet, "no summary on stderr");
  return dda::run_tool(app, argc, argv, [&] {
    if (rect.empty() == source_vector.empty())
      throw dda::InputError("give exactly one of --source or --source-vector");
    dda::Scene scene = dda::read_blk(in);
    const dda::Vec3 o = scene.geo.origin;
    if (!rect.empty()) {
      opt.xmin = rect[0] - o.x(); opt.ymin = rect[1] - o.y();
      opt.xmax = rect[2] - o.x(); opt.ymax = rect[3] - o.y();
    } else {
      for (dda::Vec3 p : dda::read_first_polygon(source_vector)) opt.polygon.push_back(p - dda::Vec3(o.x(), o.y(), 0));
    }
    opt.material = 0;
    if (!material.empty()) {
      int found = -1;
      for (size_t k = 0; k < scene.materials.size(); ++k) if (scene.materials[k].name == material) found = static_cast<int>(k);
      if (!material_values.empty()) {
        dda::Material m;
        m.name = material;
        char c1 = 0, c2 = 0;
        std::istringstream ss(material_values);
        if (!(ss >> m.density >> c1 >> m.youngs_modulus >> c2 >> m.poisson_ratio) || c1 != ',' || c2 != ',')
          throw dda::InputError("--material-values: expected DENSITY,E,NU, got '" + material_values + "'");
        if (found >= 0) scene.materials[static_cast<size_t>(found)] = m;
        else { scene.materials.push_back(m); found = static_cast<int>(scene.materials.size()) - 1; }
      }
      if (found < 0) throw dda::InputError("--material " + material + ": no such material in " + in + " (define it with --material-values)");
      opt.material = found;
    } else if (scene.materials.empty()) {
      throw dda::InputError(in + ": the BLK has no material; give --material NAME --material-values D,E,NU");
    }
    const size_t before = scene.blocks.size();
    const dda::CutBlocksReport rep = dda::cut_landslide_blocks(scene, opt);
    for (size_t k = before; k < scene.blocks.size(); ++k) {
      if (!velocity.empty()) scene.blocks[k].velocity = dda::parse_vec3_option(velocity, "--velocity");
      if (!angular_velocity.empty())
        scene.blocks[k].angular_velocity = dda::parse_vec3_option(angular_velocity, "--angular-velocity");
    }
    dda::write_blk_file(scene, out);
    if (!quiet)
      std::cerr << "cutblocks: " << rep.blocks << " blocks from " << rep.cells << " cells, volume " << rep.volume << " m3\n";
  });
}
