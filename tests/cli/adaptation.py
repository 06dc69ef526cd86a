#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Metrics from solutions and a target vertex count (issue 26), end to end: `--target-vertices N`
gives N vertices within 5 % (the loop's own tolerance is 2 %) on seven cases of every metric
source, with the default gradation and with clamps; several --hessian fields, and a vector field,
are intersected (a vector field's mesh is the same file as its two components'); bad requests get
exit 2 and a message.
usage: adaptation.py BITEMESH WORKDIR"""
import json
import math
import os
import subprocess
import sys

bitemesh, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
path = lambda name: os.path.join(work, name)


def run(*args, code=0):
    p = subprocess.run([bitemesh, *args], capture_output=True, text=True)
    if p.returncode != code:
        sys.exit(f"bitemesh {' '.join(args)}: exit {p.returncode}, wanted {code}\n{p.stdout}\n{p.stderr}")
    return p.stdout + p.stderr


def vertex_count(mesh):
    tok = open(mesh).read().split()
    return int(tok[tok.index("Vertices") + 1])


# A 81 x 81 grid on the unit square, and fields at its vertices: two layers across each other.
n = 80
pts = [(i / n, j / n) for j in range(n + 1) for i in range(n + 1)]
with open(path("bg.mesh"), "w") as f:
    f.write(f"MeshVersionFormatted 2\nDimension 2\nVertices\n{len(pts)}\n")
    f.writelines(f"{x!r} {y!r} 0\n" for x, y in pts)
    f.write(f"Triangles\n{2 * n * n}\n")
    for j in range(n):
        for i in range(n):
            a, b, c, d = j * (n + 1) + i + 1, j * (n + 1) + i + 2, (j + 1) * (n + 1) + i + 2, (j + 1) * (n + 1) + i + 1
            f.write(f"{a} {b} {c} 0\n{a} {c} {d} 0\n")
u = [math.tanh(12 * (x - 0.4 - 0.2 * y)) for x, y in pts]
v = [math.tanh(10 * (y - 0.6)) + 0.3 * x * x for x, y in pts]


def write_sol(name, types, rows):
    with open(path(name), "w") as f:
        f.write(f"MeshVersionFormatted 2\nDimension 2\nSolAtVertices\n{len(rows)}\n{len(types)} {' '.join(map(str, types))}\n")
        f.writelines(" ".join(repr(x) for x in r) + "\n" for r in rows)


write_sol("u.sol", [1], [[a] for a in u])
write_sol("v.sol", [1], [[b] for b in v])
write_sol("uv.sol", [2], list(zip(u, v)))
write_sol("m.sol", [1], [[0.01 + 0.05 * abs(x - 0.5)] for x, y in pts])

cases = [
    ("square, a size", ["square", "--size", "0.02"], 3000),
    ("naca0012, the wall preset (lfs, gradation)", ["naca0012", "--metric", "wall"], 15000),
    ("lshape, a layer, hmin", ["lshape", "--h1", "0.05", "--h2", "0.002 + 0.1*abs(y-1)", "--hmin", "0.001"], 1000),
    ("Hessian of u, L2", [path("bg.mesh"), "--hessian", path("u.sol")], 2000),
    ("Hessians of u and v, L-infinity", [path("bg.mesh"), "--hessian", path("u.sol"), "--hessian", path("v.sol"), "--lp", "inf"], 4000),
    ("Hessian of (u, v), L1, hmax", [path("bg.mesh"), "--hessian", path("uv.sol"), "--lp", "1", "--hmax", "0.05"], 2500),
    ("mmg2d form, a size, no gradation", [path("bg.mesh"), "-sol", path("m.sol"), "-hgrad", "-1"], 6000),
]
for k, (name, args, target) in enumerate(cases):
    out, report = path(f"t{k}.mesh"), path(f"t{k}.json")
    text = run("mesh", *args, "--target-vertices", str(target), "-o", out, "--report", report, "--sol-out", "none")
    got = vertex_count(out)
    r = json.load(open(report))["target_vertices"]
    assert abs(got / target - 1) <= 0.05, f"{name}: {got} vertices for {target}"
    assert r["reached"] and r["vertices"] == got and r["asked"] == target, (name, r)
    assert f"target     {target} vertices: {got}" in text, (name, text)
    print(f"{name}: {target} asked, {got} ({100 * (got / target - 1):+.1f} %) after {r['meshes']} meshes, scale {r['scale']:.4g}")

# A vector field is its components: the same mesh, byte for byte, as the two scalar files.
run("mesh", path("bg.mesh"), "--hessian", path("uv.sol"), "--hessian-error", "0.02", "-o", path("vec.mesh"), "--sol-out", "none", "-q")
run("mesh", path("bg.mesh"), "--hessian", path("u.sol"), "--hessian", path("v.sol"), "--hessian-error", "0.02", "-o", path("two.mesh"),
    "--sol-out", "none", "-q")
assert open(path("vec.mesh")).read() == open(path("two.mesh")).read()
# ... and more than either alone (the intersection asks for at least what each asks for).
run("mesh", path("bg.mesh"), "--hessian", path("u.sol"), "--hessian-error", "0.02", "-o", path("one.mesh"), "--sol-out", "none", "-q")
assert vertex_count(path("two.mesh")) > vertex_count(path("one.mesh")), (vertex_count(path("two.mesh")), vertex_count(path("one.mesh")))

for args, message in [
    (["--hessian", path("u.sol"), "--lp", "2"], "--lp normalises a Hessian metric to a vertex count"),
    (["--hessian", path("u.sol"), "--target-vertices", "100", "--lp", "0.5"], "'0.5' is not an exponent"),
    (["--hessian", path("u.sol"), "--target-vertices", "100", "--hessian-error", "0.1"], "give it or --hessian-error, not both"),
    (["--target-vertices", "0", "--size", "0.1"], "give a vertex count >= 1"),
    (["--hessian", path("m.sol"), "--hessian", path("uv.sol"), "--sol-field", "2"], "solution 2 was asked for, but the file has 1"),
]:
    text = run("mesh", path("bg.mesh"), *args, "-o", path("bad.mesh"), code=2)
    assert message in text, (args, text)
    assert not os.path.exists(path("bad.mesh")), args
text = run("mesh", "square", "--target-vertices", "100", "-o", path("bad.mesh"), code=2)
assert "a target vertex count scales a metric" in text, text
