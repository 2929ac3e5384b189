#include "post/canvas.h"

#include <gdal.h>
#include <cpl_string.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "util/error.h"

namespace dda::post {
namespace {

// 5x7 glyphs, one string of 35 bits per character, rows from the top.
struct Glyph { char c; const char* rows; };
const Glyph kGlyphs[] = {
    {'0', "01110100011001110101110011000101110"}, {'1', "00100011000010000100001000010001110"},
    {'2', "01110100010000100010001000100011111"}, {'3', "11111000100010000010000011000101110"},
    {'4', "00010001100101010010111110001000010"}, {'5', "11111100001111000001000011000101110"},
    {'6', "00110010001000011110100011000101110"}, {'7', "11111000010001000100010000100001000"},
    {'8', "01110100011000101110100011000101110"}, {'9', "01110100011000101111000010001001100"},
    {'A', "01110100011000110001111111000110001"}, {'B', "11110100011000111110100011000111110"},
    {'C', "01110100011000010000100001000101110"}, {'D', "11100100101000110001100011001011100"},
    {'E', "11111100001000011110100001000011111"}, {'F', "11111100001000011110100001000010000"},
    {'G', "01110100011000010111100011000101111"}, {'H', "10001100011000111111100011000110001"},
    {'I', "01110001000010000100001000010001110"}, {'J', "00111000100001000010000101001001100"},
    {'K', "10001100101010011000101001001010001"}, {'L', "10000100001000010000100001000011111"},
    {'M', "10001110111010110101100011000110001"}, {'N', "10001100011100110101100111000110001"},
    {'O', "01110100011000110001100011000101110"}, {'P', "11110100011000111110100001000010000"},
    {'Q', "01110100011000110001101011001001101"}, {'R', "11110100011000111110101001001010001"},
    {'S', "01111100001000001110000010000111110"}, {'T', "11111001000010000100001000010000100"},
    {'U', "10001100011000110001100011000101110"}, {'V', "10001100011000110001100010101000100"},
    {'W', "10001100011000110101101011010101010"}, {'X', "10001100010101000100010101000110001"},
    {'Y', "10001100011000101010001000010000100"}, {'Z', "11111000010001000100010001000011111"},
    {'.', "00000000000000000000000000110001100"}, {'-', "00000000000000011111000000000000000"},
    {':', "00000011000110000000011000110000000"}, {'/', "00001000010001000100010001000010000"},
    {'(', "00010001000100001000010000010000010"}, {')', "01000001000001000010000100010001000"},
    {',', "00000000000000000000011000010001000"}, {'=', "00000000001111100000111110000000000"},
    {'+', "00000001000010011111001000010000000"}, {'%', "11000110010001000100010001001100011"},
    {'>', "01000001000001000001000100010001000"}, {'<', "00010001000100010000010000010000010"},
};

const char* glyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kGlyphs)
    if (g.c == c) return g.rows;
  return nullptr;
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb background) : w_(width), h_(height) {
  px_.resize(static_cast<size_t>(w_) * h_ * 3);
  for (size_t k = 0; k < px_.size(); k += 3) std::copy(background.begin(), background.end(), px_.begin() + k);
}

void Canvas::set(int x, int y, Rgb c, double alpha) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  uint8_t* p = &px_[(static_cast<size_t>(y) * w_ + x) * 3];
  for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(std::lround(p[k] * (1 - alpha) + c[k] * alpha));
}

Rgb Canvas::get(int x, int y) const {
  const uint8_t* p = &px_[(static_cast<size_t>(y) * w_ + x) * 3];
  return {p[0], p[1], p[2]};
}

void Canvas::fill_triangle(std::vector<uint8_t>& mask, int w, int h, const double* xa, const double* ya) {
  const double area = (xa[1] - xa[0]) * (ya[2] - ya[0]) - (xa[2] - xa[0]) * (ya[1] - ya[0]);
  if (area == 0) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({xa[0], xa[1], xa[2]}))));
  const int x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({xa[0], xa[1], xa[2]}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ya[0], ya[1], ya[2]}))));
  const int y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({ya[0], ya[1], ya[2]}))));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      bool in = true;
      for (int k = 0; k < 3 && in; ++k) {
        const int j = (k + 1) % 3;
        const double e = (xa[j] - xa[k]) * (py - ya[k]) - (px - xa[k]) * (ya[j] - ya[k]);
        in = area > 0 ? e >= 0 : e <= 0;
      }
      if (in) mask[static_cast<size_t>(y) * w + x] = 1;
    }
}

void Canvas::blend_mask(const std::vector<uint8_t>& mask, Rgb c, double alpha) {
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x)
      if (mask[static_cast<size_t>(y) * w_ + x]) set(x, y, c, alpha);
}

void Canvas::disc(double cx, double cy, double r, Rgb c) {
  for (int y = static_cast<int>(std::floor(cy - r)); y <= static_cast<int>(std::ceil(cy + r)); ++y)
    for (int x = static_cast<int>(std::floor(cx - r)); x <= static_cast<int>(std::ceil(cx + r)); ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d <= r + 0.5) set(x, y, c, std::clamp(r + 0.5 - d, 0.0, 1.0));
    }
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, double width) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = std::max(1, static_cast<int>(std::ceil(len / 0.5)));
  std::vector<uint8_t> mask(static_cast<size_t>(w_) * h_, 0);
  const double r = width / 2;
  // stamp squares along the line into a mask so overlapping stamps do not darken the line
  for (int k = 0; k <= n; ++k) {
    const double x = x0 + (x1 - x0) * k / n, y = y0 + (y1 - y0) * k / n;
    for (int yy = static_cast<int>(std::floor(y - r)); yy <= static_cast<int>(std::floor(y + r)); ++yy)
      for (int xx = static_cast<int>(std::floor(x - r)); xx <= static_cast<int>(std::floor(x + r)); ++xx)
        if (xx >= 0 && yy >= 0 && xx < w_ && yy < h_ && std::hypot(xx + 0.5 - x, yy + 0.5 - y) <= r + 0.3)
          mask[static_cast<size_t>(yy) * w_ + xx] = 1;
  }
  const int bx0 = std::max(0, static_cast<int>(std::min(x0, x1) - r - 1)), bx1 = std::min(w_ - 1, static_cast<int>(std::max(x0, x1) + r + 1));
  const int by0 = std::max(0, static_cast<int>(std::min(y0, y1) - r - 1)), by1 = std::min(h_ - 1, static_cast<int>(std::max(y0, y1) + r + 1));
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x)
      if (mask[static_cast<size_t>(y) * w_ + x]) set(x, y, c);
}

void Canvas::rect(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) set(x, y, c);
}

void Canvas::text(int x, int y, const std::string& s, Rgb c, int scale) {
  for (size_t i = 0; i < s.size(); ++i) {
    const char* g = glyph(s[i]);
    if (!g) continue;
    for (int r = 0; r < 7; ++r)
      for (int q = 0; q < 5; ++q)
        if (g[r * 5 + q] == '1')
          rect(x + static_cast<int>(i) * 6 * scale + q * scale, y + r * scale,
               x + static_cast<int>(i) * 6 * scale + q * scale + scale - 1, y + r * scale + scale - 1, c);
  }
}

void Canvas::write_png(const std::string& path) const {
  GDALAllRegister();
  GDALDriverH mem = GDALGetDriverByName("MEM");
  GDALDriverH png = GDALGetDriverByName("PNG");
  if (!mem || !png) throw InputError(path + ": GDAL has no MEM/PNG driver");
  GDALDatasetH ds = GDALCreate(mem, "", w_, h_, 3, GDT_Byte, nullptr);
  if (!ds) throw InputError(path + ": out of memory");
  std::vector<uint8_t> band(static_cast<size_t>(w_) * h_);
  for (int b = 0; b < 3; ++b) {
    for (size_t k = 0; k < band.size(); ++k) band[k] = px_[k * 3 + static_cast<size_t>(b)];
    if (GDALRasterIO(GDALGetRasterBand(ds, b + 1), GF_Write, 0, 0, w_, h_, band.data(), w_, h_, GDT_Byte, 0, 0) != CE_None) {
      GDALClose(ds);
      throw InputError(path + ": cannot fill the image");
    }
  }
  const std::string tmp = path + ".tmp" + std::to_string(::getpid()) + ".png";
  GDALDatasetH out = GDALCreateCopy(png, tmp.c_str(), ds, FALSE, nullptr, nullptr, nullptr);
  GDALClose(ds);
  if (!out) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write the PNG (" + std::string(CPLGetLastErrorMsg()) + ")");
  }
  GDALClose(out);
  std::remove((tmp + ".aux.xml").c_str());
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot rename the temporary onto the target");
  }
}

}  // namespace dda::post
