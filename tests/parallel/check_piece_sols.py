#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The solutions a partitioned run wrote beside its pieces (STEM.RANK.sol: the metric at the
piece's vertices, or a transferred field) against the one-process file: every piece's value at
every vertex is the one-process value at that vertex's id (the manifest maps local to global), to
1e-12 relative (a point on an edge of the background may be located in either triangle).
usage: check_piece_sols.py STEM.parts.json SINGLE.sol PIECE_STEM  (PIECE_STEM.RANK.sol)
"""
import json
import sys


def read_sol(path):
    with open(path) as f:
        tokens = f.read().split()
    i = tokens.index("SolAtVertices")
    n = int(tokens[i + 1])
    types = [int(t) for t in tokens[i + 3:i + 3 + int(tokens[i + 2])]]
    width = sum({1: 1, 2: 2, 3: 3, 4: 4}[t] for t in types)
    at = i + 3 + len(types)
    values = [float(x) for x in tokens[at:at + n * width]]
    return types, [values[k * width:(k + 1) * width] for k in range(n)]


def main():
    manifest, single, stem = sys.argv[1:4]
    with open(manifest) as f:
        m = json.load(f)
    types, whole = read_sol(single)
    assert len(whole) == m["vertices"], (len(whole), m["vertices"])
    checked = 0
    for p in m["pieces"]:
        t, vals = read_sol(f"{stem}.{p['rank']}.sol")
        assert t == types, (t, types)
        assert len(vals) == p["vertices"], (p["rank"], len(vals), p["vertices"])
        for i, v in enumerate(vals):
            g = p["first_vertex"] + i if i < p["own_vertices"] else p["other_vertices"][i - p["own_vertices"]]
            for a, b in zip(v, whole[g]):
                assert abs(a - b) <= 1e-12 * max(1.0, abs(b)), f"piece {p['rank']} vertex {i} (id {g}): {a} != {b}"
            checked += 1
    print(f"{stem}: {checked} values over {len(m['pieces'])} pieces agree with {single}")


if __name__ == "__main__":
    main()
