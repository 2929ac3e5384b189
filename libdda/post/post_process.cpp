// dda-post: results file -> VTK animation, CSV tables, summaries, GeoTIFF rasters, GeoPackage, pictures.
#include "post/post_process.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/blk.h"
#include "io/raster.h"
#include "post/post_internal.h"
#include "sim/overlap.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/number_format.h"

namespace dda {
namespace {

using json = nlohmann::ordered_json;  // keys in the order written, for people reading the file
namespace fs = std::filesystem;

std::string num(double v) { return std::isfinite(v) ? format_double(v) : std::string(); }

json jnum(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json jvec(const Vec3& v) { return json::array({jnum(v.x()), jnum(v.y()), jnum(v.z())}); }

void make_dir(const std::string& d) {
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec || !fs::is_directory(d)) throw InputError(d + ": cannot create the output directory (" + ec.message() + ")");
}

}  // namespace

namespace post {

Tracks compute_tracks(const Results& r) {
  Tracks t;
  const size_t nb = r.blocks.size(), nf = r.frames.size();
  t.centroid.assign(nb, std::vector<Vec3>(nf));
  t.speed.assign(nb, std::vector<double>(nf));
  for (size_t f = 0; f < nf; ++f)
    for (size_t b = 0; b < nb; ++b) {
      t.centroid[b][f] = r.frames[f].blocks[b].centroid;
      t.speed[b][f] = r.frames[f].blocks[b].velocity.head<3>().norm();
    }
  return t;
}

std::vector<size_t> selected_frames(size_t n, int every) {
  std::vector<size_t> out;
  if (every < 1) every = 1;
  for (size_t k = 0; k < n; ++k)
    if (k % static_cast<size_t>(every) == 0 || k + 1 == n) out.push_back(k);
  return out;
}

ResultsObstacleLoad obstacle_totals(const Results& r, size_t k, std::string& over) {
  if (r.has_obstacle_loads) {
    over = "every step";
    return r.obstacle_loads[k];
  }
  ResultsObstacleLoad l;
  over = "the written frames (" + std::to_string(r.frames.size()) + ")";
  for (const ResultsFrame& f : r.frames) {
    if (k >= f.obstacles.size()) continue;
    if (f.obstacles[k].force.norm() >= l.peak_force) {
      l.peak_force = f.obstacles[k].force.norm();
      l.peak_time = f.time;
    }
    l.impulse = f.obstacles[k].impulse;
  }
  return l;
}

}  // namespace post

namespace {

/// The results input as messages name it: "<stdin>" for "-".
std::string results_name(const PostOptions& opt) { return opt.results == "-" ? "<stdin>" : opt.results; }

/// summary.json's "obstacles": per obstacle its peak force, impulse and the blocks that struck it,
/// over every step (the results' `obstacles` line) or, without it, over the written frames.
json obstacles_summary(const Results& r) {
  json out = json::array();
  for (size_t k = 0; k < r.obstacles.size(); ++k) {
    std::string over;
    const ResultsObstacleLoad l = post::obstacle_totals(r, k, over);
    json struck = json::array();
    for (int b : l.struck_by) struck.push_back(r.blocks[static_cast<size_t>(b)].name);
    out.push_back({{"name", r.obstacles[k].name},
                   {"peak_force_N", l.peak_force},
                   {"peak_time_s", l.peak_time},
                   {"impulse_N_s", jvec(l.impulse)},
                   {"impulse_magnitude_N_s", l.impulse.norm()},
                   {"struck_by", r.has_obstacle_loads ? struck : json(nullptr)},
                   {"over", over}});
  }
  return out;
}

/// Deepest geometric overlap over the frames that carry vertices (sim/overlap.h), against the
/// obstacles, and the terrain too when the scene is given; as a fraction of the size (cube root of the volume) of the
/// smaller block involved.
json max_overlap(const Results& r, const Terrain* terrain, std::vector<std::string>& warnings) {
  std::vector<std::string> names;
  for (const ResultsBlockInfo& b : r.blocks) names.push_back(b.name);
  std::vector<Polyhedron> obstacles;  // fixed: their start shapes
  std::vector<std::string> obstacle_names;
  for (const ResultsObstacleInfo& k : r.obstacles) {
    obstacles.push_back({k.vertices, k.faces});
    obstacle_names.push_back(k.name);
  }
  Overlap best;
  double best_time = 0, best_frac = 0;
  long best_step = 0;
  int frames = 0;
  for (const ResultsFrame& f : r.frames) {
    if (!frame_shapes_exact(r, f)) continue;  // rigid blocks' shapes follow from centroid and rotation
    ++frames;
    std::vector<Polyhedron> shapes(r.blocks.size());
    for (size_t b = 0; b < r.blocks.size(); ++b) {
      shapes[b].vertices = frame_vertices(r, f, b);
      shapes[b].faces = r.blocks[b].faces;
    }
    const Overlap o = deepest_overlap(terrain, shapes, names, obstacles, obstacle_names);
    if (o.depth <= 0) continue;
    double size = std::cbrt(r.blocks[o.block_i].volume);
    if (o.block_j >= 0) size = std::min(size, std::cbrt(r.blocks[o.block_j].volume));
    const double frac = size > 0 ? o.depth / size : 0;
    if (frac > best_frac) {
      best = o;
      best_frac = frac;
      best_time = f.time;
      best_step = f.step;
    }
  }
  if (best_frac > 0.01)
    warnings.push_back("max overlap " + num(best.depth) + " m (" + num(100 * best_frac) + " % of the block size), " +
                       best.what + ", at t = " + num(best_time) + " s: deeper than 1 %");
  return {{"value", best.depth},
          {"fraction_of_block_size", best_frac},
          {"between", best.depth > 0 ? json(best.what) : json(nullptr)},
          {"time", best_time},
          {"step", best_step},
          {"frames_checked", frames},
          {"terrain_checked", terrain != nullptr}};
}

/// Map position of the named block's centroid in the frame at `time` (model coordinates).
Vec3 position_at(const Results& r, const post::Tracks& t, const std::string& block, double time) {
  for (size_t b = 0; b < r.blocks.size(); ++b)
    if (r.blocks[b].name == block)
      for (size_t f = 0; f < r.frames.size(); ++f)
        if (r.frames[f].time == time) return t.centroid[b][f];
  return Vec3::Constant(std::nan(""));
}

/// The time of the first frame from which on every block's centroid is slower than the rest
/// speed; null if the last frame is still moving.
json time_to_rest(const Results& r, const post::Tracks& t) {
  const double rest = 0.05;  // m/s
  json out = {{"value", nullptr}, {"rest_speed", rest}};
  for (size_t f = r.frames.size(); f-- > 0;) {
    bool moving = false;
    for (size_t b = 0; b < r.blocks.size(); ++b) moving = moving || t.speed[b][f] >= rest;
    if (moving) break;
    out["value"] = r.frames[f].time;
  }
  return out;
}

json summarize(const PostOptions& opt, const Results& r, const post::Tracks& t, const post::Deposit* dep,
               const Terrain* terrain, std::vector<std::string>& warnings) {
  const Vec3 o = r.origin;
  const size_t nb = r.blocks.size(), nf = r.frames.size();
  json s;
  s["results_file"] = results_name(opt);
  s["scene_file"] = opt.scene.empty() ? json(nullptr) : json(opt.scene);
  s["status"] = r.complete ? "complete" : "interrupted";
  s["end_status"] = r.complete ? json(r.status) : json(nullptr);
  double sim_time = nf ? r.frames.back().time : 0;
  long steps = nf ? r.frames.back().step : 0;
  if (!r.steps.empty()) {
    sim_time = std::max(sim_time, r.steps.back().time);
    steps = std::max(steps, r.steps.back().step);
  }
  s["simulated_time"] = sim_time;
  s["last_frame_time"] = nf ? json(r.frames.back().time) : json(nullptr);
  s["steps"] = steps;
  s["frames"] = nf;
  s["wall_seconds"] = r.complete ? json(r.wall_seconds) : json(nullptr);
  s["number_of_blocks"] = nb;
  s["origin"] = jvec(o);
  s["coordinates"] = "map (model + origin), metres";

  json blocks = json::array();
  double best_runout = -1, best_speed = -1, best_speed_time = 0, best_drop = -HUGE_VAL;
  std::string runout_block, speed_block, drop_block;
  double mass_total = 0;
  Vec3 com0 = Vec3::Zero(), com1 = Vec3::Zero();
  for (size_t b = 0; b < nb; ++b) {
    const ResultsBlockInfo& info = r.blocks[b];
    const Vec3 c0 = info.centroid;
    double runout = 0, vmax = 0, tvmax = nf ? r.frames[0].time : 0;
    for (size_t f = 0; f < nf; ++f) {
      const Vec3 d = t.centroid[b][f] - c0;
      runout = std::max(runout, std::hypot(d.x(), d.y()));
      if (t.speed[b][f] > vmax) { vmax = t.speed[b][f]; tvmax = r.frames[f].time; }
    }
    const Vec3 c1 = nf ? t.centroid[b][nf - 1] : c0;
    const double drop = c0.z() - c1.z(), horiz = std::hypot(c1.x() - c0.x(), c1.y() - c0.y());
    json jb;
    jb["index"] = b;
    jb["name"] = info.name;
    jb["volume"] = info.volume;
    jb["mass"] = info.mass;
    jb["start_centroid"] = jvec(c0 + o);
    jb["final_centroid"] = jvec(c1 + o);
    jb["run_out"] = runout;
    jb["final_horizontal_displacement"] = horiz;
    jb["vertical_drop"] = drop;
    jb["travel_angle_deg"] = horiz > 0 ? json(std::atan2(drop, horiz) * 180 / M_PI) : json(nullptr);
    jb["max_speed"] = vmax;
    jb["max_speed_time"] = tvmax;
    jb["final_speed"] = nf ? t.speed[b][nf - 1] : 0.0;
    if (nf && r.frames.back().has_ground) {  // ground motion: the above is relative to the terrain
      double vabs = 0, tvabs = r.frames[0].time;
      for (size_t f = 0; f < nf; ++f) {
        const ResultsFrame& fr = r.frames[f];
        const double v = post::absolute_velocity(fr, b).norm();
        if (v > vabs) { vabs = v; tvabs = fr.time; }
      }
      jb["absolute_final_displacement"] = jvec(c1 - c0 + r.frames.back().ground.displacement);
      jb["absolute_max_speed"] = vabs;
      jb["absolute_max_speed_time"] = tvabs;
    }
    blocks.push_back(jb);
    if (runout > best_runout) { best_runout = runout; runout_block = info.name; }
    if (vmax > best_speed) { best_speed = vmax; best_speed_time = tvmax; speed_block = info.name; }
    if (drop > best_drop) { best_drop = drop; drop_block = info.name; }
    mass_total += info.mass;
    com0 += info.mass * c0;
    com1 += info.mass * c1;
  }
  json ov;
  if (nb) {
    ov["run_out"] = {{"value", best_runout}, {"block", runout_block}};
    ov["max_speed"] = {{"value", best_speed}, {"block", speed_block}, {"time", best_speed_time},
                       {"position", jvec(position_at(r, t, speed_block, best_speed_time) + o)}};
    ov["time_to_rest"] = time_to_rest(r, t);
    ov["max_vertical_drop"] = {{"value", best_drop}, {"block", drop_block}};
    if (mass_total > 0) {
      com0 /= mass_total;
      com1 /= mass_total;
      const double h = std::hypot(com1.x() - com0.x(), com1.y() - com0.y()), dz = com0.z() - com1.z();
      ov["centre_of_mass"] = {{"start", jvec(com0 + o)}, {"final", jvec(com1 + o)}, {"horizontal_travel", h},
                              {"vertical_drop", dz},
                              {"travel_angle_deg", h > 0 ? json(std::atan2(dz, h) * 180 / M_PI) : json(nullptr)}};
    }
    // deposit extent: bounding box of the final block shapes
    Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
    for (size_t b = 0; b < nb; ++b) {
      const std::vector<Vec3> v = nf ? frame_vertices(r, r.frames.back(), b) : r.blocks[b].vertices;
      for (const Vec3& p : v) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    }
    ov["deposit_extent"] = {{"xmin", lo.x() + o.x()}, {"ymin", lo.y() + o.y()}, {"xmax", hi.x() + o.x()},
                            {"ymax", hi.y() + o.y()}, {"zmin", lo.z() + o.z()}, {"zmax", hi.z() + o.z()},
                            {"length_x", hi.x() - lo.x()}, {"length_y", hi.y() - lo.y()}};
  }
  {
    double pen = 0, tpen = 0;
    long spen = 0;
    for (const ResultsStep& st : r.steps)
      if (st.max_penetration > pen) { pen = st.max_penetration; tpen = st.time; spen = st.step; }
    ov["max_penetration"] = {{"value", pen}, {"step", spen}, {"time", tpen},
                             {"contact_tolerance", r.settings.contact_tolerance}};
  }
  ov["max_overlap"] = max_overlap(r, terrain, warnings);
  // How the run was computed (results do not depend on the thread count); absent in old files.
  if (r.settings.threads > 0) ov["threads"] = r.settings.threads;
  if (!r.settings.solver.empty()) ov["solver"] = r.settings.solver;
  if (nf >= 1) {
    const ResultsEnergy& e0 = r.frames.front().energy;
    const ResultsEnergy& e1 = r.frames.back().energy;
    const double drop = e0.potential - e1.potential, drift = e1.total - e0.total;
    json en = {{"first_frame_total", e0.total}, {"last_frame_total", e1.total}, {"potential_drop", drop},
               {"total_drift", drift}};
    const double scale = std::max({std::abs(e0.total), std::abs(e0.potential), 1.0});
    if (drop > 1e-9 * scale) {
      const double frac = drift / drop;
      en["drift_fraction_of_potential_drop"] = frac;
      en["check"] = std::abs(frac) <= 0.05 ? "ok (|drift| <= 5% of the potential drop)"
                                           : "LARGE: |drift| > 5% of the potential drop; check the time step / penalty";
    } else {
      en["drift_fraction_of_potential_drop"] = nullptr;
      en["check"] = "not applicable: no potential energy was released";
    }
    if (e1.ground_input != 0) {  // ground motion: its work is an input like the potential drop
      en["ground_input"] = e1.ground_input;
      const double in = drop + e1.ground_input;
      en["drift_fraction_of_input"] = std::abs(in) > 1e-9 * scale ? json(drift / in) : json(nullptr);
      if (std::abs(in) > 1e-9 * scale)
        en["check"] = std::abs(drift / in) <= 0.05
                          ? "ok (|drift| <= 5% of the potential drop + the ground motion's input)"
                          : "LARGE: |drift| > 5% of the potential drop + the ground motion's input; check the time step / penalty";
    }
    ov["energy_balance"] = en;
  }
  if (nf && r.frames.back().has_ground) {
    const ResultsFrame& last = r.frames.back();
    double pga = 0, pgv = 0, pgd = 0;
    for (const ResultsFrame& fr : r.frames) {
      pga = std::max(pga, fr.ground.acceleration.norm());
      pgv = std::max(pgv, fr.ground.velocity.norm());
      pgd = std::max(pgd, fr.ground.displacement.norm());
    }
    ov["ground_motion"] = {
        {"note", "block motion here is relative to the terrain; absolute_* adds the ground's (docs/ground-motion.md)"},
        {"final_displacement", jvec(last.ground.displacement)}, {"final_velocity", jvec(last.ground.velocity)},
        {"peak_acceleration_at_frames", pga}, {"peak_velocity_at_frames", pgv},
        {"peak_displacement_at_frames", pgd}};
  }
  if (dep) {
    ov["deposit_raster"] = {{"max_thickness", dep->max_thickness}, {"volume_above_terrain", dep->volume},
                            {"blocks_volume", dep->blocks_volume},
                            {"volume_ratio", dep->blocks_volume > 0 ? json(dep->volume / dep->blocks_volume) : json(nullptr)},
                            {"cells_covered", dep->cells_covered}, {"cell_size", dep->cell_size},
                            {"pixels_per_dem_cell", dep->split}, {"peaks_over", dep->peaks_over}};
    if (!dep->absolute_speed_over.empty()) ov["deposit_raster"]["absolute_speed_over"] = dep->absolute_speed_over;
  }
  s["overall"] = ov;
  s["blocks"] = blocks;
  if (!r.obstacles.empty()) s["obstacles"] = obstacles_summary(r);
  return s;
}

/// summary.json and summary.txt, with the warnings so far.
void write_summaries(json& s, const std::vector<std::string>& warnings, const std::string& outdir,
                     std::vector<std::string>& written) {
  s["warnings"] = warnings;
  {
    const std::string p = outdir + "/summary.json";
    AtomicOutput out(p);
    out.stream() << s.dump(2) << '\n';
    out.commit();
    if (std::find(written.begin(), written.end(), p) == written.end()) written.push_back(p);
  }
  {
    const std::string p = outdir + "/summary.txt";
    AtomicOutput out(p);
    out.stream() << post::summary_text(s);
    out.commit();
    if (std::find(written.begin(), written.end(), p) == written.end()) written.push_back(p);
  }
}

}  // namespace

PostReport post_process(const PostOptions& opt) {
  PostReport rep;
  const Results r = read_results(opt.results);
  if (!r.complete)
    rep.warnings.push_back(results_name(opt) + ": no end line: the run was interrupted; post-processing the " +
                           std::to_string(r.frames.size()) + " frames written");
  else if (r.status != "complete")
    rep.warnings.push_back(results_name(opt) + ": the run ended with status '" + r.status + "'");
  if (r.frames.empty()) rep.warnings.push_back(results_name(opt) + ": no frames: only the summary and the tables are written");
  // The run's own warnings come first in what the engineer reads: they say whether to trust it.
  for (const ResultsWarning& w : r.warnings) {
    std::ostringstream os;
    os << results_name(opt) << ": dda-run warned at t = " << w.time << " s (step " << w.step << "): " << w.code << ": "
       << w.message;
    rep.warnings.push_back(os.str());
  }

  std::optional<Scene> scene;
  if (!opt.scene.empty()) {
    scene = read_blk(opt.scene);
    if (scene->blocks.size() != r.blocks.size())
      rep.warnings.push_back(opt.scene + ": has " + std::to_string(scene->blocks.size()) + " blocks, the results " +
                             std::to_string(r.blocks.size()) + ": is it the scene of this run?");
    if (!scene->terrain) {
      rep.warnings.push_back(opt.scene + ": no terrain: no rasters and no hillshade");
    } else if (r.has_terrain) {
      const ObtGrid& g = scene->terrain->grid;
      if (g.ncols != r.terrain_ncols || g.nrows != r.terrain_nrows || std::abs(g.x0 - r.terrain_x0) > 1e-6 ||
          std::abs(g.y0 - r.terrain_y0) > 1e-6 || std::abs(g.cell_size - r.terrain_cell_size) > 1e-9)
        rep.warnings.push_back(opt.scene + ": terrain grid differs from the one in " + results_name(opt) +
                               ": is it the scene of this run?");
    }
    if ((scene->geo.origin - r.origin).norm() > 1e-6)
      rep.warnings.push_back(opt.scene + ": georeference origin differs from the one in " + results_name(opt) +
                             "; the results' origin is used for the blocks");
  }
  const Terrain* terrain = scene && scene->terrain ? &*scene->terrain : nullptr;
  // checked before anything is written
  const int split = terrain ? post::raster_split(r, terrain->grid, opt.cell_size, opt.scene) : 1;

  make_dir(opt.outdir);
  const post::Tracks tracks = post::compute_tracks(r);
  const std::vector<size_t> sel = post::selected_frames(r.frames.size(), opt.every);

  make_dir(opt.outdir + "/csv");
  post::write_csvs(r, tracks, sel, opt.outdir + "/csv", rep);

  if (opt.vtk) {
    make_dir(opt.outdir + "/vtk");
    post::write_vtk(r, tracks, sel, terrain, scene ? scene->geo.origin : r.origin, opt.map_coords,
                    opt.outdir + "/vtk", rep);
  }

  std::optional<post::Deposit> dep;
  if (terrain) {
    make_dir(opt.outdir + "/raster");
    std::string wkt = scene->geo.crs_wkt.empty() ? r.crs_wkt : scene->geo.crs_wkt;
    if (wkt.empty()) rep.warnings.push_back(opt.scene + ": no CRS: the GeoTIFFs have no coordinate system");
    dep = post::write_rasters(r, *terrain, scene->geo.origin, wkt, split, opt.frame_peaks, opt.outdir + "/raster", rep);
  }
  {
    make_dir(opt.outdir + "/vector");
    const std::string wkt = scene && !scene->geo.crs_wkt.empty() ? scene->geo.crs_wkt : r.crs_wkt;
    post::write_vectors(r, tracks, sel, wkt, opt.outdir + "/vector/landslide.gpkg", rep);
    const std::string site =
        opt.site.empty() ? fs::absolute(opt.results).parent_path().filename().string() : opt.site;
    post::write_qgis_project(opt.outdir, site, wkt, terrain != nullptr, !r.obstacles.empty(),
                             terrain != nullptr && post::has_ground_motion(r), rep);
  }

  json s = summarize(opt, r, tracks, dep ? &*dep : nullptr, terrain, rep.warnings);
  write_summaries(s, rep.warnings, opt.outdir, rep.written);
  if (opt.png && !opt.plot_script.empty()) {
    // the pictures read the files above; a failure is a warning added to the summaries
    const size_t before = rep.warnings.size();
    post::run_plots(opt, rep);
    if (rep.warnings.size() != before) write_summaries(s, rep.warnings, opt.outdir, rep.written);
  }
  return rep;
}

}  // namespace dda
