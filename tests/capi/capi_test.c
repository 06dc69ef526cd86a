// SPDX-License-Identifier: BSD-3-Clause
/* The C API used from C (C11): a built-in domain with a preset, a domain from arrays with a
 * callback metric, a large one on several threads (the same mesh), a domain read from a file, a
 * metric on a background mesh, a mesh written and read back, and the failures (bad domain, bad
 * metric, budget, NULL arguments) as status codes with messages. Exits non-zero if a check failed.
 * Arguments: the directory of tests/data/good, and a directory to write in. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bitemesh/bitemesh.h"

static int failures = 0;
#define CHECK(cond)                                                   \
  do {                                                                \
    if (!(cond)) {                                                    \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                     \
    }                                                                 \
  } while (0)

static void anisotropic(void* user, double x, double y, double m[3]) {
  const double h1 = *(const double*)user, h2 = 0.01 + 0.2 * fabs(y - 0.5);
  (void)x;
  m[0] = 1.0 / (h1 * h1);
  m[1] = 0.0;
  m[2] = 1.0 / (h2 < h1 ? h2 * h2 : h1 * h1);
}

static void isotropic(void* user, double x, double y, double m[3]) {
  const double h = *(const double*)user;
  (void)x, (void)y;
  m[0] = m[2] = 1.0 / (h * h);
  m[1] = 0.0;
}

/* The vertices and triangles of a mesh, copied out (the caller frees both). */
static void copy_out(const bitemesh_mesh* mesh, double** xy, uint32_t** tri) {
  *xy = malloc(2 * bitemesh_mesh_vertex_count(mesh) * sizeof **xy);
  *tri = malloc(3 * bitemesh_mesh_triangle_count(mesh) * sizeof **tri);
  bitemesh_mesh_vertices(mesh, *xy);
  bitemesh_mesh_triangles(mesh, *tri);
}

static void not_a_metric(void* user, double x, double y, double m[3]) {
  (void)user, (void)x, (void)y;
  m[0] = -1.0, m[1] = 0.0, m[2] = 1.0;
}

/* The count that follows `keyword` in a Medit .mesh (0 if absent or unreadable). */
static size_t medit_count(const char* path, const char* keyword) {
  FILE* f = fopen(path, "r");
  if (!f) return 0;
  char word[64];
  size_t n = 0;
  while (fscanf(f, "%63s", word) == 1)
    if (strcmp(word, keyword) == 0) {
      if (fscanf(f, "%zu", &n) != 1) n = 0;
      break;
    }
  fclose(f);
  return n;
}

/* The sum of the triangles' areas; -1 if one is not counter-clockwise or an index is out of range. */
static double mesh_area(const bitemesh_mesh* mesh) {
  double* xy;
  uint32_t* tri;
  copy_out(mesh, &xy, &tri);
  const size_t nv = bitemesh_mesh_vertex_count(mesh), nt = bitemesh_mesh_triangle_count(mesh);
  double sum = 0.0;
  for (size_t t = 0; t < nt && sum >= 0.0; ++t) {
    const uint32_t a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
    if (a >= nv || b >= nv || c >= nv) {
      sum = -1.0;
      break;
    }
    const double area = 0.5 * ((xy[2 * b] - xy[2 * a]) * (xy[2 * c + 1] - xy[2 * a + 1]) -
                               (xy[2 * b + 1] - xy[2 * a + 1]) * (xy[2 * c] - xy[2 * a]));
    sum = area > 0.0 ? sum + area : -1.0;
  }
  free(xy);
  free(tri);
  return sum;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: capi_test DATA_GOOD_DIR OUT_DIR\n");
    return 2;
  }
  char path[4096], out_path[4096];
  bitemesh_context* ctx = bitemesh_context_new();
  CHECK(ctx != NULL);
  CHECK(strlen(bitemesh_version()) > 0);

  /* A built-in domain with a preset metric. */
  bitemesh_domain* naca = NULL;
  bitemesh_metric* wall = NULL;
  bitemesh_mesh* mesh = NULL;
  CHECK(bitemesh_domain_builtin(ctx, "naca0012", &naca) == BITEMESH_OK);
  CHECK(bitemesh_metric_preset(ctx, "wall", naca, &wall) == BITEMESH_OK);
  CHECK(bitemesh_generate(ctx, naca, wall, NULL, &mesh) == BITEMESH_OK);
  const size_t nv = bitemesh_mesh_vertex_count(mesh), nt = bitemesh_mesh_triangle_count(mesh);
  CHECK(nv > 1000 && nt > 2 * nv - 1000);
  /* The mesh fits its control spacing; against the wall metric as given it is finer, since the
     gradation (hgrad 1.3) adds 28 % to the wall metric's area (81 % of edges in range there). */
  bitemesh_quality q, qs;
  bitemesh_mesh_spacing_quality(mesh, &qs);
  CHECK(qs.edges_in_range > 0.98 && qs.q_min > 0.3 && qs.seconds > 0.0);
  bitemesh_mesh_quality(mesh, &q);
  CHECK(q.edges_in_range > 0.7 && q.edges_in_range < qs.edges_in_range && q.length_mean < qs.length_mean);
  /* Arrays out: every index in range, every triangle counter-clockwise. */
  double* xy = malloc(2 * nv * sizeof *xy);
  uint32_t* tri = malloc(3 * nt * sizeof *tri);
  bitemesh_mesh_vertices(mesh, xy);
  bitemesh_mesh_triangles(mesh, tri);
  size_t bad = 0;
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
    if (a >= nv || b >= nv || c >= nv) {
      ++bad;
      continue;
    }
    const double area = (xy[2 * b] - xy[2 * a]) * (xy[2 * c + 1] - xy[2 * a + 1]) -
                        (xy[2 * b + 1] - xy[2 * a + 1]) * (xy[2 * c] - xy[2 * a]);
    if (!(area > 0.0)) ++bad;
  }
  CHECK(bad == 0);
  free(xy);
  free(tri);
  const size_t ne = bitemesh_mesh_edge_count(mesh);
  CHECK(ne > 0);
  int* refs = malloc(ne * sizeof *refs);
  bitemesh_mesh_edges(mesh, NULL, refs);
  size_t airfoil = 0;
  for (size_t e = 0; e < ne; ++e) airfoil += refs[e] == 2;
  CHECK(airfoil > 50); /* the airfoil keeps its marker */
  free(refs);
  CHECK(bitemesh_mesh_write(ctx, mesh, "/nonexistent-dir/x.msh") == BITEMESH_BAD_INPUT);
  CHECK(strstr(bitemesh_context_error(ctx), "/nonexistent-dir/x.msh") != NULL);
  bitemesh_mesh_free(mesh);
  bitemesh_metric_free(wall);
  bitemesh_domain_free(naca);

  /* A domain from arrays with a callback metric and options. */
  const double square[] = {0, 0, 1, 0, 1, 1, 0, 1};
  const uint32_t sides[] = {0, 1, 1, 2, 2, 3, 3, 0};
  bitemesh_domain* sq = NULL;
  bitemesh_metric* cb = NULL;
  double h1 = 0.05;
  CHECK(bitemesh_domain_new(ctx, square, 4, sides, 4, NULL, NULL, 0, &sq) == BITEMESH_OK);
  CHECK(bitemesh_metric_callback(ctx, anisotropic, &h1, &cb) == BITEMESH_OK);
  bitemesh_options o;
  bitemesh_options_default(&o);
  CHECK(o.c_b > 0.0 && o.hgrad >= 1.0 && o.threads == 1);
  o.hmin = 0.005;
  CHECK(bitemesh_generate(ctx, sq, cb, &o, &mesh) == BITEMESH_OK);
  bitemesh_mesh_quality(mesh, &q);
  CHECK(q.edges_in_range > 0.95 && q.length_min > 0.6);
  bitemesh_mesh_free(mesh);
  /* A target count: the metric scaled until the mesh has it (within 2 %); none without a metric. */
  CHECK(o.target_vertices == 0.0);
  o.target_vertices = 1500;
  CHECK(bitemesh_generate(ctx, sq, cb, &o, &mesh) == BITEMESH_OK);
  CHECK(fabs((double)bitemesh_mesh_vertex_count(mesh) / 1500.0 - 1.0) <= 0.02);
  bitemesh_mesh_free(mesh);
  CHECK(bitemesh_generate(ctx, sq, NULL, &o, &mesh) == BITEMESH_BAD_ARGUMENT);
  CHECK(strstr(bitemesh_context_error(ctx), "target") != NULL);
  o.target_vertices = 0.0;

  /* Large enough for the parallel pipeline (about 128k estimated vertices, over its 100k
   * threshold): the same mesh, to the byte, on 1 thread, 2 threads and all cores. */
  {
    double h = 0.003;
    bitemesh_metric* fine = NULL;
    CHECK(bitemesh_metric_callback(ctx, isotropic, &h, &fine) == BITEMESH_OK);
    bitemesh_options p;
    bitemesh_options_default(&p);
    bitemesh_mesh* one = NULL;
    CHECK(bitemesh_generate(ctx, sq, fine, &p, &one) == BITEMESH_OK);
    const size_t nv1 = bitemesh_mesh_vertex_count(one), nt1 = bitemesh_mesh_triangle_count(one);
    CHECK(nt1 > 200000);
    double* xy1;
    uint32_t* t1;
    copy_out(one, &xy1, &t1);
    for (int threads = 0; threads <= 2; threads += 2) {
      p.threads = threads;
      bitemesh_mesh* other = NULL;
      CHECK(bitemesh_generate(ctx, sq, fine, &p, &other) == BITEMESH_OK);
      CHECK(bitemesh_mesh_vertex_count(other) == nv1 && bitemesh_mesh_triangle_count(other) == nt1);
      if (bitemesh_mesh_vertex_count(other) == nv1 && bitemesh_mesh_triangle_count(other) == nt1) {
        double* xy2;
        uint32_t* t2;
        copy_out(other, &xy2, &t2);
        CHECK(memcmp(xy2, xy1, 2 * nv1 * sizeof *xy2) == 0);
        CHECK(memcmp(t2, t1, 3 * nt1 * sizeof *t2) == 0);
        free(xy2);
        free(t2);
      }
      bitemesh_mesh_free(other);
    }
    bitemesh_mesh_quality(one, &q);
    CHECK(q.edges_in_range > 0.99);
    free(xy1);
    free(t1);
    bitemesh_mesh_free(one);
    p.threads = -1;
    CHECK(bitemesh_generate(ctx, sq, fine, &p, &one) == BITEMESH_BAD_ARGUMENT);
    CHECK(strstr(bitemesh_context_error(ctx), "threads") != NULL);
    bitemesh_metric_free(fine);
  }

  /* A domain read from a .poly (the unit square with a square hole of side 0.5, the hole's
   * segments marked 2), meshed for a metric given at the vertices of a background mesh (two
   * triangles over the square, h = 0.05 at its corners), written as .mesh and read back. */
  {
    bitemesh_domain* holed = NULL;
    snprintf(path, sizeof path, "%s/square_hole.poly", argv[1]);
    CHECK(bitemesh_domain_read(ctx, path, &holed) == BITEMESH_OK);
    const double corners[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const uint32_t halves[] = {0, 1, 2, 0, 2, 3};
    const double iso20[] = {400, 0, 400, 400, 0, 400, 400, 0, 400, 400, 0, 400};
    bitemesh_metric* bg = NULL;
    CHECK(bitemesh_metric_background(ctx, corners, 4, halves, 2, iso20, &bg) == BITEMESH_OK);
    bitemesh_options b;
    bitemesh_options_default(&b);
    bitemesh_mesh* m = NULL;
    CHECK(bitemesh_generate(ctx, holed, bg, &b, &m) == BITEMESH_OK);
    if (m) {
      CHECK(fabs(mesh_area(m) - 0.75) < 1e-9);
      /* the ideal count for h = 0.05: area / (sqrt3 / 4 h^2) = 693 triangles */
      const size_t nt2 = bitemesh_mesh_triangle_count(m);
      CHECK(nt2 > 600 && nt2 < 800);
      bitemesh_mesh_quality(m, &q);
      CHECK(q.edges_in_range > 0.98 && q.q_min > 0.5);
      const size_t ne2 = bitemesh_mesh_edge_count(m);
      int* r = malloc(ne2 * sizeof *r);
      bitemesh_mesh_edges(m, NULL, r);
      size_t inner = 0, outer = 0;
      for (size_t e = 0; e < ne2; ++e) inner += r[e] == 2, outer += r[e] == 1;
      CHECK(inner >= 40 && outer >= 80); /* perimeters 2 and 4 at h = 0.05 */
      free(r);
      snprintf(out_path, sizeof out_path, "%s/capi_out.mesh", argv[2]);
      remove(out_path);
      CHECK(bitemesh_mesh_write(ctx, m, out_path) == BITEMESH_OK);
      CHECK(medit_count(out_path, "Vertices") == bitemesh_mesh_vertex_count(m));
      CHECK(medit_count(out_path, "Triangles") == nt2);
      CHECK(medit_count(out_path, "Edges") == ne2);
    }
    bitemesh_mesh_free(m);
    bitemesh_metric_free(bg);
    bitemesh_domain_free(holed);
    /* The boundary of a .mesh is a domain too (the 20 x 20 grid of tests/data/good). */
    snprintf(path, sizeof path, "%s/grid20.mesh", argv[1]);
    CHECK(bitemesh_domain_read(ctx, path, &holed) == BITEMESH_OK);
    bitemesh_domain_free(holed);
    holed = NULL;
    /* and the failures: a missing file, a background with a non-SPD metric or a vertex out of range */
    snprintf(path, sizeof path, "%s/none.poly", argv[1]);
    CHECK(bitemesh_domain_read(ctx, path, &holed) == BITEMESH_BAD_INPUT);
    CHECK(holed == NULL && strstr(bitemesh_context_error(ctx), "none.poly") != NULL);
    const double not_spd[] = {400, 0, 400, 400, 0, 400, 1, 5, 1, 400, 0, 400};
    CHECK(bitemesh_metric_background(ctx, corners, 4, halves, 2, not_spd, &bg) == BITEMESH_BAD_INPUT);
    CHECK(bg == NULL && strlen(bitemesh_context_error(ctx)) > 0);
    const uint32_t beyond[] = {0, 1, 2, 0, 2, 4};
    CHECK(bitemesh_metric_background(ctx, corners, 4, beyond, 2, iso20, &bg) != BITEMESH_OK);
    CHECK(bg == NULL && strlen(bitemesh_context_error(ctx)) > 0);
  }

  /* The transfer: a linear field of two components on the square's two triangles, exact inside
   * and, outside, the value at the nearest point ((1.5, 0.25) -> (1, 0.25)). */
  {
    const double corners[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const uint32_t halves[] = {0, 1, 2, 0, 2, 3};
    double values[8];
    for (int k = 0; k < 4; ++k) values[2 * k] = 1 + 2 * corners[2 * k] - corners[2 * k + 1], values[2 * k + 1] = 3 * corners[2 * k + 1];
    const double at[] = {0.3, 0.6, 0.9, 0.05, 1.5, 0.25};
    const double want[] = {1.0, 1.8, 2.75, 0.15, 2.75, 0.75};
    double got[6] = {0};
    CHECK(bitemesh_transfer(ctx, corners, 4, halves, 2, values, 2, at, 3, got) == BITEMESH_OK);
    for (int k = 0; k < 6; ++k) CHECK(fabs(got[k] - want[k]) < 1e-14);
    values[3] = NAN;
    CHECK(bitemesh_transfer(ctx, corners, 4, halves, 2, values, 2, at, 3, got) == BITEMESH_BAD_INPUT);
    CHECK(strstr(bitemesh_context_error(ctx), "vertex 2: a value to transfer is not finite") != NULL);
    CHECK(bitemesh_transfer(ctx, corners, 4, halves, 2, values, 2, NULL, 3, got) == BITEMESH_BAD_ARGUMENT);
  }

  /* Failures: status codes and messages, never a crash. */
  const uint32_t crossing[] = {0, 2, 1, 3, 0, 1, 2, 3};
  bitemesh_domain* bowtie = NULL;
  CHECK(bitemesh_domain_new(ctx, square, 4, crossing, 4, NULL, NULL, 0, &bowtie) == BITEMESH_BAD_INPUT);
  CHECK(bowtie == NULL && strstr(bitemesh_context_error(ctx), "cross") != NULL);
  bitemesh_metric* negative = NULL;
  CHECK(bitemesh_metric_callback(ctx, not_a_metric, NULL, &negative) == BITEMESH_OK);
  CHECK(bitemesh_generate(ctx, sq, negative, NULL, &mesh) == BITEMESH_BAD_INPUT);
  CHECK(strstr(bitemesh_context_error(ctx), "metric callback") != NULL);
  bitemesh_metric_free(negative);
  o.max_vertices = 100;
  o.hmin = 0.0;
  CHECK(bitemesh_generate(ctx, sq, cb, &o, &mesh) == BITEMESH_BUDGET);
  CHECK(bitemesh_domain_builtin(ctx, "nonsense", &bowtie) == BITEMESH_BAD_INPUT);
  CHECK(bitemesh_generate(ctx, NULL, cb, NULL, &mesh) == BITEMESH_BAD_ARGUMENT);
  CHECK(bitemesh_generate(NULL, sq, cb, NULL, &mesh) == BITEMESH_BAD_ARGUMENT);
  bitemesh_metric* expr = NULL;
  CHECK(bitemesh_metric_expression(ctx, "0.1 +* x", "0.1", NULL, &expr) == BITEMESH_BAD_INPUT);
  CHECK(bitemesh_metric_expression(ctx, "0.1", "0.02 + 0.1*y", "0", &expr) == BITEMESH_OK);
  bitemesh_metric_free(expr);
  bitemesh_metric_free(cb);
  bitemesh_domain_free(sq);
  bitemesh_context_free(ctx);
  if (failures) fprintf(stderr, "%d checks failed\n", failures);
  else printf("C API: all checks passed\n");
  return failures ? 1 : 0;
}
