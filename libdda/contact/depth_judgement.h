#pragma once
// Deep contacts (deeper than 5 % of CTL): real, or a misclassified corner? One policy decides
// ContactGeometry::doubtful for every contact of a block pair (docs/departures.md "Deep contacts
// that appear from nothing are dropped"); the record matcher reads it.
#include <limits>
#include <vector>

#include "contact/block_frame.h"
#include "contact/candidate.h"
#include "contact/tolerances.h"

namespace dda {

/// Sets `doubtful` of every candidate of the pair (fi, fj), once:
/// - not deep (d0 >= -deep): not doubtful;
/// - between two small blocks (landslide blocks): the convex hulls decide. A point really inside
///   the other block at depth delta makes the hulls overlap by at least delta along every
///   separating axis, so a contact is confirmed when the hull overlap is at least half its depth
///   and doubtful when it is less, whatever its features say;
/// - otherwise (a block and the OBT) the features decide: a V-F is confirmed if its vertex is
///   inside the face's block and the face is the shallowest way in; a V-E or V-V if its vertex is
///   inside the other block; an E-E if its crossing is farther from every edge end than its depth
///   and each crossing point is inside the other block.
void judge_depth(std::vector<Candidate>& cands, const BlockFrame& fi, const BlockFrame& fj,
                 const NarrowTolerances& tol);

/// Largest separation of the two blocks' convex hulls over the separating-axis candidates (face
/// normals of both, cross products of their edges): negative = the hulls overlap by at least that
/// much along every axis. For small blocks only (landslide blocks, not the OBT).
/// With `stop`, it may return as soon as the separation found so far exceeds stop (the value
/// returned is then > stop and no larger than the full one): enough for a caller that only asks
/// whether it exceeds stop.
double hull_separation(const BlockFrame& a, const BlockFrame& b,
                       double stop = std::numeric_limits<double>::infinity());

}  // namespace dda
