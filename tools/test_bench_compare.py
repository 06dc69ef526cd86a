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


def runs(name, times, unit="ns"):
    return [{"name": name, "run_name": name, "run_type": "iteration", "real_time": t, "cpu_time": t, "time_unit": unit}
            for t in times]


def aggregates(name, median, stddev):
    return [{"name": f"{name}_{k}", "run_name": name, "run_type": "aggregate", "aggregate_name": k,
             "real_time": v, "cpu_time": v, "time_unit": "ns"} for k, v in (("mean", median), ("median", median),
                                                                              ("stddev", stddev))]


class BenchCompareTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, name, benchmarks, raw=None):
        path = os.path.join(self.dir.name, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(raw if raw is not None else json.dumps({"context": {"num_cpus": 2}, "benchmarks": benchmarks}))
        return path

    def run_tool(self, *args):
        out, err = io.StringIO(), io.StringIO()
        with redirect_stdout(out), redirect_stderr(err):
            code = bench_compare.main(list(args))
        return code, out.getvalue(), err.getvalue()

    def test_same_numbers_pass(self):
        a = self.write("a.json", runs("BM_X", [100, 101, 102]))
        code, out, _ = self.run_tool(a, a)
        self.assertEqual(code, 0)
        self.assertIn("1.000", out)
        self.assertIn("0 regressions", out)

    def test_clear_regression_is_flagged(self):
        a = self.write("a.json", runs("BM_X", [100, 101, 102]))
        b = self.write("b.json", runs("BM_X", [120, 121, 122]))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 1)
        self.assertIn("REGRESSION", out)
        self.assertIn("1.198", out)  # 121 / 101

    def test_noise_is_not_a_regression(self):
        # The medians differ by 20 %, but the intervals overlap: the noise covers it.
        a = self.write("a.json", runs("BM_X", [80, 100, 130]))
        b = self.write("b.json", runs("BM_X", [100, 120, 140]))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 0)
        self.assertNotIn("REGRESSION", out)

    def test_threshold_beyond_the_spread(self):
        # New interval above the old one by 3 %: flagged at 2 %, not at 5 %.
        a = self.write("a.json", runs("BM_X", [99, 100]))
        b = self.write("b.json", runs("BM_X", [103, 104]))
        self.assertEqual(self.run_tool("--threshold", "0.02", a, b)[0], 1)
        self.assertEqual(self.run_tool("--threshold", "0.05", a, b)[0], 0)

    def test_improvement_and_units(self):
        a = self.write("a.json", runs("BM_X", [2.0, 2.0], unit="ms"))
        b = self.write("b.json", runs("BM_X", [1000, 1000], unit="us"))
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

    def test_missing_benchmarks_are_listed(self):
        a = self.write("a.json", runs("BM_X", [1]) + runs("BM_Old", [1]))
        b = self.write("b.json", runs("BM_X", [1]) + runs("BM_New", [1]))
        code, out, _ = self.run_tool(a, b)
        self.assertEqual(code, 0)
        self.assertRegex(out, r"BM_Old +in one file only")
        self.assertRegex(out, r"BM_New +in one file only")

    def test_complexity_rows_are_ignored(self):
        a = self.write("a.json", runs("BM_X/10", [1]) + [{"name": "BM_X_BigO", "run_name": "BM_X", "run_type": "aggregate",
                                                          "aggregate_name": "BigO", "cpu_coefficient": 5}])
        code, out, _ = self.run_tool(a, a)
        self.assertEqual(code, 0)
        self.assertIn("1 compared", out)

    def test_bad_input(self):
        bad = self.write("bad.json", None, raw="{ not json")
        good = self.write("good.json", runs("BM_X", [1]))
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
