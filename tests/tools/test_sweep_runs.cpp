// Hazard sweeps through Makefile.pipeline (docs/sweep.md), slow: a real single-node Slurm cluster
// (scripts/slurm-local.sh: munged, slurmctld, slurmd on this machine) runs paper-simple's 20
// scenarios as a job array and its merged maps equal those of make -j2; an array killed halfway and
// submitted again runs only the missing scenarios; and the probability map of a slide whose
// critical friction is known in closed form. These tests FAIL when Slurm is missing.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <signal.h>

#include <gdal_priv.h>

#include "../tool_test_util.h"

namespace fs = std::filesystem;

namespace {

struct Shell {
  int code = -1;
  std::string out;
};

Shell sh(const std::string& cmd, const fs::path& scratch) {
  const fs::path o = scratch / "sh.out";
  const int st = std::system(("cd '" + std::string(DDA_SOURCE_DIR) + "' && { " + cmd + " ; } > '" + o.string() + "' 2>&1").c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, dda_test::file_content(o)};
}

// A Slurm cluster of this machine for the life of the test; stopped (its daemons only) at the end.
struct LocalSlurm {
  fs::path dir, scratch;
  std::string env;  // "SLURM_CONF=... " for the commands
  std::string port;
  explicit LocalSlurm(const fs::path& d, const fs::path& s) : dir(d), scratch(s) {
    // ports of its own per test process (two tests may run at once)
    port = "SLURM_LOCAL_PORT=" + std::to_string(20000 + 2 * (::getpid() % 10000)) + " ";
    const Shell r = sh(port + "sh scripts/slurm-local.sh start '" + dir.string() + "'", scratch);
    INFO(r.out);
    REQUIRE(r.code == 0);  // no Slurm (slurm-wlm, munge) is a failure, not a skip
    env = "SLURM_CONF='" + (dir / "slurm.conf").string() + "' ";
  }
  ~LocalSlurm() { stop(); }
  // stops its daemons by their pid files in `dir` (call it before removing the scratch folder);
  // true when none of the three is left running
  bool stop() {
    if (stopped) return true;
    stopped = true;
    std::vector<pid_t> pids;
    for (const char* f : {"slurmd.pid", "slurmctld.pid", "munged.pid"})
      if (fs::exists(dir / f)) pids.push_back(static_cast<pid_t>(std::stol(dda_test::file_content(dir / f))));
    std::system(("cd '" + std::string(DDA_SOURCE_DIR) + "' && sh scripts/slurm-local.sh stop '" + dir.string() + "' > /dev/null 2>&1").c_str());
    bool gone = pids.size() == 3;
    for (pid_t p : pids) gone = gone && ::kill(p, 0) != 0;
    return gone;
  }
  bool stopped = false;
  // waits until Slurm has no job left (at most `seconds`)
  bool wait_idle(int seconds) const {
    for (int i = 0; i < seconds * 2; ++i) {
      const Shell q = sh(env + "squeue -h -o %i", scratch);
      if (q.code == 0 && q.out.find_first_not_of(" \n") == std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    return false;
  }
};

std::string make_cmd(const fs::path& out, const std::string& extra) {
  return "make -s -f Makefile.pipeline SITE=samples/paper-simple BIN='" + std::string(DDA_BIN_DIR) + "' OUT='" +
         out.string() + "' " + extra;
}

std::set<std::string> done_ids(const fs::path& runs) {
  std::set<std::string> s;
  if (fs::exists(runs))
    for (const auto& e : fs::directory_iterator(runs))
      if (fs::exists(e.path() / "done")) s.insert(e.path().filename().string());
  return s;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::vector<std::string> v;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) v.push_back(l);
  return v;
}

// The merged maps of two sweeps: the same files, byte for byte.
void check_same_maps(const fs::path& a, const fs::path& b) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    const std::string f = e.path().filename().string();
    if (e.path().extension() != ".tif" && f != "distribution.csv") continue;
    INFO(f);
    REQUIRE(fs::exists(b / f));
    CHECK(dda_test::file_content(e.path()) == dda_test::file_content(b / f));
    ++n;
  }
  CHECK(n == 8);  // reach + 2 thickness + 2 speed + 2 pressure maps + distribution.csv
}

}  // namespace

TEST_CASE("sweep: 20 paper-simple scenarios as a Slurm job array on a local cluster merge into the maps of make -j2",
          "[slow][sweep]") {
  const fs::path d = dda_test::scratch_dir("sweep_slurm");
  const Shell local = sh(make_cmd(d / "local", "-j2 sweep"), d);
  INFO(local.out);
  REQUIRE(local.code == 0);
  REQUIRE(done_ids(d / "local/sweep/runs").size() == 20);

  LocalSlurm slurm(d / "slurm", d);
  const Shell sub = sh(slurm.env + make_cmd(d / "batch", "SCHEDULER=slurm SWEEP_THROTTLE=2 sweep"), d);
  INFO(sub.out);
  REQUIRE(sub.code == 0);
  CHECK(sub.out.find("sweep: 20 scenarios as array job") != std::string::npos);
  REQUIRE(slurm.wait_idle(900));
  const fs::path sl = d / "batch/sweep/slurm";
  size_t tasks = 0;
  for (const auto& e : fs::directory_iterator(sl)) tasks += e.path().filename().string().rfind("task-", 0) == 0;
  CHECK(tasks == 20);  // one task a scenario (SWEEP_CHUNK 1)
  REQUIRE(fs::exists(d / "batch/sweep/merged/merge.json"));
  CHECK(dda_test::file_content(d / "local/sweep/scenarios.csv") == dda_test::file_content(d / "batch/sweep/scenarios.csv"));
  check_same_maps(d / "local/sweep/merged", d / "batch/sweep/merged");
  CHECK(slurm.stop());  // munged, slurmctld and slurmd of this test are gone
  fs::remove_all(d);
}

TEST_CASE("sweep: a Slurm array killed halfway and submitted again runs only the missing scenarios", "[slow][sweep]") {
  const fs::path d = dda_test::scratch_dir("sweep_resume");
  LocalSlurm slurm(d / "slurm", d);
  const fs::path runs = d / "batch/sweep/runs", sl = d / "batch/sweep/slurm";
  Shell sub = sh(slurm.env + make_cmd(d / "batch", "SCHEDULER=slurm SWEEP_THROTTLE=1 sweep"), d);
  INFO(sub.out);
  REQUIRE(sub.code == 0);
  // kill the array (and its merge) once about half the scenarios are done
  for (int i = 0; i < 1200 && done_ids(runs).size() < 10; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(250));
  REQUIRE(done_ids(runs).size() >= 10);
  const std::vector<std::string> jobs = lines_of(sl / "jobs.txt");
  REQUIRE(jobs.size() == 1);
  std::istringstream js(jobs[0]);
  std::string array, merge;
  js >> array >> merge;  // array=ID merge=ID
  REQUIRE(sh(slurm.env + "scancel " + array.substr(6) + " " + merge.substr(6), d).code == 0);
  REQUIRE(slurm.wait_idle(120));
  const std::set<std::string> first = done_ids(runs);
  INFO(first.size() << " scenarios done when the array was killed");
  REQUIRE(first.size() < 20);
  CHECK(!fs::exists(d / "batch/sweep/merged"));
  std::map<std::string, fs::file_time_type> stamp;
  for (const std::string& id : first) stamp[id] = fs::last_write_time(runs / id / "results.ddr");

  // again, in chunks of 3 scenarios a task
  size_t tasks_before = 0;
  for (const auto& e : fs::directory_iterator(sl)) tasks_before += e.path().filename().string().rfind("task-", 0) == 0;
  sub = sh(slurm.env + make_cmd(d / "batch", "SCHEDULER=slurm SWEEP_THROTTLE=2 SWEEP_CHUNK=3 sweep"), d);
  REQUIRE(sub.code == 0);
  const size_t missing = 20 - first.size();
  CHECK(sub.out.find("sweep: " + std::to_string(missing) + " scenarios as array job") != std::string::npos);
  REQUIRE(slurm.wait_idle(900));
  REQUIRE(lines_of(sl / "jobs.txt").size() == 2);
  // the second submission's list: exactly the scenarios that were not done
  std::istringstream js2(lines_of(sl / "jobs.txt")[1]);
  std::string a2, m2, todo;
  js2 >> a2 >> m2 >> todo;
  const std::vector<std::string> second = lines_of(todo.substr(5));
  CHECK(second.size() == 20 - first.size());
  for (const std::string& id : second) CHECK(first.count(id) == 0);
  CHECK(done_ids(runs).size() == 20);
  size_t tasks_after = 0;
  for (const auto& e : fs::directory_iterator(sl)) tasks_after += e.path().filename().string().rfind("task-", 0) == 0;
  CHECK(tasks_after - tasks_before == (missing + 2) / 3);
  for (const auto& [id, t] : stamp) {
    INFO(id);
    CHECK(fs::last_write_time(runs / id / "results.ddr") == t);  // not run again
  }
  CHECK(fs::exists(d / "batch/sweep/merged/probability_reach.tif"));
  const Shell status = sh(make_cmd(d / "batch", "sweep-status"), d);
  CHECK(status.out.find("sweep: 20 of 20 scenarios done, 0 failed") != std::string::npos);
  CHECK(slurm.stop());  // munged, slurmctld and slurmd of this test are gone
  fs::remove_all(d);
}

TEST_CASE("sweep: the probability that a block on a 30 degree plane reaches a cell 1 m below it is the share of "
          "frictions below the closed-form critical angle, within the Latin hypercube's 1/N",
          "[slow][sweep]") {
  // A 1 m x 1 m x 1 m column standing on a plane dipping 30 degrees east; friction phi ~ U(7, 47) deg.
  // From rest it slides s = 1/2 g (sin 30 - cos 30 tan phi) t^2 along the slope; its front edge
  // (x = 1002) passes x = 1003 (1 m in plan, s = 1/cos 30) within 2 s iff
  // tan phi < (sin 30 - 2 s / (g t^2)) / cos 30: phi < 26.99 deg, a share of (26.99 - 7) / 40 = 0.4999.
  const fs::path d = dda_test::scratch_dir("sweep_known");
  {
    std::ofstream dem(d / "dem.asc");
    dem << "ncols 14\nnrows 5\nxllcorner 999.5\nyllcorner 4999.5\ncellsize 1\nNODATA_value -9999\n";
    for (int r = 0; r < 5; ++r) {
      for (int c = 0; c < 14; ++c) dem << (c ? " " : "") << 10 - c * std::tan(M_PI / 6);
      dem << "\n";
    }
  }
  std::ofstream(d / "run.ctl") << "time_step 1e-3\nend_time 2\noutput_interval 100\n";
  std::ofstream(d / "plane.mk") << "DEM_SRC := " << (d / "dem.asc").string() << "\nASC2OBJ_OPTS := --base-depth 2\n"
                                << "OBJ2BLK_OPTS := --default-material 2000,1e9,0.3 --friction-angle 30 --cohesion 0 "
                                   "--normal-stiffness 1e9\n"
                                << "CUTBLOCKS_OPTS := --source 1001.2 5001.2 1001.8 5001.8 --depth 1 --rim-fraction 1 "
                                   "--on-top --material rock --material-values 2000,1e9,0.3\n"
                                << "RUN_CTL := " << (d / "run.ctl").string() << "\n";
  std::ofstream(d / "plane.sweep") << "method lhs\nscenarios 20\nseed 11\n"
                                   << "param friction obj2blk --friction-angle uniform 7 47\n";
  const double phi_crit =
      std::atan((0.5 - 2 * (1 / std::cos(M_PI / 6)) / (9.81 * 4)) / std::cos(M_PI / 6)) * 180 / M_PI;
  const double share = (phi_crit - 7) / 40;
  REQUIRE(share == Approx(0.4999).margin(1e-4));
  const Shell r = sh("make -s -f Makefile.pipeline SITE='" + (d / "plane").string() + "' SITE_MK='" +
                         (d / "plane.mk").string() + "' SWEEP_FILE='" + (d / "plane.sweep").string() + "' BIN='" +
                         DDA_BIN_DIR + "' OUT='" + (d / "out").string() + "' -j2 sweep",
                     d);
  INFO(r.out);
  REQUIRE(r.code == 0);

  GDALAllRegister();
  std::unique_ptr<GDALDataset> ds(
      GDALDataset::Open((d / "out/sweep/merged/probability_reach.tif").string().c_str(), GDAL_OF_RASTER));
  REQUIRE(ds);
  double gt[6];
  ds->GetGeoTransform(gt);
  auto p_at = [&](double x, double y) {
    double v = -1;
    const int col = int(std::floor((x - gt[0]) / gt[1])), row = int(std::floor((y - gt[3]) / gt[5]));
    REQUIRE(ds->GetRasterBand(1)->RasterIO(GF_Read, col, row, 1, 1, &v, 1, 1, GDT_Float64, 0, 0) == CE_None);
    return v;
  };
  // the marked cell: the raster pixel just east of x = 1003 (entered once the front passes it)
  const double p = p_at(1003.05, 5001.6);
  // each of the 20 strata of phi is 2 deg wide: the count below phi_crit is within 1 of 20 x share;
  // 1/80 more for the simulation's error in the critical angle (0.5 deg)
  CHECK(std::abs(p - share) <= 1.0 / 20 + 1.0 / 80);
  CHECK(p_at(1001.5, 5001.5) == 1);  // the source: always
  CHECK(p_at(1000.2, 5001.5) == 0);  // upslope: never
  // the joined table: each run's travel against the closed form (plan travel of the centre of mass
  // s cos 30 while it slides, none once friction holds)
  std::ifstream joined(d / "out/sweep/merged/scenarios_results.csv");
  std::string line;
  std::getline(joined, line);
  REQUIRE(line.rfind("scenario,friction,status,", 0) == 0);
  int col = 0, below = 0, rows = 0;
  {
    std::istringstream h(line);
    for (std::string f; std::getline(h, f, ',') && f != "com_horizontal_travel_m";) ++col;
  }
  while (std::getline(joined, line)) {
    std::vector<std::string> f;
    std::istringstream l(line);
    for (std::string x; std::getline(l, x, ',');) f.push_back(x);
    REQUIRE(f.size() > size_t(col));
    const double phi = std::stod(f[1]), travel = std::stod(f[col]);
    const double a = 9.81 * (0.5 - std::cos(M_PI / 6) * std::tan(phi * M_PI / 180));
    const double expect = a > 0 ? 0.5 * a * 4 * std::cos(M_PI / 6) : 0;
    INFO("friction " << phi << " deg: travel " << travel << " m, closed form " << expect << " m");
    CHECK(travel == Approx(expect).epsilon(0.02).margin(1e-3));
    below += phi < phi_crit;
    ++rows;
  }
  CHECK(rows == 20);
  CHECK(p == Approx(below / 20.0));  // the map's share is the share of frictions below the critical angle
  fs::remove_all(d);
}

TEST_CASE("sweep: a scenario that fails keeps its log and is listed by sweep-status, and make -k runs the others",
          "[sweep]") {
  const fs::path d = dda_test::scratch_dir("sweep_fail");
  // two of the four LHS draws of this choice give obj2blk a friction angle it cannot read
  std::ofstream(d / "f.sweep") << "scenarios 4\nseed 3\nparam friction obj2blk --friction-angle choice 12 steep\n";
  std::ofstream(d / "short.ctl") << "time_step 5e-4\nsteps 100\ngravity -9.8\noff_terrain continue\n";
  const std::string vars = "SWEEP_FILE='" + (d / "f.sweep").string() + "' RUN_CTL='" + (d / "short.ctl").string() + "'";
  const Shell r = sh(make_cmd(d / "out", vars + " -k sweep"), d);
  CHECK(r.code != 0);
  CHECK(r.out.find("failed in obj2blk (log: ") != std::string::npos);
  const fs::path runs = d / "out/sweep/runs";
  int failed = 0;
  for (const auto& e : fs::directory_iterator(runs)) {
    const std::string args = dda_test::file_content(e.path() / "obj2blk.args");
    const bool bad = args.find("steep") != std::string::npos;
    INFO(e.path().filename().string());
    CHECK(fs::exists(e.path() / "done") == !bad);
    if (bad) {
      ++failed;
      CHECK(dda_test::file_content(e.path() / "log").find("obj2blk: ") != std::string::npos);
    }
  }
  CHECK(failed == 2);
  const Shell st = sh(make_cmd(d / "out", vars + " sweep-status"), d);
  CHECK(st.out.find("sweep: 2 of 4 scenarios done, 2 failed or unfinished, 0 not run") != std::string::npos);
  CHECK(st.out.find("failed or unfinished: s000") != std::string::npos);
  // the merge refuses to pretend; --allow-missing merges the two done ones
  CHECK(sh(make_cmd(d / "out", vars + " sweep-merge"), d).code != 0);
  const Shell m = sh(make_cmd(d / "out", vars + " SWEEP_MERGE_OPTS='--allow-missing --no-png' sweep-merge"), d);
  INFO(m.out);
  CHECK(m.code == 0);
  CHECK(m.out.find("merged 2 of 4 scenarios (2 left out)") != std::string::npos);
  fs::remove_all(d);
}
