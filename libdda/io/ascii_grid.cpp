#include "io/ascii_grid.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "util/text_check.h"

namespace dda {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

AsciiLayout check_ascii_grid(const std::string& text, const std::string& name) {
  check_no_nul(text, name);
  AsciiLayout layout;
  long ncols = -1, nrows = -1;
  bool have_x = false, have_y = false, have_cs = false, have_dx = false, have_dy = false, have_nodata = false;
  double nodata_v = 0;
  size_t pos = 0;
  long line_no = 0;
  auto next_line = [&](std::string_view& line) -> bool {
    if (pos >= text.size()) return false;
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    line = std::string_view(text).substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    return true;
  };
  auto split = [](std::string_view line, std::vector<std::string_view>& toks) {
    toks.clear();
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == ',')) ++i;
      if (i >= line.size()) break;
      size_t j = i;
      while (j < line.size() && !(line[j] == ' ' || line[j] == '\t' || line[j] == '\r' || line[j] == ',')) ++j;
      toks.push_back(line.substr(i, j - i));
      i = j;
    }
  };
  auto parse_double = [](std::string_view t, double& v) {
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (b != e && *b == '+') ++b;
    auto r = std::from_chars(b, e, v);
    return r.ec == std::errc() && r.ptr == e;
  };
  std::vector<std::string_view> toks;
  std::string_view line;
  // Header.
  bool pending = false;  // `line` holds the first data line
  while (next_line(line)) {
    split(line, toks);
    if (toks.empty()) continue;
    const std::string key = lower(std::string(toks[0]));
    const bool known = key == "ncols" || key == "nrows" || key == "xllcorner" || key == "xllcenter" ||
                       key == "yllcorner" || key == "yllcenter" || key == "cellsize" || key == "dx" ||
                       key == "dy" || key == "nodata_value" || key == "nbits" || key == "pixeltype" ||
                       key == "byteorder" || key == "layout";
    if (!known) {
      const char c = toks[0][0];
      const bool numeric_start = std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
      if (!numeric_start && ncols < 0 && nrows < 0)
        throw input_error(name, line_no, "unknown header keyword " + excerpt(toks[0]) +
                                             " (an ESRI ASCII grid starts with ncols, nrows, xllcorner, "
                                             "yllcorner, cellsize, NODATA_value)");
      pending = true;
      break;
    }
    if (toks.size() != 2)
      throw input_error(name, line_no, "header line " + excerpt(toks[0]) + " must have exactly one value");
    double v;
    if (!parse_double(toks[1], v) || !std::isfinite(v))
      throw input_error(name, line_no, "header " + std::string(toks[0]) + ": " + excerpt(toks[1]) +
                                           " is not a finite number");
    if (key == "ncols" || key == "nrows") {
      if (v != std::floor(v) || v < 1 || v > 1e8)
        throw input_error(name, line_no, "header " + key + ": " + excerpt(toks[1]) + " is not a positive integer");
      (key == "ncols" ? ncols : nrows) = static_cast<long>(v);
    } else if (key == "nodata_value") {
      have_nodata = true;
      nodata_v = v;
    } else if (key == "xllcorner" || key == "xllcenter") {
      have_x = true;
    } else if (key == "yllcorner" || key == "yllcenter") {
      have_y = true;
    } else if (key == "cellsize" || key == "dx" || key == "dy") {
      if (!(v > 0)) throw input_error(name, line_no, "header " + key + " must be > 0");
      (key == "cellsize" ? have_cs : key == "dx" ? have_dx : have_dy) = true;
    }
  }
  const long header_end = line_no - (pending ? 1 : 0);
  auto missing = [&](const char* what) {
    return input_error(name, std::max(1L, header_end), std::string("header lacks '") + what + "'");
  };
  if (ncols < 0) throw missing("ncols");
  if (nrows < 0) throw missing("nrows");
  if (!have_x) throw missing("xllcorner");
  if (!have_y) throw missing("yllcorner");
  if (!have_cs && !(have_dx && have_dy)) throw missing("cellsize");
  const long long expected = static_cast<long long>(ncols) * nrows;
  long long count = 0;
  long data_lines = 0, first_data_line = 0, last_line = header_end;
  long uniform = -1;  // tokens per data line if all equal, -2 if not
  long first_bad_len_line = 0, first_bad_len = 0;
  bool first = true;
  while (pending || next_line(line)) {
    pending = false;
    split(line, toks);
    if (toks.empty()) continue;
    if (first) first_data_line = line_no;
    first = false;
    ++data_lines;
    last_line = line_no;
    const long n = static_cast<long>(toks.size());
    if (uniform == -1) uniform = n;
    else if (uniform != n) uniform = -2;
    if (n != ncols && first_bad_len_line == 0) {
      first_bad_len_line = line_no;
      first_bad_len = n;
    }
    for (long k = 0; k < n; ++k) {
      double v;
      if (!parse_double(toks[k], v))
        throw input_error(name, line_no, "value " + std::to_string(k + 1) + " on the line: " +
                                             excerpt(toks[k]) + " is not a number");
      if (std::isnan(v))
        throw input_error(name, line_no, "value " + std::to_string(k + 1) +
                                             " on the line is NaN (mark holes with NODATA_value)");
      if (!std::isfinite(v))
        throw input_error(name, line_no, "value " + std::to_string(k + 1) + " on the line is infinite");
      if (std::fabs(v) > kMaxElevation && !(have_nodata && v == nodata_v))
        throw input_error(name, line_no, "value " + std::to_string(k + 1) + " on the line, " + excerpt(toks[k]) +
                                             ", is not an elevation (more than 1e7 m from zero)");
      if (++count > expected)
        throw input_error(name, line_no, "more values than the header's ncols x nrows = " +
                                             std::to_string(ncols) + " x " + std::to_string(nrows) + " = " +
                                             std::to_string(expected) + " (the header lies about ncols/nrows?)");
    }
  }
  if (count < expected)
    throw input_error(name, last_line, "file ends after " + std::to_string(count) + " of ncols x nrows = " +
                                           std::to_string(ncols) + " x " + std::to_string(nrows) + " = " +
                                           std::to_string(expected) +
                                           " values (truncated, or the header lies about ncols/nrows)");
  // One row per line is the usual layout: then every line must hold ncols values.
  if (first_bad_len_line != 0 && (data_lines == nrows || (uniform > 0 && data_lines > 1)))
    throw input_error(name, first_bad_len_line, "line holds " + std::to_string(first_bad_len) +
                                                    " values but the header says ncols " + std::to_string(ncols) +
                                                    " (the header lies about ncols/nrows?)");
  layout.valid = true;
  layout.row_per_line = data_lines == nrows && first_bad_len_line == 0;
  layout.first_data_line = first_data_line;
  return layout;
}


void validate_ascii_grid(const std::string& text, const std::string& name) {
  check_ascii_grid(text, name);
}

bool looks_like_ascii_grid(const std::string& text) {
  size_t i = text.find_first_not_of(" \t\r\n");
  if (i == std::string::npos) return false;
  size_t j = text.find_first_of(" \t\r\n", i);
  const std::string w = lower(text.substr(i, j == std::string::npos ? std::string::npos : j - i));
  return w == "ncols" || w == "nrows" || w == "xllcorner" || w == "xllcenter" || w == "yllcorner" ||
         w == "yllcenter" || w == "cellsize";
}

}  // namespace dda
