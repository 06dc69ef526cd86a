#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""`bitemesh mesh ... --transfer IN=OUT` (issue 26): every solution of IN carried to the new mesh's
vertices by P1 interpolation, written as text and binary, judged here by brute force: exact on
linear fields inside the old mesh, and the value at the nearest point of the old mesh outside it
(a new mesh that sticks out of the old one).
usage: transfer.py BITEMESH WORKDIR"""
import os
import struct
import subprocess
import sys

import numpy as np

bitemesh, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
path = lambda name: os.path.join(work, name)


def run(*args, code=0):
    p = subprocess.run([bitemesh, *args], capture_output=True, text=True)
    if p.returncode != code:
        sys.exit(f"bitemesh {' '.join(args)}: exit {p.returncode}, wanted {code}\n{p.stdout}\n{p.stderr}")
    return p.stdout + p.stderr


def read_medit(name):
    tok = open(name).read().split()
    i = tok.index("Vertices")
    n = int(tok[i + 1])
    v = np.array(tok[i + 2:i + 2 + 3 * n], float).reshape(n, 3)[:, :2]
    i = tok.index("Triangles")
    m = int(tok[i + 1])
    t = np.array(tok[i + 2:i + 2 + 4 * m], int).reshape(m, 4)[:, :3] - 1
    return v, t


def fields(p):  # types 1, 2, 3: six linear components
    x, y = p[:, 0], p[:, 1]
    return np.c_[2 * x - 3 * y + 1, x + y, 5 * y - 0.5, 0.25 * x, -x + 0.1 * y, 3 + y]


# The old mesh: the annulus at a coarse size, shrunk by 3 %, so that the new mesh of the annulus
# sticks out of it round the outer circle (as a new boundary on a curve sticks out of an old
# polygon, by more).
run("mesh", "annulus", "--size", "0.12", "-o", path("coarse.mesh"), "-q")
lines = open(path("coarse.mesh")).read().split("\n")
k = lines.index("Vertices")
for j in range(k + 2, k + 2 + int(lines[k + 1])):
    x, y, ref = lines[j].split()
    lines[j] = f"{0.97 * float(x)!r} {0.97 * float(y)!r} {ref}"
open(path("old.mesh"), "w").write("\n".join(lines))
old_v, old_t = read_medit(path("old.mesh"))
with open(path("u.sol"), "w") as f:
    f.write(f"MeshVersionFormatted 2\nDimension 2\n\nSolAtVertices\n{len(old_v)}\n3 1 2 3\n")
    for row in fields(old_v):
        f.write(" ".join(repr(float(x)) for x in row) + "\n")

# The new mesh: the built-in annulus, its metric a size given at the old vertices.
with open(path("h.sol"), "w") as f:
    f.write(f"MeshVersionFormatted 2\nDimension 2\n\nSolAtVertices\n{len(old_v)}\n1 1\n" + "0.04\n" * len(old_v))
out = run("mesh", "annulus", "--background", path("old.mesh"), "--sol", path("h.sol"), "-o", path("new.mesh"),
          "--transfer", f"{path('u.sol')}={path('a.sol')}", "--transfer", f"{path('u.sol')}={path('b.solb')}")
assert "a.sol (" in out and "b.solb (" in out, out
new_v, _ = read_medit(path("new.mesh"))

tok = open(path("a.sol")).read().split()
i = tok.index("SolAtVertices")
assert int(tok[i + 1]) == len(new_v) and tok[i + 2:i + 6] == ["3", "1", "2", "3"], tok[i:i + 6]
got = np.array(tok[i + 6:i + 6 + 6 * len(new_v)], float).reshape(len(new_v), 6)

# Brute force: each new vertex inside some old triangle (barycentric weights >= -1e-12), or else
# the nearest point on the old triangles' edges.
A, B, C = old_v[old_t[:, 0]], old_v[old_t[:, 1]], old_v[old_t[:, 2]]
cross = lambda u, w: u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]
inside = outside = 0
for k, p in enumerate(new_v):
    area = cross(B - A, C - A)
    w0, w1 = cross(B - p, C - p) / area, cross(C - p, A - p) / area
    if (np.minimum(np.minimum(w0, w1), 1 - w0 - w1) >= -1e-12).any():
        want, tol = fields(p[None])[0], 1e-12
        inside += 1
    else:
        best, q = np.inf, None
        for a, b in ((A, B), (B, C), (C, A)):
            d = b - a
            s = np.clip(((p - a) * d).sum(1) / (d * d).sum(1), 0, 1)
            proj = a + s[:, None] * d
            dist = ((proj - p) ** 2).sum(1)
            j = int(dist.argmin())
            if dist[j] < best:
                best, q = dist[j], proj[j]
        want, tol = fields(q[None])[0], 1e-9
        outside += 1
    err = np.abs(got[k] - want).max()
    assert err <= tol * (1 + np.abs(want).max()), f"vertex {k + 1} at {p}: {got[k]} against {want}"
assert outside > 0, "no new vertex outside the old polygons: the nearest-point rule went untested"

# The binary copy: libMeshb version 2, little-endian, the same bits as the text's shortest digits.
b = open(path("b.solb"), "rb").read()
code, version, kw, _, dim, kw2, _, n, ntypes = struct.unpack_from("<9i", b, 0)
assert (code, version, kw, dim, kw2, n, ntypes) == (1, 2, 3, 2, 62, len(new_v), 3), (code, version, kw, dim, kw2, n, ntypes)
assert struct.unpack_from("<3i", b, 36) == (1, 2, 3)
binary = np.frombuffer(b, "<f8", 6 * n, 48).reshape(n, 6)
assert (binary == got).all(), np.abs(binary - got).max()

# Bad requests: a clear message, exit 2, and no file written.
for args, message in [
    (["--transfer", path("u.sol")], "give IN=OUT"),
    (["--transfer", f"{path('u.sol')}={path('u.sol')}"], "u.sol"),
    (["--transfer", f"{path('u.sol')}={path('x.vtu')}"], "is not a .sol or .solb"),
    (["--transfer", f"{path('a.sol')}={path('x.sol')}"], f"a.sol:5: has {len(new_v)} values but the mesh has {len(old_v)} vertices"),
]:
    text = run("mesh", path("old.mesh"), "--size", "0.04", "-o", path("y.mesh"), *args, code=2)
    assert message in text, (args, text)
    assert not os.path.exists(path("x.sol")) and not os.path.exists(path("y.mesh")), args
text = run("mesh", "square", "--size", "0.1", "--transfer", f"{path('u.sol')}={path('x.sol')}", code=2)
assert "needs the mesh the solutions live on" in text, text
print(f"transfer: {len(new_v)} new vertices, {inside} inside the old mesh (exact), {outside} outside (nearest point)")
