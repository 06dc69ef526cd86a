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
print("report JSON: valid, and its counts are the mesh's")
