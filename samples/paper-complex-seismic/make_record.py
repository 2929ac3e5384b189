#!/usr/bin/python3
"""A synthetic three-component strong-motion record for samples/paper-complex-seismic (CSV
`t,ax,ay,az` in g, docs/ground-motion.md), made reproducibly from a fixed seed with Python's
standard library only (the same bytes on every machine).

Stationary Kanai-Tajimi noise (ground frequency 2.5 Hz, damping 0.6: a firm site) as a sum of
harmonics with random phases, shaped by a Jennings-type envelope (rise 2 s, strong motion to
8 s, exponential decay to 20 s), then corrected so that the ground ends at rest where it started
(final velocity and displacement 0, through two smooth envelope-shaped corrections), and scaled
so that the x component's peak is 1 g, y's 0.8 g and z's 0.5 g. The run control's `scale` sets
the real peak (`scale 0.3`: 0.3 g).

    /usr/bin/python3 samples/paper-complex-seismic/make_record.py -o samples/paper-complex-seismic/record.csv
"""
import argparse
import math
import random

DT, DURATION = 0.01, 20.0
N = int(round(DURATION / DT)) + 1
OMEGA_G, ZETA_G = 2 * math.pi * 2.5, 0.6


def kanai_tajimi(w):
    r = (w / OMEGA_G) ** 2
    return (1 + 4 * ZETA_G ** 2 * r) / ((1 - r) ** 2 + 4 * ZETA_G ** 2 * r)


def envelope(t):
    if t < 2.0:
        return (t / 2.0) ** 2
    if t < 8.0:
        return 1.0
    return math.exp(-0.5 * (t - 8.0))


def end_state(a):
    """The ground's velocity and displacement at the end of the piecewise-linear record a (the
    exact integrals dda-run uses, model/ground_motion.cpp)."""
    v = u = 0.0
    for k in range(len(a) - 1):
        u += DT * v + DT * DT / 6 * (2 * a[k] + a[k + 1])
        v += 0.5 * DT * (a[k] + a[k + 1])
    return v, u


def component(rng, fmax):
    df, f = 0.05, 0.1
    harmonics = []
    while f <= fmax:
        w = 2 * math.pi * f
        harmonics.append((w, math.sqrt(2 * kanai_tajimi(w) * 2 * math.pi * df), rng.uniform(0, 2 * math.pi)))
        f += df
    t = [k * DT for k in range(N)]
    a = [envelope(tk) * sum(amp * math.cos(w * tk + ph) for w, amp, ph in harmonics) for tk in t]
    # end at rest: a -= c1 e(t) + c2 e(t) t / T, with c1, c2 from the final velocity and displacement
    e1 = [envelope(tk) for tk in t]
    e2 = [envelope(tk) * tk / DURATION for tk in t]
    (v0, u0), (v1, u1), (v2, u2) = end_state(a), end_state(e1), end_state(e2)
    det = v1 * u2 - v2 * u1
    c1, c2 = (v0 * u2 - v2 * u0) / det, (v1 * u0 - v0 * u1) / det
    a = [a[k] - c1 * e1[k] - c2 * e2[k] for k in range(N)]
    a[0] = a[-1] = 0.0
    peak = max(abs(x) for x in a)
    return [x / peak for x in a]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--seed", type=int, default=20261220)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    ax = component(rng, 20.0)
    ay = [0.8 * x for x in component(rng, 20.0)]
    az = [0.5 * x for x in component(rng, 25.0)]
    with open(args.output, "w") as f:
        f.write("# synthetic record (samples/paper-complex-seismic/make_record.py, seed %d): g; peaks x 1, y 0.8, z 0.5\n"
                % args.seed)
        f.write("t,ax,ay,az\n")
        for k in range(N):
            f.write("%.2f,%.6f,%.6f,%.6f\n" % (k * DT, ax[k], ay[k], az[k]))


if __name__ == "__main__":
    main()
