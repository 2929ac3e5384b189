// The plane cutter's orchestration (cut/mass_cutter.h, docs/cutblocks.md): cut_mass runs the
// stages in order, each a function over the plain data of the stages before it:
//   setup      the vertex pool of the mass and the planes moved off its vertices (cut/mass_planes.h)
//   pass 1     which prisms no plane crosses, and their labels                    (cut/prism_split.h)
//   pass 2     the fragments: uncut prisms joined directly, cut prisms split      (cut/prism_split.h)
//   twins      faces shared by two fragments; pieces: connected fragments of one label, and
//              slivers merged into the neighbour with the largest shared face      (cut/fragment_join.h)
//   assembly   per round: each block's faces, coplanar faces merged, vertices on straight edges
//              dropped, polyhedra with their own numbering, the validity check; an invalid block is
//              merged into a neighbour and the blocks are assembled again          (cut/block_assembly.h)
// With DDA_CUT_TIMES set, the wall and CPU time of each stage go to stderr (bench/cutblocks_bench.sh).
#include "cut/mass_cutter.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <utility>

#include "cut/block_assembly.h"
#include "cut/fragment_join.h"
#include "cut/mass_planes.h"
#include "cut/prism_split.h"
#include "util/error.h"

namespace dda {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Stage times on stderr with DDA_CUT_TIMES set (for the benchmark).
class StageTimes {
 public:
  StageTimes() : show_(std::getenv("DDA_CUT_TIMES") != nullptr) {}
  void finished(const char* stage) {
    if (show_)
      std::fprintf(stderr, "cut_mass: %-16s %6.2f s wall %6.2f s cpu\n", stage, since(wall_),
                   static_cast<double>(std::clock() - cpu_) / CLOCKS_PER_SEC);
    wall_ = Clock::now();
    cpu_ = std::clock();
  }

 private:
  bool show_;
  Clock::time_point wall_ = Clock::now();
  std::clock_t cpu_ = std::clock();
};

void check_arguments(const ObtGrid& g, const MassSurfaces& s, const MassCutOptions& o) {
  const int nv = static_cast<int>(g.vertex_count());
  if (static_cast<int>(s.top.size()) != nv || static_cast<int>(s.bottom.size()) != nv ||
      static_cast<int>(s.cell_in.size()) != g.ncols * g.nrows)
    throw std::logic_error("cut_mass: surfaces do not match the grid");
  if (o.families.size() + (o.column_cells > 0 ? 2 : 0) > 5)
    throw InputError("cutblocks: at most 5 joint sets (3 with a column grid)");
  for (const PlaneFamily& f : o.families)
    if (!(f.spacing > 0) || std::abs(f.n.norm() - 1) > 1e-9) throw std::logic_error("cut_mass: bad plane family");
}

// Room for the fragments' faces and the cut vertices, from the counts of pass 1.
void reserve_fragments(const mass_cut::PrismClasses& pc, mass_cut::PieceSplitter& splitter, mass_cut::Fragments& fr) {
  const size_t est_faces = static_cast<size_t>(2 * pc.prisms + 14 * pc.prisms_cut);
  fr.ids.reserve(est_faces * 4);
  fr.off.reserve(est_faces + 1);
  fr.tag.reserve(est_faces);
  fr.frag.reserve(est_faces);
  splitter.reserve(static_cast<size_t>(2 * pc.prisms_cut));  // 6 vertices per cut prism
  fr.label.reserve(static_cast<size_t>(pc.uncut));
}

// The assembly rounds: a block that is not a valid polyhedron (a face of sub-millimetre size
// where a plane passes next to a vertex made by another plane) is merged into its neighbour and
// the blocks are assembled again (at most 3 times).
void assemble_blocks(const mass_cut::Pieces& pieces, mass_cut::BlockMerger& merger, const mass_cut::Fragments& fr,
                     const std::vector<int>& twin, const mass_cut::VertexPool& pool, const MassCutOptions& o,
                     double tol, Clock::time_point t_assemble, StageTimes& times, MassCutResult& res) {
  using namespace mass_cut;
  for (int round = 0;; ++round) {
    res.blocks.clear();
    res.pinch_copies = 0;
    const BlockFaces bf = faces_of_blocks(pieces, merger, fr, twin);
    BlockLoops loops = merge_coplanar_faces(bf, fr, pool.V, tol);
    times.finished("merge-faces");
    drop_straight_vertices(loops, pool.V, tol);
    times.finished("collinear");
    make_polyhedra(loops, pool.V, res);
    times.finished("compact");
    res.seconds_assemble += since(t_assemble);
    const auto t_validate = Clock::now();
    std::string first_defect;
    const std::vector<int> invalid = check_blocks(res, o.check, round >= 3, first_defect);
    res.seconds_validate += since(t_validate);
    if (invalid.empty()) return;
    // Block b's root piece: the block of each piece is known from this round's numbering.
    std::vector<int> root_of_block(static_cast<size_t>(bf.count), -1);
    for (int p = 0; p < pieces.count(); ++p) root_of_block[static_cast<size_t>(bf.of_piece[static_cast<size_t>(p)])] = merger.root(p);
    for (int b : invalid) {
      if (!merger.merge_into_neighbour(merger.root(root_of_block[static_cast<size_t>(b)])))
        throw InternalError("the mass cutter: " + first_defect +
                            ", and it has no neighbour to merge into; report it with the inputs; moving a joint "
                            "set's spacing or origin by a few millimetres avoids it");
      ++res.invalid_merged;
    }
  }
}

MassCutResult run_cut(const ObtGrid& g, const MassSurfaces& s, const MassCutOptions& o) {
  using namespace mass_cut;
  MassCutResult res;
  const auto t_start = Clock::now();
  StageTimes times;
  check_arguments(g, s, o);

  VertexPool pool = mass_vertices(g, s);
  const Planes planes = place_planes(g, s, o.families, pool, res);
  Labels labels(g, planes, o.column_cells);
  times.finished("setup");

  const Prisms prisms(g, s);
  const PrismClasses classes = classify_prisms(prisms, planes, pool, labels);
  res.prisms = classes.prisms;
  res.prisms_cut = classes.prisms_cut;
  PieceSplitter splitter(std::move(pool), planes);  // owns the pool while it grows
  Fragments frags;
  reserve_fragments(classes, splitter, frags);
  times.finished("pass1");

  const auto joins = emit_uncut_prisms(prisms, classes, splitter.pool(), frags);
  times.finished("pass2-uncut");
  split_cut_prisms(prisms, classes, planes, splitter, labels, frags);
  pool = splitter.release();
  res.fragments = static_cast<long>(frags.count());
  res.seconds_split = since(t_start);
  const auto t_assemble = Clock::now();
  times.finished("cut");

  const std::vector<int> twin = twin_faces(frags);
  const Pieces pieces = join_fragments(frags, twin, joins);
  times.finished("twins");
  res.pieces_before_merge = pieces.count();
  BlockMerger merger(pieces, frags, twin, pool.V);
  merge_slivers(pieces, o.min_volume, g.cell_size, merger, res);
  times.finished("pieces+slivers");

  const double tol = 1e-9 * std::max(g.cell_size, pool.zhi - pool.zlo);  // a vertex in a face's plane
  assemble_blocks(pieces, merger, frags, twin, pool, o, tol, t_assemble, times, res);
  res.mass_volume = mass_volume(g, s);
  return res;
}

}  // namespace

double mass_volume(const ObtGrid& g, const MassSurfaces& s) {
  double v = 0;
  const double a = 0.5 * g.cell_size * g.cell_size;
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      if (!s.cell_in[static_cast<size_t>(c) * g.nrows + r]) continue;
      auto d = [&](int dc, int dr) {
        const size_t id = static_cast<size_t>(g.vertex_id(c + dc, r + dr));
        return s.top[id] - s.bottom[id];
      };
      v += a * (d(0, 0) + d(1, 0) + d(1, 1)) / 3 + a * (d(0, 0) + d(1, 1) + d(0, 1)) / 3;
    }
  return v;
}

MassCutResult cut_mass(const ObtGrid& grid, const MassSurfaces& surfaces, const MassCutOptions& options) {
  return run_cut(grid, surfaces, options);
}

}  // namespace dda
