// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Metric fields: what answers M(x). A field is immutable once built and safe to evaluate from many
/// threads at once; fields that need scratch state (the expression parser) keep a small pool of
/// evaluators inside the object, never in globals.
///
/// Evaluation is one virtual call per point. That is cheap next to what a point costs (an expression
/// evaluation, a point location), and at_many() lets a field amortise it over a batch.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh {

struct Mesh;  // mesh.hpp

/// A metric field M(x) on the plane.
class MetricField {
 public:
  virtual ~MetricField() = default;

  /// The metric at p.
  /// \throws InvalidMetric if the field does not give a valid metric at p; the message names the
  ///         field and the point.
  virtual Metric at(const Vec2& p) const = 0;

  /// out[i] = at(points[i]) for every i. \pre out.size() == points.size().
  virtual void at_many(std::span<const Vec2> points, std::span<Metric> out) const;

  /// at(p), to the bit, for callers that evaluate point after nearby point: `hint` is the caller's
  /// (start it at kNoHint, keep one per thread), and a field may read and update it (a background
  /// mesh keeps the last point's triangle there and walks from it). Any value is safe.
  virtual Metric at_near(const Vec2& p, std::uint32_t& /*hint*/) const { return at(p); }
  static constexpr std::uint32_t kNoHint = 0xffffffffu;

  /// One line that says what the field is, e.g. "expression h1=..., h2=..., theta=...".
  virtual std::string describe() const = 0;

  /// Points where the field is known to carry detail (a background mesh's vertices): the control
  /// spacing resolves its background at each of them, so that no feature the field's own data
  /// resolves falls between the spacing's samples. Empty for analytic fields.
  virtual std::span<const Vec2> feature_points() const { return {}; }

  /// The field's own discretisation, where it has one: `scale` times `metrics` at the vertices of
  /// `mesh`, interpolated in its triangles by Def 4.12 (`log_euclidean`: log-Euclidean instead).
  /// A background mesh and a Hessian metric have one; the control spacing grades it on its own
  /// edges before sampling it (SpacingOptions::pregrade). `mesh` is null where there is none.
  struct Discretisation {
    const Mesh* mesh = nullptr;
    std::span<const Metric> metrics;
    double scale = 1.0;
    bool log_euclidean = false;
  };
  virtual Discretisation discretisation() const { return {}; }
};

/// A field from any C++ callable (for embedding bitemesh in a solver). The callable must be safe
/// to call concurrently. Every value it returns is validated.
class FunctionField final : public MetricField {
 public:
  using Function = std::function<Metric(const Vec2&)>;
  /// \param name  used in describe() and in error messages
  FunctionField(Function f, std::string name = "function");
  Metric at(const Vec2& p) const override;
  std::string describe() const override { return name_; }

 private:
  Function f_;
  std::string name_;
};

/// s M(x) for a field M and a constant s > 0: its unit mesh has s times M's vertices. What a
/// target vertex count scales (core/vertex_target.hpp). Holds a reference: `base` must outlive it.
class ScaledField final : public MetricField {
 public:
  /// \throws InvalidInput unless s is finite and positive.
  ScaledField(const MetricField& base, double s);
  Metric at(const Vec2& p) const override { return scale_ * base_.at(p); }
  void at_many(std::span<const Vec2> points, std::span<Metric> out) const override;
  Metric at_near(const Vec2& p, std::uint32_t& hint) const override { return scale_ * base_.at_near(p, hint); }
  std::string describe() const override;
  std::span<const Vec2> feature_points() const override { return base_.feature_points(); }
  Discretisation discretisation() const override {
    Discretisation d = base_.discretisation();
    d.scale *= scale_;
    return d;
  }
  double scale() const { return scale_; }

 private:
  const MetricField& base_;
  double scale_;
};

/// A field given as expressions in x and y, parsed by muparser (functions sin, cos, tan, exp, log,
/// sqrt, abs, min, max, ..., constants pi and _e, operators + - * / ^ and the ternary ?:).
/// Two forms:
/// - sizes: h1, h2 (radii) and theta (radians, the direction of h1), i.e. M(h1, h2, theta);
/// - matrix: m11, m12, m22.
class ExpressionField final : public MetricField {
 public:
  enum class Form { kSizes, kMatrix };

  /// Parses the three expressions once, to report syntax errors and unknown names up front.
  /// \throws InvalidInput naming the expression (h1, h2, theta or m11, m12, m22), the position and
  ///         what muparser reports.
  ExpressionField(Form form, std::string e1, std::string e2, std::string e3);
  ~ExpressionField() override;

  /// The isotropic field of size h(x, y): M(h, h, 0).
  static ExpressionField isotropic(std::string h) { return ExpressionField(Form::kSizes, h, h, "0"); }

  Metric at(const Vec2& p) const override;
  void at_many(std::span<const Vec2> points, std::span<Metric> out) const override;
  std::string describe() const override;

  ExpressionField(ExpressionField&&) noexcept;
  ExpressionField& operator=(ExpressionField&&) noexcept;

 private:
  struct Evaluator;
  struct Pool;
  Form form_;
  std::string expr_[3];
  std::unique_ptr<Pool> pool_;
};

}  // namespace bitemesh
