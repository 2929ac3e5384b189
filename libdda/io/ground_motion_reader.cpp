// Ground-motion record readers (io/ground_motion_reader.h, docs/ground-motion.md).
#include "io/ground_motion_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_check.h"

namespace dda {
namespace {

// What can run: a record longer than a run can be, or accelerations beyond 1000 g, are refused.
constexpr double kMaxTime = 1e8;     // s
constexpr double kMaxAccel = 1e4;    // m/s^2 after scaling

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool to_number(const std::string& tok, double& v) {
  if (tok.empty()) return false;
  char* end = nullptr;
  v = std::strtod(tok.c_str(), &end);
  return end == tok.c_str() + tok.size() && std::isfinite(v);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The factor from the file's units to m/s^2.
double unit_factor(const std::string& units, const std::string& name) {
  if (units == "g") return kStandardGravity;
  if (units == "m/s2") return 1;
  if (units == "cm/s2" || units == "gal") return 0.01;
  throw InputError(name + ": units " + excerpt(units) + " unknown: use g, m/s2 or cm/s2");
}

std::vector<std::string> fields(const std::string& line) {
  std::string s = line;
  for (char& c : s)
    if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string tok; in >> tok;) out.push_back(tok);
  return out;
}

void finish(GroundMotionRecord& r, const std::string& name, const GroundMotionRequest& q, double factor,
            const std::vector<double>& t, const std::vector<Vec3>& a, const std::vector<long>& lines) {
  if (t.size() < 2) throw InputError(name + ": a record needs at least 2 samples (it has " + std::to_string(t.size()) + ")");
  r.scale = q.scale;
  r.start = q.start;
  r.t.resize(t.size());
  r.a.resize(a.size());
  for (size_t k = 0; k < t.size(); ++k) {
    if (k > 0 && t[k] < t[k - 1])
      throw input_error(name, lines[k], "time " + num(t[k]) + " s is before the previous sample's (" +
                                            num(t[k - 1]) + " s): times must not decrease");
    if (std::fabs(t[k]) > kMaxTime) throw input_error(name, lines[k], "time beyond 1e8 s");
    r.t[k] = q.start + t[k];
    r.a[k] = (factor * q.scale) * a[k];
    if (!(r.a[k].norm() <= kMaxAccel))
      throw input_error(name, lines[k], "acceleration " + num(r.a[k].norm()) +
                                            " m/s^2 after units and scale is beyond 1e4 m/s^2 (about 1000 g): check units and scale");
  }
  integrate_ground_record(r);
}

GroundMotionRecord parse_csv(const std::string& text, const std::string& name, const GroundMotionRequest& q) {
  GroundMotionRecord r;
  r.format = "csv";
  r.units = q.units.empty() ? "m/s2" : q.units;
  const double factor = unit_factor(r.units, name);
  std::istringstream in(text);
  std::string raw;
  long line = 0;
  size_t columns = 0;
  bool header_seen = false;
  std::vector<double> t;
  std::vector<Vec3> a;
  std::vector<long> lines;
  while (std::getline(in, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    const std::vector<std::string> f = fields(raw);
    if (f.empty()) continue;
    double first = 0;
    if (!to_number(f[0], first)) {
      if (header_seen || !t.empty())
        throw input_error(name, line, excerpt(f[0]) + " is not a number (one header line is allowed, before the data)");
      header_seen = true;  // column names
      continue;
    }
    if (columns == 0) {
      columns = f.size();
      if (columns != 2 && columns != 4)
        throw input_error(name, line, std::to_string(columns) + " columns: a record has 't ax ay az' (three components) "
                                      "or 't a' (one component, with 'direction' in the run control)");
      r.one_component = columns == 2;
      if (r.one_component && !q.has_direction)
        throw input_error(name, line, "one component ('t a'): give its direction in the run control (direction X Y Z)");
      if (!r.one_component && q.has_direction)
        throw input_error(name, line, "three components ('t ax ay az') are in model axes: 'direction' is only for one-component records");
    }
    if (f.size() != columns)
      throw input_error(name, line, std::to_string(f.size()) + " columns; the first data line has " + std::to_string(columns));
    double v[4] = {0, 0, 0, 0};
    for (size_t c = 0; c < columns; ++c)
      if (!to_number(f[c], v[c])) throw input_error(name, line, "column " + std::to_string(c + 1) + ": " + excerpt(f[c]) + " is not a finite number");
    t.push_back(v[0]);
    a.push_back(r.one_component ? Vec3(v[1] * q.direction) : Vec3(v[1], v[2], v[3]));
    lines.push_back(line);
  }
  if (r.one_component) r.direction = q.direction;
  finish(r, name, q, factor, t, a, lines);
  return r;
}

// PEER NGA .AT2: 3 header lines (the third names the units), a fourth with NPTS and DT
// ("NPTS=  3930, DT=   .0100 SEC", or the older "3930  .0100  NPTS, DT"), then NPTS values,
// any number per line, sample k at time k DT.
GroundMotionRecord parse_at2(const std::string& text, const std::string& name, const GroundMotionRequest& q) {
  GroundMotionRecord r;
  r.format = "at2";
  r.one_component = true;
  if (!q.has_direction)
    throw InputError(name + ": an AT2 record has one component: give its direction in the run control (direction X Y Z)");
  r.direction = q.direction;
  std::istringstream in(text);
  std::string raw, units_line, npts_line;
  long line = 0;
  for (; line < 4 && std::getline(in, raw); ++line) {
    if (line == 2) units_line = raw;
    if (line == 3) npts_line = raw;
  }
  if (line < 4) throw input_error(name, line, "an AT2 file has 4 header lines (title, event, units, NPTS and DT); it ends here");
  std::string units = q.units;
  const std::string ul = lower(units_line);
  if (units.empty()) {
    if (ul.find("units of g") != std::string::npos) units = "g";
    else if (ul.find("cm/s") != std::string::npos || ul.find("gal") != std::string::npos) units = "cm/s2";
    else if (ul.find("m/s") != std::string::npos) units = "m/s2";
    else throw input_error(name, 3, "no units found (expected e.g. 'UNITS OF G'): give units in the run control");
  }
  r.units = units;
  const double factor = unit_factor(units, name);
  // NPTS and DT
  double npts = -1, dt = -1;
  {
    std::string s = npts_line;
    const std::string sl = lower(s);
    const size_t pn = sl.find("npts"), pd = sl.find("dt");
    std::vector<double> nums;
    std::string cleaned = s;
    for (char& c : cleaned)
      if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E')) c = ' ';
    if (pn != std::string::npos && pd != std::string::npos && sl.find('=') != std::string::npos) {
      auto after = [&](size_t pos) {  // the first number after "NAME="
        const size_t eq = s.find('=', pos);
        if (eq == std::string::npos) return -1.0;
        std::istringstream ns(cleaned.substr(eq + 1));
        std::string tok;
        double v = -1;
        return (ns >> tok && to_number(tok, v)) ? v : -1.0;
      };
      npts = after(pn);
      dt = after(pd);
    } else {
      std::istringstream ns(cleaned);
      std::string t1, t2;
      if (ns >> t1 >> t2) {
        if (!to_number(t1, npts)) npts = -1;
        if (!to_number(t2, dt)) dt = -1;
      }
    }
  }
  if (!(npts >= 2) || npts != std::floor(npts) || npts > 1e9)
    throw input_error(name, 4, "NPTS not found or not a whole number >= 2 (expected e.g. 'NPTS=  3930, DT=   .0100 SEC')");
  if (!(dt > 0) || dt * npts > kMaxTime) throw input_error(name, 4, "DT not found or not > 0 (expected e.g. 'NPTS=  3930, DT=   .0100 SEC')");
  const size_t n = static_cast<size_t>(npts);
  std::vector<double> t;
  std::vector<Vec3> a;
  std::vector<long> lines;
  while (std::getline(in, raw)) {
    ++line;
    for (const std::string& tok : fields(raw)) {
      double v = 0;
      if (!to_number(tok, v)) throw input_error(name, line, excerpt(tok) + " is not a finite number");
      if (a.size() == n) throw input_error(name, line, "more values than NPTS = " + std::to_string(n));
      t.push_back(static_cast<double>(a.size()) * dt);
      a.push_back(v * q.direction);
      lines.push_back(line);
    }
  }
  if (a.size() != n)
    throw input_error(name, line, "the file ends after " + std::to_string(a.size()) + " values; NPTS (line 4) says " + std::to_string(n));
  finish(r, name, q, factor, t, a, lines);
  return r;
}

}  // namespace

GroundMotionRecord parse_ground_motion(const std::string& text, const std::string& name,
                                       const GroundMotionRequest& request) {
  check_no_nul(text, name);
  GroundMotionRequest q = request;
  if (q.has_direction) {
    if (!(q.direction.norm() > 0)) throw InputError(name + ": the record's direction is zero");
    q.direction.normalize();
  }
  const std::string l = lower(name);
  GroundMotionRecord r = l.size() > 4 && l.compare(l.size() - 4, 4, ".at2") == 0 ? parse_at2(text, name, q)
                                                                                 : parse_csv(text, name, q);
  r.digest = fnv1a(text);
  return r;
}

GroundMotionRecord read_ground_motion(const GroundMotionRequest& q) {
  return parse_ground_motion(read_all(q.path), q.path, q);
}

}  // namespace dda
