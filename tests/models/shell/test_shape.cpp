// Tests of the 8-node serendipity shape functions (models/shell/shape.hpp, eq. 22).
#include "models/shell/shape.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pageturn::shell {
using namespace pageturn::shell;
namespace {

TEST(FemShape, SumToOneAndDerivativesSumToZero) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    const ShapeValues s = shape(u(rng), u(rng));
    double sw = 0, sx = 0, se = 0;
    for (int i = 0; i < kNodes; ++i) {
      sw += s.w[i];
      sx += s.dxi[i];
      se += s.deta[i];
    }
    EXPECT_NEAR(sw, 1.0, 1e-14);
    EXPECT_NEAR(sx, 0.0, 1e-14);
    EXPECT_NEAR(se, 0.0, 1e-14);
  }
}

TEST(FemShape, InterpolatesItsNodes) {
  for (int j = 0; j < kNodes; ++j) {
    const ShapeValues s = shape(kNodeXiEta[j][0], kNodeXiEta[j][1]);
    for (int i = 0; i < kNodes; ++i) EXPECT_DOUBLE_EQ(s.w[i], i == j ? 1.0 : 0.0) << i << j;
  }
}

TEST(FemShape, ReproducesTheSerendipityPolynomials) {
  // Span{1, ξ, η, ξ², ξη, η², ξ²η, ξη²}: interpolating nodal values is exact.
  auto polys = [](double x, double y) {
    return std::array<double, 8>{1, x, y, x * x, x * y, y * y, x * x * y, x * y * y};
  };
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 50; ++k) {
    const double x = u(rng), y = u(rng);
    const ShapeValues s = shape(x, y);
    const auto exact = polys(x, y);
    for (int p = 0; p < 8; ++p) {
      double v = 0;
      for (int i = 0; i < kNodes; ++i) v += s.w[i] * polys(kNodeXiEta[i][0], kNodeXiEta[i][1])[p];
      EXPECT_NEAR(v, exact[p], 1e-14) << "polynomial " << p;
    }
  }
}

TEST(FemShape, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double h = 1e-6;
  double largest = 0;
  std::vector<std::array<double, 2>> points{{-1, -1}, {1, 1}, {0, 0}, {-1, 0.3}};
  for (int k = 0; k < 50; ++k) points.push_back({u(rng), u(rng)});
  for (const auto& p : points) {
    const ShapeValues s = shape(p[0], p[1]);
    const ShapeValues xp = shape(p[0] + h, p[1]), xm = shape(p[0] - h, p[1]);
    const ShapeValues ep = shape(p[0], p[1] + h), em = shape(p[0], p[1] - h);
    for (int i = 0; i < kNodes; ++i) {
      EXPECT_NEAR(s.dxi[i], (xp.w[i] - xm.w[i]) / (2 * h), 1e-8);
      EXPECT_NEAR(s.deta[i], (ep.w[i] - em.w[i]) / (2 * h), 1e-8);
      largest = std::max({largest, std::abs(s.dxi[i]), std::abs(s.deta[i])});
    }
  }
  EXPECT_GT(largest, 0.5);  // the check ran on non-trivial derivatives
}

TEST(FemShape, AppendixTableRows) {
  // Spot-check two rows of the Appendix's derivative table at a random point.
  const double x = 0.3, y = -0.7;
  const ShapeValues s = shape(x, y);
  EXPECT_NEAR(s.dxi[0], 0.25 * (2 * x + y) * (1 - y), 1e-15);
  EXPECT_NEAR(s.deta[0], 0.25 * (1 - x) * (2 * y + x), 1e-15);
  EXPECT_NEAR(s.dxi[5], 0.5 * (1 - y * y), 1e-15);
  EXPECT_NEAR(s.deta[5], -y * (1 + x), 1e-15);
  EXPECT_NEAR(s.deta[6], 0.5 * (1 - x * x), 1e-15);
}

TEST(FemShape, GaussRulesIntegratePolynomialsExactly) {
  // n points integrate degree 2n − 1 per direction exactly.
  for (int n = 1; n <= 3; ++n) {
    const int deg = 2 * n - 1;
    for (int a = 0; a <= deg; ++a) {
      for (int b = 0; b <= deg; ++b) {
        double v = 0;
        for (const auto& q : gauss_rule(n)) v += q.weight * std::pow(q.xi, a) * std::pow(q.eta, b);
        auto exact1 = [](int p) { return p % 2 ? 0.0 : 2.0 / (p + 1); };
        EXPECT_NEAR(v, exact1(a) * exact1(b), 1e-14) << n << " " << a << " " << b;
      }
    }
  }
}

}  // namespace
}  // namespace pageturn::shell
