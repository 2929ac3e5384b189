// landslide.qgz (docs/post-outputs.md): a QGIS project beside raster/ and vector/ that opens them
// with paths relative to itself: the terrain hillshade, the peak maps with colour ramps, the
// GeoPackage layers. Written as QGIS 3 project XML in a zip (GDAL's zip writer).
#include <cpl_conv.h>
#include <gdal.h>
#include <unistd.h>

#include <cstdio>
#include <sstream>

#include "post/post_internal.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/gdal.h"

namespace dda::post {
namespace {

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

struct Layer {
  std::string id, name, source, provider, kind;  // kind: hillshade | ramp | vector
  std::string geometry;                          // vector: Point | Line | Polygon
  double lo = 0, hi = 1;                         // ramp range
  const char* const* ramp = nullptr;             // 5 colours, low to high
  std::string colour, width, fill;               // vector: "r,g,b,a", mm, fill colour (none if empty)
};

const char* const kViridis[5] = {"#440154", "#3b528b", "#21918c", "#5ec962", "#fde725"};
const char* const kPlasma[5] = {"#0d0887", "#7e03a8", "#cc4778", "#f89540", "#f0f921"};
const char* const kReds[5] = {"#fee5d9", "#fcae91", "#fb6a4a", "#de2d26", "#a50f15"};

std::string srs_xml(const std::string& wkt) {
  return "<srs><spatialrefsys nativeFormat=\"Wkt\"><wkt>" + xml_escape(wkt) + "</wkt></spatialrefsys></srs>";
}

std::string renderer(const Layer& l) {
  std::ostringstream s;
  if (l.kind == "hillshade") {
    // the elevations are resampled bilinearly before the shading, else each DEM pixel shows as a step
    s << "<pipe><provider><resampling enabled=\"true\" maxOversampling=\"2\" zoomedOutResamplingMethod=\"bilinear\" "
         "zoomedInResamplingMethod=\"bilinear\"/></provider>"
         "<rasterrenderer type=\"hillshade\" band=\"1\" opacity=\"1\" alphaBand=\"-1\" zfactor=\"1\" "
         "azimuth=\"315\" angle=\"45\" multidirection=\"0\"/>"
         "<rasterresampler maxOversampling=\"2\"/><resamplingStage>provider</resamplingStage></pipe>";
  } else {
    s << "<pipe><rasterrenderer type=\"singlebandpseudocolor\" band=\"1\" opacity=\"0.8\" alphaBand=\"-1\" "
      << "classificationMin=\"" << l.lo << "\" classificationMax=\"" << l.hi << "\"><rastershader>"
      << "<colorrampshader colorRampType=\"INTERPOLATED\" classificationMode=\"1\" clip=\"0\" minimumValue=\"" << l.lo
      << "\" maximumValue=\"" << l.hi << "\">";
    for (int k = 0; k < 5; ++k) {
      const double v = l.lo + (l.hi - l.lo) * k / 4;
      s << "<item value=\"" << v << "\" color=\"" << l.ramp[k] << "\" alpha=\"255\" label=\"" << v << "\"/>";
    }
    // zero (no material) is transparent
    s << "</colorrampshader></rastershader>"
         "<rasterTransparency><singleValuePixelList><pixelListEntry min=\"0\" max=\"0\" percentTransparent=\"100\"/>"
         "</singleValuePixelList></rasterTransparency></rasterrenderer></pipe>";
  }
  return s.str();
}

/// A single-symbol style: lines in `colour`, polygons outlined in `colour` (filled if `fill`).
std::string vector_style(const Layer& l) {
  const bool line = l.geometry == "Line";
  std::ostringstream s;
  auto opt = [&](const char* k, const std::string& v) { s << "<Option type=\"QString\" name=\"" << k << "\" value=\"" << v << "\"/>"; };
  s << "<renderer-v2 type=\"singleSymbol\" symbollevels=\"0\" enableorderby=\"0\" forceraster=\"0\"><symbols>"
    << "<symbol type=\"" << (line ? "line" : "fill") << "\" name=\"0\" alpha=\"1\" clip_to_extent=\"1\" force_rhr=\"0\">"
    << "<layer class=\"" << (line ? "SimpleLine" : "SimpleFill") << "\" enabled=\"1\" locked=\"0\" pass=\"0\"><Option type=\"Map\">";
  if (line) {
    opt("line_color", l.colour);
    opt("line_width", l.width);
    opt("line_width_unit", "MM");
  } else {
    opt("color", l.fill.empty() ? "0,0,0,0" : l.fill);
    opt("style", l.fill.empty() ? "no" : "solid");
    opt("outline_color", l.colour);
    opt("outline_width", l.width);
    opt("outline_width_unit", "MM");
  }
  s << "</Option></layer></symbol></symbols></renderer-v2>";
  return s.str();
}

std::string project_xml(const std::string& site, const std::string& wkt, const std::vector<Layer>& layers) {
  std::ostringstream s;
  s << "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
    << "<qgis projectname=\"" << xml_escape(site) << "\" version=\"3.22.0\">\n"
    << "  <title>" << xml_escape(site) << "</title>\n"
    << "  <projectCrs><spatialrefsys nativeFormat=\"Wkt\"><wkt>" << xml_escape(wkt) << "</wkt></spatialrefsys></projectCrs>\n"
    << "  <layer-tree-group>\n";
  for (const Layer& l : layers)  // first = drawn on top
    s << "    <layer-tree-layer id=\"" << l.id << "\" name=\"" << xml_escape(l.name) << "\" source=\""
      << xml_escape(l.source) << "\" providerKey=\"" << l.provider << "\" checked=\""
      << (l.kind == "ramp" && l.id != "deposit_thickness" ? "Qt::Unchecked" : "Qt::Checked") << "\" expanded=\"0\"/>\n";
  s << "  </layer-tree-group>\n  <projectlayers>\n";
  for (const Layer& l : layers) {
    s << "    <maplayer type=\"" << (l.kind == "vector" ? "vector" : "raster") << "\"";
    if (l.kind == "vector") s << " geometry=\"" << l.geometry << "\"";
    s << ">\n      <id>" << l.id << "</id>\n      <datasource>" << xml_escape(l.source) << "</datasource>\n"
      << "      <layername>" << xml_escape(l.name) << "</layername>\n      " << srs_xml(wkt) << "\n"
      << "      <provider" << (l.kind == "vector" ? " encoding=\"UTF-8\"" : "") << ">" << l.provider << "</provider>\n";
    s << "      " << (l.kind == "vector" ? vector_style(l) : renderer(l)) << "\n";
    s << "    </maplayer>\n";
  }
  s << "  </projectlayers>\n  <layerorder>\n";
  for (const Layer& l : layers) s << "    <layer id=\"" << l.id << "\"/>\n";
  s << "  </layerorder>\n"
    << "  <properties><Paths><Absolute type=\"bool\">false</Absolute></Paths>"
       "<SpatialRefSys><ProjectionsEnabled type=\"int\">1</ProjectionsEnabled></SpatialRefSys></properties>\n</qgis>\n";
  return s.str();
}

/// Largest value of band 1 of a GeoTIFF (NODATA ignored), 1 if it has none.
double raster_max(const std::string& path) {
  GdalErrors errs;  // an all-NODATA band is not an error here
  GdalDataset ds = gdal_open(path, GDAL_OF_RASTER);
  if (!ds) throw InputError(path + ": cannot reopen for the QGIS project (" + errs.last() + ")");
  double mm[2] = {0, 1};
  const CPLErr e = GDALComputeRasterMinMax(GDALRasterBand::ToHandle(ds->GetRasterBand(1)), FALSE, mm);
  return e == CE_None && mm[1] > 0 ? mm[1] : 1;
}

}  // namespace

void write_qgis_project(const std::string& outdir, const std::string& site, const std::string& wkt,
                        bool with_rasters, bool with_obstacles, bool with_absolute_speed, PostReport& rep) {
  auto vector = [](const char* id, const char* name, const char* geometry, const char* colour, const char* width,
                   const char* fill) {
    Layer l;
    l.id = id;
    l.name = name;
    l.source = std::string("./vector/landslide.gpkg|layername=") + id;
    l.provider = "ogr";
    l.kind = "vector";
    l.geometry = geometry;
    l.colour = colour;
    l.width = width;
    l.fill = fill;
    return l;
  };
  std::vector<Layer> layers = {
      vector("runout_line", "run-out lines (H/L)", "Line", "0,0,0,255", "0.8", ""),
      vector("trajectories", "block trajectories", "Line", "30,30,30,255", "0.3", ""),
      vector("final_footprints", "final footprints", "Polygon", "140,10,10,255", "0.3", "215,40,30,90"),
      vector("start_footprints", "start footprints", "Polygon", "30,90,200,255", "0.3", "30,90,200,70"),
      vector("deposit_outline", "deposit outline", "Polygon", "200,0,0,255", "0.6", "")};
  if (with_obstacles)
    layers.insert(layers.begin(), vector("obstacles", "obstacles", "Polygon", "40,40,40,255", "0.4", "90,90,90,200"));
  if (with_rasters) {
    const std::pair<const char*, const char* const*> maps[] = {
        {"deposit_thickness", kViridis}, {"peak_thickness", kViridis}, {"peak_speed", kPlasma},
        {"peak_pressure", kPlasma},      {"peak_kinetic_energy", kPlasma}, {"arrival_time", kViridis},
        {"reach", kReds}};
    for (const auto& [name, ramp] : maps) {
      if (name == std::string("peak_speed") && with_absolute_speed) {  // beside it: the absolute speed
        Layer a;
        a.id = a.name = "peak_speed_absolute";
        a.source = "./raster/peak_speed_absolute.tif";
        a.provider = "gdal";
        a.kind = "ramp";
        a.hi = raster_max(outdir + "/raster/peak_speed_absolute.tif");
        a.ramp = kPlasma;
        layers.push_back(a);
      }
      Layer l;
      l.id = l.name = name;
      l.source = std::string("./raster/") + name + ".tif";
      l.provider = "gdal";
      l.kind = "ramp";
      l.hi = raster_max(outdir + "/raster/" + name + ".tif");
      l.ramp = ramp;
      layers.push_back(l);
    }
    Layer hill;
    hill.id = "terrain_hillshade";
    hill.name = "terrain (hillshade)";
    hill.source = "./raster/terrain.tif";
    hill.provider = "gdal";
    hill.kind = "hillshade";
    layers.push_back(hill);
  }
  const std::string xml = project_xml(site, wkt, layers);
  const std::string path = outdir + "/landslide.qgz";
  AtomicFiles files(path);
  void* zip = CPLCreateZip(files.temporary().c_str(), nullptr);
  bool ok = zip && CPLCreateFileInZip(zip, "landslide.qgs", nullptr) == CE_None &&
            CPLWriteFileInZip(zip, xml.data(), static_cast<int>(xml.size())) == CE_None &&
            CPLCloseFileInZip(zip) == CE_None;
  if (zip) ok = CPLCloseZip(zip) == CE_None && ok;
  if (!ok) throw InputError(path + ": cannot write the QGIS project");
  files.commit();
  rep.written.push_back(path);
}

}  // namespace dda::post
