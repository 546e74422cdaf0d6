#include "models/solvers/elastica.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "models/core/error.hpp"

namespace pageturn::solvers {

namespace {

/// State along the strip: φ, φ', x, z.
using State = std::array<double, 4>;

State rhs(const ElasticaLoad& load, double s, const State& y) {
  const double c = std::cos(y[0]);
  return {y[1], -(load.kappa * (1.0 - s) + load.alpha) * c, c, -std::sin(y[0])};
}

/// Integrates from s = 0 with φ'(0) = a; fills @p out when given. Returns φ'(1).
double shoot(const ElasticaLoad& load, double a, int steps, ElasticaShape* out) {
  State y{0.0, a, 0.0, 0.0};
  const double h = 1.0 / steps;
  if (out) {
    out->s.assign(1, 0.0);
    out->x.assign(1, 0.0);
    out->z.assign(1, 0.0);
    out->phi.assign(1, 0.0);
  }
  for (int k = 0; k < steps; ++k) {
    const double s = k * h;
    const State k1 = rhs(load, s, y);
    State t;
    for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k1[i];
    const State k2 = rhs(load, s + 0.5 * h, t);
    for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k2[i];
    const State k3 = rhs(load, s + 0.5 * h, t);
    for (int i = 0; i < 4; ++i) t[i] = y[i] + h * k3[i];
    const State k4 = rhs(load, s + h, t);
    for (int i = 0; i < 4; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    if (out) {
      out->s.push_back((k + 1) * h);
      out->phi.push_back(y[0]);
      out->x.push_back(y[2]);
      out->z.push_back(y[3]);
    }
  }
  return y[1];
}

double interpolate(const std::vector<double>& s, const std::vector<double>& v, double at) {
  // Samples are equally spaced on [0, s.back()] (1, or L once scaled).
  const double n = static_cast<double>(s.size() - 1);
  const double u = std::clamp(at / s.back(), 0.0, 1.0) * n;
  const auto k = std::min(static_cast<std::size_t>(u), s.size() - 2);
  const double t = u - static_cast<double>(k);
  return (1.0 - t) * v[k] + t * v[k + 1];
}

}  // namespace

double ElasticaShape::x_at(double at) const { return interpolate(s, x, at); }
double ElasticaShape::z_at(double at) const { return interpolate(s, z, at); }
double ElasticaShape::phi_at(double at) const { return interpolate(s, phi, at); }

ElasticaShape solve_elastica(const ElasticaLoad& load, int steps) {
  if (!std::isfinite(load.kappa) || !std::isfinite(load.alpha) || load.kappa < 0 ||
      load.alpha < 0) {
    fail_input("elastica loads must be finite and non-negative, got kappa=" +
               std::to_string(load.kappa) + " alpha=" + std::to_string(load.alpha));
  }
  if (steps < 16 || steps > 10'000'000) fail_input("elastica needs 16..1e7 steps");
  // φ'(1; a) = a − ∫₀¹ (κ(1−s) + α) cos φ ds, so φ'(1; 0) < 0 (φ ≤ 0 < π/2 there)
  // and φ'(1; κ/2 + α) ≥ 0: the physical root lies in that bracket.
  double lo = 0.0, hi = 0.5 * load.kappa + load.alpha;
  ElasticaShape shape;
  if (hi > 0.0) {
    double flo = shoot(load, lo, steps, nullptr);
    double fhi = shoot(load, hi, steps, nullptr);
    for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, hi); ++it) {
      // Bisection, accelerated by a secant step when it falls inside the bracket.
      double mid = 0.5 * (lo + hi);
      if (it > 8 && fhi != flo) {
        const double sec = lo - flo * (hi - lo) / (fhi - flo);
        if (sec > lo && sec < hi) mid = sec;
      }
      const double fm = shoot(load, mid, steps, nullptr);
      if (fm == 0.0) {
        lo = hi = mid;
        break;
      }
      if (fm < 0) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
        fhi = fm;
      }
      if (std::abs(fm) < 1e-13 * std::max(1.0, hi)) {
        lo = hi = mid;
        break;
      }
    }
  }
  shape.root_slope = 0.5 * (lo + hi);
  shoot(load, shape.root_slope, steps, &shape);
  return shape;
}

ElasticaShape heavy_elastica(double kappa, int steps) {
  return solve_elastica({kappa, 0.0}, steps);
}

ElasticaShape tip_loaded_elastica(double alpha, int steps) {
  return solve_elastica({0.0, alpha}, steps);
}

ElasticaShape heavy_cantilever(double length, double bending, double weight_per_length, int steps) {
  if (!(length > 0) || !(bending > 0) || !(weight_per_length >= 0) || !std::isfinite(length) ||
      !std::isfinite(bending) || !std::isfinite(weight_per_length)) {
    fail_input(
        "heavy cantilever needs a positive length and bending stiffness and a "
        "non-negative weight");
  }
  const double kappa = weight_per_length * length * length * length / bending;
  ElasticaShape shape = heavy_elastica(kappa, steps);
  for (auto* v : {&shape.s, &shape.x, &shape.z})
    for (double& e : *v) e *= length;
  shape.root_slope /= length;  // dφ/ds in 1/m
  return shape;
}

}  // namespace pageturn::solvers
