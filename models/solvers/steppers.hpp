#pragma once
/// @file The time integrators of the survey, written once over SheetEnergy:
/// symplectic (explicit) Euler with a strain limit (§4.1), BDF2 linearized once
/// per step (§4.2, Choi & Ko) and average-acceleration Newmark solved by
/// inexact Newton (§4.3).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/solvers/sheet_energy.hpp"
#include "models/solvers/sparse_solver.hpp"

namespace pageturn::solvers {

enum class StepperKind : unsigned char { explicit_euler, bdf2, newmark };

/// What a time step works on: the model's state and linear solver, and the
/// pose's drive of its held vertices. The members keep the model's names (x_, v_,
/// solver_) so that a step reads as the equations it implements.
struct StepContext {
  SheetEnergy& sys;
  Eigen::VectorXd& x_;
  Eigen::VectorXd& v_;
  ReusedFactorSolver& solver_;
  double dt;
  double tol_;                                   ///< the model's rest tolerance
  double step_force;                             ///< what a step's linear solves must resolve, N
  double contact_band;                           ///< BDF2's (IntegratorSettings::bdf2_contact_band)
  std::function<void(int)> move_corner;          ///< the corner to where it is at step n
  std::function<void(const std::string&)> fail;  ///< SpringModel::fail (throws)
};

/// One integrator: advances the state by one time step. The loop around it
/// (e.g. springs::SpringModel::integrate) drives the held vertices, decides
/// rest and detects divergence; a stepper keeps only its own history.
class Stepper {
 public:
  explicit Stepper(StepContext& c)
      : c_(c),
        sys(c.sys),
        x_(c.x_),
        v_(c.v_),
        solver_(c.solver_),
        dt(c.dt),
        fv(c.sys.free_vertices()),
        mass(c.sys.vertex_masses()),
        m(c.sys.mass_dofs()) {
    sys.gather(m, mr);
  }
  virtual ~Stepper() = default;
  Stepper(const Stepper&) = delete;
  Stepper& operator=(const Stepper&) = delete;
  /// Step @p n (from 1), @p g the energy gradient at the current positions.
  virtual void step(int n, Eigen::VectorXd& g) = 0;

 protected:
  void move_corner(int n) const { c_.move_corner(n); }
  void fail(const std::string& why) const { c_.fail(why); }

  StepContext& c_;
  SheetEnergy& sys;
  Eigen::VectorXd& x_;
  Eigen::VectorXd& v_;
  ReusedFactorSolver& solver_;
  const double dt;
  const std::vector<int>& fv;
  const std::vector<double>& mass;  ///< per vertex, kg
  const Eigen::VectorXd& m;
  Eigen::VectorXd mr;  ///< the masses on the free dofs
  Eigen::VectorXd fd;  ///< scratch: the damping force
};

/// A stepper of @p kind on @p c (which it keeps a reference to).
std::unique_ptr<Stepper> make_stepper(StepperKind kind, StepContext& c);

}  // namespace pageturn::solvers
