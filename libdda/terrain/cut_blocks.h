#pragma once
// Cutting landslide blocks out of the OBT (the paper's future work, section 6).
// The source area is a set of OBT cells; under it a slip surface is dug (a bowl: deepest at the
// centre, `rim_fraction` of the depth at the rim). Each source cell becomes a column of `layers`
// blocks between the slip surface and the original terrain, and the OBT's vertices under the
// source are lowered to the slip surface (the scar). The bottom of every block coincides with the
// terrain triangles under it (same diagonal), so the blocks start in exact face-face contact.
//
// Geologists' blocks (docs/cutblocks.md): the slip surface may instead come from a raster (any GDAL
// raster, warped to the DEM's CRS), and the mass between the terrain and the slip surface may be
// cut by joint sets (families of parallel planes) instead of, or as well as, the column grid
// (libdda/cut/mass_cutter.h). Blocks below a volume threshold are merged into a neighbour.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cut/block_stats.h"
#include "cut/joint_sets.h"
#include "cut/mass_cutter.h"
#include "model/scene.h"

namespace dda {

struct CutBlocksOptions {
  // Source rectangle in MODEL coordinates; cells whose centre lies inside are cut.
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
  // Optional source polygon (model coordinates, closed implicitly); if non-empty it replaces the
  // rectangle: cells whose centre lies inside are cut.
  std::vector<Vec3> polygon;
  double depth = 10;          // slip-surface depth at the centre (m), > 0
  double rim_fraction = 0.5;  // depth at the rim / depth at the centre, in (0, 1]
  int layers = 1;             // blocks per column
  // false: dig the blocks out of the terrain (slip surface below it, terrain lowered: the scar);
  // true: place them on the terrain (their base is the terrain surface, the terrain is unchanged,
  // `depth` is then the thickness), as the paper's example places its blocks on the OBT.
  bool on_top = false;
  int material = 0;           // index into scene.materials for the new blocks
  std::string name_prefix = "lb";

  // Slip surface from a raster (map elevations) instead of the bowl; `depth` and `rim_fraction`
  // are then not used. Where it lies at or above the ground (or less than kThinMass below it) the
  // mass has no thickness.
  std::string slip_raster;
  std::string slip_resampling = "bilinear";  // near | bilinear | cubic
  // Joint sets cutting the mass; their offsets are measured from `joint_origin` (MODEL
  // coordinates), by default the ground point at the centre of the source's cells.
  std::vector<JointSet> joint_sets;
  std::optional<Vec3> joint_origin;
  unsigned long long joint_seed = 1;  // for "random" offsets
  // Column grid every `column_cells` OBT cells; 0: none; -1: the default (1 without joint sets,
  // none with them).
  int column_cells = -1;
  double min_volume = 0;  // blocks below this volume (m^3) are merged into a neighbour
  MassCutOptions::Check check = MassCutOptions::Check::Auto;  // validity check of the plane cutter's blocks
};

/// Slip surfaces closer to the ground than this (m) are taken as the ground (no thickness).
constexpr double kThinMass = 1e-4;

struct CutBlocksReport {
  int cells = 0, blocks = 0;
  double volume = 0;       // total volume of the new blocks (m^3)
  double mass_volume = 0;  // volume between the top and bottom surfaces over the cells (m^3)
  bool planes = false;     // cut by the plane cutter (joint sets, column grid, slip raster)
  int joint_planes = 0;    // planes of the joint sets that cross the mass's bounding box
  int slivers_merged = 0, isolated_slivers = 0, invalid_merged = 0;
  int pinched_blocks = 0;     // blocks pinched to an edge (one vertex per sheet there, basic check)
  int planes_moved = 0;       // joint planes moved to pass no OBT vertex closer than 1e-4 cell
  double largest_move = 0;    // (m)
  int zero_thickness_vertices = 0;  // vertices where the slip surface reaches the ground
  std::vector<std::string> notes;   // what was done implicitly (raster warping, ...)
  std::vector<PlaneFamily> families;  // the joint planes used (model coordinates)
  bool full_check = false;  // the blocks were checked with find_defect (else find_defect_basic)
  BlockStats stats;
  double seconds_cut = 0;
  double seconds_split = 0, seconds_assemble = 0, seconds_validate = 0, seconds_stats = 0;
};

/// What cutblocks asks for, with the source and joint origin in MAP coordinates (as given on its
/// command line; the scene's geo origin shifts them to model coordinates) and the material by name.
struct CutRequest {
  /// Depth, layers, joint sets, slip raster...: everything but the source, the joint origin and
  /// the material, which cut_blocks fills in from the fields below.
  CutBlocksOptions options;
  std::optional<std::array<double, 4>> source_rectangle;  // map XMIN YMIN XMAX YMAX, or:
  std::vector<Vec3> source_polygon;                        // map coordinates (z not used)
  std::optional<Vec3> joint_origin;                        // map point the joint offsets start from
  std::string material;                     // its name; empty: the scene's first material
  std::optional<Material> material_values;  // defines `material` (or replaces the scene's of that name)
  Vec3 velocity = Vec3::Zero(), angular_velocity = Vec3::Zero();  // initial motion of the cut blocks
};

/// The cut as the cutblocks tool makes it: shifts the request to model coordinates, looks up (or
/// defines) the material, cuts (cut_landslide_blocks) and gives the new blocks their initial
/// motion. `scene_name` names the scene in messages. Throws InputError.
CutBlocksReport cut_blocks(Scene& scene, const CutRequest& request, const std::string& scene_name);

/// Adds the blocks to `scene` and lowers its terrain. Throws InputError if the scene has no
/// terrain, the source selects no cell, the slip surface would reach the OBT base, or the slip
/// raster does not cover the source.
CutBlocksReport cut_landslide_blocks(Scene& scene, const CutBlocksOptions& options);

}  // namespace dda
