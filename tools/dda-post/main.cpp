// dda-post: turns a dda-run results file into files to look at (docs/post-outputs.md).
#include <filesystem>
#include <iostream>

#include "post/post_process.h"
#include "util/atomic_file.h"
#include "util/tool_main.h"

int main(int argc, char** argv) {
  CLI::App app{"dda-post: post-process a dda-run results file into ParaView files (vtk/), CSV tables (csv/),\n"
               "summary.json and summary.txt, GeoPackage vectors (vector/), and with --scene peak-intensity\n"
               "GeoTIFF rasters (raster/); pictures (png/) with matplotlib.",
               "dda-post"};
  dda::PostOptions opt;
  bool no_vtk = false, no_png = false, quiet = false;
  app.add_option("results", opt.results, "results file written by dda-run (.ddr)")->required();
  app.add_option("-o,--output", opt.outdir, "output directory (created)")->required();
  app.add_option("--scene", opt.scene, "BLK of the run: terrain for the rasters, the picture and vtk/terrain.vtp");
  app.add_option("--every", opt.every, "VTK frames and blocks.csv rows: every Nth frame (the last always)")
      ->check(dda::positive_number())->capture_default_str();
  app.add_flag("--no-vtk", no_vtk, "do not write vtk/");
  app.add_flag("--no-png", no_png, "no pictures (png/)");
  app.add_option("--site", opt.site, "site name in the pictures' titles (default: the results file's folder)");
  app.add_flag("--map-coords", opt.map_coords, "VTK points in map coordinates (origin added; see the precision note)");
  app.add_option("--png-size", opt.png_max_size, "width of the map pictures (pixels)")
      ->check(dda::number_in_range(64, 20000))->capture_default_str();
  app.add_option("--cell-size", opt.cell_size,
                 "raster cell size (m), dividing the DEM cell exactly (default: the DEM cell, finer for blocks "
                 "smaller than 4 cells)")
      ->check(dda::positive_number());
  app.add_flag("-q,--quiet", quiet, "no summary line on stderr");
  return dda::run_tool(app, argc, argv, [&] {
    opt.vtk = !no_vtk;
    opt.png = !no_png;
    dda::refuse_overwrite(opt.outdir, {opt.results, opt.scene});
    // the plotting script is installed beside this executable
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    opt.plot_script = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "dda_plots.py";
    // A failure (a corrupt results file, a full disk) leaves no partial output folder behind.
    const bool existed = std::filesystem::exists(opt.outdir, ec);
    dda::PostReport rep;
    try {
      rep = dda::post_process(opt);
    } catch (...) {
      if (!existed) std::filesystem::remove_all(opt.outdir, ec);
      throw;
    }
    for (const std::string& w : rep.warnings) std::cerr << "dda-post: warning: " << w << "\n";
    if (!quiet) std::cerr << "dda-post: wrote " << rep.written.size() << " files into " << opt.outdir << "\n";
  });
}
