#include "models/springs/kernels.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace pageturn::springs {

SpringScalar hooke(double l, double rest, double k) {
  const double d = l - rest;
  return {0.5 * k * d * d, k * d, k};
}

SpringScalar tension_only(double l, double rest, double k) {
  if (l < rest) return {};
  return hooke(l, rest, k);
}

double BendQuartic::integral_to_one(double s) const {
  auto prim = [this](double x) {
    return ((((c4 / 5 * x + c3 / 4) * x + c2 / 3) * x + c1 / 2) * x + c0) * x;
  };
  return prim(1.0) - prim(s);
}

double arc_bend_force(double s) {
  // Invert s = sinc(u), u = θ/2 ∈ [0, π), by safeguarded Newton, then
  // f = −2θ / sinc'(u) = −4u / sinc'(u), sinc'(u) = (u cos u − sin u)/u².
  if (s >= 1.0) return 12.0;
  if (s <= 0.0) return 4.0 * std::numbers::pi * std::numbers::pi;
  double lo = 0.0, hi = std::numbers::pi;
  double u = std::sqrt(6.0 * (1.0 - s));
  if (!(u > lo && u < hi)) u = 0.5 * (lo + hi);
  for (int it = 0; it < 100; ++it) {
    const double f = std::sin(u) / u - s;
    if (f > 0)
      lo = u;
    else
      hi = u;
    const double df = (u * std::cos(u) - std::sin(u)) / (u * u);
    double next = u - f / df;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - u) < 1e-15) {
      u = next;
      break;
    }
    u = next;
  }
  if (u < 1e-6) return 12.0 / (1.0 - u * u / 10.0);
  const double dsinc = (u * std::cos(u) - std::sin(u)) / (u * u);
  return -4.0 * u / dsinc;
}

const BendQuartic& bend_quartic() {
  // Least squares on samples uniform in the arc angle θ ∈ [0, 1.9π] (dense near
  // s = 1, where a page bends gently), with f_b(1) = 12 imposed exactly by
  // writing f_b(s) = 12 + Σ_{k=1..4} a_k (s − 1)^k. Max relative error of the fit
  // over s ∈ [0, 1]: see test_spring_kernels (≈ 1e-3 near s = 1).
  static const BendQuartic q = [] {
    constexpr int n = 400;
    Eigen::MatrixXd a(n, 4);
    Eigen::VectorXd b(n);
    for (int k = 0; k < n; ++k) {
      const double theta = 1.9 * std::numbers::pi * (k + 0.5) / n;
      const double u = 0.5 * theta;
      const double s = std::sin(u) / u;
      const double t = s - 1.0;
      for (int p = 0; p < 4; ++p) a(k, p) = std::pow(t, p + 1);
      b(k) = arc_bend_force(s) - 12.0;
    }
    const Eigen::Vector4d c = a.colPivHouseholderQr().solve(b);
    // Expand 12 + a1 t + a2 t² + a3 t³ + a4 t⁴ with t = s − 1 into powers of s.
    const double a1 = c(0), a2 = c(1), a3 = c(2), a4 = c(3);
    BendQuartic out{};
    out.c4 = a4;
    out.c3 = a3 - 4 * a4;
    out.c2 = a2 - 3 * a3 + 6 * a4;
    out.c1 = a1 - 2 * a2 + 3 * a3 - 4 * a4;
    out.c0 = 12.0 - a1 + a2 - a3 + a4;
    return out;
  }();
  return q;
}

SpringScalar arc_bend(double l, double rest, double k, const BendQuartic& fb) {
  if (l >= rest) return {};
  const double s = l / rest;
  // f_eff(s) = (f_b(s) − f_b(1)) + f_b(1)·r(u), u = (1 − s)/δ, r the smoothstep
  // u²(3 − 2u) (1 for u ≥ 1): Choi & Ko's jump to f_b(1) at the onset of
  // compression spread over δ = kBendOnset, so that the energy is C¹ and
  // Newton's line search is not stuck on the kink of the flat state.
  const double d = kBendOnset;
  const double f1 = fb.value(1.0);
  const double u = (1.0 - s) / d;
  const double r = u >= 1.0 ? 1.0 : u * u * (3.0 - 2.0 * u);
  const double dr = u >= 1.0 ? 0.0 : 6.0 * u * (1.0 - u);
  const double big_r = u >= 1.0 ? 0.5 + (u - 1.0) : u * u * u - 0.5 * u * u * u * u;  // ∫₀ᵘ r
  const double f = fb.value(s) - f1 + f1 * r;
  const double df = fb.slope(s) - f1 * dr / d;
  const double energy = k * rest * (fb.integral_to_one(s) - f1 * (1.0 - s) + f1 * d * big_r);
  return {energy, -k * f, -k * df / rest};
}

void spring_derivatives(const Eigen::Vector3d& xa, const Eigen::Vector3d& xb, double rest,
                        const SpringScalar& s, Eigen::Vector3d* grad_b, Eigen::Matrix3d* block) {
  Eigen::Vector3d u = xb - xa;
  double l = u.norm();
  const double lmin = 1e-12 * rest;
  if (!(l > lmin)) {
    u = Eigen::Vector3d(0, 0, lmin);
    l = lmin;
  }
  const Eigen::Vector3d uh = u / l;
  if (grad_b) *grad_b = s.d1 * uh;
  if (block) {
    const Eigen::Matrix3d uu = uh * uh.transpose();
    *block = s.d2 * uu + (s.d1 / l) * (Eigen::Matrix3d::Identity() - uu);
  }
}

}  // namespace pageturn::springs
