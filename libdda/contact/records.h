#pragma once
// Persistent contact records across steps (contact-detection.md section 7).
#include <array>
#include <utility>
#include <vector>

#include "contact/contact.h"

namespace dda {

class ContactDetector;

/// Carries state, shear history, slide direction, lock point and N from last step's records to
/// this step's geometry: exact key match (V-F on the OBT keyed by coplanar cluster), then the same
/// vertex on an adjacent feature (V-F <-> V-F of an adjacent face, V-F <-> V-E on one of the face's
/// edges, V-E <-> V-V at one of the edge's ends), E-E <-> V-E of an end vertex. s0 is rotated into
/// the new tangent plane (kept if the normals agree within eps_adm, else zeroed). A lost hull point
/// passes its s0 to the nearest new point of the same pair and normal. Unmatched new records start
/// Locked if d0 < tol_open, else Open. `detector` supplies face/edge adjacency and OBT clusters;
/// without it only key-based transitions are made (faces compared by id).
std::vector<ContactRecord> match_records(const std::vector<ContactRecord>& previous,
                                         const std::vector<ContactGeometry>& current, double tol_open,
                                         const ContactDetector* detector = nullptr);

/// Scratch of match_records, reused from call to call (owned by the caller).
struct MatchScratch {
  std::vector<char> got, used, drop, gift;
  std::vector<std::array<int, 8>> prev_keys;
  std::vector<int> table;  // hash table of the previous records by key (exact match)
  /// (block pair, index) of the previous and of the current contacts, sorted: each pair's
  /// contacts in increasing index order (rules 2-4 search one pair's contacts).
  std::vector<std::pair<long long, int>> prev_pairs, cur_pairs;
};
/// The same into `out` (must not be `previous`), with the caller's scratch: when the contacts
/// are those of the last step in the same order (a resting or steadily sliding scene), nothing
/// is allocated once the sizes are steady.
void match_records(const std::vector<ContactRecord>& previous, const std::vector<ContactGeometry>& current,
                   double tol_open, const ContactDetector* detector, MatchScratch& scratch,
                   std::vector<ContactRecord>& out);

}  // namespace dda
