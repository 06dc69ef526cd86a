#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Tests of tools/bench-compare on synthetic Google Benchmark JSON files (run by CTest and .ci/run)."""

import importlib.machinery
import importlib.util
import io
import json
import os
import tempfile
import unittest
from contextlib import redirect_stderr, redirect_stdout

HERE = os.path.dirname(os.path.abspath(__file__))
loader = importlib.machinery.SourceFileLoader("bench_compare", os.path.join(HERE, "bench-compare"))
spec = importlib.util.spec_from_loader("bench_compare", loader)
bench_compare = importlib.util.module_from_spec(spec)
loader.exec_module(bench_compare)


def runs(name, times, unit="ns", **counters):
    out = []
    for i, t in enumerate(times):
        c = {k: (v[i] if isinstance(v, list) else v) for k, v in counters.items()}
        out.append({"name": name, "run_name": name, "run_type": "iteration", "repetitions": len(times),
                    "repetition_index": i, "real_time": t, "cpu_time": t, "time_unit": unit, **c})
    return out


def aggregates(name, median, stddev, repetitions=5):
    return [{"name": f"{name}_{k}", "run_name": name, "run_type": "aggregate", "aggregate_name": k,
             "repetitions": repetitions, "real_time": v, "cpu_time": v, "time_unit": "ns"}
            for k, v in (("mean", median), ("median", median), ("stddev", stddev))]


def tight(centre, n=5):
    """n repetitions within +-0.5 % of centre."""
    return [centre * (1 + 0.005 * (2 * i / (n - 1) - 1)) for i in range(n)]


CONTEXT = {"num_cpus": 2, "host_name": "h", "bitemesh_build_type": "Release"}


class BenchCompareTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, name, benchmarks, raw=None, context=None):
        path = os.path.join(self.dir.name, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(raw if raw is not None else json.dumps({"context": context or CONTEXT, "benchmarks": benchmarks}))
        return path

    def run_tool(self, *args):
        out, err = io.StringIO(), io.StringIO()
        with redirect_stdout(out), redirect_stderr(err):
            code = bench_compare.main(list(args))
        return code, out.getvalue(), err.getvalue()

    def test_same_numbers_pass(self):
        a = self.write("a.json", runs("BM_X", tight(100)))
        code, out, _ = self.run_tool(a, a)
        self.assertEqual(code, 0)
        self.assertIn("1.000", out)
        self.assertIn("0 timing regressions", out)

    def test_ten_percent_with_tight_spreads_is_flagged(self):
        a = self.write("a.json", runs("BM_X", tight(100)))
        b = self.write("b.json", runs("BM_X", tight(110)))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 1)
        self.assertIn("REGRESSION", out)
        self.assertIn("1.100", out)

    def test_noise_is_not_a_regression(self):
        # The medians differ by 10 %, but each run's repetitions spread over +-30 %.
        a = self.write("a.json", runs("BM_X", [70, 85, 100, 115, 130]))
        b = self.write("b.json", runs("BM_X", [77, 93, 110, 126, 143]))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 0)
        self.assertNotIn("REGRESSION", out)

    def test_threshold(self):
        # 3 % with tight spreads: flagged at 2 %, not at 5 %.
        a = self.write("a.json", runs("BM_X", tight(100)))
        b = self.write("b.json", runs("BM_X", tight(103)))
        self.assertEqual(self.run_tool("--threshold", "0.02", a, b)[0], 1)
        self.assertEqual(self.run_tool("--threshold", "0.05", a, b)[0], 0)

    def test_improvement_and_units(self):
        a = self.write("a.json", runs("BM_X", [2.0] * 5, unit="ms"))
        b = self.write("b.json", runs("BM_X", [1000] * 5, unit="us"))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 0)
        self.assertIn("improved", out)
        self.assertIn("0.500", out)

    def test_aggregates_only(self):
        a = self.write("a.json", aggregates("BM_Y", 100, 1))
        b = self.write("b.json", aggregates("BM_Y", 150, 1))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 1)
        self.assertIn("1.500", out)

    def test_a_missing_benchmark_is_an_error(self):
        a = self.write("a.json", runs("BM_X", tight(1)) + runs("BM_Old", tight(1)))
        b = self.write("b.json", runs("BM_X", tight(1)) + runs("BM_New", tight(1)))
        code, out, err = self.run_tool(a, b)
        self.assertEqual(code, 2)
        self.assertIn("BM_Old: in the baseline, missing from the new run", err)
        self.assertRegex(out, r"BM_New +new, not in the baseline")

    def test_an_errored_benchmark_is_an_error(self):
        a = self.write("a.json", runs("BM_X", tight(1)))
        b = self.write("b.json", [{"name": "BM_X", "run_name": "BM_X", "run_type": "iteration", "error_occurred": True,
                                   "error_message": "out of memory"}])
        code, _, err = self.run_tool(a, b)
        self.assertEqual(code, 2)
        self.assertIn("BM_X: errored (out of memory)", err)

    def test_too_few_repetitions(self):
        a = self.write("a.json", runs("BM_X", [100, 101, 102]))
        code, _, err = self.run_tool(a, a)
        self.assertEqual(code, 2)
        self.assertIn("3 repetitions in the baseline, fewer than 5", err)
        self.assertEqual(self.run_tool("--min-repetitions", "3", a, a)[0], 0)

    def test_a_twenty_percent_counter_rise_is_flagged(self):
        a = self.write("a.json", runs("BM_Size", tight(100), bytes_per_triangle=78.0, triangles=1000))
        b = self.write("b.json", runs("BM_Size", tight(100), bytes_per_triangle=93.6, triangles=1000))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 1)
        self.assertRegex(out, r"counter bytes_per_triangle: 78 -> 93.6 +CHANGED")
        self.assertNotIn("counter triangles", out)
        # Within the tolerance, and rates (timings) are not counters.
        c = self.write("c.json", runs("BM_Size", tight(100), bytes_per_triangle=78.5, triangles=1000,
                                      items_per_second=[1, 2, 3, 4, 5], triangles_per_s=[9, 1, 9, 1, 9],
                                      s_biting=[0.1, 0.5, 0.1, 0.5, 0.2]))
        self.assertEqual(self.run_tool(a, c)[0], 0)
        # Even when the timings are advisory; and not when --counters leaves it out.
        self.assertEqual(self.run_tool("--timings-advisory", a, b)[0], 1)
        self.assertEqual(self.run_tool("--counters", "^triangles$", a, b)[0], 0)

    def test_advisory_timings_are_printed_not_failed(self):
        a = self.write("a.json", runs("BM_X", tight(100)))
        b = self.write("b.json", runs("BM_X", tight(150)))
        code, out, _ = self.run_tool("--timings-advisory", a, b)
        self.assertEqual(code, 0)
        self.assertIn("REGRESSION (advisory)", out)

    def test_a_build_type_or_host_mismatch_is_refused(self):
        a = self.write("a.json", runs("BM_X", tight(100)))
        b = self.write("b.json", runs("BM_X", tight(100)), context={**CONTEXT, "bitemesh_build_type": "Debug"})
        code, _, err = self.run_tool(a, b)
        self.assertEqual(code, 2)
        self.assertIn("bitemesh_build_type", err)
        c = self.write("c.json", runs("BM_X", tight(100)), context={**CONTEXT, "host_name": "other"})
        self.assertEqual(self.run_tool(a, c)[0], 2)
        self.assertEqual(self.run_tool("--allow-mismatch", a, b)[0], 0)

    def test_complexity_rows_are_ignored(self):
        a = self.write("a.json", runs("BM_X/10", tight(1)) + [{"name": "BM_X_BigO", "run_name": "BM_X", "run_type": "aggregate",
                                                               "aggregate_name": "BigO", "cpu_coefficient": 5}])
        code, out, _ = self.run_tool(a, a)
        self.assertEqual(code, 0)
        self.assertIn("1 compared", out)

    def test_bad_input(self):
        bad = self.write("bad.json", None, raw="{ not json")
        good = self.write("good.json", runs("BM_X", tight(1)))
        code, _, err = self.run_tool(bad, good)
        self.assertEqual(code, 2)
        self.assertIn("bad.json:1: not JSON", err)
        code, _, err = self.run_tool(os.path.join(self.dir.name, "none.json"), good)
        self.assertEqual(code, 2)
        self.assertIn("cannot read", err)
        wrong = self.write("wrong.json", None, raw='{"benchmarks": 3}')
        self.assertEqual(self.run_tool(wrong, good)[0], 2)


if __name__ == "__main__":
    unittest.main()
