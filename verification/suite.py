#!/usr/bin/python3
"""landslide-dda verification suite (docs/verification.md).

Every case is built through the real pipeline (ASC -> asc2obj -> obj2blk -> dda-run) and its
results are compared with a closed-form answer or a conservation law. Each case states the
physical fact it checks.

  verification/suite.py --quick           # every case at the documented defaults, with the
                                          # tolerances of docs/verification.md; exit 1 on failure
  verification/suite.py                   # the same, plus the dt x penalty sweeps, and writes
                                          # verification/report.md and verification/plots/*.png

Outcome of a case: `right` (within its tolerance), `warned` (not within it, and dda-run said why),
`WRONG` (not within it and no warning: a silent failure) or `FAIL` (crash, NaN, hang). The suite
passes when no case is WRONG or FAIL and every case marked `required` is right.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

G = 9.81
DEFAULT_DT = 5e-4           # docs/run-control.md
DEFAULT_PENALTY = 2e10      # obj2blk --normal-stiffness default (the paper's 2e7 kN/m)
DEFAULT_MATERIAL = (2500.0, 5e9, 0.3)  # obj2blk --default-material default
PEER = {  # YADE 2023.02a on 30 deg slope / 10 deg friction: loop wall time (s), rel. error of s(1 s)
    "wall": [0.19, 0.59, 1.3, 35.0], "error": [4.7e-3, 1.4e-3, 8.0e-4, 6.1e-4]}


# ---------------------------------------------------------------- geometry of the scenes
def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


class Plane:
    """z = z0 - tan(a) ((x - xc) cos(dip) + (y - yc) sin(dip)): an incline of angle `a` (deg)
    whose downslope direction has azimuth `dip` (deg, from +x counter-clockwise)."""

    def __init__(self, a_deg, dip_deg=0.0, z0=0.0, xc=0.0, yc=0.0):
        self.a, self.dip = math.radians(a_deg), math.radians(dip_deg)
        self.z0, self.xc, self.yc = z0, xc, yc
        ca, sa, cd, sd = math.cos(self.a), math.sin(self.a), math.cos(self.dip), math.sin(self.dip)
        self.down = np.array([ca * cd, ca * sd, -sa])     # unit vector down the slope, in the plane
        self.normal = np.array([sa * cd, sa * sd, ca])    # unit upward normal
        self.horizontal = np.array([cd, sd, 0.0])

    def z(self, x, y):
        return self.z0 - math.tan(self.a) * ((x - self.xc) * math.cos(self.dip) + (y - self.yc) * math.sin(self.dip))


def box(base_centre, e1, e2, e3, a, b, c):
    """Vertices and outward counter-clockwise faces of an a x b x c box standing on `base_centre`
    with edges along the right-handed frame e1, e2, e3 (e3 up from the base)."""
    e1, e2, e3 = unit(e1), unit(e2), unit(e3)
    v = []
    for iz in (0, 1):
        for iy in (0, 1):
            for ix in (0, 1):
                v.append(np.asarray(base_centre, float) + (ix - 0.5) * a * e1 + (iy - 0.5) * b * e2 + iz * c * e3)
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return v, faces


def box_on_plane(plane, point_xy, a, b, c, yaw_deg=0.0, gap=0.0):
    """A box resting on `plane` (its base on the plane, `gap` above it), edge a along the slope
    turned by `yaw_deg` about the normal."""
    n, s = plane.normal, plane.down
    t = np.cross(n, s)
    y = math.radians(yaw_deg)
    e1 = math.cos(y) * s + math.sin(y) * t
    e2 = np.cross(n, e1)
    p = np.array([point_xy[0], point_xy[1], plane.z(*point_xy)]) + gap * n
    return box(p, e1, e2, n, a, b, c)


def box_flat(x, y, z, a, b, c, yaw_deg=0.0):
    y_ = math.radians(yaw_deg)
    return box([x, y, z], [math.cos(y_), math.sin(y_), 0], [-math.sin(y_), math.cos(y_), 0], [0, 0, 1], a, b, c)


def polyhedron_mass(vertices, faces):
    """Volume, centroid and inertia tensor about the centroid (per unit density) of a closed
    polyhedron with outward faces (tetrahedra from the origin)."""
    V = 0.0
    c = np.zeros(3)
    S = np.zeros((3, 3))  # second moments int x x^T dV
    P = np.asarray(vertices, float)
    for f in faces:
        for k in range(1, len(f) - 1):
            a, b, d = P[f[0]], P[f[k]], P[f[k + 1]]
            v6 = np.dot(a, np.cross(b, d))
            V += v6 / 6
            c += v6 / 24 * (a + b + d)
            M = np.outer(a, a) + np.outer(b, b) + np.outer(d, d) + np.outer(a + b + d, a + b + d)
            S += v6 / 120 * M
    c /= V
    S -= V * np.outer(c, c)
    return V, c, np.trace(S) * np.eye(3) - S


# ---------------------------------------------------------------- the pipeline
class Pipeline:
    def __init__(self, bin_dir, work, block_model=""):
        self.bin, self.work = bin_dir, work
        self.block_model = block_model  # run control block_model for every run ("": the default)

    def tool(self, name, *args, timeout=600):
        cmd = [os.path.join(self.bin, name)] + [str(a) for a in args]
        t0 = time.time()
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return r, time.time() - t0

    def run_case(self, name, dem, blocks, obj2blk_opts, run_ctl, velocities=None, exact_terrain=None,
                 timeout=900, files=None):
        """dem: (x0, y0, cell, ncols, nrows, z[rows from south][cols]) at grid nodes; blocks: list of
        (name, vertices, faces); velocities: {block name: (v, w)} written into the BLK (version 2);
        exact_terrain: f(x, y) that replaces asc2obj's rounded top elevations (an OBJ edit, as a
        user's 3D tool would make); files: {name: text} written beside run.ctl (ground-motion
        records). Returns a Run."""
        d = os.path.join(self.work, name)
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        x0, y0, cell, z = dem
        nrows, ncols = z.shape
        with open(os.path.join(d, "dem.asc"), "w") as f:
            f.write(f"ncols {ncols}\nnrows {nrows}\nxllcorner {x0 - cell / 2!r}\nyllcorner {y0 - cell / 2!r}\n"
                    f"cellsize {cell!r}\nNODATA_value -9999\n")
            for r in range(nrows - 1, -1, -1):  # ASC rows run north to south
                f.write(" ".join(repr(float(v)) for v in z[r]) + "\n")
        run = Run(name, d)
        r, _ = self.tool("asc2obj", f"{d}/dem.asc", f"{d}/terrain.obj", "--origin", "zero", "--base-depth", 2, "-q")
        if r.returncode != 0:
            return run.failed("asc2obj: " + r.stderr.strip())
        if exact_terrain is not None:
            edit_top_elevations(f"{d}/terrain.obj", exact_terrain)
        with open(f"{d}/blocks.obj", "w") as f:
            base = 1
            for bname, V, F in blocks:
                f.write(f"o {bname}\n")
                for v in V:
                    f.write("v %r %r %r\n" % tuple(float(c) for c in v))
                for fc in F:
                    f.write("f " + " ".join(str(base + i) for i in fc) + "\n")
                base += len(V)
        r, _ = self.tool("obj2blk", f"{d}/terrain.obj", "--blocks", f"{d}/blocks.obj", "-o", f"{d}/site.blk",
                         *obj2blk_opts)
        if r.returncode != 0:
            return run.failed("obj2blk: " + r.stderr.strip())
        if velocities:
            set_block_velocities(f"{d}/site.blk", velocities)
        for fname, text in (files or {}).items():
            with open(os.path.join(d, fname), "w") as f:
                f.write(text)
        with open(f"{d}/run.ctl", "w") as f:
            for k, v in run_ctl.items():
                f.write(f"{k} {v}\n")
            if self.block_model:
                f.write(f"block_model {self.block_model}\n")
        try:
            r, wall = self.tool("dda-run", f"{d}/site.blk", f"{d}/run.ctl", "-o", f"{d}/results.ddr", "-q",
                                timeout=timeout)
        except subprocess.TimeoutExpired:
            return run.failed(f"dda-run: no end after {timeout} s (hang?)")
        run.stderr = r.stderr
        if r.returncode != 0:
            return run.failed(f"dda-run exit {r.returncode}: " + r.stderr.strip()[-300:])
        run.load(wall)
        return run


def edit_top_elevations(path, f):
    """Sets every terrain OBJ vertex that lies within 1 mm of the surface f(x, y) exactly on it."""
    out = []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                x, y, z = map(float, line.split()[1:4])
                zz = f(x, y)
                if abs(z - zz) < 1e-3:
                    line = "v %r %r %r\n" % (x, y, zz)
            out.append(line)
    with open(path, "w") as fh:
        fh.writelines(out)


def set_block_velocities(path, velocities):
    """Writes initial velocities into a BLK (docs/blk-format.md, version 2)."""
    lines = open(path).read().split("\n")
    out, block = [], None
    for line in lines:
        t = line.split()
        if t[:1] == ["landslide-dda-blk"]:
            line = "landslide-dda-blk 2"
        if t[:1] == ["block"]:
            block = t[1]
        if block in velocities and t[:1] in (["velocity"], ["angular_velocity"]):
            continue
        out.append(line)
        if block in velocities and t[:1] == ["material"]:
            v, w = velocities[block]
            out.append("  velocity %r %r %r" % tuple(map(float, v)))
            out.append("  angular_velocity %r %r %r" % tuple(map(float, w)))
        if t[:1] == ["end"]:
            block = None
    open(path, "w").write("\n".join(out))


class Run:
    def __init__(self, name, d):
        self.name, self.dir = name, d
        self.error = None
        self.warnings, self.stderr = [], ""
        self.wall = self.loop_wall = 0.0
        self.steps = self.cuts = self.forced = 0

    def failed(self, msg):
        self.error = msg
        return self

    def load(self, wall):
        self.wall = wall
        frames, self.header, end = [], None, None
        for line in open(os.path.join(self.dir, "results.ddr")):
            j = json.loads(line)
            t = j["type"]
            if t == "frame":
                frames.append(j)
            elif t == "step":
                self.cuts += j.get("cuts", 0)
                self.forced += 1 if j.get("forced") else 0
            elif t == "warning":
                self.warnings.append(j)
            elif t == "header":
                self.header = j
            elif t == "end":
                end = j
        if end is None:
            return self.failed("results have no end line")
        self.status, self.steps, self.loop_wall = end["status"], end["steps"], end.get("wall_seconds", wall)
        self.t = np.array([f["time"] for f in frames])
        self.c = np.array([[b["centroid"] for b in f["blocks"]] for f in frames])  # frame, block, xyz
        self.v = np.array([[b["velocity"] for b in f["blocks"]] for f in frames])
        self.energy = [f["energy"] for f in frames]
        self.frames = frames
        if not np.all(np.isfinite(self.c)) or not np.all(np.isfinite(self.v)):
            return self.failed("NaN or inf in the results")
        return self

    def at(self, t, block=0):
        """Centroid at time t: quadratic through the three nearest frames (exact for constant
        acceleration)."""
        i = int(np.clip(np.searchsorted(self.t, t), 1, len(self.t) - 2))
        ts, cs = self.t[i - 1:i + 2], self.c[i - 1:i + 2, block]
        return np.array([np.polyval(np.polyfit(ts, cs[:, k], 2), t) for k in range(3)])

    def vel_at(self, t, block=0):
        i = int(np.clip(np.searchsorted(self.t, t), 1, len(self.t) - 2))
        ts, vs = self.t[i - 1:i + 2], self.v[i - 1:i + 2, block, :3]
        return np.array([np.polyval(np.polyfit(ts, vs[:, k], 2), t) for k in range(3)])

    def energy_rise(self):
        """Largest rise of the total energy above its start, as a fraction of (potential released
        + initial kinetic): the scale of what the run moves."""
        tot = np.array([e["total"] for e in self.energy])
        pot = np.array([e["potential"] for e in self.energy])
        scale = max(pot[0] - pot.min(), 0) + self.energy[0]["kinetic"]
        scale += max([e.get("ground_input", 0.0) for e in self.energy] + [0.0])  # ground motion's work
        scale = max(scale, 1e-9 * max(abs(tot[0]), 1.0), 1e-12)
        return (tot.max() - tot[0]) / scale, scale

    def friction_work(self):
        return self.energy[-1].get("friction", 0.0)

    def warning_codes(self):
        return sorted({w["code"] for w in self.warnings})


# ---------------------------------------------------------------- cases
def plane_dem(plane, x0, y0, cell, ncols, nrows, noise=0.0, seed=1):
    xs = x0 + cell * np.arange(ncols)
    ys = y0 + cell * np.arange(nrows)
    z = np.array([[plane.z(x, y) for x in xs] for y in ys])
    if noise > 0:
        z += np.random.default_rng(seed).uniform(-noise, noise, z.shape)
    return (x0, y0, cell, z)


def ctl(dt=DEFAULT_DT, end=2.0, **extra):
    """A run control at the documented defaults apart from `extra`."""
    rc = {"time_step": repr(dt), "end_time": repr(end), "gravity": repr(-G),
          "output_interval": max(1, int(round(0.01 / dt))), "vertices_every": 0, "off_terrain": "stop"}
    rc.update(extra)
    return rc


def material_opts(friction, penalty=None, material=None, cohesion=0.0):
    o = ["--friction-angle", friction, "--cohesion", cohesion]
    if penalty is not None:
        o += ["--normal-stiffness", penalty]
    if material is not None:
        o += ["--default-material", ",".join(repr(float(m)) for m in material)]
    return o


class Case:
    """One scene and its check. `check(run)` returns (ok, error, message): error is the relative
    error the sweep plots (None if the case has no such number)."""

    def __init__(self, name, fact, build, check, required=True, sweep=None, group="incline"):
        self.name, self.fact, self.build, self.check = name, fact, build, check
        self.required, self.sweep, self.group = required, sweep, group


def incline_scene(a, phi, dip=0.0, yaw=0.0, terrain="exact", dims=(1.0, 1.0, 1.0), v0=None, cell=1.0,
                  extent=(24, 16), cohesion=0.0, material=None):
    """A box at rest (or moving at v0 down the slope) on a planar incline; terrain 'exact' (OBJ
    edited onto the plane), 'rounded' (asc2obj's 0.1 mm), 'noise1mm' or 'noise1cm' (uniform)."""
    L = max(dims)
    nx, ny = extent
    # The block starts up-slope of the grid's centre so that it slides across the grid.
    plane = Plane(a, dip, z0=10.0, xc=nx * cell / 2, yc=ny * cell / 2)
    start = np.array([nx * cell / 2, ny * cell / 2]) - (nx * cell * 0.3) * plane.horizontal[:2]
    noise = {"noise1mm": 1e-3, "noise1cm": 1e-2}.get(terrain, 0.0)

    def build(dt, penalty, end):
        dem = plane_dem(plane, 0.0, 0.0, cell, nx + 1, ny + 1, noise=noise)
        # On noisy terrain the block's base starts on the highest node under it (+ 1 cell), so it
        # touches without overlap and tips onto its supports by at most the noise.
        gap = 0.0
        if noise > 0:
            x0, y0, c, z = dem
            reach = 0.75 * math.hypot(dims[0], dims[1]) + c
            for r in range(z.shape[0]):
                for k in range(z.shape[1]):
                    x, y = x0 + k * c, y0 + r * c
                    if math.hypot(x - start[0], y - start[1]) <= reach:
                        gap = max(gap, (z[r, k] - plane.z(x, y)) * plane.normal[2])
        V, F = box_on_plane(plane, start, dims[0], dims[1], dims[2], yaw, gap=gap)
        vel = {"b": (v0 * plane.down, (0, 0, 0))} if v0 else None
        opts = material_opts(phi, penalty, material, cohesion)
        return dict(dem=dem, blocks=[("b", V, F)], obj2blk_opts=opts, run_ctl=ctl(dt, end, output_interval=1), velocities=vel,
                    exact_terrain=plane.z if terrain == "exact" else None)

    return plane, build


def slide_check(plane, a, phi, t_s=1.0, tol=0.02, dir_tol=0.2, vtol=None, cohesion_acc=0.0, dvn_max=0.05):
    acc = G * (math.sin(math.radians(a)) - math.cos(math.radians(a)) * math.tan(math.radians(phi))) - cohesion_acc
    exact = 0.5 * acc * t_s ** 2

    def check(run):
        d = run.at(t_s) - run.c[0, 0]
        s = float(np.dot(d, plane.down))
        err = abs(s - exact) / exact
        h = d[:2]
        ang = math.degrees(math.atan2(h[0] * plane.horizontal[1] - h[1] * plane.horizontal[0],
                                      np.dot(h, plane.horizontal[:2])))
        # no step may change the block's velocity normal to the plane by more than 0.05 m/s
        dvn = float(np.max(np.abs(np.diff(run.v[:, 0, :3] @ plane.normal)))) if len(run.t) > 1 else 0.0
        msg = (f"s({t_s:g} s) {s:.6g} m vs {exact:.6g} m ({100 * (s / exact - 1):+.3f} %), direction {ang:+.4f} deg, "
               f"largest normal velocity change in a step {dvn:.3g} m/s")
        ok = err <= tol and abs(ang) <= dir_tol and (dvn_max is None or dvn <= dvn_max)
        if vtol is not None:
            v = float(np.dot(run.vel_at(0.05), plane.down))
            ve = acc * 0.05
            msg += f", v(0.05 s) {1e3 * v:.3f} vs {1e3 * ve:.3f} mm/s"
            ok = ok and abs(v - ve) <= vtol
        return ok, err, msg

    return check


def hold_check(plane, tol=1e-4, landing=0.0):
    """Drift along the plane over the run (after `landing` s for a block that starts above noisy
    terrain and drops onto it)."""
    def check(run):
        k = int(np.searchsorted(run.t, landing))
        d = run.c[k:, 0] - run.c[k, 0]
        d -= np.outer(d @ plane.normal, plane.normal)
        d = float(np.max(np.linalg.norm(d, axis=1)))
        # friction does work only where a contact slips: none on a block that is held
        fw = run.friction_work() - run.energy[k].get("friction", 0.0)
        m = run.header["blocks"][0]["mass"]
        fw_max = 1e-6 * m * G
        return d <= tol and fw <= fw_max, None, (
            f"drift along the slope {1e3 * d:.4f} mm from t = {run.t[k]:.2f} to {run.t[-1]:.2f} s "
            f"(limit {1e3 * tol:g} mm), friction work {fw:.3g} J (limit {fw_max:.3g})")

    return check


def block_regime(a_deg, phi_deg, bh):
    """(dynamic regime, Wyllie & Mah's static chart) of a rigid b x h block at rest on an incline."""
    a, tphi = math.radians(a_deg), math.tan(math.radians(phi_deg))
    chart = {(False, False): "stable", (True, False): "slide", (False, True): "topple",
             (True, True): "slide and topple"}[(a_deg > phi_deg, bh < math.tan(a))]
    b, h = bh, 1.0
    if bh >= math.tan(a):  # the weight falls within the base: no pivoting
        return ("slide" if a_deg > phi_deg else "stable"), chart
    # Pivoting from rest about the downhill base edge: angular acceleration, then the edge's
    # reaction R = m a_c - m g in (down-slope, normal) components.
    alpha = 3 * G * (h / 2 * math.sin(a) - b / 2 * math.cos(a)) / (b * b + h * h)
    rs, rn = alpha * h / 2 - G * math.sin(a), alpha * b / 2 + G * math.cos(a)
    if -rs / rn <= tphi:
        return "topple", chart
    return ("slide and topple" if bh < tphi else "slide"), chart


def record_csv(samples):
    """A one-component ground-motion record `t,a` (m/s^2; docs/ground-motion.md)."""
    return "t,a\n" + "".join(f"{t!r},{a!r}\n" for t, a in samples)


def with_record(build, samples, direction):
    """The scene of `build` shaken by a one-component record along `direction`."""
    def b(dt, penalty, end):
        spec = build(dt, penalty, end)
        spec["run_ctl"]["ground_motion"] = "record.csv direction %r %r %r" % tuple(float(c) for c in direction)
        spec["files"] = {"record.csv": record_csv(samples)}
        return spec
    return b


def rel_displacement(run):
    """Centroid displacement relative to the terrain at every frame (frame, xyz)."""
    return run.c[:, 0] - run.c[0, 0]


def coulomb_two_way(ag, mu_g, t_end, h=1e-5):
    """Relative displacement of a block on flat ground under ground acceleration ag(t): it slips
    at -ag -/+ g tan(phi), sticks when its relative velocity reaches 0 with |ag| < g tan(phi)."""
    n = int(round(t_end / h))
    u = np.zeros(n + 1)
    x = w = 0.0
    for k in range(n):
        a = -ag((k + 0.5) * h)
        if w == 0.0:
            w1 = (a - math.copysign(mu_g, a)) * h if abs(a) > mu_g else 0.0
        else:
            w1 = w + (a - math.copysign(mu_g, w)) * h
            if w1 * w < 0:
                w1 = 0.0
        x += 0.5 * (w + w1) * h
        w = w1
        u[k + 1] = x
    return u, h


def seismic_cases():
    """Ground motion on the OBT (docs/ground-motion.md): Newmark's sliding block and Coulomb
    friction on flat ground under harmonic shaking."""
    cases = []
    a, phi = 20.0, 30.0
    ay = G * math.cos(math.radians(a)) * (math.tan(math.radians(phi)) - math.tan(math.radians(a)))
    A, T = 2 * ay, 0.3
    exact = A * T * T * (A - ay) / (2 * ay)
    plane, build = incline_scene(a, phi, 27, 17, "rounded", extent=(24, 16))

    def pulse_check(run, plane=plane, exact=exact):
        s = float(np.dot(rel_displacement(run)[-1], plane.down))
        err = abs(s - exact) / exact
        return err <= 0.02, err, f"permanent displacement {s:.6g} m vs Newmark {exact:.6g} m ({100 * (s / exact - 1):+.3f} %)"

    cases.append(Case(f"seismic: Newmark pulse a{a:g} phi{phi:g} rounded dip27 yaw17",
                      "Newmark's rigid sliding block: a slope-parallel pulse A = 2 a_y for 0.3 s, a_y = g cos a "
                      "(tan phi - tan a), slides A T^2 (A - a_y) / (2 a_y)",
                      with_record(build, [(0.0, 0.0), (0.0, A), (T, A), (T, 0.0), (2.5, 0.0)], -plane.down),
                      pulse_check, group="seismic"))
    mu_g = G * math.tan(math.radians(phi))
    flat, fbuild = incline_scene(0.0, phi, extent=(24, 16))
    for f, name in ((0.6, "sticks"), (3.0, "slides")):
        def ag(t, f=f):
            return f * mu_g * math.sin(2 * math.pi * t / 0.5) if t < 1.0 else 0.0
        samples = [(k * 1e-3, ag(k * 1e-3)) for k in range(1001)] + [(1.001, 0.0)]

        def harmonic_check(run, ag=ag, f=f):
            rel = rel_displacement(run)[:, 0]
            if f < 1:
                slip = float(np.max(np.abs(rel)))
                return slip <= 1e-5, None, f"largest slip relative to the terrain {1e3 * slip:.4f} mm (limit 0.01 mm)"
            ref, h = coulomb_two_way(ag, mu_g, float(run.t[-1]))
            r = ref[np.clip(np.rint(run.t / h).astype(int), 0, len(ref) - 1)]
            peak = float(np.max(np.abs(ref)))
            err = float(np.max(np.abs(rel - r))) / peak
            return err <= 0.02, err, (f"relative displacement within {100 * err:.3f} % of the peak {peak:.4f} m of "
                                      f"Coulomb's two-way sliding; final {rel[-1]:.5f} vs {r[-1]:.5f} m")

        cases.append(Case(f"seismic: flat phi{phi:g}, harmonic {f:g} g tan(phi) {name}",
                          f"a block on flat ground under a horizontal sine of {f:g} g tan(phi) (0.5 s, two cycles) " +
                          ("is held by static friction: no slip relative to the terrain" if f < 1 else
                           "slips at -a_g -/+ g tan(phi) and sticks again (Coulomb's two-way sliding)"),
                          with_record(fbuild, samples, (1.0, 0.0, 0.0)), harmonic_check, group="seismic"))
    return cases


def make_cases():
    cases = []

    # Slides on inclines: s(t) = 1/2 g (sin a - cos a tan phi) t^2 (rigid block, Coulomb friction).
    for a, phi, terrain, dip, yaw, required in [
            (30, 10, "exact", 0, 0, True), (30, 10, "rounded", 0, 0, True),
            (30, 10, "rounded", 27, 17, True), (30, 10, "exact", 27, 17, True),
            (30, 10, "noise1mm", 27, 17, True), (30, 10, "noise1cm", 27, 17, False),
            (30, 29.5, "exact", 0, 0, True), (30, 29.8, "exact", 0, 0, True), (30, 29.8, "rounded", 27, 17, True)]:
        plane, build = incline_scene(a, phi, dip, yaw, terrain, extent=(24, 16))
        near = phi > a - 1
        tol = 0.01 if terrain in ("rounded", "noise1mm") and not near else 0.02
        name = f"slide a{a} phi{phi} {terrain}" + (f" dip{dip} yaw{yaw}" if dip or yaw else "")
        fact = (f"a block on a {a} deg incline with friction {phi} deg slides as 1/2 g (sin a - cos a tan phi) t^2"
                + (" (0.2 deg below critical: v(0.05 s) within 0.5 mm/s)" if near else "")
                + ({"rounded": "; elevations rounded to 0.1 mm by asc2obj",
                    "noise1mm": "; elevations with uniform +-1 mm noise",
                    "noise1cm": "; elevations with uniform +-1 cm noise (reported, no requirement)"}.get(terrain, ""))
                + ("; dip direction oblique to the grid, block yawed" if dip else ""))
        sweep = "incline" if (dip, yaw, phi) == (0, 0, 10) else None
        cases.append(Case(name, fact, build,
                          # (on +-1 cm bumps, 2 cm over a 1 m cell, the normal velocity at 3 m/s changes
                          # by about 0.06 m/s from the relief itself: no limit there)
                          slide_check(plane, a, phi, tol=tol if required else 0.05, dir_tol=0.2 if required else 1.0,
                                      vtol=5e-4 if near else None, dvn_max=0.05 if required else None),
                          required=required, sweep=sweep and (terrain + " terrain")))

    cases += seismic_cases()

    # Friction that holds: friction >= slope + 0.1 deg, drift < 0.1 mm over 2 s.
    # (A 0.3 m high slab on the 60 deg incline: a cube would topple, b/h = 1 < tan 60.)
    for a, phi, terrain, h in [(30, 30.1, "exact", 1), (30, 30.1, "rounded", 1), (30, 30.5, "noise1mm", 1),
                               (60, 89, "exact", 0.3)]:
        plane, build = incline_scene(a, phi, 27 if terrain != "exact" else 0, 17 if terrain != "exact" else 0,
                                     terrain, dims=(1.0, 1.0, h))
        noisy = terrain.startswith("noise")
        cases.append(Case(f"hold a{a} phi{phi} {terrain}",
                          f"friction {phi} deg holds a block (b/h = {1 / h:.3g} > tan a) on a {a} deg incline "
                          f"({terrain} terrain): it stays put" +
                          (" once landed (it starts on the highest node and tips onto its supports; what it gains "
                           "in the 0.3 mm drop it slides off at g (cos a tan phi - sin a) = 0.1 m/s^2: 9 mm in "
                           "0.5 s)" if noisy else ""),
                          build, hold_check(plane, landing=0.6 if noisy else 0.0),
                          sweep="hold" if (phi, terrain) == (30.1, "exact") else None))

    # Cohesion that holds: c A > m g (sin a - cos a tan phi) (45 deg, phi 10, 30 kPa on 1 m^2).
    plane, build = incline_scene(45, 10, cohesion=3e4)
    cases.append(Case("hold a45 phi10 cohesion 30 kPa",
                      "cohesion 30 kPa over the 1 m^2 base holds a 1 m cube that friction alone (10 deg) cannot "
                      "on a 45 deg incline", build, hold_check(plane), group="extreme"))

    # Deceleration where friction holds: a = g (cos a tan phi - sin a), stops at v0^2 / (2 a).
    plane, build = incline_scene(20, 30, v0=3.0, extent=(24, 16))
    decel_build = build
    dec = G * (math.cos(math.radians(20)) * math.tan(math.radians(30)) - math.sin(math.radians(20)))

    def decel_check(run, plane=plane, dec=dec, v0=3.0):
        s = float(np.dot(run.c[-1, 0] - run.c[0, 0], plane.down))
        s_exact = v0 ** 2 / (2 * dec)
        speed = float(np.linalg.norm(run.v[-1, 0, :3]))
        # The deceleration from the stopping distance, and from the speed at half the stopping time.
        t_half = v0 / dec / 2
        dec_mid = (v0 - float(np.dot(run.vel_at(t_half), plane.down))) / t_half
        err = max(abs(s / s_exact - 1), abs(dec_mid / dec - 1))
        return (err <= 0.01 and speed < 1e-3, err,
                f"stops after {s:.5g} m vs {s_exact:.5g} m ({100 * (s / s_exact - 1):+.3f} %), deceleration "
                f"{dec_mid:.5g} vs {dec:.5g} m/s^2, final speed {1e3 * speed:.3f} mm/s")

    cases.append(Case("decelerate a20 phi30 v3", "a block sliding at 3 m/s down a 20 deg incline with friction "
                      "30 deg decelerates at g (cos a tan phi - sin a) and stops", lambda dt, p, e, b=build: b(dt, p, 2.5),
                      decel_check, sweep="decelerate"))

    # Slide to a stop on flat ground: distance v0^2 / (2 g tan phi), no hop.
    flat = Plane(0.0, z0=0.0)

    def stop_build(dt, penalty, end, v0=5.0):
        V, F = box_flat(4.0, 8.0, 0.0, 1, 1, 1)
        return dict(dem=plane_dem(flat, 0, 0, 1.0, 17, 17), blocks=[("b", V, F)], obj2blk_opts=material_opts(30, penalty),
                    run_ctl=ctl(dt, 1.5), velocities={"b": ((v0, 0, 0), (0, 0, 0))}, exact_terrain=None)

    def stop_check(run, v0=5.0):
        s = run.c[-1, 0, 0] - run.c[0, 0, 0]
        s_exact = v0 ** 2 / (2 * G * math.tan(math.radians(30)))
        rise = float(np.max(run.c[:, 0, 2] - run.c[0, 0, 2]))
        err = abs(s / s_exact - 1)
        return (err <= 0.02 and rise <= 1e-3, err,
                f"stops after {s:.5g} m vs {s_exact:.5g} m ({100 * (s / s_exact - 1):+.3f} %), centroid up {1e3 * rise:.3f} mm")

    cases.append(Case("slide to a stop v5 phi30", "a block sliding at 5 m/s on flat ground with friction 30 deg "
                      "stops after v0^2 / (2 g tan phi) and never leaves the ground", stop_build, stop_check,
                      sweep="slide to a stop"))

    # Wyllie & Mah: stable / slide / topple / slide and topple by b/h against tan a and a against phi.
    # Wyllie & Mah's chart is static: topple iff b/h < tan a, slide iff a > phi. The motion that
    # starts is decided by the dynamics (Sagaseta 1986): a block that slides has its base reaction
    # tilted by phi, so it topples as well only if b/h < tan phi; a block that starts to pivot
    # about its downhill edge does so without slipping if the friction that pivoting needs,
    # |R_s| / R_n at the edge, is within tan phi. The last two cases are where the chart and the
    # dynamics disagree; the engine must follow the dynamics.
    for a, phi, bh in [(20, 35, 1.0), (30, 20, 1.0), (30, 40, 0.4), (30, 10, 0.15), (30, 20, 0.45), (30, 20, 0.25)]:
        regime, chart = block_regime(a, phi, bh)
        h = 1.0
        plane, build = incline_scene(a, phi, dims=(bh * h, 1.0, h), extent=(24, 16))

        def wm_check(run, regime=regime, plane=plane, bh=bh, a=a):
            # Rotation about the horizontal axis across the slope, and the slide of the base's
            # downhill edge (its lowest vertices) at the first frame where the block has turned by
            # 10 deg (or the end).
            rot = np.array([np.linalg.norm(f["blocks"][0]["rotation"]) for f in run.frames])
            k = int(np.argmax(rot > math.radians(10))) if np.any(rot > math.radians(10)) else len(rot) - 1
            # box() numbers the base's downhill edge (+e1 = down the slope, base) as vertices 1 and 3
            edge = lambda f: 0.5 * (np.array(f["blocks"][0]["vertices"][1]) + np.array(f["blocks"][0]["vertices"][3]))
            slip = float(np.dot(edge(run.frames[k]) - edge(run.frames[0]), plane.down))
            toppled = rot.max() > math.radians(2)
            slid = slip > 5e-3
            got = {(False, False): "stable", (True, False): "slide", (False, True): "topple",
                   (True, True): "slide and topple"}[(slid, toppled)]
            return got == regime, None, (f"{got} (expected {regime}): rotation {math.degrees(rot.max()):.2f} deg, "
                                         f"base slip {1e3 * slip:.2f} mm at t = {run.t[k]:.3f} s")

        def wm_build(dt, p, e, b=build):
            spec = b(dt, p, 1.0)
            spec["run_ctl"]["vertices_every"] = 1
            spec["run_ctl"]["rigid_vertices"] = "on"  # the check reads the frames' vertices
            return spec

        cases.append(Case(f"Wyllie-Mah a{a} phi{phi} b/h {bh}: {regime}",
                          f"a block b/h = {bh} on a {a} deg incline with friction {phi} deg starts to {regime} "
                          f"(Wyllie & Mah's static chart: {chart})", wm_build, wm_check, group="regimes"))

    # Drop and bounce: never above the drop height, energy never rises.
    def drop_build(dt, penalty, end):
        V, F = box_flat(4.0, 4.0, 1.0, 1, 1, 1)
        return dict(dem=plane_dem(flat, 0, 0, 1.0, 9, 9), blocks=[("b", V, F)],
                    obj2blk_opts=material_opts(30, penalty, (2500, 5e9, 0.0)),
                    run_ctl=ctl(dt, 1.5), velocities=None, exact_terrain=None)

    def drop_check(run):
        z = run.c[:, 0, 2]
        first = int(np.argmax(run.v[:, 0, 2] > 0)) if np.any(run.v[:, 0, 2] > 0) else len(z) - 1
        rebound = float(z[first:].max() - z[0]) if first < len(z) else 0.0
        rise, scale = run.energy_rise()
        fw = run.friction_work()  # a vertical drop slides nowhere
        return (rebound <= 0 and rise <= 1e-3 and fw <= 1e-4 * scale, max(rise, 0.0) if rise > 0 else None,
                f"rebound {1e3 * rebound:+.3f} mm against the drop height, energy rise {100 * rise:+.4f} % "
                f"(limit 0.1 %), friction work {100 * fw / scale:.4f} % of the drop energy (limit 0.01 %)")

    cases.append(Case("drop 1 m phi30", "a cube dropped 1 m on flat ground never rises above its drop height, the total "
                      "energy never rises, and friction does no work: with nu = 0 nothing pushes the base corners "
                      "sideways (with nu = 0.3 they slip outward as the cube bulges: 0.38 % of the drop energy)",
                      drop_build, drop_check, group="energy", sweep="drop"))

    # A resting stack of 8 cubes: stays put, no friction work.
    def stack_build(dt, penalty, end):
        blocks = []
        for k in range(8):
            V, F = box_flat(4.0, 4.0, float(k), 1, 1, 1)
            blocks.append((f"s{k}", V, F))
        return dict(dem=plane_dem(flat, 0, 0, 1.0, 9, 9), blocks=blocks, obj2blk_opts=material_opts(30, penalty),
                    run_ctl=ctl(dt, 1.0), velocities=None, exact_terrain=None)

    def stack_check(run):
        d = float(np.max(np.linalg.norm(run.c - run.c[0][None], axis=2)))
        fw = run.friction_work()
        return (d <= 1e-4 and abs(fw) < 1e-6 * 8 * 2500 * G, None,
                f"largest drift {1e3 * d:.4f} mm, friction work {fw:.3g} J")

    cases.append(Case("stack of 8", "a resting stack of 8 cubes on flat ground stays put and dissipates nothing by "
                      "friction", stack_build, stack_check, group="energy"))

    # A free non-symmetric block spinning about a skew axis: angular momentum and kinetic energy kept.
    zero_g = Plane(0.0, z0=0.0)

    def spin_build(dt, penalty, end):
        V, F = box_flat(8.0, 8.0, 50.0, 1.0, 2.0, 3.0, yaw_deg=20)
        return dict(dem=plane_dem(zero_g, 0, 0, 2.0, 9, 9), blocks=[("b", V, F)], obj2blk_opts=material_opts(30, penalty),
                    run_ctl=ctl(dt, 2.0, gravity="0 0 0", vertices_every=1, rigid_vertices="on"),
                    velocities={"b": ((0, 0, 0), (0.7, 1.3, -0.9))}, exact_terrain=None)

    def spin_check(run):
        faces = run.header["blocks"][0]["faces"]
        Ls, Ks = [], []
        for f in run.frames:
            if "vertices" not in f["blocks"][0]:
                continue
            _, _, I = polyhedron_mass(f["blocks"][0]["vertices"], faces)
            w = np.array(f["blocks"][0]["velocity"][3:6])
            Ls.append(I @ w)
            Ks.append(0.5 * w @ I @ w)
        Ls, Ks = np.array(Ls), np.array(Ks)
        dL = float(np.max(np.linalg.norm(Ls - Ls[0], axis=1)) / np.linalg.norm(Ls[0]))
        dK = float(np.max(np.abs(Ks - Ks[0])) / Ks[0])
        return (dL <= 0.01 and dK <= 0.01, max(dL, dK),
                f"angular momentum off by up to {100 * dL:.3f} %, rotational kinetic energy by {100 * dK:.3f} % "
                f"over {run.t[-1]:.1f} s (limit 1 %)")

    cases.append(Case("free spin", "a free 1 x 2 x 3 m block spinning about a skew axis keeps its angular momentum and "
                      "kinetic energy (the 12-DOF rotation, not only translation)", spin_build, spin_check,
                      group="conservation"))

    # Two blocks colliding in the air: momentum kept.
    def collide_build(dt, penalty, end):
        A = box_flat(6.0, 8.0, 50.0, 1, 1, 1)
        B = box_flat(7.5, 8.3, 50.2, 1, 1, 1)
        return dict(dem=plane_dem(zero_g, 0, 0, 2.0, 9, 9), blocks=[("a", *A), ("b", *B)],
                    obj2blk_opts=material_opts(30, penalty), run_ctl=ctl(dt, 1.0, gravity="0 0 0"),
                    velocities={"a": ((2.0, 0, 0), (0, 0, 0))}, exact_terrain=None)

    def collide_check(run):
        p = run.v[:, 0, :3] + run.v[:, 1, :3]  # equal masses
        dp = float(np.max(np.linalg.norm(p - p[0], axis=1)) / np.linalg.norm(p[0]))
        hit = float(np.linalg.norm(run.v[-1, 1, :3]))
        return (dp <= 1e-3 and hit > 0.1, dp,
                f"momentum off by up to {100 * dp:.4f} % (limit 0.1 %), struck block leaves at {hit:.3f} m/s")

    cases.append(Case("collision", "two blocks colliding off-centre in free flight keep their total momentum",
                      collide_build, collide_check, group="conservation"))

    # ---- stiff and extreme: right, or the run says why not.
    def extreme_incline(name, fact, dt=DEFAULT_DT, penalty=None, material=None, dims=(1, 1, 1), tol=0.02):
        plane, build = incline_scene(30, 10, dims=dims, material=material)
        cases.append(Case(name, fact, lambda d, p, e, b=build: b(dt, penalty, 2.0),
                          slide_check(plane, 30, 10, tol=tol), required=False, group="extreme"))

    extreme_incline("stiff x1000", "E and penalty 1000 x the default: the slide is still right", penalty=2e13,
                    material=(2500, 5e12, 0.3))
    extreme_incline("soft E 1e5 Pa", "a very soft block (E = 1e5 Pa) slides as a rigid one would",
                    material=(2500, 1e5, 0.3))
    extreme_incline("dt x10", "dt 10 x the default (5e-3 s)", dt=5e-3)
    extreme_incline("dt x100", "dt 100 x the default (5e-2 s)", dt=5e-2)
    extreme_incline("plate 1 x 1 x 0.01", "a 1 x 1 x 0.01 m plate slides as a cube does", dims=(1, 1, 0.01))

    # A penalty 40 x the block's own stiffness E L: the contact states chatter while it slides
    # (3.5 % too much deceleration at every dt); the run must say so (open_close).
    cases.append(Case("decelerate, penalty 40 E L", "the deceleration case on springs of 2e11 N/m = 40 E L (dt 1e-4 s, "
                      "below the time_step warning): right, or the run reports chattering contacts",
                      lambda dt, p, e, b=decel_build: b(1e-4, 2e11, 2.5), decel_check, required=False, group="extreme"))

    # Sizes 1:1000 in one scene: a 1 cm and a 10 m cube slide side by side, each as alone.
    plane_s = Plane(30, 0, z0=40.0, xc=40, yc=20)

    def sizes_build(dt, penalty, end):
        big = box_on_plane(plane_s, (20.0, 12.0), 10, 10, 10)
        small = box_on_plane(plane_s, (20.0, 28.0), 0.01, 0.01, 0.01)
        return dict(dem=plane_dem(plane_s, 0, 0, 1.0, 81, 41), blocks=[("big", *big), ("small", *small)],
                    obj2blk_opts=material_opts(10, penalty), run_ctl=ctl(dt, 1.0), velocities=None,
                    exact_terrain=plane_s.z)

    def sizes_check(run):
        exact = 0.5 * G * (math.sin(math.radians(30)) - math.cos(math.radians(30)) * math.tan(math.radians(10)))
        errs = [abs(float(np.dot(run.at(1.0, b) - run.c[0, b], plane_s.down)) / exact - 1) for b in (0, 1)]
        return (max(errs) <= 0.01, max(errs),
                f"10 m cube {100 * errs[0]:.3f} %, 1 cm cube {100 * errs[1]:.3f} % off s(1 s) (limit 1 %)")

    cases.append(Case("sizes 1:1000", "a 1 cm and a 10 m cube on the same incline each slide as they would alone "
                      "(contact tolerance and displacement limit per block)", sizes_build, sizes_check, group="extreme"))

    # Impact at 40 m/s on flat ground: no rebound above what the energy allows, energy never rises.
    def impact_build(dt, penalty, end):
        V, F = box_flat(4.0, 4.0, 0.05, 1, 1, 1)
        return dict(dem=plane_dem(flat, 0, 0, 1.0, 9, 9), blocks=[("b", V, F)], obj2blk_opts=material_opts(30, penalty),
                    run_ctl=ctl(dt, 1.0), velocities={"b": ((3.0, 0, -40.0), (0, 0, 0))}, exact_terrain=None)

    def impact_check(run):
        rise, _ = run.energy_rise()
        zmax = float(run.c[:, 0, 2].max() - run.c[0, 0, 2])
        allowed = 40.0 ** 2 / (2 * G)
        below = float(run.c[:, 0, 2].min() - 0.5)
        return (rise <= 1e-3 and zmax <= allowed and below > -0.05, None,
                f"energy rise {100 * rise:+.4f} % (limit 0.1 %), highest rebound {zmax:.3f} m, lowest centroid "
                f"{1e3 * below:+.1f} mm against resting")

    cases.append(Case("impact 40 m/s", "a cube hitting flat ground at 40 m/s does not pass through it and gains no "
                      "energy", impact_build, impact_check, required=False, group="extreme"))
    return cases


# ---------------------------------------------------------------- running and reporting
def evaluate(pipe, case, dt=DEFAULT_DT, penalty=None, tag="default"):
    spec = case.build(dt, penalty, 2.0)
    name = (case.name + "-" + tag).replace(" ", "_").replace(":", "_").replace("/", "_")
    run = pipe.run_case(name, **spec)
    res = {"case": case.name, "dt": dt, "penalty": penalty or DEFAULT_PENALTY, "wall": run.wall,
           "loop_wall": run.loop_wall, "steps": run.steps, "cuts": run.cuts, "forced": run.forced,
           "warnings": run.warning_codes() if run.error is None else [], "error": None}
    if run.error is not None:
        res.update(outcome="FAIL", message=run.error)
        return res
    try:
        ok, err, msg = case.check(run)
    except Exception as e:  # a check that cannot evaluate the run is a failure of the run
        ok, err, msg = False, None, f"check raised {type(e).__name__}: {e}"
    rise, _ = run.energy_rise()
    if rise > 1e-3:  # every case: the total energy never rises by more than 0.1 % of what the run moves
        ok = False
        msg += f"; total energy rose by {100 * rise:.3f} % (limit 0.1 %)"
    res.update(error=err, message=msg, energy_rise=rise, friction_work=run.friction_work(), status=run.status)
    if ok:
        res["outcome"] = "right"
    elif res["warnings"] or run.status != "complete":
        res["outcome"] = "warned"
        res["message"] += f"; dda-run: {run.status}; warned: {', '.join(res['warnings'])}"
    else:
        res["outcome"] = "WRONG"
    return res


SWEEP_DT = [2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5]
SWEEP_PENALTY = [2e9, 2e10, 2e11]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--out", default="verification")
    ap.add_argument("--quick", action="store_true", help="defaults only, no sweep, no report")
    ap.add_argument("--cases", default="", help="comma-separated substrings of case names")
    ap.add_argument("--work", default="", help="scratch folder (default: a temporary one)")
    ap.add_argument("--block-model", default="", choices=["", "auto", "rigid", "deformable"],
                    help="run control block_model of every run (default: the run control's default)")
    ap.add_argument("--json", default="", help="also write every case's result to this JSON file")
    a = ap.parse_args()
    for t in ("asc2obj", "obj2blk", "dda-run"):
        if not os.access(os.path.join(a.bin, t), os.X_OK):
            sys.exit(f"suite: {a.bin}/{t} not found: build first (cmake --build build) or pass --bin")
    work = a.work or tempfile.mkdtemp(prefix="dda-verify-")
    os.makedirs(work, exist_ok=True)
    pipe = Pipeline(a.bin, work, a.block_model)
    cases = make_cases()
    if a.cases:
        keys = [k.strip() for k in a.cases.split(",") if k.strip()]
        cases = [c for c in cases if any(k in c.name for k in keys)]
    results, bad = [], []
    for c in cases:
        r = evaluate(pipe, c)
        r["required"], r["fact"], r["group"] = c.required, c.fact, c.group
        results.append(r)
        flag = r["outcome"]
        if flag in ("WRONG", "FAIL") or (c.required and flag != "right"):
            bad.append(c.name)
        print(f"{flag:6s} {c.name}: {r['message']} [{r['steps']} steps, {r['loop_wall']:.2f} s, {r['cuts']} cuts, "
              f"{r['forced']} forced]", flush=True)
    sweeps = []
    if not a.quick:
        for c in cases:
            if not c.sweep:
                continue
            for p in SWEEP_PENALTY:
                for dt in SWEEP_DT:
                    r = evaluate(pipe, c, dt, p, tag=f"dt{dt:g}-p{p:g}")
                    r["sweep"] = c.sweep
                    sweeps.append(r)
                    print(f"  sweep {c.name} dt {dt:g} p {p:g}: {r['outcome']} {r['message']} "
                          f"[{r['loop_wall']:.2f} s]", flush=True)
        write_report(a.out, results, sweeps)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"block_model": a.block_model or "default", "cases": results}, f, indent=1, default=float)
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)
    if bad:
        print(f"suite: {len(bad)} of {len(cases)} cases not right: {', '.join(bad)}", file=sys.stderr)
        sys.exit(1)
    print(f"suite: all {len(cases)} cases right or warned as they should be")


def write_report(out, results, sweeps):
    os.makedirs(os.path.join(out, "plots"), exist_ok=True)
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump({"cases": results, "sweeps": sweeps}, f, indent=1, default=float)
    plots = plot_sweeps(out, sweeps)
    L = ["# Verification report", "",
         "Written by `make -f Makefile.pipeline verify` (verification/suite.py); every case is built through "
         "asc2obj -> obj2blk -> dda-run. What it means: docs/verification.md.", "",
         "## Every case at the documented defaults (dt 5e-4 s, penalty 2e10 N/m)", "",
         "| case | outcome | what is checked | measured | steps | loop wall (s) | cuts | forced | energy rise | warnings |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        rise = r.get("energy_rise")
        L.append(f"| {r['case']} | {r['outcome']}{'' if r['required'] else ' (no requirement)'} | {r['fact']} | "
                 f"{r['message']} | {r['steps']} | {r['loop_wall']:.3f} | {r['cuts']} | {r['forced']} | "
                 f"{'' if rise is None else f'{100 * rise:+.4f} %'} | {', '.join(r['warnings'])} |")
    L += ["", "## Sweeps: error against run time", ""]
    for name in sorted({s["sweep"] for s in sweeps}):
        L += [f"### {name}", "", f"![{name}](plots/{plots.get(name, '')})", "",
              "| dt (s) | penalty (N/m) | outcome | error | loop wall (s) | steps | cuts | forced | warnings |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for s in [s for s in sweeps if s["sweep"] == name]:
            e = s["error"]
            L.append(f"| {s['dt']:g} | {s['penalty']:g} | {s['outcome']} | {'' if e is None else f'{e:.3g}'} | "
                     f"{s['loop_wall']:.3f} | {s['steps']} | {s['cuts']} | {s['forced']} | {', '.join(s['warnings'])} |")
        L.append("")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    print(f"suite: wrote {out}/report.md")


FLOOR = 1e-13  # errors below are drawn here (round-off)


def plot_sweeps(out, sweeps):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    files = {}
    for name in sorted({s["sweep"] for s in sweeps}):
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        rows = [s for s in sweeps if s["sweep"] == name]
        for p in SWEEP_PENALTY:
            pts = sorted((s["loop_wall"], s["error"], s["dt"]) for s in rows
                         if s["penalty"] == p and s["error"] is not None and s["loop_wall"] > 0)
            if not pts:
                continue
            ax.loglog([q[0] for q in pts], [max(q[1], FLOOR) for q in pts], "o-", label=f"landslide-dda, penalty {p:g} N/m")
            for w, e, dt in pts:
                ax.annotate(f"{dt:g}", (w, max(e, FLOOR)), fontsize=6, xytext=(3, 3), textcoords="offset points")
        if name.startswith("exact"):
            ax.loglog(PEER["wall"], PEER["error"], "s--", color="grey", label="YADE 2023.02a (DEM), same case")
        ax.set_xlabel("loop wall time (s), 2 s simulated" if "terrain" in name else "loop wall time (s)")
        ax.set_ylabel(f"relative error (below {FLOOR:g}: drawn at it)")
        ax.set_title(f"{name}: error against run time (labels: dt in s)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fn = name.replace(" ", "_") + ".png"
        fig.tight_layout()
        fig.savefig(os.path.join(out, "plots", fn), dpi=120)
        plt.close(fig)
        files[name] = fn
    return files


if __name__ == "__main__":
    main()
