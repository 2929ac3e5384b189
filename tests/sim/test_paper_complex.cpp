// [slow][validation] The paper's complex example (samples/paper-complex, section 5.2, Table 2),
// all 132,000 steps through the pipeline (Makefile.pipeline: asc2obj, obj2blk, cutblocks, dda-run,
// dda-post): what the issue asks of it, as checks on the results. About a minute in Release.
#include <gdal.h>
#include <ogr_api.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/results_reader.h"

using namespace dda;
namespace fs = std::filesystem;

TEST_CASE("paper-complex: 36 blocks run 26.4 s down the slope to its foot, no block 1 % deep in another or the terrain",
          "[slow][validation]") {
  const fs::path out = fs::path(DDA_BIN_DIR).parent_path() / "validation" / "paper-complex";
  fs::remove_all(out);
  const std::string cmd = "make -s -C " + std::string(DDA_SOURCE_DIR) +
                          " -f Makefile.pipeline SITE=samples/paper-complex BIN=" + DDA_BIN_DIR +
                          " OUT=" + out.string() + " > " + (out.parent_path() / "paper-complex.log").string() + " 2>&1";
  fs::create_directories(out.parent_path());
  REQUIRE(std::system(cmd.c_str()) == 0);

  const Results r = read_results((out / "results.ddr").string());
  REQUIRE(r.complete);
  REQUIRE(r.status == "complete");
  REQUIRE(r.blocks.size() == 36);
  // Table 2: 132,000 steps of 0.2 ms. A step cut below dt would shorten the simulated time, and a
  // forced step (accepted at the smallest dt although a check failed) would mean a contact the
  // engine could not resolve.
  REQUIRE(r.steps.size() == 132000);
  long forced = 0;
  for (const ResultsStep& s : r.steps) forced += s.forced ? 1 : 0;
  CHECK(forced == 0);
  CHECK(r.steps.back().time == Approx(26.4).epsilon(0.01));

  std::ifstream f(out / "post" / "summary.json");
  REQUIRE(f.good());
  const nlohmann::json s = nlohmann::json::parse(f);
  const nlohmann::json& o = s["overall"];
  // No block deeper than 1 % of its size in the terrain or in another block, measured from the
  // geometry of every frame (not from the springs).
  CHECK(o["max_overlap"]["terrain_checked"].get<bool>());
  CHECK(o["max_overlap"]["frames_checked"].get<int>() > 200);
  CHECK(o["max_overlap"]["fraction_of_block_size"].get<double>() < 0.01);
  // Energy: friction and contact work account for the potential released, within 5 %.
  CHECK(std::abs(o["energy_balance"]["drift_fraction_of_potential_drop"].get<double>()) < 0.05);
  // The mass travels down the slope to its foot (make_dem.py: foot at s = 320-370 m, the rise up to
  // s = 540 m; s = x - 1756200) and comes to rest there, inside the OBT.
  const double s0 = 1756200;
  const double com_s = o["centre_of_mass"]["final"][0].get<double>() - s0;
  CHECK(com_s > 320);
  CHECK(com_s < 540);
  CHECK(o["centre_of_mass"]["horizontal_travel"].get<double>() > 200);
  for (const auto& b : s["blocks"]) {
    INFO(b["name"].get<std::string>());
    const double bs = b["final_centroid"][0].get<double>() - s0, by = b["final_centroid"][1].get<double>();
    CHECK(bs > 250);  // left the upper slope (28 degrees there)
    CHECK(bs < 640);  // inside the OBT (650 m long)
    CHECK(by > 5916110);
    CHECK(by < 5916497.5);
    CHECK(b["final_speed"].get<double>() < 2.0);  // at most a block settling on top of the deposit
  }
  // At rest: the kinetic energy at 26.4 s is below 0.1 % of its peak.
  double peak = 0;
  for (const ResultsFrame& fr : r.frames) peak = std::max(peak, fr.energy.kinetic);
  CHECK(r.frames.back().energy.kinetic < 1e-3 * peak);

  // dda-post's rasters as GDAL reads them: the DEM's grid (samples/paper-complex/dem.asc: 53 x 32
  // pixels of 12.5 m, west edge 1756193.75, south edge 5916103.75) split 4 x 4 (the blocks are one
  // DEM cell wide), the DEM's CRS, and the deposit's volume that of the blocks within 0.5 %.
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen((out / "post" / "raster" / "deposit_thickness.tif").c_str(), GA_ReadOnly);
  REQUIRE(ds);
  double gt[6];
  GDALGetGeoTransform(ds, gt);
  CHECK(gt[0] == Approx(1756193.75).epsilon(1e-12));
  CHECK(gt[3] == Approx(5916103.75 + 32 * 12.5).epsilon(1e-12));
  CHECK(gt[1] == 12.5 / 4);
  CHECK(gt[5] == -12.5 / 4);
  CHECK(GDALGetRasterXSize(ds) == 53 * 4);
  CHECK(GDALGetRasterYSize(ds) == 32 * 4);
  CHECK(std::string(GDALGetProjectionRef(ds)).find("New Zealand Transverse Mercator") != std::string::npos);
  std::vector<double> z(static_cast<size_t>(53 * 4) * 32 * 4);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  REQUIRE(GDALRasterIO(band, GF_Read, 0, 0, 53 * 4, 32 * 4, z.data(), 53 * 4, 32 * 4, GDT_Float64, 0, 0) == CE_None);
  GDALClose(ds);
  double volume = 0, blocks = 0;
  for (double t : z) volume += t * gt[1] * gt[1];
  for (const ResultsBlockInfo& b : r.blocks) blocks += b.volume;
  INFO("raster volume " << volume << " m3, blocks " << blocks << " m3");
  CHECK(std::abs(volume / blocks - 1) < 0.005);
  // peaks over every step (dda-run's peaks line): the peak speed map's largest value is the
  // largest speed of any block vertex in the per-step record
  double record = 0, mapped = 0;
  for (const ResultsStep& st : r.steps) record = std::max(record, st.max_speed);
  ds = GDALOpen((out / "post" / "raster" / "peak_speed.tif").c_str(), GA_ReadOnly);
  REQUIRE(ds);
  band = GDALGetRasterBand(ds, 1);
  REQUIRE(GDALRasterIO(band, GF_Read, 0, 0, 53 * 4, 32 * 4, z.data(), 53 * 4, 32 * 4, GDT_Float64, 0, 0) == CE_None);
  const double nodata = GDALGetRasterNoDataValue(band, nullptr);
  GDALClose(ds);
  for (double t : z)
    if (t != nodata) mapped = std::max(mapped, t);
  CHECK(record > 30);
  CHECK(mapped == Approx(record).epsilon(1e-12));
  // the GeoPackage: one trajectory per block, in the CRS
  GDALDatasetH v = GDALOpenEx((out / "post" / "vector" / "landslide.gpkg").c_str(), GDAL_OF_VECTOR, nullptr, nullptr,
                              nullptr);
  REQUIRE(v);
  OGRLayerH traj = GDALDatasetGetLayerByName(v, "trajectories");
  REQUIRE(traj);
  CHECK(OGR_L_GetFeatureCount(traj, TRUE) == 36);
  REQUIRE(OGR_L_GetSpatialRef(traj));
  GDALClose(v);
}

TEST_CASE("paper-complex at twice Table 2's time step: the same run-out, no block 1 % deep",
          "[slow][validation]") {
  // The outcome must not hang on dt: at dt = 4e-4 s (66,000 steps, the same 26.4 s) the centre
  // of mass comes to rest within 1 % of its travel at Table 2's 2e-4 s (323.8 m to s = 385.9 m;
  // the same at 1e-4 s), and the overlap stays below 1 % of the block size.
  const fs::path dir = fs::path(DDA_BIN_DIR).parent_path() / "validation";
  const fs::path out = dir / "paper-complex-dt4e-4";
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path ctl = out / "run.ctl";
  {
    std::ifstream in(fs::path(DDA_SOURCE_DIR) / "samples" / "paper-complex" / "run.ctl");
    std::ofstream o(ctl);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("time_step ", 0) == 0) line = "time_step 4e-4";
      else if (line.rfind("steps ", 0) == 0) line = "steps 66000";
      else if (line.rfind("output_interval ", 0) == 0) line = "output_interval 250";
      o << line << "\n";
    }
  }
  const std::string cmd = "make -s -C " + std::string(DDA_SOURCE_DIR) +
                          " -f Makefile.pipeline SITE=samples/paper-complex BIN=" + DDA_BIN_DIR +
                          " OUT=" + out.string() + " RUN_CTL=" + ctl.string() + " > " +
                          (dir / "paper-complex-dt4e-4.log").string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const Results r = read_results((out / "results.ddr").string());
  REQUIRE(r.complete);
  REQUIRE(r.steps.size() == 66000);
  long forced = 0;
  for (const ResultsStep& s : r.steps) forced += s.forced ? 1 : 0;
  CHECK(forced == 0);
  std::ifstream f(out / "post" / "summary.json");
  REQUIRE(f.good());
  const nlohmann::json o = nlohmann::json::parse(f)["overall"];
  CHECK(o["max_overlap"]["fraction_of_block_size"].get<double>() < 0.01);
  const double travel = o["centre_of_mass"]["horizontal_travel"].get<double>();
  const double com_s = o["centre_of_mass"]["final"][0].get<double>() - 1756200;
  CHECK(travel == Approx(323.8).epsilon(0.01));
  CHECK(com_s == Approx(385.9).margin(3.2));
}
