// ReusedFactorSolver (models/solvers/sparse_solver.hpp): exact solves, the old factor
// reused as a preconditioner for a nearby matrix, indefinite matrices reported,
// and CHOLMOD kept on the calling thread.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "models/solvers/sparse_solver.hpp"

namespace pageturn {
using namespace pageturn::solvers;
namespace {

using Matrix = ReusedFactorSolver::Matrix;

/// 3 unknowns per node of an n×n grid coupled to its 8 neighbours (the
/// sparsity of the spring models' Hessians), + shift·I: positive definite for
/// shift > 0 (a graph Laplacian plus a diagonal).
Matrix grid_matrix(int n, double shift, double skew = 0) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j) { return i * n + j; };
  const int size = 3 * n * n;
  Eigen::VectorXd diag = Eigen::VectorXd::Constant(size, shift);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int di = 0; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj) {
          if (di == 0 && dj <= 0) continue;
          const int i2 = i + di, j2 = j + dj;
          if (i2 >= n || j2 < 0 || j2 >= n) continue;
          const int a = id(i, j), b = id(i2, j2);
          const double w = 1.0 + skew * ((a * 7 + b * 3) % 5) / 5.0;
          // A full 3×3 block per pair (−w on the diagonal, −w/4 off it),
          // diagonally dominant: the diagonal gains what the row loses.
          for (int k = 0; k < 3; ++k)
            for (int l = 0; l < 3; ++l) {
              const double v = k == l ? -w : -0.25 * w;
              t.emplace_back(3 * a + k, 3 * b + l, v);
              t.emplace_back(3 * b + l, 3 * a + k, v);
              diag(3 * a + k) += std::abs(v);
              diag(3 * b + l) += std::abs(v);
            }
        }
  for (int k = 0; k < size; ++k) t.emplace_back(k, k, diag(k));
  Matrix m(size, size);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

int thread_count() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return -1;
}

TEST(ReusedFactorSolver, SolvesExactlyAfterAFreshFactorization) {
  const Matrix a = grid_matrix(6, 0.1);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(a.rows(), -1, 2);
  ReusedFactorSolver s;
  Eigen::VectorXd x;
  ASSERT_TRUE(s.solve(a, b, x));
  EXPECT_EQ(s.factorizations(), 1);
  const Eigen::VectorXd dense = Eigen::MatrixXd(a).ldlt().solve(b);
  EXPECT_LT((x - dense).norm(), 1e-10 * dense.norm());
}

TEST(ReusedFactorSolver, ANearbyMatrixIsSolvedWithTheOldFactor) {
  ReusedFactorSolver s;
  Eigen::VectorXd x;
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(3 * 64);
  ASSERT_TRUE(s.solve(grid_matrix(8, 0.1), b, x));
  // Same pattern, values a few percent off: preconditioned CG, no new factor.
  const Matrix near = grid_matrix(8, 0.1, 0.05);
  x.setZero();
  ASSERT_TRUE(s.solve(near, b, x));
  EXPECT_EQ(s.factorizations(), 1);
  EXPECT_GT(s.cg_iterations(), 0);
  EXPECT_LE((b - near * x).norm(), s.tolerance * b.norm() * 1.0001);
  // Far off (every diagonal entry scaled by its own factor in 1 … 10, still
  // positive definite): CG cannot finish in its budget, so it refactorizes.
  Matrix far = near;
  for (int k = 0; k < far.rows(); ++k) far.coeffRef(k, k) *= 1.0 + 0.9 * ((k * 37) % 11);
  ASSERT_TRUE(s.solve(far, b, x));
  EXPECT_EQ(s.factorizations(), 2);
  EXPECT_LE((b - far * x).norm(), 1e-9 * b.norm());
}

TEST(ReusedFactorSolver, AnIndefiniteMatrixIsReportedNotSolved) {
  ReusedFactorSolver s;
  Eigen::VectorXd x;
  const Matrix a = grid_matrix(5, -0.5);  // Laplacian − 0.5 I: indefinite
  EXPECT_FALSE(s.solve(a, Eigen::VectorXd::Ones(a.rows()), x));
  EXPECT_FALSE(s.has_factor());
}

TEST(ReusedFactorSolver, CholmodRunsOnTheCallingThreadOnly) {
  // A 100×100 grid with 3 unknowns per node, the size at which CHOLMOD's
  // supernodal factorization starts OpenMP teams (of 4 threads, in CHOLMOD 3).
  const Matrix a = grid_matrix(100, 1e-3);
  const int before = thread_count();
  ASSERT_GT(before, 0);
  ReusedFactorSolver s;
  Eigen::VectorXd x;
  ASSERT_TRUE(s.solve(a, Eigen::VectorXd::Ones(a.rows()), x));
  EXPECT_EQ(s.factorizations(), 1);
  EXPECT_EQ(thread_count(), before) << "CHOLMOD started threads of its own";
}

TEST(ReusedFactorSolver, SolversOnTwoThreadsGiveTheSameBitsAsOne) {
  // The precompute sweeps one lattice line per core, each with its own solver:
  // a line's poses must not depend on what the other thread is doing (a BLAS
  // that is not safe to call from two threads at once broke this).
  const Matrix a = grid_matrix(20, 0.5, 0.3), a2 = grid_matrix(20, 0.6, 0.4);
  Eigen::VectorXd b(a.rows());
  for (Eigen::Index k = 0; k < b.size(); ++k) b(k) = std::sin(0.37 * double(k));
  auto run = [&](Eigen::VectorXd& out) {
    for (int rep = 0; rep < 40; ++rep) {
      ReusedFactorSolver s;
      Eigen::VectorXd x1, x2;
      ASSERT_TRUE(s.solve(a, b, x1));
      ASSERT_TRUE(s.solve(a2, b, x2));
      out = x1 + x2;
    }
  };
  Eigen::VectorXd alone, first, second;
  run(alone);
  std::thread t([&] { run(first); });
  run(second);
  t.join();
  ASSERT_EQ(alone.size(), a.rows());
  EXPECT_EQ(0, std::memcmp(alone.data(), first.data(), sizeof(double) * alone.size()));
  EXPECT_EQ(0, std::memcmp(alone.data(), second.data(), sizeof(double) * alone.size()));
}

}  // namespace
}  // namespace pageturn
