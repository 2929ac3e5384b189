// csv/ (docs/post-outputs.md): blocks.csv (per block per written frame), energy.csv, steps.csv,
// and with ground motion ground.csv and the absolute columns of blocks.csv; with obstacles
// obstacles.csv.
#include <cmath>

#include "post/post_internal.h"
#include "util/atomic_file.h"
#include "util/number_format.h"

namespace dda::post {
namespace {

std::string num(double v) { return std::isfinite(v) ? format_double(v) : std::string(); }

}  // namespace

bool has_ground_motion(const Results& r) { return !r.frames.empty() && r.frames.back().has_ground; }

Vec3 absolute_velocity(const ResultsFrame& f, size_t block) {
  return f.blocks[block].velocity.head<3>() + (f.has_ground ? f.ground.velocity : Vec3::Zero());
}

void write_csvs(const Results& r, const Tracks& t, const std::vector<size_t>& sel, const std::string& dir,
                PostReport& rep) {
  const Vec3 o = r.origin;
  const bool ground = has_ground_motion(r);
  {
    const std::string p = dir + "/blocks.csv";
    AtomicOutput out(p);
    std::ostream& s = out.stream();
    s << "time_s,frame,block,x_m,y_m,z_m,dx_m,dy_m,dz_m,displacement_m,horizontal_displacement_m,speed_m_s";
    if (ground)  // the columns above are relative to the terrain; these add the ground's motion
      s << ",absolute_dx_m,absolute_dy_m,absolute_dz_m,absolute_displacement_m,absolute_horizontal_displacement_m,"
           "absolute_speed_m_s";
    s << '\n';
    for (size_t f : sel)
      for (size_t b = 0; b < r.blocks.size(); ++b) {
        const ResultsFrame& fr = r.frames[f];
        const Vec3 c = t.centroid[b][f], d = c - r.blocks[b].centroid;
        s << num(fr.time) << ',' << fr.frame << ',' << r.blocks[b].name << ',' << num(c.x() + o.x()) << ','
          << num(c.y() + o.y()) << ',' << num(c.z() + o.z()) << ',' << num(d.x()) << ',' << num(d.y()) << ','
          << num(d.z()) << ',' << num(d.norm()) << ',' << num(std::hypot(d.x(), d.y())) << ',' << num(t.speed[b][f]);
        if (ground) {
          const Vec3 a = d + (fr.has_ground ? fr.ground.displacement : Vec3::Zero());
          s << ',' << num(a.x()) << ',' << num(a.y()) << ',' << num(a.z()) << ',' << num(a.norm()) << ','
            << num(std::hypot(a.x(), a.y())) << ',' << num(absolute_velocity(fr, b).norm());
        }
        s << '\n';
      }
    out.commit();
    rep.written.push_back(p);
  }
  if (ground) {  // the terrain's own motion at every frame
    const std::string p = dir + "/ground.csv";
    AtomicOutput out(p);
    std::ostream& s = out.stream();
    s << "time_s,frame,dx_m,dy_m,dz_m,vx_m_s,vy_m_s,vz_m_s,ax_m_s2,ay_m_s2,az_m_s2\n";
    for (const ResultsFrame& f : r.frames) {
      s << num(f.time) << ',' << f.frame;
      for (const Vec3* v : {&f.ground.displacement, &f.ground.velocity, &f.ground.acceleration})
        s << ',' << num(v->x()) << ',' << num(v->y()) << ',' << num(v->z());
      s << '\n';
    }
    out.commit();
    rep.written.push_back(p);
  }
  {
    const std::string p = dir + "/energy.csv";
    AtomicOutput out(p);
    std::ostream& s = out.stream();
    s << "time_s,frame,kinetic_J,potential_J,elastic_J,contact_J,friction_J,damping_J,integration_J,total_J\n";
    for (const ResultsFrame& f : r.frames) {
      const ResultsEnergy& e = f.energy;
      s << num(f.time) << ',' << f.frame << ',' << num(e.kinetic) << ',' << num(e.potential) << ',' << num(e.elastic)
        << ',' << num(e.contact) << ',' << num(e.friction) << ',' << num(e.damping) << ',' << num(e.integration) << ',' << num(e.total) << '\n';
    }
    out.commit();
    rep.written.push_back(p);
  }
  {
    const std::string p = dir + "/steps.csv";
    AtomicOutput out(p);
    std::ostream& s = out.stream();
    s << "step,time_s,dt_s,open_close,cuts,forced,max_penetration_m,max_displacement_ratio,open,locked,sliding,"
         "max_speed_m_s\n";
    for (const ResultsStep& st : r.steps)
      s << st.step << ',' << num(st.time) << ',' << num(st.dt) << ',' << st.open_close << ',' << st.cuts << ','
        << (st.forced ? 1 : 0) << ',' << num(st.max_penetration) << ',' << num(st.max_displacement) << ',' << st.open
        << ',' << st.locked << ',' << st.sliding << ',' << (st.max_speed >= 0 ? num(st.max_speed) : std::string())
        << '\n';
    out.commit();
    rep.written.push_back(p);
  }
  if (!r.obstacles.empty()) {  // the force history of each obstacle, at every frame
    const std::string p = dir + "/obstacles.csv";
    AtomicOutput out(p);
    std::ostream& s = out.stream();
    s << "time_s,frame,obstacle,fx_N,fy_N,fz_N,force_N,impulse_x_N_s,impulse_y_N_s,impulse_z_N_s,peak_force_N\n";
    for (const ResultsFrame& f : r.frames)
      for (size_t k = 0; k < f.obstacles.size(); ++k) {
        const ResultsObstacleLoad& l = f.obstacles[k];
        s << num(f.time) << ',' << f.frame << ',' << r.obstacles[k].name << ',' << num(l.force.x()) << ','
          << num(l.force.y()) << ',' << num(l.force.z()) << ',' << num(l.force.norm()) << ',' << num(l.impulse.x())
          << ',' << num(l.impulse.y()) << ',' << num(l.impulse.z()) << ',' << num(l.peak_force) << '\n';
      }
    out.commit();
    rep.written.push_back(p);
  }
}

}  // namespace dda::post
