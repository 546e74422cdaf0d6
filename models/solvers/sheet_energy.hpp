#pragma once
/// @file A discretized sheet as the solvers see it: its potential energy over
/// the vertex positions, the gradient, the Hessian (exact or projected) with
/// the mass and damping assembled into one matrix on the free degrees of
/// freedom, and what time stepping needs besides. The time steppers
/// (steppers.hpp) are written once over this interface; the mass-spring sheet
/// (springs::SpringSystem) implements it.

#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace pageturn::solvers {

/// Which Hessian a matrix assembly sums.
enum class Linearization : unsigned char {
  /// ∇²E itself (indefinite where the sheet buckles or a spring is compressed).
  exact,
  /// Each element's Hessian replaced by a positive semi-definite one (the
  /// projected Newton of ipc-toolkit): a static Newton's fallback where the
  /// exact H + μM is indefinite.
  psd,
  /// As psd, and smooth in x where a one-sided element switches: for the
  /// integrators' step matrices, which should not jump from step to step.
  smooth_psd,
};

/// Positions x are full vectors of 3 entries per vertex (vertex-major);
/// reduced vectors hold only the free vertices' entries, in free_vertices()
/// order.
class SheetEnergy {
 public:
  using Matrix = Eigen::SparseMatrix<double>;
  virtual ~SheetEnergy() = default;

  /// Total potential energy at @p x.
  virtual double energy(const Eigen::VectorXd& x) const = 0;
  /// Energy and its gradient @p grad (full) at @p x.
  virtual double gradient(const Eigen::VectorXd& x, Eigen::VectorXd& grad) const = 0;
  /// Damping force −C v (full) for velocities @p v.
  virtual void damping_force(const Eigen::VectorXd& v, Eigen::VectorXd& force) const = 0;
  /// Assembles, on the free dofs, A = m_coef·M + c_coef·C + k_coef·H(x), H the
  /// Hessian as @p lin says; matrix() returns it.
  virtual void assemble(const Eigen::VectorXd& x, double m_coef, double c_coef, double k_coef,
                        Linearization lin) = 0;
  virtual const Matrix& matrix() const = 0;
  /// The support's stiffness is assembled for z below @p band (m), not only in
  /// contact: a step matrix then does not change as vertices resting on the
  /// support cross z = 0 from step to step. 0: off.
  virtual void set_contact_band(double band) = 0;

  virtual const std::vector<int>& free_vertices() const = 0;
  /// Each vertex's mass, kg, and the masses per dof (full).
  virtual const std::vector<double>& vertex_masses() const = 0;
  virtual const Eigen::VectorXd& mass_dofs() const = 0;
  /// Largest residual force of a free vertex in units of its own weight.
  virtual double relative_residual(const Eigen::VectorXd& grad) const = 0;
  /// A position-based strain limit applied after an explicit step (Provot's,
  /// survey §4.1.2); returns the number of corrections. 0 for a sheet without.
  virtual int limit_strain(Eigen::VectorXd& x) const = 0;

  /// The static Newton's view of the support (z ≥ 0 for the free vertices),
  /// which it treats as an active set of contacts: whether the sheet has one;
  /// holding the z dof of each vertex marked in @p mask in assemble() (a
  /// contact; empty: none); and adding @p m_coef · M to the assembled matrix on
  /// the free dofs not held (a Levenberg–Marquardt shift without assembling
  /// again).
  virtual bool has_support() const = 0;
  virtual void set_pinned_z(std::vector<char> mask) = 0;
  virtual void add_mass_shift(double m_coef) = 0;
  /// Gravity, m/s²: a vertex's weight is its mass times this (residuals are
  /// measured in weights).
  virtual double gravity() const = 0;

  /// Full → reduced, and reduced × @p scale added into full.
  virtual void gather(const Eigen::VectorXd& full, Eigen::VectorXd& reduced) const = 0;
  virtual void scatter_add(const Eigen::VectorXd& reduced, Eigen::VectorXd& full,
                           double scale = 1) const = 0;
};

}  // namespace pageturn::solvers
