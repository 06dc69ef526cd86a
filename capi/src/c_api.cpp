// SPDX-License-Identifier: BSD-3-Clause
// The C API (bitemesh.h): thin wrappers that turn exceptions into status codes and messages.
#include "bitemesh/bitemesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/fields/transfer.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/inputs.hpp"
#include "bitemesh/core/version.hpp"
#include "bitemesh/core/vertex_target.hpp"
#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/core/io/poly_io.hpp"
#include "bitemesh/parallel/generate.hpp"

struct bitemesh_context {
  std::string error;
};
struct bitemesh_domain {
  bitemesh::Domain domain;
};
struct bitemesh_metric {
  std::unique_ptr<bitemesh::MetricField> field;
};
struct bitemesh_mesh {
  bitemesh::Result result;
};

namespace {

// Runs f, mapping every exception to a status and a message in ctx.
template <class F>
bitemesh_status guarded(bitemesh_context* ctx, F&& f) {
  if (!ctx) return BITEMESH_BAD_ARGUMENT;
  ctx->error.clear();
  try {
    f();
    return BITEMESH_OK;
  } catch (...) {
    // error.hpp's classification, as the command line's exit codes: the same numbers.
    const bitemesh::Failure failure = bitemesh::classify(std::current_exception());
    ctx->error = bitemesh::user_message(failure);
    return static_cast<bitemesh_status>(bitemesh::exit_code(failure.kind));
  }
}

bitemesh_status bad_argument(bitemesh_context* ctx, const char* what) {
  if (ctx) ctx->error = what;
  return BITEMESH_BAD_ARGUMENT;
}

// A field from a C callback.
class CallbackField final : public bitemesh::MetricField {
 public:
  CallbackField(bitemesh_metric_fn fn, void* user) : fn_(fn), user_(user) {}
  bitemesh::Metric at(const bitemesh::Vec2& p) const override {
    double m[3] = {std::nan(""), 0.0, std::nan("")};
    fn_(user_, p.x(), p.y(), m);
    return bitemesh::metric_from_components(m[0], m[1], m[2], {{}, 0, "metric callback"});
  }
  std::string describe() const override { return "C callback"; }

 private:
  bitemesh_metric_fn fn_;
  void* user_;
};

// A triangle mesh from the C arrays. \throws InvalidInput naming the triangle with an index out of range.
bitemesh::Mesh mesh_of_arrays(const double* xy, size_t n_vertices, const uint32_t* triangles, size_t n_triangles,
                              const char* source) {
  bitemesh::Mesh m;
  m.source = source;
  for (size_t i = 0; i < n_vertices; ++i) m.vertices.emplace_back(xy[2 * i], xy[2 * i + 1]);
  m.vertex_refs.assign(n_vertices, 0);
  for (size_t t = 0; t < n_triangles; ++t) {
    for (int k = 0; k < 3; ++k)
      if (triangles[3 * t + k] >= n_vertices)
        throw bitemesh::InvalidInput("vertex index out of range", {m.source, 0, "triangle " + std::to_string(t)});
    m.t2v.push_back({triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]});
  }
  m.triangle_refs.assign(n_triangles, 0);
  return m;
}


}  // namespace

extern "C" {

const char* bitemesh_version(void) { return bitemesh::version(); }

bitemesh_context* bitemesh_context_new(void) { return new (std::nothrow) bitemesh_context(); }
void bitemesh_context_free(bitemesh_context* ctx) { delete ctx; }
const char* bitemesh_context_error(const bitemesh_context* ctx) { return ctx ? ctx->error.c_str() : "no context"; }

bitemesh_status bitemesh_domain_new(bitemesh_context* ctx, const double* xy, size_t n_vertices, const uint32_t* segments,
                                    size_t n_segments, const int* segment_markers, const double* holes, size_t n_holes,
                                    bitemesh_domain** out) {
  if (!out || !xy || !segments || (n_holes > 0 && !holes)) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  return guarded(ctx, [&] {
    auto d = std::make_unique<bitemesh_domain>();
    d->domain.source = "C API domain";
    for (size_t i = 0; i < n_vertices; ++i) d->domain.vertices.emplace_back(xy[2 * i], xy[2 * i + 1]);
    d->domain.vertex_markers.assign(n_vertices, 1);
    for (size_t s = 0; s < n_segments; ++s) {
      d->domain.segments.push_back({segments[2 * s], segments[2 * s + 1]});
      d->domain.segment_markers.push_back(segment_markers ? segment_markers[s] : 1);
    }
    for (size_t h = 0; h < n_holes; ++h) d->domain.holes.emplace_back(holes[2 * h], holes[2 * h + 1]);
    bitemesh::validate_domain(d->domain);
    *out = d.release();
  });
}

bitemesh_status bitemesh_domain_builtin(bitemesh_context* ctx, const char* name, bitemesh_domain** out) {
  if (!out || !name) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  return guarded(ctx, [&] { *out = new bitemesh_domain{bitemesh::builtin_domain(name)}; });
}

bitemesh_status bitemesh_domain_read(bitemesh_context* ctx, const char* path, bitemesh_domain** out) {
  if (!out || !path) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  return guarded(ctx, [&] {
    bitemesh::Domain d = bitemesh::load_domain(path);
    bitemesh::validate_domain(d);
    *out = new bitemesh_domain{std::move(d)};
  });
}

void bitemesh_domain_free(bitemesh_domain* domain) { delete domain; }

bitemesh_status bitemesh_metric_preset(bitemesh_context* ctx, const char* name, const bitemesh_domain* domain,
                                       bitemesh_metric** out) {
  if (!out || !name || !domain) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  return guarded(ctx, [&] { *out = new bitemesh_metric{bitemesh::builtin_metric(name, domain->domain)}; });
}

bitemesh_status bitemesh_metric_expression(bitemesh_context* ctx, const char* h1, const char* h2, const char* theta,
                                           bitemesh_metric** out) {
  if (!out || !h1 || !h2) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  return guarded(ctx, [&] {
    *out = new bitemesh_metric{std::make_unique<bitemesh::ExpressionField>(bitemesh::ExpressionField::Form::kSizes, h1, h2,
                                                                            theta ? theta : "0")};
  });
}

bitemesh_status bitemesh_metric_callback(bitemesh_context* ctx, bitemesh_metric_fn fn, void* user, bitemesh_metric** out) {
  if (!out || !fn) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  return guarded(ctx, [&] { *out = new bitemesh_metric{std::make_unique<CallbackField>(fn, user)}; });
}

bitemesh_status bitemesh_metric_background(bitemesh_context* ctx, const double* xy, size_t n_vertices,
                                           const uint32_t* triangles, size_t n_triangles, const double* metrics,
                                           bitemesh_metric** out) {
  if (!out || !xy || !triangles || !metrics) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  return guarded(ctx, [&] {
    bitemesh::Mesh bg = mesh_of_arrays(xy, n_vertices, triangles, n_triangles, "C API background");
    std::vector<bitemesh::Metric> m;
    for (size_t i = 0; i < n_vertices; ++i)
      m.push_back(bitemesh::metric_from_components(metrics[3 * i], metrics[3 * i + 1], metrics[3 * i + 2],
                                                   {bg.source, 0, "metric at vertex " + std::to_string(i)}));
    *out = new bitemesh_metric{std::make_unique<bitemesh::BackgroundMeshField>(std::move(bg), std::move(m))};
  });
}

bitemesh_status bitemesh_transfer(bitemesh_context* ctx, const double* xy, size_t n_vertices, const uint32_t* triangles,
                                  size_t n_triangles, const double* values, size_t width, const double* points,
                                  size_t n_points, double* out) {
  if (!xy || !triangles || !values || (n_points > 0 && (!points || !out))) return bad_argument(ctx, "a required pointer is NULL");
  return guarded(ctx, [&] {
    const bitemesh::Mesh from = mesh_of_arrays(xy, n_vertices, triangles, n_triangles, "C API transfer mesh");
    std::vector<bitemesh::Vec2> p;
    p.reserve(n_points);
    for (size_t i = 0; i < n_points; ++i) p.emplace_back(points[2 * i], points[2 * i + 1]);
    const std::vector<double> v = bitemesh::transfer_p1(from, std::span<const double>(values, n_vertices * width), width, p);
    std::copy(v.begin(), v.end(), out);
  });
}

void bitemesh_metric_free(bitemesh_metric* metric) { delete metric; }

void bitemesh_options_default(bitemesh_options* o) {
  if (!o) return;
  const bitemesh::Options d;
  o->c_b = d.bite.c_b;
  o->rho = d.triangulation.flips.rho;
  o->hgrad = 1.0 + d.spacing.alpha;
  o->hmin = d.spacing.hmin;
  o->hmax = 0.0;
  o->max_anisotropy = d.spacing.max_anisotropy;
  o->max_vertices = d.spacing.max_vertices;
  o->threads = bitemesh::parallel::ParallelOptions{}.threads;
  o->keep_boundary = d.prepare.merge_collinear || d.prepare.resample_curves ? 0 : 1;
  o->target_vertices = 0.0;
}

bitemesh_status bitemesh_generate(bitemesh_context* ctx, const bitemesh_domain* domain, const bitemesh_metric* metric,
                                  const bitemesh_options* options, bitemesh_mesh** out) {
  if (!out || !domain) return bad_argument(ctx, "a required pointer is NULL");
  *out = nullptr;
  bitemesh_options c;
  bitemesh_options_default(&c);
  if (options) c = *options;
  if (!(c.hgrad == 0.0 || c.hgrad >= 1.0) || c.threads < 0 || !(c.hmax >= 0.0))
    return bad_argument(ctx, "options: hgrad must be 0 or >= 1, threads >= 0, hmax >= 0");
  if (!(c.target_vertices >= 0.0) || (c.target_vertices > 0.0 && !metric))
    return bad_argument(ctx, "options: target_vertices must be >= 0, and a target count needs a metric");
  return guarded(ctx, [&] {
    bitemesh::Options o;
    o.bite.c_b = c.c_b;
    o.triangulation.flips.rho = c.rho;
    o.spacing.alpha = bitemesh::alpha_of_hgrad(c.hgrad, "options: hgrad");
    o.spacing.hmin = c.hmin;
    o.spacing.hmax = bitemesh::hmax_of(c.hmax);
    o.spacing.max_anisotropy = c.max_anisotropy;
    o.spacing.max_vertices = c.max_vertices;
    bitemesh::parallel::ParallelOptions po;
    po.threads = c.threads;
    if (c.keep_boundary) o.prepare.merge_collinear = o.prepare.resample_curves = false;
    auto m = std::make_unique<bitemesh_mesh>();
    // The parallel pipeline, as the command line runs it: large inputs are cut into subregions
    // meshed on `threads` threads (the mesh is the same for any count), small ones go to core's
    // sequential generate().
    const bitemesh::MetricField* field = metric ? metric->field.get() : nullptr;
    if (c.target_vertices > 0.0)
      m->result = bitemesh::generate_to_vertex_count(*field, {c.target_vertices}, [&](const bitemesh::MetricField& f) {
        return bitemesh::parallel::generate(domain->domain, &f, o, po);
      });
    else
      m->result = bitemesh::parallel::generate(domain->domain, field, o, po);
    *out = m.release();
  });
}

size_t bitemesh_mesh_vertex_count(const bitemesh_mesh* m) { return m ? m->result.mesh.vertices.size() : 0; }
size_t bitemesh_mesh_triangle_count(const bitemesh_mesh* m) { return m ? m->result.mesh.t2v.size() : 0; }
size_t bitemesh_mesh_edge_count(const bitemesh_mesh* m) { return m ? m->result.mesh.e2v.size() : 0; }

void bitemesh_mesh_vertices(const bitemesh_mesh* m, double* xy) {
  if (!m || !xy) return;
  for (const auto& v : m->result.mesh.vertices) *xy++ = v.x(), *xy++ = v.y();
}

void bitemesh_mesh_triangles(const bitemesh_mesh* m, uint32_t* t) {
  if (!m || !t) return;
  for (const auto& tri : m->result.mesh.t2v) *t++ = tri[0], *t++ = tri[1], *t++ = tri[2];
}

void bitemesh_mesh_edges(const bitemesh_mesh* m, uint32_t* e, int* refs) {
  if (!m) return;
  const auto& mesh = m->result.mesh;
  for (std::size_t i = 0; i < mesh.e2v.size(); ++i) {
    if (e) *e++ = mesh.e2v[i][0], *e++ = mesh.e2v[i][1];
    if (refs) *refs++ = i < mesh.edge_refs.size() ? mesh.edge_refs[i] : 0;
  }
}

namespace {

void copy_quality(const bitemesh_mesh* m, const bitemesh::QualityReport& r, bitemesh_quality* q) {
  q->edges_in_range = r.edges_in_range;
  q->q_min = r.q_min;
  q->q_mean = r.q_mean;
  q->length_min = r.length_min;
  q->length_max = r.length_max;
  q->length_mean = r.length_mean;
  q->seconds = m->result.timings.total;
}

}  // namespace

void bitemesh_mesh_quality(const bitemesh_mesh* m, bitemesh_quality* q) {
  if (m && q) copy_quality(m, m->result.quality, q);
}

void bitemesh_mesh_spacing_quality(const bitemesh_mesh* m, bitemesh_quality* q) {
  if (m && q) copy_quality(m, m->result.spacing_quality, q);
}

bitemesh_status bitemesh_mesh_write(bitemesh_context* ctx, const bitemesh_mesh* m, const char* path) {
  if (!m || !path) return bad_argument(ctx, "a required pointer is NULL");
  return guarded(ctx, [&] {
    bitemesh::CellFields fields;
    fields["quality"] = m->result.quality.quality;
    bitemesh::write_mesh(m->result.mesh, path, fields);
  });
}

void bitemesh_mesh_free(bitemesh_mesh* m) { delete m; }

}  // extern "C"
