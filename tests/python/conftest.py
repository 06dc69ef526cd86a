# SPDX-License-Identifier: BSD-3-Clause
"""Shared pieces of the Python module's tests: the command line to compare with, Medit files written
and read in NumPy (independent of bitemesh's readers), and the metric judge."""
import os
import subprocess

import numpy as np
import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("BITEMESH_CLI")
    if not path:
        pytest.skip("BITEMESH_CLI (the bitemesh command line) is not set")
    return path


def run_cli(cli, *args):
    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def read_medit(path):
    """(points, triangles, edges, edge refs) of a text Medit .mesh, 0-based."""
    tok = open(path).read().split()
    out, i = {}, 0
    while i < len(tok):
        k = tok[i]
        if k in ("Vertices", "Triangles", "Edges"):
            n, width = int(tok[i + 1]), {"Vertices": 3, "Triangles": 4, "Edges": 3}[k]
            a = np.array(tok[i + 2:i + 2 + n * width], dtype=float).reshape(n, width)
            out[k] = a
            i += 2 + n * width
        else:
            i += 1
    return (out["Vertices"][:, :2], out["Triangles"][:, :3].astype(np.int64) - 1,
            out["Edges"][:, :2].astype(np.int64) - 1, out["Edges"][:, 2].astype(np.int64))


def write_sol(path, values):
    """A text Medit .sol: (n,) scalars (type 1) or (n, 3) symmetric tensors (type 3), shortest repr."""
    values = np.asarray(values, dtype=float)
    kind = 1 if values.ndim == 1 else 3
    with open(path, "w") as f:
        f.write("MeshVersionFormatted 2\nDimension 2\nSolAtVertices\n%d\n1 %d\n" % (len(values), kind))
        for row in values.reshape(len(values), -1):
            f.write(" ".join(repr(float(v)) for v in row) + "\n")
        f.write("End\n")


def metric_lengths(points, edges, metric, samples=8):
    """Metric length of each edge, integrated with Gauss-Legendre on `samples` points of the callable."""
    g, w = np.polynomial.legendre.leggauss(samples)
    a, b = points[edges[:, 0]], points[edges[:, 1]]
    e = b - a
    total = np.zeros(len(edges))
    for t, wt in zip(0.5 * (g + 1), 0.5 * w):
        x = a + t * e
        m = np.asarray(metric(x[:, 0], x[:, 1]), dtype=float)
        total += wt * np.sqrt(m[:, 0] * e[:, 0] ** 2 + 2 * m[:, 1] * e[:, 0] * e[:, 1] + m[:, 2] * e[:, 1] ** 2)
    return total


def unique_edges(triangles):
    e = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0)


def triangle_q(points, triangles, m):
    """MMG's Q of each triangle in the per-triangle metrics m (t, 3): 4 sqrt3 |K|_M / sum l_M^2."""
    a, b, c = (points[triangles[:, k]] for k in range(3))
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    det = m[:, 0] * m[:, 2] - m[:, 1] ** 2

    def l2(e):
        return m[:, 0] * e[:, 0] ** 2 + 2 * m[:, 1] * e[:, 0] * e[:, 1] + m[:, 2] * e[:, 1] ** 2
    return 4 * np.sqrt(3) * np.sqrt(det) * area / (l2(b - a) + l2(c - b) + l2(a - c))
