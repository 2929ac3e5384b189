#!/usr/bin/env python3
"""Run-out statistics of several dda-post summaries of one scene, and their spread (issue 18).

    runout_stats.py LABEL=post_dir [LABEL=post_dir ...] [--reference LABEL]

For each run (a dda-post output folder, summary.json): the farthest single block's run-out (the
largest horizontal distance any block's centroid reached from its start), the mass-weighted
percentiles P50 / P90 / P95 of the blocks' run-outs (P95: 95 % of the mass ran out no further:
the deposit toe as a mass percentile), and the centre of mass's horizontal travel. Then each
run's difference from the reference run (the first unless --reference), and the spread of the
runs given: (largest - smallest) / mean, per statistic.

A statistic that two perturbations of the same model within its own error (dt 5 % up or down,
the contact tolerance 4 % up or down) move by as much as two models differ is not one on which
the models can be told apart: that is what the spread is for. Needs only python3 (json).
"""
import json
import sys


def percentile(values, weights, q):
    """Weighted percentile, linear between the blocks' cumulative-mass midpoints."""
    pairs = sorted(zip(values, weights))
    total = sum(weights)
    acc, points = 0.0, []
    for v, w in pairs:
        points.append(((acc + 0.5 * w) / total, v))
        acc += w
    if q <= points[0][0]:
        return points[0][1]
    for (p0, v0), (p1, v1) in zip(points, points[1:]):
        if q <= p1:
            return v0 + (v1 - v0) * (q - p0) / (p1 - p0)
    return points[-1][1]


STATS = ("farthest block", "P95 of the mass", "P90 of the mass", "P50 of the mass", "centre of mass")


def stats(post):
    s = json.load(open(f"{post}/summary.json"))
    run_out = [b["run_out"] for b in s["blocks"]]
    mass = [b["mass"] for b in s["blocks"]]
    return {"farthest block": max(run_out),
            "P95 of the mass": percentile(run_out, mass, 0.95),
            "P90 of the mass": percentile(run_out, mass, 0.90),
            "P50 of the mass": percentile(run_out, mass, 0.50),
            "centre of mass": s["overall"]["centre_of_mass"]["horizontal_travel"]}


def main():
    args, ref = [], None
    it = iter(sys.argv[1:])
    for a in it:
        if a == "--reference":
            ref = next(it)
        else:
            args.append(a.split("=", 1))
    runs = {label: stats(post) for label, post in args}
    labels = [label for label, _ in args]
    ref = ref or labels[0]
    print(f"{'run-out (m)':18s}" + "".join(f"{label:>14s}" for label in labels) + f"{'spread':>10s}")
    for k in STATS:
        vals = [runs[label][k] for label in labels]
        mean = sum(vals) / len(vals)
        print(f"{k:18s}" + "".join(f"{v:14.2f}" for v in vals) + f"{100 * (max(vals) - min(vals)) / mean:9.2f} %")
    print(f"against {ref}:")
    for k in STATS:
        r = runs[ref][k]
        print(f"{k:18s}" + "".join(f"{100 * (runs[label][k] / r - 1):+13.2f}%" for label in labels))


if __name__ == "__main__":
    main()
