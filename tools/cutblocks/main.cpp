// cutblocks: cuts landslide blocks out of the OBT of a BLK (source area, slip surface, joint sets).
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cut/joint_sets.h"
#include "io/blk.h"
#include "terrain/obj_blocks.h"  // parse_material_values
#include "io/option_values.h"
#include "io/vector_polygon.h"
#include "terrain/cut_blocks.h"
#include "util/atomic_file.h"
#include "util/tool_main.h"

namespace {
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cutblocks: cut landslide blocks out of the terrain (OBT) of a BLK file.\n"
               "The mass is what lies between the ground and a slip surface (a bowl of --depth, or a\n"
               "raster: --slip-raster) under the source area's cells; the terrain under it is lowered to\n"
               "that surface. By default every cell becomes a column of blocks; joint sets (--joint-set,\n"
               "--joint-file) cut the mass by planes instead (docs/cutblocks.md). Coordinates are map\n"
               "coordinates.",
               "cutblocks"};
  std::string in, out = "-", source_vector, material = "", material_values, velocity, angular_velocity;
  std::string joint_file, joint_origin, stats_path;
  std::vector<std::string> joint_sets;
  std::vector<double> rect;
  dda::CutBlocksOptions opt;
  bool quiet = false;
  app.add_option("input", in, "BLK with a terrain ('-' = stdin)")->required();
  app.add_option("-o,--output", out, "output BLK ('-' = stdout)");
  app.add_option("--source", rect, "source rectangle XMIN YMIN XMAX YMAX (map coordinates)")->expected(4);
  app.add_option("--source-vector", source_vector, "source polygon: an OGR vector file (first polygon)");
  auto* depth = app.add_option("--depth", opt.depth, "slip-surface depth at the centre of the source (m; the bowl)");
  app.add_option("--rim-fraction", opt.rim_fraction, "depth at the rim as a fraction of the centre depth")->capture_default_str();
  app.add_option("--slip-raster", opt.slip_raster,
                 "slip surface elevations: any GDAL raster, warped to the DEM's CRS (instead of --depth)");
  app.add_option("--slip-resampling", opt.slip_resampling, "near | bilinear | cubic")->capture_default_str();
  app.add_option("--joint-set", joint_sets,
                 "DIP,DIPDIR,SPACING[,OFFSET]: a joint set (degrees, degrees from grid north, m, m or 'random'); repeatable")
      ->take_all();
  app.add_option("--joint-file", joint_file, "joint sets, one per line (format: docs/cutblocks.md)");
  app.add_option("--joint-origin", joint_origin,
                 "X,Y,Z: map point the joint offsets are measured from (default: the ground at the source's centre)");
  app.add_option("--joint-seed", opt.joint_seed, "seed of the 'random' joint offsets")->capture_default_str();
  app.add_option("--columns", opt.column_cells,
                 "column grid every N cells (0 = none; default 1 without joint sets, none with them)");
  app.add_option("--min-volume", opt.min_volume, "merge blocks smaller than this (m3) into a neighbour")->capture_default_str();
  app.add_option("--layers", opt.layers, "blocks per column")->capture_default_str();
  app.add_option("--material", material, "material of the blocks (a name in the BLK; default: the first)");
  app.add_option("--material-values", material_values, "define --material as DENSITY,E,NU (kg/m3, Pa, -)");
  app.add_option("--name-prefix", opt.name_prefix, "prefix of the block names")->capture_default_str();
  std::vector<std::string> contact_pairs;
  app.add_option("--contact-pair", contact_pairs,
                 "A,B,key=value[,key=value...]: joint properties of the contacts between materials A and B "
                 "(keys friction_angle, cohesion, normal_stiffness, shear_stiffness; the rest from the BLK's "
                 "pair or default set); repeatable (docs/cutblocks.md)");
  app.add_flag("--on-top", opt.on_top,
               "place the blocks on the terrain (base = terrain surface, --depth = thickness) instead of digging them out");
  app.add_option("--velocity", velocity, "vx,vy,vz: initial velocity of the cut blocks (m/s; default at rest)");
  app.add_option("--angular-velocity", angular_velocity, "wx,wy,wz: initial angular velocity of the cut blocks (rad/s)");
  std::string check = "auto";
  app.add_option("--check", check,
                 "validity check of the cut blocks: full (find_defect), basic (all but the face-crossing test) or auto "
                 "(full up to 200,000 faces)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "basic", "full"}));
  app.add_option("--stats", stats_path, "also write the block statistics as JSON to this file");
  app.add_flag("-q,--quiet", quiet, "no summary on stderr");
  bool in_place = false;
  app.add_flag("--in-place", in_place, "write the result over the input BLK (without it, -o naming the input is refused)");
  app.callback([&] {
    if (in_place && in == "-")
      throw CLI::ValidationError("--in-place", "the input is standard input, which cannot be written over: give -o OUT");
  });
  return dda::run_tool(app, argc, argv, [&] {
    const auto t0 = std::chrono::steady_clock::now();
    if (!in_place) dda::refuse_overwrite(out, {in});
    else if (out != "-" && out != in) throw dda::InputError("--in-place writes the input; do not give -o as well");
    if (in_place) out = in;
    dda::refuse_overwrite(out, {joint_file, opt.slip_raster, source_vector});
    dda::refuse_overwrite(stats_path, {in, joint_file, opt.slip_raster, source_vector});
    opt.check = check == "full" ? dda::MassCutOptions::Check::Full
                : check == "basic" ? dda::MassCutOptions::Check::Basic : dda::MassCutOptions::Check::Auto;
    if (rect.empty() == source_vector.empty())
      throw dda::InputError("give exactly one of --source or --source-vector");
    if (opt.slip_raster.empty() && depth->count() == 0)
      throw dda::InputError("give the slip surface: --depth (a bowl) or --slip-raster");
    if (!opt.slip_raster.empty() && depth->count() > 0)
      throw dda::InputError("give one slip surface: --depth or --slip-raster, not both");
    // Joint sets from the command line and the file (parsed before the BLK is read).
    dda::CutRequest req;
    for (size_t k = 0; k < joint_sets.size(); ++k)
      opt.joint_sets.push_back(dda::parse_joint_set(joint_sets[k], "--joint-set"));
    if (!joint_file.empty()) {
      dda::JointSetList l = dda::read_joint_set_file(joint_file);
      opt.joint_sets.insert(opt.joint_sets.end(), l.sets.begin(), l.sets.end());
      req.joint_origin = l.origin;
    }
    if (!joint_origin.empty()) req.joint_origin = dda::parse_vec3_option(joint_origin, "--joint-origin");
    if (!velocity.empty()) req.velocity = dda::parse_vec3_option(velocity, "--velocity");
    if (!angular_velocity.empty()) req.angular_velocity = dda::parse_vec3_option(angular_velocity, "--angular-velocity");
    req.material = material;
    if (!material.empty() && !material_values.empty())
      req.material_values = dda::parse_material_values(material, material_values, "--material-values");
    req.options = opt;

    dda::Scene scene = dda::read_blk(in);
    const auto t_read = std::chrono::steady_clock::now();
    if (!rect.empty()) req.source_rectangle = std::array<double, 4>{rect[0], rect[1], rect[2], rect[3]};
    else req.source_polygon = dda::read_first_polygon(source_vector);
    std::vector<dda::ContactOverride> pairs;
    for (const std::string& s : contact_pairs) pairs.push_back(dda::parse_contact_pair_option(s, "--contact-pair"));
    const dda::CutBlocksReport rep = dda::cut_blocks(scene, req, in);
    for (const dda::ContactOverride& p : pairs) dda::apply_contact_pair(scene, p, "--contact-pair");
    const auto t_cut = std::chrono::steady_clock::now();
    // Statistics file first: if it cannot be written, no BLK appears either.
    std::unique_ptr<dda::AtomicOutput> stats;
    if (!stats_path.empty()) {
      stats = std::make_unique<dda::AtomicOutput>(stats_path);
      stats->stream() << "{\"blocks\": " << dda::block_stats_json(rep.stats) << ",\n \"cells\": " << rep.cells
                      << ", \"mass_volume\": " << fmt("%.17g", rep.mass_volume) << ", \"blocks_volume\": "
                      << fmt("%.17g", rep.volume) << ", \"slivers_merged\": " << rep.slivers_merged
                      << ", \"isolated_slivers\": " << rep.isolated_slivers << ", \"invalid_merged\": " << rep.invalid_merged
                      << ", \"planes_moved\": " << rep.planes_moved << ", \"pinched_blocks\": " << rep.pinched_blocks << ", \"joint_sets\": " << opt.joint_sets.size()
                      << ", \"joint_planes\": " << rep.joint_planes
                      << ", \"zero_thickness_vertices\": " << rep.zero_thickness_vertices << "}\n";
    }
    dda::write_blk_file(scene, out);
    if (stats) stats->commit();
    const auto t_write = std::chrono::steady_clock::now();
    if (!quiet) {
      auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
      for (const std::string& n : rep.notes) std::cerr << "cutblocks: note: " << n << "\n";
      std::cerr << "cutblocks: " << rep.blocks << " blocks from " << rep.cells << " cells, volume " << rep.volume << " m3";
      if (rep.mass_volume > 0)
        std::cerr << " (between the surfaces " << fmt("%.10g", rep.mass_volume) << " m3, relative difference "
                  << fmt("%.1e", std::abs(rep.volume - rep.mass_volume) / rep.mass_volume) << ")";
      std::cerr << "\n";
      if (rep.planes) {
        std::cerr << "  cut by " << opt.joint_sets.size() << " joint set" << (opt.joint_sets.size() == 1 ? "" : "s") << " ("
                  << rep.joint_planes << " planes across the source)";
        const int cc = opt.column_cells >= 0 ? opt.column_cells : (opt.joint_sets.empty() ? 1 : 0);
        if (cc > 0) std::cerr << " and a column grid of " << cc << " cell" << (cc == 1 ? "" : "s");
        std::cerr << "; " << rep.slivers_merged << " blocks below " << opt.min_volume << " m3 merged into a neighbour";
        if (rep.isolated_slivers) std::cerr << ", " << rep.isolated_slivers << " with no neighbour kept";
        std::cerr << "; checked with " << (rep.full_check ? "find_defect" : "find_defect_basic (no face-crossing test)");
        if (rep.pinched_blocks)
          std::cerr << " (" << rep.pinched_blocks << " blocks pinched to an edge of zero thickness: without the face-crossing test)";
        if (rep.invalid_merged)
          std::cerr << "; " << rep.invalid_merged << " blocks with sub-millimetre faces merged into a neighbour";
        if (rep.planes_moved)
          std::cerr << "; " << rep.planes_moved << " planes moved by up to " << fmt("%.2g", rep.largest_move)
                    << " m to clear the OBT's vertices";
        if (rep.zero_thickness_vertices)
          std::cerr << "; the slip surface reaches the ground at " << rep.zero_thickness_vertices << " vertices";
        std::cerr << "\n";
      }
      std::cerr << dda::format_block_stats(rep.stats) << "\n";
      std::cerr << "  time: read " << fmt("%.2f", secs(t0, t_read)) << " s, cut " << fmt("%.2f", secs(t_read, t_cut))
                << " s";
      if (rep.planes)
        std::cerr << " (split " << fmt("%.2f", rep.seconds_split) << " s, assemble " << fmt("%.2f", rep.seconds_assemble)
                  << " s, validate " << fmt("%.2f", rep.seconds_validate) << " s, statistics " << fmt("%.2f", rep.seconds_stats)
                  << " s)";
      std::cerr << ", write " << fmt("%.2f", secs(t_cut, t_write)) << " s\n";
    }
  });
}
