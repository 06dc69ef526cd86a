// SPDX-License-Identifier: BSD-3-Clause
/* The C API of bitemesh: anisotropic triangle meshes by ellipse biting, for C, Fortran (through
 * ISO_C_BINDING), Python (ctypes) and any language that can call C.
 *
 * Conventions:
 * - Objects are opaque handles, created by *_new / *_builtin / *_read functions and released by the
 *   matching *_free (which accept NULL).
 * - Every function that can fail returns a bitemesh_status. The message of the last failure is kept
 *   in the bitemesh_context passed to the call (one context per thread: there is no global state),
 *   and read with bitemesh_context_error.
 * - Arrays are in and out as flat arrays: points as x0 y0 x1 y1 ..., triangles as three 0-based
 *   vertex indices each (counter-clockwise), metrics as m11 m12 m22 per point.
 * - No C++ exception crosses this interface.
 */
#ifndef BITEMESH_BITEMESH_H
#define BITEMESH_BITEMESH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bitemesh_status {
  BITEMESH_OK = 0,
  BITEMESH_BAD_ARGUMENT = 1, /* a NULL handle or pointer, an out-of-range value */
  BITEMESH_BAD_INPUT = 2,    /* a domain, metric or file that cannot be used (message names it) */
  BITEMESH_BUDGET = 3,       /* the size budget refused the request */
  BITEMESH_INTERNAL = 4      /* a bug: please report the message */
} bitemesh_status;

typedef struct bitemesh_context bitemesh_context;
typedef struct bitemesh_domain bitemesh_domain;
typedef struct bitemesh_metric bitemesh_metric;
typedef struct bitemesh_mesh bitemesh_mesh;

/* Options of bitemesh_generate; bitemesh_options_default fills in the library's defaults. */
typedef struct bitemesh_options {
  double c_b;            /* biting radius (Section 5.2), default 0.93 */
  double rho;            /* rho of the rho-Delaunay flips (Def 4.21), default 1 - 1e-9 */
  double hgrad;          /* gradation g >= 1 (alpha = g - 1), 0 for none; default 1.3 */
  double hmin, hmax;     /* size clamps; 0 and 0 for none */
  double max_anisotropy; /* largest r1 / r2, default 1e4 */
  double max_vertices;   /* the size budget, default 1e8 */
  int threads;           /* threads, 0 for all cores; the mesh does not depend on it. Default 1 */
  int keep_boundary;     /* 1: protect every input boundary vertex (no collinear merging, no curve
                            resampling); default 0: boundaries are followed as curves */
  double target_vertices; /* > 0: the metric is scaled, and the domain meshed again, until the mesh
                             has this many vertices (within 2 %); needs a metric. Default 0 */
} bitemesh_options;

/* Summary of a mesh's quality against the metric that was given (the control spacing when
   there is none: geometry only), as `bitemesh quality` measures it. */
typedef struct bitemesh_quality {
  double edges_in_range; /* fraction of edges with metric length in [1/sqrt2, sqrt2] */
  double q_min, q_mean;  /* element quality Q (1: equilateral in the metric) */
  double length_min, length_max, length_mean;
  double seconds;        /* wall time of bitemesh_generate */
} bitemesh_quality;

const char* bitemesh_version(void);

bitemesh_context* bitemesh_context_new(void);
void bitemesh_context_free(bitemesh_context* ctx);
/* The message of the last failed call made with ctx ("" if none). Valid until the next call. */
const char* bitemesh_context_error(const bitemesh_context* ctx);

/* A domain from arrays: n_vertices points, n_segments pairs of 0-based vertex indices,
 * segment_markers (NULL: all 1) and n_holes hole seed points (holes may be NULL if n_holes is 0). */
bitemesh_status bitemesh_domain_new(bitemesh_context* ctx, const double* xy, size_t n_vertices, const uint32_t* segments,
                                    size_t n_segments, const int* segment_markers, const double* holes, size_t n_holes,
                                    bitemesh_domain** out);
/* A built-in domain: square, rectangle, lshape, annulus, naca0012. */
bitemesh_status bitemesh_domain_builtin(bitemesh_context* ctx, const char* name, bitemesh_domain** out);
/* A domain from a Triangle .poly or the boundary of a Medit .mesh. */
bitemesh_status bitemesh_domain_read(bitemesh_context* ctx, const char* path, bitemesh_domain** out);
void bitemesh_domain_free(bitemesh_domain* domain);

/* A preset metric scaled to the domain: iso, aniso, rotated, layer, front, wall. */
bitemesh_status bitemesh_metric_preset(bitemesh_context* ctx, const char* name, const bitemesh_domain* domain,
                                       bitemesh_metric** out);
/* Expressions in x and y: radius h1 along the direction theta (radians), radius h2 across it. */
bitemesh_status bitemesh_metric_expression(bitemesh_context* ctx, const char* h1, const char* h2, const char* theta,
                                           bitemesh_metric** out);
/* A callback that writes m11 m12 m22 at (x, y). It must be safe to call from several threads. */
typedef void (*bitemesh_metric_fn)(void* user, double x, double y, double m[3]);
bitemesh_status bitemesh_metric_callback(bitemesh_context* ctx, bitemesh_metric_fn fn, void* user, bitemesh_metric** out);
/* Metrics m11 m12 m22 at the n_vertices points of a background triangle mesh (n_triangles triples). */
bitemesh_status bitemesh_metric_background(bitemesh_context* ctx, const double* xy, size_t n_vertices,
                                           const uint32_t* triangles, size_t n_triangles, const double* metrics,
                                           bitemesh_metric** out);
void bitemesh_metric_free(bitemesh_metric* metric);

/* Solution transfer: `width` values per vertex (vertex k's at values[k * width + c]) at the
 * n_vertices points of a triangle mesh (n_triangles triples), P1-interpolated at n_points points
 * (x y pairs) into out (n_points * width values). A point outside the mesh takes the value at the
 * mesh's nearest point. Exact on linear fields inside the mesh. */
bitemesh_status bitemesh_transfer(bitemesh_context* ctx, const double* xy, size_t n_vertices, const uint32_t* triangles,
                                  size_t n_triangles, const double* values, size_t width, const double* points,
                                  size_t n_points, double* out);

void bitemesh_options_default(bitemesh_options* options);

/* Meshes the domain for the metric (NULL: the geometry alone). options may be NULL (defaults). */
bitemesh_status bitemesh_generate(bitemesh_context* ctx, const bitemesh_domain* domain, const bitemesh_metric* metric,
                                  const bitemesh_options* options, bitemesh_mesh** out);

size_t bitemesh_mesh_vertex_count(const bitemesh_mesh* mesh);
size_t bitemesh_mesh_triangle_count(const bitemesh_mesh* mesh);
size_t bitemesh_mesh_edge_count(const bitemesh_mesh* mesh);  /* boundary and interface edges */
/* Copy out: 2 doubles per vertex, 3 indices per triangle, 2 indices per edge (and its marker into
 * refs, which may be NULL). The arrays must be large enough for the counts above. */
void bitemesh_mesh_vertices(const bitemesh_mesh* mesh, double* xy);
void bitemesh_mesh_triangles(const bitemesh_mesh* mesh, uint32_t* triangles);
void bitemesh_mesh_edges(const bitemesh_mesh* mesh, uint32_t* edges, int* refs);
void bitemesh_mesh_quality(const bitemesh_mesh* mesh, bitemesh_quality* quality);
/* The same against the control spacing, the metric the mesh was made for: the given metric with
   the geometry (local feature size, curves), hmin/hmax, the anisotropy limit and the gradation. */
void bitemesh_mesh_spacing_quality(const bitemesh_mesh* mesh, bitemesh_quality* quality);
/* Writes the mesh; the format follows the extension (.mesh .msh .vtu .node .svg). */
bitemesh_status bitemesh_mesh_write(bitemesh_context* ctx, const bitemesh_mesh* mesh, const char* path);
void bitemesh_mesh_free(bitemesh_mesh* mesh);

#ifdef __cplusplus
}
#endif

#endif /* BITEMESH_BITEMESH_H */
