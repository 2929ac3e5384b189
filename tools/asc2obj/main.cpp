// asc2obj: DEM raster (any GDAL raster: ESRI ASCII grid, GeoTIFF, ...) -> the OBT as one closed block
// in Wavefront OBJ (model coordinates) + the grid sidecar <output>.grid.json (docs/obt-obj-format.md).
#include <iostream>
#include <memory>

#include "io/grid_sidecar.h"
#include "io/obj_terrain_writer.h"
#include "io/raster.h"
#include "terrain/obt_from_dem.h"
#include "util/atomic_file.h"
#include "util/tool_main.h"

int main(int argc, char** argv) {
  CLI::App app{
      "asc2obj: turn a DEM raster into the ordered blocky topography (OBT) as one closed block in\n"
      "Wavefront OBJ (paper section 4.2). Pixel centres become the top vertices; OBJ coordinates are\n"
      "model coordinates (map - origin, see '# dda-origin'). Also writes <output>.grid.json.",
      "asc2obj"};
  std::string input, output, output_opt, sidecar, origin = "auto";
  std::vector<double> crop;
  dda::RasterReadOptions ropt;
  double base_depth = -1;
  bool quiet = false, no_sidecar = false;
  app.add_option("input", input,
                 "DEM raster (any GDAL raster format; .asc is checked strictly); '-' = standard input (no .prj "
                 "beside it: give --s-srs)")
      ->required();
  app.add_option("output", output, "OBJ file to write, '-' = standard output (or -o)");
  app.add_option("-o,--output", output_opt, "the same as the positional OUTPUT (the style of the other tools)");
  app.callback([&] {
    if (!output.empty() && !output_opt.empty())
      throw CLI::ValidationError("OUTPUT", "given twice ('" + output + "' and -o '" + output_opt +
                                               "'): give it as the second positional or as -o, not both");
    if (output.empty()) output = output_opt;
    if (output.empty()) throw CLI::RequiredError("OUTPUT (positional or -o)");
  });
  app.add_option("--crop", crop, "keep the pixels whose centres lie in this closed box (map coordinates of the output CRS)")
      ->expected(4)
      ->allow_extra_args(false)  // exactly 4: the positionals after it stay positionals
      ->type_name("XMIN YMIN XMAX YMAX");
  app.add_option("--cell-size", ropt.cell_size, "resample to square cells of this size (m)")
      ->check(dda::positive_number());
  app.add_option("--resampling", ropt.resampling, "resampling for --cell-size/--t-srs (default bilinear)")
      ->check(CLI::IsMember({"near", "bilinear", "cubic"}));
  app.add_option("--t-srs", ropt.t_srs, "reproject to this metric CRS (EPSG:xxxx, WKT, PROJ string)");
  app.add_option("--s-srs", ropt.s_srs, "the input's CRS, when the file has none or a wrong one (EPSG:4326 for degrees)");
  app.add_flag("--fill-nodata", ropt.fill_nodata, "fill NODATA holes (GDALFillNodata) instead of refusing");
  app.add_option("--base-depth", base_depth, "flat base this far below the lowest point (m; default "
                                             "max(10% of relief, 1 cell))")
      ->check(dda::positive_number());
  app.add_option("--origin", origin, "model origin: auto (zero if map coordinates are already below 8 km, "
                                     "else centre), centre, zero")
      ->check(CLI::IsMember({"auto", "centre", "center", "zero"}));
  app.add_option("--sidecar", sidecar,
                 "grid sidecar path (default <output>.grid.json; none for '-': the OBJ's '# dda-' comments "
                 "carry the grid and georeference)");
  app.add_flag("--no-sidecar", no_sidecar, "do not write the grid sidecar");
  app.add_flag("-q,--quiet", quiet, "no notes on stderr");
  return dda::run_tool(app, argc, argv, [&] {
    if (sidecar.empty() && output != "-") sidecar = dda::grid_sidecar_path(output);
    if (no_sidecar) sidecar.clear();
    dda::refuse_overwrite(output, {input});
    dda::refuse_overwrite(sidecar, {input});
    if (!crop.empty()) ropt.crop = std::array<double, 4>{crop[0], crop[1], crop[2], crop[3]};
    std::vector<std::string> notes;
    auto print_notes = [&] {
      if (!quiet)
        for (const auto& n : notes) std::cerr << "asc2obj: note: " << n << "\n";
      notes.clear();
    };
    dda::Raster raster;
    try {
      raster = dda::read_raster(input, ropt, &notes);
    } catch (...) {
      print_notes();
      throw;
    }
    print_notes();
    dda::ObtFromDemOptions oopt;
    oopt.base_depth = base_depth;
    oopt.build_shape = false;  // write_obt_obj generates the same polyhedron on the fly
    oopt.origin = origin == "zero" ? dda::OriginMode::Zero
                  : origin == "auto" ? dda::OriginMode::Auto
                                     : dda::OriginMode::Centre;
    dda::ObtFromDem obt = dda::obt_from_raster(raster, oopt);
    raster = dda::Raster{};  // free the raster before writing
    std::unique_ptr<dda::AtomicOutput> side;
    if (!sidecar.empty()) {
      // The object's name points to the sidecar: 3D tools drop the OBJ's comments but keep
      // object names, so obj2blk finds the georeference after a re-save under another name.
      obt.terrain.name = "terrain@" + sidecar.substr(sidecar.find_last_of('/') + 1);
      dda::GridSidecar s;
      s.grid = obt.terrain.grid;
      s.base_z = obt.terrain.base_z;
      s.geo = obt.geo;
      side = std::make_unique<dda::AtomicOutput>(sidecar);
      side->stream() << dda::format_grid_sidecar(s);
    }
    dda::AtomicOutput out(output);
    dda::write_obt_obj(obt.terrain, obt.geo, out.stream(), input == "-" ? "<stdin>" : input);
    if (side) side->commit();
    out.commit();
    if (!quiet && output != "-")
      std::cerr << "asc2obj: " << output << ": OBT " << obt.terrain.grid.ncols << " x " << obt.terrain.grid.nrows
                << " cells of " << obt.terrain.grid.cell_size << " m, " << obt.terrain.grid.vertex_count() + 4
                << " vertices, " << obt.terrain.grid.triangle_count() + 5 << " faces\n";
  });
}
