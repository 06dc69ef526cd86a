#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Every mesh format bitemesh writes, read back by a reader that is not bitemesh's (issue 23).

Meshes the built-in L-shape (area 3) once into .mesh, .meshb, .msh, .vtu and .node/.ele, then reads
them: .meshb, .msh and .vtu with Debian's meshio, .mesh and .node/.ele with the small parsers below
(written from the formats' documentation, not from bitemesh's writers). The other way, a .meshb that
meshio writes is read by `bitemesh quality` with the same counts. Each must give the same vertices (the
writers print shortest round-trip doubles, so exactly) and the same triangles, counter-clockwise,
covering the area 3, and the .mesh and .msh the boundary edges with their references.

The .msh is written again as binary MSH 4.1 (--msh-binary) and read the same ways. Where Gmsh is
given (tools/bootstrap installs Debian's), Gmsh reads the .mesh and both .msh too and
saves them again (`gmsh -0 IN -o OUT.msh -format msh22`): the same vertices and triangles must come
out. Debian's Gmsh 4.8 reads neither .meshb nor .vtu; meshio covers those.

usage: read_back.py BITEMESH WORKDIR [GMSH]
"""
import os
import re
import subprocess
import sys

import meshio
import numpy as np


def read_medit(path):
    words = open(path).read().split()
    out, i = {}, 0
    while i < len(words):
        w = words[i].lower()
        if w in ("vertices", "triangles", "edges"):
            n, i = int(words[i + 1]), i + 2
            k = {"vertices": 3, "triangles": 4, "edges": 3}[w]  # Dimension 2: x y ref
            out[w] = np.array(words[i:i + n * k], float).reshape(n, k)
            i += n * k
        else:
            i += 1
    return out


def read_triangle(stem):
    node = [l.split() for l in open(stem + ".node") if l.strip() and not l.startswith("#")]
    n, base = int(node[0][0]), int(node[1][0])
    v = np.array([[float(x) for x in l[1:3]] for l in node[1:1 + n]])
    ele = [l.split() for l in open(stem + ".ele") if l.strip() and not l.startswith("#")]
    t = np.array([[int(x) - base for x in l[1:4]] for l in ele[1:1 + int(ele[0][0])]])
    return v, t


def signed_areas(v, t):
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def main():
    exe, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    stem = os.path.join(work, "l")
    for ext in (".mesh", ".meshb", ".msh", "_bin.msh", ".vtu", ".node", ".ele", ".svg"):
        if os.path.exists(stem + ext):
            os.remove(stem + ext)
    subprocess.run([exe, "mesh", "lshape", "--metric", "aniso", "-q", "-o", stem + ".mesh", "-o", stem + ".meshb", "-o", stem + ".msh",
                    "-o", stem + ".vtu", "-o", stem + ".node", "-o", stem + ".svg"], check=True)
    # The same mesh again as binary MSH 4.1 (--msh-binary): meshing is deterministic.
    subprocess.run([exe, "mesh", "lshape", "--metric", "aniso", "-q", "-o", stem + "_bin.msh", "--msh-binary"], check=True)
    medit = read_medit(stem + ".mesh")
    v, t = medit["vertices"][:, :2], medit["triangles"][:, :3].astype(int) - 1
    edges = medit["edges"]
    failures = []

    def same(name, v2, t2):
        if v2.shape != v.shape or not np.array_equal(v2, v):
            failures.append(f"{name}: vertices differ from the .mesh's ({v2.shape} against {v.shape})")
        elif t2.shape != t.shape or not np.array_equal(t2, t):
            failures.append(f"{name}: triangles differ from the .mesh's ({t2.shape} against {t.shape})")

    area = signed_areas(v, t)
    if not (area > 0).all():
        failures.append(f".mesh: {(area <= 0).sum()} triangles not counter-clockwise")
    if abs(area.sum() - 3.0) > 1e-12:
        failures.append(f".mesh: area {area.sum()!r}, not 3")
    for ext in (".meshb", ".msh", "_bin.msh", ".vtu"):
        m = meshio.read(stem + ext)
        tri = [c.data for c in m.cells if c.type == "triangle"]
        same(ext, np.asarray(m.points)[:, :2], np.concatenate(tri) if tri else np.zeros((0, 3), int))
    same(".node/.ele", *read_triangle(stem))
    # The boundary edges and their references, in the .mesh and in the .msh (gmsh:physical).
    m = meshio.read(stem + ".msh")
    lines = [(c.data, m.cell_data["gmsh:physical"][k]) for k, c in enumerate(m.cells) if c.type == "line"]
    if not lines:
        failures.append(".msh: no boundary edges")
    else:
        msh_edges = {(tuple(sorted(e)), int(r)) for data, refs in lines for e, r in zip(data.tolist(), refs.tolist())}
        mesh_edges = {(tuple(sorted((int(a) - 1, int(b) - 1))), int(r)) for a, b, r in edges}
        if msh_edges != mesh_edges:
            failures.append(f".msh: {len(msh_edges ^ mesh_edges)} boundary edges or references differ from the .mesh's")
    # Gmsh: reads the .mesh and the .msh, and saves them as it understood them.
    if len(sys.argv) > 3:
        for ext in (".mesh", ".msh", "_bin.msh"):
            saved = os.path.join(work, "gmsh_of" + ext.replace(".", "_") + ".msh")
            g = subprocess.run([sys.argv[3], "-0", stem + ext, "-o", saved, "-format", "msh22"], capture_output=True, text=True)
            if g.returncode != 0 or not os.path.exists(saved):
                failures.append(f"gmsh could not read {ext}: exit {g.returncode} {g.stdout[-300:]}{g.stderr[-300:]}")
                continue
            gm = meshio.read(saved)
            tri = np.concatenate([c.data for c in gm.cells if c.type == "triangle"])
            gl = sum(len(c.data) for c in gm.cells if c.type == "line")
            gv = np.asarray(gm.points)[:, :2]
            # Gmsh may renumber, and prints 16 digits: each of its vertices must be one of ours within
            # 1e-12 (the L-shape spans 2), and its triangles ours under that map.
            same_counts = len(gv) == len(v) and len(tri) == len(t)
            if same_counts:
                d2 = ((gv[:, None, :] - v[None, :, :]) ** 2).sum(axis=2)
                ours = d2.argmin(axis=1)
                same_counts = bool((d2[np.arange(len(gv)), ours] <= 1e-24).all()) and len(set(ours.tolist())) == len(v)
                same_counts = same_counts and {tuple(sorted(r)) for r in ours[tri].tolist()} == {tuple(sorted(r)) for r in t.tolist()}
            if not same_counts:
                failures.append(f"gmsh's reading of {ext}: {len(gv)} vertices, {len(tri)} triangles, not the same as the .mesh's "
                                f"{len(v)}, {len(t)}")
            if gl != len(edges):
                failures.append(f"gmsh's reading of {ext}: {gl} boundary edges, not {len(edges)}")
    # meshio's own .meshb, read by bitemesh.
    theirs = os.path.join(work, "meshio.meshb")
    meshio.write(theirs, meshio.Mesh(v, [("triangle", t)]))
    out = subprocess.run([exe, "quality", theirs, "--size", "0.1"], capture_output=True, text=True)
    if out.returncode != 0 or f"mesh         {len(v)} vertices, {len(t)} triangles" not in out.stdout:
        failures.append(f"meshio's .meshb: bitemesh quality did not read {len(v)} vertices, {len(t)} triangles: "
                        f"{out.stdout[:200]}{out.stderr[:200]}")
    boundary_length = sum(np.linalg.norm(v[int(a) - 1] - v[int(b) - 1]) for a, b, _ in edges)
    if abs(boundary_length - 8.0) > 1e-12:  # the L-shape's perimeter
        failures.append(f".mesh: boundary length {boundary_length!r}, not 8")
    # The picture: one polygon per triangle, in the mesh's order, each the triangle's vertices under
    # one map x -> (a + s x, c - s y) (the same scale both ways, y up), to the 2 decimals printed
    # (0.02 px with the fit; a wrong vertex or order is pixels off).
    svg = open(stem + ".svg").read()
    title = re.search(r"\((\d+) triangles\)</text>", svg)
    polys = [np.array([[float(c) for c in p.split(",")] for p in m.split()])
             for m in re.findall(r'<polygon points="([^"]+)"', svg)]
    if not title or int(title.group(1)) != len(t):
        failures.append(f".svg: the title does not say {len(t)} triangles")
    if len(polys) != len(t):
        failures.append(f".svg: {len(polys)} polygons for {len(t)} triangles")
    else:
        px = np.concatenate(polys)
        xy = v[t.reshape(-1)]
        A = np.column_stack([np.ones(len(xy)), xy[:, 0]])
        (a, sx), *_ = np.linalg.lstsq(A, px[:, 0], rcond=None)
        (c, sy), *_ = np.linalg.lstsq(np.column_stack([np.ones(len(xy)), xy[:, 1]]), px[:, 1], rcond=None)
        worst = max(np.abs(a + sx * xy[:, 0] - px[:, 0]).max(), np.abs(c + sy * xy[:, 1] - px[:, 1]).max())
        if not (sx > 0 and abs(sy + sx) < 1e-4 * sx and worst <= 0.02):
            failures.append(f".svg: the polygons are not the triangles under one map (scales {sx}, {sy}, off by {worst} px)")
    for f in failures:
        print("FAIL", f)
    print(f"{len(v)} vertices, {len(t)} triangles, {len(edges)} boundary edges read back from 6 formats and the picture")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
