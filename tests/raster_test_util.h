#pragma once
// Helpers shared by tests/io/test_raster.cpp and tests/tools/test_contours.cpp: a unique temporary directory,
// running a command with captured stderr, reading files, a minimal OBJ reader.
#include <unistd.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "geom/polyhedron.h"

namespace dda_test {

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/dda-raster-test-XXXXXX";
    const char* p = ::mkdtemp(tmpl);
    path = p ? p : "/tmp";
  }
  ~TempDir() {
    if (path.rfind("/tmp/dda-raster-test-", 0) == 0) std::system(("rm -rf '" + path + "'").c_str());
  }
  std::string operator/(const std::string& name) const { return path + "/" + name; }
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

struct Run {
  int code = -1;
  std::string err;
};

/// Runs `cmd` through the shell with stderr captured to a file in `dir`; stdout goes to /dev/null
/// unless the command redirects it.
inline Run run(const std::string& cmd, const TempDir& dir) {
  const std::string errf = dir / "stderr.txt";
  const int st = std::system((cmd + " 2>'" + errf + "'").c_str());
  Run r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = slurp(errf);
  return r;
}

inline std::string bin(const std::string& tool) { return std::string(DDA_BIN_DIR) + "/" + tool; }
inline std::string src(const std::string& rel) { return std::string(DDA_SOURCE_DIR) + "/" + rel; }

/// Minimal OBJ reader: "v x y z" and "f i j k ..." (1-based) lines, as doubles or as floats.
struct Obj {
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<float, 3>> vf;
  std::vector<std::vector<int>> f;  // 0-based
};

inline Obj read_obj(const std::string& text) {
  Obj o;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line[0] == 'v' && line[1] == ' ') {
      const char* p = line.c_str() + 2;
      char* e;
      std::array<double, 3> d;
      std::array<float, 3> fl;
      for (int i = 0; i < 3; ++i) {
        fl[i] = std::strtof(p, &e);
        d[i] = std::strtod(p, &e);
        p = e;
      }
      o.v.push_back(d);
      o.vf.push_back(fl);
    } else if (line.size() > 2 && line[0] == 'f' && line[1] == ' ') {
      std::istringstream fs(line.substr(2));
      std::vector<int> face;
      int i;
      while (fs >> i) face.push_back(i - 1);
      o.f.push_back(face);
    }
  }
  return o;
}

inline dda::Polyhedron to_polyhedron(const Obj& o) {
  dda::Polyhedron p;
  for (const auto& v : o.v) p.vertices.emplace_back(v[0], v[1], v[2]);
  p.faces = o.f;
  return p;
}

}  // namespace dda_test
