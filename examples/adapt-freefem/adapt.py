#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The adaptation loop with a real solver (issue 26): FreeFem++ solves a Poisson problem with a
steep internal layer (poisson.edp); bitemesh makes the next mesh from the Hessian of the solution
at a growing vertex count (--hessian, --target-vertices) and carries the solution over
(--transfer). The same counts on uniform isotropic meshes (bitemesh's own, --target-vertices with
a constant size) give the comparison. Prints one line per cycle and the fitted convergence rates.

usage: adapt.py BITEMESH WORKDIR [--cycles 5] [--start 500] [--hgrad 1.3] [--pregrade]
                [--gradation-space physical|metric] [--assert]
--assert checks the rates: the adapted L2 error at least N^-0.85, and better than uniform's at
every count. The last cycle's mesh is also drawn, WORKDIR/meshN.svg.
Debian's FreeFem++ needs its plugin directory: FF_LOADPATH is set to /usr/lib/freefem++."""
import argparse
import math
import os
import re
import subprocess
import sys

ap = argparse.ArgumentParser()
ap.add_argument("bitemesh")
ap.add_argument("work")
ap.add_argument("--cycles", type=int, default=5)
ap.add_argument("--start", type=int, default=500, help="vertices of the first adapted mesh; each cycle doubles it")
ap.add_argument("--hgrad", default="1.3", help="bitemesh's gradation (its default); off: none")
ap.add_argument("--pregrade", action="store_true", help="bitemesh mesh --pregrade (docs/adaptation.md)")
ap.add_argument("--gradation-space", default="physical", help="bitemesh mesh --gradation-space: physical or metric")
ap.add_argument("--assert", dest="check", action="store_true")
a = ap.parse_args()
os.makedirs(a.work, exist_ok=True)
here = os.path.dirname(os.path.abspath(__file__))
env = dict(os.environ, FF_LOADPATH=os.environ.get("FF_LOADPATH", "/usr/lib/freefem++"))
path = lambda name: os.path.join(a.work, name)


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stdout}\n{p.stderr}")
    return p.stdout


def solve(mesh, sol, previous="none"):
    out = run(["FreeFem++", "-nw", "-v", "0", os.path.join(here, "poisson.edp"), mesh, sol, previous])
    m = re.search(r"vertices (\d+) triangles (\d+) L2 (\S+) Linf (\S+) H1 (\S+)(?: change (\S+))?", out)
    if not m:
        sys.exit(f"no result line from FreeFem++:\n{out}")
    return {"vertices": int(m[1]), "triangles": int(m[2]), "L2": float(m[3]), "Linf": float(m[4]), "H1": float(m[5]),
            "change": float(m[6]) if m[6] else None}


def rate(rows, key):  # least-squares slope of log(error) against log(vertices)
    x = [math.log(r["vertices"]) for r in rows]
    y = [math.log(r[key]) for r in rows]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    return sum((p - mx) * (q - my) for p, q in zip(x, y)) / sum((p - mx) ** 2 for p in x)


# Cycle 0 solves on a uniform mesh of the square; each cycle after it adapts to the last solution.
run([a.bitemesh, "mesh", "square", "--size", "0.05", "-o", path("mesh0.mesh"), "-q"])
adapted = [solve(path("mesh0.mesh"), path("u0.sol"))]
print(f"{'cycle':>5} {'target':>7} {'vertices':>8} {'L2':>10} {'Linf':>10} {'H1':>10} {'change':>10}")
print(f"{0:>5} {'-':>7} {adapted[0]['vertices']:>8} {adapted[0]['L2']:>10.3e} {adapted[0]['Linf']:>10.3e} {adapted[0]['H1']:>10.3e}")
for c in range(1, a.cycles + 1):
    target = a.start * 2 ** (c - 1)
    prev_mesh, prev_sol = path(f"mesh{c - 1}.mesh"), path(f"u{c - 1}.sol")
    run([a.bitemesh, "mesh", prev_mesh, "--hessian", prev_sol, "--target-vertices", str(target), "-hgrad", a.hgrad,
         *(["--pregrade"] if a.pregrade else []), "--gradation-space", a.gradation_space,
         "-o", path(f"mesh{c}.mesh"), *(["-o", path(f"mesh{c}.svg")] if c == a.cycles else []), "--transfer", f"{prev_sol}={path(f'carried{c}.sol')}", "--sol-out", "none", "-q"])
    r = solve(path(f"mesh{c}.mesh"), path(f"u{c}.sol"), path(f"carried{c}.sol"))
    r["target"] = target
    adapted.append(r)
    print(f"{c:>5} {target:>7} {r['vertices']:>8} {r['L2']:>10.3e} {r['Linf']:>10.3e} {r['H1']:>10.3e} {r['change']:>10.3e}")

# Uniform isotropic meshes with the same counts.
uniform = []
for c in range(1, a.cycles + 1):
    target = a.start * 2 ** (c - 1)
    run([a.bitemesh, "mesh", "square", "--size", "0.05", "--target-vertices", str(target), "-o", path(f"uniform{c}.mesh"), "-q"])
    uniform.append(solve(path(f"uniform{c}.mesh"), path(f"uniform{c}.sol")))
print("uniform: " + ", ".join(f"{r['vertices']} vertices L2 {r['L2']:.3e} Linf {r['Linf']:.3e} H1 {r['H1']:.3e}" for r in uniform))

# The rates over the adapted cycles after the first (the first adapts to a solution that does not
# resolve the layer yet).
fit = adapted[2:] if len(adapted) > 3 else adapted[1:]
rates = {k: rate(fit, k) for k in ("L2", "Linf", "H1")}
urates = {k: rate(uniform, k) for k in ("L2", "Linf", "H1")}
print("rates (error ~ N^r): adapted " + ", ".join(f"{k} {v:.2f}" for k, v in rates.items()) +
      "; uniform " + ", ".join(f"{k} {v:.2f}" for k, v in urates.items()))
if a.check:
    fails = []
    if rates["L2"] > -0.85:
        fails.append(f"adapted L2 rate {rates['L2']:.2f} > -0.85")
    for ra, ru in zip(adapted[1:], uniform):
        if ra["L2"] >= ru["L2"]:
            fails.append(f"at {ra['vertices']} vertices the adapted L2 error {ra['L2']:.3e} is not below uniform's {ru['L2']:.3e}")
    if fails:
        sys.exit("\n".join(fails))
    print("the rates hold")
