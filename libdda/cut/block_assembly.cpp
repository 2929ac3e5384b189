// The plane cutter's assembly of blocks from the fragments' faces, and their validity check
// (cut/block_assembly.h).
#include "cut/block_assembly.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "cut/block_check.h"
#include "cut/pinched_edges.h"
#include "util/error.h"

namespace dda::mass_cut {
namespace {

// Faces are fanned from their first vertex (mass properties, find_defect's triangles). A face
// that keeps vertices on a straight edge (corners of a neighbour) would get a fan triangle of zero
// area, whose normal is noise, if it started next to them: start it at a corner whose neighbours
// are corners too, if there is one (the sharpest such).
void start_at_corner(const std::vector<Vec3>& V, std::vector<int>& loop, std::vector<double>& sine) {
  const size_t m = loop.size();
  if (m <= 3) return;
  sine.resize(m);
  for (size_t i = 0; i < m; ++i) {
    const Vec3 a = V[static_cast<size_t>(loop[i])] - V[static_cast<size_t>(loop[(i + m - 1) % m])];
    const Vec3 b = V[static_cast<size_t>(loop[(i + 1) % m])] - V[static_cast<size_t>(loop[i])];
    const double d = a.norm() * b.norm();
    sine[i] = d > 0 ? a.cross(b).norm() / d : 0;
  }
  size_t best = 0;
  double best_score = -1;
  for (size_t i = 0; i < m; ++i) {
    const double score = std::min({sine[(i + m - 1) % m], sine[i], sine[(i + 1) % m]});
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  if (best_score < 1e-8) {  // no corner with corner neighbours: the sharpest corner
    for (size_t i = 0; i < m; ++i)
      if (sine[i] > sine[best]) best = i;
  }
  std::rotate(loop.begin(), loop.begin() + static_cast<long>(best), loop.end());
}

// One block's faces being merged: the block's faces F[0 .. nf) (fragment face ids), with scratch
// kept across blocks.
class CoplanarMerge {
 public:
  CoplanarMerge(const Fragments& fr, const std::vector<Vec3>& V, double tol) : fr_(fr), V_(V), tol_(tol), local_(V.size(), -1) {}
  // Appends block b's merged loops to out.
  void block(int b, const int* F, int nf, BlockLoops& out);

 private:
  const int* loop_of(int i, int& n) const {
    const int f = F_[i];
    n = fr_.off[static_cast<size_t>(f) + 1] - fr_.off[static_cast<size_t>(f)];
    return fr_.ids.data() + fr_.off[static_cast<size_t>(f)];
  }
  void push_loop(const int* l, int n, BlockLoops& out) const {
    for (int i = 0; i < n; ++i) out.ids.push_back(l[i]);
    out.off.push_back(static_cast<int>(out.ids.size()));
  }
  void face_normals();
  void bucket_edges();
  bool coplanar(int i, int j) const;
  // Unites faces that share an edge and a plane; true if an edge has more than two faces.
  bool unite_coplanar();
  // The boundary of a group of faces as one loop in merged_, if it is one simple loop.
  bool boundary_loop(size_t g0, size_t g1);

  const Fragments& fr_;
  const std::vector<Vec3>& V_;
  const double tol_;
  const int* F_ = nullptr;
  int nf_ = 0;
  std::vector<std::pair<int, int>> dir_, bnd_, order_, bucket_;
  std::vector<int> local_, touched_, bstart_e_, fill_e_, merged_;
  std::vector<Vec3> fn_;
  UnionFind uf_;
};

void CoplanarMerge::face_normals() {
  fn_.assign(static_cast<size_t>(nf_), Vec3::Zero());
  for (int i = 0; i < nf_; ++i) {
    int n;
    const int* l = loop_of(i, n);
    const Vec3 o = V_[static_cast<size_t>(l[0])];
    Vec3 sn = Vec3::Zero();
    for (int k = 1; k + 1 < n; ++k) sn += (V_[static_cast<size_t>(l[k])] - o).cross(V_[static_cast<size_t>(l[k + 1])] - o);
    const double len = sn.norm();
    fn_[static_cast<size_t>(i)] = len > 0 ? Vec3(sn / len) : Vec3(Vec3::Zero());
  }
}

// Edges bucketed by their smaller end (block-local vertex numbers): the two faces of an edge meet
// in one small bucket, no sort.
void CoplanarMerge::bucket_edges() {
  touched_.clear();
  for (int i = 0; i < nf_; ++i) {
    int n;
    const int* l = loop_of(i, n);
    for (int k = 0; k < n; ++k) {
      int& li = local_[static_cast<size_t>(l[k])];
      if (li < 0) {
        li = static_cast<int>(touched_.size());
        touched_.push_back(l[k]);
      }
    }
  }
  const int nloc = static_cast<int>(touched_.size());
  bstart_e_.assign(static_cast<size_t>(nloc) + 1, 0);
  for (int i = 0; i < nf_; ++i) {
    int n;
    const int* l = loop_of(i, n);
    for (int k = 0; k < n; ++k)
      ++bstart_e_[static_cast<size_t>(std::min(local_[static_cast<size_t>(l[k])], local_[static_cast<size_t>(l[(k + 1) % n])])) + 1];
  }
  for (int v = 0; v < nloc; ++v) bstart_e_[static_cast<size_t>(v) + 1] += bstart_e_[static_cast<size_t>(v)];
  bucket_.resize(static_cast<size_t>(bstart_e_[static_cast<size_t>(nloc)]));
  fill_e_.assign(bstart_e_.begin(), bstart_e_.end() - 1);
  for (int i = 0; i < nf_; ++i) {
    int n;
    const int* l = loop_of(i, n);
    for (int k = 0; k < n; ++k) {
      const int a2 = local_[static_cast<size_t>(l[k])], b2 = local_[static_cast<size_t>(l[(k + 1) % n])];
      bucket_[static_cast<size_t>(fill_e_[static_cast<size_t>(std::min(a2, b2))]++)] = {std::max(a2, b2), i};
    }
  }
  for (int v : touched_) local_[static_cast<size_t>(v)] = -1;
}

bool CoplanarMerge::coplanar(int i, int j) const {
  if (fr_.tag[static_cast<size_t>(F_[i])] == fr_.tag[static_cast<size_t>(F_[j])]) return true;
  if (fn_[static_cast<size_t>(i)].dot(fn_[static_cast<size_t>(j)]) < 1 - 1e-12) return false;
  for (int pass = 0; pass < 2; ++pass) {
    const int a2 = pass ? j : i, c = pass ? i : j;
    int na, nc;
    const int* la = loop_of(a2, na);
    const int* lc = loop_of(c, nc);
    const Vec3 o = V_[static_cast<size_t>(la[0])];
    for (int k = 0; k < nc; ++k)
      if (std::abs(fn_[static_cast<size_t>(a2)].dot(V_[static_cast<size_t>(lc[k])] - o)) > tol_) return false;
  }
  return true;
}

bool CoplanarMerge::unite_coplanar() {
  uf_.reset(static_cast<size_t>(nf_));
  bool pinched = false;
  const int nloc = static_cast<int>(bstart_e_.size()) - 1;
  for (int v = 0; v < nloc; ++v) {
    const int e0 = bstart_e_[static_cast<size_t>(v)], e1 = bstart_e_[static_cast<size_t>(v) + 1];
    for (int e = e0; e < e1; ++e) {
      // the edge's other use: exactly one more entry with the same far end
      int other = -1, uses = 0;
      for (int e2 = e0; e2 < e1; ++e2)
        if (bucket_[static_cast<size_t>(e2)].first == bucket_[static_cast<size_t>(e)].first) {
          ++uses;
          if (e2 > e) other = e2;
        }
      if (uses > 2) pinched = true;
      if (uses != 2 || other < 0) continue;
      const int fa = bucket_[static_cast<size_t>(e)].second, fb = bucket_[static_cast<size_t>(other)].second;
      if (fa != fb && coplanar(fa, fb)) uf_.unite(fa, fb);
    }
  }
  return pinched;
}

bool CoplanarMerge::boundary_loop(size_t g0, size_t g1) {
  dir_.clear();
  for (size_t gi = g0; gi < g1; ++gi) {
    int n;
    const int* l = loop_of(order_[gi].second, n);
    for (int k = 0; k < n; ++k) dir_.emplace_back(l[k], l[(k + 1) % n]);
  }
  std::sort(dir_.begin(), dir_.end());
  bnd_.clear();
  for (const auto& e : dir_)
    if (!std::binary_search(dir_.begin(), dir_.end(), std::make_pair(e.second, e.first))) bnd_.push_back(e);
  bool ok = bnd_.size() >= 3;
  for (size_t k = 1; k < bnd_.size() && ok; ++k)
    if (bnd_[k].first == bnd_[k - 1].first) ok = false;
  merged_.clear();
  if (ok) {
    const int start = bnd_[0].first;
    int v = start;
    do {
      merged_.push_back(v);
      auto it = std::lower_bound(bnd_.begin(), bnd_.end(), std::make_pair(v, -1));
      if (it == bnd_.end() || it->first != v) { ok = false; break; }
      v = it->second;
    } while (v != start && merged_.size() <= bnd_.size());
    if (v != start || merged_.size() != bnd_.size()) ok = false;
  }
  return ok;
}

void CoplanarMerge::block(int b, const int* F, int nf, BlockLoops& out) {
  F_ = F;
  nf_ = nf;
  face_normals();
  bucket_edges();
  if (unite_coplanar()) out.maybe_pinched[static_cast<size_t>(b)] = 1;
  order_.clear();
  for (int i = 0; i < nf; ++i) order_.emplace_back(uf_.find(i), i);
  std::sort(order_.begin(), order_.end());
  for (size_t g0 = 0; g0 < order_.size();) {
    size_t g1 = g0 + 1;
    while (g1 < order_.size() && order_[g1].first == order_[g0].first) ++g1;
    if (g1 - g0 > 1 && boundary_loop(g0, g1)) {
      push_loop(merged_.data(), static_cast<int>(merged_.size()), out);
    } else {  // a single face, or a group that does not make one loop: its faces as they are
      for (size_t gi = g0; gi < g1; ++gi) {
        int n;
        const int* l = loop_of(order_[gi].second, n);
        push_loop(l, n, out);
      }
    }
    g0 = g1;
  }
  out.block.push_back(out.count());
}

}  // namespace

BlockFaces faces_of_blocks(const Pieces& pieces, BlockMerger& blocks, const Fragments& fr, const std::vector<int>& twin) {
  BlockFaces bf;
  const int npieces = pieces.count();
  bf.of_piece.assign(static_cast<size_t>(npieces), -1);
  {
    std::vector<int> root_block(static_cast<size_t>(npieces), -1);
    for (int p = 0; p < npieces; ++p) {
      int& b = root_block[static_cast<size_t>(blocks.root(p))];
      if (b < 0) b = bf.count++;
      bf.of_piece[static_cast<size_t>(p)] = b;
    }
  }
  auto block_of_face = [&](int f) {
    return bf.of_piece[static_cast<size_t>(pieces.of_fragment[static_cast<size_t>(fr.frag[static_cast<size_t>(f)])])];
  };
  // Faces of each block: those whose twin is not in the same block.
  const int nfaces = fr.faces();
  bf.start.assign(static_cast<size_t>(bf.count) + 1, 0);
  std::vector<int> keep;
  keep.reserve(static_cast<size_t>(nfaces));
  for (int f = 0; f < nfaces; ++f) {
    const int tw = twin[static_cast<size_t>(f)];
    if (tw >= 0 && block_of_face(tw) == block_of_face(f)) continue;
    keep.push_back(f);
    ++bf.start[static_cast<size_t>(block_of_face(f)) + 1];
  }
  for (int b = 0; b < bf.count; ++b) bf.start[static_cast<size_t>(b) + 1] += bf.start[static_cast<size_t>(b)];
  bf.faces.resize(keep.size());
  std::vector<int> fill(bf.start.begin(), bf.start.end() - 1);
  for (int f : keep) bf.faces[static_cast<size_t>(fill[static_cast<size_t>(block_of_face(f))]++)] = f;
  return bf;
}

BlockLoops merge_coplanar_faces(const BlockFaces& bf, const Fragments& fr, const std::vector<Vec3>& V, double tol) {
  BlockLoops out;
  out.maybe_pinched.assign(static_cast<size_t>(bf.count), 0);
  out.ids.reserve(fr.ids.size());
  CoplanarMerge merge(fr, V, tol);
  for (int b = 0; b < bf.count; ++b)
    merge.block(b, bf.faces.data() + bf.start[static_cast<size_t>(b)],
                bf.start[static_cast<size_t>(b) + 1] - bf.start[static_cast<size_t>(b)], out);
  return out;
}

void drop_straight_vertices(BlockLoops& L, const std::vector<Vec3>& V, double tol) {
  std::vector<std::uint8_t> state(V.size(), 0);  // 0 unseen, 1 straight so far, 2 a corner somewhere
  // In a closed block, a vertex in exactly two faces has two neighbours: its predecessor and
  // successor in either face. It is straight if it lies between them on a line.
  std::vector<int> count(V.size(), 0), touched;
  const int nblocks = static_cast<int>(L.block.size()) - 1;
  for (int b = 0; b < nblocks; ++b) {
    touched.clear();
    for (int l = L.block[static_cast<size_t>(b)]; l < L.block[static_cast<size_t>(b) + 1]; ++l)
      for (int i = L.off[static_cast<size_t>(l)]; i < L.off[static_cast<size_t>(l) + 1]; ++i) {
        const int v = L.ids[static_cast<size_t>(i)];
        if (count[static_cast<size_t>(v)]++ == 0) touched.push_back(v);
      }
    for (int l = L.block[static_cast<size_t>(b)]; l < L.block[static_cast<size_t>(b) + 1]; ++l) {
      const int i0 = L.off[static_cast<size_t>(l)], n = L.off[static_cast<size_t>(l) + 1] - i0;
      for (int k = 0; k < n; ++k) {
        const int v = L.ids[static_cast<size_t>(i0 + k)];
        int& cnt = count[static_cast<size_t>(v)];
        if (cnt == 0) continue;  // decided already (from its other face)
        std::uint8_t& st = state[static_cast<size_t>(v)];
        bool straight = false;
        if (cnt == 2) {
          const Vec3& p = V[static_cast<size_t>(v)];
          const Vec3& a2 = V[static_cast<size_t>(L.ids[static_cast<size_t>(i0 + (k + n - 1) % n)])];
          const Vec3& c = V[static_cast<size_t>(L.ids[static_cast<size_t>(i0 + (k + 1) % n)])];
          const Vec3 u = a2 - p, w = c - p;
          const double ac = (c - a2).norm();
          straight = ac > 0 && u.dot(w) < 0 && u.cross(w).norm() / ac < tol;
        }
        st = straight && st != 2 ? 1 : 2;
        cnt = 0;
      }
    }
    for (int v : touched) count[static_cast<size_t>(v)] = 0;
  }
  // A loop that would keep fewer than 3 vertices keeps them all (as corners, in every block).
  const int nloops = L.count();
  for (bool changed = true; changed;) {
    changed = false;
    for (int l = 0; l < nloops; ++l) {
      int keep = 0;
      for (int i = L.off[static_cast<size_t>(l)]; i < L.off[static_cast<size_t>(l) + 1]; ++i) keep += state[static_cast<size_t>(L.ids[static_cast<size_t>(i)])] != 1;
      if (keep >= 3) continue;
      for (int i = L.off[static_cast<size_t>(l)]; i < L.off[static_cast<size_t>(l) + 1]; ++i)
        if (state[static_cast<size_t>(L.ids[static_cast<size_t>(i)])] == 1) {
          state[static_cast<size_t>(L.ids[static_cast<size_t>(i)])] = 2;
          changed = true;
        }
    }
  }
  // Compact the loops in place.
  int w = 0;
  int start = 0;
  for (int l = 0; l < nloops; ++l) {
    const int i1 = L.off[static_cast<size_t>(l) + 1];
    for (int i = start; i < i1; ++i)
      if (state[static_cast<size_t>(L.ids[static_cast<size_t>(i)])] != 1) L.ids[static_cast<size_t>(w++)] = L.ids[static_cast<size_t>(i)];
    start = i1;
    L.off[static_cast<size_t>(l) + 1] = w;
  }
  L.ids.resize(static_cast<size_t>(w));
}

void make_polyhedra(const BlockLoops& L, const std::vector<Vec3>& V, MassCutResult& res) {
  const int nblocks = static_cast<int>(L.block.size()) - 1;
  res.blocks.resize(static_cast<size_t>(nblocks));
  res.pinched.assign(static_cast<size_t>(nblocks), 0);
  std::vector<int> local(V.size(), -1), touched;
  std::vector<double> sine_scratch;
  for (int b = 0; b < nblocks; ++b) {
    Polyhedron& P = res.blocks[static_cast<size_t>(b)];
    touched.clear();
    const int l0 = L.block[static_cast<size_t>(b)], l1 = L.block[static_cast<size_t>(b) + 1];
    P.faces.reserve(static_cast<size_t>(l1 - l0));
    P.vertices.reserve(static_cast<size_t>(L.off[static_cast<size_t>(l1)] - L.off[static_cast<size_t>(l0)]) / 2 + 8);
    for (int l = l0; l < l1; ++l) {
      std::vector<int> face;
      face.reserve(static_cast<size_t>(L.off[static_cast<size_t>(l) + 1] - L.off[static_cast<size_t>(l)]));
      for (int i = L.off[static_cast<size_t>(l)]; i < L.off[static_cast<size_t>(l) + 1]; ++i) {
        const int v = L.ids[static_cast<size_t>(i)];
        int& li = local[static_cast<size_t>(v)];
        if (li < 0) {
          li = static_cast<int>(P.vertices.size());
          P.vertices.push_back(V[static_cast<size_t>(v)]);
          touched.push_back(v);
        }
        face.push_back(li);
      }
      start_at_corner(P.vertices, face, sine_scratch);
      P.faces.push_back(std::move(face));
    }
    for (int v : touched) local[static_cast<size_t>(v)] = -1;
    const int added = L.maybe_pinched[static_cast<size_t>(b)] ? split_pinched_edges(P) : 0;
    res.pinch_copies += added;
    res.pinched[static_cast<size_t>(b)] = added > 0;
  }
}

std::vector<int> check_blocks(MassCutResult& res, MassCutOptions::Check check, bool last_round, std::string& first_defect) {
  res.volumes.resize(res.blocks.size());
  size_t total_faces = 0;
  for (const Polyhedron& P : res.blocks) total_faces += P.faces.size();
  res.full_check = check == MassCutOptions::Check::Full || (check == MassCutOptions::Check::Auto && total_faces <= 200000);
  std::vector<int> invalid;
  for (size_t b = 0; b < res.blocks.size(); ++b) {
    res.volumes[b] = mass_properties(res.blocks[b]).volume;
    // A pinched block's sheets touch along the pinch; find_defect's crossing test takes touching
    // for crossing, so such a block gets the basic check (its sheets bound interior-disjoint rock).
    const bool full = res.full_check && !res.pinched[b];
    const auto d = full ? find_defect(res.blocks[b]) : find_defect_basic(res.blocks[b]);
    if (!d) continue;
    if (invalid.empty()) first_defect = "block " + std::to_string(b + 1) + ": " + *d;
    invalid.push_back(static_cast<int>(b));
    if (!last_round) continue;
    if (const char* dbg = std::getenv("DDA_CUT_DEBUG")) {
      std::FILE* fo = std::fopen(dbg, "w");
      for (const Vec3& v : res.blocks[b].vertices) std::fprintf(fo, "v %.17g %.17g %.17g\n", v.x(), v.y(), v.z());
      for (const auto& f : res.blocks[b].faces) {
        std::fprintf(fo, "f");
        for (int i : f) std::fprintf(fo, " %d", i + 1);
        std::fprintf(fo, "\n");
      }
      std::fclose(fo);
    }
    throw InternalError("cut block " + std::to_string(b + 1) + " is not a valid polyhedron (" + *d +
                        "); rerun with DDA_CUT_DEBUG=block.obj to save it, and report it with the inputs; "
                        "moving a joint set's spacing or origin by a few millimetres avoids it");
  }
  return invalid;
}

}  // namespace dda::mass_cut
