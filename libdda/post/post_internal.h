#pragma once
// Internal pieces of post_process (libdda/post only).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "post/post_process.h"

namespace dda::post {

/// Per block, per frame: centroid (model coordinates) and translational speed |v_c|.
struct Tracks {
  std::vector<std::vector<Vec3>> centroid;
  std::vector<std::vector<double>> speed;
};
Tracks compute_tracks(const Results& r);

/// The run had ground motion (run control ground_motion: the frames carry the ground's motion);
/// block motion in the results is relative to the terrain (docs/ground-motion.md).
bool has_ground_motion(const Results& r);
/// Absolute centroid velocity of a block at a frame: relative + the ground's (relative without it).
Vec3 absolute_velocity(const ResultsFrame& f, size_t block);

/// csv/ (csv_tables.cpp): blocks.csv (the frames `sel`), energy.csv, steps.csv; with ground
/// motion ground.csv and blocks.csv's absolute_* columns; with obstacles obstacles.csv.
void write_csvs(const Results& r, const Tracks& t, const std::vector<size_t>& sel, const std::string& dir,
                PostReport& rep);

/// Obstacle k's peak force and its time, impulse and striking blocks: the results' `obstacles`
/// line (over every step; over = "every step") or, without it, the written frames (struck_by
/// empty and unknown; over = "the written frames (n)").
ResultsObstacleLoad obstacle_totals(const Results& r, size_t k, std::string& over);

/// Frame indices 0, N, 2N, ... and always the last one.
std::vector<size_t> selected_frames(size_t n, int every);

/// vtk/: frame_NNNNNN.vtp per selected frame, blocks.pvd, trajectories.vtp, terrain.vtp, with
/// obstacles obstacles.vtp (their loads as cell data), and the ParaView state landslide.pvsm.
void write_vtk(const Results& r, const Tracks& t, const std::vector<size_t>& sel, const Terrain* terrain,
               const Vec3& terrain_origin, bool map_coords, const std::string& dir, PostReport& rep);

/// vtk/landslide.pvsm: blocks.pvd coloured by speed (0 to vmax), with_terrain terrain.vtp by
/// elevation (zmin to zmax), with obstacle_force_max >= 0 obstacles.vtp by peak_force (0 to it),
/// by paths relative to dir; the camera looks at the box lo-hi.
void write_paraview_state(const std::string& dir, bool with_terrain, double zmin, double zmax, double vmax,
                          const Vec3& lo, const Vec3& hi, PostReport& rep, double obstacle_force_max = -1);

struct Deposit {
  double max_thickness = 0, volume = 0, cell_size = 0, blocks_volume = 0;
  long cells_covered = 0;
  int split = 1;  // raster pixels per DEM pixel side
  std::string peaks_over;  // "every step (...)" or "the written frames (n)"
  std::string absolute_speed_over;  // ground motion: "the written frames (n)" (peak_speed_absolute.tif); else empty
};

/// Raster pixels per DEM pixel side: DEM cell / cell_size when cell_size > 0 (must be a whole
/// number, else InputError naming `what`), else enough for the smallest block (plan size) to span
/// 4 pixels, at most 16.
int raster_split(const Results& r, const ObtGrid& g, double cell_size, const std::string& what);

/// raster/*.tif (peak_rasters.cpp): the DEM's pixels (centres = OBT top vertices) split into
/// split x split, map coordinates: deposit_thickness, peak_thickness, peak_speed, peak_pressure,
/// peak_kinetic_energy, arrival_time, reach, and with ground motion peak_speed_absolute (from the
/// written frames). The peaks come from the results' per-step `peaks`
/// line when it is on this grid and !from_frames, else from the written frames.
Deposit write_rasters(const Results& r, const Terrain& terrain, const Vec3& origin, const std::string& crs_wkt,
                      int split, bool from_frames, const std::string& dir, PostReport& rep);

/// png/ (plots.cpp): runs opt.python opt.plot_script on the output directory; a failure (no
/// interpreter, no matplotlib) is a warning naming the cause.
void run_plots(const PostOptions& opt, PostReport& rep);

/// vector/landslide.gpkg (gis_vectors.cpp): layers trajectories, trajectory_points,
/// start_footprints, final_footprints, frame_footprints (the frames `sel`), deposit_outline,
/// runout_line, with obstacles obstacles (footprints and loads); map coordinates in crs_wkt.
void write_vectors(const Results& r, const Tracks& t, const std::vector<size_t>& sel, const std::string& crs_wkt,
                   const std::string& path, PostReport& rep);

/// landslide.qgz (qgis_project.cpp) in outdir: the GeoPackage layers (with_obstacles: also
/// `obstacles`) and, with_rasters, the peak maps with colour ramps over the terrain hillshade
/// (with_absolute_speed: also peak_speed_absolute), by paths relative to the project.
void write_qgis_project(const std::string& outdir, const std::string& site, const std::string& wkt,
                        bool with_rasters, bool with_obstacles, bool with_absolute_speed, PostReport& rep);

/// summary.txt (summary_text.cpp): a few lines for a person, from summary.json's content.
std::string summary_text(const nlohmann::ordered_json& summary);

}  // namespace dda::post
