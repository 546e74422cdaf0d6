// Tests of the elastica reference solver (models/solvers/elastica.hpp).
#include "models/solvers/elastica.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "models/core/error.hpp"
#include "tests/models/sze2004.hpp"

namespace pageturn {
using namespace pageturn::solvers;
namespace {

TEST(Elastica, SmallDeflectionHeavyMatchesBeamTheory) {
  // q L^4 / 8 EI, dimensionless: tip sag kappa / 8.
  for (double kappa : {1e-4, 1e-3, 1e-2}) {
    const auto e = heavy_elastica(kappa);
    EXPECT_NEAR(e.tip_z(), -kappa / 8.0, 1e-3 * kappa / 8.0) << "kappa " << kappa;
    // Linear beam: phi'(0) = kappa / 2.
    EXPECT_NEAR(e.root_slope, kappa / 2.0, 1e-3 * kappa);
  }
}

TEST(Elastica, SmallDeflectionTipLoadMatchesBeamTheory) {
  // P L^3 / 3 EI, dimensionless: alpha / 3.
  for (double alpha : {1e-4, 1e-2}) {
    const auto e = tip_loaded_elastica(alpha);
    EXPECT_NEAR(e.tip_z(), -alpha / 3.0, 1e-3 * alpha / 3.0);
  }
}

TEST(Elastica, ClampMomentBalancesTheLoad) {
  // Global moment balance about the clamp: B phi'(0) = int q x ds + P x(L), i.e.
  // phi'(0) = kappa int_0^1 x ds + alpha x(1). Independent of the shooting condition.
  for (double kappa : {1.0, 10.0, 50.0}) {
    const auto e = solve_elastica({kappa, 0.5});
    double integral = 0;
    for (std::size_t k = 0; k + 1 < e.s.size(); ++k)
      integral += 0.5 * (e.x[k] + e.x[k + 1]) * (e.s[k + 1] - e.s[k]);
    EXPECT_NEAR(e.root_slope, kappa * integral + 0.5 * e.tip_x(), 1e-5 * e.root_slope);
  }
}

TEST(Elastica, InextensibleAndConvergedInSteps) {
  const auto coarse = heavy_elastica(30.0, 500);
  const auto fine = heavy_elastica(30.0, 4000);
  EXPECT_NEAR(coarse.tip_z(), fine.tip_z(), 1e-8);
  EXPECT_NEAR(coarse.tip_x(), fine.tip_x(), 1e-8);
  // Arc length is preserved: the tip is at distance < 1 from the clamp and the
  // chord between samples equals the step.
  for (std::size_t k = 0; k + 1 < fine.s.size(); k += 97) {
    const double ds = std::hypot(fine.x[k + 1] - fine.x[k], fine.z[k + 1] - fine.z[k]);
    EXPECT_NEAR(ds, fine.s[k + 1] - fine.s[k], 1e-9);
  }
  EXPECT_LT(std::hypot(fine.tip_x(), fine.tip_z()), 1.0);
}

TEST(Elastica, SagGrowsMonotonicallyWithKappaAndStaysBelowVertical) {
  double prev = 0;
  for (double kappa : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    const auto e = heavy_elastica(kappa);
    EXPECT_LT(e.tip_z(), prev);
    EXPECT_GT(e.tip_x(), 0.0);
    EXPECT_GE(e.tip_z(), -1.0);
    for (double p : e.phi) EXPECT_LE(p, 1.5707963267948966 + 1e-9);
    prev = e.tip_z();
  }
}

TEST(Elastica, DimensionalCantileverScales) {
  // A 0.2 m office80 strip: B = D per metre of width, q = grammage g.
  const double D = 3.5e9 * 1e-12 / (12 * (1 - 0.33 * 0.33));
  const double q = 0.080 * 9.81;
  const auto e = heavy_cantilever(0.2, D, q);
  const auto u = heavy_elastica(q * 0.008 / D);
  EXPECT_NEAR(e.tip_z(), 0.2 * u.tip_z(), 1e-12);
  EXPECT_NEAR(e.z_at(0.1), 0.2 * u.z_at(0.5), 1e-12);
}

TEST(Elastica, RejectsBadLoads) {
  EXPECT_THROW(heavy_elastica(-1.0), InvalidInput);
  EXPECT_THROW(heavy_elastica(std::nan("")), InvalidInput);
  EXPECT_THROW(heavy_elastica(1.0, 3), InvalidInput);
  EXPECT_THROW(heavy_cantilever(0.0, 1.0, 1.0), InvalidInput);
}

TEST(Elastica, MatchesSze2004TipLoadedCantileverTable) {
  const auto rows = reference::read_sze2004();
  ASSERT_EQ(rows.size(), 20u) << "the reference table " << reference::sze2004_path()
                              << " is missing or incomplete";
  const double L = reference::kSzeLength;
  for (const auto& row : rows) {
    const double alpha = row.load_ratio * reference::kSzeMaxLoad * L * L / reference::kSzeBending;
    const auto e = tip_loaded_elastica(alpha);
    // ABAQUS S4R on a 16x1 mesh: agree to 1% of the length.
    EXPECT_NEAR(-L * e.tip_z(), row.w, 0.01 * L) << "P/Pmax " << row.load_ratio;
    EXPECT_NEAR(L * (1.0 - e.tip_x()), row.u, 0.01 * L) << "P/Pmax " << row.load_ratio;
    // and to 1.5% of the value itself where it is not tiny
    if (row.w > 1.0) {
      EXPECT_NEAR(-L * e.tip_z(), row.w, 0.015 * row.w) << "P/Pmax " << row.load_ratio;
    }
  }
}

}  // namespace
}  // namespace pageturn
