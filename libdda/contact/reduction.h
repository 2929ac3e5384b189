#pragma once
// From the candidates of one block pair to its contacts (contact-detection.md 5): de-duplication
// (5.1) and the lower-hull reduction of each group of equal normals (5.2).
#include <vector>

#include "contact/candidate.h"
#include "contact/lower_hull.h"
#include "contact/tolerances.h"

namespace dda {

struct ReductionScratch {
  std::vector<int> perm;           // the candidates' order
  std::vector<Candidate> sorted;   // the candidates in that order (swapped with the input)
  std::vector<int> group, members;
  std::vector<Vec3> group_n;
  std::vector<HullPoint> pts;
  std::vector<char> alive;
  LowerHullScratch hull;
};

/// 5.1: an E-E (cands[n_point..]) at the point of a V-F / V-E / V-V (cands[0, n_point)) is the
/// same contact and is dropped. 5.2: the rest, in the order of their keys (type, plane owner,
/// features named independently of the face order: Candidate::order_i / order_j), are grouped by
/// normal (within eps_ang of a group's first normal) and each group is reduced to its lower hull;
/// the kept ones share the group's hull area as their tributary area. Marks the dropped ones.
void reduce(std::vector<Candidate>& cands, size_t n_point, const NarrowTolerances& tol, ReductionScratch& S);

}  // namespace dda
