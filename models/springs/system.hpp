#pragma once
/// @file The discrete sheet shared by the three mass-spring models (survey §4):
/// lumped masses on the grid's vertices, a list of elements (two-point springs,
/// triangle-area terms, dihedral hinges), gravity, the support, the damping, and
/// the solvers that bring it to rest. The models (basic, bend,
/// dihedral) only decide which elements, constants and integrator.
///
/// Boundary conditions are on whole vertices: a vertex is free or fixed (spine
/// columns, the grabbed corner); fixed vertices keep the position the model puts
/// in x. The support (`stack`) is the unilateral contact z ≥ 0, modelled as the
/// one-sided penalty ½ k_c min(z, 0)² on every free vertex. Why a penalty and not
/// an active set: it is the same smooth energy for all four solvers, so the
/// survey integrators and the static Newton solve exactly the same problem and
/// can be compared pose for pose; with k_c equal to a stretch spring's stiffness
/// (≈ 10⁵ N/m for office80) a vertex carrying its own weight (≈ 10⁻⁴ N) sinks by
/// 10⁻⁹ m, far below anything visible; and it needs no combinatorial bookkeeping
/// inside Newton's line search or an implicit step.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "models/solvers/sheet_energy.hpp"
#include "models/solvers/sparse_solver.hpp"
#include "models/springs/kernels.hpp"

namespace pageturn::springs {

/// How a two-point spring responds to its length.
enum class SpringLaw : unsigned char {
  hooke,         ///< eq. 4, both ways (spring-basic, dihedral edge shear)
  tension_only,  ///< eq. 10 (spring-bend stretch and shear)
  arc_bend,      ///< eq. 11 with the quartic f_b (spring-bend bend springs)
};

struct SpringElement {
  int a = 0, b = 0;
  double rest = 0;  ///< l0, m
  double k = 0;     ///< N/m (hooke, tension_only) or K = B/L² in N (arc_bend)
  SpringLaw law = SpringLaw::hooke;
  bool limited = false;   ///< subject to Provot's strain limit (explicit Euler)
  bool membrane = false;  ///< a stretch/shear spring (scaled by set_membrane_scale)
};

struct AreaElement {
  int a = 0, b = 0, c = 0;
  double rest_area = 0;  ///< A0, m²
  double k = 0;          ///< K_stretch, N/m
};

struct HingeElement {
  int a = 0, b = 0, c = 0, d = 0;  ///< edge (a, b), T1 = (a, b, c), T2 = (b, a, d)
  double rest_angle = 0;
  double weight = 0;  ///< K_bend |l0| / r, N·m
};

/// Relative damping of eq. 12 between two vertices, N·s/m.
struct DampingPair {
  int a = 0, b = 0;
  double c = 0;
};

/// Everything that defines a discrete sheet. Built by a model, then fixed.
struct SpringParts {
  int vertex_count = 0;
  std::vector<double> mass;              ///< kg per vertex
  std::vector<double> absolute_damping;  ///< eq. 5 (and air drag), N·s/m per vertex
  std::vector<SpringElement> springs;
  std::vector<AreaElement> areas;
  std::vector<HingeElement> hinges;
  std::vector<DampingPair> damping_pairs;
  /// Extra fixed, massless vertices after the grid's nx·ny (vertex_count
  /// includes them): the ghost column at x = −hx of a clamped spine.
  std::vector<Eigen::Vector3d> ghosts;
  /// True when the model enforces the clamp itself (ghost column, spine column
  /// fixed, column 1 free); false: the clamp fixes columns 0 and 1.
  bool ghost_clamp = false;
  double gravity = 9.81;  ///< m/s², along −z
  /// A downward dead load on each vertex besides its weight, N (empty: none):
  /// the end-shear cantilever's tip force (SpringModel::set_edge_load). Scaled
  /// with gravity by set_gravity_scale (the static solver's load continuation).
  std::vector<double> dead_load;
  bool support = true;           ///< z ≥ 0 penalty on
  double support_stiffness = 0;  ///< k_c, N/m
  double strain_limit = 0.1;     ///< τc of §4.1.2
  double strain_bound = 0.5;     ///< past this a limited/stretch spring means divergence
};

/// Evaluates the sheet's total potential energy (elements + gravity + support)
/// and its derivatives on the free vertices, and assembles the matrices the
/// solvers need. Stateless apart from cached sparsity.
class SpringSystem final : public solvers::SheetEnergy {
 public:
  using Matrix = Eigen::SparseMatrix<double>;

  SpringSystem(SpringParts parts, std::vector<char> fixed);

  const SpringParts& parts() const { return parts_; }
  int vertex_count() const { return parts_.vertex_count; }
  int free_dofs() const { return 3 * static_cast<int>(free_vertices_.size()); }
  const std::vector<int>& free_vertices() const override { return free_vertices_; }
  const std::vector<double>& vertex_masses() const override { return parts_.mass; }
  bool is_fixed(int v) const { return fixed_[v] != 0; }
  const Eigen::VectorXd& mass_dofs() const override { return mass_dofs_; }  ///< per dof, full
  /// Scales gravity in energy and forces (load continuation of the static
  /// solver); residuals stay measured against the full weight.
  void set_gravity_scale(double s) { gravity_scale_ = s; }
  /// Scales the membrane (stretch/shear springs, area terms): the static
  /// solver's stiffness continuation. 1 is the physical sheet.
  void set_membrane_scale(double s) { membrane_scale_ = s; }
  double gravity_scale() const { return gravity_scale_; }
  /// Replaces SpringParts::dead_load (one entry per vertex, N, finite; empty:
  /// none). @throws InvalidInput for a wrong size or a non-finite entry.
  void set_dead_load(std::vector<double> load);

  /// Total potential energy at @p x (3N, vertex-major).
  double energy(const Eigen::VectorXd& x) const override;
  /// Energy and its gradient (full 3N; fixed vertices' entries are meaningful
  /// too but ignored by the solvers).
  double gradient(const Eigen::VectorXd& x, Eigen::VectorXd& grad) const override;
  /// Damping force −C v (full 3N) for velocities @p v.
  void damping_force(const Eigen::VectorXd& v, Eigen::VectorXd& force) const override;

  /// Which element Hessians assemble() sums (solvers::Linearization): psd
  /// clamps a spring's axial ψ'' and transverse ψ'/l at 0 and keeps a hinge's
  /// and a triangle's Gauss–Newton part 2w ∇θ∇θᵀ (resp. 2K/A0 ∇A∇Aᵀ, dropped for
  /// K < 0); smooth_psd also keeps a tension-only spring's Hooke stiffness in
  /// compression and a bend spring its quartic's slope in extension (see
  /// assemble()), too stiff a model of the energy for Newton's steps (a slack
  /// spring priced as a stretched one).
  using Linearization = solvers::Linearization;
  /// Assembles, on the free dofs, A = m_coef·M + c_coef·C + k_coef·H(x), H
  /// the Hessian of the energy as @p lin says.
  void assemble(const Eigen::VectorXd& x, double m_coef, double c_coef, double k_coef,
                Linearization lin) override;
  void assemble(const Eigen::VectorXd& x, double m_coef, double c_coef, double k_coef) {
    assemble(x, m_coef, c_coef, k_coef, Linearization::exact);
  }
  /// Active contacts of the static solver: a vertex marked in @p mask has its z
  /// held at 0 (on the stack) by assemble(), which decouples its z dof (zero row
  /// and column, k_c on the diagonal), so the Newton step there is 0. Empty: off.
  void set_pinned_z(std::vector<char> mask) override { pinned_z_ = std::move(mask); }
  bool has_support() const override { return parts_.support; }
  double gravity() const override { return parts_.gravity; }
  bool pinned_z(int v) const { return !pinned_z_.empty() && pinned_z_[v] != 0; }
  /// assemble() adds the support's stiffness k_c for z below @p band (m), not
  /// only where the penalty acts (z < 0): for the one linear solve of a BDF2
  /// step. A sheet lying on the stack sinks ~1e-9 m under its own weight and
  /// its vertices cross z = 0 from step to step; k_c toggling on their
  /// diagonals made each step's factor stale one step later (30×30 on the
  /// stack: 401 factorizations in 400 steps, the matrix moved 8% per step;
  /// with a 1 µm band: 99). Forces stay exact; a vertex within the band steps
  /// as if the stack were under it. Not for Newton iterations (Newmark): there a
  /// vertex inside the band would need ~band/(weight/k_c) iterations to settle.
  void set_contact_band(double band) override { contact_band_ = band; }
  const Matrix& matrix() const override { return a_; }
  /// Adds @p m_coef · M to the assembled matrix (the diagonal of the free dofs,
  /// except z dofs pinned by set_pinned_z, whose rows stay decoupled): a
  /// Levenberg–Marquardt shift raised without assembling again.
  void add_mass_shift(double m_coef) override;

  /// Largest strain (l − l0)/l0 over the stretch-type springs (not bend
  /// springs) and, for area terms, |A/A0 − 1|.
  double max_strain(const Eigen::VectorXd& x) const;
  /// True when a flat sheet at @p x has no stiffness out of its plane: no
  /// hinges, and no spring under load (a spring's only out-of-plane stiffness
  /// at flat is its transverse ψ'/l). Provot's sheet (spring-basic), whose bend
  /// springs change length only to second order in the deflection.
  bool flat_has_no_bending_stiffness(const Eigen::VectorXd& x) const;
  /// True when every spring is Hooke's (eq. 4): the energy is twice
  /// continuously differentiable (apart from the support, which the static
  /// solver treats as an active set), so Newton converges fast from farther
  /// away. False with a one-sided law (tension-only stretch, compression-only
  /// bend springs: spring-bend), whose Hessian jumps where a spring goes slack.
  bool energy_is_smooth() const;
  /// Largest |∇E_i| / (m_i g) over free vertices: the residual in units of a
  /// vertex's own weight.
  double relative_residual(const Eigen::VectorXd& grad) const override;
  /// Gershgorin bound on the largest eigenvalue of M⁻¹∇²E at @p x (1/s²).
  double frequency_bound_squared(const Eigen::VectorXd& x);

  /// Provot's strain limit (§4.1.2): moves the ends of limited springs stretched
  /// past τc back to τc (both halfway when both are free, else the free one).
  /// Returns the number of springs corrected.
  int limit_strain(Eigen::VectorXd& x) const override;

  /// Gather/scatter between full (3N) and free (3F) vectors.
  void gather(const Eigen::VectorXd& full, Eigen::VectorXd& reduced) const override;
  void scatter_add(const Eigen::VectorXd& reduced, Eigen::VectorXd& full,
                   double scale = 1) const override;

 private:
  void build_pattern();
  /// The downward force on vertex @p v at full load: its weight and its dead load.
  double downward_load(int v) const {
    return parts_.mass[v] * parts_.gravity + (parts_.dead_load.empty() ? 0.0 : parts_.dead_load[v]);
  }
  /// Offsets into a_'s values of the 3 columns of block (p, q) of free vertices.
  struct Block {
    int col[3];
  };

  SpringParts parts_;
  double gravity_scale_ = 1;
  double membrane_scale_ = 1;
  std::vector<char> pinned_z_;
  double contact_band_ = 0;
  std::vector<char> fixed_;
  std::vector<int> free_index_;     ///< vertex → free number or −1
  std::vector<int> free_vertices_;  ///< free number → vertex
  Eigen::VectorXd mass_dofs_;
  Matrix a_;
  // For each element, its block slots (−1 where a vertex is fixed), in order:
  // springs (4 each: aa, ab, ba, bb), areas (9), hinges (16), damping pairs (4),
  // then one diagonal block per free vertex.
  std::vector<int> spring_slots_, area_slots_, hinge_slots_, pair_slots_, diag_slots_;
  std::vector<Block> blocks_;
};

}  // namespace pageturn::springs
