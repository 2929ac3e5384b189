#pragma once
// The plane cutter's joining of fragments into blocks (internal to libdda/cut): twin faces (the
// same vertex set in two fragments: within a label they cancel, between labels they are faces
// shared by two blocks), pieces (the connected fragments of one label), and the merging of a
// block into the neighbour it shares the largest face area with (slivers below the volume
// threshold; later blocks that are not valid polyhedra).
#include <unordered_map>
#include <utility>
#include <vector>

#include "cut/prism_split.h"
#include "cut/union_find.h"

namespace dda::mass_cut {

/// Per face of the fragments, the face with the same vertex set (-1 if none). Top and bottom
/// faces have none.
std::vector<int> twin_faces(const Fragments& frags);

/// The pieces: the fragments of one label joined through twin faces (and the uncut prisms' joins).
struct Pieces {
  std::vector<int> of_fragment;  ///< piece of each fragment
  std::vector<double> volume;    ///< per piece
  int count() const { return static_cast<int>(volume.size()); }
};
Pieces join_fragments(const Fragments& frags, const std::vector<int>& twin, const std::vector<std::pair<int, int>>& joins);

/// The blocks as classes of pieces, merged into neighbours one by one (owned: the classes, each
/// block's pieces and volume, the pieces' shared face areas).
class BlockMerger {
 public:
  BlockMerger(const Pieces& pieces, const Fragments& frags, const std::vector<int>& twin, const std::vector<Vec3>& V);
  int root(int piece) { return uf_.find(piece); }
  double volume(int root) const { return vol_[static_cast<size_t>(root)]; }
  /// Merges the block whose root is rs into the neighbour it shares the largest face area with;
  /// false if it has no neighbour.
  bool merge_into_neighbour(int rs);

 private:
  UnionFind uf_;
  std::vector<std::vector<std::pair<int, double>>> adj_;  ///< per piece: (piece sharing faces, area)
  std::vector<std::vector<int>> members_;                 ///< per root: its pieces
  std::vector<double> vol_;                               ///< per root
  std::unordered_map<int, double> share_;                 ///< scratch
};

/// Merges every piece below min_volume (and every degenerate one) into a neighbour, smallest
/// first; counts them in res (slivers_merged, isolated_slivers).
void merge_slivers(const Pieces& pieces, double min_volume, double cell_size, BlockMerger& blocks, MassCutResult& res);

}  // namespace dda::mass_cut
