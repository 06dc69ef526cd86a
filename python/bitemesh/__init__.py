# SPDX-License-Identifier: BSD-3-Clause
"""bitemesh: anisotropic triangle meshes of 2D domains by ellipse biting.

    import bitemesh
    m = bitemesh.mesh("naca0012", metric="wall")
    m.points, m.triangles          # NumPy arrays
    m.report["quality"]["q_min"]   # the quality report, as `bitemesh mesh --report` writes it
    m.write("naca.msh")

The functions are a thin shell over the same library calls as the command line: for the same
inputs and options `bitemesh.mesh(...)` gives the mesh that `bitemesh mesh ...` writes, byte for
byte. The options have the command line's names (with _ for -) and defaults.
"""
import json as _json
import math as _math
import os as _os

import numpy as _np

from . import _core
from ._core import (BudgetExceeded, Error, InternalError, InvalidDomain, InvalidInput,  # noqa: F401
                    InvalidMetric)

__version__ = _core.__version__
__all__ = ["mesh", "quality", "transfer", "Mesh", "Error", "InvalidInput", "InvalidDomain", "InvalidMetric",
           "BudgetExceeded", "InternalError", "DEFAULTS", "__version__"]

#: The defaults of the options, as the command line has them (bitemesh mesh --help).
DEFAULTS = dict(hmin=0.0, hmax=None, hgrad=1.3, gradation_space="physical", threads=0, parts=0, c_b=0.93, c_uniform=0.98, uniform_tolerance=0.05,
                rule="layer", rho=1.0 - 1e-9, max_vertices=1e8, max_anisotropy=1e4, collapse=0.8, keep_boundary=False,
                ar=45.0, hausd=None, pregrade=False, hessian_error=0.01)


class Mesh:
    """A mesh made by :func:`mesh`.

    Attributes (NumPy arrays, read-only views of the mesh, no copy):
        points         (n, 2) float64 vertex coordinates
        triangles      (t, 3) int32 vertex indices, counter-clockwise
        edges          (e, 2) int32 boundary and interface edges
        edge_refs      (e,) int32 their references (the input segments' markers)
        triangle_refs  (t,) int32 region references
        quality        (t,) float64 element quality Q against the metric you gave (1: equilateral in it)
        nonconformity  (t,) float64 Def 5.3 nonconformity of each triangle
        report         dict: the JSON report of `bitemesh mesh --report` (counts, timings, quality)
    """

    def __init__(self, run):
        self._run = run
        self._report = None

    points = property(lambda self: self._run.points)
    triangles = property(lambda self: self._run.triangles)
    edges = property(lambda self: self._run.edges)
    edge_refs = property(lambda self: self._run.edge_refs)
    triangle_refs = property(lambda self: self._run.triangle_refs)
    quality = property(lambda self: self._run.quality)
    nonconformity = property(lambda self: self._run.nonconformity)

    @property
    def report(self):
        if self._report is None:
            self._report = _json.loads(self._run.report_json())
        return self._report

    def __repr__(self):
        q = self.report["quality"]
        return ("<bitemesh.Mesh: %d vertices, %d triangles, %.1f %% of edges in range, Q mean %.3f, min %.3f>"
                % (len(self.points), len(self.triangles), 100 * q["edges_in_range"], q["q_mean"], q["q_min"]))

    def write(self, path, *, mesh_version=2, msh_binary=False, svg_window=None, overwrite=True):
        """Writes the mesh to path; the format follows the extension: .mesh, .meshb (Medit), .msh (Gmsh
        4.1), .vtu, .node (with .ele), .svg (coloured by Q). The cell data quality and nonconformity
        go along where the format has cell data. mesh_version: MeshVersionFormatted of .mesh (1, 2)
        and .meshb (1 to 4); msh_binary: .msh with binary data; svg_window: (x0, x1, y0, y1) drawn by
        an .svg; overwrite=False refuses an existing file (FileExistsError). The file is written
        whole or not at all (a temporary file renamed)."""
        path = _os.fspath(path)
        if not overwrite and _os.path.exists(path):
            raise FileExistsError(path)
        self._run.write(path, int(mesh_version), bool(msh_binary), list(svg_window or []))

    def to_meshio(self):
        """A meshio.Mesh (Debian's python3-meshio) with Q, nonconformity and the references as cell data."""
        import meshio
        return meshio.Mesh(_np.array(self.points), [("triangle", _np.array(self.triangles))],
                           cell_data={"quality": [_np.array(self.quality)],
                                      "nonconformity": [_np.array(self.nonconformity)],
                                      "ref": [_np.array(self.triangle_refs)]})


def _background_arrays(background):
    """(points, triangles) of a background given as a Mesh, a meshio.Mesh or a (points, triangles) pair."""
    if isinstance(background, Mesh):
        return background.points, background.triangles
    if hasattr(background, "points") and hasattr(background, "cells_dict"):  # meshio
        return _np.asarray(background.points)[:, :2], background.cells_dict["triangle"]
    try:
        points, triangles = background
    except (TypeError, ValueError):
        raise InvalidInput("background: give a path, a bitemesh.Mesh, a meshio.Mesh or a (points, triangles) pair") from None
    return points, triangles


def _is_path(x):
    return isinstance(x, (str, bytes, _os.PathLike))


def _field(metric, background=None, domain_spec=None, domain_arrays=None):
    """A _core.Field for a metric given as a callable, arrays at a background's vertices or a preset."""
    if callable(metric):
        return _core.field_callable(metric)
    if isinstance(metric, str):
        return _core.field_preset(metric, domain_spec, domain_arrays)
    if background is None:
        raise InvalidInput("metric: values at vertices need the mesh they live on: give background=")
    points, triangles = _background_arrays(background)
    return _core.field_background(points, triangles, metric)


def mesh(domain="naca0012", metric=None, *, points=None, segments=None, holes=None, markers=None, size=None, h1=None,
         h2=None, theta="0", sol=None, sol_field=0, background=None, hessian=None, hessian_error=0.01, lp=None,
         target_vertices=None, hmin=0.0, hmax=None, hgrad=1.3, gradation_space="physical", threads=0, parts=0, c_b=0.93, c_uniform=0.98,
         uniform_tolerance=0.05, rule="layer", rho=1.0 - 1e-9, max_vertices=1e8, max_anisotropy=1e4, collapse=0.8,
         keep_boundary=False, ar=45.0, hausd=None, required_markers=(), pregrade=False, progress=None):
    """Meshes a domain for a metric by ellipse biting; returns a :class:`Mesh`.

    The domain:
        domain       a built-in name (square, rectangle, lshape, annulus, naca0012), a Triangle .poly,
                     or a mesh file (.mesh, .meshb, .msh) whose boundary is the domain. Ignored when
                     points= is given.
        points       (n, 2) float64 boundary vertices, with
        segments     (m, 2) int boundary segments (vertex indices), and optionally
        holes        (k, 2) a point inside each hole, and
        markers      (m,) int a reference per segment (default 1), kept on the mesh's edges.

    The metric (at most one; none: the geometry alone, the local feature size):
        metric       a preset name (iso, aniso, rotated, layer, front, wall); or a callable f(x, y)
                     taking NumPy arrays of a batch of points and returning an (n, 3) array of
                     m11, m12, m22 or an (n,) array of sizes, called with the GIL held, a batch at a
                     time, from any thread; or an (n, 3) or (n,) array at the vertices of background=.
        size         an isotropic size h(x, y), an expression, e.g. "0.01 + 0.1*abs(y)".
        h1, h2, theta  expressions: radius h1 along the direction theta (radians), h2 across it.
        sol          a Medit .sol (.solb) at the vertices of background= (or of a mesh domain).
        sol_field    which solution of a .sol holding several (1-based; 0: the only one that fits).
        background   the mesh a metric, a .sol or hessian= lives on: a path, a bitemesh.Mesh, a
                     meshio.Mesh or a (points, triangles) pair. Default: the domain, if it is a mesh file.
        hessian      a scalar field ((n,) array, each column of an (n, k) array one more field) at the
                     background's vertices, or a .sol path (or list of paths): mesh for the metric of
                     its recovered Hessian (several fields: their metrics intersected, Def 4.9).
        hessian_error  the P1 interpolation error the Hessian metric asks for (default 0.01).
        lp           with hessian= and target_vertices=: normalise in Lp (a number >= 1 or math.inf;
                     default 2).

    The size:
        target_vertices  mesh with this many vertices (within 2 %): the metric is scaled, and the
                     domain meshed again, until the count holds.
        hmin, hmax   smallest and largest edge length (hmax None: no bound).
        hgrad        gradation g >= 1 (Def 4.19 alpha = g - 1); "off", -1 or None: none.
        gradation_space  "physical" (Def 4.19: every radius grows by alpha times the distance) or
                     "metric" (every radius times 1 + alpha d_M, the distance in the metric: ellipses
                     keep their shape; better for thin layers of a Hessian metric) or "mixed" (each
                     radius the larger of the two; docs/adaptation.md).
        max_vertices refuse larger requests (BudgetExceeded) before the memory is taken.
        max_anisotropy  the largest ratio of an ellipse's radii.
        pregrade     with the gradation on, grade a background or Hessian metric on its own mesh
                     before sampling it (docs/adaptation.md; default off).

    The method (see bitemesh mesh --help): c_b (biting radius, Section 5.2), c_uniform and
    uniform_tolerance (the radius where the metric is locally uniform), rule ("layer" or "closest"),
    rho (of the rho-Delaunay flips, Def 4.21), collapse (edges shorter than this collapsed; 0: off).

    The boundary: keep_boundary (protect every input boundary vertex), ar (corner angle, degrees),
    hausd (largest distance between a boundary edge and the input polyline), required_markers
    (vertices with these markers are kept as corners).

    threads      threads (0: all cores); the mesh does not depend on it. parts: subregions (0: by size).
    progress     called as progress(stage, fraction) between the stages, from a thread of bitemesh's
                 with the GIL held; an exception it raises stops the run and is raised here.

    The GIL is released while meshing, so Python threads may mesh at once; Ctrl-C stops a run
    (KeyboardInterrupt). Errors are bitemesh.InvalidInput (and its subclasses InvalidDomain,
    InvalidMetric, BudgetExceeded) with the command line's messages, or bitemesh.InternalError.
    """
    spec, arrays = None, None
    if points is not None or segments is not None:
        if points is None or segments is None:
            raise InvalidInput("points and segments go together")
        arrays = (points, segments, markers, holes)
    elif holes is not None or markers is not None:
        raise InvalidInput("holes and markers go with points= and segments=")
    else:
        if not _is_path(domain):
            raise InvalidInput("domain: give a built-in name or a path (or points= and segments=)")
        spec = _os.fspath(domain)
        if isinstance(spec, bytes):
            spec = spec.decode()

    source = dict(preset="", size="", h1="", h2="", theta=str(theta), sol="", hessian=[], hessian_error=float(hessian_error),
                  sol_field=int(sol_field), background="")
    field = None
    hessian_arrays = False
    bg_path = _is_path(background)
    if bg_path:
        source["background"] = _os.fspath(background)
    named = sum(x is not None for x in (metric, size, h1 if h1 is not None else h2, sol, hessian))
    if named > 1:
        raise InvalidInput("give one metric: metric, size, h1/h2/theta, sol or hessian")
    if size is not None:
        source["size"] = str(size)
    if h1 is not None or h2 is not None:
        if h1 is None or h2 is None:
            raise InvalidInput("h1 and h2 go together")
        source["h1"], source["h2"] = str(h1), str(h2)
    if sol is not None:
        source["sol"] = _os.fspath(sol)
    if isinstance(metric, str) and arrays is None and background is None:
        source["preset"] = metric  # as the command line's --metric
    elif metric is not None:
        if bg_path and not isinstance(metric, str) and not callable(metric):
            raise InvalidInput("metric: arrays at vertices need the background as arrays; for a file give sol=")
        field = _field(metric, background, spec, arrays)
    if hessian is not None:
        if _is_path(hessian) or (isinstance(hessian, (list, tuple)) and hessian and all(_is_path(h) for h in hessian)):
            source["hessian"] = [_os.fspath(h) for h in ([hessian] if _is_path(hessian) else hessian)]
        else:
            if background is None or bg_path:
                raise InvalidInput("hessian: values at vertices need the background as arrays (background=)")
            bp, bt = _background_arrays(background)
            lp_value = 2.0 if lp is None else float(lp)
            tv = 0.0 if target_vertices is None else float(target_vertices)
            if lp is not None and tv <= 0:
                raise InvalidInput("lp normalises a Hessian metric to a vertex count: give hessian and target_vertices")
            field = _core.field_hessian(bp, bt, _np.asarray(hessian, dtype=float), float(hessian_error), tv, lp_value)
            hessian_arrays = True
    elif background is not None and not bg_path and field is None:
        raise InvalidInput("background: give the metric at its vertices (metric=) or a field for its Hessian (hessian=)")
    if hgrad is None or (isinstance(hgrad, str) and hgrad == "off"):
        hgrad = "off"
    elif isinstance(hgrad, str):
        raise InvalidInput("hgrad: give a number >= 1, or 'off'")
    if lp is not None and lp != _math.inf:
        lp = float(lp)
    options = dict(hmin=float(hmin), hmax=None if hmax is None or hmax <= 0 else float(hmax), hgrad=hgrad,
                   gradation_space=str(gradation_space),
                   threads=int(threads), parts=int(parts), c_b=float(c_b), c_uniform=float(c_uniform),
                   uniform_tolerance=float(uniform_tolerance), rule=str(rule), rho=float(rho),
                   max_vertices=float(max_vertices), max_anisotropy=float(max_anisotropy), collapse=float(collapse),
                   keep_boundary=bool(keep_boundary), ar=float(ar), hausd=None if hausd is None else float(hausd),
                   required_markers=[int(r) for r in required_markers], pregrade=bool(pregrade),
                   target_vertices=None if target_vertices is None else float(target_vertices),
                   lp=None if hessian_arrays else (None if lp is None else float(lp)), hessian_arrays=hessian_arrays)
    if progress is not None and not callable(progress):
        raise InvalidInput("progress: give a callable progress(stage, fraction)")
    return Mesh(_core.generate(spec, arrays, source, field, options, progress))


def quality(points, triangles, metric=None, *, background=None, domain=None):
    """The quality report of any triangle mesh against a metric, as `bitemesh quality` makes it.

    points (n, 2) and triangles (t, 3); metric: a callable f(x, y) as in :func:`mesh`, an (n, 3) or
    (n,) array at the mesh's own vertices (or at those of background=), or a preset name (scaled to
    domain=, a built-in name or path; default: the mesh's own bounding box as a rectangle).
    Returns a dict: the report's fields (edges_in_range, q_min, q_mean, ideal_triangles, ...) and
    the per-triangle arrays element_quality and element_nonconformity."""
    if metric is None:
        raise InvalidInput("metric: give the metric to judge the mesh against")
    if isinstance(metric, str):
        if domain is None:
            p = _np.asarray(points, dtype=float)
            if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
                raise InvalidInput("points: give an (n, 2) array of x, y")
            (x0, y0), (x1, y1) = p.min(axis=0), p.max(axis=0)
            box = _np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
            field = _core.field_preset(metric, None, (box, _np.array([[0, 1], [1, 2], [2, 3], [3, 0]]), None, None))
        else:
            field = _core.field_preset(metric, _os.fspath(domain), None)
    elif callable(metric):
        field = _core.field_callable(metric)
    else:
        field = _field(metric, background if background is not None else (points, triangles))
    return _core.quality(points, triangles, field)


def transfer(old_mesh, values, new_mesh):
    """P1 interpolation of values at the vertices of old_mesh at the vertices of new_mesh.

    old_mesh: a bitemesh.Mesh, a meshio.Mesh or a (points, triangles) pair; values: (n,) or (n, k)
    at its n vertices; new_mesh: a bitemesh.Mesh, a meshio.Mesh or an (m, 2) array of points.
    A point outside the old mesh takes the value at its nearest point. Exact on linear fields."""
    points, triangles = _background_arrays(old_mesh)
    if isinstance(new_mesh, Mesh):
        to = new_mesh.points
    elif hasattr(new_mesh, "points") and hasattr(new_mesh, "cells_dict"):
        to = _np.asarray(new_mesh.points)[:, :2]
    else:
        to = new_mesh
    return _core.transfer(points, triangles, values, to)
