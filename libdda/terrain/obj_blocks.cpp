#include "terrain/obj_blocks.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>

#include "model/obt_block.h"
#include "io/grid_sidecar.h"
#include "util/error.h"

namespace dda {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// BLK names are one word without '#'.
std::string blk_name(const std::string& n) {
  std::string s;
  for (char c : n) s += (c == '#' || std::isspace(static_cast<unsigned char>(c)) || std::iscntrl(static_cast<unsigned char>(c))) ? '_' : c;
  return s.empty() ? "unnamed" : s;
}

std::string unique_name(const std::string& want, std::set<std::string>& used) {
  std::string n = want;
  for (int k = 2; used.count(n); ++k) n = want + "_" + std::to_string(k);
  used.insert(n);
  return n;
}

struct Vec3Less {
  bool operator()(const Vec3& a, const Vec3& b) const {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  }
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<size_t>(i)] != i) i = parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
  return i;
}

/// Merges edge-adjacent coplanar faces into one polygon where the union has a single simple
/// boundary loop; leaves the faces alone otherwise.
void merge_coplanar_faces(Polyhedron& p) {
  const int nf = static_cast<int>(p.faces.size());
  if (nf < 2) return;
  std::vector<Vec3> n(static_cast<size_t>(nf));
  std::vector<double> d(static_cast<size_t>(nf));
  double L = 0;
  for (const Vec3& v : p.vertices) L = std::max(L, (v - p.vertices[0]).norm());
  for (int f = 0; f < nf; ++f) {
    n[static_cast<size_t>(f)] = face_normal(p, f);
    d[static_cast<size_t>(f)] = n[static_cast<size_t>(f)].dot(p.vertices[static_cast<size_t>(p.faces[static_cast<size_t>(f)][0])]);
  }
  std::map<std::pair<int, int>, int> edge_face;  // directed edge -> face
  for (int f = 0; f < nf; ++f) {
    const auto& loop = p.faces[static_cast<size_t>(f)];
    for (size_t i = 0; i < loop.size(); ++i) edge_face[{loop[i], loop[(i + 1) % loop.size()]}] = f;
  }
  std::vector<int> parent(static_cast<size_t>(nf));
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [e, f] : edge_face) {
    const auto it = edge_face.find({e.second, e.first});
    if (it == edge_face.end()) continue;
    const int g = it->second;
    const Vec3& a = n[static_cast<size_t>(f)];
    const Vec3& b = n[static_cast<size_t>(g)];
    if (a.norm() == 0 || b.norm() == 0) continue;
    if (a.dot(b) > 1 - 1e-12 && std::abs(d[static_cast<size_t>(f)] - d[static_cast<size_t>(g)]) <= 1e-12 * L)
      parent[static_cast<size_t>(find_root(parent, f))] = find_root(parent, g);
  }
  std::map<int, std::vector<int>> groups;
  for (int f = 0; f < nf; ++f) groups[find_root(parent, f)].push_back(f);
  if (groups.size() == static_cast<size_t>(nf)) return;
  std::vector<std::vector<int>> faces;
  for (auto& [root, members] : groups) {
    if (members.size() == 1) {
      faces.push_back(p.faces[static_cast<size_t>(members[0])]);
      continue;
    }
    std::set<std::pair<int, int>> edges;
    for (int f : members) {
      const auto& loop = p.faces[static_cast<size_t>(f)];
      for (size_t i = 0; i < loop.size(); ++i) edges.insert({loop[i], loop[(i + 1) % loop.size()]});
    }
    std::map<int, int> next;
    bool simple = true;
    for (const auto& e : edges)
      if (!edges.count({e.second, e.first})) simple = simple && next.emplace(e.first, e.second).second;
    std::vector<int> loop;
    if (simple && !next.empty()) {
      int v = next.begin()->first;
      do {
        loop.push_back(v);
        const auto it = next.find(v);
        if (it == next.end()) { simple = false; break; }
        v = it->second;
      } while (v != loop.front() && loop.size() <= next.size());
      simple = simple && v == loop.front() && loop.size() == next.size();
    }
    if (simple) {
      faces.push_back(std::move(loop));
    } else {
      for (int f : members) faces.push_back(p.faces[static_cast<size_t>(f)]);
    }
  }
  p.faces = std::move(faces);
}

std::array<double, 3> parse_values(const std::string& s, const std::string& what, size_t count) {
  std::array<double, 3> out{0, 0, 0};
  size_t pos = 0;
  for (size_t i = 0; i < count; ++i) {
    const size_t end = i + 1 < count ? s.find(',', pos) : s.size();
    if (end == std::string::npos) throw InputError(what + ": expected " + std::to_string(count) + " comma-separated numbers, got '" + s + "'");
    const std::string tok = s.substr(pos, end - pos);
    double v = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (tok.empty() || r.ec != std::errc() || r.ptr != tok.data() + tok.size() || !std::isfinite(v))
      throw InputError(what + ": '" + tok + "' is not a number (expected " + std::to_string(count) + " comma-separated numbers)");
    out[i] = v;
    pos = end + 1;
  }
  return out;
}

bool is_terrain_name(const std::string& n) { return lower(n).rfind("terrain", 0) == 0; }

/// asc2obj names a georeferenced terrain "terrain@<sidecar file name>" (docs/obt-obj-format.md):
/// 3D tools drop the OBJ's comments but keep object names. The part before '@' is the name.
std::string terrain_name_of(const std::string& object_name) {
  const size_t at = object_name.find('@');
  return at == std::string::npos || at == 0 ? object_name : object_name.substr(0, at);
}

std::string directory_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

struct GeoFind {
  std::optional<GridSidecar> desc;
};

/// The grid descriptor and georeference: --grid, else the header comments, else the sidecar
/// beside the file, else the sidecar the terrain object's name points to. A terrain that says it
/// has a georeference (the '@' name) and whose sidecar is not found is refused unless --no-georef.
GeoFind find_georeference(const ObjToBlkOptions& opt, const Mesh& tm, const MeshObject& terrain,
                          std::vector<std::string>* notes) {
  GeoFind r;
  if (!opt.grid_path.empty()) {
    r.desc = read_grid_sidecar(opt.grid_path);
    return r;
  }
  if (tm.header_grid) {
    r.desc = tm.header_grid;
    return r;
  }
  if (opt.auto_sidecar && opt.terrain_path != "-") {
    const std::string sc = grid_sidecar_path(opt.terrain_path);
    if (file_exists(sc)) {
      r.desc = read_grid_sidecar(sc);
      return r;
    }
  }
  const size_t at = terrain.name.find('@');
  if (at == std::string::npos || at == 0 || opt.no_georef) return r;
  std::string named = terrain.name.substr(at + 1);
  const std::string dir = opt.terrain_path == "-" ? std::string() : directory_of(opt.terrain_path);
  std::vector<std::string> candidates{dir + named};
  // Blender appends ".001" to a name imported twice.
  const size_t dot = named.find_last_of('.');
  if (dot != std::string::npos && named.size() - dot == 4 &&
      std::all_of(named.begin() + static_cast<long>(dot) + 1, named.end(), ::isdigit))
    candidates.push_back(dir + named.substr(0, dot));
  if (opt.auto_sidecar)
    for (const std::string& c : candidates)
      if (!named.empty() && named.find('/') == std::string::npos && file_exists(c)) {
        r.desc = read_grid_sidecar(c);
        if (notes)
          notes->push_back(tm.source + ": georeference from " + c + " (named by the terrain object '" + terrain.name +
                           "'; the file has no dda- header or sidecar of its own)");
        return r;
      }
  throw InputError(tm.source + ": object " + terrain.name + ": the terrain was written with a georeference in '" +
                   named + "', which is not in " + (dir.empty() ? std::string("the current directory") : dir) +
                   ", and the file has no dda- header (a 3D tool dropped it): pass --grid FILE (the .grid.json "
                   "asc2obj wrote) or --no-georef for model coordinates (origin 0 0 0, no CRS)");
}

}  // namespace

ContactOverride parse_contact_pair_option(const std::string& spec, const std::string& what) {
  std::vector<std::string> parts;
  for (size_t b = 0;;) {
    const size_t e = spec.find(',', b);
    parts.push_back(spec.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  const std::string form = " (expected A,B,key=value[,key=value...], keys friction_angle, cohesion, "
                           "normal_stiffness, shear_stiffness; e.g. rock,terrain,friction_angle=30)";
  if (parts.size() < 3 || parts[0].empty() || parts[1].empty())
    throw InputError(what + ": '" + spec + "'" + form);
  ContactOverride o;
  o.material_a = parts[0];
  o.material_b = parts[1];
  for (size_t k = 2; k < parts.size(); ++k) {
    const size_t eq = parts[k].find('=');
    if (eq == std::string::npos) throw InputError(what + ": '" + parts[k] + "' is not key=value" + form);
    const std::string key = parts[k].substr(0, eq), val = parts[k].substr(eq + 1);
    double v = 0;
    const auto r = std::from_chars(val.data(), val.data() + val.size(), v);
    if (r.ec != std::errc() || r.ptr != val.data() + val.size() || !std::isfinite(v))
      throw InputError(what + ": " + key + ": '" + val + "' is not a number");
    std::optional<double>* f = key == "friction_angle" || key == "friction_angle_deg" ? &o.friction_angle_deg
                               : key == "cohesion"                                    ? &o.cohesion
                               : key == "normal_stiffness"                            ? &o.normal_stiffness
                               : key == "shear_stiffness"                             ? &o.shear_stiffness
                                                                                      : nullptr;
    if (!f) throw InputError(what + ": unknown key '" + key + "'" + form);
    if (f->has_value()) throw InputError(what + ": " + key + " given twice");
    const bool ok = f == &o.friction_angle_deg ? (v >= 0 && v < 90)
                    : f == &o.normal_stiffness ? (v > 0 && v <= 1e20)
                                               : (v >= 0 && v <= 1e20);
    if (!ok)
      throw InputError(what + ": " + key + " " + val + " out of range (friction_angle in [0, 90) degrees, " +
                       "normal_stiffness in (0, 1e20] N/m, cohesion and shear_stiffness in [0, 1e20])");
    *f = v;
  }
  return o;
}

void apply_contact_pair(Scene& scene, const ContactOverride& pair, const std::string& what) {
  auto index = [&](const std::string& name) {
    for (size_t m = 0; m < scene.materials.size(); ++m)
      if (scene.materials[m].name == name) return static_cast<int>(m);
    std::string names;
    for (const Material& m : scene.materials) names += (names.empty() ? "" : ", ") + m.name;
    throw InputError(what + ": no material '" + name + "' in the scene (its materials: " + names + ")");
  };
  const int a = index(pair.material_a), b = index(pair.material_b);
  ContactPair* cp = nullptr;
  for (ContactPair& e : scene.contact_pairs)
    if ((e.material_a == a && e.material_b == b) || (e.material_a == b && e.material_b == a)) cp = &e;
  if (!cp) {
    scene.contact_pairs.push_back({a, b, scene.contact});
    cp = &scene.contact_pairs.back();
  }
  ContactProperties& c = cp->properties;
  if (pair.friction_angle_deg) c.friction_angle_deg = *pair.friction_angle_deg;
  if (pair.cohesion) c.cohesion = *pair.cohesion;
  if (pair.normal_stiffness) c.normal_stiffness = *pair.normal_stiffness;
  if (pair.shear_stiffness) c.shear_stiffness = *pair.shear_stiffness;
}

Material parse_material_values(const std::string& name, const std::string& values, const std::string& what) {
  const auto v = parse_values(values, what, 3);
  Material m{name, v[0], v[1], v[2]};
  if (!(m.density > 0)) throw InputError(what + ": density must be > 0 (kg/m^3)");
  if (!(m.youngs_modulus > 0)) throw InputError(what + ": Young's modulus must be > 0 (Pa)");
  if (!(m.poisson_ratio >= 0 && m.poisson_ratio < 0.5)) throw InputError(what + ": Poisson's ratio must be in [0, 0.5)");
  return m;
}

Polyhedron block_shape_from_object(const Mesh& mesh, const MeshObject& o, bool merge_coplanar) {
  const std::string where = mesh.source + ": object " + o.name + ": ";
  Polyhedron p;
  std::map<Vec3, int, Vec3Less> index;
  std::vector<int> remap(o.vertices.size(), -1);
  for (int f = 0; f < o.face_count(); ++f) {
    std::vector<int> loop;
    for (int i = 0; i < o.face_size(f); ++i) {
      const int v = o.face(f)[i];
      int& r = remap[static_cast<size_t>(v)];
      if (r < 0) {
        const auto [it, added] = index.emplace(o.vertices[static_cast<size_t>(v)], static_cast<int>(p.vertices.size()));
        if (added) p.vertices.push_back(o.vertices[static_cast<size_t>(v)]);
        r = it->second;
      }
      loop.push_back(r);
    }
    p.faces.push_back(std::move(loop));
  }
  if (auto defect = find_defect(p)) throw InputError(where + "not a valid block: " + *defect);
  if (merge_coplanar) {
    Polyhedron merged = p;
    merge_coplanar_faces(merged);
    if (!find_defect(merged)) p = std::move(merged);
  }
  return p;
}

Scene obj_to_scene(const ObjToBlkOptions& opt, std::vector<std::string>* notes, std::string* terrain_read) {
  if (opt.terrain_path.empty()) throw InputError("no terrain file given");
  if (opt.terrain_path == "-" && opt.blocks_path == "-")
    throw InputError("only one of the terrain and the blocks file can be read from stdin");
  Scene scene;
  // asc2obj's OBT as written: read in one pass without the mesh (io/mesh_reader.h); else the
  // general reader and the grid recovery (the same terrain for such a file).
  std::optional<CanonicalObt> canonical;
  std::string why_not = !opt.canonical_fast_path ? "the one-pass reader is switched off"
                        : !opt.grid_path.empty()   ? "--grid given"
                        : opt.recovery.resample    ? "--resample given"
                                                   : "";
  if (why_not.empty()) {
    canonical = read_canonical_obt(opt.terrain_path, opt.read, &why_not);
    why_not = "not asc2obj's layout as written: " + why_not;
  }
  if (terrain_read)
    *terrain_read = canonical ? "read in one pass (asc2obj's layout)"
                              : "read by the general OBJ reader and the grid recovery (" + why_not + ")";
  Mesh tm;
  if (canonical) {
    tm.source = opt.terrain_path == "-" ? "<stdin>" : opt.terrain_path;
    tm.header_grid = canonical->header;
    tm.objects.emplace_back();
    tm.objects.back().name = canonical->object_name;
  } else {
    tm = read_mesh(opt.terrain_path, opt.read);
  }

  if (tm.objects.empty()) throw InputError(tm.source + ": no faces: the file holds no mesh (empty OBJ?)");
  int ti = -1;
  if (!opt.terrain_object.empty()) {
    for (size_t i = 0; i < tm.objects.size() && ti < 0; ++i)
      if (tm.objects[i].name == opt.terrain_object) ti = static_cast<int>(i);
    if (ti < 0) throw InputError(tm.source + ": no object named '" + opt.terrain_object + "' (--terrain-object)");
  } else {
    for (size_t i = 0; i < tm.objects.size() && ti < 0; ++i)
      if (is_terrain_name(tm.objects[i].name)) ti = static_cast<int>(i);
    if (ti < 0 && tm.objects.size() == 1) ti = 0;
    if (ti < 0) {
      std::string names;
      for (const auto& o : tm.objects) names += (names.empty() ? "" : ", ") + o.name;
      throw InputError(tm.source + ": cannot tell which object is the terrain (objects: " + names +
                       "); name it 'terrain' or pass --terrain-object NAME");
    }
  }

  const GeoFind found = find_georeference(opt, tm, tm.objects[static_cast<size_t>(ti)], notes);
  GridRecoveryOptions rec = opt.recovery;
  if (found.desc) {
    rec.grid = found.desc->grid;
    rec.base_z = found.desc->base_z;
    scene.geo = found.desc->geo;
  }

  // Materials in order of first use; unknown names get the default properties.
  auto material_index = [&](const std::string& raw) {
    const std::string name = blk_name(raw);
    for (size_t i = 0; i < scene.materials.size(); ++i)
      if (scene.materials[i].name == name) return static_cast<int>(i);
    Material m = opt.default_material;
    for (const Material& given : opt.materials)
      if (given.name == raw || given.name == name) m = given;
    m.name = name;
    scene.materials.push_back(m);
    return static_cast<int>(scene.materials.size()) - 1;
  };
  auto object_material = [&](const Mesh& m, const MeshObject& o, const std::string& fallback) {
    if (o.materials.size() > 1) {
      std::string list;
      for (const auto& n : o.materials) list += (list.empty() ? "" : ", ") + n;
      throw InputError(m.source + ": object " + o.name + ": uses several materials (" + list +
                       "); a block has one material");
    }
    return material_index(o.materials.empty() ? fallback : o.materials[0]);
  };

  std::set<std::string> used_names;
  Terrain terrain;
  if (canonical) {  // what recover_grid gives for it: the header's grid and base, z as read
    terrain.name = canonical->object_name;
    terrain.grid = rec.grid.value();
    terrain.grid.first_top_vertex = 0;
    terrain.grid.start_fid = 0;
    terrain.z = std::move(canonical->z);
    terrain.base_z = rec.base_z.value();
    if (opt.build_terrain_shape) terrain.shape = build_obt_polyhedron(terrain.grid, terrain.z, terrain.base_z);
  } else if (opt.build_terrain_shape) {
    terrain = recover_terrain(tm, tm.objects[static_cast<size_t>(ti)], rec);
  } else {
    RecoveredGrid r = recover_grid(tm, tm.objects[static_cast<size_t>(ti)], rec);
    terrain.name = tm.objects[static_cast<size_t>(ti)].name;
    terrain.grid = r.grid;
    terrain.z = std::move(r.z);
    terrain.base_z = r.base_z;
  }
  terrain.name = unique_name(blk_name(terrain_name_of(terrain.name)), used_names);
  terrain.material = object_material(tm, tm.objects[static_cast<size_t>(ti)], opt.terrain_material);

  // An obstacle (fixed block): named with one of the prefixes, or of one of the materials.
  auto is_obstacle = [&](const MeshObject& o) {
    const std::string n = lower(o.name);
    for (const std::string& p : opt.obstacle_prefixes)
      if (!p.empty() && n.compare(0, p.size(), lower(p)) == 0) return true;
    for (const std::string& m : opt.obstacle_materials)
      for (const std::string& om : o.materials)
        if (om == m || blk_name(om) == m) return true;
    return false;
  };
  auto add_blocks = [&](const Mesh& m, int skip) {
    for (size_t i = 0; i < m.objects.size(); ++i) {
      if (static_cast<int>(i) == skip) continue;
      const MeshObject& o = m.objects[i];
      Block b;
      b.shape = block_shape_from_object(m, o, opt.merge_coplanar);
      b.material = object_material(m, o, opt.default_material.name);
      b.name = unique_name(blk_name(o.name), used_names);
      (is_obstacle(o) ? scene.obstacles : scene.blocks).push_back(std::move(b));
    }
  };
  add_blocks(tm, ti);
  if (!opt.blocks_path.empty()) {
    const Mesh bm = read_mesh(opt.blocks_path, opt.read);
    if (bm.objects.empty()) throw InputError(bm.source + ": no faces: the blocks file holds no mesh");
    add_blocks(bm, -1);
  }
  scene.terrain = std::move(terrain);
  scene.contact = opt.contact;
  {
    const ContactProperties& c = scene.contact;
    if (!(c.friction_angle_deg >= 0 && c.friction_angle_deg < 90)) throw InputError("--friction-angle must be in [0, 90) degrees");
    if (!(c.cohesion >= 0)) throw InputError("--cohesion must be >= 0 (Pa)");
    if (!(c.normal_stiffness > 0)) throw InputError("--normal-stiffness must be > 0 (N/m)");
    if (!(c.shear_stiffness >= 0)) throw InputError("--shear-stiffness must be >= 0 (N/m; 0 = same as normal)");
  }
  for (const ContactOverride& p : opt.contact_pairs) apply_contact_pair(scene, p, "--contact-pair");

  // Points: by block name or 0-based index; the point must lie in the block's bounding box.
  auto resolve = [&](const PointSpec& s, const char* what) {
    int b = -1;
    for (size_t i = 0; i < scene.blocks.size(); ++i)
      if (scene.blocks[i].name == s.block) b = static_cast<int>(i);
    if (b < 0 && !s.block.empty() && std::all_of(s.block.begin(), s.block.end(), ::isdigit)) {
      const long k = std::stol(s.block);
      if (k < static_cast<long>(scene.blocks.size())) b = static_cast<int>(k);
    }
    if (b < 0) {
      std::string names;
      for (const auto& bl : scene.blocks) names += (names.empty() ? "" : ", ") + bl.name;
      throw InputError(std::string("--") + what + ": unknown block '" + s.block + "' (blocks: " +
                       (names.empty() ? "none" : names) + ")");
    }
    const auto& vs = scene.blocks[static_cast<size_t>(b)].shape.vertices;
    Vec3 lo = vs[0], hi = vs[0];
    for (const Vec3& v : vs) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const double slack = 1e-9 * (hi - lo).norm();
    if (((s.position - lo).array() < -slack).any() || ((s.position - hi).array() > slack).any())
      throw InputError(std::string("--") + what + ": the point is outside block '" + s.block + "' (its box is " +
                       std::to_string(lo.x()) + ".." + std::to_string(hi.x()) + ", " + std::to_string(lo.y()) + ".." +
                       std::to_string(hi.y()) + ", " + std::to_string(lo.z()) + ".." + std::to_string(hi.z()) +
                       " in model coordinates)");
    return b;
  };
  for (const auto& s : opt.fixed_points) scene.fixed_points.push_back({resolve(s, "fixed-point"), s.position});
  for (const auto& s : opt.load_points) scene.load_points.push_back({resolve(s, "load-point"), s.position, s.force});
  for (const auto& s : opt.measured_points) scene.measured_points.push_back({resolve(s, "measured-point"), s.position});
  return scene;
}

}  // namespace dda
