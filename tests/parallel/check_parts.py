#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Checks a partitioned run's manifest (STEM.parts.json) against its pieces' .mesh files.

- every piece's file has the vertex, triangle and edge counts the manifest gives;
- the own ranges tile the ids after the protection's, and every id is in some piece;
- every shared vertex of an interface is at the local index given on both sides, with the same
  coordinates there, and is in both pieces' id lists;
- every vertex has one owner: the piece whose own range holds it, or for a protection point the
  lowest piece that uses it, the same in every interface row that names it.
usage: check_parts.py STEM.parts.json
"""
import json
import os
import sys


def read_medit(path):
    """Vertices and the Triangles / Edges counts of a 2D text .mesh (bitemesh's own output)."""
    with open(path) as f:
        tokens = f.read().split()
    out, i = {"Vertices": [], "Triangles": 0, "Edges": 0}, 0
    while i < len(tokens):
        key = tokens[i]
        if key == "Vertices":
            n = int(tokens[i + 1])
            i += 2
            out["Vertices"] = [(tokens[i + 3 * k], tokens[i + 3 * k + 1]) for k in range(n)]
            i += 3 * n
        elif key in ("Triangles", "Edges"):
            n = int(tokens[i + 1])
            out[key] = n
            i += 2 + n * (4 if key == "Triangles" else 3)
        else:
            i += 1
    return out


def main():
    manifest = sys.argv[1]
    with open(manifest) as f:
        m = json.load(f)
    assert m["format"] == "bitemesh parts 1", m["format"]
    here = os.path.dirname(manifest)
    pieces, files = m["pieces"], []
    ids = []
    for p in pieces:
        mesh = [x for x in p["files"] if x.endswith(".mesh")]
        assert mesh, f"piece {p['rank']} has no .mesh"
        got = read_medit(os.path.join(here, mesh[0]))
        files.append(got)
        assert len(got["Vertices"]) == p["vertices"] == p["own_vertices"] + len(p["other_vertices"]), p["rank"]
        assert got["Triangles"] == p["triangles"] and got["Edges"] == p["edges"], p["rank"]
        assert p["other_vertices"] == sorted(set(p["other_vertices"])), f"piece {p['rank']}: other ids not increasing"
        ids.append(list(range(p["first_vertex"], p["first_vertex"] + p["own_vertices"])) + p["other_vertices"])
    # Own ranges tile [protection, vertices); every id is somewhere; triangles and edges in order.
    at = m["protection_vertices"]
    tri = edge = 0
    for p in pieces:
        if p["own_vertices"]:
            assert p["first_vertex"] == at, f"piece {p['rank']}: own range starts at {p['first_vertex']}, not {at}"
        at += p["own_vertices"]
        assert p["first_triangle"] == tri and p["first_edge"] == edge
        tri += p["triangles"]
        edge += p["edges"]
    if pieces[0]["own_vertices"] == m["vertices"]:  # one piece holds all (too small to partition)
        at = m["vertices"]
    assert at == m["vertices"], (at, m["vertices"])
    assert tri == m["triangles"] and edge == m["edges"]
    holders = {}
    for r, lst in enumerate(ids):
        for g in lst:
            holders.setdefault(g, []).append(r)
    assert len(holders) == m["vertices"], "some vertex is in no piece"

    def expected_owner(g):
        for p in pieces:
            if p["first_vertex"] <= g < p["first_vertex"] + p["own_vertices"]:
                return p["rank"]
        return min(holders[g])

    owner_of = {}
    rows = 0
    for face in m["interfaces"]:
        a, b = face["pieces"]
        assert a < b
        for g, la, lb, owner in face["shared"]:
            rows += 1
            assert ids[a][la] == g and ids[b][lb] == g, f"vertex {g}: local indices {la}, {lb} do not name it"
            assert files[a]["Vertices"][la] == files[b]["Vertices"][lb], f"vertex {g}: the pieces {a}, {b} place it apart"
            assert owner in (a, b) or owner in holders[g], f"vertex {g}: owner {owner} does not hold it"
            assert owner_of.setdefault(g, owner) == owner, f"vertex {g}: two owners"
            assert owner == expected_owner(g), f"vertex {g}: owner {owner}, not {expected_owner(g)}"
    shared = {g for g, h in holders.items() if len(h) > 1}
    assert shared == set(owner_of), "a vertex in two pieces is missing from the interfaces"
    owned = sum(1 for g in holders if expected_owner(g) is not None)
    assert owned == m["vertices"]
    print(f"{manifest}: {len(pieces)} pieces, {m['vertices']} vertices, {len(shared)} shared in {rows} interface rows: consistent")


if __name__ == "__main__":
    main()
