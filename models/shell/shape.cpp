#include "models/shell/shape.hpp"

#include <cassert>
#include <cmath>
#include <span>

namespace pageturn::shell {

ShapeValues shape(double xi, double eta) {
  ShapeValues s;
  for (int i = 0; i < kNodes; ++i) {
    const double xi_i = kNodeXiEta[i][0], eta_i = kNodeXiEta[i][1];
    if (i < 4) {
      const double a = 1 + xi * xi_i, b = 1 + eta * eta_i, c = -1 + xi * xi_i + eta * eta_i;
      s.w[i] = 0.25 * a * b * c;
      // ∂/∂ξ of ¼ a b c = ¼ b ξ_i (c + a); e.g. node 1: ¼(1−η)(2ξ+η), the table's row 1.
      s.dxi[i] = 0.25 * b * xi_i * (c + a);
      s.deta[i] = 0.25 * a * eta_i * (c + b);
    } else if (xi_i == 0) {  // nodes 5, 7
      s.w[i] = 0.5 * (1 - xi * xi) * (1 + eta * eta_i);
      s.dxi[i] = -xi * (1 + eta * eta_i);
      s.deta[i] = 0.5 * (1 - xi * xi) * eta_i;
    } else {  // nodes 6, 8
      s.w[i] = 0.5 * (1 + xi * xi_i) * (1 - eta * eta);
      s.dxi[i] = 0.5 * xi_i * (1 - eta * eta);
      s.deta[i] = -eta * (1 + xi * xi_i);
    }
  }
  return s;
}

namespace {

const double kG2 = 1.0 / std::sqrt(3.0);
const double kG3 = std::sqrt(0.6);

const std::array<QuadraturePoint, 1> kRule1{{{0, 0, 4}}};
const std::array<QuadraturePoint, 4> kRule2{
    {{-kG2, -kG2, 1}, {kG2, -kG2, 1}, {kG2, kG2, 1}, {-kG2, kG2, 1}}};
constexpr double w5 = 5.0 / 9.0, w8 = 8.0 / 9.0;
const std::array<QuadraturePoint, 9> kRule3{{{-kG3, -kG3, w5* w5},
                                             {0, -kG3, w8* w5},
                                             {kG3, -kG3, w5* w5},
                                             {-kG3, 0, w5* w8},
                                             {0, 0, w8* w8},
                                             {kG3, 0, w5* w8},
                                             {-kG3, kG3, w5* w5},
                                             {0, kG3, w8* w5},
                                             {kG3, kG3, w5* w5}}};

}  // namespace

std::span<const QuadraturePoint> gauss_rule(int n) {
  assert(n >= 1 && n <= 3);
  if (n == 1) return kRule1;
  if (n == 2) return kRule2;
  return kRule3;
}

}  // namespace pageturn::shell
