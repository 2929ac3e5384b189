// summary.txt: the figures an engineer asks first, in words, from summary.json's content.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "post/post_internal.h"

namespace dda::post {
namespace {

using json = nlohmann::ordered_json;

/// A number with `digits` after the point, or "n/a" for a missing one.
std::string fixed(const json& v, int digits) {
  if (!v.is_number()) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v.get<double>());
  return b;
}

const json& at(const json& j, std::initializer_list<const char*> path) {
  static const json null_value;  // const, shared: a missing key reads as null
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return null_value;
    p = &(*p)[k];
  }
  return *p;
}

}  // namespace

std::string summary_text(const json& s) {
  std::ostringstream o;
  double volume = 0;
  for (const json& b : s["blocks"]) volume += b["volume"].get<double>();
  o << "dda-post summary of " << s["results_file"].get<std::string>() << "\n";
  o << "run: " << s["status"].get<std::string>() << ", " << fixed(s["simulated_time"], 3) << " s simulated, "
    << s["steps"].get<long>() << " steps, " << s["frames"].get<long>() << " frames\n";
  o << "blocks: " << s["number_of_blocks"].get<long>() << ", volume " << fixed(json(volume), 1) << " m3\n";
  const json& com = at(s, {"overall", "centre_of_mass"});
  o << "run-out: largest block " << fixed(at(s, {"overall", "run_out", "value"}), 1) << " m ("
    << at(s, {"overall", "run_out", "block"}).get<std::string>() << "); centre of mass travelled "
    << fixed(at(com, {"horizontal_travel"}), 1) << " m horizontally, dropped " << fixed(at(com, {"vertical_drop"}), 1)
    << " m: travel angle " << fixed(at(com, {"travel_angle_deg"}), 1) << " deg (H/L "
    << (at(com, {"horizontal_travel"}).is_number() && at(com, {"horizontal_travel"}).get<double>() > 0
            ? fixed(json(com["vertical_drop"].get<double>() / com["horizontal_travel"].get<double>()), 3)
            : std::string("n/a"))
    << ")\n";
  const json& vmax = at(s, {"overall", "max_speed"});
  const json& pos = at(vmax, {"position"});
  o << "max speed: " << fixed(at(vmax, {"value"}), 2) << " m/s (block centroid), block "
    << (at(vmax, {"block"}).is_string() ? vmax["block"].get<std::string>() : "n/a") << " at t = "
    << fixed(at(vmax, {"time"}), 3) << " s";
  if (pos.is_array() && pos.size() == 3) o << ", at x " << fixed(pos[0], 1) << " y " << fixed(pos[1], 1);
  o << "\n";
  const json& dep = at(s, {"overall", "deposit_raster"});
  if (dep.is_object()) {
    const double cell = dep["cell_size"].get<double>();
    o << "deposit: area " << fixed(json(dep["cells_covered"].get<double>() * cell * cell), 0) << " m2, max thickness "
      << fixed(dep["max_thickness"], 2) << " m, volume above the terrain " << fixed(dep["volume_above_terrain"], 1)
      << " m3 (rasters at " << fixed(json(cell), 3) << " m)\n";
  } else {
    o << "deposit: no rasters (run dda-post with --scene)\n";
  }
  const json& rest = at(s, {"overall", "time_to_rest"});
  o << "time to rest: "
    << (at(rest, {"value"}).is_number() ? fixed(rest["value"], 3) + " s (every block slower than " +
                                              fixed(rest["rest_speed"], 2) + " m/s from then on)"
                                        : std::string("not at rest in the last frame"))
    << "\n";
  o << "energy balance: " << (at(s, {"overall", "energy_balance", "check"}).is_string()
                                  ? s["overall"]["energy_balance"]["check"].get<std::string>()
                                  : std::string("n/a"))
    << "\n";
  const json& gm = at(s, {"overall", "ground_motion"});
  if (gm.is_object()) {
    const json& u = gm["final_displacement"];
    o << "ground motion: the figures above are relative to the terrain; the ground ends displaced by ("
      << fixed(u[0], 3) << ", " << fixed(u[1], 3) << ", " << fixed(u[2], 3) << ") m, peak "
      << fixed(gm["peak_acceleration_at_frames"], 2) << " m/s2 at the frames\n"
         "  (absolute motion: absolute_* in summary.json and csv/blocks.csv, csv/ground.csv, "
         "raster/peak_speed_absolute.tif with --scene)\n";
  }
  const json& w = s["warnings"];
  o << "warnings: " << (w.empty() ? "none" : std::to_string(w.size())) << "\n";
  for (const json& line : w) o << "  - " << line.get<std::string>() << "\n";
  return o.str();
}

}  // namespace dda::post
