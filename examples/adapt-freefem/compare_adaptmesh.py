#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Issue 26's goal, measured: at the vertex count FreeFem's adaptmesh reaches (6 passes from
square(40, 40) at a given error), the P1 interpolation errors of bitemesh's Hessian mesh of the
same function (from its values on a 200 x 200 grid, --target-vertices at that count), for the
three functions of functions.idp, and three bitemesh settings. Prints a markdown table. Not a
test: a measurement (docs/adaptation.md).
usage: compare_adaptmesh.py BITEMESH WORKDIR [ERR ...]   (default errors 0.01 0.003)"""
import os
import re
import subprocess
import sys

bitemesh, work = os.path.abspath(sys.argv[1]), sys.argv[2]
errors = sys.argv[3:] or ["0.01", "0.003"]
here = os.path.dirname(os.path.abspath(__file__))
os.makedirs(work, exist_ok=True)
env = dict(os.environ, FF_LOADPATH=os.environ.get("FF_LOADPATH", "/usr/lib/freefem++"))


def freefem(script, *args):
    p = subprocess.run(["FreeFem++", "-nw", "-v", "0", os.path.join(here, script), *args], capture_output=True, text=True,
                       env=env, cwd=work)
    if p.returncode != 0:
        sys.exit(f"FreeFem++ {script} {' '.join(args)}: exit {p.returncode}\n{p.stdout}{p.stderr}")
    m = re.search(r"nv (\d+) L2 (\S+) Linf (\S+)", p.stdout)
    return (int(m[1]), float(m[2]), float(m[3])) if m else None


names = ["thin layer tanh(25 (x - 0.4 - 0.2 y))", "curved shock tanh(30 (r - 0.3))", "smooth sin(2 pi x) sin(2 pi y)"]
settings = [("1.3", "2"), ("1.3", "inf"), ("-1", "inf")]
print("| function | adaptmesh err | adaptmesh: vertices, L2, L-inf | " +
      " | ".join(f"bitemesh -hgrad {g} --lp {lp}: vertices, L2, L-inf" for g, lp in settings) + " |")
print("|---|---|---|" + "---|" * len(settings))
for w, name in enumerate(names):
    freefem("interpolation_error.edp", "bg", str(w))
    for err in errors:
        freefem("adaptmesh.edp", "ff.mesh", err, str(w))
        nv, l2, li = freefem("interpolation_error.edp", "ff.mesh", str(w))
        row = [name, err, f"{nv}, {l2:.2e}, {li:.2e}"]
        for g, lp in settings:
            p = subprocess.run([bitemesh, "mesh", f"bg{w}.mesh", "--hessian", f"bg{w}.sol", "--target-vertices", str(nv),
                                "-hgrad", g, "--lp", lp, "-o", "bm.mesh", "--sol-out", "none", "-q"], capture_output=True,
                               text=True, cwd=work)
            if p.returncode != 0:
                row.append(f"exit {p.returncode}")
                continue
            nb, l2b, lib = freefem("interpolation_error.edp", "bm.mesh", str(w))
            row.append(f"{nb}, {l2b:.2e}, {lib:.2e}")
        print("| " + " | ".join(row) + " |", flush=True)
