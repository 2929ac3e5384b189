#pragma once
// Recovering the ordered grid of an OBT from a terrain mesh that may have been re-saved by a 3D
// tool (docs/obj2blk.md): any vertex order, split vertices, quads or triangles with either
// diagonal, walls and base in any triangulation. The top faces' vertices must lie on a regular xy
// lattice; the result is the canonical OBT (first_top_vertex 0, start_fid 0).
#include <optional>
#include <vector>

#include "io/mesh_reader.h"
#include "model/scene.h"
#include "model/obt_grid.h"

namespace dda {

struct GridRecoveryOptions {
  std::optional<ObtGrid> grid;   // the lattice, if known (sidecar or header comments)
  std::optional<double> base_z;  // the base of the descriptor; used when the mesh's base agrees
  double cell_size = 0;          // > 0: cell size for inferring the lattice (else from the edges)
  double tolerance = 1e-3;       // how far (in cells) a top vertex may sit from its lattice node
  bool resample = false;         // re-sample an edited top surface onto the lattice (ray casting)
};

struct RecoveredGrid {
  ObtGrid grid;            // first_top_vertex = start_fid = 0
  std::vector<double> z;   // grid.vertex_count() elevations in ObtGrid order
  double base_z = 0;
  bool resampled = false;
};

/// Throws InputError "file: vertex N (line L) at (x y z): what is wrong" (or face / lattice node)
/// for the first problem found. Never returns a grid whose order or coverage is wrong.
RecoveredGrid recover_grid(const Mesh& mesh, const MeshObject& terrain, const GridRecoveryOptions& options);

/// recover_grid + build_obt_polyhedron.
Terrain recover_terrain(const Mesh& mesh, const MeshObject& terrain, const GridRecoveryOptions& options);

}  // namespace dda
