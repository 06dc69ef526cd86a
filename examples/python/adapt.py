#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""An adaptation loop in pure NumPy: mesh, sample an analytic function at the vertices, remesh
for the metric of its recovered Hessian at a fixed vertex count, and again, for 4 cycles; the P1
interpolation error of each mesh, measured by sampling every triangle, against a uniform mesh of
the same count.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/adapt.py [--vertices 2000] [--cycles 4] [--check]

The function is a curved shock, u = tanh(30 (r - 0.6)) with r the distance to (-0.1, -0.2) on the
unit square. Each cycle also carries the previous mesh's u over to the new one with
bitemesh.transfer, as a solver's solution would be, and prints how far that is from u itself.
--check exits 1 unless the last cycle's L2 and L-infinity errors are below the uniform mesh's."""
import argparse
import sys

import numpy as np

import bitemesh

ap = argparse.ArgumentParser()
ap.add_argument("--vertices", type=float, default=2000)
ap.add_argument("--cycles", type=int, default=4)
ap.add_argument("--check", action="store_true")
a = ap.parse_args()


def u(x, y):
    return np.tanh(30 * (np.hypot(x + 0.1, y + 0.2) - 0.6))


# Points in a triangle (barycentric, a degree-4 rule's nodes and a few more) for the error.
_B = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0], [0, 0.5, 0.5], [0.5, 0, 0.5],
               [2 / 3, 1 / 6, 1 / 6], [1 / 6, 2 / 3, 1 / 6], [1 / 6, 1 / 6, 2 / 3],
               [0.1, 0.45, 0.45], [0.45, 0.1, 0.45], [0.45, 0.45, 0.1]])


def interpolation_error(mesh):
    """L-infinity and L2 norms of u - Pi_h u, sampled at 13 points of every triangle."""
    p, t = mesh.points, mesh.triangles
    corners = p[t]                                  # (T, 3, 2)
    values = u(corners[..., 0], corners[..., 1])    # (T, 3)
    x = np.einsum("sk,tkd->tsd", _B, corners)       # (T, S, 2)
    err = u(x[..., 0], x[..., 1]) - np.einsum("sk,tk->ts", _B, values)
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    return np.abs(err).max(), np.sqrt((area * (err ** 2).mean(axis=1)).sum())


uniform = bitemesh.mesh("square", size="1", target_vertices=a.vertices)
u_inf, u_l2 = interpolation_error(uniform)
print("uniform   %6d vertices  L-inf %.3e  L2 %.3e" % (len(uniform.points), u_inf, u_l2))

mesh = bitemesh.mesh("square", size="0.05")
for cycle in range(1, a.cycles + 1):
    values = u(mesh.points[:, 0], mesh.points[:, 1])
    new = bitemesh.mesh("square", hessian=values, background=mesh, target_vertices=a.vertices)
    carried = bitemesh.transfer(mesh, values, new)   # what a solver's solution would go through
    exact = u(new.points[:, 0], new.points[:, 1])
    mesh = new
    e_inf, e_l2 = interpolation_error(mesh)
    q = mesh.report["quality"]
    print("cycle %d   %6d vertices  L-inf %.3e  L2 %.3e  (%.1fx and %.1fx below uniform)  "
          "transfer off by %.2e; %.1f %% of edges in range, Q mean %.3f"
          % (cycle, len(mesh.points), e_inf, e_l2, u_inf / e_inf, u_l2 / e_l2, np.abs(carried - exact).max(),
             100 * q["edges_in_range"], q["q_mean"]))

if a.check and not (e_l2 < u_l2 and e_inf < u_inf):
    sys.exit("the adapted mesh's error is not below the uniform mesh's")
