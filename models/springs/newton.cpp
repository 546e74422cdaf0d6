// The fast solver's Newton iteration on a spring sheet: solvers::LevenbergMarquardt
// with this sheet's shift unit and step cap.
#include <cmath>

#include "models/springs/calibration.hpp"
#include "models/springs/spring_model.hpp"

namespace pageturn::springs {

bool SpringModel::newton(SpringSystem& sys, double tol, int budget, int& iterations, bool inexact) {
  const solvers::NewtonSettings s{std::pow(fundamental_frequency(stock_, sheet()), 2),
                                  static_settings_.substep * sheet().width,
                                  static_settings_.backtrack_steps};
  const solvers::NewtonEnd end =
      newton_.solve(sys, solver_, x_, s, tol, budget, iterations, inexact);
  if (end == solvers::NewtonEnd::non_finite) fail("non-finite energy or force");
  return end == solvers::NewtonEnd::converged;
}

}  // namespace pageturn::springs
