#include "cut/joint_sets.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace dda {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool parse_number(const std::string& tok, double& v) {
  const char* b = tok.data();
  const char* e = tok.data() + tok.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return !tok.empty() && r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

// Fields of "a, b ,c" or "a b c": empty fields (",,") are kept so they can be reported.
std::vector<std::string> fields(const std::string& s, bool commas_only) {
  std::vector<std::string> out;
  if (commas_only) {
    size_t pos = 0;
    while (true) {
      const size_t end = s.find(',', pos);
      std::string tok = s.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
      const size_t a = tok.find_first_not_of(" \t\r"), b = tok.find_last_not_of(" \t\r");
      out.push_back(a == std::string::npos ? std::string() : tok.substr(a, b - a + 1));
      if (end == std::string::npos) break;
      pos = end + 1;
    }
    return out;
  }
  std::string cur;
  for (char c : s) {
    if (c == ',' || c == ' ' || c == '\t' || c == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// Validates DIP DIPDIR SPACING [OFFSET]; `fail` throws with the caller's location prefix.
template <class Fail>
JointSet make_set(const std::vector<std::string>& f, const Fail& fail) {
  if (f.size() < 3 || f.size() > 4)
    fail("expected DIP,DIPDIR,SPACING[,OFFSET] (" + std::to_string(f.size()) + " values given)");
  const char* names[3] = {"dip", "dip direction", "spacing"};
  double v[3];
  for (int i = 0; i < 3; ++i)
    if (!parse_number(f[static_cast<size_t>(i)], v[i]))
      fail(std::string(names[i]) + " '" + f[static_cast<size_t>(i)] + "' is not a number");
  JointSet j;
  j.dip_deg = v[0];
  j.dipdir_deg = v[1];
  j.spacing = v[2];
  if (!(j.dip_deg >= 0 && j.dip_deg <= 90)) fail("dip " + f[0] + " is outside 0..90 degrees");
  if (!(j.dipdir_deg >= 0 && j.dipdir_deg <= 360)) fail("dip direction " + f[1] + " is outside 0..360 degrees");
  if (j.dipdir_deg == 360) j.dipdir_deg = 0;
  if (!(j.spacing > 0)) fail("spacing " + f[2] + " must be positive (m)");
  if (f.size() == 4) {
    if (f[3] == "random") {
      j.random_offset = true;
    } else if (!parse_number(f[3], j.offset)) {
      fail("offset '" + f[3] + "' is not a number (or the word random)");
    }
  }
  return j;
}

}  // namespace

Vec3 JointSet::normal() const {
  const double d = dip_deg * kPi / 180, a = dipdir_deg * kPi / 180;
  return Vec3(std::sin(d) * std::sin(a), std::sin(d) * std::cos(a), std::cos(d));
}

JointSet parse_joint_set(const std::string& text, const std::string& what) {
  JointSet j = make_set(fields(text, true), [&](const std::string& m) -> void {
    throw InputError(what + " '" + text + "': " + m);
  });
  j.where = what;
  return j;
}

JointSetList parse_joint_set_text(const std::string& text, const std::string& name) {
  JointSetList out;
  std::istringstream in(text);
  std::string line;
  long no = 0;
  while (std::getline(in, line)) {
    ++no;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::vector<std::string> f = fields(line, false);
    if (f.empty()) continue;
    auto fail = [&](const std::string& m) -> void { throw input_error(name, no, m); };
    if (f[0] == "origin") {
      if (f.size() != 4) fail("origin needs X Y Z (map coordinates)");
      double v[3];
      for (int i = 0; i < 3; ++i)
        if (!parse_number(f[static_cast<size_t>(i + 1)], v[i]))
          fail("origin: '" + f[static_cast<size_t>(i + 1)] + "' is not a number");
      if (out.origin) fail("origin given twice");
      out.origin = Vec3(v[0], v[1], v[2]);
      continue;
    }
    if (f[0] == "set") f.erase(f.begin());
    JointSet j = make_set(f, fail);
    j.where = name + ":" + std::to_string(no);
    out.sets.push_back(j);
  }
  if (out.sets.empty()) throw InputError(name + ": no joint set (lines DIP DIPDIR SPACING [OFFSET])");
  return out;
}

JointSetList read_joint_set_file(const std::string& path) { return parse_joint_set_text(read_all(path), path); }

}  // namespace dda
