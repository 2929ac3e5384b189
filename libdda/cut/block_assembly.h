#pragma once
// The plane cutter's assembly of blocks from the fragments' faces (internal to libdda/cut): the
// faces of each block (those whose twin lies in another block), coplanar faces merged into one
// polygon, vertices on a straight edge in every block that has them dropped, the polyhedra with
// their own vertex numbering (pinched edges split), and the validity check of every block.
#include <string>
#include <vector>

#include "cut/fragment_join.h"

namespace dda::mass_cut {

/// The blocks of this round, in the order of their first piece, and their faces: block b has the
/// fragment faces faces[start[b] .. start[b + 1]).
struct BlockFaces {
  int count = 0;
  std::vector<int> of_piece;
  std::vector<int> start, faces;
};
BlockFaces faces_of_blocks(const Pieces& pieces, BlockMerger& blocks, const Fragments& frags, const std::vector<int>& twin);

/// The face loops of all blocks, stored flat: block b has loops block[b] .. block[b + 1] - 1,
/// loop l the vertex ids ids[off[l] .. off[l + 1]).
struct BlockLoops {
  std::vector<int> ids, off{0}, block{0};
  std::vector<char> maybe_pinched;  ///< per block: an edge of more than two faces
  int count() const { return static_cast<int>(off.size()) - 1; }
};
/// Each block's faces with its coplanar neighbours merged into one polygon (where they form one
/// simple loop); tol: distance within which a vertex lies in a face's plane.
BlockLoops merge_coplanar_faces(const BlockFaces& bf, const Fragments& frags, const std::vector<Vec3>& V, double tol);

/// Drops the vertices that lie on a straight edge in every block that has them (none is a corner).
void drop_straight_vertices(BlockLoops& loops, const std::vector<Vec3>& V, double tol);

/// The blocks as polyhedra with their own vertex numbering, each face started at a corner, pinched
/// edges split (res.blocks, res.pinched, res.pinch_copies).
void make_polyhedra(const BlockLoops& loops, const std::vector<Vec3>& V, MassCutResult& res);

/// Volumes (res.volumes) and validity of every block (res.full_check says which check); returns
/// the invalid ones, first_defect naming the first.
std::vector<int> check_blocks(MassCutResult& res, MassCutOptions::Check check, bool last_round, std::string& first_defect);

}  // namespace dda::mass_cut
