#pragma once
// OBJ (or any assimp mesh) -> Scene: the library call behind obj2blk (docs/obj2blk.md).
// The terrain object becomes the canonical OBT (terrain/grid_recovery.h); every other object, in
// the terrain file or in a separate blocks file, becomes a landslide block.
#include <optional>
#include <string>
#include <vector>

#include "io/mesh_reader.h"
#include "model/run_control.h"
#include "model/scene.h"
#include "terrain/grid_recovery.h"

namespace dda {

/// A point option: block name (or 0-based block index), model position, force (load points).
struct PointSpec {
  std::string block;
  Vec3 position = Vec3::Zero();
  Vec3 force = Vec3::Zero();
};

struct ObjToBlkOptions {
  std::string terrain_path;           // "-" = stdin
  std::string blocks_path;            // optional second file of blocks ("-" = stdin)
  MeshReadOptions read;               // reader, --y-up, format hint (applies to both files)
  std::string grid_path;              // --grid: a sidecar JSON with the grid descriptor
  bool auto_sidecar = true;           // look for "<terrain>.grid.json" beside the terrain file (and
                                      // the sidecar a "terrain@NAME" object names)
  bool no_georef = false;             // --no-georef: a terrain@NAME object whose sidecar is missing
                                      // is taken in model coordinates (else refused)
  GridRecoveryOptions recovery;       // cell size, tolerance, resample (grid/base filled in here)
  std::string terrain_object;         // the terrain object's name; empty = automatic
  std::string terrain_material = "terrain";  // used when the terrain object has no usemtl
  std::vector<Material> materials;    // --material NAME=density,E,nu
  Material default_material{"default", 2500, 5e9, 0.3};  // the paper's Table 2
  ContactProperties contact{15, 0, 2e10, 0};              // the paper's Table 2
  std::vector<PointSpec> fixed_points, load_points, measured_points;
  /// Objects that become fixed blocks (Scene::obstacles) instead of landslide blocks: those whose
  /// name starts with one of these prefixes (case-insensitive; empty list: none) or whose material
  /// is one of `obstacle_materials`.
  std::vector<std::string> obstacle_prefixes{"obstacle", "fixed"};
  std::vector<std::string> obstacle_materials;
  std::vector<ContactOverride> contact_pairs;  // --contact-pair: joint properties per pair of materials
  bool merge_coplanar = true;         // merge coplanar neighbouring block faces into polygons
  bool build_terrain_shape = true;    // false: leave Terrain::shape empty (writing a BLK needs
                                      // only grid, z and base_z; saves time on big grids)
  bool canonical_fast_path = true;    // asc2obj's OBT as written is read in one pass without the
                                      // mesh (read_canonical_obt); false: always the general path
};

/// Reads, recovers, checks and assembles the scene. Throws InputError naming the file and the
/// object / vertex / face at fault. Writes nothing. `notes` (if given) receives where the
/// georeference came from when it was found by the terrain object's name. `terrain_read` (if
/// given) receives how the terrain was read: "one pass (asc2obj's layout)" or "general OBJ reader
/// and grid recovery (...why...)" (obj2blk --verbose).
Scene obj_to_scene(const ObjToBlkOptions& options, std::vector<std::string>* notes = nullptr,
                   std::string* terrain_read = nullptr);

/// One landslide block from a mesh object: vertices welded by position, optional coplanar merge,
/// then dda::find_defect; throws "file: object NAME: defect".
Polyhedron block_shape_from_object(const Mesh& mesh, const MeshObject& object, bool merge_coplanar);

/// Parses "A,B,key=value[,key=value...]" (keys friction_angle, cohesion, normal_stiffness,
/// shear_stiffness; docs/obj2blk.md): the joint properties of contacts between materials A and B.
ContactOverride parse_contact_pair_option(const std::string& spec, const std::string& what);
/// Sets the pair's properties in the scene (Scene::contact_pairs): the keys given over the pair's
/// present ones (or the scene's default set). Throws InputError when A or B is not a material of it.
void apply_contact_pair(Scene& scene, const ContactOverride& pair, const std::string& what);

/// Parses "density,E,nu" (three numbers separated by commas); throws InputError naming `what`.
Material parse_material_values(const std::string& name, const std::string& values, const std::string& what);

}  // namespace dda
