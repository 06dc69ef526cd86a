#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Two `bitemesh mesh --report` files of the same mesh agree on everything but what depends on
how the run was spread: the timings, the thread and process counts, the per-subregion seconds.
Numbers are compared exactly (the JSON holds round-trip doubles): the partitioned run's report is
made by reductions and must be the one-process report to the bit.

usage: same_report.py ONE.json OTHER.json
"""
import json
import sys

SPREAD = ("/timings/", "/threads", "/processes", "/seconds", "/bitemesh")


def flat(node, path=""):
    if isinstance(node, dict):
        for key, value in node.items():
            yield from flat(value, f"{path}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from flat(value, f"{path}/{i}")
    else:
        yield path, node


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    one, other = (dict(flat(json.load(open(p)))) for p in sys.argv[1:])
    keys = [k for k in sorted(set(one) | set(other)) if not any(s in k for s in SPREAD)]
    differ = [k for k in keys if one.get(k) != other.get(k)]
    for k in differ[:20]:
        print(f"{k}: {one.get(k)!r} != {other.get(k)!r}")
    if differ:
        sys.exit(f"{sys.argv[1]} and {sys.argv[2]}: {len(differ)} of {len(keys)} fields differ")
    quality = [k for k in keys if k.startswith("/quality/")]
    if not quality:
        sys.exit(f"{sys.argv[1]}: no quality report")
    print(f"{len(keys)} fields the same, {len(quality)} of them the quality report's")


if __name__ == "__main__":
    main()
