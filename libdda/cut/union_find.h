#pragma once
// Union-find over 0..n-1 with path halving, used by the plane cutter (cut/mass_cutter.cpp and its
// stages). The smaller index becomes the root, so that the classes and their roots do not depend
// on the order of the unions: the cut is deterministic.
#include <numeric>
#include <utility>
#include <vector>

namespace dda::mass_cut {

struct UnionFind {
  std::vector<int> p;
  UnionFind() = default;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  void reset(size_t n) {
    p.resize(n);
    std::iota(p.begin(), p.end(), 0);
  }
  int find(int x) {
    while (p[static_cast<size_t>(x)] != x) {
      p[static_cast<size_t>(x)] = p[static_cast<size_t>(p[static_cast<size_t>(x)])];
      x = p[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    p[static_cast<size_t>(a)] = b;  // the smaller index is the root: deterministic
  }
};

}  // namespace dda::mass_cut
