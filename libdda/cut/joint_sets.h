#pragma once
// Discontinuity (joint) sets as a field geologist measures them: dip, dip direction, spacing and
// the position of the set. Every set is a family of parallel, fully persistent planes
//   n . (x - origin) = offset + k * spacing,   k integer,
// n = (sin(dip) sin(dipdir), sin(dip) cos(dipdir), cos(dip)) the upward unit normal (x east, y north
// of the DEM's grid, z up; dip direction clockwise from grid north). The file format is in
// docs/cutblocks.md.
#include <optional>
#include <string>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

struct JointSet {
  double dip_deg = 0;     ///< [0, 90]
  double dipdir_deg = 0;  ///< [0, 360)
  double spacing = 0;     ///< > 0 (m), measured along the normal
  double offset = 0;      ///< (m) along the normal from the origin to one plane of the set
  bool random_offset = false;  ///< offset drawn uniformly from [0, spacing) (seeded)
  std::string where;      ///< "--joint-set 2" or "file:line", for messages

  Vec3 normal() const;
};

struct JointSetList {
  std::vector<JointSet> sets;
  /// Map point the offsets are measured from; empty: the tool's default (docs/cutblocks.md).
  std::optional<Vec3> origin;
};

/// "DIP,DIPDIR,SPACING[,OFFSET]" (OFFSET a number or the word "random"); InputError naming `what`.
JointSet parse_joint_set(const std::string& text, const std::string& what);

/// The joint-set file (docs/cutblocks.md); InputError "path:line: what".
JointSetList read_joint_set_file(const std::string& path);
JointSetList parse_joint_set_text(const std::string& text, const std::string& name);

}  // namespace dda
