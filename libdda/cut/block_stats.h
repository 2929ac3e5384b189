#pragma once
// Statistics of a set of blocks for the cutblocks summary: count, volume distribution and shape.
#include <string>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

struct BlockStats {
  int count = 0;
  double volume_total = 0, volume_min = 0, volume_median = 0, volume_mean = 0, volume_max = 0;
  /// Elongation of a block: sqrt(l1 / l3) of the principal second moments of its volume
  /// (l1 >= l2 >= l3), the ratio of the longest to the shortest axis of its equivalent ellipsoid
  /// (1 for a cube or a sphere, 2 for a 2 x 1 x 1 box).
  double elongation_min = 0, elongation_median = 0, elongation_max = 0;
  int convex = 0;     ///< blocks with no reflex edge
  int max_faces = 0;  ///< faces of the block with the most faces
};

/// Elongation of one block (see BlockStats).
double block_elongation(const Polyhedron& p);
/// True if no edge of p is reflex (within 1e-9 of the block size).
bool is_convex(const Polyhedron& p);

BlockStats block_statistics(const std::vector<Polyhedron>& blocks);
BlockStats block_statistics(const std::vector<const Polyhedron*>& blocks);
/// Two lines for the tool's summary (no trailing newline).
std::string format_block_stats(const BlockStats& s);
/// One JSON object (keys as in BlockStats).
std::string block_stats_json(const BlockStats& s);

}  // namespace dda
