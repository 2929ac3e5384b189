#pragma once
// Internal pieces of post_process (libdda/post only).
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

/// Frame indices 0, N, 2N, ... and always the last one.
std::vector<size_t> selected_frames(size_t n, int every);

/// vtk/: frame_NNNNNN.vtp per selected frame, blocks.pvd, trajectories.vtp, terrain.vtp.
void write_vtk(const Results& r, const Tracks& t, const std::vector<size_t>& sel, const Terrain* terrain,
               const Vec3& terrain_origin, bool map_coords, const std::string& dir, PostReport& rep);

struct Deposit {
  double max_thickness = 0, volume = 0, cell_size = 0;
  long cells_covered = 0;
};
/// raster/deposit_thickness.tif and raster/max_speed.tif on the DEM grid (pixel centres = OBT
/// top vertices), map coordinates.
Deposit write_rasters(const Results& r, const Tracks& t, const Terrain& terrain, const Vec3& origin,
                      const std::string& crs_wkt, const std::string& dir, PostReport& rep);

/// png/plan.png: hillshade (if terrain), start and final footprints, centroid paths, legend.
void write_plan_png(const Results& r, const Tracks& t, const Terrain* terrain, int max_size, const std::string& path,
                    PostReport& rep);

}  // namespace dda::post
