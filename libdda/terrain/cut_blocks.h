#pragma once
// Cutting landslide blocks out of the OBT (the paper's future work, section 6).
// The source area is a set of OBT cells; under it a slip surface is dug (a bowl: deepest at the
// centre, `rim_fraction` of the depth at the rim). Each source cell becomes a column of `layers`
// blocks between the slip surface and the original terrain, and the OBT's vertices under the
// source are lowered to the slip surface (the scar). The bottom of every block coincides with the
// terrain triangles under it (same diagonal), so the blocks start in exact face-face contact.
#include <string>
#include <vector>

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
};

struct CutBlocksReport {
  int cells = 0, blocks = 0;
  double volume = 0;  // total volume of the new blocks (m^3)
};

/// Adds the blocks to `scene` and lowers its terrain. Throws InputError if the scene has no
/// terrain, the source selects no cell, or the slip surface would reach the OBT base.
CutBlocksReport cut_landslide_blocks(Scene& scene, const CutBlocksOptions& options);

}  // namespace dda
