#pragma once
// The one way libdda talks to GDAL: drivers registered once, datasets owned by a unique_ptr that
// closes them, and GDAL's error messages collected (not printed) so that our one-line errors can
// quote them.
#include <memory>
#include <string>
#include <vector>

#include <gdal_priv.h>

namespace dda {

/// Registers GDAL's drivers (once per process; safe from any thread).
void gdal_register();

/// While alive, GDAL errors of this thread go here instead of stderr; restores the previous handler.
class GdalErrors {
 public:
  GdalErrors();
  ~GdalErrors();
  GdalErrors(const GdalErrors&) = delete;
  GdalErrors& operator=(const GdalErrors&) = delete;
  /// The last failure message (one line), or `fallback` if GDAL reported none.
  std::string last(const std::string& fallback = "unknown GDAL error") const;

 private:
  static void CPL_STDCALL handler(CPLErr cls, CPLErrorNum num, const char* msg);
  std::string last_;
};

struct GdalDatasetCloser {
  void operator()(GDALDataset* ds) const;
};
/// An open dataset, closed (and, for a writer, flushed) when it goes out of scope.
using GdalDataset = std::unique_ptr<GDALDataset, GdalDatasetCloser>;

/// Owns a dataset that GDAL's C API returned (GDALCreate, GDALWarp, ...).
inline GdalDataset gdal_adopt(GDALDatasetH h) { return GdalDataset(GDALDataset::FromHandle(h)); }
/// The C API handle of an owned dataset.
inline GDALDatasetH gdal_handle(const GdalDataset& d) { return GDALDataset::ToHandle(d.get()); }

/// GDALOpenEx with `flags` (GDAL_OF_RASTER / GDAL_OF_VECTOR, ...), read-only; null if GDAL cannot
/// open it (the reason is in an active GdalErrors). Registers the drivers first.
GdalDataset gdal_open(const std::string& path, unsigned flags);

/// gdalwarp of `src` with command-line `args` (e.g. {"-of", "MEM", "-te", ...}); null if GDAL
/// refuses the options or the warp fails (the reason is in an active GdalErrors).
GdalDataset gdal_warp(GDALDatasetH src, std::vector<std::string> args);

}  // namespace dda
