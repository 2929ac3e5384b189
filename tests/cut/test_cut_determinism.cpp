// [cut-determinism] A hash of everything cut_mass returns (every block's vertices and faces, the
// volumes, the counters) over a fixed set of random masses and joint sets, in the style of
// tests/sim/test_determinism.cpp. It guards refactorings of the plane cutter
// (libdda/cut/mass_cutter.cpp and the files it is split into): they keep the recorded hash; a change
// that alters the blocks on purpose updates it in the same commit and says why. The cases reach
// the cutter's rarer paths (pinched blocks, planes moved off vertices, slivers with and without a
// neighbour, the column grid), which the test also asserts, so that the hash covers them. Two runs
// in one process must also agree (no state leaks from cut to cut).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "cut/joint_sets.h"
#include "cut/mass_cutter.h"
#include "rough_mass.h"

using namespace dda;

namespace {

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (size_t k = 0; k < n; ++k) {
      h ^= b[k];
      h *= 1099511628211ull;
    }
  }
  void num(double x) { bytes(&x, sizeof x); }
  void num(long x) { bytes(&x, sizeof x); }
  void num(int x) { bytes(&x, sizeof x); }
};

void eat(Fnv& h, const MassCutResult& r) {
  h.num(static_cast<long>(r.blocks.size()));
  for (const Polyhedron& p : r.blocks) {
    h.num(static_cast<long>(p.vertices.size()));
    for (const Vec3& v : p.vertices) h.bytes(v.data(), 3 * sizeof(double));
    h.num(static_cast<long>(p.faces.size()));
    for (const auto& f : p.faces) {
      h.num(static_cast<long>(f.size()));
      h.bytes(f.data(), f.size() * sizeof(int));
    }
  }
  for (double v : r.volumes) h.num(v);
  h.bytes(r.pinched.data(), r.pinched.size());
  h.num(r.mass_volume);
  h.num(r.prisms);
  h.num(r.prisms_cut);
  h.num(r.fragments);
  h.num(r.pieces_before_merge);
  h.num(r.slivers_merged);
  h.num(r.isolated_slivers);
  h.num(r.invalid_merged);
  h.num(r.pinch_copies);
  h.num(r.planes_moved);
  h.num(r.largest_move);
  h.num(static_cast<int>(r.full_check));
}

struct Totals {
  std::uint64_t hash = 0;
  long blocks = 0, pinched = 0, planes_moved = 0, slivers_merged = 0, isolated = 0, invalid_merged = 0, columns_cases = 0;
};

// Cases like test_cut_planes.cpp's "random joint sets on rough ground" (rough_mass.h, 1-3 sets of
// random orientation), here also with a column grid, a larger sliver threshold and either check.
Totals cut_cases(int ncases) {
  std::mt19937 rng(9090);
  std::uniform_real_distribution<double> u(0, 1);
  Fnv h;
  Totals t;
  for (int trial = 0; trial < ncases; ++trial) {
    const cut_check::RoughMass rm = cut_check::rough_mass(rng);
    MassCutOptions o;
    const int nsets = 1 + static_cast<int>(3 * u(rng));
    const Vec3 origin(20, 17, 40);
    for (int k = 0; k < nsets; ++k) {
      JointSet j;
      j.dip_deg = 90 * u(rng);
      j.dipdir_deg = 360 * u(rng);
      PlaneFamily f;
      f.n = j.normal();
      f.spacing = 1.5 + 4.5 * u(rng);
      f.d0 = f.n.dot(origin) + 3 * u(rng);
      o.families.push_back(f);
    }
    if (nsets <= 2 && u(rng) < 0.3) {
      o.column_cells = 3 + static_cast<int>(4 * u(rng));
      ++t.columns_cases;
    }
    o.min_volume = u(rng) < 0.5 ? 0.0 : 0.5 + 2 * u(rng);
    o.check = u(rng) < 0.5 ? MassCutOptions::Check::Full : MassCutOptions::Check::Auto;
    const MassCutResult r = cut_mass(rm.grid, rm.mass, o);
    eat(h, r);
    t.blocks += static_cast<long>(r.blocks.size());
    t.pinched += std::count(r.pinched.begin(), r.pinched.end(), 1);
    t.planes_moved += r.planes_moved;
    t.slivers_merged += r.slivers_merged;
    t.isolated += r.isolated_slivers;
    t.invalid_merged += r.invalid_merged;
  }
  t.hash = h.h;
  return t;
}

std::string hex(std::uint64_t h) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

// The recorded hash. Update it only in a commit that changes the cut blocks on purpose, and say why.
TEST_CASE("cut determinism: 120 random masses and joint sets, hash of every block cut_mass returns",
          "[cutblocks][cut-determinism]") {
  const Totals a = cut_cases(120);
  const Totals b = cut_cases(120);
  INFO("hash " << hex(a.hash) << ", " << a.blocks << " blocks, " << a.pinched << " pinched, " << a.planes_moved
               << " planes moved, " << a.slivers_merged << " slivers merged, " << a.isolated << " isolated, " << a.invalid_merged << " invalid merged, "
               << a.columns_cases << " cases with columns");
  CHECK(a.hash == b.hash);
  CHECK(a.hash == 0x8d6bd0c6e9db34f4ull);
  // The cases reach the rarer paths, so that the hash covers them.
  CHECK(a.pinched > 0);
  CHECK(a.planes_moved > 0);
  CHECK(a.slivers_merged > 0);
  CHECK(a.invalid_merged > 0);  // one block re-assembled after an invalid one merged
  CHECK(a.columns_cases > 0);
}
