// [io][ground_motion] Ground-motion records (docs/ground-motion.md): CSV and PEER NGA AT2, units,
// scale, start and direction from the run control's `ground_motion` lines, and one-line errors
// naming the file and the line.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "io/ground_motion_reader.h"
#include "io/run_control.h"
#include "util/error.h"
#include "../tool_test_util.h"

using namespace dda;
namespace fs = std::filesystem;

namespace {

const char* kAt2 =
    "PEER NGA STRONG MOTION DATABASE RECORD\n"
    "SYNTHETIC, TEST STATION, 000\n"
    "ACCELERATION TIME SERIES IN UNITS OF G\n"
    "NPTS=    5, DT=   .0100 SEC\n"
    "  .1000000E+00  .2000000E+00 -.1000000E+00\n"
    "  .0000000E+00  .5000000E-01\n";

std::string error_of(const std::string& text, const std::string& name, const GroundMotionRequest& q) {
  try {
    parse_ground_motion(text, name, q);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

GroundMotionRequest along(const Vec3& d) {
  GroundMotionRequest q;
  q.has_direction = true;
  q.direction = d.normalized();
  return q;
}

}  // namespace

TEST_CASE("AT2: NPTS values at k DT in g, along the direction, scaled and shifted by start", "[io][ground_motion]") {
  // Fact: the PEER NGA format's fourth line gives NPTS and DT, its third the units (G here).
  GroundMotionRequest q = along(Vec3(0, 1, 0));
  q.scale = 2;
  q.start = 1.5;
  const GroundMotionRecord r = parse_ground_motion(kAt2, "rec.AT2", q);
  CHECK(r.format == "at2");
  CHECK(r.units == "g");
  REQUIRE(r.t.size() == 5);
  CHECK(r.t[0] == 1.5);
  CHECK(r.t[4] == Approx(1.54));
  CHECK(r.a[1].y() == Approx(2 * 0.2 * kStandardGravity));
  CHECK(r.a[1].x() == 0);
  CHECK(r.a[2].y() == Approx(-2 * 0.1 * kStandardGravity));
  // the older layout "NPTS DT" without names reads the same
  std::string old = kAt2;
  old.replace(old.find("NPTS="), std::string("NPTS=    5, DT=   .0100 SEC").size(), "    5   .0100   NPTS, DT");
  const GroundMotionRecord r2 = parse_ground_motion(old, "rec.at2", q);
  CHECK(r2.t == r.t);
  CHECK(r2.a == r.a);
}

TEST_CASE("AT2 and CSV errors name the file and the line", "[io][ground_motion]") {
  // Fact: bad input is refused in one line, file:line: what.
  std::string fewer = kAt2;
  fewer.resize(fewer.rfind("  .0000000E+00"));
  CHECK(error_of(fewer, "r.at2", along(Vec3::UnitX())) == "r.at2:5: the file ends after 3 values; NPTS (line 4) says 5");
  std::string bad = kAt2;
  bad.replace(bad.find("-.1000000E+00"), 13, "-.1000000X+00");
  CHECK(error_of(bad, "r.at2", along(Vec3::UnitX())) == "r.at2:5: '-.1000000X+00' is not a finite number");
  std::string nonpts = kAt2;
  nonpts.replace(nonpts.find("NPTS="), std::string("NPTS=    5, DT=   .0100 SEC").size(), "SAMPLES AND STEP");
  CHECK(error_of(nonpts, "r.at2", along(Vec3::UnitX())).rfind("r.at2:4: NPTS not found", 0) == 0);
  CHECK(error_of(kAt2, "r.at2", GroundMotionRequest{}).find("give its direction") != std::string::npos);
  // CSV
  CHECK(error_of("t,ax,ay,az\n0,0,0,0\n0.1,1,2\n", "q.csv", {}) == "q.csv:3: 3 columns; the first data line has 4");
  CHECK(error_of("t,ax,ay,az\n0,0,0,0\n0.1,1,x,0\n", "q.csv", {}) == "q.csv:3: column 3: 'x' is not a finite number");
  CHECK(error_of("0,0,0,0\n0.2,1,0,0\n0.1,1,0,0\n", "q.csv", {}) == "q.csv:3: time 0.1 s is before the previous sample's (0.2 s): times must not decrease");
  CHECK(error_of("0 1 2\n", "q.csv", {}).rfind("q.csv:1: 3 columns: a record has", 0) == 0);
  CHECK(error_of("t a\n0 1\n1 1\n", "q.csv", {}).rfind("q.csv:2: one component", 0) == 0);
  CHECK(error_of("0 1 0 0\n1 1 0 0\n", "q.csv", along(Vec3::UnitX())).rfind("q.csv:1: three components", 0) == 0);
  GroundMotionRequest huge;
  huge.units = "g";
  huge.scale = 1000;
  CHECK(error_of("0 2 0 0\n1 2 0 0\n", "q.csv", huge).rfind("q.csv:1: acceleration", 0) == 0);
  CHECK(error_of("0 2 0 0\n", "q.csv", {}) == "q.csv: a record needs at least 2 samples (it has 1)");
}

TEST_CASE("run control ground_motion: repeatable, files from the control's folder, resolved with the record's digest",
          "[io][ground_motion]") {
  // Fact: records add up; the resolved run control names each record's content (a restart with a
  // changed record file is refused because the checkpoint's run control differs).
  const fs::path d = dda_test::scratch_dir("ground_motion_ctl");
  std::ofstream(d / "xyz.csv") << "# time, three components in g\nt,ax,ay,az\n0,0,0,0\n1,0.1,0.2,-0.05\n2,0,0,0\n";
  std::ofstream(d / "ns.at2") << kAt2;
  const std::string ctl = (d / "run.ctl").string();
  const RunControl rc = parse_run_control("end_time 1\nground_motion xyz.csv units g scale 0.5\n"
                                          "ground_motion ns.at2 direction 0 2 0 start 0.25\n", ctl);
  REQUIRE(rc.ground_motion.size() == 2);
  CHECK(rc.ground_motion[0].a[1].isApprox(0.5 * kStandardGravity * Vec3(0.1, 0.2, -0.05)));
  CHECK(rc.ground_motion[1].t[0] == 0.25);
  CHECK(rc.ground_motion[1].direction == Vec3::UnitY());
  const std::string text = format_run_control(rc);
  CHECK(text.find("ground_motion xyz.csv units g scale 0.5 start 0  # csv, 3 samples, t 0 to 2 s, fnv1a ") != std::string::npos);
  CHECK(text.find("ground_motion ns.at2 units g scale 1 start 0.25 direction 0 1 0  # at2, 5 samples") != std::string::npos);
  CHECK(format_run_control(parse_run_control(text, ctl)) == text);  // it reads back to itself
  // a changed record changes the resolved run control
  std::ofstream(d / "xyz.csv") << "t,ax,ay,az\n0,0,0,0\n1,0.1,0.2,-0.04\n2,0,0,0\n";
  CHECK(format_run_control(parse_run_control(text, ctl)) != text);
  // errors: the run control's line, and the record's file and line
  auto err = [&](const std::string& t) {
    try {
      parse_run_control("end_time 1\n" + t, ctl);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(err("ground_motion xyz.csv scale\n") == ctl + ":2: ground_motion 'xyz.csv': scale needs a value");
  CHECK(err("ground_motion xyz.csv units furlong\n") == ctl + ":2: ground_motion 'xyz.csv': units must be g, m/s2 or cm/s2 (got 'furlong')");
  CHECK(err("ground_motion xyz.csv speed 2\n").rfind(ctl + ":2: ground_motion 'xyz.csv': unknown option 'speed'", 0) == 0);
  CHECK(err("ground_motion xyz.csv direction 0 0 0\n") == ctl + ":2: ground_motion 'xyz.csv': direction must not be zero");
  CHECK(err("ground_motion xyz.csv direction 1 0 0\n").rfind(ctl + ":2: ground_motion: " + (d / "xyz.csv").string() + ":2: three components", 0) == 0);
  CHECK(err("ground_motion missing.csv\n").rfind(ctl + ":2: ground_motion: ", 0) == 0);
  fs::remove_all(d);
}
