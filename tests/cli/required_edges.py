#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""mmg2d's RequiredEdges and RequiredVertices kept through `bitemesh mesh` (issue 24).

Meshes tests/data/dialects/mmg_keywords.mesh (a unit square whose bottom and top sides are required
edges, with a required vertex at its centre) at size 0.02, once whole and twice cut into 4 parts
(on 1 and on 2 threads), and reads each output with the small parser below: the bottom and top must each
be one edge, listed in the output's RequiredEdges, with no vertex inside them; the left and right
sides split into about 50 edges; the centre a vertex, listed in RequiredVertices; and the two
4-part outputs the same file.

usage: required_edges.py BITEMESH DATADIR WORKDIR
"""
import os
import subprocess
import sys


def sections(path):
    words = open(path).read().split()
    out, i = {}, 0
    width = {"vertices": 3, "edges": 3, "triangles": 4, "corners": 1, "requiredvertices": 1, "requirededges": 1}
    while i < len(words):
        w = words[i].lower()
        if w in width:
            n = int(words[i + 1])
            out[w] = [words[i + 2 + k * width[w]:i + 2 + (k + 1) * width[w]] for k in range(n)]
            i += 2 + n * width[w]
        else:
            i += 1
    return out


def check(path):
    s = sections(path)
    v = [(float(x), float(y)) for x, y, _ in s["vertices"]]
    edges = [(int(a) - 1, int(b) - 1) for a, b, _ in s["edges"]]
    required = [edges[int(e[0]) - 1] for e in s.get("requirededges", [])]
    fails = []
    want = [{(0.0, 0.0), (1.0, 0.0)}, {(1.0, 1.0), (0.0, 1.0)}]
    got = [{v[a], v[b]} for a, b in required]
    if sorted(map(sorted, got)) != sorted(map(sorted, want)):
        fails.append(f"{path}: required edges {got}, not the bottom and top sides")
    inside = [p for p in v if p[1] in (0.0, 1.0) and 0.0 < p[0] < 1.0]
    if inside:
        fails.append(f"{path}: {len(inside)} vertices inside the required sides, e.g. {inside[0]}")
    side = sum(1 for a, b in edges if v[a][0] == v[b][0] == 1.0)
    if not 40 <= side <= 60:
        fails.append(f"{path}: the right side has {side} edges, not about 50")
    centre = [k for k, p in enumerate(v) if p == (0.5, 0.5)]
    listed = {int(r[0]) - 1 for r in s.get("requiredvertices", [])}
    if len(centre) != 1 or centre[0] not in listed:
        fails.append(f"{path}: the required centre vertex is not kept and listed")
    return fails


def main():
    exe, data, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    src = os.path.join(data, "dialects", "mmg_keywords.mesh")
    outs = []
    for name, extra in (("whole.mesh", ["--threads", "1"]), ("parts1.mesh", ["--parts", "4", "--threads", "1"]),
                        ("parts2.mesh", ["--parts", "4", "--threads", "2"])):
        out = os.path.join(work, name)
        p = subprocess.run([exe, "mesh", src, "--size", "0.02", "-o", out, *extra], capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"{name}: exit {p.returncode}: {p.stdout}{p.stderr}")
        if "--parts" in extra and "4 parts on" not in p.stdout:
            sys.exit(f"{name}: not cut into 4 parts: {p.stdout}")
        outs.append(out)
    fails = [f for out in outs for f in check(out)]
    if open(outs[1]).read() != open(outs[2]).read():
        fails.append("the 4-part mesh on 2 threads differs from the one on 1 thread")
    for f in fails:
        print("FAIL", f)
    print(f"checked {len(outs)} outputs of {src}")
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
