// LB-OBT contact detection time per step against the size of the OBT (paper section 4.3, eq. 6-9).
// The same 36 landslide blocks (8 m cubes on a 6 x 6 array, 10 m apart, small random tilt and yaw,
// two thirds resting on the terrain within the contact tolerance, one third just above it) sit at
// the centre of rough inclined OBTs of 10^3 ... 10^6 top triangles with the same 4 m cells: only the
// extent grows, the terrain under the blocks is identical. For each OBT: ContactDetector::detect()
// (sweep and prune + OBT cell window with the per-cell max-z early exit) and detect_plain() (every
// block pair, every terrain face), median and minimum over repeated calls (steady_clock), their
// ratio, and a feature-for-feature check that both return the same contacts. "fast" = back-to-back
// calls (caches hot: at 10^3 triangles the whole OBT stays in cache); "cold" = the same call after
// evicting the caches (64 MiB written and read, untimed), as in a simulation step where assembly
// and solve run between two detections.
//
// Usage: detection_bench [--min-seconds S] [--plain-budget S] [--max-triangles N]
//        detection_bench --blk site.blk [--ctl-from run.ctl]   (one scene, its start geometry)
//   --min-seconds: time budget of each fast measurement (default 1 s, at least 50 calls)
//   --plain-budget: time budget of each plain measurement (default 3 s); a plain call longer than
//                   2 s is repeated 3 times only (1 time above 10 s)
#include <algorithm>
#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_util.h"
#include "contact/detector.h"
#include "io/blk.h"
#include "io/run_control.h"
#include "sim/contacts.h"

using namespace dda;

namespace {

bool same_contacts(const std::vector<ContactGeometry>& a, const std::vector<ContactGeometry>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    const ContactGeometry &x = a[k], &y = b[k];
    if (x.block_i != y.block_i || x.block_j != y.block_j || x.type != y.type || x.plane_owner_i != y.plane_owner_i ||
        !(x.feature_i == y.feature_i) || !(x.feature_j == y.feature_j) || std::abs(x.d0 - y.d0) > 1e-12 ||
        (x.normal - y.normal).norm() > 1e-12)
      return false;
  }
  return true;
}

/// Fast and plain detection of a BLK scene in its start geometry.
int bench_blk(const std::string& blk, const std::string& ctl_from, double min_seconds) {
  const Scene scene = read_blk(blk);
  double ctl = 0;
  std::vector<double> block_ctl;
  if (!ctl_from.empty()) {
    const RunControl rc = read_run_control(ctl_from);
    block_ctl = block_tolerances(scene, rc);
    ctl = *std::max_element(block_ctl.begin(), block_ctl.end());
  }
  const auto tb = bench::Clock::now();
  ContactDetector det(scene);
  const double build_s = bench::seconds_since(tb);
  DetectionSettings set;
  set.ctl = ctl;
  set.block_ctl = block_ctl;
  std::vector<Polyhedron> cur;
  for (const Block& b : scene.blocks) cur.push_back(b.shape);
  std::vector<ContactGeometry> fast = det.detect(cur, set), plain;
  const bench::Timing tf = bench::time_calls([&] { fast = det.detect(cur, set); }, 50, min_seconds, 1000000);
  const bench::Timing tp = bench::time_calls([&] { plain = det.detect_plain(cur, set); }, 5, min_seconds, 100000);
  long terrain = 0;
  for (const auto& c : fast) terrain += c.block_j == kTerrain;
  const int ntri = scene.terrain ? scene.terrain->grid.triangle_count() : 0;
  std::printf("%s: %zu blocks, %d terrain triangles, ctl %.4g m, detector built in %.3f s\n", blk.c_str(),
              scene.blocks.size(), ntri, set.ctl > 0 ? set.ctl : det.default_ctl(), build_s);
  std::printf("contacts %zu (%ld terrain); fast detect %.4f ms (min %.4f, %d calls), plain %.3f ms (min %.3f, %d calls), "
              "plain/fast %.1f, agree %s; load average %s\n",
              fast.size(), terrain, 1e3 * tf.median, 1e3 * tf.min, tf.reps, 1e3 * tp.median, 1e3 * tp.min, tp.reps,
              tp.median / tf.median, same_contacts(fast, plain) ? "yes" : "NO", bench::load_average().c_str());
  return same_contacts(fast, plain) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  double min_seconds = 1.0, plain_budget = 3.0;
  long max_triangles = 1000000;
  std::string blk, ctl_from;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--min-seconds" && a + 1 < argc) min_seconds = std::atof(argv[++a]);
    else if (s == "--plain-budget" && a + 1 < argc) plain_budget = std::atof(argv[++a]);
    else if (s == "--max-triangles" && a + 1 < argc) max_triangles = std::atol(argv[++a]);
    else if (s == "--blk" && a + 1 < argc) blk = argv[++a];
    else if (s == "--ctl-from" && a + 1 < argc) ctl_from = argv[++a];
    else {
      std::fprintf(stderr, "usage: detection_bench [--min-seconds S] [--plain-budget S] [--max-triangles N]\n"
                           "       detection_bench --blk site.blk [--ctl-from run.ctl] [--min-seconds S]\n");
      return 2;
    }
  }
  if (!blk.empty()) {
    try {
      return bench_blk(blk, ctl_from, min_seconds);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "detection_bench: %s\n", e.what());
      return 1;
    }
  }
  const double dl = 4.0, edge = 8.0, spacing = 10.0;
  const int side = 6, rounds = 3;
  // 2 * ncols * nrows = 10^3, 10^4, 10^5, 10^6 exactly.
  const int sizes[4][2] = {{20, 25}, {50, 100}, {200, 250}, {500, 1000}};

  // Block poses, fixed once: each cube tilted to the mean slope under it (plus a little), with a
  // small yaw; 2/3 of them lowered so that the lowest vertex is within [-0.5, 1] ctl of the terrain
  // (resting), 1/3 at 1.2-3 ctl (just above). The terrain under the blocks is the same for every extent.
  const Polyhedron cube = bench::centred_box(edge, edge, edge);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> U(0, 1);
  struct Pose {
    double yaw, tx, ty, target;  // target: lowest vertical gap in units of ctl
    Vec3 c;
  };
  std::vector<Pose> poses;
  for (int k = 0; k < side * side; ++k) {
    Pose p;
    p.yaw = (U(rng) - 0.5) * 0.2;
    p.tx = (U(rng) - 0.5) * 0.04;
    p.ty = (U(rng) - 0.5) * 0.04;
    p.c = Vec3((k % side - (side - 1) / 2.0) * spacing, (k / side - (side - 1) / 2.0) * spacing, 0);
    p.target = (k % 3 != 2) ? -0.5 + 1.5 * U(rng) : 1.2 + 1.8 * U(rng);
    poses.push_back(p);
  }

  struct Case {
    long ntri = 0;
    char grid[32] = {0};
    Scene scene;
    std::unique_ptr<ContactDetector> det;
    double build_s = 0, build_cpu_s = 0, rss = 0, terrain_mib = 0;
    std::vector<Polyhedron> cur;
    std::vector<double> hot, cold;
    bench::Timing plain;
    size_t contacts = 0;
    bool agree = false;
  };
  std::vector<Case> cases;
  std::printf("detection_bench: %d blocks (%g m cubes, %g m apart), OBT cells %g m, load average %s\n",
              side * side, edge, spacing, dl, bench::load_average().c_str());
  for (const auto& sz : sizes) {
    const long ntri = 2L * sz[0] * sz[1];
    if (ntri > max_triangles) break;
    cases.emplace_back();
    Case& C = cases.back();
    C.ntri = ntri;
    std::snprintf(C.grid, sizeof C.grid, "%dx%d", sz[0], sz[1]);
    C.scene.terrain = bench::rough_terrain(sz[0], sz[1], dl, 0.15, 2.0, 0.6);
    for (int k = 0; k < side * side; ++k) {
      Block b;
      b.name = "b" + std::to_string(k);
      b.shape = cube;
      C.scene.blocks.push_back(b);
    }
    const auto tb = bench::Clock::now();
    const std::clock_t cb = std::clock();
    C.det = std::make_unique<ContactDetector>(C.scene);
    C.build_s = bench::seconds_since(tb);
    C.build_cpu_s = static_cast<double>(std::clock() - cb) / CLOCKS_PER_SEC;
    C.rss = bench::peak_rss_mib();
    C.terrain_mib = static_cast<double>(C.det->terrain_bytes()) / (1 << 20);
    const double ctl = C.det->default_ctl();
    const Terrain& T = *C.scene.terrain;
    for (const Pose& p : poses) {
      const double h = 0.5 * edge;
      auto z = [&](double dx, double dy) { return bench::surface_z(T, p.c.x() + dx, p.c.y() + dy); };
      const double gx = (z(h, h) + z(h, -h) - z(-h, h) - z(-h, -h)) / (4 * h) + p.tx;
      const double gy = (z(h, h) + z(-h, h) - z(h, -h) - z(-h, -h)) / (4 * h) + p.ty;
      const Mat3 R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), Vec3(-gx, -gy, 1).normalized())
                         .toRotationMatrix() *
                     Eigen::AngleAxisd(p.yaw, Vec3::UnitZ()).toRotationMatrix();
      Polyhedron q = cube;
      for (Vec3& v : q.vertices) v = R * v + p.c;
      const double gap = bench::lowest_gap(T, q);
      for (Vec3& v : q.vertices) v.z() += p.target * ctl - gap;
      C.cur.push_back(q);
    }
  }
  // Fast detection, in rounds over the OBT sizes (so that load changes hit every size alike).
  const DetectionSettings set;
  for (int round = 0; round < rounds; ++round)
    for (Case& C : cases) {
      std::vector<ContactGeometry> out = C.det->detect(C.cur, set);  // warm-up
      std::vector<double> t;
      const auto start = bench::Clock::now();
      while (t.size() < 50 || bench::seconds_since(start) < min_seconds / rounds) {
        const auto t0 = bench::Clock::now();
        out = C.det->detect(C.cur, set);
        t.push_back(bench::seconds_since(t0));
      }
      C.hot.insert(C.hot.end(), t.begin(), t.end());
      for (int k = 0; k < 40; ++k) {
        bench::evict_caches();
        const auto t0 = bench::Clock::now();
        out = C.det->detect(C.cur, set);
        C.cold.push_back(bench::seconds_since(t0));
      }
      C.contacts = out.size();
    }
  // Plain search, and the feature-for-feature check.
  for (Case& C : cases) {
    std::vector<ContactGeometry> fast = C.det->detect(C.cur, set), plain;
    const auto t1 = bench::Clock::now();
    plain = C.det->detect_plain(C.cur, set);
    const double first_plain = bench::seconds_since(t1);
    if (first_plain > 2.0) {  // estimate from few calls
      std::vector<double> t = {first_plain};
      for (int r = 0; r < (first_plain > 10.0 ? 0 : 2); ++r) {
        const auto t0 = bench::Clock::now();
        plain = C.det->detect_plain(C.cur, set);
        t.push_back(bench::seconds_since(t0));
      }
      std::sort(t.begin(), t.end());
      C.plain.median = t[t.size() / 2];
      C.plain.min = t.front();
      C.plain.reps = static_cast<int>(t.size());
    } else {
      C.plain = bench::time_calls([&] { plain = C.det->detect_plain(C.cur, set); }, 3, plain_budget, 100000);
    }
    C.agree = same_contacts(fast, plain);
  }
  auto med = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  auto mn = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
  std::printf("%10s %10s %8s %8s %8s %9s %8s | %11s %11s %6s | %11s %11s %5s | %12s %12s %5s | %10s %6s\n", "triangles",
              "grid", "build_s", "cpu_s", "rss_MiB", "obt_MiB", "contacts", "fast_med_ms", "fast_min_ms", "calls", "cold_med_ms",
              "cold_min_ms", "calls", "plain_med_ms", "plain_min_ms", "calls", "plain/fast", "agree");
  bool all_agree = true;
  for (const Case& C : cases) {
    all_agree = all_agree && C.agree;
    std::printf("%10ld %10s %8.2f %8.2f %8.0f %9.1f %8zu | %11.4f %11.4f %6zu | %11.4f %11.4f %5zu | %12.3f %12.3f %5d | %10.0f %6s\n",
                C.ntri, C.grid, C.build_s, C.build_cpu_s, C.rss, C.terrain_mib, C.contacts, 1e3 * med(C.hot), 1e3 * mn(C.hot), C.hot.size(),
                1e3 * med(C.cold), 1e3 * mn(C.cold), C.cold.size(), 1e3 * C.plain.median, 1e3 * C.plain.min,
                C.plain.reps, C.plain.median / med(C.hot), C.agree ? "yes" : "NO");
  }
  const Case &A = cases.front(), &B = cases.back();
  std::printf("fast detect, %ld / %ld triangles: hot median %.3f, hot min %.3f, cold-cache median %.3f (target <= 1.2)\n",
              B.ntri, A.ntri, med(B.hot) / med(A.hot), mn(B.hot) / mn(A.hot), med(B.cold) / med(A.cold));
  std::printf("fast == plain feature for feature on every OBT: %s; load average %s\n", all_agree ? "yes" : "NO",
              bench::load_average().c_str());
  return all_agree ? 0 : 1;
}
