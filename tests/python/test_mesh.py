# SPDX-License-Identifier: BSD-3-Clause
"""bitemesh's Python module: arrays in and out, the same meshes as the command line, meshio, bad
input, threads, progress and the documentation of every argument."""
import inspect
import math
import os
import threading

import numpy as np
import pytest

import bitemesh
from conftest import (metric_lengths, read_medit, run_cli, triangle_q, unique_edges, write_sol)


def square_with_hole():
    """A 2 x 1 rectangle with a square hole, as arrays, markers 1 outside and 2 on the hole."""
    outer = [[0, 0], [2, 0], [2, 1], [0, 1]]
    inner = [[0.8, 0.3], [1.2, 0.3], [1.2, 0.7], [0.8, 0.7]]
    points = np.array(outer + inner, dtype=float)
    segments = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]])
    markers = np.array([1, 1, 1, 1, 2, 2, 2, 2])
    return points, segments, markers, np.array([[1.0, 0.5]])


def aniso(x, y):
    """A smooth anisotropic metric: h1 = 0.08 along x, h2 = 0.01 + 0.04 |y - 0.5| across."""
    h2 = 0.01 + 0.04 * np.abs(y - 0.5)
    return np.stack([np.full_like(x, 1 / 0.08 ** 2), np.zeros_like(x), 1 / h2 ** 2], axis=1)


def test_arrays_in_with_a_callable_metric_judged_in_numpy():
    points, segments, markers, holes = square_with_hole()
    calls = []

    def metric(x, y):
        calls.append(len(x))
        return aniso(x, y)
    m = bitemesh.mesh(points=points, segments=segments, markers=markers, holes=holes, metric=metric, threads=2)
    p, t = m.points, m.triangles
    assert p.dtype == np.float64 and p.shape[1] == 2 and t.dtype == np.int32 and t.shape[1] == 3
    assert max(calls) > 1, "the callable is called with batches, not point by point"
    # Every triangle counter-clockwise, none in the hole, and the area that of the domain (2 - 0.16).
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    assert (area > 0).all()
    assert abs(area.sum() - 1.84) < 1e-9
    centres = (a + b + c) / 3
    assert not ((abs(centres[:, 0] - 1) < 0.2) & (abs(centres[:, 1] - 0.5) < 0.2)).any()
    # The hole's edges keep their marker.
    assert set(np.unique(m.edge_refs)) == {1, 2}
    hole_edges = m.edges[m.edge_refs == 2]
    assert (abs(p[hole_edges].reshape(-1, 2) - [1, 0.5]).max(axis=1) <= 0.2 + 1e-12).all()
    # The judge: metric lengths integrated along each edge in the callable, and Q in the mean of
    # the callable's vertex metrics, which is what the report must say it measured.
    lengths = metric_lengths(p, unique_edges(t), aniso)
    in_range = np.mean((lengths >= 1 / math.sqrt(2)) & (lengths <= math.sqrt(2)))
    q = m.report["quality"]
    assert in_range > 0.9
    assert abs(in_range - q["edges_in_range"]) < 0.02
    at_vertices = aniso(p[:, 0], p[:, 1])
    judge_q = triangle_q(p, t, at_vertices[t].mean(axis=1))
    np.testing.assert_allclose(m.quality, judge_q, rtol=1e-9, atol=1e-12)
    assert q["q_min"] == pytest.approx(judge_q.min(), rel=1e-9)
    assert judge_q.mean() > 0.85
    # The count against the callable's ideal count (its integral of sqrt(det M) / (sqrt3 / 4)).
    assert 0.8 < len(t) / q["ideal_triangles"] < 1.4


def test_background_arrays_give_the_cli_mesh_of_the_same_files(cli, tmp_path):
    run_cli(cli, "mesh", "square", "--size", "0.04", "-o", tmp_path / "bg.mesh", "--quiet")
    bp, bt, _, _ = read_medit(tmp_path / "bg.mesh")
    tensors = aniso(bp[:, 0], bp[:, 1])
    write_sol(tmp_path / "bg.sol", tensors)
    run_cli(cli, "mesh", tmp_path / "bg.mesh", "-sol", tmp_path / "bg.sol", "-o", tmp_path / "cli.mesh", "--sol-out", "none",
            "--quiet")
    by_file = bitemesh.mesh(str(tmp_path / "bg.mesh"), sol=tmp_path / "bg.sol")
    by_arrays = bitemesh.mesh(tmp_path / "bg.mesh", metric=tensors, background=(bp, bt))
    for name, m in (("file", by_file), ("arrays", by_arrays)):
        m.write(tmp_path / (name + ".mesh"))
        assert (tmp_path / (name + ".mesh")).read_bytes() == (tmp_path / "cli.mesh").read_bytes(), name
    # The report judges against the metric given: the background's, as bitemesh quality does.
    q = bitemesh.quality(by_file.points, by_file.triangles, tensors, background=(bp, bt))
    assert q["edges_in_range"] == by_file.report["quality"]["edges_in_range"]
    assert q["triangles"] == len(by_file.triangles)


@pytest.mark.parametrize("args,kwargs", [
    (["naca0012", "--metric", "wall"], dict(domain="naca0012", metric="wall")),
    (["lshape", "--h1", "0.05", "--h2", "0.002 + 0.1*abs(y-1)"], dict(domain="lshape", h1="0.05", h2="0.002 + 0.1*abs(y-1)")),
    (["annulus", "--size", "0.02 + 0.05*abs(x)", "--hgrad", "off", "--hmax", "0.04"],
     dict(domain="annulus", size="0.02 + 0.05*abs(x)", hgrad="off", hmax=0.04)),
    (["square", "--metric", "rotated", "--target-vertices", "3000"], dict(domain="square", metric="rotated", target_vertices=3000)),
    (["rectangle", "--size", "0.03", "--keep-boundary", "--c-b", "0.9", "--parts", "3"],
     dict(domain="rectangle", size="0.03", keep_boundary=True, c_b=0.9, parts=3)),
    (["lshape", "--metric", "layer", "--gradation-space", "metric"], dict(domain="lshape", metric="layer", gradation_space="metric")),
    (["naca0012", "--metric", "wall", "--gradation-space", "mixed"], dict(domain="naca0012", metric="wall", gradation_space="mixed")),
])
def test_same_mesh_as_the_cli_byte_for_byte(cli, tmp_path, args, kwargs):
    run_cli(cli, "mesh", *args, "-o", tmp_path / "cli.mesh", "--quiet")
    m = bitemesh.mesh(**kwargs)
    m.write(tmp_path / "py.mesh")
    assert (tmp_path / "py.mesh").read_bytes() == (tmp_path / "cli.mesh").read_bytes()
    if "target_vertices" in kwargs:
        assert m.report["target_vertices"]["reached"] and abs(len(m.points) / 3000 - 1) <= 0.02


def test_arrays_domain_gives_the_cli_mesh_of_the_same_poly(cli, tmp_path):
    points, segments, markers, holes = square_with_hole()
    with open(tmp_path / "d.poly", "w") as f:
        f.write("%d 2 0 1\n" % len(points))
        f.writelines("%d %r %r 1\n" % (i + 1, x, y) for i, (x, y) in enumerate(points))
        f.write("%d 1\n" % len(segments))
        f.writelines("%d %d %d %d\n" % (i + 1, a + 1, b + 1, r) for i, ((a, b), r) in enumerate(zip(segments, markers)))
        f.write("1\n1 1.0 0.5\n")
    run_cli(cli, "mesh", tmp_path / "d.poly", "--size", "0.03 + 0.02*x", "-o", tmp_path / "cli.mesh", "--quiet")
    m = bitemesh.mesh(points=points, segments=segments, markers=markers, holes=holes, size="0.03 + 0.02*x")
    m.write(tmp_path / "py.mesh")
    assert (tmp_path / "py.mesh").read_bytes() == (tmp_path / "cli.mesh").read_bytes()


def test_hessian_arrays_give_the_cli_mesh_of_the_same_sol(cli, tmp_path):
    run_cli(cli, "mesh", "square", "--size", "0.03", "-o", tmp_path / "bg.mesh", "--quiet")
    bp, bt, _, _ = read_medit(tmp_path / "bg.mesh")
    u = np.tanh(20 * (bp[:, 0] - 0.4 - 0.2 * bp[:, 1]))
    write_sol(tmp_path / "u.sol", u)
    run_cli(cli, "mesh", tmp_path / "bg.mesh", "--hessian", tmp_path / "u.sol", "--target-vertices", "1500", "--lp", "4",
            "-o", tmp_path / "cli.mesh", "--sol-out", "none", "--quiet")
    m = bitemesh.mesh(tmp_path / "bg.mesh", hessian=u, background=(bp, bt), target_vertices=1500, lp=4)
    m.write(tmp_path / "py.mesh")
    assert (tmp_path / "py.mesh").read_bytes() == (tmp_path / "cli.mesh").read_bytes()
    by_path = bitemesh.mesh(tmp_path / "bg.mesh", hessian=tmp_path / "u.sol", target_vertices=1500, lp=4)
    assert np.array_equal(by_path.points, m.points) and np.array_equal(by_path.triangles, m.triangles)


def test_report_is_the_cli_json(cli, tmp_path):
    import json
    run_cli(cli, "mesh", "lshape", "--metric", "layer", "--report", tmp_path / "r.json", "--quiet", "--threads", "1")
    mine = bitemesh.mesh("lshape", metric="layer", threads=1).report
    theirs = json.load(open(tmp_path / "r.json"))

    def strip(d):  # the timings are the one thing two runs do not share
        return {k: (strip(v) if isinstance(v, dict) else v) for k, v in d.items() if k not in ("timings", "seconds")} \
            if isinstance(d, dict) else d
    mine["parallel"]["per_part"] = [strip(p) for p in mine["parallel"]["per_part"]]
    theirs["parallel"]["per_part"] = [strip(p) for p in theirs["parallel"]["per_part"]]
    assert strip(mine) == strip(theirs)


def test_every_format_is_written_as_the_cli_writes_it(cli, tmp_path):
    formats = ["mesh", "meshb", "msh", "vtu", "node", "svg"]
    run_cli(cli, "mesh", "annulus", "--metric", "aniso", "--quiet", *sum((["-o", tmp_path / ("cli." + f)] for f in formats), []))
    m = bitemesh.mesh("annulus", metric="aniso")
    for f in formats:
        m.write(tmp_path / ("py." + f))
        assert (tmp_path / ("py." + f)).read_bytes() == (tmp_path / ("cli." + f)).read_bytes(), f
    assert (tmp_path / "py.ele").read_bytes() == (tmp_path / "cli.ele").read_bytes()
    m.write(tmp_path / "v4.meshb", mesh_version=4)
    run_cli(cli, "mesh", "annulus", "--metric", "aniso", "--quiet", "--mesh-version", "4", "-o", tmp_path / "cli4.meshb")
    assert (tmp_path / "v4.meshb").read_bytes() == (tmp_path / "cli4.meshb").read_bytes()


def test_errors_carry_the_cli_s_message(cli, tmp_path):
    import subprocess
    bad = tmp_path / "bad.poly"
    bad.write_text("4 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n4 0\n1 1 3\n2 2 4\n3 3 4\n4 4 1\n0\n")  # crossing
    r = subprocess.run([cli, "mesh", str(bad), "--size", "0.1", "-o", str(tmp_path / "x.mesh")], capture_output=True, text=True)
    assert r.returncode == 2
    with pytest.raises(bitemesh.InvalidDomain) as e:
        bitemesh.mesh(bad, size="0.1")
    assert str(e.value) in r.stderr and str(bad) in str(e.value)


def test_meshio_round_trip(tmp_path):
    meshio = pytest.importorskip("meshio")
    m = bitemesh.mesh("annulus", metric="rotated")
    mm = m.to_meshio()
    np.testing.assert_array_equal(mm.cells_dict["triangle"], m.triangles)
    np.testing.assert_allclose(mm.cell_data["quality"][0], m.quality)
    for ext in ("vtu", "msh"):
        path = str(tmp_path / ("out." + ext))
        meshio.write(path, mm)
        back = meshio.read(path)
        np.testing.assert_allclose(back.points[:, :2], m.points, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(back.cells_dict["triangle"], m.triangles)
    # And what bitemesh writes, read back by meshio.
    m.write(tmp_path / "ours.vtu")
    ours = meshio.read(str(tmp_path / "ours.vtu"))
    np.testing.assert_array_equal(ours.cells_dict["triangle"], m.triangles)
    np.testing.assert_allclose(ours.cell_data["quality"][0], m.quality)


def test_arrays_are_read_only_views_that_outlive_the_mesh():
    m = bitemesh.mesh("square", size="0.1")
    p, t = m.points, m.triangles
    with pytest.raises(ValueError):
        p[0, 0] = 1.0
    copy = np.array(p)
    del m
    import gc
    gc.collect()
    np.testing.assert_array_equal(p, copy)
    assert t.max() == len(p) - 1


def test_transfer_is_exact_on_linear_fields():
    old = bitemesh.mesh("square", size="0.05")
    new = bitemesh.mesh("square", metric="rotated")
    f = np.stack([1 + 2 * old.points[:, 0] - 3 * old.points[:, 1], old.points[:, 0]], axis=1)
    out = bitemesh.transfer(old, f, new)
    np.testing.assert_allclose(out, np.stack([1 + 2 * new.points[:, 0] - 3 * new.points[:, 1], new.points[:, 0]], axis=1),
                               rtol=0, atol=1e-12)
    scalar = bitemesh.transfer((old.points, old.triangles), f[:, 0], new.points)
    np.testing.assert_array_equal(scalar, out[:, 0])


def test_threads_mesh_at_once_as_one_after_the_other():
    # A preset and a callable; sizes where the boundary's preparation (before the first progress
    # event) is short next to the rest.
    jobs = [dict(domain="square", size="0.006"), dict(domain="lshape", metric=aniso_lshape)]
    alone = [bitemesh.mesh(**j, threads=1) for j in jobs]
    together = [None, None]
    events = []  # (job, stage) in the order the two runs reached them

    def work(k):
        together[k] = bitemesh.mesh(**jobs[k], threads=1, progress=lambda stage, f: events.append((k, stage)))
    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for a, b in zip(alone, together):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.triangles, b.triangles)
    # The GIL is released while meshing: each run started before the other finished.
    first_done = min(events.index((k, "done")) for k in range(2))
    assert all(events.index(next(e for e in events if e[0] == k)) < first_done for k in range(2)), events


def aniso_lshape(x, y):
    return np.stack([np.full_like(x, 400.0), np.zeros_like(x), 1 / (0.005 + 0.1 * np.abs(y - 1)) ** 2], axis=1)


def test_the_mesh_does_not_depend_on_the_thread_count():
    a = bitemesh.mesh("square", metric=aniso, threads=1, parts=4)
    b = bitemesh.mesh("square", metric=aniso, threads=2, parts=4)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.triangles, b.triangles)


def test_progress_is_called_and_can_stop_the_run():
    stages = []
    bitemesh.mesh("square", size="0.05", progress=lambda s, f: stages.append((s, f)))
    names = [s for s, _ in stages]
    assert names[0] in ("spacing", "boundary") and names[-1] == "done" and "biting" in names

    class Stop(Exception):
        pass

    def stop(stage, fraction):
        if stage == "biting":
            raise Stop("enough")
    with pytest.raises(Stop, match="enough"):
        bitemesh.mesh("square", size="0.05", progress=stop)


@pytest.mark.parametrize("kwargs,error,message", [
    (dict(points=np.zeros((4, 3)), segments=[[0, 1]]), bitemesh.InvalidInput, "points: has the wrong shape"),
    (dict(points=[[0, 0], [1, 0], [0, 1]], segments=[[0, 1], [1, 7]]), bitemesh.InvalidDomain, "segment 1"),
    (dict(points=[[0, 0], [1, 0], [float("nan"), 1]], segments=[[0, 1], [1, 2], [2, 0]]), bitemesh.InvalidInput, "not finite"),
    (dict(points=[[0, 0], [1, 1], [1, 0], [0, 1]], segments=[[0, 1], [1, 2], [2, 3], [3, 0]]), bitemesh.InvalidDomain, ""),
    (dict(domain="square", metric=lambda x, y: np.stack([x * 0 + 1, x * 0 + 2, x * 0 + 1], axis=1)), bitemesh.InvalidMetric,
     "positive definite"),
    (dict(domain="square", metric=lambda x, y: np.full((len(x), 3), np.nan)), bitemesh.InvalidMetric, "the metric callable"),
    (dict(domain="square", metric=lambda x, y: np.ones((len(x), 2))), bitemesh.InvalidInput, "shape"),
    (dict(domain="square", metric=lambda x, y: "big"), bitemesh.InvalidInput, "the metric callable"),
    (dict(domain="square", metric=lambda x, y: 1 / 0), bitemesh.InvalidInput, "ZeroDivisionError"),
    (dict(domain="square", metric=lambda x, y: -np.ones(len(x))), bitemesh.InvalidMetric, "positive length"),
    (dict(domain="no-such-domain"), bitemesh.InvalidInput, "no-such-domain"),
    (dict(domain="square", size="0.1 +"), bitemesh.InvalidInput, "0.1 +.: Unexpected end"),
    (dict(domain="square", size="1e-5", max_vertices=1e5), bitemesh.BudgetExceeded, ""),
    (dict(domain="square", size="0.1", hgrad=0.5), bitemesh.InvalidInput, "hgrad"),
    (dict(domain="square", size="0.1", threads=-1), bitemesh.InvalidInput, "threads"),
    (dict(domain="square", size="0.1", rule="best"), bitemesh.InvalidInput, "rule"),
    (dict(domain="square", size="0.1", gradation_space="euclid"), bitemesh.InvalidInput, "gradation_space: unknown space"),
    (dict(domain="square", target_vertices=100), bitemesh.InvalidInput, "target_vertices"),
    (dict(domain="square", size="0.1", metric="iso"), bitemesh.InvalidInput, "give one metric"),
    (dict(domain="square", metric=np.ones(10)), bitemesh.InvalidInput, "background"),
    (dict(domain="square", metric=np.ones(5), background=(np.zeros((4, 2)), [[0, 1, 2]])), bitemesh.InvalidInput, "metric"),
    (dict(domain="square", metric=np.ones(3), background=([[0, 0], [1, 0], [0, 1]], [[0, 1, 5]])), bitemesh.InvalidInput,
     "triangle 0"),
])
def test_bad_input_raises_a_clear_exception(kwargs, error, message):
    with pytest.raises(error, match=message.replace("(", r"\(").replace("+", r"\+")):
        bitemesh.mesh(**kwargs)


def test_errors_are_subclasses_of_error():
    for e in (bitemesh.InvalidInput, bitemesh.InvalidDomain, bitemesh.InvalidMetric, bitemesh.BudgetExceeded,
              bitemesh.InternalError):
        assert issubclass(e, bitemesh.Error)
    assert issubclass(bitemesh.InvalidInput, ValueError) and issubclass(bitemesh.BudgetExceeded, bitemesh.InvalidInput)


def test_bad_files_name_the_file(tmp_path):
    bad = tmp_path / "bad.mesh"
    bad.write_text("MeshVersionFormatted 2\nDimension 2\nVertices\n3\n0 0 0\n1 0\n")
    with pytest.raises(bitemesh.InvalidInput, match="bad.mesh"):
        bitemesh.mesh(bad)
    m = bitemesh.mesh("square", size="0.2")
    with pytest.raises(bitemesh.InvalidInput, match="unknown output format"):
        m.write(tmp_path / "out.xyz")
    (tmp_path / "keep.mesh").write_text("mine")
    with pytest.raises(FileExistsError):
        m.write(tmp_path / "keep.mesh", overwrite=False)
    assert (tmp_path / "keep.mesh").read_text() == "mine"


def test_every_argument_is_documented_and_the_defaults_are_the_cli_s():
    doc = bitemesh.mesh.__doc__
    for name in inspect.signature(bitemesh.mesh).parameters:
        assert name in doc, name
    for f in (bitemesh.quality, bitemesh.transfer, bitemesh.Mesh.write):
        for name in list(inspect.signature(f).parameters)[1:]:
            assert name in f.__doc__, (f.__name__, name)
    params = inspect.signature(bitemesh.mesh).parameters
    for key, value in bitemesh._core.defaults().items():
        assert params[key].default == value, key
        assert bitemesh.DEFAULTS[key] == value, key
    for key, value in bitemesh.DEFAULTS.items():
        assert params[key].default == value, key
    stubs = os.path.join(os.path.dirname(bitemesh.__file__), "__init__.pyi")
    text = open(stubs).read()
    for name in params:
        assert name + ":" in text, name


def test_quality_of_another_mesh_against_a_callable_and_a_preset(cli, tmp_path):
    m = bitemesh.mesh("square", metric=aniso)
    q = bitemesh.quality(m.points, m.triangles, aniso)
    assert q["edges_in_range"] == m.report["quality"]["edges_in_range"]
    np.testing.assert_array_equal(q["element_quality"], m.quality)
    # A preset, judged as bitemesh quality judges it.
    m.write(tmp_path / "a.mesh")
    run_cli(cli, "quality", tmp_path / "a.mesh", "--metric", "aniso", "--domain", "square", "--report", tmp_path / "q.json")
    import json
    theirs = json.load(open(tmp_path / "q.json"))
    mine = bitemesh.quality(m.points, m.triangles, "aniso", domain="square")
    for k in ("edges_in_range", "q_min", "q_mean", "ideal_triangles"):
        assert mine[k] == theirs[k], k
