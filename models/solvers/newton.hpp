#pragma once
/// @file The static solver's Newton iteration, over SheetEnergy:
/// Levenberg–Marquardt on the total potential energy with the support as an
/// active set of contacts, backtracking of a refused step, and inexact linear
/// solves on request (forcing.hpp).

#include <vector>

#include <Eigen/Core>

#include "models/solvers/sheet_energy.hpp"
#include "models/solvers/sparse_solver.hpp"

namespace pageturn::solvers {

struct NewtonSettings {
  /// The Levenberg–Marquardt shift's unit, 1/s²: the first μ after a refused
  /// step (the square of the sheet's slowest frequency, a step of the time
  /// scale of the sheet's own motion).
  double mu0 = 0;
  /// Largest vertex travel of one step, m: small enough that a linearization
  /// stays valid across it.
  double max_move = 0;
  /// Halvings of a refused step tried before μ is raised.
  int backtrack_steps = 12;
};

enum class NewtonEnd : unsigned char { converged, not_converged, non_finite };

class LevenbergMarquardt {
 public:
  /// Newton from @p x (full positions, changed in place) until every free
  /// vertex's residual force is at most @p tol of its weight, within @p budget
  /// iterations (their number in @p iterations). @p solver solves the linear
  /// systems (its factor is reused across iterations and calls). @p inexact:
  /// Eisenstat–Walker forcing of the linear solves. On not_converged, @p x is
  /// where the iteration stopped.
  NewtonEnd solve(SheetEnergy& sys, ReusedFactorSolver& solver, Eigen::VectorXd& x,
                  const NewtonSettings& s, double tol, int budget, int& iterations, bool inexact);

 private:
  /// @p x + @p alpha · @p p (p on the free dofs) into @p xt, with every free
  /// vertex below the support put on it and added to @p contact (copied into
  /// @p contact_t).
  void trial_point(const SheetEnergy& sys, const Eigen::VectorXd& x, const Eigen::VectorXd& p,
                   double alpha, const std::vector<char>& contact, Eigen::VectorXd& xt,
                   std::vector<char>& contact_t) const;
  /// After step @p p was refused (gᵀp = @p gp, pᵀHp = @p php): the first of
  /// x + p/2, p/4, … that lowers the energy enough, taken into @p x, @p e, @p g
  /// and @p contact; false (nothing changed) when none does.
  bool backtrack(const SheetEnergy& sys, Eigen::VectorXd& x, const NewtonSettings& s,
                 const Eigen::VectorXd& p, double gp, double php, double& e, Eigen::VectorXd& g,
                 std::vector<char>& contact);
  Eigen::VectorXd bt_x_;  ///< backtrack()'s trial state (kept to reuse its storage)
  std::vector<char> bt_contact_;
};

}  // namespace pageturn::solvers
