#pragma once
// Post-processing of a dda-run results file (docs/results-format.md) into files a person can open:
// ParaView animations (VTK XML PolyData + a .pvd collection), CSV tables, a JSON summary, and
// with the scene: peak-intensity GeoTIFF rasters (thickness, speed, pressure, energy, arrival,
// reach) and a plan-view PNG.
// The outputs are described in docs/post-outputs.md.
#include <string>
#include <vector>

#include "geom/vertical_lines.h"
#include "io/results_reader.h"
#include "model/scene.h"

namespace dda {

struct PostOptions {
  std::string results;        ///< results file (.ddr, JSON Lines)
  std::string outdir;         ///< created if missing; existing files of the same name are replaced
  std::string scene;          ///< BLK of the run (optional): terrain for rasters, PNG and terrain.vtp
  int every = 1;              ///< VTK frames and blocks.csv rows: every Nth frame (the last always)
  bool vtk = true;            ///< write vtk/
  bool map_coords = false;    ///< VTK points in map coordinates (origin added) instead of model
  bool png = true;            ///< write the pictures of png/ (needs plot_script)
  int png_max_size = 1600;    ///< width of the map pictures in pixels
  std::string plot_script;    ///< dda_plots.py (matplotlib); empty: no pictures
  std::string python = "/usr/bin/python3";  ///< the interpreter with python3-matplotlib and python3-gdal
  std::string site;           ///< site name in the pictures' titles (empty: the results' folder name)
  double cell_size = 0;       ///< raster cell (m), must divide the DEM cell; 0: automatic (raster_split)
  bool frame_peaks = false;   ///< peak rasters from the written frames even if the results hold per-step peaks
};

struct PostReport {
  std::vector<std::string> warnings;  ///< one line each, already naming the file
  std::vector<std::string> written;   ///< paths of the files written
};

/// Reads the results (and the scene) and writes every output. Throws InputError
/// ("file:line: what" / "file: what") for an unreadable or corrupt input; an interrupted run
/// (no end line) is processed and reported in `warnings`.
PostReport post_process(const PostOptions& options);

// ---- building blocks, public for the tests -------------------------------------------------

/// Block vertices at a frame (model coordinates): the frame's own vertices if it has them, else
/// rebuilt rigidly from the first frame's (x0, c0, rotation r0; the header's if it has none):
/// x = c(t) + R(rotation(t)) R(r0)^T (x0 - c0). The small strain
/// part of the motion is not in the results and is left out of a rebuilt shape.
std::vector<Vec3> frame_vertices(const Results& r, const ResultsFrame& f, size_t block);
/// Every block's shape at the frame is known exactly: its vertices are given, or it is rigid or
/// fixed (settings.block_models), so frame_vertices rebuilds them from centroid and rotation.
bool frame_shapes_exact(const Results& r, const ResultsFrame& f);

/// Plan-view outline of a closed polyhedron: edges (vertex index pairs) between a face seen from
/// above (normal z > 0) and one that is not; their projection bounds the footprint.
std::vector<std::pair<int, int>> footprint_edges(const std::vector<Vec3>& vertices,
                                                 const std::vector<std::vector<int>>& faces);

}  // namespace dda
