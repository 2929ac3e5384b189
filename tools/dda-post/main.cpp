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
  app.add_option("results", opt.results,
                 "results file written by dda-run (.ddr); '-' = standard input, read as it arrives "
                 "(dda-run ... -o - | dda-post - -o post/)")
      ->required();
  app.add_option("-o,--output", opt.outdir, "output directory (created)")->required();
  app.add_option("--scene", opt.scene, "BLK of the run: terrain for the rasters, the picture and vtk/terrain.vtp");
  app.add_option("--every", opt.every, "VTK frames and blocks.csv rows: every Nth frame (the last always)")
      ->check(dda::positive_number())->capture_default_str();
  app.add_flag("--no-vtk", no_vtk, "do not write vtk/");
  app.add_flag("--no-png", no_png, "no pictures (png/)");
  app.add_option("--site", opt.site,
                 "site name in the pictures' titles (default: the results file's folder; for '-' the "
                 "output folder's parent)");
  app.add_flag("--map-coords", opt.map_coords, "VTK points in map coordinates (origin added; see the precision note)");
  app.add_option("--png-size", opt.png_max_size, "width of the map pictures (pixels)")
      ->check(dda::number_in_range(64, 20000))->capture_default_str();
  app.add_option("--cell-size", opt.cell_size,
                 "raster cell size (m), dividing the DEM cell exactly (default: the DEM cell, finer for blocks "
                 "smaller than 4 cells)")
      ->check(dda::positive_number());
  app.add_flag("--frame-peaks", opt.frame_peaks,
               "peak rasters from the written frames, even when the results hold dda-run's per-step peaks");
  app.add_flag("-q,--quiet", quiet, "no summary line on stderr");
  app.callback([&] {
    if (opt.outdir == "-")
      throw CLI::ValidationError("-o", "dda-post writes a folder of files, not a stream: give a directory");
    if (opt.results == "-" && opt.scene == "-")
      throw CLI::ValidationError("--scene", "the results already come from standard input: give the BLK as a file");
  });
  return dda::run_tool(app, argc, argv, [&] {
    if (opt.results == "-" && opt.site.empty()) {  // where the results file sits in the pipeline layout
      const std::filesystem::path out = std::filesystem::absolute(opt.outdir).lexically_normal();
      opt.site = (out.has_filename() ? out : out.parent_path()).parent_path().filename().string();
    }
    opt.vtk = !no_vtk;
    opt.png = !no_png;
    dda::refuse_overwrite(opt.outdir, {opt.results, opt.scene});
    // the plotting script: beside this executable in the build tree, in ../share/landslide-dda
    // once installed (cmake --install, the Debian package)
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::filesystem::path bin = (ec ? std::filesystem::path(argv[0]) : self).parent_path();
    opt.plot_script = bin / "dda_plots.py";
    if (!std::filesystem::exists(opt.plot_script, ec) &&
        std::filesystem::exists(bin / "../share/landslide-dda/dda_plots.py", ec))
      opt.plot_script = (bin / "../share/landslide-dda/dda_plots.py").lexically_normal();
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
