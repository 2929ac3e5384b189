#pragma once
// Cutting a landslide mass into blocks by planes (docs/cutblocks.md).
//
// The mass is given on the OBT: a set of cells, and at every vertex of them the elevation of its
// top (the ground) and of its bottom (the slip surface), both linear over each OBT triangle (the
// OBT's own triangles, so that the bottom of the mass is exactly the lowered terrain). Over every
// triangle of a cell the mass is a convex triangular prism with sloping top and bottom. Each prism
// is split by every plane of every set that crosses it (a convex polyhedron cut by a plane gives two
// convex polyhedra), in one global order, and every new vertex is made once, from the edge it cuts
// and the plane, so that two pieces that share a face share its vertices exactly. A block is the
// union of the pieces that lie in the same cell of every plane set (and of the optional column
// grid) and touch face to face: faces between its pieces cancel, coplanar faces are merged into one
// polygon, and vertices that lie on a straight edge in every block that has them are dropped.
// The block's sides are planar; its top and bottom follow the OBT triangles, so a block is convex
// when those are (a planar slope over a planar slip surface) and may be concave otherwise.
// Blocks below a volume threshold are merged into the neighbour they share the largest face with.
#include <cstdint>
#include <string>
#include <vector>

#include "geom/polyhedron.h"
#include "model/obt_grid.h"

namespace dda {

/// One family of parallel planes n . x = d0 + k * spacing (model coordinates, n unit).
struct PlaneFamily {
  Vec3 n = Vec3::UnitZ();
  double d0 = 0;
  double spacing = 1;
};

struct MassSurfaces {
  std::vector<double> top, bottom;  ///< per OBT vertex (ObtGrid numbering); used at vertices of cells in the mass
  std::vector<char> cell_in;        ///< per cell, index c * nrows + r: 1 if the cell is in the mass
};

struct MassCutOptions {
  std::vector<PlaneFamily> families;
  int column_cells = 0;    ///< > 0: also a vertical column grid every column_cells OBT cells
  double min_volume = 0;   ///< blocks below this volume (m3) are merged into a neighbour
  /// Validity check of every block (an invalid one is merged into a neighbour, see above):
  /// Full = find_defect, Basic = find_defect_basic (cut/block_check.h: all but the face-crossing
  /// test), Auto = Full when the blocks have at most 200,000 faces in all, else Basic.
  enum class Check { Auto, Basic, Full } check = Check::Auto;
};

struct MassCutResult {
  std::vector<Polyhedron> blocks;
  std::vector<double> volumes;     ///< mass_properties volume of each block
  double mass_volume = 0;          ///< the volume between top and bottom over the cells (triangle integral)
  long prisms = 0, prisms_cut = 0, fragments = 0;
  int pieces_before_merge = 0;     ///< blocks before sliver merging
  int slivers_merged = 0;
  int isolated_slivers = 0;        ///< slivers with no neighbour to merge into (kept)
  int invalid_merged = 0;          ///< blocks merged into a neighbour because they were not valid polyhedra
  int pinch_copies = 0;            ///< vertices added where a block is pinched to an edge (one per sheet)
  std::vector<char> pinched;       ///< per block: pinched to an edge somewhere (its sheets touch there;
                                   ///< checked with find_defect_basic, see cut/block_assembly.cpp)
  int planes_moved = 0;            ///< planes moved (by less than 1e-2 cell) to pass no OBT vertex closer than 1e-4 cell
  double largest_move = 0;         ///< the largest such move (m)
  bool full_check = false;         ///< the blocks were checked with find_defect (else find_defect_basic)
  double seconds_split = 0, seconds_assemble = 0, seconds_validate = 0;
};

/// Throws InputError when the mass is empty.
MassCutResult cut_mass(const ObtGrid& grid, const MassSurfaces& surfaces, const MassCutOptions& options);

/// The volume between top and bottom over the mass's cells, triangle by triangle (exact for the
/// piecewise-linear surfaces).
double mass_volume(const ObtGrid& grid, const MassSurfaces& surfaces);

}  // namespace dda
