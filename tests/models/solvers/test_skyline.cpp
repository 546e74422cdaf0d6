// Tests of the profile LDLᵀ factorisation (models/solvers/skyline.hpp): solves
// against a dense reference under any ordering, the diagonal shift, and the
// refusal of a matrix that is not positive definite.
#include "models/solvers/skyline.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

namespace pageturn::shell {
using namespace pageturn::solvers;
namespace {

/// A random sparse symmetric positive definite matrix with a banded-plus-random
/// pattern (lower triangle stored), like an assembled stiffness.
Eigen::SparseMatrix<double> random_spd(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - 4); j < i; ++j) A(i, j) = A(j, i) = u(rng);
  for (int k = 0; k < n; ++k) {
    const int i = pick(rng), j = pick(rng);
    if (i != j) A(i, j) = A(j, i) = u(rng);
  }
  for (int i = 0; i < n; ++i) A(i, i) = A.row(i).cwiseAbs().sum() + 0.5;  // diagonally dominant
  Eigen::SparseMatrix<double> S = A.sparseView();
  Eigen::SparseMatrix<double> L = S.triangularView<Eigen::Lower>();
  L.makeCompressed();
  return L;
}

Eigen::MatrixXd dense(const Eigen::SparseMatrix<double>& lower) {
  Eigen::MatrixXd L(lower);
  Eigen::MatrixXd A = L + L.transpose();
  A.diagonal() = L.diagonal();
  return A;
}

TEST(FemSkyline, SolvesLikeADenseFactorUnderAnyOrdering) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 30 + 20 * trial;
    const auto K = random_spd(n, rng);
    const Eigen::MatrixXd A = dense(K);
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    if (trial % 2) std::shuffle(order.begin(), order.end(), rng);
    SkylineLdlt f;
    f.analyze(K, order);
    EXPECT_GE(f.envelope(), n);
    ASSERT_TRUE(f.factorize(K, 0.0));
    Eigen::VectorXd b = Eigen::VectorXd::Random(n), x;
    f.solve(b, x);
    const Eigen::VectorXd ref = A.ldlt().solve(b);
    EXPECT_LT((x - ref).norm(), 1e-10 * ref.norm()) << "trial " << trial;
    EXPECT_LT((A * x - b).norm(), 1e-10 * b.norm());
    // Refactorising new values on the same pattern: no new analysis needed.
    Eigen::SparseMatrix<double> K2 = K;
    for (int k = 0; k < K2.nonZeros(); ++k) K2.valuePtr()[k] *= 2;
    ASSERT_TRUE(f.factorize(K2, 0.0));
    f.solve(b, x);
    EXPECT_LT((x - 0.5 * ref).norm(), 1e-10 * ref.norm());
  }
}

TEST(FemSkyline, DiagonalShiftIsTheMatrixFactored) {
  std::mt19937 rng(5);
  const auto K = random_spd(40, rng);
  Eigen::MatrixXd A = dense(K);
  const double mu = 0.3;
  A.diagonal() *= 1 + mu;
  std::vector<int> order(40);
  std::iota(order.begin(), order.end(), 0);
  SkylineLdlt f;
  f.analyze(K, order);
  ASSERT_TRUE(f.factorize(K, mu));
  Eigen::VectorXd b = Eigen::VectorXd::Random(40), x;
  f.solve(b, x);
  EXPECT_LT((A * x - b).norm(), 1e-10 * b.norm());
}

TEST(FemSkyline, RefusesAnIndefiniteMatrixUntilShifted) {
  std::mt19937 rng(9);
  auto K = random_spd(25, rng);
  // Make the diagonal entry of row 12 negative: the matrix is indefinite.
  for (Eigen::SparseMatrix<double>::InnerIterator it(K, 12); it; ++it)
    if (it.row() == 12) it.valueRef() = -it.value();
  std::vector<int> order(25);
  std::iota(order.begin(), order.end(), 0);
  SkylineLdlt f;
  f.analyze(K, order);
  EXPECT_FALSE(f.factorize(K, 0.0));
  // A large enough shift does not help a negative diagonal (it is scaled), but
  // a zero one becomes mu: the shift rule of the solver, exercised both ways.
  EXPECT_FALSE(f.factorize(K, 10.0));
  for (Eigen::SparseMatrix<double>::InnerIterator it(K, 12); it; ++it)
    if (it.row() == 12) it.valueRef() = 0;
  EXPECT_FALSE(f.factorize(K, 0.0));
}

}  // namespace
}  // namespace pageturn::shell
