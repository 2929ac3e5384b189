// The plane cutter's joining of fragments: twin faces, pieces and merging into neighbours
// (cut/fragment_join.h).
#include "cut/fragment_join.h"

#include <algorithm>
#include <cstdint>

namespace dda::mass_cut {
namespace {

double face_area(const Fragments& fr, const std::vector<Vec3>& V, int f) {
  const int i0 = fr.off[static_cast<size_t>(f)], i1 = fr.off[static_cast<size_t>(f) + 1];
  const Vec3 o = V[static_cast<size_t>(fr.ids[static_cast<size_t>(i0)])];
  Vec3 n = Vec3::Zero();
  for (int i = i0 + 1; i + 1 < i1; ++i)
    n += (V[static_cast<size_t>(fr.ids[static_cast<size_t>(i)])] - o).cross(V[static_cast<size_t>(fr.ids[static_cast<size_t>(i) + 1])] - o);
  return 0.5 * n.norm();
}

bool same_vertex_set(const Fragments& fr, int f, int g) {
  const int a0 = fr.off[static_cast<size_t>(f)], a1 = fr.off[static_cast<size_t>(f) + 1];
  const int b0 = fr.off[static_cast<size_t>(g)], b1 = fr.off[static_cast<size_t>(g) + 1];
  if (a1 - a0 != b1 - b0) return false;
  for (int i = a0; i < a1; ++i) {  // loops have distinct vertices
    bool found = false;
    for (int j = b0; j < b1 && !found; ++j) found = fr.ids[static_cast<size_t>(j)] == fr.ids[static_cast<size_t>(i)];
    if (!found) return false;
  }
  return true;
}

}  // namespace

std::vector<int> twin_faces(const Fragments& fr) {
  const int nfaces = fr.faces();
  std::vector<int> twin(static_cast<size_t>(nfaces), -1);
  // An order-free hash of each face's vertex set (a sum of mixed ids), sorted; faces of equal
  // hash are compared as sets.
  auto mix = [](std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
  };
  size_t nkeys = 0;
  for (int f = 0; f < nfaces; ++f) {
    const int kind = tag_kind(fr.tag[static_cast<size_t>(f)]);
    nkeys += kind != kTop && kind != kBottom;
  }
  std::vector<std::pair<std::uint64_t, int>> keys;
  keys.reserve(nkeys);
  for (int f = 0; f < nfaces; ++f) {
    const int kind = tag_kind(fr.tag[static_cast<size_t>(f)]);
    if (kind == kTop || kind == kBottom) continue;
    const int i0 = fr.off[static_cast<size_t>(f)], i1 = fr.off[static_cast<size_t>(f) + 1];
    std::uint64_t h = mix(static_cast<std::uint64_t>(i1 - i0) << 40);
    for (int i = i0; i < i1; ++i) h += mix(static_cast<std::uint32_t>(fr.ids[static_cast<size_t>(i)]));
    keys.emplace_back(h, f);
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && keys[j].first == keys[i].first) ++j;
    for (size_t a2 = i; a2 < j; ++a2) {
      if (twin[static_cast<size_t>(keys[a2].second)] >= 0) continue;
      for (size_t b2 = a2 + 1; b2 < j; ++b2) {
        if (twin[static_cast<size_t>(keys[b2].second)] >= 0) continue;
        if (!same_vertex_set(fr, keys[a2].second, keys[b2].second)) continue;
        twin[static_cast<size_t>(keys[a2].second)] = keys[b2].second;
        twin[static_cast<size_t>(keys[b2].second)] = keys[a2].second;
        break;
      }
    }
    i = j;
  }
  return twin;
}

Pieces join_fragments(const Fragments& fr, const std::vector<int>& twin, const std::vector<std::pair<int, int>>& joins) {
  const int nfrag = fr.count();
  UnionFind uf(static_cast<size_t>(nfrag));
  for (const auto& j : joins) uf.unite(j.first, j.second);
  for (int f = 0; f < fr.faces(); ++f) {
    const int tw = twin[static_cast<size_t>(f)];
    if (tw > f && fr.label[static_cast<size_t>(fr.frag[static_cast<size_t>(f)])] ==
                      fr.label[static_cast<size_t>(fr.frag[static_cast<size_t>(tw)])])
      uf.unite(fr.frag[static_cast<size_t>(f)], fr.frag[static_cast<size_t>(tw)]);
  }
  Pieces pc;
  pc.of_fragment.assign(static_cast<size_t>(nfrag), -1);
  std::vector<int> root_piece(static_cast<size_t>(nfrag), -1);
  for (int f = 0; f < nfrag; ++f) {
    int& p = root_piece[static_cast<size_t>(uf.find(f))];
    if (p < 0) {
      p = pc.count();
      pc.volume.push_back(0);
    }
    pc.of_fragment[static_cast<size_t>(f)] = p;
    pc.volume[static_cast<size_t>(p)] += fr.volume[static_cast<size_t>(f)];
  }
  return pc;
}

BlockMerger::BlockMerger(const Pieces& pieces, const Fragments& fr, const std::vector<int>& twin, const std::vector<Vec3>& V)
    : uf_(static_cast<size_t>(pieces.count())),
      adj_(static_cast<size_t>(pieces.count())),
      members_(static_cast<size_t>(pieces.count())),
      vol_(pieces.volume) {
  // Pieces that share faces, with the shared area (the neighbour choice).
  for (int f = 0; f < fr.faces(); ++f) {
    const int tw = twin[static_cast<size_t>(f)];
    if (tw < 0) continue;
    const int a = pieces.of_fragment[static_cast<size_t>(fr.frag[static_cast<size_t>(f)])];
    const int b = pieces.of_fragment[static_cast<size_t>(fr.frag[static_cast<size_t>(tw)])];
    if (a != b) adj_[static_cast<size_t>(a)].emplace_back(b, face_area(fr, V, f));
  }
  for (int p = 0; p < pieces.count(); ++p) members_[static_cast<size_t>(p)] = {p};
}

bool BlockMerger::merge_into_neighbour(int rs) {
  share_.clear();
  for (int m : members_[static_cast<size_t>(rs)])
    for (const auto& e : adj_[static_cast<size_t>(m)]) {
      const int rn = uf_.find(e.first);
      if (rn != rs) share_[rn] += e.second;
    }
  int best = -1;
  double best_area = -1;
  for (const auto& kv : share_)
    if (kv.second > best_area || (kv.second == best_area && kv.first < best)) {
      best = kv.first;
      best_area = kv.second;
    }
  if (best < 0) return false;
  uf_.unite(rs, best);
  const int root = uf_.find(rs);
  const int other = root == rs ? best : rs;
  vol_[static_cast<size_t>(root)] += vol_[static_cast<size_t>(other)];
  auto& mr = members_[static_cast<size_t>(root)];
  auto& mo = members_[static_cast<size_t>(other)];
  mr.insert(mr.end(), mo.begin(), mo.end());
  mo.clear();
  return true;
}

void merge_slivers(const Pieces& pieces, double min_volume, double cell_size, BlockMerger& blocks, MassCutResult& res) {
  const double floor_volume = 1e-9 * cell_size * cell_size * cell_size;  // degenerate pieces, always merged
  const double threshold = std::max(min_volume, floor_volume);
  std::vector<int> slivers;
  for (int p = 0; p < pieces.count(); ++p)
    if (pieces.volume[static_cast<size_t>(p)] < threshold) slivers.push_back(p);
  std::stable_sort(slivers.begin(), slivers.end(), [&](int a, int b) {
    return pieces.volume[static_cast<size_t>(a)] < pieces.volume[static_cast<size_t>(b)];
  });
  for (int sl : slivers) {
    const int rs = blocks.root(sl);
    if (blocks.volume(rs) >= threshold) continue;
    if (blocks.merge_into_neighbour(rs)) ++res.slivers_merged;
    else ++res.isolated_slivers;
  }
}

}  // namespace dda::mass_cut
