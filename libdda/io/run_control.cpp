// Run control parser: `key value...` per line, '#' comments, line-numbered errors.
#include "io/run_control.h"

#include <cmath>
#include <functional>
#include <map>
#include <cstdio>
#include <set>
#include <sstream>
#include <vector>

#include "io/ground_motion_reader.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_check.h"

namespace dda {
namespace {

double parse_number(const std::string& tok, const std::string& file, long line,
                    const std::string& key) {
  try {
    size_t used = 0;
    const double v = std::stod(tok, &used);
    if (used != tok.size() || !std::isfinite(v)) throw std::invalid_argument(tok);
    return v;
  } catch (const std::exception&) {
    throw input_error(file, line, key + ": " + excerpt(tok) + " is not a finite number");
  }
}

long parse_count(const std::string& tok, const std::string& file, long line, const std::string& key) {
  const double v = parse_number(tok, file, line, key);
  if (v != std::floor(v) || std::fabs(v) > 1e15)
    throw input_error(file, line, key + ": " + excerpt(tok) + " is not a whole number");
  return static_cast<long>(v);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string short_num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// What can run (docs/run-control.md, "Ranges").
constexpr double kMaxTimeStep = 10;      // s
constexpr double kMaxEndTime = 1e8;      // s (3 years)
constexpr double kMaxSteps = 1e10;
constexpr double kMaxStiffness = 1e20;   // N/m
constexpr double kMaxLength = 1e5;       // m
constexpr double kMaxGravity = 1e3;      // m/s^2

}  // namespace

RunControl parse_run_control(const std::string& text, const std::string& name) {
  check_no_nul(text, name);
  RunControl rc;
  using Args = std::vector<std::string>;
  struct Key {
    size_t nargs_min, nargs_max;
    std::function<void(const Args&, long)> set;
  };
  auto num = [&](const Args& a, long line, const std::string& key, size_t k) {
    return parse_number(a[k], name, line, key);
  };
  // Values past `hi` cannot run (a time step of 1e308 s overflows the dynamics): refused here with
  // the line, not later as a numerical breakdown.
  auto positive = [&](const std::string& key, double& field, double hi) {
    return Key{1, 1, [&, key, hi](const Args& a, long line) {
                 const double v = num(a, line, key, 0);
                 if (!(v > 0)) throw input_error(name, line, key + " must be > 0 (got " + excerpt(a[0]) + ")");
                 if (v > hi) throw input_error(name, line, key + " must be <= " + fmt(hi) + " (got " + excerpt(a[0]) + ")");
                 field = v;
               }};
  };
  auto nonneg = [&](const std::string& key, double& field, double hi) {
    return Key{1, 1, [&, key, hi](const Args& a, long line) {
                 const double v = num(a, line, key, 0);
                 if (v < 0) throw input_error(name, line, key + " must be >= 0 (got " + excerpt(a[0]) + ")");
                 if (v > hi) throw input_error(name, line, key + " must be <= " + fmt(hi) + " (got " + excerpt(a[0]) + ")");
                 field = v;
               }};
  };
  std::map<std::string, Key> keys;
  keys["time_step"] = positive("time_step", rc.time_step, kMaxTimeStep);
  keys["min_time_step"] = nonneg("min_time_step", rc.min_time_step, kMaxTimeStep);
  keys["max_displacement_ratio"] = positive("max_displacement_ratio", rc.max_displacement_ratio, 1);
  keys["time_step_growth"] = Key{1, 1, [&](const Args& a, long line) {
    const double v = num(a, line, "time_step_growth", 0);
    if (v < 1 || v > 100) throw input_error(name, line, "time_step_growth must be in [1, 100] (got " + excerpt(a[0]) + ")");
    rc.time_step_growth = v;
  }};
  keys["time_step_cut"] = Key{1, 1, [&](const Args& a, long line) {
    const double v = num(a, line, "time_step_cut", 0);
    if (!(v > 1) || v > 1e3) throw input_error(name, line, "time_step_cut must be in (1, 1000] (got " + excerpt(a[0]) + ")");
    rc.time_step_cut = v;
  }};
  keys["time_step_rule"] = Key{1, 1, [&](const Args& a, long line) {
    if (a[0] == "fixed") rc.time_step_rule = TimeStepRule::Fixed;
    else if (a[0] == "automatic" || a[0] == "auto") rc.time_step_rule = TimeStepRule::Automatic;
    else throw input_error(name, line, "time_step_rule must be 'fixed' or 'automatic' (got " + excerpt(a[0]) + ")");
  }};
  keys["steps"] = Key{1, 1, [&](const Args& a, long line) {
    const long v = parse_count(a[0], name, line, "steps");
    if (v <= 0 || v > kMaxSteps) throw input_error(name, line, "steps must be in [1, " + fmt(kMaxSteps) + "] (got " + excerpt(a[0]) + ")");
    rc.steps = v;
  }};
  keys["end_time"] = positive("end_time", rc.end_time, kMaxEndTime);
  keys["gravity"] = Key{1, 3, [&](const Args& a, long line) {
    if (a.size() == 2) throw input_error(name, line, "gravity takes gz or gx gy gz");
    if (a.size() == 1) rc.gravity = Vec3(0, 0, num(a, line, "gravity", 0));
    else rc.gravity = Vec3(num(a, line, "gravity", 0), num(a, line, "gravity", 1), num(a, line, "gravity", 2));
    if (!(rc.gravity.norm() <= kMaxGravity))
      throw input_error(name, line, "gravity must be at most " + fmt(kMaxGravity) + " m/s^2 in magnitude");
  }};
  keys["dynamic_ratio"] = Key{1, 1, [&](const Args& a, long line) {
    const double v = num(a, line, "dynamic_ratio", 0);
    if (v < 0 || v > 1) throw input_error(name, line, "dynamic_ratio must be in [0, 1] (got " + excerpt(a[0]) + ")");
    rc.dynamic_ratio = v;
  }};
  keys["strain_damping"] = Key{1, 1, [&](const Args& a, long line) {
    const double v = num(a, line, "strain_damping", 0);
    if (v < 0 || v > 10) throw input_error(name, line, "strain_damping must be in [0, 10] (got " + excerpt(a[0]) + ")");
    rc.strain_damping = v;
  }};
  keys["penalty"] = positive("penalty", rc.penalty, kMaxStiffness);
  keys["shear_stiffness_ratio"] = positive("shear_stiffness_ratio", rc.shear_stiffness_ratio, 1e3);
  keys["fixed_point_penalty"] = positive("fixed_point_penalty", rc.fixed_point_penalty, kMaxStiffness);
  keys["open_close_limit"] = Key{1, 1, [&](const Args& a, long line) {
    const long v = parse_count(a[0], name, line, "open_close_limit");
    if (v < 1 || v > 1000) throw input_error(name, line, "open_close_limit must be in [1, 1000] (got " + excerpt(a[0]) + ")");
    rc.open_close_limit = static_cast<int>(v);
  }};
  keys["contact_tolerance"] = positive("contact_tolerance", rc.contact_tolerance, kMaxLength);
  keys["max_penetration_ratio"] = positive("max_penetration_ratio", rc.max_penetration_ratio, 10);
  keys["off_terrain"] = Key{1, 1, [&](const Args& a, long line) {
    if (a[0] == "stop") rc.off_terrain = OffTerrain::Stop;
    else if (a[0] == "remove") rc.off_terrain = OffTerrain::Remove;
    else if (a[0] == "continue") rc.off_terrain = OffTerrain::Continue;
    else throw input_error(name, line, "off_terrain must be 'stop', 'remove' or 'continue' (got " + excerpt(a[0]) + ")");
  }};
  keys["settle"] = Key{1, 1, [&](const Args& a, long line) {
    if (a[0] == "on") rc.settle = true;
    else if (a[0] == "off") rc.settle = false;
    else throw input_error(name, line, "settle must be 'on' or 'off' (got " + excerpt(a[0]) + ")");
  }};
  keys["impact_stiffness"] = Key{1, 1, [&](const Args& a, long line) {
    if (a[0] == "on") rc.impact_stiffness = true;
    else if (a[0] == "off") rc.impact_stiffness = false;
    else throw input_error(name, line, "impact_stiffness must be 'on' or 'off' (got " + excerpt(a[0]) + ")");
  }};
  keys["block_model"] = Key{1, 1, [&](const Args& a, long line) {
    if (a[0] == "auto") rc.block_model = BlockModelChoice::Auto;
    else if (a[0] == "deformable") rc.block_model = BlockModelChoice::Deformable;
    else if (a[0] == "rigid") rc.block_model = BlockModelChoice::Rigid;
    else throw input_error(name, line, "block_model must be 'auto', 'rigid' or 'deformable' (got " + excerpt(a[0]) + ")");
  }};
  keys["solver"] = Key{1, 1, [&](const Args& a, long line) {
    if (a[0] == "cholmod") rc.solver = SolverChoice::Cholmod;
    else if (a[0] == "cg" || a[0] == "pcg") rc.solver = SolverChoice::BlockJacobiCG;
    else if (a[0] == "auto") rc.solver = SolverChoice::Auto;
    else throw input_error(name, line, "solver must be 'auto', 'cholmod' or 'cg' (got " + excerpt(a[0]) + ")");
  }};
  keys["threads"] = Key{1, 1, [&](const Args& a, long line) {
    const long v = parse_count(a[0], name, line, "threads");
    if (v < 0 || v > 1024) throw input_error(name, line, "threads must be in [0, 1024] (0 = every core; got " + excerpt(a[0]) + ")");
    rc.threads = static_cast<int>(v);
  }};
  keys["cg_tolerance"] = positive("cg_tolerance", rc.cg_tolerance, 0.1);
  keys["output_interval"] = Key{1, 1, [&](const Args& a, long line) {
    const long v = parse_count(a[0], name, line, "output_interval");
    if (v < 0 || v > kMaxSteps) throw input_error(name, line, "output_interval must be in [0, " + fmt(kMaxSteps) + "] (got " + excerpt(a[0]) + ")");
    rc.output_interval = v;
  }};
  keys["output_time_interval"] = positive("output_time_interval", rc.output_time_interval, kMaxEndTime);
  keys["vertices_every"] = Key{1, 1, [&](const Args& a, long line) {
    const long v = parse_count(a[0], name, line, "vertices_every");
    if (v < 0 || v > 1000000000) throw input_error(name, line, "vertices_every must be >= 0 (got " + excerpt(a[0]) + ")");
    rc.vertices_every = static_cast<int>(v);
  }};
  keys["rigid_vertices"] = Key{1, 1, [&](const Args& a, long line) {
    if (a[0] == "on") rc.rigid_vertices = true;
    else if (a[0] == "off") rc.rigid_vertices = false;
    else throw input_error(name, line, "rigid_vertices must be 'on' or 'off' (got " + excerpt(a[0]) + ")");
  }};

  keys["stop_at_rest"] = Key{1, 2, [&](const Args& a, long line) {
    // "off", or R T: kinetic energy below R x its peak for T seconds of simulated time
    if (a.size() == 1) {
      if (a[0] != "off") throw input_error(name, line, "stop_at_rest takes 'off' or RATIO SECONDS (e.g. 1e-3 1)");
      rc.rest_ratio = rc.rest_time = 0;
      return;
    }
    const double r = num(a, line, "stop_at_rest", 0), t = num(a, line, "stop_at_rest", 1);
    if (!(r > 0 && r < 1))
      throw input_error(name, line, "stop_at_rest: the ratio to the peak kinetic energy must be in (0, 1) (got " + excerpt(a[0]) + ")");
    if (!(t > 0 && t <= kMaxEndTime))
      throw input_error(name, line, "stop_at_rest: the time at rest must be in (0, " + fmt(kMaxEndTime) + "] s (got " + excerpt(a[1]) + ")");
    rc.rest_ratio = r;
    rc.rest_time = t;
  }};
  keys["checkpoint_interval"] = Key{1, 2, [&](const Args& a, long line) {
    // N or "N steps": every N accepted steps; "T s": every T seconds of simulated time.
    const std::string unit = a.size() == 2 ? a[1] : "steps";
    if (unit == "s") {
      const double v = num(a, line, "checkpoint_interval", 0);
      if (!(v > 0) || v > kMaxEndTime)
        throw input_error(name, line, "checkpoint_interval must be in (0, " + fmt(kMaxEndTime) + "] s (got " + excerpt(a[0]) + ")");
      rc.checkpoint_time = v;
    } else if (unit == "steps" || unit == "step") {
      const long v = parse_count(a[0], name, line, "checkpoint_interval");
      if (v < 1 || v > kMaxSteps)
        throw input_error(name, line, "checkpoint_interval must be in [1, " + fmt(kMaxSteps) + "] steps (got " + excerpt(a[0]) + ")");
      rc.checkpoint_steps = v;
    } else {
      throw input_error(name, line, "checkpoint_interval: the unit must be 'steps' or 's' (got " + excerpt(unit) + ")");
    }
  }};

  // ground_motion FILE [units U] [scale S] [start T] [direction X Y Z]: repeatable (records add up)
  keys["ground_motion"] = Key{1, 11, [&](const Args& a, long line) {
    GroundMotionRequest q;
    const std::string what = "ground_motion " + excerpt(a[0]);
    for (size_t k = 1; k < a.size();) {
      const std::string& opt = a[k];
      auto value = [&](size_t i) {
        if (k + i >= a.size()) throw input_error(name, line, what + ": " + opt + " needs a value");
        return num(a, line, "ground_motion " + opt, k + i);
      };
      if (opt == "units") {
        if (k + 1 >= a.size()) throw input_error(name, line, what + ": units needs g, m/s2 or cm/s2");
        q.units = a[k + 1] == "m/s^2" ? "m/s2" : a[k + 1];
        if (q.units != "g" && q.units != "m/s2" && q.units != "cm/s2")
          throw input_error(name, line, what + ": units must be g, m/s2 or cm/s2 (got " + excerpt(a[k + 1]) + ")");
        k += 2;
      } else if (opt == "scale") {
        q.scale = value(1);
        if (q.scale == 0 || std::fabs(q.scale) > 1e3)
          throw input_error(name, line, what + ": scale must be non-zero and at most 1000 in magnitude");
        k += 2;
      } else if (opt == "start") {
        q.start = value(1);
        if (q.start < 0 || q.start > kMaxEndTime) throw input_error(name, line, what + ": start must be in [0, 1e8] s");
        k += 2;
      } else if (opt == "direction") {
        if (k + 3 >= a.size()) throw input_error(name, line, what + ": direction takes three numbers X Y Z");
        const Vec3 d(value(1), value(2), value(3));
        if (!(d.norm() > 0)) throw input_error(name, line, what + ": direction must not be zero");
        q.direction = d.normalized();
        q.has_direction = true;
        k += 4;
      } else {
        throw input_error(name, line, what + ": unknown option " + excerpt(opt) +
                                          " (units, scale, start, direction; docs/ground-motion.md)");
      }
    }
    // a relative path is taken from the run control's folder
    q.path = a[0];
    const size_t slash = name.find_last_of('/');
    if (q.path.front() != '/' && slash != std::string::npos && name != "<stdin>") q.path = name.substr(0, slash + 1) + q.path;
    GroundMotionRecord r;
    try {
      r = read_ground_motion(q);
    } catch (const InputError& e) {  // "run.ctl:7: ground_motion: quake.csv:12: what"
      throw input_error(name, line, std::string("ground_motion: ") + e.what());
    }
    r.file = a[0];
    rc.ground_motion.push_back(std::move(r));
  }};
  const std::set<std::string> repeatable = {"ground_motion"};
  // contact A B key value [key value ...]: repeatable, once per pair of materials.
  auto contact_pair = [&](const Args& a, long line) {
    if (a.size() < 4 || a.size() % 2 != 0)
      throw input_error(name, line, "contact takes MATERIAL_A MATERIAL_B and then key value pairs (friction_angle, "
                                    "cohesion, normal_stiffness, shear_stiffness, restitution), e.g. 'contact rock terrain "
                                    "friction_angle 30'");
    ContactOverride o;
    o.material_a = a[0];
    o.material_b = a[1];
    o.line = line;
    for (const ContactOverride& e : rc.contact_overrides)
      if ((e.material_a == o.material_a && e.material_b == o.material_b) ||
          (e.material_a == o.material_b && e.material_b == o.material_a))
        throw input_error(name, line, "contact " + excerpt(a[0]) + " " + excerpt(a[1]) + " given twice (first on line " +
                                          std::to_string(e.line) + ")");
    for (size_t k = 2; k < a.size(); k += 2) {
      const std::string& key = a[k];
      const double v = num(a, line, "contact " + key, k + 1);
      std::optional<double>* field = nullptr;
      if (key == "friction_angle" || key == "friction_angle_deg") {
        if (!(v >= 0 && v < 90)) throw input_error(name, line, "contact: friction_angle must be in [0, 90) degrees (got " + excerpt(a[k + 1]) + ")");
        field = &o.friction_angle_deg;
      } else if (key == "cohesion") {
        if (!(v >= 0 && v <= kMaxStiffness)) throw input_error(name, line, "contact: cohesion must be in [0, 1e20] Pa (got " + excerpt(a[k + 1]) + ")");
        field = &o.cohesion;
      } else if (key == "normal_stiffness") {
        if (!(v > 0 && v <= kMaxStiffness)) throw input_error(name, line, "contact: normal_stiffness must be in (0, 1e20] N/m (got " + excerpt(a[k + 1]) + ")");
        field = &o.normal_stiffness;
      } else if (key == "shear_stiffness") {
        if (!(v >= 0 && v <= kMaxStiffness)) throw input_error(name, line, "contact: shear_stiffness must be in [0, 1e20] N/m, 0 = same as normal (got " + excerpt(a[k + 1]) + ")");
        field = &o.shear_stiffness;
      } else if (key == "restitution") {
        if (!(v >= 0 && v <= 1)) throw input_error(name, line, "contact: restitution must be in [0, 1] (got " + excerpt(a[k + 1]) + ")");
        field = &o.restitution;
      } else {
        throw input_error(name, line, "contact: unknown property " + excerpt(key) +
                                           " (expected friction_angle, cohesion, normal_stiffness, shear_stiffness or restitution)");
      }
      if (field->has_value()) throw input_error(name, line, "contact: " + key + " given twice");
      *field = v;
    }
    rc.contact_overrides.push_back(std::move(o));
  };

  std::set<std::string> seen;
  std::istringstream in(text);
  std::string raw;
  long line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    std::istringstream ls(raw);
    std::string key;
    if (!(ls >> key)) continue;
    Args args;
    for (std::string tok; ls >> tok;) args.push_back(tok);
    if (key == "contact") {
      contact_pair(args, line);
      continue;
    }
    const auto it = keys.find(key);
    if (it == keys.end()) throw input_error(name, line, "unknown key " + excerpt(key) + " (see docs/run-control.md)");
    if (!seen.insert(key).second && !repeatable.count(key)) throw input_error(name, line, "key " + excerpt(key) + " given twice");
    if (args.size() < it->second.nargs_min || args.size() > it->second.nargs_max)
      throw input_error(name, line, key + ": expected " + std::to_string(it->second.nargs_min) +
                                        (it->second.nargs_max > it->second.nargs_min
                                             ? " to " + std::to_string(it->second.nargs_max) : std::string()) +
                                        " value(s), got " + std::to_string(args.size()));
    it->second.set(args, line);
    rc.key_lines[key] = line;
  }
  rc.source = name;
  if (rc.min_time_step > rc.time_step)
    throw InputError(name + ": min_time_step (" + fmt(rc.min_time_step) + " s) is longer than time_step (" +
                     fmt(rc.time_step) + " s)");
  if (seen.count("steps") && seen.count("end_time"))
    throw InputError(name + ": give either steps or end_time, not both");
  if (!seen.count("steps") && !seen.count("end_time"))
    throw InputError(name + ": the run length is missing: add 'steps N' or 'end_time SECONDS'");
  // time_step is the longest step: end_time / time_step is the fewest steps the run takes.
  if (rc.end_time > 0 && rc.end_time / rc.time_step > kMaxSteps)
    throw input_error(name, rc.key_lines["end_time"],
                      "end_time " + short_num(rc.end_time) + " s takes at least " +
                          short_num(std::ceil(rc.end_time / rc.time_step)) + " steps of time_step " +
                          short_num(rc.time_step) + " s; at most " + short_num(kMaxSteps) +
                          " steps can run (end_time <= " + short_num(kMaxSteps * rc.time_step) + " s)");
  return rc;
}

RunControl read_run_control(const std::string& path) { return parse_run_control(read_all(path), path); }

std::string format_run_control(const RunControl& rc) {
  std::ostringstream o;
  o << "time_step_rule " << (rc.time_step_rule == TimeStepRule::Fixed ? "fixed" : "automatic") << "\n";
  o << "time_step " << fmt(rc.time_step) << "\n";
  o << "min_time_step " << fmt(rc.min_time_step) << "\n";
  o << "max_displacement_ratio " << fmt(rc.max_displacement_ratio) << "\n";
  o << "time_step_growth " << fmt(rc.time_step_growth) << "\n";
  o << "time_step_cut " << fmt(rc.time_step_cut) << "\n";
  if (rc.steps > 0) o << "steps " << rc.steps << "\n";
  else o << "end_time " << fmt(rc.end_time) << "\n";
  o << "gravity " << fmt(rc.gravity.x()) << " " << fmt(rc.gravity.y()) << " " << fmt(rc.gravity.z()) << "\n";
  o << "dynamic_ratio " << fmt(rc.dynamic_ratio) << "\n";
  o << "strain_damping " << fmt(rc.strain_damping) << "\n";
  if (rc.penalty > 0) o << "penalty " << fmt(rc.penalty) << "\n";
  if (rc.shear_stiffness_ratio > 0) o << "shear_stiffness_ratio " << fmt(rc.shear_stiffness_ratio) << "\n";
  if (rc.fixed_point_penalty > 0) o << "fixed_point_penalty " << fmt(rc.fixed_point_penalty) << "\n";
  for (const ContactOverride& c : rc.contact_overrides) {
    o << "contact " << c.material_a << " " << c.material_b;
    if (c.friction_angle_deg) o << " friction_angle " << fmt(*c.friction_angle_deg);
    if (c.cohesion) o << " cohesion " << fmt(*c.cohesion);
    if (c.normal_stiffness) o << " normal_stiffness " << fmt(*c.normal_stiffness);
    if (c.shear_stiffness) o << " shear_stiffness " << fmt(*c.shear_stiffness);
    if (c.restitution) o << " restitution " << fmt(*c.restitution);
    o << "\n";
  }
  o << "open_close_limit " << rc.open_close_limit << "\n";
  if (rc.contact_tolerance > 0) o << "contact_tolerance " << fmt(rc.contact_tolerance) << "\n";
  o << "max_penetration_ratio " << fmt(rc.max_penetration_ratio) << "\n";
  o << "impact_stiffness " << (rc.impact_stiffness ? "on" : "off") << "\n";
  o << "settle " << (rc.settle ? "on" : "off") << "\n";
  o << "off_terrain "
    << (rc.off_terrain == OffTerrain::Stop ? "stop" : rc.off_terrain == OffTerrain::Remove ? "remove" : "continue")
    << "\n";
  // Only when set (like checkpoint_interval): the text of runs at the default, and so their
  // checkpoints, stay as before block_model existed; settings.block_models says what auto chose.
  if (rc.block_model != BlockModelChoice::Auto)
    o << "block_model " << (rc.block_model == BlockModelChoice::Rigid ? "rigid" : "deformable") << "\n";
  o << "solver "
    << (rc.solver == SolverChoice::Cholmod ? "cholmod" : rc.solver == SolverChoice::Auto ? "auto" : "cg") << "\n";
  o << "cg_tolerance " << fmt(rc.cg_tolerance) << "\n";
  o << "output_interval " << rc.output_interval << "\n";
  if (rc.output_time_interval > 0) o << "output_time_interval " << fmt(rc.output_time_interval) << "\n";
  o << "vertices_every " << rc.vertices_every << "\n";
  if (rc.rigid_vertices) o << "rigid_vertices on\n";  // only when set, as block_model
  if (rc.rest_ratio > 0) o << "stop_at_rest " << fmt(rc.rest_ratio) << " " << fmt(rc.rest_time) << "\n";
  if (rc.checkpoint_steps > 0) o << "checkpoint_interval " << rc.checkpoint_steps << "\n";
  if (rc.checkpoint_time > 0) o << "checkpoint_interval " << fmt(rc.checkpoint_time) << " s\n";
  for (const GroundMotionRecord& g : rc.ground_motion) {  // the comment names the record's content
    o << "ground_motion " << g.file << " units " << g.units << " scale " << fmt(g.scale) << " start " << fmt(g.start);
    if (g.one_component)
      o << " direction " << fmt(g.direction.x()) << " " << fmt(g.direction.y()) << " " << fmt(g.direction.z());
    char digest[17];
    std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(g.digest));
    o << "  # " << g.format << ", " << g.t.size() << " samples, t " << short_num(g.t.front()) << " to "
      << short_num(g.t.back()) << " s, fnv1a " << digest << "\n";
  }
  return o.str();
}

}  // namespace dda
