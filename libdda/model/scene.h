#pragma once
// The scene: everything a BLK file holds. Plain data; SI units throughout.
#include <optional>
#include <string>
#include <vector>

#include "geom/polyhedron.h"
#include "model/obt_grid.h"

namespace dda {

struct Material {
  std::string name;
  double density = 0;          // kg/m^3
  double youngs_modulus = 0;   // Pa
  double poisson_ratio = 0;    // -
};

/// Joint properties of contacts: the scene's default set (the paper's Tables 1-2 give one), or
/// those of one pair of materials (ContactPair). No tensile strength: a contact carries no tension
/// (it opens when its normal spring would pull).
struct ContactProperties {
  double friction_angle_deg = 0;  // phi, degrees, in [0, 90)
  double cohesion = 0;            // c, Pa
  double normal_stiffness = 0;    // penalty p, N/m
  double shear_stiffness = 0;     // k_s, N/m (0 in a file means "same as normal")
  /// Normal coefficient of restitution e_n in [0, 1] (docs/obstacles.md, "Impacts"): below 1 the
  /// normal spring gets a dashpot that makes a flat-on impact give back e_n of its approach
  /// speed (0: a perfectly plastic impact, the block stops). 1 (the default): no dashpot, the
  /// formulation's elastic spring.
  double restitution = 1;
};

/// The joint properties of the contacts between materials a and b (either order; a == b: between
/// blocks of one material). BLK version 3 (`contact A B`); pairs not listed use Scene::contact.
struct ContactPair {
  int material_a = 0, material_b = 0;  // indices into Scene::materials
  ContactProperties properties;
};

/// A landslide block: movable, 12 unknowns.
struct Block {
  std::string name;
  int material = 0;  // index into Scene::materials
  Polyhedron shape;  // model coordinates
  /// Initial motion at the start of the run (BLK version 2): velocity of the centroid (m/s) and
  /// angular velocity about it (rad/s, right-hand rule). A rockfall or a launched block.
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
};

/// The OBT: one fixed block. Top vertices on the grid with elevations z (vertex order of
/// ObtGrid), side walls, flat base at base_z. `shape` is built from grid, z and base_z
/// (model/obt_block.h) and is not stored separately in a BLK file.
struct Terrain {
  std::string name = "terrain";
  int material = 0;
  ObtGrid grid;
  std::vector<double> z;  // size grid.vertex_count(), column by column along y
  double base_z = 0;
  Polyhedron shape;
};

/// Where model coordinates sit on the map: map = model + origin; CRS as WKT (may be empty).
struct GeoReference {
  Vec3 origin = Vec3::Zero();
  std::string crs_wkt;
};

struct FixedPoint { int block = 0; Vec3 position = Vec3::Zero(); };
struct LoadPoint { int block = 0; Vec3 position = Vec3::Zero(); Vec3 force = Vec3::Zero(); };
struct MeasuredPoint { int block = 0; Vec3 position = Vec3::Zero(); };

struct Scene {
  GeoReference geo;
  std::vector<Material> materials;
  ContactProperties contact;
  std::vector<Block> blocks;       // landslide blocks
  /// Fixed blocks besides the terrain (walls, dams, piers, trunks; BLK version 3 `obstacle`):
  /// no unknowns, never move; landslide blocks strike them (velocities are unused).
  std::vector<Block> obstacles;
  std::vector<ContactPair> contact_pairs;  // per pair of materials; the rest use `contact`
  std::optional<Terrain> terrain;  // the OBT, if the scene has one
  std::vector<FixedPoint> fixed_points;
  std::vector<LoadPoint> load_points;
  std::vector<MeasuredPoint> measured_points;
};

}  // namespace dda
