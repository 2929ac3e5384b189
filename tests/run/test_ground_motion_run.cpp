// [run][ground_motion] A run with run control ground_motion (docs/ground-motion.md): frames carry
// the ground's motion and the work account, dda-post's summary makes motion absolute, and a run
// interrupted at a checkpoint and continued from it is byte-identical to the uninterrupted one.
#include <catch2/catch.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gdal.h>
#include <nlohmann/json.hpp>

#include "io/blk.h"
#include "io/results_reader.h"
#include "post/post_process.h"
#include "run/checkpoint.h"
#include "run/run.h"
#include "../sim_fixtures.h"
#include "../tool_test_util.h"

namespace fs = std::filesystem;
using dda::testing::kPi;
using namespace dda;

namespace {

// Table 1's 1 m cube on a flat OBT of 8 x 8 cells of 0.5 m, phi 20 deg (tan(phi) g = 3.6 m/s^2),
// shaken at 1.2 g horizontally.
Scene cube_scene() {
  Scene s = dda::testing::table1_scene(20);
  s.terrain = dda::testing::make_terrain(8, 8, 0.5, 0, 0, [](double, double) { return 0.0; });
  Block cube{"cube", 0, dda::testing::box(Vec3(1.5, 1.5, 0.0), Vec3(2.5, 2.5, 1.0))};
  s.blocks.push_back(cube);
  return s;
}

void write_record(const fs::path& p) {
  std::ofstream f(p);
  f << "t,ax,ay,az\n";
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.002 * k;
    f << t << "," << 1.2 * std::sin(2 * kPi * t / 0.1) << "," << 0.3 * std::sin(2 * kPi * t / 0.07) << ",0\n";
  }
}

/// The CSV's rows as fields (the header line first).
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    std::vector<std::string> f;
    std::istringstream ls(l);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

/// Largest value of a GeoTIFF's band (NODATA left out).
double raster_max(const std::string& path) {
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen(path.c_str(), GA_ReadOnly);
  REQUIRE(ds);
  const int w = GDALGetRasterXSize(ds), h = GDALGetRasterYSize(ds);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  const double nodata = GDALGetRasterNoDataValue(band, nullptr);
  std::vector<double> z(static_cast<size_t>(w) * h);
  REQUIRE(GDALRasterIO(band, GF_Read, 0, 0, w, h, z.data(), w, h, GDT_Float64, 0, 0) == CE_None);
  GDALClose(ds);
  double m = -1;
  for (double v : z)
    if (v != nodata) m = std::max(m, v);
  return m;
}

/// dda-post of d / "a.ddr" (a run of cube_scene) with the scene, into d / "post" (no VTK, no pictures).
void post_with_scene(const fs::path& d) {
  write_blk_file(cube_scene(), (d / "site.blk").string());
  PostOptions po;
  po.results = (d / "a.ddr").string();
  po.scene = (d / "site.blk").string();
  po.outdir = (d / "post").string();
  po.vtk = po.png = false;
  post_process(po);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

}  // namespace

TEST_CASE("run(): with ground motion, frames give the ground's motion; a restart from a checkpoint is byte-identical",
          "[run][ground_motion]") {
  // Facts: absolute = relative + ground (the frame's ground line); the ground's motion is a
  // function of time and its work account is in the checkpoint, so the continued run repeats
  // the uninterrupted one bit for bit.
  const fs::path d = dda_test::scratch_dir("ground_motion_run");
  write_record(d / "shake.csv");
  const RunControl rc = parse_run_control(
      "time_step 5e-4\nsteps 300\noutput_interval 20\ncheckpoint_interval 50\nground_motion shake.csv units g\n",
      (d / "run.ctl").string());
  const Scene scene = cube_scene();
  {
    ResultsWriter out((d / "a.ddr").string());
    REQUIRE(run(scene, rc, out, RunOptions{}).outcome == RunOutcome::Complete);
  }
  // interrupted after step 123 (a checkpoint there), then continued
  std::atomic<bool> stop{false};
  RunCallbacks cb;
  cb.on_step = [&](const StepReport& r, const Simulation&) {
    if (r.step == 123) stop = true;
  };
  RunOptions opt;
  opt.interrupt = &stop;
  opt.checkpoint_file = (d / "b.ckpt").string();
  {
    ResultsWriter out((d / "b.ddr").string());
    REQUIRE(run(scene, rc, out, opt, cb).outcome == RunOutcome::Interrupted);
  }
  Checkpoint c = read_checkpoint((d / "b.ckpt").string());
  CHECK(c.state.steps == 123);
  CHECK(c.state.ground_work != 0);
  bind_checkpoint(c, scene, 0, rc, "b.ckpt");
  check_results_for_resume(c, (d / "b.ddr").string(), "b.ckpt");
  {
    ResultsWriter out((d / "b.ddr").string(), c.progress.results_bytes);
    RunOptions again;
    again.resume = &c;
    again.checkpoint_file = (d / "b.ckpt").string();
    REQUIRE(run(scene, rc, out, again).outcome == RunOutcome::Complete);
  }
  const std::vector<std::string> la = lines_of(dda_test::file_content(d / "a.ddr")),
                                 lb = lines_of(dda_test::file_content(d / "b.ddr"));
  REQUIRE(la.size() == lb.size());
  for (size_t k = 0; k + 1 < la.size(); ++k) {
    INFO("line " << k + 1);
    REQUIRE(la[k] == lb[k]);
  }
  // the frames: the ground's motion at the frame's time, and the work account in the energy
  const Results res = read_results((d / "a.ddr").string());
  REQUIRE(res.frames.size() == 16);
  const std::vector<GroundMotionRecord>& g = rc.ground_motion;
  for (const ResultsFrame& f : res.frames) {
    REQUIRE(f.has_ground);
    const GroundState s = ground_state(g, f.time);
    CHECK(f.ground.displacement == s.displacement);
    CHECK(f.ground.velocity == s.velocity);
    CHECK(f.ground.acceleration == s.acceleration);
  }
  CHECK(res.frames.back().energy.ground_input != 0);
  // the block slid (1.2 g against tan 20 = 0.36): its relative motion is far from the ground's
  const Vec3 rel = res.frames.back().blocks[0].centroid - res.blocks[0].centroid;
  CHECK(rel.norm() > 1e-3);
  CHECK(res.run_control.find("ground_motion shake.csv units g scale 1 start 0  # csv, 101 samples") !=
        std::string::npos);
  // dda-post's summary: absolute = relative + the ground's, at the last frame
  PostOptions po;
  po.results = (d / "a.ddr").string();
  po.outdir = (d / "post").string();
  po.vtk = po.png = false;
  post_process(po);
  const nlohmann::json s = nlohmann::json::parse(dda_test::file_content(d / "post" / "summary.json"));
  const Vec3 ug = res.frames.back().ground.displacement;
  const nlohmann::json& b = s["blocks"][0];
  for (int k = 0; k < 3; ++k) CHECK(b["absolute_final_displacement"][k].get<double>() == Approx(rel[k] + ug[k]));
  CHECK(b["absolute_max_speed"].get<double>() > 0);
  CHECK(s["overall"]["ground_motion"]["final_displacement"][0].get<double>() == Approx(ug.x()));
  CHECK(s["overall"]["energy_balance"]["ground_input"].get<double>() == Approx(res.frames.back().energy.ground_input));
  fs::remove_all(d);
}

TEST_CASE("run(): stop_at_rest waits for the ground motion to end before it stops a run", "[run][ground_motion]") {
  // Fact: a landslide at rest before the earthquake is not done: the shaking may move it again.
  // The cube slides to a stop at 1 m/s / (g tan 20) = 0.28 s; the record shakes it at 1.2 g from
  // t = 0.6 to 0.8 s, and the run ends at rest after that, not at 0.33 s.
  const fs::path d = dda_test::scratch_dir("ground_motion_rest");
  write_record(d / "shake.csv");
  Scene scene = cube_scene();
  scene.blocks[0].velocity = Vec3(1, 0, 0);
  const RunControl rc = parse_run_control(
      "time_step 5e-4\nend_time 3\nstop_at_rest 1e-3 0.05\nground_motion shake.csv units g start 0.6\n",
      (d / "run.ctl").string());
  RunSummary s;
  {
    ResultsWriter out((d / "a.ddr").string());
    s = run(scene, rc, out, RunOptions{});
  }
  CHECK(s.status.rfind("stopped: at rest", 0) == 0);
  CHECK(s.time > 0.85);
  CHECK(s.time < 2.0);
  fs::remove_all(d);
}

TEST_CASE("run(): without ground motion the results have no ground line and no ground_input", "[run][ground_motion]") {
  // Fact: a run without the key writes what it wrote before the key existed.
  const fs::path d = dda_test::scratch_dir("ground_motion_none");
  const RunControl rc = parse_run_control("time_step 5e-4\nsteps 20\n", (d / "run.ctl").string());
  {
    ResultsWriter out((d / "a.ddr").string());
    REQUIRE(run(cube_scene(), rc, out, RunOptions{}).outcome == RunOutcome::Complete);
  }
  const std::string text = dda_test::file_content(d / "a.ddr");
  CHECK(text.find("\"ground\"") == std::string::npos);
  CHECK(text.find("ground_input") == std::string::npos);
  CHECK(text.find("ground_motion") == std::string::npos);
  // and dda-post writes what it wrote before absolute motion existed: no absolute columns, no
  // ground.csv, no absolute speed map
  post_with_scene(d);
  const std::string csv = dda_test::file_content(d / "post" / "csv" / "blocks.csv");
  CHECK(csv.substr(0, csv.find('\n')) ==
        "time_s,frame,block,x_m,y_m,z_m,dx_m,dy_m,dz_m,displacement_m,horizontal_displacement_m,speed_m_s");
  CHECK_FALSE(fs::exists(d / "post" / "csv" / "ground.csv"));
  CHECK_FALSE(fs::exists(d / "post" / "raster" / "peak_speed_absolute.tif"));
  CHECK(fs::exists(d / "post" / "raster" / "peak_speed.tif"));
  fs::remove_all(d);
}

TEST_CASE("dda-post: with ground motion, blocks.csv, ground.csv and peak_speed_absolute.tif give the absolute motion",
          "[run][ground_motion][post]") {
  // Fact: a block that sticks to the ground moves with it, so its absolute motion is the
  // ground's, known in closed form: a constant 1 m/s^2 along x for 0.2 s (below tan(20) g =
  // 3.6 m/s^2: static friction holds) gives v = t, u = t^2 / 2, then v = 0.2, u = 0.02 + 0.2 (t - 0.2).
  // Relative to the terrain the block stays put (the elastic shear of its contacts: micrometres).
  const fs::path d = dda_test::scratch_dir("ground_motion_post");
  std::ofstream(d / "push.csv") << "t,ax,ay,az\n0,1,0,0\n0.2,1,0,0\n";
  const RunControl rc = parse_run_control("time_step 5e-4\nsteps 600\noutput_interval 20\nground_motion push.csv\n",
                                          (d / "run.ctl").string());
  {
    ResultsWriter out((d / "a.ddr").string());
    REQUIRE(run(cube_scene(), rc, out, RunOptions{}).outcome == RunOutcome::Complete);
  }
  post_with_scene(d);
  auto ground_u = [](double t) { return t <= 0.2 ? 0.5 * t * t : 0.02 + 0.2 * (t - 0.2); };
  auto ground_v = [](double t) { return t <= 0.2 ? t : 0.2; };
  const auto rows = csv_rows(dda_test::file_content(d / "post" / "csv" / "blocks.csv"));
  REQUIRE(rows.size() == 32);  // header + 31 frames of one block
  CHECK(rows[0] == std::vector<std::string>{"time_s", "frame", "block", "x_m", "y_m", "z_m", "dx_m", "dy_m", "dz_m",
                                            "displacement_m", "horizontal_displacement_m", "speed_m_s",
                                            "absolute_dx_m", "absolute_dy_m", "absolute_dz_m",
                                            "absolute_displacement_m", "absolute_horizontal_displacement_m",
                                            "absolute_speed_m_s"});
  for (size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string>& row = rows[k];
    REQUIRE(row.size() == 18);
    const double t = std::stod(row[0]);
    INFO("t = " << t);
    CHECK(std::stod(row[6]) + ground_u(t) == Approx(std::stod(row[12])).margin(1e-12));  // absolute = relative + ground
    CHECK(std::abs(std::stod(row[12]) - ground_u(t)) < 1e-5);                             // = the ground's: it sticks
    CHECK(std::abs(std::stod(row[13])) < 1e-5);
    CHECK(std::abs(std::stod(row[16]) - ground_u(t)) < 1e-5);
    CHECK(std::abs(std::stod(row[17]) - ground_v(t)) < 1e-3);
    CHECK(std::stod(row[11]) < 1e-3);  // relative speed: at rest on the terrain
  }
  // ground.csv: the record's exact integrals at the frames
  const auto g = csv_rows(dda_test::file_content(d / "post" / "csv" / "ground.csv"));
  REQUIRE(g.size() == 32);
  CHECK(g[0][2] == "dx_m");
  for (size_t k = 1; k < g.size(); ++k) {
    const double t = std::stod(g[k][0]);
    CHECK(std::stod(g[k][2]) == Approx(ground_u(t)).margin(1e-12));
    CHECK(std::stod(g[k][5]) == Approx(ground_v(t)).margin(1e-12));
    if (std::abs(t - 0.2) > 1e-9) CHECK(std::stod(g[k][8]) == (t < 0.2 ? 1.0 : 0.0));
  }
  // the maps: the peak absolute speed is the ground's peak velocity 0.2 m/s; relative (dda-run's
  // peaks over every step), only the jolt of the contacts' springs as the push starts (1.8 mm/s)
  CHECK(raster_max((d / "post" / "raster" / "peak_speed_absolute.tif").string()) == Approx(0.2).margin(1e-3));
  CHECK(raster_max((d / "post" / "raster" / "peak_speed.tif").string()) < 0.01);
  const nlohmann::json s = nlohmann::json::parse(dda_test::file_content(d / "post" / "summary.json"));
  CHECK(s["overall"]["deposit_raster"]["absolute_speed_over"] == "the written frames (31)");
  fs::remove_all(d);
}
