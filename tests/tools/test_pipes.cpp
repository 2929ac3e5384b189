// The tools as a Unix pipeline (issue 12 section 1): '-' for standard input and output, the same
// bytes as the Makefile's files, errors naming <stdin> with a line; and the option handling every
// tool shares (util/tool_main.h, section 5): unknown options named, ranges without DBL_MAX.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../tool_test_util.h"

namespace fs = std::filesystem;

namespace {

const std::string kBin = DDA_BIN_DIR;
const std::string kSrc = DDA_SOURCE_DIR;

int sh(const std::string& cmd, const fs::path& errf) {
  const int st = std::system(("cd '" + errf.parent_path().string() + "' && ( " + cmd + " ) 2> '" + errf.string() + "'").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int make_target(const std::string& site, const fs::path& out, const std::string& target, const fs::path& errf,
                const std::string& extra = "") {
  return sh("make -s -C '" + kSrc + "' -f Makefile.pipeline SITE=samples/" + site + " OUT='" + out.string() +
                "' BIN='" + kBin + "' " + extra + " '" + (out / target).string() + "' > /dev/null",
            errf);
}

/// The lines of `a` and `b` that differ (same line count required).
std::vector<std::string> differing_lines(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::vector<std::string> out;
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) break;
    if (ga != gb) {
      out.push_back("line count differs");
      break;
    }
    if (la != lb) out.push_back(la + " | " + lb);
  }
  return out;
}

}  // namespace

TEST_CASE("pipes: asc2obj - - < dem.asc | obj2blk - -o - > site.blk gives the Makefile's BLK byte for byte",
          "[pipes]") {
  const fs::path d = dda_test::scratch_dir("pipes_blk");
  const fs::path errf = d / "err.txt";
  SECTION("paper-simple: terrain and a blocks file") {
    REQUIRE(make_target("paper-simple", d / "out", "site.blk", errf) == 0);
    const std::string s = kSrc + "/samples/paper-simple/";
    REQUIRE(sh(kBin + "/asc2obj - - -q --base-depth 1 < " + s + "dem.asc | tee pipe.obj | " + kBin +
                   "/obj2blk - --blocks " + s + "blocks.obj -o - --default-material 2000,1e9,0.3 --friction-angle 10 "
                   "--cohesion 0 --normal-stiffness 1e9 > site.blk",
               errf) == 0);
    INFO(dda_test::file_content(errf));
    CHECK(dda_test::file_content(d / "site.blk") == dda_test::file_content(d / "out/site.blk"));
    // The OBJ differs only where a file has a name: its source line and the object's
    // terrain@<sidecar> name (no sidecar on stdout; the grid travels in the '# dda-' comments).
    const auto diff = differing_lines(dda_test::file_content(d / "pipe.obj"), dda_test::file_content(d / "out/terrain.obj"));
    REQUIRE(diff.size() == 2);
    CHECK(diff[0].rfind("# source: <stdin> | # source: ", 0) == 0);
    CHECK(diff[1] == "o terrain | o terrain@terrain.obj.grid.json");
  }
  SECTION("maunga-whau: a georeferenced DEM, its CRS given with --s-srs FILE.prj") {
    REQUIRE(make_target("maunga-whau", d / "out", "terrain.blk", errf) == 0);
    const std::string s = kSrc + "/samples/maunga-whau/";
    REQUIRE(sh(kBin + "/asc2obj - - -q --s-srs " + s + "dem.prj < " + s + "dem.asc | " + kBin +
                   "/obj2blk - -o - --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 "
                   "--normal-stiffness 2e10 > terrain.blk",
               errf) == 0);
    INFO(dda_test::file_content(errf));
    CHECK(dda_test::file_content(d / "terrain.blk") == dda_test::file_content(d / "out/terrain.blk"));
  }
  SECTION("a GeoTIFF on standard input (GDAL reads it from memory) gives the same OBJ as the file") {
    const std::string s = kSrc + "/samples/maunga-whau/";
    REQUIRE(sh("gdal_translate -q " + s + "dem.asc dem.tif && " + kBin + "/asc2obj dem.tif -o file.obj -q --no-sidecar && " +
                   kBin + "/asc2obj - - -q < dem.tif > pipe.obj",
               errf) == 0);
    const auto diff = differing_lines(dda_test::file_content(d / "pipe.obj"), dda_test::file_content(d / "file.obj"));
    REQUIRE(diff.size() == 1);
    CHECK(diff[0].rfind("# source: <stdin> | # source: dem.tif", 0) == 0);
  }
}

TEST_CASE("pipes: dda-post - on a results file piped in writes the same files as from the file", "[pipes]") {
  const fs::path d = dda_test::scratch_dir("pipes_post");
  const fs::path errf = d / "err.txt";
  {
    std::string ctl = dda_test::file_content(kSrc + "/samples/paper-simple/run.ctl");
    const size_t at = ctl.find("\nsteps ");
    ctl.replace(at, ctl.find('\n', at + 1) - at, "\nsteps 300");
    std::ofstream(d / "short.ctl") << ctl;
  }
  REQUIRE(make_target("paper-simple", d / "out", "results.ddr", errf, "RUN_CTL='" + (d / "short.ctl").string() + "'") == 0);
  const std::string opts = " --scene out/site.blk --site s --no-png -q";
  REQUIRE(sh(kBin + "/dda-post out/results.ddr -o from_file" + opts, errf) == 0);
  REQUIRE(sh("cat out/results.ddr | " + kBin + "/dda-post - -o from_pipe" + opts, errf) == 0);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(d / "from_file")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), d / "from_file");
    INFO(rel.string());
    REQUIRE(fs::exists(d / "from_pipe" / rel));
    const std::string a = dda_test::file_content(e.path()), b = dda_test::file_content(d / "from_pipe" / rel);
    ++files;
    if (rel == "summary.json" || rel == "summary.txt") {
      // only the name of the results input differs
      for (const std::string& l : differing_lines(a, b)) CHECK(l.find("<stdin>") != std::string::npos);
    } else if (rel.extension() == ".gpkg") {
      CHECK(a.size() == b.size());  // a GeoPackage stores the time it was written (gpkg_contents.last_change)
    } else {
      CHECK(a == b);
    }
  }
  CHECK(files > 10);
}

TEST_CASE("pipes: errors on standard input name <stdin> and the line", "[pipes]") {
  const fs::path d = dda_test::scratch_dir("pipes_err");
  const fs::path errf = d / "err.txt";
  const std::string dem = kSrc + "/samples/maunga-whau/dem.asc";
  CHECK(sh("head -c 3000 " + dem + " | " + kBin + "/asc2obj - - -q", errf) == 1);
  CHECK(dda_test::file_content(errf).find("asc2obj: error: <stdin>:15: file ends after 767") != std::string::npos);
  CHECK(sh(kBin + "/asc2obj - - < /dev/null", errf) == 1);
  CHECK(dda_test::file_content(errf).find("<stdin>: empty") != std::string::npos);
  CHECK(sh("printf 'o t\\nv 1 2\\n' | " + kBin + "/obj2blk - -o -", errf) == 1);
  CHECK(dda_test::file_content(errf).find("obj2blk: error: <stdin>:2: bad vertex") != std::string::npos);
  CHECK(sh("printf '{\"type\":\"header\"}\\ngarbage\\n' | " + kBin + "/dda-post - -o post -q", errf) == 1);
  CHECK(dda_test::file_content(errf).find("dda-post: error: <stdin>:1:") != std::string::npos);
  CHECK(!fs::exists(d / "post"));
  CHECK(sh(kBin + "/dda-post - -o - < /dev/null", errf) == 2);
  CHECK(dda_test::file_content(errf).find("writes a folder") != std::string::npos);
}

TEST_CASE("tool options: an unknown option is named as unknown, and a range message has no DBL_MAX written out",
          "[pipes]") {
  const fs::path d = dda_test::scratch_dir("tool_options");
  const fs::path errf = d / "err.txt";
  // before: "obj2blk: usage error: --output is required"
  CHECK(sh(kBin + "/obj2blk --bogus x y", errf) == 2);
  CHECK(dda_test::file_content(errf) == "obj2blk: usage error: unknown option '--bogus'; unexpected argument 'y' (see --help)\n");
  CHECK(sh(kBin + "/asc2obj x y --bogus=3", errf) == 2);
  CHECK(dda_test::file_content(errf) == "asc2obj: usage error: unknown option '--bogus' (see --help)\n");
  // before: "Value -1 not in range 0.000000 to 179769313486231570814527...000000"
  CHECK(sh(kBin + "/asc2obj x y --cell-size -1", errf) == 2);
  CHECK(dda_test::file_content(errf) == "asc2obj: usage error: --cell-size: must be > 0, got -1 (see --help)\n");
  CHECK(sh(kBin + "/obj2blk x -o y --tolerance 5", errf) == 2);
  CHECK(dda_test::file_content(errf) == "obj2blk: usage error: --tolerance: must be in [1e-09, 0.49], got 5 (see --help)\n");
  CHECK(sh(kBin + "/dda-post x -o y --every 0", errf) == 2);
  CHECK(dda_test::file_content(errf).find("179769") == std::string::npos);
  // asc2obj takes -o OUT like the other tools, or its output as the second positional
  const std::string dem = kSrc + "/samples/paper-simple/dem.asc";
  REQUIRE(sh(kBin + "/asc2obj " + dem + " -o a.obj -q && " + kBin + "/asc2obj " + dem + " b.obj -q", errf) == 0);
  CHECK(dda_test::file_content(d / "a.obj") != "");
  CHECK(differing_lines(dda_test::file_content(d / "a.obj"), dda_test::file_content(d / "b.obj")).size() == 1);  // o terrain@...
  CHECK(sh(kBin + "/asc2obj " + dem + " c.obj -o d.obj", errf) == 2);
  CHECK(dda_test::file_content(errf).find("given twice") != std::string::npos);
  CHECK(sh(kBin + "/asc2obj " + dem, errf) == 2);
  CHECK(dda_test::file_content(errf).find("OUTPUT (positional or -o) is required") != std::string::npos);
}

TEST_CASE("pipes: contours2dem.sh - - reads contours on stdin and writes a GeoTIFF on stdout that asc2obj - reads",
          "[pipes][contours]") {
  const fs::path d = dda_test::scratch_dir("pipes_contours");
  const fs::path errf = d / "err.txt";
  const std::string c = kSrc + "/samples/maunga-whau-contours/contours.gpkg";
  const std::string tool = "sh " + kSrc + "/scripts/contours2dem.sh";
  const std::string crop = " --crop 1756100 5916100 1756770 5916510";
  REQUIRE(sh(tool + " - - --attr ELEV -q < " + c + " | " + kBin + "/asc2obj - - -q" + crop + " > pipe.obj", errf) == 0);
  REQUIRE(sh(tool + " " + c + " dem.tif --attr ELEV -q && " + kBin + "/asc2obj dem.tif file.obj -q --no-sidecar" + crop, errf) == 0);
  const auto diff = differing_lines(dda_test::file_content(d / "pipe.obj"), dda_test::file_content(d / "file.obj"));
  REQUIRE(diff.size() == 1);
  CHECK(diff[0] == "# source: <stdin> | # source: dem.tif");
  CHECK(sh(tool + " - - < /dev/null", errf) == 1);
  CHECK(dda_test::file_content(errf) == "contours2dem: error: <stdin>: empty: no contours on standard input\n");
}

TEST_CASE("contours2dem.sh --help prints its whole header and no code (it printed the 'set -u' line)", "[pipes][contours]") {
  const fs::path d = dda_test::scratch_dir("contours_help");
  REQUIRE(sh("sh " + kSrc + "/scripts/contours2dem.sh --help > help.txt", d / "err.txt") == 0);
  const std::string help = dda_test::file_content(d / "help.txt");
  CHECK(help.find("set -u") == std::string::npos);
  CHECK(help.find("prog=") == std::string::npos);
  CHECK(help.find("Exit codes: 0 ok") != std::string::npos);  // the header's last line
  CHECK(help.rfind("contours2dem: contour lines", 0) == 0);
}

TEST_CASE("pipes: the whole chain asc2obj | obj2blk | cutblocks | dda-run -o - | dda-post - gives the Makefile's results",
          "[pipes]") {
  // maunga-whau (pipelines/maunga-whau.mk): a real DEM, a cut landslide, a run to results.
  const fs::path d = dda_test::scratch_dir("pipes_chain");
  const fs::path errf = d / "err.txt";
  REQUIRE(make_target("maunga-whau", d / "out", "results.ddr", errf) == 0);
  const std::string s = kSrc + "/samples/maunga-whau/";
  const std::string chain =
      kBin + "/asc2obj - - -q --s-srs " + s + "dem.prj < " + s + "dem.asc | " + kBin +
      "/obj2blk - -o - --default-material 2500,5e9,0.3 --friction-angle 15 --cohesion 0 --normal-stiffness 2e10 | " +
      kBin + "/cutblocks - --source 1756216 5916326 1756244 5916354 --depth 5 --rim-fraction 0.7 --on-top "
             "--material rock --material-values 2500,5e9,0.3 -o - | tee site.blk | " +
      kBin + "/dda-run - " + s + "run.ctl -o - -q | tee results.ddr | " + kBin + "/dda-post - -o post --site s --no-png -q";
  REQUIRE(sh(chain, errf) == 0);
  INFO(dda_test::file_content(errf));
  CHECK(dda_test::file_content(d / "site.blk") == dda_test::file_content(d / "out/site.blk"));
  // The results differ only in the header's scene file (<stdin>) and the end line's timings.
  const auto diff = differing_lines(dda_test::file_content(d / "results.ddr"), dda_test::file_content(d / "out/results.ddr"));
  REQUIRE(diff.size() == 2);
  CHECK(diff[0].find("\"scene_file\":\"<stdin>\"") != std::string::npos);
  CHECK(diff[1].find("\"type\":\"end\"") != std::string::npos);
  CHECK(dda_test::file_content(d / "results.ddr").find("\"status\":\"complete\"") != std::string::npos);
  // dda-post followed the stream to its end: the same summary as from the Makefile's file.
  REQUIRE(sh(kBin + "/dda-post out/results.ddr -o from_file --site s --no-png -q", errf) == 0);
  for (const std::string& l :
       differing_lines(dda_test::file_content(d / "post/summary.txt"), dda_test::file_content(d / "from_file/summary.txt")))
    CHECK((l.find("<stdin>") != std::string::npos || l.find("wall") != std::string::npos));
}

TEST_CASE("dda-run: '-' as the results streams to standard output; '-' for both inputs or with a restart is a usage error",
          "[pipes]") {
  const fs::path d = dda_test::scratch_dir("pipes_run");
  const fs::path errf = d / "err.txt";
  REQUIRE(make_target("paper-simple", d / "out", "site.blk", errf) == 0);
  std::ofstream(d / "r.ctl") << "time_step 5e-4\nsteps 200\n";
  REQUIRE(sh(kBin + "/dda-run out/site.blk r.ctl -o - -q > stream.ddr", errf) == 0);
  REQUIRE(sh(kBin + "/dda-run out/site.blk r.ctl -o file.ddr -q", errf) == 0);
  const auto diff = differing_lines(dda_test::file_content(d / "stream.ddr"), dda_test::file_content(d / "file.ddr"));
  REQUIRE(diff.size() == 1);  // the end line's timings
  CHECK(diff[0].find("\"type\":\"end\"") != std::string::npos);
  CHECK(!fs::exists(d / "-"));
  CHECK(sh(kBin + "/dda-run - - -o x.ddr < r.ctl", errf) == 2);
  CHECK(dda_test::file_content(errf).find("standard input") != std::string::npos);
  CHECK(sh(kBin + "/dda-run --restart x.ckpt -o -", errf) == 2);
  std::ofstream(d / "ck.ctl") << "time_step 5e-4\nsteps 200\ncheckpoint_interval 50\n";
  CHECK(sh(kBin + "/dda-run out/site.blk ck.ctl -o - -q > /dev/null", errf) == 1);
  CHECK(dda_test::file_content(errf).find("checkpoint_interval needs a results file") != std::string::npos);
}

TEST_CASE("dda-run: progress into a file is a plain line at a time, not carriage returns (a make log stays readable)",
          "[pipes]") {
  const fs::path d = dda_test::scratch_dir("pipes_progress");
  const fs::path errf = d / "err.txt";
  REQUIRE(make_target("paper-simple", d / "out", "site.blk", errf) == 0);
  std::ofstream(d / "r.ctl") << "time_step 5e-4\nsteps 400\n";
  REQUIRE(sh(kBin + "/dda-run out/site.blk r.ctl -o r.ddr", errf) == 0);
  const std::string log = dda_test::file_content(errf);
  CHECK(log.find('\r') == std::string::npos);
  CHECK(log.find("dda-run: step 400/400") != std::string::npos);  // the last step's line, ended by a newline
  CHECK(log.find("ETA") != std::string::npos);
}

TEST_CASE("cutblocks: standard input is named <stdin> in its errors, and --in-place with '-' is a usage error", "[pipes]") {
  const fs::path d = dda_test::scratch_dir("pipes_cut");
  const fs::path errf = d / "err.txt";
  CHECK(sh("printf 'garbage\\n' | " + kBin + "/cutblocks - --source 0 0 1 1 --depth 1 -o x.blk", errf) == 1);
  CHECK(dda_test::file_content(errf).find("<stdin>:1:") != std::string::npos);
  CHECK(!fs::exists(d / "x.blk"));
  CHECK(sh(kBin + "/cutblocks - --in-place --source 0 0 1 1 --depth 1 < /dev/null", errf) == 2);
  CHECK(dda_test::file_content(errf).find("standard input") != std::string::npos);
}
