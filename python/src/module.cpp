// SPDX-License-Identifier: BSD-3-Clause
// bitemesh._core: the native half of the Python module (pybind11 on NumPy). A thin shell over the
// library, as the command line and the C API are: it reads the domain and the metric with
// core/inputs.hpp where they are names or files, meshes through parallel::generate() (and
// generate_to_vertex_count()) with the command line's options, and reports with
// parallel/report.hpp. bitemesh/__init__.py turns Python's arguments into the calls below.
//
// Threads and signals: a run releases the GIL and meshes on a thread of its own while the calling
// thread waits, taking the GIL back every 50 ms only to ask Python for pending signals; on Ctrl-C
// (or an exception from the progress callback) the run stops at its next check (between stages,
// every 4096 points of every biter, BiteOptions::stop, and between a triangulation's passes,
// TriangulateOptions::stop) and the exception reaches the caller. A Python
// metric callable is called with the GIL taken, a batch of points at a time.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/fields/hessian_field.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/core/fields/transfer.hpp"
#include "bitemesh/core/inputs.hpp"
#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/core/version.hpp"
#include "bitemesh/core/vertex_target.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "bitemesh/parallel/report.hpp"

namespace py = pybind11;

namespace {

using bitemesh::InputLocation;
using bitemesh::InvalidInput;
using bitemesh::Metric;
using bitemesh::MetricField;
using bitemesh::Vec2;

template <class T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

// --- Exceptions ---------------------------------------------------------------------------------

// bitemesh.Error and its subclasses, made once at import (InvalidInput is also a ValueError).
struct ExceptionTypes {
  PyObject *error = nullptr, *invalid_input = nullptr, *invalid_domain = nullptr, *invalid_metric = nullptr,
           *budget = nullptr, *internal = nullptr;
};
ExceptionTypes exception_types;

PyObject* new_exception(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string full = std::string("bitemesh.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));  // the module holds the reference
  return type;
}

// Sets the Python error for the failure error.hpp classified: the same message as the command line's.
void raise_failure(const bitemesh::Failure& f) {
  using bitemesh::ErrorKind;
  PyObject* type = exception_types.error;
  switch (f.kind) {
    case ErrorKind::kInvalidInput: type = exception_types.invalid_input; break;
    case ErrorKind::kInvalidDomain: type = exception_types.invalid_domain; break;
    case ErrorKind::kInvalidMetric: type = exception_types.invalid_metric; break;
    case ErrorKind::kBudget: type = exception_types.budget; break;
    case ErrorKind::kMemory: type = PyExc_MemoryError; break;
    case ErrorKind::kInternal:
    case ErrorKind::kOther: type = exception_types.internal; break;
    default: break;
  }
  PyErr_SetString(type, bitemesh::user_message(f).c_str());
}

// A Python error taken out of the interpreter, to raise again on the calling thread.
struct PendingError {
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
  void fetch() { PyErr_Fetch(&type, &value, &trace); }  // the GIL held
  bool set() const { return type != nullptr; }
  [[noreturn]] void raise() {  // the GIL held
    PyErr_Restore(type, value, trace);
    type = value = trace = nullptr;
    throw py::error_already_set();
  }
};

// Runs work(stop) on a thread of its own with the GIL released; the calling thread checks Python's
// signals meanwhile and sets `stop` on one. work() is to throw bitemesh::Cancelled when it sees `stop`
// (the biter does, BiteOptions::stop), and the Python error that set it is raised instead.
// Rethrows work()'s exception, or raises the signal's (or `pending`'s) Python error. The GIL held.
template <class Work>
void run_released(Work&& work, std::atomic<bool>& stop, PendingError& pending) {
  std::exception_ptr failure;
  {
    py::gil_scoped_release released;
    std::mutex mutex;
    std::condition_variable cv;
    bool done = false;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      done = true;
      cv.notify_one();
    });
    std::unique_lock<std::mutex> lock(mutex);
    while (!done) {
      cv.wait_for(lock, std::chrono::milliseconds(50));
      if (done || stop.load()) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {  // KeyboardInterrupt from Ctrl-C, or what a handler raised
          if (!pending.set()) pending.fetch();
          PyErr_Clear();
          stop = true;
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (pending.set()) pending.raise();
  if (failure) std::rethrow_exception(failure);
}

// --- Metric fields from Python -------------------------------------------------------------------

// A field a callable f(x, y) gives: NumPy arrays of the batch's coordinates in, an (n, 3) array of
// m11 m12 m22 or an (n,) array of sizes out. Called a batch at a time, the GIL taken.
class CallableField final : public MetricField {
 public:
  explicit CallableField(py::object f) : f_(std::move(f)) {}
  ~CallableField() override {
    py::gil_scoped_acquire gil;
    f_ = py::object();
  }
  CallableField(const CallableField&) = delete;
  CallableField& operator=(const CallableField&) = delete;

  Metric at(const Vec2& p) const override {
    Metric m;
    at_many(std::span<const Vec2>(&p, 1), std::span<Metric>(&m, 1));
    return m;
  }

  void at_many(std::span<const Vec2> points, std::span<Metric> out) const override {
    const py::ssize_t n = static_cast<py::ssize_t>(points.size());
    py::gil_scoped_acquire gil;
    try {
      Array<double> x(n), y(n);
      double* px = x.mutable_data();
      double* py_ = y.mutable_data();
      for (py::ssize_t i = 0; i < n; ++i) px[i] = points[i].x(), py_[i] = points[i].y();
      const py::object returned = f_(x, y);
      const Array<double> a = Array<double>::ensure(returned);
      if (!a) throw InvalidInput("returned " + type_name(returned) + ", not an array", where());
      if (a.ndim() == 1 && a.shape(0) == n) {
        for (py::ssize_t i = 0; i < n; ++i) {
          const double h = a.at(i);
          if (!(h > 0.0) || !std::isfinite(h))
            throw bitemesh::InvalidMetric("size " + std::to_string(h) + " is not a positive length",
                                          where_at(points[static_cast<std::size_t>(i)]));
          out[static_cast<std::size_t>(i)] = valid(bitemesh::Metric{{1.0 / (h * h), 0.0}, {0.0, 1.0 / (h * h)}},
                                                   points[static_cast<std::size_t>(i)]);
        }
      } else if (a.ndim() == 2 && a.shape(0) == n && a.shape(1) == 3) {
        for (py::ssize_t i = 0; i < n; ++i)
          out[static_cast<std::size_t>(i)] = valid(bitemesh::Metric{{a.at(i, 0), a.at(i, 1)}, {a.at(i, 1), a.at(i, 2)}},
                                                   points[static_cast<std::size_t>(i)]);
      } else {
        throw InvalidInput("returned an array of shape " + shape_of(a) + " for " + std::to_string(n) +
                               " points: give (n, 3) arrays of m11, m12, m22 or (n,) arrays of sizes",
                           where());
      }
    } catch (py::error_already_set& e) {
      throw InvalidInput(std::string("raised ") + e.what(), where());
    }
  }

  std::string describe() const override { return "Python callable"; }

 private:
  static InputLocation where() { return {{}, 0, "the metric callable"}; }
  // m, validated; the location (a string) is built on the error path only, not per point.
  static const Metric& valid(const Metric& m, const Vec2& p) {
    if (!bitemesh::is_valid_metric(m)) bitemesh::validate_metric(m, where_at(p));
    return m;
  }
  static InputLocation where_at(const Vec2& p) {
    return {{}, 0, "the metric callable at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")"};
  }
  static std::string type_name(const py::handle& h) { return py::str(py::type::of(h).attr("__name__")).cast<std::string>(); }
  static std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }
  py::object f_;
};

// Checks that `a` is (rows, cols) (cols 0: one-dimensional) and finite. \throws InvalidInput naming `what`.
template <class T>
void check_shape(const Array<T>& a, py::ssize_t rows, py::ssize_t cols, const std::string& what, const std::string& form) {
  const bool ok = cols == 0 ? a.ndim() == 1 : (a.ndim() == 2 && a.shape(1) == cols);
  if (!ok || (rows >= 0 && a.shape(0) != rows))
    throw InvalidInput("has the wrong shape: give " + form, {{}, 0, what});
  if constexpr (std::is_floating_point_v<T>) {
    const T* p = a.data();
    for (py::ssize_t i = 0; i < a.size(); ++i)
      if (!std::isfinite(p[i]))
        throw InvalidInput("value " + std::to_string(i) + " is not finite", {{}, 0, what});
  }
}

// A triangle mesh from (n, 2) points and (t, 3) triangles. \throws InvalidInput naming the index out of range.
bitemesh::Mesh mesh_of_arrays(const Array<double>& points, const Array<std::int64_t>& triangles, const std::string& what) {
  check_shape(points, -1, 2, what + " points", "an (n, 2) array of x, y");
  check_shape(triangles, -1, 3, what + " triangles", "a (t, 3) array of vertex indices");
  bitemesh::Mesh m;
  m.source = what;
  const py::ssize_t n = points.shape(0);
  m.vertices.reserve(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) m.vertices.emplace_back(points.at(i, 0), points.at(i, 1));
  m.vertex_refs.assign(static_cast<std::size_t>(n), 0);
  for (py::ssize_t t = 0; t < triangles.shape(0); ++t) {
    std::array<std::uint32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const std::int64_t v = triangles.at(t, k);
      if (v < 0 || v >= n)
        throw InvalidInput("vertex index " + std::to_string(v) + " out of range [0, " + std::to_string(n) + ")",
                           {{}, 0, what + " triangle " + std::to_string(t)});
      tri[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(v);
    }
    m.t2v.push_back(tri);
  }
  m.triangle_refs.assign(m.t2v.size(), 0);
  return m;
}

// Metrics from an (n, 3) array of m11 m12 m22 or an (n,) array of sizes, one per vertex.
std::vector<Metric> metrics_of_array(const Array<double>& values, py::ssize_t n, const std::string& what) {
  // The location is built on the error path only (as core's .sol reader does).
  auto where = [&](py::ssize_t i) { return InputLocation{{}, 0, what + " at vertex " + std::to_string(i)}; };
  std::vector<Metric> m;
  m.reserve(static_cast<std::size_t>(n));
  if (values.ndim() == 1) {
    check_shape(values, n, 0, what, "(n,) sizes or (n, 3) m11, m12, m22 at the n background vertices");
    for (py::ssize_t i = 0; i < n; ++i) {
      const double h = values.at(i);
      if (!(h > 0.0)) throw bitemesh::InvalidMetric("size " + std::to_string(h) + " is not a positive length", where(i));
      m.push_back(Metric{{1.0 / (h * h), 0.0}, {0.0, 1.0 / (h * h)}});
      if (!bitemesh::is_valid_metric(m.back())) bitemesh::validate_metric(m.back(), where(i));
    }
  } else {
    check_shape(values, n, 3, what, "(n,) sizes or (n, 3) m11, m12, m22 at the n background vertices");
    for (py::ssize_t i = 0; i < n; ++i) {
      m.push_back(Metric{{values.at(i, 0), values.at(i, 1)}, {values.at(i, 1), values.at(i, 2)}});
      if (!bitemesh::is_valid_metric(m.back())) bitemesh::validate_metric(m.back(), where(i));
    }
  }
  return m;
}

// A metric field for Python: the library's field and what it reads from (kept alive by it).
struct Field {
  std::shared_ptr<MetricField> field;
};

// Translates the library's exceptions, for the calls made outside run_released().
template <class F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const py::error_already_set&) {
    throw;
  } catch (const bitemesh::Error&) {
    raise_failure(bitemesh::classify(std::current_exception()));
    throw py::error_already_set();
  } catch (const std::bad_alloc&) {
    raise_failure(bitemesh::classify(std::current_exception()));
    throw py::error_already_set();
  }
}

// --- Meshing --------------------------------------------------------------------------------------

// A finished run: the library's result and what the reports and the writers need of the request.
struct Run {
  bitemesh::Result result;
  bitemesh::parallel::ParallelReport parallel;
  std::string domain_source, metric_name;
  std::optional<bitemesh::parallel::TargetSummary> target;
};

template <class T>
T option(const py::dict& o, const char* key) {
  if (!o.contains(key)) throw bitemesh::InternalError(std::string("the Python layer passed no option ") + key);
  return o[key].cast<T>();
}

// The options of `bitemesh mesh`, by their Python names, checked as the command line checks them.
void translate(const py::dict& o, bitemesh::Options& opt, bitemesh::parallel::ParallelOptions& po) {
  opt.spacing.hmin = option<double>(o, "hmin");
  opt.spacing.hmax = o["hmax"].is_none() ? std::numeric_limits<double>::infinity() : option<double>(o, "hmax");
  const py::object hgrad = o["hgrad"];
  double g = -1.0;
  if (!hgrad.is_none() && !(py::isinstance<py::str>(hgrad) && hgrad.cast<std::string>() == "off")) g = hgrad.cast<double>();
  opt.spacing.alpha = bitemesh::alpha_of_hgrad(g, "hgrad");
  opt.spacing.gradation_space = bitemesh::gradation_space_of(option<std::string>(o, "gradation_space"), "gradation_space");
  opt.spacing.max_vertices = option<double>(o, "max_vertices");
  opt.spacing.max_anisotropy = option<double>(o, "max_anisotropy");
  opt.spacing.pregrade = option<bool>(o, "pregrade");
  opt.bite.c_b = option<double>(o, "c_b");
  opt.bite.c_uniform = option<double>(o, "c_uniform");
  opt.bite.uniform_tolerance = option<double>(o, "uniform_tolerance");
  opt.bite.rule = bitemesh::candidate_rule_of(option<std::string>(o, "rule"), "rule");
  opt.triangulation.flips.rho = option<double>(o, "rho");
  opt.triangulation.collapse.min_length = option<double>(o, "collapse");
  po.threads = option<int>(o, "threads");
  po.partition.parts = option<int>(o, "parts");
  if (po.threads < 0) throw InvalidInput("the thread count must be >= 0 (0: all cores)", {{}, 0, "threads"});
  if (po.partition.parts < 0 || po.partition.parts > 4096)
    throw InvalidInput("the part count must be in [0, 4096] (0: automatic)", {{}, 0, "parts"});
  const double ar = option<double>(o, "ar");
  if (!(ar >= 0.0 && ar <= 180.0)) throw InvalidInput("give an angle in [0, 180] degrees", {{}, 0, "ar"});
  opt.prepare.curves.feature_angle = ar * M_PI / 180.0;
  if (option<bool>(o, "keep_boundary")) opt.prepare.merge_collinear = opt.prepare.resample_curves = false;
  if (!o["hausd"].is_none()) {
    opt.prepare.curves.hausdorff = option<double>(o, "hausd");
    if (!(opt.prepare.curves.hausdorff > 0.0 && std::isfinite(opt.prepare.curves.hausdorff)))
      throw InvalidInput("the Hausdorff tolerance must be a positive length", {{}, 0, "hausd"});
  }
}

// The domain: a built-in name or a path (spec), or arrays (points, segments, markers, holes).
bitemesh::Domain domain_of(const py::object& spec, const py::object& arrays, bitemesh::Mesh* mesh) {
  if (!spec.is_none()) return bitemesh::load_domain(spec.cast<std::string>(), mesh);
  const py::tuple t = arrays.cast<py::tuple>();
  const Array<double> points = Array<double>::ensure(t[0]);
  const Array<std::int64_t> segments = Array<std::int64_t>::ensure(t[1]);
  if (!points || !segments) throw InvalidInput("points and segments must be numeric arrays", {{}, 0, "points"});
  check_shape(points, -1, 2, "points", "an (n, 2) array of x, y");
  check_shape(segments, -1, 2, "segments", "an (m, 2) array of vertex indices");
  bitemesh::Domain d;
  d.source = "arrays";
  const py::ssize_t n = points.shape(0), m = segments.shape(0);
  for (py::ssize_t i = 0; i < n; ++i) d.vertices.emplace_back(points.at(i, 0), points.at(i, 1));
  d.vertex_markers.assign(static_cast<std::size_t>(n), 1);
  std::optional<Array<std::int64_t>> markers;
  if (!t[2].is_none()) {
    markers = Array<std::int64_t>::ensure(t[2]);
    if (!*markers) throw InvalidInput("must be an integer array", {{}, 0, "markers"});
    check_shape(*markers, m, 0, "markers", "an (m,) array, one reference per segment");
  }
  for (py::ssize_t s = 0; s < m; ++s) {
    const std::int64_t a = segments.at(s, 0), b = segments.at(s, 1);
    if (a < 0 || a >= n || b < 0 || b >= n)
      throw bitemesh::InvalidDomain("vertex index out of range [0, " + std::to_string(n) + ")",
                                    {{}, 0, "segment " + std::to_string(s)});
    d.segments.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)});
    d.segment_markers.push_back(markers ? static_cast<int>(markers->at(s)) : 1);
  }
  if (!t[3].is_none()) {
    const Array<double> holes = Array<double>::ensure(t[3]);
    if (!holes) throw InvalidInput("must be a numeric array", {{}, 0, "holes"});
    check_shape(holes, -1, 2, "holes", "a (k, 2) array of points inside the holes");
    for (py::ssize_t h = 0; h < holes.shape(0); ++h) d.holes.emplace_back(holes.at(h, 0), holes.at(h, 1));
  }
  return d;
}

bitemesh::MetricSource source_of(const py::dict& s) {
  bitemesh::MetricSource c;
  c.preset = option<std::string>(s, "preset");
  c.size = option<std::string>(s, "size");
  c.h1 = option<std::string>(s, "h1");
  c.h2 = option<std::string>(s, "h2");
  c.theta = option<std::string>(s, "theta");
  c.sol = option<std::string>(s, "sol");
  c.hessian = option<std::vector<std::string>>(s, "hessian");
  c.hessian_error = option<double>(s, "hessian_error");
  c.sol_field = option<int>(s, "sol_field");
  c.background = option<std::string>(s, "background");
  return c;
}

// bitemesh.mesh(): see __init__.py. `field` (a Field) or `source` (names and files) gives the metric.
std::unique_ptr<Run> generate(const py::object& spec, const py::object& arrays, const py::dict& source,
                              const py::object& field, const py::dict& options, const py::object& progress) {
  auto run = std::make_unique<Run>();
  bitemesh::Options opt;
  bitemesh::parallel::ParallelOptions po;
  bitemesh::Domain domain;
  std::shared_ptr<MetricField> metric;
  double target_vertices = 0.0;
  guarded([&] {
    translate(options, opt, po);
    bitemesh::MetricSource src = source_of(source);
    const py::object tv = options["target_vertices"];
    if (!tv.is_none()) {
      target_vertices = tv.cast<double>();
      if (!(target_vertices >= 1.0 && std::isfinite(target_vertices)))
        throw InvalidInput("give a vertex count >= 1", {{}, 0, "target_vertices"});
      if (!src.hessian.empty()) src.hessian_vertices = target_vertices;
    }
    const py::object lp = options["lp"];
    if (!lp.is_none()) {
      if (src.hessian.empty() && !options["hessian_arrays"].cast<bool>())
        throw InvalidInput("lp normalises a Hessian metric to a vertex count: give hessian and target_vertices", {{}, 0, "lp"});
      src.lp = lp.cast<double>();
      if (!(src.lp >= 1.0) || std::isnan(src.lp)) throw InvalidInput("give an exponent >= 1, or inf", {{}, 0, "lp"});
      if (target_vertices <= 0.0)
        throw InvalidInput("lp normalises a Hessian metric to a vertex count: give hessian and target_vertices", {{}, 0, "lp"});
    }
    bitemesh::Mesh domain_mesh;
    domain = domain_of(spec, arrays, &domain_mesh);
    for (const int marker : option<std::vector<int>>(options, "required_markers"))
      bitemesh::require_vertices_with_marker(domain, marker);
    if (!field.is_none()) {
      metric = field.cast<Field&>().field;
    } else if (!src.preset.empty() || !src.size.empty() || !src.h1.empty() || !src.sol.empty() || !src.hessian.empty()) {
      metric = bitemesh::load_metric(src, domain, spec.is_none() ? std::string() : spec.cast<std::string>(), &domain_mesh);
    }
    if (target_vertices > 0.0 && !metric)
      throw InvalidInput("a target vertex count scales a metric: give one", {{}, 0, "target_vertices"});
  });
  run->domain_source = domain.source;

  std::atomic<bool> stop{false};
  PendingError pending;
  const bool has_progress = !progress.is_none();
  opt.bite.stop = &stop;
  opt.triangulation.stop = &stop;
  opt.progress = [&](std::string_view stage, double fraction) {
    if (stop.load()) throw bitemesh::Cancelled("stopped between stages at the caller's request");
    if (!has_progress) return;
    py::gil_scoped_acquire gil;
    try {
      progress(std::string(stage), fraction);
    } catch (py::error_already_set& e) {
      e.restore();
      if (!pending.set()) pending.fetch();
      stop = true;
      throw bitemesh::Cancelled("stopped by the progress callback");
    }
  };
  bitemesh::VertexTargetReport target;
  guarded([&] {
    run_released(
        [&] {
          auto mesh_for = [&](const MetricField* m) { return bitemesh::parallel::generate(domain, m, opt, po, &run->parallel); };
          run->result = target_vertices > 0.0
                            ? bitemesh::generate_to_vertex_count(*metric, {target_vertices},
                                                                 [&](const MetricField& m) { return mesh_for(&m); }, &target)
                            : mesh_for(metric.get());
        },
        stop, pending);
  });
  opt.progress = nullptr;  // it refers to this frame
  std::optional<bitemesh::ScaledField> scaled;
  if (metric && target.scale != 1.0) scaled.emplace(*metric, target.scale);
  const MetricField* made_for = scaled ? &*scaled : metric.get();
  run->metric_name = made_for ? made_for->describe() : "geometry only (lfs)";
  if (target_vertices > 0.0) run->target = bitemesh::parallel::TargetSummary{target_vertices, target};
  return run;
}

// Zero-copy views of the run's arrays, read-only: the arrays belong to the Run, which they keep alive.
template <class T>
py::array view(const py::object& owner, const T* data, std::vector<py::ssize_t> shape) {
  py::array a(py::dtype::of<T>(), std::move(shape), {}, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array points_of(const py::object& self) {
  const Run& r = self.cast<const Run&>();
  const auto& v = r.result.mesh.vertices;
  static_assert(sizeof(Vec2) == 2 * sizeof(double));
  return view(self, v.empty() ? nullptr : v.front().data(), {static_cast<py::ssize_t>(v.size()), 2});
}

// --- Quality and transfer --------------------------------------------------------------------------

py::dict quality_of(const Array<double>& points, const Array<std::int64_t>& triangles, const Field& metric) {
  bitemesh::QualityReport q;
  guarded([&] {
    const bitemesh::Mesh m = mesh_of_arrays(points, triangles, "mesh");
    py::gil_scoped_release released;  // a callable metric takes the GIL for its batches
    q = bitemesh::measure_quality(m.vertices, m.t2v, *metric.field);
  });
  const py::dict d = py::module_::import("json").attr("loads")(bitemesh::parallel::quality_report_json(q));
  d["element_quality"] = Array<double>(static_cast<py::ssize_t>(q.quality.size()), q.quality.data());
  d["element_nonconformity"] = Array<double>(static_cast<py::ssize_t>(q.nonconformity.size()), q.nonconformity.data());
  return d;
}

py::array transfer(const Array<double>& points, const Array<std::int64_t>& triangles, const Array<double>& values,
                   const Array<double>& to) {
  std::vector<double> out;
  std::size_t width = 1;
  guarded([&] {
    const bitemesh::Mesh from = mesh_of_arrays(points, triangles, "old mesh");
    const py::ssize_t n = points.shape(0);
    if (values.ndim() == 2) width = static_cast<std::size_t>(values.shape(1));
    check_shape(values, n, values.ndim() == 2 ? values.shape(1) : 0, "values",
                "(n,) or (n, k) values at the n vertices of the old mesh");
    if (width == 0) throw InvalidInput("has no components", {{}, 0, "values"});
    check_shape(to, -1, 2, "new points", "an (m, 2) array of x, y");
    std::vector<Vec2> p;
    p.reserve(static_cast<std::size_t>(to.shape(0)));
    for (py::ssize_t i = 0; i < to.shape(0); ++i) p.emplace_back(to.at(i, 0), to.at(i, 1));
    py::gil_scoped_release released;
    out = bitemesh::transfer_p1(from, std::span<const double>(values.data(), static_cast<std::size_t>(values.size())), width, p);
  });
  const py::ssize_t m = static_cast<py::ssize_t>(out.size() / width);
  if (values.ndim() == 1) return Array<double>(m, out.data());
  return Array<double>({m, static_cast<py::ssize_t>(width)}, out.data());
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The native half of bitemesh's Python module; use the functions of the bitemesh package.";
  m.attr("__version__") = bitemesh::version();

  {
    py::tuple base(1);
    base[0] = py::handle(PyExc_Exception);
    exception_types.error = new_exception(m, "Error", base.ptr(), "Base of every error bitemesh raises.");
    py::tuple input_bases(2);
    input_bases[0] = py::handle(exception_types.error);
    input_bases[1] = py::handle(PyExc_ValueError);
    exception_types.invalid_input = new_exception(
        m, "InvalidInput", input_bases.ptr(),
        "Input bitemesh cannot use: an array, a file, a metric or an option; the message names it and what is wrong.");
    py::tuple input(1);
    input[0] = py::handle(exception_types.invalid_input);
    exception_types.invalid_domain =
        new_exception(m, "InvalidDomain", input.ptr(), "A domain that cannot be meshed (crossing segments, no area, ...).");
    exception_types.invalid_metric =
        new_exception(m, "InvalidMetric", input.ptr(), "A metric that is not finite, symmetric and positive definite.");
    exception_types.budget = new_exception(m, "BudgetExceeded", input.ptr(),
                                           "A request larger than max_vertices allows, refused before the memory is taken.");
    py::tuple internal(2);
    internal[0] = py::handle(exception_types.error);
    internal[1] = py::handle(PyExc_RuntimeError);
    exception_types.internal =
        new_exception(m, "InternalError", internal.ptr(), "A bug in bitemesh: please report the message and the input.");
  }

  py::class_<Field>(m, "Field", "A metric field, made by the functions of this module.")
      .def("describe", [](const Field& f) { return f.field->describe(); })
      .def("at", [](const Field& f, double x, double y) {
        const Metric mm = guarded([&] { return f.field->at(Vec2(x, y)); });
        return py::make_tuple(mm(0, 0), mm(0, 1), mm(1, 1));
      });

  m.def("field_callable", [](py::object f) {
    if (!PyCallable_Check(f.ptr())) {
      raise_failure(bitemesh::classify(std::make_exception_ptr(InvalidInput("is not callable", {{}, 0, "metric"}))));
      throw py::error_already_set();
    }
    return Field{std::make_shared<CallableField>(std::move(f))};
  });
  m.def("field_preset", [](const std::string& name, const py::object& spec, const py::object& arrays) {
    return guarded([&] {
      const bitemesh::Domain d = domain_of(spec, arrays, nullptr);
      return Field{std::shared_ptr<MetricField>(bitemesh::builtin_metric(name, d))};
    });
  });
  m.def("field_background", [](const Array<double>& points, const Array<std::int64_t>& triangles, const Array<double>& values) {
    return guarded([&] {
      bitemesh::Mesh bg = mesh_of_arrays(points, triangles, "background");
      std::vector<Metric> metrics = metrics_of_array(values, points.shape(0), "metric");
      return Field{std::make_shared<bitemesh::BackgroundMeshField>(std::move(bg), std::move(metrics))};
    });
  });
  m.def("field_hessian", [](const Array<double>& points, const Array<std::int64_t>& triangles, const Array<double>& u,
                            double error, double target_vertices, double lp) {
    return guarded([&] {
      bitemesh::Mesh bg = mesh_of_arrays(points, triangles, "background");
      const py::ssize_t n = points.shape(0);
      check_shape(u, n, u.ndim() == 2 ? u.shape(1) : 0, "hessian", "(n,) or (n, k) values at the n background vertices");
      const std::size_t width = u.ndim() == 2 ? static_cast<std::size_t>(u.shape(1)) : 1;
      std::vector<std::vector<double>> fields(width, std::vector<double>(static_cast<std::size_t>(n)));
      for (std::size_t v = 0; v < static_cast<std::size_t>(n); ++v)
        for (std::size_t k = 0; k < width; ++k) fields[k][v] = u.data()[v * width + k];
      bitemesh::HessianOptions ho;
      ho.error = error;
      ho.target_vertices = target_vertices;
      ho.lp = lp;
      return Field{std::make_shared<bitemesh::HessianField>(std::move(bg), fields, ho)};
    });
  });

  py::class_<Run>(m, "Run", "A finished run: the mesh and its reports.")
      .def_property_readonly("points", &points_of)
      .def_property_readonly("triangles",
                             [](const py::object& self) {
                               const auto& t = self.cast<const Run&>().result.mesh.t2v;
                               // Indices below 2^31 (the size budget), so the uint32 triples read as int32.
                               return view(self, t.empty() ? nullptr : reinterpret_cast<const std::int32_t*>(t.data()),
                                           {static_cast<py::ssize_t>(t.size()), 3});
                             })
      .def_property_readonly("edges",
                             [](const py::object& self) {
                               const auto& e = self.cast<const Run&>().result.mesh.e2v;
                               return view(self, e.empty() ? nullptr : reinterpret_cast<const std::int32_t*>(e.data()),
                                           {static_cast<py::ssize_t>(e.size()), 2});
                             })
      .def_property_readonly("edge_refs",
                             [](const py::object& self) {
                               const auto& v = self.cast<const Run&>().result.mesh.edge_refs;
                               return view(self, v.data(), {static_cast<py::ssize_t>(v.size())});
                             })
      .def_property_readonly("triangle_refs",
                             [](const py::object& self) {
                               const auto& v = self.cast<const Run&>().result.mesh.triangle_refs;
                               return view(self, v.data(), {static_cast<py::ssize_t>(v.size())});
                             })
      .def_property_readonly("quality",
                             [](const py::object& self) {
                               const auto& v = self.cast<const Run&>().result.quality.quality;
                               return view(self, v.data(), {static_cast<py::ssize_t>(v.size())});
                             })
      .def_property_readonly("nonconformity",
                             [](const py::object& self) {
                               const auto& v = self.cast<const Run&>().result.quality.nonconformity;
                               return view(self, v.data(), {static_cast<py::ssize_t>(v.size())});
                             })
      .def("report_json",
           [](const Run& r) {
             return bitemesh::parallel::mesh_report_json(r.domain_source, r.metric_name, r.result, r.parallel,
                                                         r.target ? &*r.target : nullptr, -1);
           })
      .def(
          "write",
          [](const Run& r, const std::string& path, int mesh_version, bool msh_binary, std::vector<double> svg_window) {
            guarded([&] {
              if (mesh_version < 1 || mesh_version > 4)
                throw InvalidInput("MeshVersionFormatted is 1, 2 (.mesh and .meshb), 3 or 4 (.meshb)", {{}, 0, "mesh_version"});
              bitemesh::CellFields fields;
              fields["quality"] = r.result.quality.quality;
              fields["nonconformity"] = r.result.quality.nonconformity;
              bitemesh::WriteOptions wo;
              wo.medit_version = mesh_version;
              wo.msh_binary = msh_binary;
              wo.svg_window = std::move(svg_window);
              py::gil_scoped_release released;
              bitemesh::write_mesh(r.result.mesh, path, fields, wo);
            });
          },
          py::arg("path"), py::arg("mesh_version") = 2, py::arg("msh_binary") = false,
          py::arg("svg_window") = std::vector<double>{});

  m.def("generate", &generate);
  m.def("quality", &quality_of);
  m.def("transfer", &transfer);
  m.def("defaults", [] {
    const bitemesh::Options o;
    const bitemesh::MetricSource s;
    py::dict d;
    d["c_b"] = o.bite.c_b;
    d["c_uniform"] = o.bite.c_uniform;
    d["uniform_tolerance"] = o.bite.uniform_tolerance;
    d["rho"] = o.triangulation.flips.rho;
    d["hmin"] = o.spacing.hmin;
    d["max_vertices"] = o.spacing.max_vertices;
    d["max_anisotropy"] = o.spacing.max_anisotropy;
    d["collapse"] = o.triangulation.collapse.min_length;
    d["hessian_error"] = s.hessian_error;
    return d;
  });
}
