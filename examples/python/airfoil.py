#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""A NACA 0012 airfoil in a box, meshed from Python for a boundary-layer metric, and drawn with
matplotlib coloured by the element quality Q against that metric.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/airfoil.py [OUT.png] [--h0 0.0005]

The domain is given as arrays (the airfoil's surface points, the box, a hole inside the airfoil)
and the metric as a NumPy callable: across the wall the size grows from h0 with the distance d to
the airfoil, h_n = h0 + 0.15 d, along it h_t = min(0.01 + 0.3 d, 0.2), aligned with the nearest
surface segment. Prints the quality report; writes OUT.png (default airfoil.png) and OUT.msh."""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

import bitemesh  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("out", nargs="?", default="airfoil.png")
ap.add_argument("--h0", type=float, default=0.0005, help="the size across the wall, at the wall")
a = ap.parse_args()

# The airfoil: 200 points on its closed surface (cosine spacing), trailing edge closed.
n = 100
beta = np.linspace(0, np.pi, n + 1)
xc = 0.5 * (1 - np.cos(beta))
yt = 0.6 * (0.2969 * np.sqrt(xc) - 0.1260 * xc - 0.3516 * xc ** 2 + 0.2843 * xc ** 3 - 0.1036 * xc ** 4)
upper = np.stack([xc[::-1], yt[::-1]], axis=1)[:-1]            # trailing edge to nose
lower = np.stack([xc, -yt], axis=1)[:-1]                       # nose to trailing edge
foil = np.concatenate([upper, lower])
box = np.array([[-1.0, -1.0], [2.5, -1.0], [2.5, 1.0], [-1.0, 1.0]])
points = np.concatenate([box, foil])
m = len(foil)
segments = np.concatenate([[[0, 1], [1, 2], [2, 3], [3, 0]], np.stack([4 + np.arange(m), 4 + (np.arange(m) + 1) % m], axis=1)])
markers = np.array([1] * 4 + [2] * m)  # 2: the wall
a_seg, b_seg = foil, np.roll(foil, -1, axis=0)


def boundary_layer(x, y):
    """m11, m12, m22 at a batch of points: bitemesh calls this with NumPy arrays."""
    p = np.stack([x, y], axis=1)[:, None, :]                     # (k, 1, 2)
    e = (b_seg - a_seg)[None, :, :]                              # (1, m, 2)
    t = np.clip(((p - a_seg) * e).sum(-1) / (e * e).sum(-1), 0, 1)
    dist = np.linalg.norm(p - (a_seg + t[..., None] * e), axis=-1)  # (k, m)
    nearest = dist.argmin(axis=1)
    d = dist[np.arange(len(x)), nearest]
    tangent = (b_seg - a_seg)[nearest]
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    hn = a.h0 + 0.15 * d
    ht = np.minimum(0.01 + 0.3 * d, 0.2)
    hn = np.minimum(hn, ht)
    # M = R diag(1/ht^2, 1/hn^2) R^T with R = [tangent, normal].
    c, s = tangent[:, 0], tangent[:, 1]
    l1, l2 = 1 / ht ** 2, 1 / hn ** 2
    return np.stack([l1 * c * c + l2 * s * s, (l1 - l2) * c * s, l1 * s * s + l2 * c * c], axis=1)


mesh = bitemesh.mesh(points=points, segments=segments, markers=markers, holes=[[0.5, 0.0]], metric=boundary_layer)
q = mesh.report["quality"]
print("%d vertices, %d triangles (%.2f x the ideal count), %.1f %% of edges in [1/sqrt2, sqrt2], Q mean %.3f, min %.3f, "
      "%.2f %% below 0.5; %.2f s" % (len(mesh.points), len(mesh.triangles), len(mesh.triangles) / q["ideal_triangles"],
                                     100 * q["edges_in_range"], q["q_mean"], q["q_min"], 100 * q["bad_triangles"],
                                     mesh.report["timings"]["total"]))
stem = os.path.splitext(a.out)[0]
mesh.write(stem + ".msh")

fig, axes = plt.subplots(1, 2, figsize=(14, 5.2), gridspec_kw={"width_ratios": [1.6, 1]})
for ax, (x0, x1, y0, y1) in zip(axes, [(-0.3, 1.4, -0.45, 0.45), (-0.02, 0.08, -0.05, 0.05)]):
    tri = mesh.points[mesh.triangles]
    centre = tri.mean(axis=1)
    inside = (centre[:, 0] > x0 - 0.1) & (centre[:, 0] < x1 + 0.1) & (centre[:, 1] > y0 - 0.1) & (centre[:, 1] < y1 + 0.1)
    pc = PolyCollection(tri[inside], array=mesh.quality[inside], cmap="viridis", edgecolors="k", linewidths=0.1)
    pc.set_clim(0, 1)
    ax.add_collection(pc)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
axes[0].set_title("NACA 0012, boundary-layer metric: %d triangles" % len(mesh.triangles))
axes[1].set_title("the leading edge")
fig.colorbar(pc, ax=axes, label="Q against the metric", shrink=0.8)
fig.savefig(a.out, dpi=130)
print("wrote", a.out, "and", stem + ".msh")
sys.exit(0 if q["edges_in_range"] > 0.5 else 1)
