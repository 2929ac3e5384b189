#pragma once
// ESRI ASCII grids (.asc) checked as text before GDAL reads them: GDAL's AAIGrid driver silently
// accepts truncated files and junk, and its errors name no line.
#include <string>

namespace dda {

/// Elevations past this are not terrain (1e308 would become FLT_MAX in GDAL's float grid and a
/// base 3.4e37 m deep): refused naming the value.
constexpr double kMaxElevation = 1e7;  // m

/// Layout facts from the check, used to name lines in later messages.
struct AsciiLayout {
  bool valid = false;
  bool row_per_line = false;  // data row r is on line first_data_line + r
  long first_data_line = 0;
};

/// Strict check of ESRI ASCII grid text: header keywords and values, exactly ncols x nrows finite
/// numbers, and one-row-per-line layouts agreeing with ncols. Throws InputError "name:line: what".
AsciiLayout check_ascii_grid(const std::string& text, const std::string& name);
/// check_ascii_grid without the layout.
void validate_ascii_grid(const std::string& text, const std::string& name);

/// True if the text starts like an ESRI ASCII grid header (first word ncols/nrows/xll.../cellsize).
bool looks_like_ascii_grid(const std::string& text);

}  // namespace dda
