#pragma once
// Helpers of the tests that drive the tools and write scratch files.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace dda_test {

/// A fresh directory under the system temp dir, unique per test process and tag.
inline std::filesystem::path scratch_dir(const std::string& tag) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("dda_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string file_content(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Makes samples/<site> through Makefile.pipeline into <build>/validation/<site> (fresh), the log
/// beside it; returns make's exit status (0 = done) and the output folder in `out`.
inline int make_site(const std::string& site, const std::string& make_vars, std::filesystem::path& out) {
  out = std::filesystem::path(DDA_BIN_DIR).parent_path() / "validation" / site;
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out.parent_path());
  const std::string cmd = "make -s -C " + std::string(DDA_SOURCE_DIR) + " -f Makefile.pipeline SITE=samples/" + site +
                          " BIN=" + DDA_BIN_DIR + " OUT=" + out.string() + " " + make_vars + " > " +
                          (out.parent_path() / (site + ".log")).string() + " 2>&1";
  return std::system(cmd.c_str());
}

struct ToolRun {
  int exit_code = -1;  // -1: killed by a signal
  std::string err;
};

/// Runs DDA_BIN_DIR/<name> <args> with stderr captured in <dir>/stderr.txt.
inline ToolRun run_tool_binary(const std::string& name, const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path err = dir / "stderr.txt";
  const std::string cmd = std::string(DDA_BIN_DIR) + "/" + name + " " + args + " 2> " + err.string();
  const int st = std::system(cmd.c_str());
  ToolRun r;
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = file_content(err);
  return r;
}

/// What QGIS (python3-qgis through /usr/bin/python3) makes of a project: one line per layer,
/// "name|valid|features" (features -1 for a raster), sorted by name, then "crs|valid". The script
/// and its output go into `scratch`; `ok` is false when QGIS could not run or read the project.
inline std::string qgis_project_report(const std::filesystem::path& project, const std::filesystem::path& scratch,
                                       bool& ok) {
  std::ofstream(scratch / "open_project.py")
      << "import os, sys\n"
         "os.environ.setdefault('QT_QPA_PLATFORM', 'offscreen')\n"
         "from qgis.core import QgsApplication, QgsProject, QgsVectorLayer\n"
         "app = QgsApplication([], False)\n"
         "app.initQgis()\n"
         "p = QgsProject.instance()\n"
         "if not p.read(sys.argv[1]): sys.exit('cannot read ' + sys.argv[1])\n"
         "for l in sorted(p.mapLayers().values(), key=lambda l: l.name()):\n"
         "    n = l.featureCount() if isinstance(l, QgsVectorLayer) else -1\n"
         "    print('%s|%s|%d' % (l.name(), l.isValid(), n))\n"
         "print('crs|%s' % p.crs().isValid())\n"
         "app.exitQgis()\n";
  const std::filesystem::path out = scratch / "qgis_report.txt";
  const int st = std::system(("/usr/bin/python3 '" + (scratch / "open_project.py").string() + "' '" + project.string() +
                              "' > '" + out.string() + "' 2> '" + (scratch / "qgis_stderr.txt").string() + "'")
                                 .c_str());
  ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
  return file_content(out);
}

}  // namespace dda_test
