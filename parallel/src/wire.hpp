// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The byte form of what subregions exchange between processes (parallel/src/mpi.cpp): a packing
// and a subregion's mesh, with their reports. Private to parallel/. The layout is this build's
// memory layout (native byte order, no versioning): both ends are the same executable, started
// together by mpirun, so nothing outlives a run.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/pipeline.hpp"

namespace bitemesh::parallel::wire {

// Trivially copyable values, and Eigen's fixed-size vectors and matrices, whose storage is their
// doubles (Eigen declares copy constructors, so the trait says no).
template <class T>
constexpr bool kFlat = std::is_trivially_copyable_v<T> || std::is_same_v<T, Vec2> || std::is_same_v<T, Metric>;
static_assert(sizeof(Vec2) == 2 * sizeof(double) && sizeof(Metric) == 4 * sizeof(double));

class Writer {
 public:
  explicit Writer(std::vector<std::byte>& out) : out_(out) {}
  template <class T>
  void value(const T& v) {
    static_assert(kFlat<T>);
    bytes(&v, sizeof(T));
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(kFlat<T>);
    value<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    value<std::uint64_t>(s.size());
    bytes(s.data(), s.size());
  }

 private:
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  std::vector<std::byte>& out_;
};

class Reader {
 public:
  explicit Reader(std::span<const std::byte> in) : in_(in) {}
  template <class T>
  T value() {
    static_assert(kFlat<T>);
    T v;
    bytes(&v, sizeof(T));
    return v;
  }
  template <class T>
  void array(std::vector<T>& v) {
    static_assert(kFlat<T>);
    const auto n = value<std::uint64_t>();
    if (n > (in_.size() - at_) / std::max<std::size_t>(sizeof(T), 1)) fail();
    v.resize(n);
    bytes(v.data(), n * sizeof(T));
  }
  std::string text() {
    const auto n = value<std::uint64_t>();
    if (n > in_.size() - at_) fail();
    std::string s(n, '\0');
    bytes(s.data(), n);
    return s;
  }
  bool done() const { return at_ == in_.size(); }

 private:
  [[noreturn]] static void fail() { throw InternalError("parallel transport: a message from another process is truncated"); }
  void bytes(void* p, std::size_t n) {
    if (n > in_.size() - at_) fail();
    if (n > 0) std::memcpy(p, in_.data() + at_, n);
    at_ += n;
  }
  std::span<const std::byte> in_;
  std::size_t at_ = 0;
};

inline void write(Writer& w, const Packing& p) {
  w.array(p.points);
  w.array(p.metrics);
  w.array(p.scale);
  w.array(p.kind);
  w.array(p.entity);
  w.array(p.chain_offsets);
  w.array(p.chain_points);
  w.value(p.stats);
}
inline void read(Reader& r, Packing& p) {
  r.array(p.points);
  r.array(p.metrics);
  r.array(p.scale);
  r.array(p.kind);
  r.array(p.entity);
  r.array(p.chain_offsets);
  r.array(p.chain_points);
  p.stats = r.value<BiteStats>();
}

inline void write(Writer& w, const Mesh& m) {
  w.array(m.vertices);
  w.array(m.vertex_refs);
  w.array(m.t2v);
  w.array(m.triangle_refs);
  w.array(m.e2v);
  w.array(m.edge_refs);
  w.array(m.corners);
  w.array(m.required_vertices);
  w.text(m.source);
}
inline void read(Reader& r, Mesh& m) {
  r.array(m.vertices);
  r.array(m.vertex_refs);
  r.array(m.t2v);
  r.array(m.triangle_refs);
  r.array(m.e2v);
  r.array(m.edge_refs);
  r.array(m.corners);
  r.array(m.required_vertices);
  m.source = r.text();
}

inline void write(Writer& w, const PackingMesh& pm) {
  write(w, pm.mesh);
  w.array(pm.kind);
  w.array(pm.entity);
  w.array(pm.t2t);
  w.array(pm.t2c);
  w.array(pm.metrics);
  w.value(pm.flips);
  w.value(pm.smoothing);
  w.value<std::uint64_t>(pm.collapsed_points);
  w.value<std::uint64_t>(pm.gap_points);
  w.value(pm.gap_passes);
  w.value(pm.triangulation_seconds);
  w.value(pm.flip_seconds);
  w.value(pm.gap_seconds);
}
inline void read(Reader& r, PackingMesh& pm) {
  read(r, pm.mesh);
  r.array(pm.kind);
  r.array(pm.entity);
  r.array(pm.t2t);
  r.array(pm.t2c);
  r.array(pm.metrics);
  pm.flips = r.value<FlipReport>();
  pm.smoothing = r.value<SmoothReport>();
  pm.collapsed_points = r.value<std::uint64_t>();
  pm.gap_points = r.value<std::uint64_t>();
  pm.gap_passes = r.value<int>();
  pm.triangulation_seconds = r.value<double>();
  pm.flip_seconds = r.value<double>();
  pm.gap_seconds = r.value<double>();
}

// A failure of one process's share (error.hpp's classification), for the others to rethrow.
inline void write(Writer& w, const Failure& f) {
  w.value(f.kind);
  if (f.kind == ErrorKind::kNone) return;
  w.text(f.what);
  w.text(f.reason);
  w.text(f.where.file);
  w.value<std::uint64_t>(f.where.line);
  w.text(f.where.entity);
}
inline Failure read_failure(Reader& r) {
  Failure f;
  f.kind = r.value<ErrorKind>();
  if (f.kind == ErrorKind::kNone) return f;
  f.what = r.text();
  f.reason = r.text();
  f.where.file = r.text();
  f.where.line = static_cast<std::size_t>(r.value<std::uint64_t>());
  f.where.entity = r.text();
  return f;
}

}  // namespace bitemesh::parallel::wire
