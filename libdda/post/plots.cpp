// png/: the pictures, drawn by tools/dda-post/dda_plots.py (matplotlib) from the files dda-post
// has written; dda-post only runs it and reports what went wrong.
#include <cstdio>
#include <sstream>

#include "post/post_internal.h"

namespace dda::post {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void run_plots(const PostOptions& opt, PostReport& rep) {
  std::string cmd = shell_quote(opt.python) + " " + shell_quote(opt.plot_script) + " " + shell_quote(opt.outdir) +
                    " --size " + std::to_string(opt.png_max_size);
  if (!opt.site.empty()) cmd += " --site " + shell_quote(opt.site);
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    rep.warnings.push_back(opt.plot_script + ": cannot run " + opt.python + ": no pictures");
    return;
  }
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  const int status = ::pclose(p);
  std::istringstream lines(text);
  std::string line, last;
  std::vector<std::string> files;
  while (std::getline(lines, line))
    if (!line.empty()) {
      last = line;
      if (line.rfind(opt.outdir, 0) == 0) files.push_back(line);
    }
  if (status != 0) {
    rep.warnings.push_back(opt.plot_script + ": pictures failed (" + (last.empty() ? "exit status " + std::to_string(status) : last) +
                           "); it needs " + opt.python + " with python3-matplotlib, python3-gdal and python3-pil");
    return;
  }
  for (const std::string& f : files) rep.written.push_back(f);
}

}  // namespace dda::post
