// Many-block landslides: Simulation::step() time, steps/s and peak memory for 36 ... 3000 blocks.
// Scene: a loose square array of 8 m boxes, 8.4 m apart (0.4 m gaps = the contact tolerance), each
// tilted to the smooth slope under it and lifted until its lowest point is 1 mm above a large
// inclined rough OBT (1000 m x 1000 m, 5 m cells = 80,000 top triangles, slope 0.2 with 1 m waves
// and 5 cm noise). Table 2: rho 2500 kg/m^3, E 5 GPa, nu 0.3, c 0,
// phi 15 deg, k 2e10 N/m, dt 2e-4 s fixed, solver cg, gravity -9.8.
//
// Every block count runs in its own child process, so peak memory (ru_maxrss from wait4) is that
// case's own. Simulation exposes no timing split, so:
//  - detection and record matching are timed inside the run by wrapping the default contact hooks
//    (sim/contacts.h default_contact_hooks) in timers: exactly the calls step() makes;
//  - assembly and solve are timed after the run by calling assemble() (sim/step.h) and a fresh
//    Solver (cg) on the final state and contacts, one open-close iteration each, median of repeats;
//  - "other" = step time - detection - matching - mean open-close iterations x (assembly + solve):
//    contact state updates, dt checks, geometry/stress update.
//
// Usage: many_blocks_bench [--steps N] [--validate-max N] [counts ...]   (default 200 steps; 36 300 1000 3000)
//   --validate-max: also time validate_scene_for_run (the start-of-run check dda-run makes) for counts
//                   up to N (default 300; it tests every block vertex against the whole terrain)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "util/heap.h"
#include "util/parallel.h"
#include "bench_util.h"
#include "sim/contacts.h"
#include "sim/simulation.h"
#include "sim/step.h"
#include "sim/validate_run.h"
#include "solve/block_system.h"

using namespace dda;

namespace {

struct Result {
  int blocks = 0;
  long steps = 0;
  double setup_s = 0, validate_s = -1, run_s = 0;
  double run_cpu_s = 0;  // CPU seconds of the run loop, all threads (getrusage)
  double detect_s = 0, match_s = 0;  // totals over the run
  double assemble_s = 0, solve_s = 0;  // one open-close iteration on the final state
  double mean_oc = 0;
  int max_oc = 0;
  long cuts = 0, forced = 0;
  char cut_reasons[48] = {0};  // of the first step with a cut
  double contacts_mean = 0;
  int contacts_last = 0, closed_last = 0;
  double drop = 0;  // mean centroid displacement at the end (m)
  int cg_iters = 0;
  bool ok = false;
  char error[200] = {0};
};

Scene make_scene(int n) {
  Scene s;
  s.materials.push_back({"rock", 2500, 5e9, 0.3});
  s.contact.friction_angle_deg = 15;
  s.contact.cohesion = 0;
  s.contact.normal_stiffness = 2e10;
  s.contact.shear_stiffness = 0;
  const double slope = 0.2, wave = 1.0;
  s.terrain = bench::rough_terrain(200, 200, 5.0, slope, wave, 0.05);
  const Terrain& T = *s.terrain;
  const double edge = 8.0, spacing = 8.4;
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const Polyhedron box = bench::centred_box(edge, edge, edge);
  for (int k = 0; k < n; ++k) {
    Block b;
    b.name = "b" + std::to_string(k);
    b.material = 0;
    const Vec3 c((k % side - (side - 1) / 2.0) * spacing, (k / side - (side - 1) / 2.0) * spacing, 0);
    // Tilted to the smooth part of the slope at its centre (neighbours tilt alike: no overlaps).
    const double gx = slope + wave / 23.0 * std::cos(c.x() / 23.0) * std::cos(c.y() / 17.0);
    const double gy = -wave / 17.0 * std::sin(c.x() / 23.0) * std::sin(c.y() / 17.0);
    const Vec3 nrm = Vec3(-gx, -gy, 1).normalized();
    const Mat3 R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), nrm).toRotationMatrix();
    b.shape = box;
    for (Vec3& v : b.shape.vertices) v = R * v + c;
    // Lift so that no block corner is below the terrain and no terrain vertex is inside the block:
    // the lowest point touches 1 mm away.
    for (int pass = 0; pass < 3; ++pass) {
      double need = -bench::lowest_gap(T, b.shape);  // > 0: a corner is below the terrain
      Vec3 bottom = Vec3::Zero();
      for (int v = 0; v < 4; ++v) bottom += 0.25 * b.shape.vertices[v];
      const ObtGrid& g = T.grid;
      const int c0 = std::max(0, static_cast<int>((c.x() - edge - g.x0) / g.cell_size));
      const int r0 = std::max(0, static_cast<int>((c.y() - edge - g.y0) / g.cell_size));
      for (int cc = c0; cc <= std::min(g.ncols, c0 + static_cast<int>(2 * edge / g.cell_size) + 1); ++cc)
        for (int rr = r0; rr <= std::min(g.nrows, r0 + static_cast<int>(2 * edge / g.cell_size) + 1); ++rr) {
          const Vec3 tv(g.vertex_x(cc), g.vertex_y(rr), T.z[g.vertex_id(cc, rr)]);
          const Vec3 local = R.transpose() * (tv - bottom);
          if (std::abs(local.x()) <= 0.5 * edge && std::abs(local.y()) <= 0.5 * edge && local.z() > -0.5)
            need = std::max(need, local.z() / nrm.z());  // vertical lift that clears it
        }
      if (pass == 0 || need > -1e-3)
        for (Vec3& v : b.shape.vertices) v.z() += need + 1e-3;
    }
    s.blocks.push_back(b);
  }
  return s;
}

double process_cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec + 1e-6 * ru.ru_stime.tv_usec;
}

Result run_case(int n, long steps, int validate_max, int threads) {
  Result r;
  r.blocks = n;
  const auto t0 = bench::Clock::now();
  const Scene scene = make_scene(n);
  RunControl rc;
  rc.time_step_rule = TimeStepRule::Fixed;
  rc.time_step = 2e-4;
  rc.steps = steps;
  rc.gravity = Vec3(0, 0, -9.8);
  rc.dynamic_ratio = 1;
  rc.open_close_limit = 6;
  rc.solver = SolverChoice::BlockJacobiCG;
  rc.threads = threads;
  if (n <= validate_max) {
    const auto tv = bench::Clock::now();
    validate_scene_for_run(scene, rc, "many_blocks");
    r.validate_s = bench::seconds_since(tv);
  }
  ContactHooks hooks = default_contact_hooks(scene, rc.max_displacement_ratio, resolve_threads(threads));
  double det_s = 0, match_s = 0;
  ContactFinder finder = [&](const std::vector<Polyhedron>& shapes, const std::vector<double>& ctl,
                             std::vector<ContactGeometry>& out) {
    const auto t = bench::Clock::now();
    hooks.finder(shapes, ctl, out);
    det_s += bench::seconds_since(t);
  };
  RecordMatcher matcher = [&](const std::vector<ContactRecord>& prev, const std::vector<ContactGeometry>& cur,
                              double tol, std::vector<ContactRecord>& out) {
    const auto t = bench::Clock::now();
    hooks.matcher(prev, cur, tol, out);
    match_s += bench::seconds_since(t);
  };
  Simulation sim(scene, rc, finder, matcher);
  r.setup_s = bench::seconds_since(t0);
  // The start-of-run equilibrium (in the constructor) detects and matches too: the per-step
  // figures count the run's steps only (before, they held the settle's work: det_ms above ms/step).
  det_s = match_s = 0;
  const auto tr = bench::Clock::now();
  const double cpu0 = process_cpu_seconds();
  long oc = 0, contacts = 0;
  while (!sim.finished()) {
    const StepReport rep = sim.step();
    oc += rep.open_close;
    r.max_oc = std::max(r.max_oc, rep.open_close);
    r.cuts += rep.cuts;
    r.forced += rep.forced;
    if (rep.cuts > 0 && !r.cut_reasons[0])
      std::snprintf(r.cut_reasons, sizeof r.cut_reasons, "step %ld: %s", rep.step, rep.cut_reasons.c_str());
    contacts += rep.open + rep.locked + rep.sliding;
    r.contacts_last = rep.open + rep.locked + rep.sliding;
    r.closed_last = rep.locked + rep.sliding;
  }
  r.run_s = bench::seconds_since(tr);
  r.run_cpu_s = process_cpu_seconds() - cpu0;
  r.steps = sim.steps_done();
  r.detect_s = det_s;
  r.match_s = match_s;
  r.mean_oc = static_cast<double>(oc) / std::max(1L, r.steps);
  r.contacts_mean = static_cast<double>(contacts) / std::max(1L, r.steps);
  for (const BlockState& b : sim.blocks()) r.drop += (b.mass.centroid - b.initial_centroid).norm();
  r.drop /= n;
  // One open-close iteration (assemble + solve) on the final state.
  std::vector<double> ta, ts;
  for (int rep = 0; rep < 7; ++rep) {
    BlockSystem sys;
    auto t = bench::Clock::now();
    assemble(sys, sim.blocks(), sim.contacts(), start_trials(sim.contacts(), sim.params()), {}, {}, sim.params(),
             rc.time_step);
    ta.push_back(bench::seconds_since(t));
    Solver solver(SolverKind::BlockJacobiCG, rc.cg_tolerance);
    SolveStats st;
    t = bench::Clock::now();
    const Eigen::VectorXd D = solver.solve(sys, &st);
    ts.push_back(bench::seconds_since(t));
    r.cg_iters = st.cg_iterations;
    if (D.size() != 12 * n) throw std::runtime_error("solve: wrong size");
  }
  std::sort(ta.begin(), ta.end());
  std::sort(ts.begin(), ts.end());
  r.assemble_s = ta[ta.size() / 2];
  r.solve_s = ts[ts.size() / 2];
  r.ok = true;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  dda::keep_freed_heap();  // as dda-run does
  long steps = 200;
  int validate_max = 300;
  int threads = 0;
  std::vector<int> counts;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--steps" && a + 1 < argc) steps = std::atol(argv[++a]);
    else if (s == "--validate-max" && a + 1 < argc) validate_max = std::atoi(argv[++a]);
    else if (s == "--threads" && a + 1 < argc) threads = std::atoi(argv[++a]);
    else if (!s.empty() && s[0] != '-' && std::atoi(s.c_str()) > 0) counts.push_back(std::atoi(s.c_str()));
    else {
      std::fprintf(stderr, "usage: many_blocks_bench [--steps N] [--validate-max N] [--threads N] [counts ...]\n");
      return 2;
    }
  }
  if (counts.empty()) counts = {36, 300, 1000, 3000};
  std::printf("many_blocks_bench: 8 m boxes 8.4 m apart, tilted to the slope, 1 mm above a 1000 m x 1000 m OBT "
              "(5 m cells, 80000 triangles, slope 0.2, 1 m waves, 5 cm noise); Table 2 materials, dt 2e-4 s, cg; %ld steps per case; %d threads; load average %s\n",
              steps, resolve_threads(threads), bench::load_average().c_str());
  std::printf("%6s %9s %9s %9s | %9s %8s | %8s %8s %8s %8s %8s | %6s %5s %5s %8s %8s | %8s %8s\n", "blocks",
              "setup_s", "valid_s", "run_s", "ms/step", "steps/s", "det_ms", "match_ms", "asm_ms", "solve_ms",
              "other_ms", "oc", "oc_mx", "cuts", "contacts", "closed", "peak_MiB", "drop_mm");
  bool all_ok = true;
  std::vector<std::pair<int, double>> rates;  // blocks, steps/s
  for (int n : counts) {
    std::fflush(stdout);
    int fd[2];
    if (pipe(fd) != 0) return 1;
    const pid_t pid = fork();
    if (pid == 0) {
      close(fd[0]);
      Result r;
      try {
        r = run_case(n, steps, validate_max, threads);
      } catch (const std::exception& e) {
        r.blocks = n;
        std::snprintf(r.error, sizeof r.error, "%s", e.what());
      }
      const ssize_t w = write(fd[1], &r, sizeof r);
      _exit(w == static_cast<ssize_t>(sizeof r) ? 0 : 1);
    }
    close(fd[1]);
    Result r;
    const ssize_t got = read(fd[0], &r, sizeof r);
    close(fd[0]);
    int status = 0;
    rusage ru{};
    wait4(pid, &status, 0, &ru);
    if (got != static_cast<ssize_t>(sizeof r) || !r.ok) {
      std::printf("%6d  failed: %s\n", n, got == static_cast<ssize_t>(sizeof r) ? r.error : "child died");
      all_ok = false;
      continue;
    }
    const double per = r.run_s / r.steps;
    const double det = r.detect_s / r.steps, mat = r.match_s / r.steps;
    const double other = per - det - mat - r.mean_oc * (r.assemble_s + r.solve_s);
    std::printf("%6d %9.2f %9.2f %9.2f | %9.2f %8.1f | %8.2f %8.2f %8.2f %8.2f %8.2f | %6.2f %5d %5ld %8.0f %8d | %8.0f "
                "%8.2f\n",
                n, r.setup_s, r.validate_s, r.run_s, 1e3 * per, 1 / per, 1e3 * det, 1e3 * mat, 1e3 * r.assemble_s,
                1e3 * r.solve_s, 1e3 * other, r.mean_oc, r.max_oc, r.cuts, r.contacts_mean, r.closed_last,
                ru.ru_maxrss / 1024.0, 1e3 * r.drop);
    const double cpu = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec + 1e-6 * ru.ru_stime.tv_usec;
    std::printf("       %d blocks: run %.2f s wall, %.2f s CPU (all threads): %.1f steps per CPU second, "
                "wall/CPU %.2f; CPU %.2f s for the whole case; load average %s\n",
                n, r.run_s, r.run_cpu_s, r.steps / r.run_cpu_s, r.run_s / r.run_cpu_s, cpu, bench::load_average().c_str());
    rates.emplace_back(n, 1 / per);
    if (r.cuts > 0 || r.forced > 0)
      std::printf("       %d blocks: %ld dt cuts, %ld forced steps, first cut at %s\n", n, r.cuts, r.forced, r.cut_reasons);
    if (n == 1000)
      std::printf("       1000 blocks: %.1f steps/s (target >= 50), peak %.0f MiB (target < 2048)\n", 1 / per,
                  ru.ru_maxrss / 1024.0);
  }
  for (size_t k = 1; k < rates.size(); ++k)
    std::printf("growth %d -> %d blocks: steps/s ~ blocks^%.3f\n", rates[k - 1].first, rates[k].first,
                std::log(rates[k].second / rates[k - 1].second) /
                    std::log(static_cast<double>(rates[k].first) / rates[k - 1].first));
  if (rates.size() > 2)
    std::printf("growth %d -> %d blocks: steps/s ~ blocks^%.3f\n", rates.front().first, rates.back().first,
                std::log(rates.back().second / rates.front().second) /
                    std::log(static_cast<double>(rates.back().first) / rates.front().first));
  std::printf("columns: det/match = per step inside the run (wrapped hooks); asm/solve = one open-close iteration on "
              "the final state; oc = mean open-close iterations per step; valid_s = validate_scene_for_run "
              "(-1: skipped); load average %s\n",
              bench::load_average().c_str());
  return all_ok ? 0 : 1;
}
