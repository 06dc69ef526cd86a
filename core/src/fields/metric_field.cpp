// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/fields/metric_field.hpp"

#include <muParser.h>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <vector>

#include "bitemesh/core/error.hpp"

namespace bitemesh {
namespace {

std::string point_entity(const std::string& field, const Vec2& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, " at (%.9g, %.9g)", p.x(), p.y());
  return field + buf;
}

}  // namespace

void MetricField::at_many(std::span<const Vec2> points, std::span<Metric> out) const {
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = at(points[i]);
}

// --- FunctionField ------------------------------------------------------------------------------

ScaledField::ScaledField(const MetricField& base, double s) : base_(base), scale_(s) {
  if (!(s > 0.0) || !std::isfinite(s)) throw InvalidInput("a metric's scale must be finite and positive", {{}, 0, "scaled field"});
}

void ScaledField::at_many(std::span<const Vec2> points, std::span<Metric> out) const {
  base_.at_many(points, out);
  for (Metric& m : out) m *= scale_;
}

std::string ScaledField::describe() const {
  char buf[48];
  std::snprintf(buf, sizeof buf, " (scaled by %.6g)", scale_);
  return base_.describe() + buf;
}

FunctionField::FunctionField(Function f, std::string name) : f_(std::move(f)), name_(std::move(name)) {
  if (!f_) throw InvalidInput("empty function", {{}, 0, name_});
}

Metric FunctionField::at(const Vec2& p) const {
  const Metric m = f_(p);
  if (!is_valid_metric(m)) validate_metric(m, {{}, 0, point_entity(name_, p)});
  return m;
}

// --- ExpressionField ----------------------------------------------------------------------------

// One muparser instance with its own x, y: muparser evaluation writes to the parser, so each
// concurrent evaluation needs its own.
struct ExpressionField::Evaluator {
  double x = 0.0, y = 0.0;
  mu::Parser parser;

  explicit Evaluator(const std::string (&expr)[3]) {
    parser.DefineVar("x", &x);
    parser.DefineVar("y", &y);
    parser.DefineConst("pi", M_PI);
    parser.SetExpr(expr[0] + "," + expr[1] + "," + expr[2]);
  }
  // The three values at (px, py).
  void eval(const Vec2& p, double (&v)[3]) {
    x = p.x();
    y = p.y();
    int n = 0;
    const double* r = parser.Eval(n);
    for (int i = 0; i < 3; ++i) v[i] = r[i];
  }
};

// Evaluators not in use. A thread takes one (or makes one) and gives it back: the pool grows to
// the number of threads that evaluate at once, and the lock is held only to pop or push.
struct ExpressionField::Pool {
  std::mutex mutex;
  std::vector<std::unique_ptr<Evaluator>> free;
};

namespace {
const char* const kSizeNames[3] = {"h1", "h2", "theta"};
const char* const kMatrixNames[3] = {"m11", "m12", "m22"};
}  // namespace

ExpressionField::ExpressionField(Form form, std::string e1, std::string e2, std::string e3)
    : form_(form), expr_{std::move(e1), std::move(e2), std::move(e3)}, pool_(std::make_unique<Pool>()) {
  const char* const* names = form_ == Form::kSizes ? kSizeNames : kMatrixNames;
  // Parse each expression alone first, so that an error names the expression it is in.
  for (int i = 0; i < 3; ++i) {
    try {
      double x = 0, y = 0;
      mu::Parser p;
      p.DefineVar("x", &x);
      p.DefineVar("y", &y);
      p.DefineConst("pi", M_PI);
      p.SetExpr(expr_[i]);
      int n = 0;
      p.Eval(n);
      if (n != 1) throw InvalidInput("must be a single expression, not a list of " + std::to_string(n), {{}, 0, std::string(names[i]) + " = '" + expr_[i] + "'"});
    } catch (const mu::Parser::exception_type& e) {
      throw InvalidInput(e.GetMsg() + " (at position " + std::to_string(e.GetPos()) + ")",
                         {{}, 0, std::string(names[i]) + " = '" + expr_[i] + "'"});
    }
  }
  pool_->free.push_back(std::make_unique<Evaluator>(expr_));
}

ExpressionField::~ExpressionField() = default;
ExpressionField::ExpressionField(ExpressionField&&) noexcept = default;
ExpressionField& ExpressionField::operator=(ExpressionField&&) noexcept = default;

std::string ExpressionField::describe() const {
  const char* const* names = form_ == Form::kSizes ? kSizeNames : kMatrixNames;
  return std::string("expression ") + names[0] + " = " + expr_[0] + ", " + names[1] + " = " + expr_[1] + ", " +
         names[2] + " = " + expr_[2];
}

void ExpressionField::at_many(std::span<const Vec2> points, std::span<Metric> out) const {
  std::unique_ptr<Evaluator> ev;
  {
    std::lock_guard<std::mutex> lock(pool_->mutex);
    if (!pool_->free.empty()) {
      ev = std::move(pool_->free.back());
      pool_->free.pop_back();
    }
  }
  if (!ev) ev = std::make_unique<Evaluator>(expr_);
  // Give the evaluator back on every exit, including an invalid metric.
  struct Return {
    Pool& pool;
    std::unique_ptr<Evaluator>& ev;
    ~Return() {
      std::lock_guard<std::mutex> lock(pool.mutex);
      pool.free.push_back(std::move(ev));
    }
  } give_back{*pool_, ev};

  for (std::size_t i = 0; i < points.size(); ++i) {
    double v[3];
    try {
      ev->eval(points[i], v);
    } catch (const mu::Parser::exception_type& e) {
      throw InvalidInput(e.GetMsg(), {{}, 0, point_entity(describe(), points[i])});
    }
    Metric m;
    if (form_ == Form::kSizes) {
      if (!(std::isfinite(v[0]) && v[0] > 0 && std::isfinite(v[1]) && v[1] > 0 && std::isfinite(v[2]))) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "gives h1 = %.9g, h2 = %.9g, theta = %.9g; sizes must be finite and positive", v[0],
                      v[1], v[2]);
        throw InvalidMetric(buf, {{}, 0, point_entity(describe(), points[i])});
      }
      const double c = std::cos(v[2]), s = std::sin(v[2]);
      const double g1 = 1.0 / (v[0] * v[0]), g2 = 1.0 / (v[1] * v[1]);
      m << g1 * c * c + g2 * s * s, (g1 - g2) * c * s, (g1 - g2) * c * s, g1 * s * s + g2 * c * c;
    } else {
      m << v[0], v[1], v[1], v[2];
    }
    if (!is_valid_metric(m)) validate_metric(m, {{}, 0, point_entity(describe(), points[i])});
    out[i] = m;
  }
}

Metric ExpressionField::at(const Vec2& p) const {
  Metric m;
  at_many(std::span<const Vec2>(&p, 1), std::span<Metric>(&m, 1));
  return m;
}

}  // namespace bitemesh
