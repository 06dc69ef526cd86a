#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The conformity suite of issue 22: bitemesh judged against the metric the user gave.

Each case writes its own background (.mesh) and metric (.sol) as a user of mmg2d would bring them:
- "grid" backgrounds are structured grids of the unit square;
- "jitter" backgrounds are unstructured: an isotropic bitemesh mesh of the domain, made with every
  boundary vertex kept (--keep-boundary), whose interior vertices are then moved at random, so that
  nothing about it lines up with what bitemesh would make; the domain's curves are polygons of
  hundreds of vertices.
Then it runs the mmg2d form end to end, `bitemesh mesh bg.mesh -sol bg.sol -out out.mesh -hgrad -1`,
reads the mesh back and judges it with its own code against the analytic metric behind the .sol
(not the .sol, not bitemesh's report, not its control spacing):
- metric edge lengths by 2-point Gauss quadrature of sqrt(e^T M(x) e) along each edge;
- Q = 4 sqrt3 |K| sqrt(det M) / sum e^T M e with M at the barycentre (1: unit equilateral);
- the ideal triangle count: the integral of sqrt(det M) over the mesh (3 points per triangle) over
  sqrt3 / 4;
- at every corner of the domain, its angle theta in the metric; where theta < 60 degrees no
  triangle can beat Q(theta) = 2 sqrt3 sin(theta) / (2 + 4 sin^2(theta / 2)), and the triangles in
  the corner's wedge (out to where it is a unit edge wide: 1 / (2 sin(theta / 2)) + 1 in the
  corner's metric) are judged against 0.9 Q(theta) instead of 0.5.

usage: conformity.py BITEMESH WORKDIR [--table FILE.md] [--only NAME] [--mesh-args "--c-b 0.95"] [--peers]
--peers also runs FreeFem's ffbamg (Debian's freefem++, if installed) on the same background and
metric, `ffbamg -b bg.mesh -M bg.mtr -o bamg.mesh`, and judges its mesh the same way (not a
dependency: a comparison for docs/conformity.md).
Exits 1 if a case falls below its floor (the levels measured when the floor was set, so that a
regression fails); prints the table of every case either way. The targets of issue 22 are printed
beside the floors: where a case is short of them, the issue is not done.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

SQRT3 = math.sqrt(3.0)


# --- metrics -------------------------------------------------------------------------------------

def aniso(h1, h2, theta):
    """The metric with radius h1 along the direction theta and h2 across it, as (m11, m12, m22)."""
    c, s = np.cos(theta), np.sin(theta)
    l1, l2 = 1.0 / h1 ** 2, 1.0 / h2 ** 2
    return np.stack([l1 * c * c + l2 * s * s, (l1 - l2) * c * s, l1 * s * s + l2 * c * c], axis=-1)


def iso(h):
    return aniso(h, h, 0.0 * h)


def constant_iso(x, y):
    return iso(np.full_like(x, 0.02))


def rotated30(x, y):  # 1:25, rotated by 30 degrees: the square's corners are 5.3 degrees in it
    return aniso(np.full_like(x, 0.05), np.full_like(x, 0.002), np.full_like(x, math.pi / 6))


def circular_shock(x, y):  # 25:1 on the circle, the radius across it growing by 0.5 per unit length
    r, th = np.hypot(x - 0.5, y - 0.5), np.arctan2(y - 0.5, x - 0.5)
    hn = np.minimum(0.002 + 0.5 * np.abs(r - 0.3), 0.05)
    return aniso(hn, np.full_like(x, 0.05), th)  # small radius across the circle


def tanh_shock(x, y):
    d = (x - 0.4 - 0.2 * y) / math.hypot(1.0, 0.2)
    hn = np.minimum(0.003 + 0.3 * np.abs(d), 0.05)
    return aniso(hn, np.full_like(x, 0.05), np.full_like(x, math.atan2(-0.2, 1.0)))


def annulus_rotating(x, y):  # radial 0.008, tangential 0.04: turns with the angle
    return aniso(np.full_like(x, 0.008), np.full_like(x, 0.04), np.arctan2(y, x))


def sine_wave(x, y):  # 1:10 along the curve y = 0.5 + 0.2 sin(2 pi x) near it
    yc = 0.5 + 0.2 * np.sin(2 * math.pi * x)
    slope = np.arctan(0.4 * math.pi * np.cos(2 * math.pi * x))
    d = np.abs(y - yc) * np.cos(slope)
    hn = np.minimum(0.003 + 0.2 * d, 0.04)
    return aniso(np.full_like(x, 0.04), hn, slope)


def rotating_x(x, y):  # 1:10 whose direction turns by pi across the square
    return aniso(np.full_like(x, 0.04), np.full_like(x, 0.004), math.pi * x)


def disk_graded(x, y):
    return iso(0.008 + 0.04 * np.hypot(x, y))


def lshape_layer(x, y):
    # A boundary layer on the two re-entrant edges (x = 0.5, y > 0.5 and y = 0.5, x > 0.5) that
    # wraps round the re-entrant corner (0.5, 0.5): across x = 0.5 above the corner, across y = 0.5
    # right of it, and radial from the corner in the quadrant between (continuous everywhere).
    rx, ry = x - 0.5, y - 0.5
    d = np.where(ry > 0, np.abs(rx), np.where(rx > 0, np.abs(ry), np.hypot(rx, ry)))
    normal = np.where(ry > 0, 0.0, np.where(rx > 0, math.pi / 2, np.arctan2(ry, rx)))
    hn = np.minimum(0.002 + 0.25 * d, 0.05)
    ht = np.minimum(0.03 + 0.2 * d, 0.05)
    # isotropic at the corner itself, where the layer's direction is undefined
    ht = hn + (ht - hn) * np.minimum(1.0, np.hypot(rx, ry) / 0.02)
    return aniso(ht, hn, normal + math.pi / 2)  # ht along the layer, hn across it


def holes_shock(x, y):  # a curved shock through a square with two round holes
    yc = 0.5 + 0.2 * np.sin(2 * math.pi * x)
    slope = np.arctan(0.4 * math.pi * np.cos(2 * math.pi * x))
    d = np.abs(y - yc) * np.cos(slope)
    hn = np.minimum(0.003 + 0.15 * d, 0.03)
    return aniso(np.full_like(x, 0.03), hn, slope)


NACA_T = 0.12


def naca_half(x):
    x = np.clip(x, 0.0, 1.0)
    return 5 * NACA_T * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x ** 2 + 0.2843 * x ** 3 - 0.1036 * x ** 4)


def naca_polygon(n_side=150):
    up = [(0.5 * (1 + math.cos(math.pi * i / n_side)), 0.0) for i in range(n_side)]
    up = [(x, float(naca_half(x)) if i > 0 else 0.0) for i, (x, _) in enumerate(up)]
    low = [(0.5 * (1 + math.cos(math.pi * (n_side - i) / n_side)), 0.0) for i in range(n_side)]
    low = [(x, -float(naca_half(x))) for x, _ in low]
    return up + low  # (1, 0) -> upper surface -> (0, 0) -> lower surface


NACA = np.array(naca_polygon())


def distance_to_polygon(x, y, poly):
    """The distance to the closed polygon, and a direction along it: the nearest segment's where
    the nearest point is inside a segment; where it is a vertex (the cone between the normals of
    the vertex's two segments), the two segments' directions blended by the angle across the cone,
    so that the direction is continuous. (Until session 14 the first segment won the tie at a
    vertex: behind the airfoil's trailing edge the direction jumped by 16 degrees across the
    normal of the lower surface's last segment, a discontinuity of the metric that no mesh can
    follow and that no solver's metric has.)"""
    a = poly
    b = np.roll(poly, -1, axis=0)
    best = np.full(x.shape, np.inf)
    direction = np.zeros(x.shape)
    vertex = np.full(x.shape, -1)  # the polygon vertex that is the nearest point, if one is
    ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    ll = ex * ex + ey * ey
    n = len(a)
    for k in range(n):
        t = np.clip(((x - a[k, 0]) * ex[k] + (y - a[k, 1]) * ey[k]) / ll[k], 0.0, 1.0)
        dk = np.hypot(x - a[k, 0] - t * ex[k], y - a[k, 1] - t * ey[k])
        nearer = dk < best
        best = np.where(nearer, dk, best)
        direction = np.where(nearer, math.atan2(ey[k], ex[k]), direction)
        vertex = np.where(nearer, np.where(t <= 0.0, k, np.where(t >= 1.0, (k + 1) % n, -1)), vertex)
    orient = 1.0 if np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]) > 0.0 else -1.0  # counter-clockwise
    for i in np.nonzero(vertex >= 0)[0]:
        k = vertex[i]
        ux, uy = x[i] - a[k, 0], y[i] - a[k, 1]
        if ux == 0.0 and uy == 0.0:
            continue
        p, q = (k - 1) % n, k  # the segments ending and starting at vertex k
        # The normals on the side of (x, y): a vertex's cone is on its convex side.
        side = 1.0 if orient * (ex[p] * ey[q] - ey[p] * ex[q]) >= 0.0 else -1.0
        (ax, ay), (bx, by) = [(side * orient * ey[s], -side * orient * ex[s]) for s in (p, q)]
        cone = math.atan2(ax * by - ay * bx, ax * bx + ay * by)
        part = math.atan2(ax * uy - ay * ux, ax * ux + ay * uy)
        w = min(max(part / cone, 0.0), 1.0) if cone != 0.0 else 0.0
        tp, tq = math.atan2(ey[p], ex[p]), math.atan2(ey[q], ex[q])
        turn = (tq - tp + math.pi / 2) % math.pi - math.pi / 2  # as axes: the short way round
        direction[i] = tp + w * turn
    return best, direction


def naca_layer(x, y):
    # A boundary layer along the airfoil's surface, tangential to it, 0.002 across; along it, finer
    # towards the leading edge as a flow's would be (0.004 there, under the nose's radius of
    # curvature 0.016, against 0.03 aft).
    d, th = distance_to_polygon(x, y, NACA)
    hn = np.minimum(0.002 + 0.3 * d, 0.15)
    ht = np.minimum(0.004 + 0.03 * np.sqrt(np.clip(x, 0.0, 1.0)) + 0.15 * d, 0.15)
    return aniso(ht, hn, th)


# --- domains ---------------------------------------------------------------------------------------

def circle(cx, cy, r, n):
    return [(cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n)) for k in range(n)]


def square_loop():
    return [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]


def domain(loops, holes):
    """loops: [(points, marker)], holes: [(x, y)] -> the .poly text."""
    pts, segs = [], []
    for loop, marker in loops:
        base = len(pts)
        pts += [(p, marker) for p in loop]
        segs += [(base + k, base + (k + 1) % len(loop), marker) for k in range(len(loop))]
    out = [f"{len(pts)} 2 0 1"]
    out += [f"{i + 1} {p[0]:.17g} {p[1]:.17g} {m}" for i, (p, m) in enumerate(pts)]
    out += [f"{len(segs)} 1"]
    out += [f"{i + 1} {a + 1} {b + 1} {m}" for i, (a, b, m) in enumerate(segs)]
    out += [f"{len(holes)}"] + [f"{i + 1} {h[0]:.17g} {h[1]:.17g}" for i, h in enumerate(holes)]
    return "\n".join(out) + "\n"


DOMAINS = {
    "square": lambda: domain([(square_loop(), 1)], []),
    "lshape": lambda: domain([([(0, 0), (1, 0), (1, 0.5), (0.5, 0.5), (0.5, 1), (0, 1)], 1)], []),
    "annulus": lambda: domain([(circle(0, 0, 1.0, 600), 1), (circle(0, 0, 0.3, 400), 2)], [(0.0, 0.0)]),
    "disk": lambda: domain([(circle(0, 0, 1.0, 500), 1)], []),
    "holes": lambda: domain([(square_loop(), 1), (circle(0.3, 0.3, 0.1, 200), 2), (circle(0.7, 0.7, 0.12, 240), 3)],
                            [(0.3, 0.3), (0.7, 0.7)]),
    "naca": lambda: domain([([(-2, -2), (3, -2), (3, 2), (-2, 2)], 1), (naca_polygon(), 2)], [(0.5, 0.0)]),
}


# --- backgrounds -----------------------------------------------------------------------------------

def read_medit(path):
    tok = open(path).read().split()
    low = [t.lower() for t in tok]
    out = {}
    dim = int(tok[low.index("dimension") + 1])
    for key, width in (("vertices", dim + 1), ("triangles", 4), ("edges", 3)):
        if key in low:
            i = low.index(key)
            n = int(tok[i + 1])
            out[key] = np.array(tok[i + 2:i + 2 + n * width], dtype=float).reshape(n, width)
    out["vertices"] = out["vertices"][:, :2]
    out["triangles"] = out["triangles"][:, :3].astype(np.int64) - 1
    out["edges"] = out["edges"].astype(np.int64) if "edges" in out else np.zeros((0, 3), np.int64)
    out["edges"][:, :2] -= 1
    return out


def write_medit(path, v, t, e):
    with open(path, "w") as f:
        f.write(f"MeshVersionFormatted 2\nDimension 2\nVertices\n{len(v)}\n")
        f.writelines(f"{x:.17g} {y:.17g} 0\n" for x, y in v)
        f.write(f"Edges\n{len(e)}\n")
        f.writelines(f"{a + 1} {b + 1} {r}\n" for a, b, r in e)
        f.write(f"Triangles\n{len(t)}\n")
        f.writelines(f"{a + 1} {b + 1} {c + 1} 1\n" for a, b, c in t)
        f.write("End\n")


def signed_areas(v, t):
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])


def grid_background(n):
    xs = np.linspace(0.0, 1.0, n + 1)
    X, Y = np.meshgrid(xs, xs)
    v = np.stack([X.ravel(), Y.ravel()], axis=1)
    idx = lambda i, j: j * (n + 1) + i
    t = []
    for j in range(n):
        for i in range(n):
            t += [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)), (idx(i, j), idx(i + 1, j + 1), idx(i, j + 1))]
    e = [(idx(i, 0), idx(i + 1, 0), 1) for i in range(n)] + [(idx(n, j), idx(n, j + 1), 2) for j in range(n)]
    e += [(idx(i + 1, n), idx(i, n), 3) for i in range(n)] + [(idx(0, j + 1), idx(0, j), 4) for j in range(n)]
    return v, np.array(t), e


def jittered_background(bitemesh, work, poly_text, size, seed):
    """An isotropic bitemesh mesh of the domain with every boundary vertex kept, its interior vertices
    then moved at random by up to 0.3 of the local size (a move that would flip a triangle is undone)."""
    poly = os.path.join(work, "domain.poly")
    open(poly, "w").write(poly_text)
    raw = os.path.join(work, "bg0.mesh")
    # The biting radii pinned, so that a change of bitemesh's defaults does not change the inputs.
    run([bitemesh, "mesh", poly, "--size", size, "--keep-boundary", "-hgrad", "off", "--c-b", "0.9", "--c-uniform", "0.9", "--collapse", "0",
         "-q", "-o", raw])
    m = read_medit(raw)
    v, t, e = m["vertices"], m["triangles"], m["edges"]
    boundary = np.zeros(len(v), bool)
    boundary[e[:, 0]] = boundary[e[:, 1]] = True
    # the local size: the mean length of the edges at each vertex
    a, b = np.concatenate([t[:, 0], t[:, 1], t[:, 2]]), np.concatenate([t[:, 1], t[:, 2], t[:, 0]])
    length = np.linalg.norm(v[a] - v[b], axis=1)
    h = np.bincount(a, length, len(v)) / np.maximum(np.bincount(a, None, len(v)), 1)
    rng = np.random.default_rng(seed)
    move = rng.uniform(-0.3, 0.3, (len(v), 2)) * h[:, None]
    move[boundary] = 0.0
    moved = v + move
    for _ in range(20):  # undo the moves of the vertices of flipped triangles until none is left
        bad = signed_areas(moved, t) <= 1e-3 * signed_areas(v, t)
        if not bad.any():
            break
        undo = np.unique(t[bad].ravel())
        moved[undo] = v[undo]
    assert (signed_areas(moved, t) > 0).all()
    return moved, t, [tuple(x) for x in e]


# --- the judge -------------------------------------------------------------------------------------

def metric_length2(M, d):
    return M[:, 0] * d[:, 0] ** 2 + 2 * M[:, 1] * d[:, 0] * d[:, 1] + M[:, 2] * d[:, 1] ** 2


def judge(mesh, f, corners):
    v, t = mesh["vertices"], mesh["triangles"]
    e = np.unique(np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1), axis=0)
    a, d = v[e[:, 0]], v[e[:, 1]] - v[e[:, 0]]
    length = np.zeros(len(e))
    for s in (0.5 - 0.5 / SQRT3, 0.5 + 0.5 / SQRT3):
        q = a + s * d
        length += 0.5 * np.sqrt(metric_length2(f(q[:, 0], q[:, 1]), d))
    A, B, C = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    area = signed_areas(v, t)
    g = (A + B + C) / 3
    M = f(g[:, 0], g[:, 1])
    det = np.sqrt(np.maximum(M[:, 0] * M[:, 2] - M[:, 1] ** 2, 0.0))
    Q = 4 * SQRT3 * area * det / (metric_length2(M, B - A) + metric_length2(M, C - B) + metric_length2(M, A - C))
    ideal = 0.0
    for w in ((2 / 3, 1 / 6, 1 / 6), (1 / 6, 2 / 3, 1 / 6), (1 / 6, 1 / 6, 2 / 3)):
        p = w[0] * A + w[1] * B + w[2] * C
        Mp = f(p[:, 0], p[:, 1])
        ideal += np.sum(np.abs(area) * np.sqrt(np.maximum(Mp[:, 0] * Mp[:, 2] - Mp[:, 1] ** 2, 0.0))) / 3
    ideal /= SQRT3 / 4
    # The corners sharp in the metric, and the bound there.
    at_sharp = np.zeros(len(t), bool)
    bound = 1.0
    sharp = []
    for (px, py), (ux, uy), (wx, wy) in corners:
        Mc = f(np.array([px]), np.array([py]))[0]
        uMw = Mc[0] * ux * wx + Mc[1] * (ux * wy + uy * wx) + Mc[2] * uy * wy
        uMu = Mc[0] * ux * ux + 2 * Mc[1] * ux * uy + Mc[2] * uy * uy
        wMw = Mc[0] * wx * wx + 2 * Mc[1] * wx * wy + Mc[2] * wy * wy
        theta = math.acos(max(-1.0, min(1.0, uMw / math.sqrt(uMu * wMw))))
        if theta < math.pi / 3:
            qb = 2 * SQRT3 * math.sin(theta) / (2 + 4 * math.sin(theta / 2) ** 2)
            bound = min(bound, qb)
            sharp.append(round(math.degrees(theta), 1))
            # The corner's wedge is narrower than a unit edge out to 1 / (2 sin(theta / 2)) from it in
            # its metric: the triangles there are judged against the bound.
            reach = 1.0 / (2.0 * math.sin(theta / 2.0)) + 1.0
            dg = g - np.array([px, py])
            at_sharp |= Mc[0] * dg[:, 0] ** 2 + 2 * Mc[1] * dg[:, 0] * dg[:, 1] + Mc[2] * dg[:, 1] ** 2 < reach ** 2
    away = Q[~at_sharp]
    return {
        "triangles": int(len(t)),
        "ideal": float(ideal),
        "count_ratio": float(len(t) / ideal),
        "in_range": float(np.mean((length >= 1 / math.sqrt(2)) & (length <= math.sqrt(2)))),
        "length_mean": float(length.mean()),
        "q_mean": float(Q.mean()),
        "q_min": float(away.min()) if len(away) else 1.0,
        "q_min_sharp": float(Q[at_sharp].min()) if at_sharp.any() else None,
        "sharp_bound": bound if sharp else None,
        "sharp_corners_deg": sharp,
        "below_half": float(np.mean(Q < 0.5)),
    }


def corners_of(poly_text, min_turn_deg=30.0):
    """The domain's corners (a turn of more than min_turn_deg) with the unit directions of their two
    boundary edges, read from the .poly text."""
    lines = [l.split() for l in poly_text.strip().split("\n")]
    nv = int(lines[0][0])
    pts = np.array([[float(l[1]), float(l[2])] for l in lines[1:1 + nv]])
    ns = int(lines[1 + nv][0])
    segs = [(int(l[1]) - 1, int(l[2]) - 1) for l in lines[2 + nv:2 + nv + ns]]
    nxt = {a: b for a, b in segs}
    prv = {b: a for a, b in segs}
    out = []
    for p in range(nv):
        u, w = pts[nxt[p]] - pts[p], pts[prv[p]] - pts[p]
        turn = math.pi - math.acos(np.dot(u, w) / np.linalg.norm(u) / np.linalg.norm(w))
        if math.degrees(turn) > min_turn_deg:
            out.append((tuple(pts[p]), tuple(u / np.linalg.norm(u)), tuple(w / np.linalg.norm(w))))
    return out


# --- the cases -------------------------------------------------------------------------------------

# name, domain, background (grid n, or jittered isotropic size expression), metric, floors:
# (in range, mean Q, min Q away from sharp corners, count ratio low, high, min Q at sharp corners).
# The floors sit just below what session 16 measured (docs/conformity.md) with c_b 0.93,
# c_uniform 0.98, short-edge collapse below 0.8, the rounds' gap points 0.6 apart and smoothing in
# the barycentre's metric, so that a regression fails; they are not the targets of issue 22 (TARGETS). The min Q of the L-shape (at
# its re-entrant corner, where the 10729-vertex background under-resolves the layer: 0.59 against
# the .sol) moves by 0.1 to 0.2 from one smoothing variant to the next (docs/conformity.md).
CASES = [
    ("square-iso-jitter", "square", "0.012", constant_iso, (0.996, 0.98, 0.73, 1.00, 1.05)),
    ("square-rotated30-grid", "square", 200, rotated30, (0.994, 0.98, 0.78, 1.00, 1.05, 0.143)),
    ("square-circular-shock-grid", "square", 200, circular_shock, (0.985, 0.95, 0.5, 0.96, 1.05)),
    ("square-tanh-shock-grid", "square", 200, tanh_shock, (0.995, 0.96, 0.76, 0.98, 1.06)),
    ("square-sine-jitter", "square", "0.01", sine_wave, (0.994, 0.965, 0.55, 0.95, 1.02)),
    ("square-rotating-jitter", "square", "0.01", rotating_x, (0.993, 0.95, 0.6, 0.95, 1.03)),
    ("annulus-rotating-jitter", "annulus", "0.012", annulus_rotating, (0.995, 0.97, 0.66, 0.98, 1.07)),
    ("disk-graded-jitter", "disk", "0.006 + 0.03*sqrt(x^2+y^2)", disk_graded, (0.995, 0.97, 0.75, 0.94, 1.03)),
    ("holes-shock-jitter", "holes", "0.008", holes_shock, (0.996, 0.965, 0.62, 0.95, 1.03)),
    ("lshape-layer-jitter", "lshape", "0.003 + 0.1*min(abs(x-0.5), abs(y-0.5))", lshape_layer,
     (0.995, 0.965, 0.40, 0.98, 1.06)),
    ("naca-layer-jitter", "naca", "0.003 + 0.08*sqrt((x-0.5)^2+y^2)", naca_layer, (0.995, 0.97, 0.5, 0.97, 1.05)),
]
TARGETS = (0.995, 0.97, 0.5, 0.95, 1.05)  # issue 22, "Done when"


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stdout}\n{p.stderr}")
    return p.stdout


def write_sol(path, v, f):
    M = f(v[:, 0], v[:, 1])
    with open(path, "w") as out:
        out.write(f"MeshVersionFormatted 2\nDimension 2\nSolAtVertices\n{len(v)}\n1 3\n")
        out.writelines(f"{a:.17g} {b:.17g} {c:.17g}\n" for a, b, c in M)
        out.write("End\n")


def run_case(bitemesh, work, case, extra=(), hgrad="-1"):
    name, dom, bg, f, floors = case
    d = os.path.join(work, name)
    os.makedirs(d, exist_ok=True)
    poly = DOMAINS[dom]()
    if isinstance(bg, int):
        v, t, e = grid_background(bg)
    else:
        v, t, e = jittered_background(bitemesh, d, poly, bg, seed=len(name))
    bg_mesh, bg_sol, out, report = (os.path.join(d, n) for n in ("bg.mesh", "bg.sol", "out.mesh", "out.json"))
    write_medit(bg_mesh, v, t, e)
    write_sol(bg_sol, v, f)
    t0 = time.monotonic()
    run([bitemesh, "mesh", bg_mesh, "-sol", bg_sol, "-out", out, "-hgrad", hgrad, "--threads", "1", "--report", report,
         "-q", *extra])
    seconds = time.monotonic() - t0
    r = judge(read_medit(out), f, corners_of(poly))
    r.update(name=name, background=f"{len(v)} vertices ({'grid' if isinstance(bg, int) else 'jittered'})",
             seconds=seconds, reported=json.load(open(report))["quality"])
    fails = []
    lo_in, lo_q, lo_min, lo_c, hi_c = floors[:5]
    if r["in_range"] < lo_in: fails.append(f"in range {r['in_range']:.4f} < {lo_in}")
    if r["q_mean"] < lo_q: fails.append(f"mean Q {r['q_mean']:.3f} < {lo_q}")
    if r["q_min"] < lo_min: fails.append(f"min Q {r['q_min']:.3f} < {lo_min}")
    if not lo_c <= r["count_ratio"] <= hi_c: fails.append(f"count ratio {r['count_ratio']:.3f} not in [{lo_c}, {hi_c}]")
    if len(floors) > 5 and (r["q_min_sharp"] is None or r["q_min_sharp"] < floors[5]):
        fails.append(f"min Q at the sharp corners {r['q_min_sharp']} < {floors[5]}")
    # bitemesh's own headline must be this judge's, up to the .sol's interpolation on the background
    # (on the 200 x 200 grid, whose cells are 2.5 times the circular shock's width: 97.41 % reported,
    # 95.27 % judged)
    if abs(r["reported"]["edges_in_range"] - r["in_range"]) > 0.03:
        fails.append(f"reported {r['reported']['edges_in_range']:.4f} in range, judged {r['in_range']:.4f}")
    t_in, t_q, t_min, t_lo, t_hi = TARGETS
    met = (r["in_range"] >= t_in and r["q_mean"] >= t_q and r["q_min"] >= t_min and t_lo <= r["count_ratio"] <= t_hi
           and (r["q_min_sharp"] is None or r["q_min_sharp"] >= 0.9 * r["sharp_bound"]))
    return r, fails, met


def run_peer(work, case):
    """ffbamg on the case's files (written by run_case), judged like bitemesh's mesh."""
    name, dom, bg, f, floors = case
    d = os.path.join(work, name)
    toks = open(os.path.join(d, "bg.sol")).read().split()
    i = toks.index("SolAtVertices")
    n = int(toks[i + 1])
    vals = toks[i + 4:i + 4 + 3 * n]
    with open(os.path.join(d, "bg.mtr"), "w") as out:  # BAMG's metric file: m11 m12 m22 per vertex
        out.write(f"{n} 3\n")
        out.writelines(f"{vals[3 * k]} {vals[3 * k + 1]} {vals[3 * k + 2]}\n" for k in range(n))
    t0 = time.monotonic()
    run(["ffbamg", "-b", os.path.join(d, "bg.mesh"), "-M", os.path.join(d, "bg.mtr"), "-o", os.path.join(d, "bamg.mesh"),
         "-nbv", "10000000"])
    seconds = time.monotonic() - t0
    r = judge(read_medit(os.path.join(d, "bamg.mesh")), f, corners_of(DOMAINS[dom]()))
    r.update(name=name + " (ffbamg)", background="", seconds=seconds)
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bitemesh")
    ap.add_argument("work")
    ap.add_argument("--table", help="also write the markdown table here")
    ap.add_argument("--only", help="run this case alone")
    ap.add_argument("--mesh-args", default="", help="more options for bitemesh mesh (to compare settings)")
    ap.add_argument("--peers", action="store_true", help="also judge ffbamg's mesh of each case")
    ap.add_argument("--hgrad", default="-1", help="the gradation (-1: off, as the floors were set)")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    rows, failed = [], []
    header = ("| case | background | triangles | / ideal | in [1/sqrt2, sqrt2] | mean length | mean Q | min Q "
              "| Q < 0.5 | sharp corners (deg): min Q / bound | targets met |\n|---|---|---|---|---|---|---|---|---|---|---|")
    print(header)
    for case in CASES:
        if args.only and case[0] != args.only:
            continue
        r, fails, met = run_case(args.bitemesh, args.work, case, args.mesh_args.split(), args.hgrad)
        results = [(r, "yes" if met else "no")]
        if args.peers:
            results.append((run_peer(args.work, case), "(peer)"))
        for r, verdict in results:
            sharp = "-" if r["q_min_sharp"] is None else \
                f"{', '.join(map(str, r['sharp_corners_deg']))}: {r['q_min_sharp']:.3f} / {r['sharp_bound']:.3f}"
            row = (f"| {r['name']} | {r['background']} | {r['triangles']} | {r['count_ratio']:.3f} | "
                   f"{100 * r['in_range']:.2f} % | {r['length_mean']:.3f} | {r['q_mean']:.3f} | {r['q_min']:.3f} | "
                   f"{100 * r['below_half']:.2f} % | {sharp} | {verdict} |")
            print(row, flush=True)
            rows.append(row)
        for msg in fails:
            failed.append(f"{r['name']}: {msg}")
    if args.table:
        open(args.table, "w").write(header + "\n" + "\n".join(rows) + "\n")
    for msg in failed:
        print("BELOW THE FLOOR:", msg)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
