#pragma once
// The OBT grid sidecar "<obj>.grid.json" written by asc2obj next to the terrain OBJ
// (docs/obt-obj-format.md). It carries what 3D tools tend to drop from the OBJ header comments:
// the grid descriptor (model coordinates), the flat base, the model origin on the map and the CRS.
//
//   {"format":"landslide-dda-grid","version":1,
//    "origin":[X,Y,Z], "x0":..,"y0":..,"cell_size":..,"ncols":..,"nrows":..,
//    "first_top_vertex":0,"start_fid":0,"base_z":..,"crs_wkt":"..."}
#include <optional>
#include <string>

#include "model/scene.h"
#include "model/obt_grid.h"

namespace dda {

struct GridSidecar {
  ObtGrid grid;        // model coordinates (map = model + geo.origin)
  double base_z = 0;   // model z of the flat base
  GeoReference geo;    // origin (map coordinates of the model origin) and CRS WKT
};

/// "<obj_path>.grid.json".
std::string grid_sidecar_path(const std::string& obj_path);

/// Reads and validates a sidecar; throws InputError "path: element NAME: what is wrong".
GridSidecar read_grid_sidecar(const std::string& path);
/// Parses sidecar text; `name` is used in messages.
GridSidecar parse_grid_sidecar(const std::string& text, const std::string& name);

/// JSON text of the sidecar (one object, shortest round-trip numbers, trailing newline).
std::string format_grid_sidecar(const GridSidecar& s);
/// Writes atomically (dda::AtomicOutput).
void write_grid_sidecar(const GridSidecar& s, const std::string& path);

/// Parses the "# dda-grid", "# dda-origin" and "# dda-crs" comment lines at the top of an OBJ
/// (stops at the first non-comment line). Returns nullopt if there is no "# dda-grid" line;
/// throws InputError "name:line: ..." if a dda- line is malformed. If "# dda-origin" is missing,
/// the origin is zero; if "# dda-crs" is missing, crs_wkt is empty.
std::optional<GridSidecar> parse_obj_grid_comments(const std::string& obj_text, const std::string& name);

}  // namespace dda
