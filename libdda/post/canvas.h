#pragma once
// A small RGB raster canvas for the plan-view picture (post-processing only): filled triangles,
// thick lines, discs, 5x7 bitmap text, and PNG output through GDAL's PNG driver.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace dda::post {

using Rgb = std::array<uint8_t, 3>;

class Canvas {
 public:
  Canvas(int width, int height, Rgb background);
  int width() const { return w_; }
  int height() const { return h_; }
  void set(int x, int y, Rgb c, double alpha = 1);
  Rgb get(int x, int y) const;
  /// Triangle in pixel coordinates (x right, y down; pixel centres at +0.5): sets mask pixels.
  static void fill_triangle(std::vector<uint8_t>& mask, int w, int h, const double* xa, const double* ya);
  /// Blends colour c with `alpha` into every pixel whose mask entry is set.
  void blend_mask(const std::vector<uint8_t>& mask, Rgb c, double alpha);
  void line(double x0, double y0, double x1, double y1, Rgb c, double width);
  void disc(double x, double y, double radius, Rgb c);
  void rect(int x0, int y0, int x1, int y1, Rgb c);  // filled, inclusive
  /// Upper-case 5x7 text (lower case is drawn as upper case), top-left at (x, y), `scale` px/dot.
  void text(int x, int y, const std::string& s, Rgb c, int scale = 2);
  static int text_width(const std::string& s, int scale = 2) { return static_cast<int>(s.size()) * 6 * scale; }
  /// Writes a PNG (GDAL PNG driver, CreateCopy from a MEM dataset), atomically.
  void write_png(const std::string& path) const;

 private:
  int w_, h_;
  std::vector<uint8_t> px_;
};

}  // namespace dda::post
