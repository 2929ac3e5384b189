#pragma once
// Reading polygon meshes (docs/obj2blk.md): OBJ through a fast native parser (double precision,
// file vertex numbers and lines kept for messages), every other format assimp knows through assimp
// (single precision, vertices de-indexed). Faces are kept as polygons (no triangulation), in
// compressed rows: face f is face_vertices[face_offsets[f] .. face_offsets[f + 1]).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geom/polyhedron.h"
#include "io/grid_sidecar.h"

namespace dda {

/// One object ("o"/"g" in OBJ, a node with meshes in assimp).
struct MeshObject {
  std::string name;
  std::vector<std::string> materials;  // material names in order of first use (empty: none)
  std::vector<Vec3> vertices;          // model coordinates (after the axis conversion)
  std::vector<int> vertex_number;      // 1-based vertex number in the file, 0 if unknown (assimp)
  std::vector<int> face_offsets{0};    // size face_count() + 1
  std::vector<int> face_vertices;      // indices into `vertices`
  std::vector<int> face_line;          // source line of each face, 0 if unknown

  int face_count() const { return static_cast<int>(face_offsets.size()) - 1; }
  int face_size(int f) const { return face_offsets[f + 1] - face_offsets[f]; }
  const int* face(int f) const { return face_vertices.data() + face_offsets[f]; }
};

enum class MeshReaderKind { Auto, Native, Assimp };

struct MeshReadOptions {
  MeshReaderKind reader = MeshReaderKind::Auto;  // Auto: native for OBJ, assimp otherwise
  bool y_up = false;         // file is Y-up (Blender default): model (x, y, z) = (x_f, -z_f, y_f)
  std::string format_hint;   // file extension for stdin ("obj", "ply", ...); default "obj"
};

struct Mesh {
  std::string source;                    // file name used in messages ("<stdin>" for "-")
  std::vector<MeshObject> objects;       // objects with at least one face, in file order
  std::vector<int> vertex_line;          // native OBJ: line of file vertex n at [n - 1]
  double relative_precision = 0;         // ~1e-16 (native, double) or ~6e-8 (assimp, float)
  bool y_up = false;
  std::optional<GridSidecar> header_grid;  // from "# dda-grid/-origin/-crs" comments, if any

  /// "vertex 12 (line 15) at (x y z)" in file coordinates, or "vertex at (x y z)" for assimp.
  std::string describe_vertex(const MeshObject& o, int v) const;
  /// "face 7 (line 40)" or "face 7 of object NAME".
  std::string describe_face(const MeshObject& o, int f) const;
  /// The file coordinates of a model point (undoes --y-up).
  Vec3 to_file(const Vec3& model) const;
};

/// Reads `path` ("-" = stdin). Throws InputError "file:line: what" / "file: what".
Mesh read_mesh(const std::string& path, const MeshReadOptions& options = {});

/// The OBT exactly as asc2obj writes it (docs/obt-obj-format.md, "OBJ layout").
struct CanonicalObt {
  std::string object_name;
  GridSidecar header;     // the dda- header: grid, base_z, georeference
  std::vector<double> z;  // grid.vertex_count() elevations in ObtGrid order, as read
};

/// One pass over an OBJ that holds nothing but the OBT in asc2obj's layout (the dda- header, one
/// object, the top vertices exactly on the header's grid, the base corners at its base_z, the
/// faces in order; comments anywhere): its elevations, without the mesh (8 bytes per top vertex;
/// a mapped file's pages are released behind the reader). nullopt for anything else (another
/// reader, --y-up, a re-saved, edited or float-written file, other objects): read_mesh and the
/// grid recovery then read it, to the same terrain when this accepts it. `why_not` (if given)
/// receives the reason it declined ("line 12: ..."), for obj2blk --verbose.
std::optional<CanonicalObt> read_canonical_obt(const std::string& path, const MeshReadOptions& options = {},
                                               std::string* why_not = nullptr);

/// The native OBJ parser on text already in memory; `name` is used in messages.
Mesh parse_obj(std::string_view text, const std::string& name, bool y_up = false);

/// The assimp importer on bytes already in memory; `hint` is the format extension ("obj").
Mesh import_with_assimp(const std::string& data, const std::string& name, const std::string& hint,
                        bool y_up = false);

}  // namespace dda
