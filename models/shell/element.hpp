#pragma once
/// @file The 8-node thin-shell element (survey Section 5 and Appendix 8): strain
/// energy, its gradient (internal forces) and Hessian (tangent stiffness), and the
/// element mass and load integrals. Stateless kernels: the model (fem_shell.hpp)
/// owns the mesh and the state and calls these.
///
/// Kinematics (eq. 23, degenerated solid): a point at thickness coordinate
/// z = ζ t/2 of the element is  x(ξ, η, z) = Σ w_i (x_i + z d_i)  with the
/// mid-surface nodes x_i and unit directors (the survey's normals) d_i.
/// Five degrees of freedom per node (eq. 24–25): three displacements u_i and two
/// rotations α_i, β_i about the node's x̂_i, ŷ_i axes (Section 5.4), which turn the
/// director into  d_i(α, β) = exp([θ]×) d_i,  θ = α x̂_i + β ŷ_i, whose first-order
/// part is the survey's  d_i + β x̂_i − α ŷ_i.
///
/// Large deflection — choice and why: a turn rotates elements by up to 180°, so the
/// survey's single small-rotation step (eq. 24) cannot be used as is. We keep its
/// incremental update of positions and normals (every Newton or time step starts
/// a new chart (α, β) = 0 at the current directors, which are then rotated by the
/// exact Rodrigues formula, so they stay unit vectors however far they turn) but
/// measure strain *total-Lagrangian*, against the flat sheet at rest, with the
/// Green–Lagrange tensor. Its gradient and exact Hessian in the current chart are
/// the residual and tangent of a Newton method, so equilibrium iterations converge
/// quadratically to the true nonlinear equilibrium, and the strain is exactly zero
/// for any rigid motion however large (no accumulated drift, unlike summing
/// linear increments). A co-rotational element frame would be the other choice;
/// with a flat reference the total-Lagrangian strain is simpler and exact.
///
/// Strain (eq. 27–29 with the thin-shell truncation): with physical derivatives
/// (the survey's a_i, b_i: J⁻¹ times the ξ, η derivatives of eq. 22)
///   a_X = Σ ∂w_i/∂X x_i,  a_Y = Σ ∂w_i/∂Y x_i,  d_X, d_Y likewise,  d̄ = Σ w_i d_i,
/// the Green–Lagrange strain at height z is ε + z κ (the z² term dropped, t ≪ size):
///   membrane  ε = [½(a_X·a_X − 1), ½(a_Y·a_Y − 1), a_X·a_Y]
///   bending   κ = [a_X·d_X, a_Y·d_Y, a_X·d_Y + a_Y·d_X]
///   shear     γ = [a_X·d̄, a_Y·d̄]
/// in the local axes x̂, ŷ of the flat reference (Section 5.8: for the flat sheet
/// the survey's direction-cosine transform Q of D̂ is the identity, so D̂ of eq. 30
/// is used as it is). Plane stress (D̂₃₃ = 0) with shear correction K, integrated
/// exactly through the thickness (strain is linear in z):
///   W = ½ t εᵀCε + ½ t³/12 κᵀCκ + ½ K G t γᵀγ,   C = E/(1−ν²)[1 ν 0; ν 1 0; 0 0 (1−ν)/2].
///
/// Locking — choice and why: at paper thickness (t = 1e-4 m, element 1e-2 m,
/// slenderness ≈ 100 per element, 1500 per page) full 3 × 3 integration of the
/// shear and membrane terms locks: the element cannot bend without spurious shear
/// or stretching energy. Uniform reduced 2 × 2 Gauss integration of the whole
/// stiffness is the classic cure for the quadratic serendipity element (Zienkiewicz,
/// Taylor & Too 1971; Hughes 1987, §5.3): it samples shear and membrane strain at
/// the Barlow points, where the quadratic element's strains are accurate, and it
/// relaxes the Kirchhoff constraint count to what the element can satisfy. The
/// price is spurious zero-energy modes of a single unsupported element: beyond the
/// six rigid-body modes, the flat element under 2 × 2 has one membrane hourglass
/// (the in-plane hourglass of the 8-node plane element) and one out-of-plane
/// w-hourglass of the 8-node Mindlin plate (tests/models/shell/test_element.cpp
/// counts them in the decoupled in-plane and out-of-plane blocks). Both are
/// non-communicable: they cannot be shared by two neighbouring elements, so an
/// assembled mesh with the spine clamped has none (tested: its stiffness is
/// positive definite).
/// Assumed-strain (MITC8) would remove them at several times the cost; for the
/// page's rectangular, flat-reference mesh reduced integration is enough, as the
/// reference tests (Sze et al. 2004, heavy elastica) show.

#include <array>

#include <Eigen/Core>

#include "models/shell/shape.hpp"

namespace pageturn::shell {

inline constexpr int kDofsPerNode = 5;
inline constexpr int kElementDofs = kNodes * kDofsPerNode;  // 40

using ElementVector = Eigen::Matrix<double, kElementDofs, 1>;
using ElementMatrix = Eigen::Matrix<double, kElementDofs, kElementDofs>;

/// The shell's material: plane-stress isotropic, Reissner–Mindlin shear.
struct ShellMaterial {
  double youngs_modulus = 3.5e9;        ///< E, Pa
  double poisson_ratio = 0.33;          ///< ν
  double thickness = 1e-4;              ///< t, m
  double shear_correction = 5.0 / 6.0;  ///< K
  /// Multiplies the membrane and transverse-shear stiffness (not bending): the
  /// solver's stiffness continuation (shell_solver.cpp); 1 for the real sheet.
  double stiff_scale = 1.0;
};

/// Values of w_i, ∂w_i/∂X, ∂w_i/∂Y at one quadrature point of a flat reference
/// element, and the area weight |J| w_gp.
struct QuadratureSample {
  std::array<double, kNodes> w{}, wx{}, wy{};
  double area = 0;
};

/// The reference (flat, z = 0) element: its quadrature samples for the stiffness
/// rule (2 × 2, reduced) and the mass/load rule (3 × 3). Built once per element.
struct ElementGeometry {
  std::array<QuadratureSample, 4> stiffness;
  std::array<QuadratureSample, 9> mass;
};

/// Builds the samples of the element whose nodes lie at @p X (reference mid-surface,
/// x, y only) with rule @p n for the stiffness (2 normally; 3 for the
/// full-integration comparison in the tests; 1 not allowed).
/// @return false if the Jacobian is not positive at some quadrature point.
bool make_geometry(const std::array<Eigen::Vector2d, kNodes>& X, ElementGeometry& g,
                   int stiffness_rule = 2);

/// Full integration variant (3 × 3 for the stiffness too), used by the tests to show
/// locking and the count of zero-energy modes.
struct FullGeometry {
  std::array<QuadratureSample, 9> stiffness;
};
bool make_full_geometry(const std::array<Eigen::Vector2d, kNodes>& X, FullGeometry& g);

/// The current state of one element's nodes: mid-surface positions, unit directors
/// and the node axes x̂_i, ŷ_i (Section 5.4) that define the rotation dofs α_i, β_i.
struct ElementState {
  std::array<Eigen::Vector3d, kNodes> x, d, ex, ey;
};

/// Node axes of Section 5.4 for director @p n: x̂ = e_y × n normalised, ŷ = n × x̂
/// (the survey writes ẑ × x̂), with the survey's degenerate case n ∥ e_y handled by
/// taking x̂ along the global z axis projected off n.
void node_axes(const Eigen::Vector3d& n, Eigen::Vector3d& ex, Eigen::Vector3d& ey);

/// Rotates @p v by the rotation vector @p theta (Rodrigues' formula, exact for any
/// angle): the director update of every step, which keeps directors unit vectors.
Eigen::Vector3d rotate(const Eigen::Vector3d& v, const Eigen::Vector3d& theta);

/// The eight generalized strains [ε_xx, ε_yy, γ_xy, κ_xx, κ_yy, 2κ_xy, γ_xz, γ_yz] at
/// one sample (see the file comment).
Eigen::Matrix<double, 8, 1> strains(const QuadratureSample& s, const ElementState& st);

/// Strain energy density ½ sᵀĈs per reference area for strains @p s.
double energy_density(const ShellMaterial& m, const Eigen::Matrix<double, 8, 1>& s);

/// Strain energy of the element (sum over the given samples).
template <std::size_t N>
double element_energy(const std::array<QuadratureSample, N>& samples, const ShellMaterial& m,
                      const ElementState& st);

/// Energy, gradient and Hessian with respect to the 40 dofs (u_i, α_i, β_i per node,
/// node-major) at the current chart origin. The Hessian is symmetric: it includes
/// the geometric (initial-stress) terms and the second-order director term.
template <std::size_t N>
double element_energy_gradient_hessian(const std::array<QuadratureSample, N>& samples,
                                       const ShellMaterial& m, const ElementState& st,
                                       ElementVector& gradient, ElementMatrix& hessian);

/// Energy and gradient only (no Hessian: several times cheaper), the same values
/// as element_energy_gradient_hessian.
template <std::size_t N>
double element_energy_gradient(const std::array<QuadratureSample, N>& samples,
                               const ShellMaterial& m, const ElementState& st,
                               ElementVector& gradient);

/// Integrals ∫ w_i w_j dA (consistent mass per unit areal density, eq. 35 without
/// the ρ) and ∫ w_i dA (consistent body-force weights, eq. 39), by 3 × 3 Gauss.
Eigen::Matrix<double, kNodes, kNodes> mass_integrals(const ElementGeometry& g);
Eigen::Matrix<double, kNodes, 1> load_integrals(const ElementGeometry& g);

extern template double element_energy<4>(const std::array<QuadratureSample, 4>&,
                                         const ShellMaterial&, const ElementState&);
extern template double element_energy<9>(const std::array<QuadratureSample, 9>&,
                                         const ShellMaterial&, const ElementState&);
extern template double element_energy_gradient_hessian<4>(const std::array<QuadratureSample, 4>&,
                                                          const ShellMaterial&, const ElementState&,
                                                          ElementVector&, ElementMatrix&);
extern template double element_energy_gradient_hessian<9>(const std::array<QuadratureSample, 9>&,
                                                          const ShellMaterial&, const ElementState&,
                                                          ElementVector&, ElementMatrix&);
extern template double element_energy_gradient<4>(const std::array<QuadratureSample, 4>&,
                                                  const ShellMaterial&, const ElementState&,
                                                  ElementVector&);
extern template double element_energy_gradient<9>(const std::array<QuadratureSample, 9>&,
                                                  const ShellMaterial&, const ElementState&,
                                                  ElementVector&);

}  // namespace pageturn::shell
