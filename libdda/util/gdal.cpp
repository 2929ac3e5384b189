#include "util/gdal.h"

#include <algorithm>
#include <gdal_utils.h>
#include <mutex>

namespace dda {

void gdal_register() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

GdalErrors::GdalErrors() { CPLPushErrorHandlerEx(&GdalErrors::handler, this); }
GdalErrors::~GdalErrors() { CPLPopErrorHandler(); }

std::string GdalErrors::last(const std::string& fallback) const { return last_.empty() ? fallback : last_; }

void CPL_STDCALL GdalErrors::handler(CPLErr cls, CPLErrorNum, const char* msg) {
  auto* self = static_cast<GdalErrors*>(CPLGetErrorHandlerUserData());
  if (self && cls >= CE_Failure && msg) {
    std::string m(msg);
    std::replace(m.begin(), m.end(), '\n', ' ');
    self->last_ = m;
  }
}

void GdalDatasetCloser::operator()(GDALDataset* ds) const {
  if (ds) GDALClose(GDALDataset::ToHandle(ds));
}

GdalDataset gdal_open(const std::string& path, unsigned flags) {
  gdal_register();
  return GdalDataset(GDALDataset::FromHandle(
      GDALOpenEx(path.c_str(), flags | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
}

GdalDataset gdal_warp(GDALDatasetH src, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(argv.data(), nullptr);
  if (!options) return nullptr;
  GDALDatasetH in[1] = {src};
  int usage_error = 0;
  GdalDataset out = gdal_adopt(GDALWarp("", nullptr, 1, in, options, &usage_error));
  GDALWarpAppOptionsFree(options);
  return out;
}

}  // namespace dda
