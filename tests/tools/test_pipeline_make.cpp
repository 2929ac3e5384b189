// Makefile.pipeline as a user drives it (issue 12 section 4): per-stage option stamps, a killed
// dda-run that make must not take for done, a hand-edited terrain.obj that is never overwritten
// without saying where the edit went. On paper-simple (about a second a run).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "../tool_test_util.h"

namespace fs = std::filesystem;

namespace {

struct Make {
  int code = -1;
  std::string err;
};

/// paper-simple with a 200-step run and no pictures: the stages, not the physics, are under test.
Make make(const fs::path& out, const std::string& extra, const std::string& bin = DDA_BIN_DIR) {
  const fs::path errf = out.parent_path() / "make.err";
  const fs::path ctl = out.parent_path() / "short.ctl";
  if (!fs::exists(ctl)) {
    std::string text = dda_test::file_content(fs::path(DDA_SOURCE_DIR) / "samples/paper-simple/run.ctl");
    const size_t at = text.find("\nsteps ");
    text.replace(at, text.find('\n', at + 1) - at, "\nsteps 200");
    std::ofstream(ctl) << text;
  }
  const std::string cmd = "make -s -C '" + std::string(DDA_SOURCE_DIR) + "' -f Makefile.pipeline SITE=samples/paper-simple OUT='" +
                          out.string() + "' BIN='" + bin + "' RUN_CTL='" + ctl.string() +
                          "' DDA_POST_OPTS=--no-png " + extra + " > /dev/null 2> '" + errf.string() + "'";
  const int st = std::system(cmd.c_str());
  Make m;
  m.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  m.err = dda_test::file_content(errf);
  return m;
}

fs::file_time_type mtime(const fs::path& p) { return fs::last_write_time(p); }

}  // namespace

TEST_CASE("pipeline make: a later stage's option re-runs only that stage and an edited terrain.obj is kept as "
          "terrain.obj.edited", "[pipeline]") {
  const fs::path d = dda_test::scratch_dir("make_stamps");
  const fs::path out = d / "out";
  Make m = make(out, "");
  INFO(m.err);
  REQUIRE(m.code == 0);
  REQUIRE(fs::exists(out / "post/summary.json"));
  const auto obj_t = mtime(out / "terrain.obj"), blk_t = mtime(out / "site.blk");
  // The friction angle (an obj2blk option): before, the .mk dependency re-ran asc2obj as well.
  m = make(out, "OBJ2BLK_OPTS='--default-material 2000,1e9,0.3 --friction-angle 12 --normal-stiffness 1e9'");
  REQUIRE(m.code == 0);
  CHECK(mtime(out / "terrain.obj") == obj_t);
  CHECK(mtime(out / "site.blk") != blk_t);
  CHECK(dda_test::file_content(out / "site.blk").find("friction_angle_deg 12") != std::string::npos);

  // A hand edit of terrain.obj, then an asc2obj option changes: the edit is kept, and said where.
  { std::ofstream(out / "terrain.obj", std::ios::app) << "# my edit\n"; }
  m = make(out, "ASC2OBJ_OPTS='--base-depth 2'");
  INFO(m.err);
  REQUIRE(m.code == 0);
  REQUIRE(fs::exists(out / "terrain.obj.edited"));
  CHECK(dda_test::file_content(out / "terrain.obj.edited").find("# my edit") != std::string::npos);
  CHECK(dda_test::file_content(out / "terrain.obj").find("# my edit") == std::string::npos);
  CHECK(m.err.find("terrain.obj.edited") != std::string::npos);
  // A second edit while the first is still kept: refused, nothing overwritten.
  { std::ofstream(out / "terrain.obj", std::ios::app) << "# second edit\n"; }
  m = make(out, "ASC2OBJ_OPTS='--base-depth 3'");
  CHECK(m.code != 0);
  CHECK(m.err.find("already holds an earlier edit") != std::string::npos);
  CHECK(dda_test::file_content(out / "terrain.obj").find("# second edit") != std::string::npos);
  CHECK(dda_test::file_content(out / "terrain.obj.edited").find("# my edit") != std::string::npos);
}

TEST_CASE("pipeline make: a dda-run killed mid-run leaves no results.ddr that the next make takes for done",
          "[pipeline]") {
  const fs::path d = dda_test::scratch_dir("make_killed");
  const fs::path out = d / "out";
  // A BIN whose dda-run streams part of a results file into its output and is then killed (SIGKILL),
  // as dda-run does after its first step.
  const fs::path bin = d / "bin";
  fs::create_directories(bin);
  for (const char* t : {"asc2obj", "obj2blk", "cutblocks", "dda-post"})
    fs::create_symlink(fs::path(DDA_BIN_DIR) / t, bin / t);
  {
    std::ofstream s(bin / "dda-run");
    s << "#!/bin/sh\nwhile [ $# -gt 0 ]; do [ \"$1\" = -o ] && out=$2; shift; done\n"
         "printf '{\"partial\":true}\\n' > \"$out\"\nkill -9 $$\n";
  }
  fs::permissions(bin / "dda-run", fs::perms::owner_all);
  Make m = make(out, "", bin.string());
  CHECK(m.code != 0);
  CHECK_FALSE(fs::exists(out / "results.ddr"));  // before: a 988-step partial file, newer than site.blk
  // The next make (real dda-run) runs the simulation again and goes on to dda-post.
  m = make(out, "");
  INFO(m.err);
  REQUIRE(m.code == 0);
  REQUIRE(fs::exists(out / "results.ddr"));
  CHECK(dda_test::file_content(out / "results.ddr").find("\"partial\"") == std::string::npos);
  CHECK(fs::exists(out / "post/summary.json"));
}
