// Sweep files, the scenario table, per-scenario inputs and the merge on small synthetic rasters
// (docs/sweep.md). The Slurm and whole-pipeline sweeps are in tests/tools/test_sweep_runs.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <gdal_priv.h>
#include <nlohmann/json.hpp>

#include "io/raster.h"
#include "sweep/merge.h"
#include "sweep/sampling.h"
#include "sweep/scenario_inputs.h"
#include "sweep/sweep_file.h"
#include "../tool_test_util.h"
#include "util/error.h"
#include "util/number_format.h"

namespace fs = std::filesystem;

namespace {

const char* kSweep =
    "# test sweep\n"
    "method lhs\n"
    "scenarios 40\n"
    "seed 7\n"
    "param phi obj2blk --friction-angle uniform 10 30\n"
    "param c obj2blk --cohesion normal 100 50 min 0 max 150\n"
    "param k obj2blk --normal-stiffness scale lognormal 1 0.5\n"
    "param src cutblocks --source-vector choice a.gpkg b.gpkg c.gpkg weights 2 1 1\n"
    "param dt run time_step lognormal 5e-4 0.2\n"
    "drop cutblocks --source\n"
    "threshold thickness 0.5 1\n"
    "threshold speed 2\n";

std::vector<double> column(const dda::ScenarioTable& t, size_t j) {
  std::vector<double> v;
  for (const auto& r : t.rows) v.push_back(*dda::parse_double(r[j]));
  return v;
}

// Every one of the N strata [i/N, (i+1)/N) of the CDF holds exactly one value.
bool one_per_stratum(const std::vector<double>& cdf_values) {
  std::set<long> strata;
  for (double u : cdf_values) strata.insert(static_cast<long>(std::floor(u * cdf_values.size())));
  return strata.size() == cdf_values.size() && *strata.begin() == 0 && *strata.rbegin() == long(cdf_values.size()) - 1;
}

}  // namespace

TEST_CASE("sweep: the same sweep file and seed give the same table byte for byte, another seed another", "[sweep]") {
  const dda::SweepSpec s = dda::parse_sweep(kSweep, "t.sweep");
  const std::string a = dda::table_csv(dda::expand_sweep(s)), b = dda::table_csv(dda::expand_sweep(s));
  CHECK(a == b);
  dda::SweepSpec s2 = s;
  s2.seed = 8;
  CHECK(dda::table_csv(dda::expand_sweep(s2)) != a);
  // the table reads back as written
  const dda::ScenarioTable t = dda::parse_table_csv(a, "t.csv");
  CHECK(dda::table_csv(t) == a);
  CHECK(t.ids.front() == "s0001");
  CHECK(t.ids.back() == "s0040");
  // through the tool, twice, into files: the same bytes
  const fs::path d = dda_test::scratch_dir("sweep_expand");
  std::ofstream(d / "x.sweep") << kSweep;
  for (const char* out : {"t1.csv", "t2.csv"})
    REQUIRE(dda_test::run_tool_binary("dda-sweep", "expand " + (d / "x.sweep").string() + " -o " + (d / out).string(), d)
                .exit_code == 0);
  CHECK(dda_test::file_content(d / "t1.csv") == a);
  CHECK(dda_test::file_content(d / "t2.csv") == a);
  fs::remove_all(d);
}

TEST_CASE("sweep: a parameter's values do not depend on the other parameters (one stream per name)", "[sweep]") {
  const dda::SweepSpec s = dda::parse_sweep(kSweep, "t.sweep");
  dda::SweepSpec fewer = s;
  fewer.params.erase(fewer.params.begin());  // drop phi
  const dda::ScenarioTable a = dda::expand_sweep(s), b = dda::expand_sweep(fewer);
  for (size_t i = 0; i < a.rows.size(); ++i) CHECK(a.rows[i][1] == b.rows[i][0]);
}

TEST_CASE("sweep: Latin hypercube puts one draw in each of the N equal-probability strata of every distribution", "[sweep]") {
  const dda::SweepSpec s = dda::parse_sweep(kSweep, "t.sweep");
  const dda::ScenarioTable t = dda::expand_sweep(s);
  std::vector<double> u;
  for (double x : column(t, 0)) u.push_back((x - 10) / 20);  // uniform 10 30
  CHECK(one_per_stratum(u));
  // normal 100 50 truncated to [0, 150]: its CDF between the bounds
  const double pa = dda::normal_cdf(-2), pb = dda::normal_cdf(1);
  u.clear();
  for (double x : column(t, 1)) {
    CHECK(x >= 0);
    CHECK(x <= 150);
    u.push_back((dda::normal_cdf((x - 100) / 50) - pa) / (pb - pa));
  }
  CHECK(one_per_stratum(u));
  u.clear();
  for (double x : column(t, 2)) u.push_back(dda::normal_cdf(std::log(x) / 0.5));  // lognormal median 1
  CHECK(one_per_stratum(u));
  // choice a:b:c weighted 2:1:1 over 40 strata: exactly 20, 10, 10
  std::map<std::string, int> n;
  for (const auto& r : t.rows) ++n[r[3]];
  CHECK(n["a.gpkg"] == 20);
  CHECK(n["b.gpkg"] == 10);
  CHECK(n["c.gpkg"] == 10);
}

TEST_CASE("sweep: Monte Carlo draws are independent uniforms (mean and spread of 4000 draws)", "[sweep]") {
  const dda::SweepSpec s =
      dda::parse_sweep("method monte-carlo\nscenarios 4000\nparam u run penalty uniform 0 1\n", "mc.sweep");
  const std::vector<double> u = column(dda::expand_sweep(s), 0);
  double mean = 0, var = 0;
  for (double x : u) mean += x / u.size();
  for (double x : u) var += (x - mean) * (x - mean) / (u.size() - 1);
  CHECK(std::abs(mean - 0.5) < 4 * std::sqrt(1.0 / 12 / 4000));  // 4 standard errors
  CHECK(std::abs(var - 1.0 / 12) < 0.01);
  CHECK(!one_per_stratum(u));  // not stratified
  CHECK(dda::expand_sweep(s).ids.back() == "s4000");
}

TEST_CASE("sweep: the normal quantile inverts the normal CDF", "[sweep]") {
  for (double p : {1e-12, 1e-6, 0.001, 0.02, 0.0243, 0.1, 0.3, 0.5, 0.7, 0.9, 0.98, 0.9999, 1 - 1e-9}) {
    const double x = dda::normal_quantile(p);
    CHECK(dda::normal_cdf(x) == Approx(p).epsilon(1e-12));
  }
  CHECK(dda::normal_quantile(0.5) == Approx(0).margin(1e-15));
  CHECK(dda::normal_quantile(0.975) == Approx(1.959963984540054).epsilon(1e-13));
}

TEST_CASE("sweep: errors in a sweep file name the file and line", "[sweep]") {
  auto err = [](const std::string& text) {
    try {
      dda::parse_sweep(text, "bad.sweep");
    } catch (const dda::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(err("scenarios 5\nparam a obj2blk --x uniform 2 1\n") == "bad.sweep:2: uniform: min must be below max");
  CHECK(err("scenarios 5\nparam a obj2blk --x gamma 2 1\n").find("bad.sweep:2: distribution 'gamma'") == 0);
  CHECK(err("scenarios 0\n").find("bad.sweep:1: scenarios") == 0);
  CHECK(err("param a run penalty uniform 1 2\n").find("no 'scenarios N'") != std::string::npos);
  CHECK(err("scenarios 2\nparam a run penalty uniform 1 2\nparam a run time_step uniform 1 2\n")
            .find("bad.sweep:3: parameter a already defined on line 2") == 0);
  CHECK(err("scenarios 2\nparam a obj2blk friction uniform 1 2\n").find("bad.sweep:2: option 'friction'") == 0);
  CHECK(err("scenarios 2\nparam a run penalty choice x y weights 1\n").find("bad.sweep:2: choice: 2 values but 1") == 0);
  CHECK(err("scenarios 2\nparam a run penalty normal 1 0\n").find("bad.sweep:2: normal: the spread") == 0);
  CHECK(err("scenarios 2\nfoo 1\n").find("bad.sweep:2: unknown directive 'foo'") == 0);
}

TEST_CASE("sweep: a scenario's inputs replace the site's options, scale its values and set run-control lines", "[sweep]") {
  const dda::SweepSpec s = dda::parse_sweep(kSweep, "t.sweep");
  const dda::ScenarioTable t = dda::expand_sweep(s);
  dda::SiteInputs site;
  site.obj2blk = dda::split_words("--default-material 2500,5e9,0.3 --friction-angle 15 --cohesion=0 --normal-stiffness 2e10");
  site.cutblocks = dda::split_words("--source 1 2 3 4 --depth 5 --on-top");
  site.run_ctl = "time_step 1e-3  # s\nsteps 100\n";
  const dda::ScenarioInputs in = dda::scenario_inputs(s, t, 3, site);
  const std::vector<std::string> want_obj = {"--default-material", "2500,5e9,0.3", "--friction-angle", t.rows[3][0],
                                             "--cohesion", t.rows[3][1], "--normal-stiffness",
                                             dda::format_double(2e10 * *dda::parse_double(t.rows[3][2]))};
  CHECK(in.obj2blk == want_obj);
  const std::vector<std::string> want_cut = {"--depth", "5", "--on-top", "--source-vector", t.rows[3][3]};
  CHECK(in.cutblocks == want_cut);
  CHECK(in.run_ctl == "\nsteps 100\ntime_step " + t.rows[3][4] + "  # sweep parameter dt\n");
  // a scaled option the site does not have
  site.obj2blk = {"--friction-angle", "15"};
  CHECK_THROWS_WITH(dda::scenario_inputs(s, t, 0, site),
                    Catch::Contains("parameter k: scale needs the site's value of --normal-stiffness"));
  // a run control that no longer parses names the scenario
  const dda::SweepSpec bad = dda::parse_sweep("scenarios 2\nparam g run gravity uniform 2000 3000\n", "g.sweep");
  CHECK_THROWS_WITH(dda::scenario_inputs(bad, dda::expand_sweep(bad), 1, site),
                    Catch::Contains("g.sweep: scenario s0002 gives a run control that does not parse"));
}

namespace {

void write_tif(const fs::path& p, const std::vector<double>& z, double nodata_for_unreached = 0) {
  dda::Raster r;
  r.ncols = 3;
  r.nrows = 2;
  r.x_left = 1000;
  r.y_top = 2000;
  r.cell_size = 0.5;
  r.crs_wkt = dda::crs_to_wkt("EPSG:2193");
  r.z = z;
  for (double& v : r.z)
    if (v < 0) v = nodata_for_unreached;
  dda::write_raster(r, p.string(), "GTiff", -9999);
}

std::vector<double> read_tif(const fs::path& p, std::string* wkt = nullptr, double* gt = nullptr) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> ds(GDALDataset::Open(p.string().c_str(), GDAL_OF_RASTER));
  REQUIRE(ds);
  std::vector<double> v(size_t(ds->GetRasterXSize()) * ds->GetRasterYSize());
  REQUIRE(ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, ds->GetRasterXSize(), ds->GetRasterYSize(), v.data(),
                                         ds->GetRasterXSize(), ds->GetRasterYSize(), GDT_Float64, 0, 0) == CE_None);
  if (wkt) *wkt = ds->GetProjectionRef();
  if (gt) ds->GetGeoTransform(gt);
  return v;
}

}  // namespace

TEST_CASE("sweep: merge gives per cell the share of runs reached and above each threshold, on the runs' grid and CRS", "[sweep]") {
  const fs::path d = dda_test::scratch_dir("sweep_merge");
  const dda::SweepSpec s = dda::parse_sweep(
      "scenarios 5\nparam phi obj2blk --friction-angle uniform 10 30\nthreshold thickness 0.5\nthreshold speed 2\n"
      "threshold pressure 100\n",
      "m.sweep");
  const dda::ScenarioTable t = dda::expand_sweep(s);
  // 4 runs done, s0005 failed (a log, no done marker); -1 = not reached (NODATA for speed and pressure)
  const std::vector<std::vector<double>> thick = {
      {1, 0.6, 0, 0, 0, 0}, {1, 0.4, 0.7, 0, 0, 0}, {2, 0.5, 0, 0, 0, 0}, {0.9, 0.6, 0, 0, 0, 0.2}};
  const std::vector<std::vector<double>> speed = {
      {3, 1, -1, -1, -1, -1}, {2.5, 2.5, 1, -1, -1, -1}, {1, 3, -1, -1, -1, -1}, {2, 2.1, -1, -1, -1, 0.5}};
  for (int i = 0; i < 4; ++i) {
    const fs::path r = d / t.ids[i] / "post" / "raster";
    fs::create_directories(r);
    std::vector<double> reach(6);
    for (int c = 0; c < 6; ++c) reach[c] = thick[i][c] > 0 ? 1 : 0;
    write_tif(r / "reach.tif", reach);
    write_tif(r / "peak_thickness.tif", thick[i]);
    write_tif(r / "peak_speed.tif", speed[i], -9999);
    std::vector<double> p = speed[i];
    for (double& v : p) v = v < 0 ? -1 : 25 * v * v;  // 1/2 rho v^2 with rho 50: > 100 iff v > 2
    write_tif(r / "peak_pressure.tif", p, -9999);
    std::ofstream(d / t.ids[i] / "post" / "summary.json")
        << R"({"status":"complete","end_status":"complete","steps":10,"simulated_time":1,"wall_seconds":null,)"
        << R"("overall":{"run_out":{"value":)" << 10 * (i + 1) << R"(,"block":"b"},"centre_of_mass":{"travel_angle_deg":)"
        << 30 - i << R"(}},"warnings":["w"]})";
    std::ofstream(d / t.ids[i] / "done") << "done\n";
  }
  fs::create_directories(d / t.ids[4]);
  std::ofstream(d / t.ids[4] / "log") << "dda-run: error: ...\n";

  const dda::SweepStatus st = dda::sweep_status(t, d.string());
  CHECK(st.done.size() == 4);
  CHECK(st.failed == std::vector<std::string>{"s0005"});
  CHECK(st.not_run.empty());

  dda::MergeOptions opt;
  opt.runs_dir = d.string();
  opt.outdir = (d / "merged").string();
  opt.png = false;
  CHECK_THROWS_WITH(dda::merge_sweep(s, t, opt), Catch::Contains("1 of 5 scenarios are not done (s0005"));
  opt.allow_missing = true;
  const dda::MergeReport rep = dda::merge_sweep(s, t, opt);
  CHECK(rep.merged == 4);
  CHECK(rep.missing == std::vector<std::string>{"s0005"});
  std::string wkt;
  double gt[6];
  const std::vector<double> reach = read_tif(d / "merged" / "probability_reach.tif", &wkt, gt);
  CHECK(reach == std::vector<double>{1, 1, 0.25, 0, 0, 0.25});
  CHECK(wkt == dda::crs_to_wkt("EPSG:2193"));
  CHECK(gt[0] == 1000);
  CHECK(gt[1] == 0.5);
  CHECK(gt[3] == 2000);
  CHECK(read_tif(d / "merged" / "probability_thickness_gt_0.5m.tif") == std::vector<double>{1, 0.5, 0.25, 0, 0, 0});
  CHECK(read_tif(d / "merged" / "probability_speed_gt_2m_s.tif") == std::vector<double>{0.5, 0.75, 0, 0, 0, 0});
  CHECK(read_tif(d / "merged" / "probability_pressure_gt_100Pa.tif") == std::vector<double>{0.5, 0.75, 0, 0, 0, 0});
  // the joined table: the scenario's draw beside its summary
  const std::string joined = dda_test::file_content(d / "merged" / "scenarios_results.csv");
  CHECK(joined.rfind("scenario,phi,status,end_status,steps,simulated_time_s,wall_seconds,run_out_m,", 0) == 0);
  CHECK(joined.find("\ns0002," + t.rows[1][0] + ",complete,complete,10,1,,20,b,") != std::string::npos);
  CHECK(joined.find("s0005") == std::string::npos);
  CHECK(dda_test::file_content(d / "merged" / "distribution.csv") ==
        "quantity,value,cdf\nrun_out_m,10,0.25\nrun_out_m,20,0.5\nrun_out_m,30,0.75\nrun_out_m,40,1\n"
        "travel_angle_deg,27,0.25\ntravel_angle_deg,28,0.5\ntravel_angle_deg,29,0.75\ntravel_angle_deg,30,1\n");
  const auto m = nlohmann::json::parse(dda_test::file_content(d / "merged" / "merge.json"));
  CHECK(m["run_out_m"]["p50"].get<double>() == 25);
  CHECK(m["merged"].get<int>() == 4);

  // a run on another grid is refused, naming it
  write_tif(d / t.ids[0] / "post" / "raster" / "reach.tif", std::vector<double>(6, 1));
  dda::Raster r;
  r.ncols = 2;
  r.nrows = 2;
  r.cell_size = 1;
  r.z.assign(4, 0);
  dda::write_raster(r, (d / t.ids[1] / "post" / "raster" / "reach.tif").string(), "GTiff");
  CHECK_THROWS_WITH(dda::merge_sweep(s, t, opt), Catch::Contains("s0002/post/raster/reach.tif: not on the grid of"));

  // a scenario whose inputs changed after it was done is stale: to be run again, not merged
  std::ofstream(d / t.ids[3] / "inputs") << "changed\n";
  fs::last_write_time(d / t.ids[3] / "inputs", fs::last_write_time(d / t.ids[3] / "done") + std::chrono::seconds(5));
  const dda::SweepStatus st2 = dda::sweep_status(t, d.string());
  CHECK(st2.stale == std::vector<std::string>{"s0004"});
  CHECK(st2.done.size() == 3);
  fs::remove_all(d);
}
