// What a two-grid preconditioner would do for the fast solver of a mass-spring
// model on a fine grid (default 100x100), where a sparse factorization per
// Newton iteration is what misses the 100 ms per pose target. Not used by the
// solver: a measurement of the direction, on the real matrix.
//
// The matrix: the static Newton matrix (exact Hessian, the contacts with the
// stack pinned, as SpringModel::newton builds it) at the pose of a drag on the
// stack, POSES lattice steps of 0.01 W after the first lift. The preconditioner:
// one V-cycle per conjugate-gradient iteration, i.e. S forward sweeps of block
// Gauss-Seidel (3x3 vertex blocks), the Galerkin coarse correction P^T A P on
// a grid 2x or 4x coarser (bilinear P, a pinned z dof has no coarse part),
// factorized by CHOLMOD, then S backward sweeps (symmetric, so CG applies).
// Printed beside CHOLMOD's factorization of the matrix itself: the setup
// (coarse product and factorization) and CG iterations to a relative residual
// of 1e-3 (an inexact Newton step) and 1e-8, right-hand side of ones; and, to
// see whether a coarse factor could be kept from pose to pose, the same with
// the coarse operator of the pose before (its matrix and contacts).
//   spring_two_grid [MODEL] [NXxNY] [POSES]   (default spring-dihedral 100x100 3)
// CPU time of the process.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "bench/spring_bench.hpp"
#include "models/error.hpp"
#include "models/model.hpp"
#include "models/sparse_solver.hpp"
#include "models/spring_model.hpp"
#include "models/spring_system.hpp"

using namespace pageturn;
using Matrix = ReusedFactorSolver::Matrix;

namespace {

double ms_since(double t0) { return 1e3 * (bench::cpu_seconds() - t0); }

/// Bilinear prolongation from an ncx x ncy vertex grid onto the free dofs of
/// @p sys (grid g), without the pinned z dofs (a coarse dof that no fine dof
/// uses is an empty column: galerkin() gives it a unit diagonal).
Matrix prolongation(const SpringSystem& sys, Grid g, int ncx, int ncy, const std::vector<char>& pinned) {
  std::vector<int> free_index(sys.vertex_count(), -1);
  const auto& fv = sys.free_vertices();
  for (std::size_t f = 0; f < fv.size(); ++f) free_index[fv[f]] = int(f);
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const int v = j * g.nx + i;
      if (free_index[v] < 0) continue;
      const double s = double(i) / (g.nx - 1) * (ncx - 1), r = double(j) / (g.ny - 1) * (ncy - 1);
      const int i0 = std::min(int(s), ncx - 2), j0 = std::min(int(r), ncy - 2);
      const double a = s - i0, b = r - j0;
      const double w[4] = {(1 - a) * (1 - b), a * (1 - b), (1 - a) * b, a * b};
      const int cv[4] = {j0 * ncx + i0, j0 * ncx + i0 + 1, (j0 + 1) * ncx + i0, (j0 + 1) * ncx + i0 + 1};
      for (int c = 0; c < 3; ++c) {
        if (c == 2 && pinned[v]) continue;
        for (int q = 0; q < 4; ++q)
          if (w[q] > 1e-14) t.emplace_back(3 * free_index[v] + c, 3 * cv[q] + c, w[q]);
      }
    }
  Matrix p(3 * int(fv.size()), 3 * ncx * ncy);
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

/// The Galerkin coarse operator Pᵀ A P, with a unit diagonal for a coarse dof
/// P does not use.
Matrix galerkin(const Matrix& a, const Matrix& p) {
  Matrix c = Matrix(p.transpose()) * a * p;
  std::vector<Eigen::Triplet<double>> unit;
  for (Eigen::Index k = 0; k < p.cols(); ++k)
    if (p.outerIndexPtr()[k + 1] == p.outerIndexPtr()[k]) unit.emplace_back(int(k), int(k), 1.0);
  Matrix u(c.rows(), c.cols());
  u.setFromTriplets(unit.begin(), unit.end());
  return c + u;
}

struct TwoGrid {
  const Matrix& a;
  Matrix p, pt;
  Matrix coarse_matrix;
  int sweeps = 1;
  std::vector<Eigen::Matrix3d> block_inverse;
  ReusedFactorSolver coarse;

  /// Smoother and transfer for @p a_, with the coarse operator @p coarse_op
  /// (galerkin(a_, p_) for the two-grid method proper).
  TwoGrid(const Matrix& a_, Matrix p_, Matrix coarse_op, int s)
      : a(a_), p(std::move(p_)), pt(p.transpose()), coarse_matrix(std::move(coarse_op)), sweeps(s) {
    const Eigen::Index nb = a.rows() / 3;
    block_inverse.resize(nb);
    for (Eigen::Index b = 0; b < nb; ++b) {
      Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
      for (int c = 0; c < 3; ++c)
        for (auto k = a.outerIndexPtr()[3 * b + c]; k < a.outerIndexPtr()[3 * b + c + 1]; ++k) {
          const auto r = a.innerIndexPtr()[k];
          if (r / 3 == b) d(r - 3 * b, c) = a.valuePtr()[k];
        }
      block_inverse[b] = d.inverse();
    }
  }
  /// One sweep of block Gauss-Seidel on A z = r (A symmetric: column k is row k).
  void sweep(const Eigen::VectorXd& r, Eigen::VectorXd& z, bool forward) const {
    const Eigen::Index nb = a.rows() / 3;
    const auto* outer = a.outerIndexPtr();
    const auto* inner = a.innerIndexPtr();
    const double* val = a.valuePtr();
    for (Eigen::Index k = 0; k < nb; ++k) {
      const Eigen::Index b = forward ? k : nb - 1 - k;
      Eigen::Vector3d res = r.segment<3>(3 * b);
      for (int c = 0; c < 3; ++c)
        for (auto e = outer[3 * b + c]; e < outer[3 * b + c + 1]; ++e) res(c) -= val[e] * z(inner[e]);
      z.segment<3>(3 * b) += block_inverse[b] * res;
    }
  }
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    z.setZero(r.size());
    for (int s = 0; s < sweeps; ++s) sweep(r, z, true);
    const Eigen::VectorXd rc = pt * (r - a * z);
    Eigen::VectorXd zc = Eigen::VectorXd::Zero(rc.size());
    if (!coarse.solve(coarse_matrix, rc, zc)) throw SolveError("coarse matrix not positive definite");
    z += p * zc;
    for (int s = 0; s < sweeps; ++s) sweep(r, z, false);
  }
};

/// Preconditioned CG from 0; returns the iterations to each of @p targets (-1:
/// not reached in 500 iterations, or a breakdown).
std::vector<int> pcg(const Matrix& a, const Eigen::VectorXd& b, TwoGrid& m, const std::vector<double>& targets) {
  std::vector<int> reached(targets.size(), -1);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size()), r = b, z, d, q;
  m.apply(r, z);
  d = z;
  double rz = r.dot(z);
  const double bn = b.norm();
  for (int it = 1; it <= 500; ++it) {
    q = a * d;
    const double dq = d.dot(q);
    if (!(dq > 0)) break;
    const double alpha = rz / dq;
    x += alpha * d;
    r -= alpha * q;
    const double rel = r.norm() / bn;
    bool all = true;
    for (std::size_t t = 0; t < targets.size(); ++t) {
      if (reached[t] < 0 && rel <= targets[t]) reached[t] = it;
      all = all && reached[t] >= 0;
    }
    if (all) break;
    m.apply(r, z);
    const double rz_new = r.dot(z);
    d = z + (rz_new / rz) * d;
    rz = rz_new;
  }
  return reached;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "spring-dihedral";
  Grid g{100, 100};
  if (argc > 2 && !bench::parse_grid(argv[2], g, 9, 400)) return 2;
  const int poses = argc > 3 ? std::atoi(argv[3]) : 3;
  if (poses < 0 || poses > 100) {
    std::fprintf(stderr, "bad pose count (0..100)\n");
    return 2;
  }
  ModelOptions o;
  o.grid = g;
  o.physics_grid = g;  // the sheet itself, not kSpringPhysicsSide
  o.max_iterations = 200;
  SpringModel* m = nullptr;
  const std::unique_ptr<PageModel> model = bench::make_spring_model(name, o, m);
  if (!model) return 2;
  auto& sys = const_cast<SpringSystem&>(m->system(true));
  // The Newton matrix at the current pose, as SpringModel::newton builds it.
  auto newton_matrix = [&](std::vector<char>& pinned, int& contacts) {
    const Eigen::VectorXd& pos = m->positions();
    pinned.assign(sys.vertex_count(), 0);
    contacts = 0;
    for (int v : sys.free_vertices())
      if (pos(3 * v + 2) <= 0) {
        pinned[v] = 1;
        ++contacts;
      }
    sys.set_pinned_z(pinned);
    sys.assemble(pos, 0.0, 0.0, 1.0);
    Matrix a = sys.matrix();
    sys.set_pinned_z({});
    return a;
  };
  const double w = o.sheet.width;
  double x = 0.95 * w;
  Pose pose;
  Matrix a_before;  // the pose before's, for a coarse operator one pose old
  std::vector<char> pinned_before, pinned;
  int contacts = 0;
  try {
    model->pose_free(pose);
    model->pose(Pointer{x, 0.01, Corner::bottom}, pose);
    for (int k = 0; k < poses; ++k) {
      if (k == poses - 1) a_before = newton_matrix(pinned_before, contacts);
      x -= 0.01 * w;
      model->pose(Pointer{x, 0.01, Corner::bottom}, pose);
    }
  } catch (const SolveError& e) {
    std::fprintf(stderr, "the drag failed: %s\n", e.what());
    return 1;
  }
  const Matrix a = newton_matrix(pinned, contacts);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(a.rows());
  std::printf("%s %dx%d, pointer x = %.4f m after %d steps of 0.01 W: %ld unknowns, %ld nonzeros, %d contacts\n",
              name.c_str(), g.nx, g.ny, x, poses, long(a.rows()), long(a.nonZeros()), contacts);
  {
    ReusedFactorSolver direct;
    Eigen::VectorXd sol = Eigen::VectorXd::Zero(a.rows());
    const double t0 = bench::cpu_seconds();
    const bool ok = direct.solve(a, ones, sol);
    std::printf("  CHOLMOD of the matrix: analysis + factorization + solve %.1f ms%s\n", ms_since(t0),
                ok ? "" : " (not positive definite)");
  }
  std::printf("  two-grid (coarse grid, sweeps): setup ms (P^T A P, coarse factorization), CG iterations "
              "to 1e-3 / 1e-8, ms per iteration\n");
  for (int factor : {2, 4})
    for (int sweeps : {1, 2, -1}) {
      // -1: one sweep, the coarse operator of the pose before (its P^T A P, with
      // its contacts), the smoother of this one: what reusing the coarse factor
      // across poses would give.
      const bool stale = sweeps < 0;
      if (stale && a_before.size() == 0) continue;
      const int ncx = (g.nx - 1 + factor - 1) / factor + 1, ncy = (g.ny - 1 + factor - 1) / factor + 1;
      double t0 = bench::cpu_seconds();
      Matrix p = prolongation(sys, g, ncx, ncy, pinned);
      Matrix coarse_op = stale ? galerkin(a_before, prolongation(sys, g, ncx, ncy, pinned_before)) : galerkin(a, p);
      TwoGrid tg(a, std::move(p), std::move(coarse_op), stale ? 1 : sweeps);
      const double t_rap = ms_since(t0);
      t0 = bench::cpu_seconds();
      Eigen::VectorXd zc = Eigen::VectorXd::Zero(tg.coarse_matrix.rows());
      const bool ok = tg.coarse.solve(tg.coarse_matrix, Eigen::VectorXd::Ones(zc.size()), zc);
      const double t_factor = ms_since(t0);
      const std::string what = stale ? "1 sweep, coarse operator of the pose before"
                                     : std::to_string(sweeps) + (sweeps > 1 ? " sweeps" : " sweep");
      if (!ok) {
        std::printf("  %dx%d, %s: coarse matrix not positive definite\n", ncx, ncy, what.c_str());
        continue;
      }
      t0 = bench::cpu_seconds();
      const std::vector<int> its = pcg(a, ones, tg, {1e-3, 1e-8});
      const double t_cg = ms_since(t0);
      auto count = [](int k) { return k > 0 ? std::to_string(k) : std::string("> 500"); };
      const int n = its[1] > 0 ? its[1] : its[0] > 0 ? its[0] : 500;
      std::printf("  %dx%d (%ld unknowns), %s: %.0f + %.0f ms, %s / %s iterations, %.1f ms each\n", ncx, ncy,
                  long(tg.coarse_matrix.rows()), what.c_str(), t_rap, t_factor, count(its[0]).c_str(),
                  count(its[1]).c_str(), t_cg / n);
    }
  std::printf("  target at 100x100: <= 100 ms per pose (a pose takes ~6 Newton iterations now)\n");
  return 0;
}
