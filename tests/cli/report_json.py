#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The --report JSON of `bitemesh mesh` and `bitemesh quality`: valid JSON whose counts are those of
the mesh written beside it and of the printed summary.
usage: report_json.py BITEMESH WORKDIR"""
import json
import os
import re
import subprocess
import sys

bitemesh, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
mesh, report, qreport = (os.path.join(work, n) for n in ("r.mesh", "r.json", "q.json"))


def run(*args):
    p = subprocess.run([bitemesh, *args], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"bitemesh {' '.join(args)}: exit {p.returncode}\n{p.stderr}")
    return p.stdout


def medit_counts(path):
    counts, lines = {}, open(path).read().split()
    for key in ("Vertices", "Triangles", "Edges"):
        if key in lines:
            counts[key] = int(lines[lines.index(key) + 1])
    return counts


out = run("mesh", "lshape", "--metric", "rotated", "--parts", "3", "--threads", "2", "-o", mesh, "--report", report)
r = json.load(open(report))
c = medit_counts(mesh)
assert r["vertices"] == c["Vertices"] and r["triangles"] == c["Triangles"], (r["vertices"], r["triangles"], c)
assert r["boundary_edges"] == c["Edges"], (r["boundary_edges"], c)
assert r["quality"]["triangles"] == r["triangles"], r["quality"]
assert r["parallel"]["parts"] == 3 and len(r["parallel"]["per_part"]) == 3, r["parallel"]
assert sum(p["triangles"] for p in r["parallel"]["per_part"]) <= r["triangles"]
assert r["threads"] == 2 and r["processes"] == 1
printed = re.search(r"edges +([0-9.]+) % in", out).group(1)
assert f"{100 * r['quality']['edges_in_range']:.2f}" == printed, (r["quality"]["edges_in_range"], printed)
assert sum(r["quality"]["q_histogram"]) == r["triangles"]

run("quality", mesh, "--metric", "rotated", "--report", qreport)
q = json.load(open(qreport))
assert q["triangles"] == c["Triangles"] and q["vertices"] == c["Vertices"], q

# The headline of `bitemesh mesh` is the mesh against the metric as given (issue 22): what `bitemesh
# quality` says of the same mesh and metric, to 0.1 percentage points (the same here, up to the
# rounding of the written coordinates); the figures against the control spacing are a second block.
KEYS = ("edges_in_range", "q_mean", "q_min", "length_mean", "bad_triangles", "ideal_triangles")


def agree(a, b, what):
    for k in KEYS:
        tol = 1e-3 * (abs(b[k]) if k == "ideal_triangles" else 1.0)
        assert abs(a[k] - b[k]) <= tol, (what, k, a[k], b[k])


assert r["quality_against"] == "input metric", r["quality_against"]
agree(r["quality"], q, "preset")
assert r["quality"] != r["spacing_quality"], "the two blocks measure against different metrics"
data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "good")
bg, sol = os.path.join(data, "grid20.mesh"), os.path.join(data, "grid20.sol")
out = run("mesh", bg, "-sol", sol, "-out", mesh, "--report", report)
r = json.load(open(report))
run("quality", mesh, "-sol", sol, "--background", bg, "--report", qreport)
agree(r["quality"], json.load(open(qreport)), "mmg2d form")
printed = re.search(r"triangles \(ideal ([0-9]+) for the input metric", out).group(1)
assert printed == f"{r['quality']['ideal_triangles']:.0f}", (printed, r["quality"]["ideal_triangles"])
assert r["spacing"]["input_area"] > 0 and r["spacing"]["metric_area"] >= r["spacing"]["input_area"] * 0.9, r["spacing"]
# The wall preset follows the domain's walls: `quality` takes them from the mesh's boundary (it once
# took a frame of vertices alone, no walls, and judged the README's mesh 57.7 % in range against the
# 82.0 % that `mesh` reported). Given the same domain (--domain) they are the same metric and agree
# as the mmg2d form does; from the mesh's boundary, which is the resampled one (0.0005 off the input,
# a quarter of the wall layer's first size), to 1 percentage point.
msh = os.path.join(work, "wall.msh")
run("mesh", "naca0012", "--metric", "wall", "-o", msh, "--report", report)
a = json.load(open(report))["quality"]
run("quality", msh, "--metric", "wall", "--domain", "naca0012", "--report", qreport)
agree(a, json.load(open(qreport)), "wall, --domain")
run("quality", msh, "--metric", "wall", "--report", qreport)
b = json.load(open(qreport))
for k in ("edges_in_range", "q_mean", "length_mean"):
    assert abs(a[k] - b[k]) <= 1e-2, ("wall", k, a[k], b[k])
assert abs(a["ideal_triangles"] / b["ideal_triangles"] - 1) <= 1e-2, (a["ideal_triangles"], b["ideal_triangles"])
print("report JSON: valid, its counts are the mesh's, its headline is `bitemesh quality`'s")
