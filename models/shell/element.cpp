#include "models/shell/element.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace pageturn::shell {

namespace {

using Vec3 = Eigen::Vector3d;
using Strain = Eigen::Matrix<double, 8, 1>;

/// One sample at (ξ, η) with weight w: derivatives to physical X, Y by the inverse
/// of the 2 × 2 reference Jacobian (eq. 27–28 restricted to the flat mid-surface:
/// the survey's a_i = J⁻¹₁₁ ∂w/∂ξ + J⁻¹₁₂ ∂w/∂η, b_i likewise).
bool make_sample(const std::array<Eigen::Vector2d, kNodes>& X, double xi, double eta, double weight,
                 QuadratureSample& s) {
  const ShapeValues sv = shape(xi, eta);
  Eigen::Matrix2d J = Eigen::Matrix2d::Zero();  // J(α, k) = ∂X_k/∂ξ_α
  for (int i = 0; i < kNodes; ++i) {
    J(0, 0) += sv.dxi[i] * X[i].x();
    J(0, 1) += sv.dxi[i] * X[i].y();
    J(1, 0) += sv.deta[i] * X[i].x();
    J(1, 1) += sv.deta[i] * X[i].y();
  }
  const double det = J.determinant();
  if (!(det > 0)) return false;
  const Eigen::Matrix2d Ji = J.inverse();
  for (int i = 0; i < kNodes; ++i) {
    s.w[i] = sv.w[i];
    s.wx[i] = Ji(0, 0) * sv.dxi[i] + Ji(0, 1) * sv.deta[i];
    s.wy[i] = Ji(1, 0) * sv.dxi[i] + Ji(1, 1) * sv.deta[i];
  }
  s.area = det * weight;
  return true;
}

template <std::size_t N>
bool fill(const std::array<Eigen::Vector2d, kNodes>& X, int n,
          std::array<QuadratureSample, N>& out) {
  const auto rule = gauss_rule(n);
  if (rule.size() != N) return false;
  for (std::size_t q = 0; q < N; ++q) {
    if (!make_sample(X, rule[q].xi, rule[q].eta, rule[q].weight, out[q])) return false;
  }
  return true;
}

struct Kinematics {
  Vec3 aX = Vec3::Zero(), aY = Vec3::Zero(), dX = Vec3::Zero(), dY = Vec3::Zero(),
       dm = Vec3::Zero();
};

Kinematics kinematics(const QuadratureSample& s, const ElementState& st) {
  Kinematics k;
  for (int i = 0; i < kNodes; ++i) {
    k.aX += s.wx[i] * st.x[i];
    k.aY += s.wy[i] * st.x[i];
    k.dX += s.wx[i] * st.d[i];
    k.dY += s.wy[i] * st.d[i];
    k.dm += s.w[i] * st.d[i];
  }
  return k;
}

Strain strains_of(const Kinematics& k) {
  Strain e;
  e << 0.5 * (k.aX.squaredNorm() - 1), 0.5 * (k.aY.squaredNorm() - 1), k.aX.dot(k.aY),
      k.aX.dot(k.dX), k.aY.dot(k.dY), k.aX.dot(k.dY) + k.aY.dot(k.dX), k.aX.dot(k.dm),
      k.aY.dot(k.dm);
  return e;
}

/// Ĉ: the generalized constitutive matrix (eq. 30 integrated through t), block
/// diagonal [t C, t³/12 C, K G t I₂].
struct Constitutive {
  double c11, c12, c33;  // C entries (plane stress, engineering shear)
  double t, t3, shear;
  Strain apply(const Strain& e) const {
    Strain s;
    s[0] = t * (c11 * e[0] + c12 * e[1]);
    s[1] = t * (c12 * e[0] + c11 * e[1]);
    s[2] = t * c33 * e[2];
    s[3] = t3 * (c11 * e[3] + c12 * e[4]);
    s[4] = t3 * (c12 * e[3] + c11 * e[4]);
    s[5] = t3 * c33 * e[5];
    s[6] = shear * e[6];
    s[7] = shear * e[7];
    return s;
  }
};

Constitutive constitutive(const ShellMaterial& m) {
  const double E = m.youngs_modulus, nu = m.poisson_ratio, t = m.thickness;
  const double f = E / (1 - nu * nu);
  return {f,
          f * nu,
          f * (1 - nu) / 2,
          t * m.stiff_scale,
          t * t * t / 12,
          m.shear_correction * E / (2 * (1 + nu)) * t * m.stiff_scale};
}

}  // namespace

bool make_geometry(const std::array<Eigen::Vector2d, kNodes>& X, ElementGeometry& g,
                   int stiffness_rule) {
  if (stiffness_rule != 2) return false;
  return fill(X, 2, g.stiffness) && fill(X, 3, g.mass);
}

bool make_full_geometry(const std::array<Eigen::Vector2d, kNodes>& X, FullGeometry& g) {
  return fill(X, 3, g.stiffness);
}

void node_axes(const Vec3& n, Vec3& ex, Vec3& ey) {
  Vec3 c = Vec3::UnitY().cross(n);
  if (c.norm() < 1e-6) c = Vec3::UnitZ() - Vec3::UnitZ().dot(n) * n;  // n ∥ e_y
  ex = c.normalized();
  ey = n.cross(ex);
}

Vec3 rotate(const Vec3& v, const Vec3& theta) {
  const double a = theta.norm();
  if (a < 1e-300) return v;
  const Vec3 k = theta / a;
  const double c = std::cos(a), s = std::sin(a);
  return c * v + s * k.cross(v) + (1 - c) * k.dot(v) * k;
}

Strain strains(const QuadratureSample& s, const ElementState& st) {
  return strains_of(kinematics(s, st));
}

double energy_density(const ShellMaterial& m, const Strain& e) {
  return 0.5 * e.dot(constitutive(m).apply(e));
}

template <std::size_t N>
double element_energy(const std::array<QuadratureSample, N>& samples, const ShellMaterial& m,
                      const ElementState& st) {
  const Constitutive c = constitutive(m);
  double energy = 0;
  for (const auto& s : samples) {
    const Strain e = strains(s, st);
    energy += 0.5 * s.area * e.dot(c.apply(e));
  }
  return energy;
}

/// Gradient and Hessian. With the strain vector e(q) and generalized stresses
/// σ = Ĉ e, the energy is Σ_q A_q ½ eᵀĈe, so
///   ∇W = Σ A_q Bᵀσ,   ∇²W = Σ A_q (BᵀĈB + Σ_k σ_k ∇²e_k),
/// B = ∂e/∂q (eq. 29's strain–displacement matrix, here of the Green strain).
/// Per node i, with ∂d_i/∂α = −ŷ_i, ∂d_i/∂β = x̂_i and ∂²d_i/∂α² = ∂²d_i/∂β² = −d_i
/// (the exponential map to second order; no mixed term since x̂ ⊥ ŷ):
///   membrane rows depend on u only: ∂(½a_P·a_Q)... = w_P,i a_Q + w_Q,i a_P;
///   bending/shear rows a_P·d_R: ∂/∂u_i = w_P,i d_R, ∂/∂θ_i = w_R,i Wᵢᵀ a_P,
///   with W_i = [−ŷ_i, x̂_i], and second derivatives
///   ∂²/∂u_i∂θ_j = w_P,i w_R,j W_j,  ∂²/∂θ_i² = −w_R,i (a_P·d_i) I₂.
///
/// Cost (the assembly is a large share of a Newton iteration; callgrind on
/// bench_fem shows it): the material part BᵀĈB is built on the lower triangle
/// only, column by column as contiguous axpys (Ĉ applied once per column, the
/// membrane rows skipped in the rotation columns where they are zero), and
/// mirrored once per element, instead of a full 40 × 8 × 40 general product; the
/// gradient alone (@p hessian null: chord steps of the solver) skips every
/// Hessian term.
namespace {

template <std::size_t N>
double gradient_and_maybe_hessian(const std::array<QuadratureSample, N>& samples,
                                  const ShellMaterial& m, const ElementState& st,
                                  ElementVector& gradient, ElementMatrix* hessian) {
  const Constitutive c = constitutive(m);
  gradient.setZero();
  if (hessian) hessian->setZero();
  double energy = 0;
  // Bt[a] = ∂e/∂q_a (8 strains), CBt[a] = Ĉ Bt[a].
  alignas(16) double Bt[kElementDofs][8];
  for (const auto& s : samples) {
    const Kinematics k = kinematics(s, st);
    const Strain e = strains_of(k);
    const Strain sg = c.apply(e);
    energy += 0.5 * s.area * e.dot(sg);

    std::array<double, kNodes> adX{}, adY{};  // a_X·d_i, a_Y·d_i
    for (int i = 0; i < kNodes; ++i) {
      const int o = kDofsPerNode * i;
      const double wx = s.wx[i], wy = s.wy[i], w = s.w[i];
      for (int r = 0; r < 3; ++r) {
        double* b = Bt[o + r];
        b[0] = wx * k.aX[r];
        b[1] = wy * k.aY[r];
        b[2] = wx * k.aY[r] + wy * k.aX[r];
        b[3] = wx * k.dX[r];
        b[4] = wy * k.dY[r];
        b[5] = wx * k.dY[r] + wy * k.dX[r];
        b[6] = wx * k.dm[r];
        b[7] = wy * k.dm[r];
      }
      // Rotation columns: W_iᵀ v = (−ŷ_i·v, x̂_i·v).
      const Vec3& ey = st.ey[i];
      const Vec3& ex = st.ex[i];
      const double eyX = -ey.dot(k.aX), eyY = -ey.dot(k.aY);
      const double exX = ex.dot(k.aX), exY = ex.dot(k.aY);
      double* ba = Bt[o + 3];
      double* bb = Bt[o + 4];
      ba[0] = ba[1] = ba[2] = 0;
      bb[0] = bb[1] = bb[2] = 0;
      ba[3] = wx * eyX;
      bb[3] = wx * exX;
      ba[4] = wy * eyY;
      bb[4] = wy * exY;
      ba[5] = wy * eyX + wx * eyY;
      bb[5] = wy * exX + wx * exY;
      ba[6] = w * eyX;
      bb[6] = w * exX;
      ba[7] = w * eyY;
      bb[7] = w * exY;
      adX[i] = k.aX.dot(st.d[i]);
      adY[i] = k.aY.dot(st.d[i]);
    }
    for (int a = 0; a < kElementDofs; ++a) {
      double g = 0;
      for (int r = 0; r < 8; ++r) g += Bt[a][r] * sg[r];
      gradient[a] += s.area * g;
    }
    if (!hessian) continue;
    ElementMatrix& H = *hessian;

    // Material part BᵀĈB, lower triangle (mirrored after the loop): column b
    // gets Σ_r (Ĉ B)_rb B_r,a for a ≥ b, eight contiguous axpys (B kept row-wise
    // too); the membrane rows are zero in the rotation columns and are skipped.
    alignas(16) double Br[8][kElementDofs];
    for (int a = 0; a < kElementDofs; ++a)
      for (int r = 0; r < 8; ++r) Br[r][a] = Bt[a][r];
    for (int b = 0; b < kElementDofs; ++b) {
      const Strain cb = s.area * c.apply(Eigen::Map<const Strain>(Bt[b]));
      double* col = H.col(b).data();
      const int r0 = b % kDofsPerNode >= 3 ? 3 : 0;
      for (int r = r0; r < 8; ++r) {
        const double f = cb[r];
        const double* br = Br[r];
        for (int a = b; a < kElementDofs; ++a) col[a] += f * br[a];
      }
    }

    // Geometric part Σ σ_k ∇²e_k, lower triangle: u_i u_j (membrane rows) for
    // i ≥ j, θ_j u_i (bending and shear rows, θ after u in each node's block)
    // in the row of the later dof, θ_i θ_i the second-order director term.
    for (int i = 0; i < kNodes; ++i) {
      const int oi = kDofsPerNode * i;
      for (int j = 0; j < kNodes; ++j) {
        const int oj = kDofsPerNode * j;
        if (j <= i) {
          const double huu = sg[0] * s.wx[i] * s.wx[j] + sg[1] * s.wy[i] * s.wy[j] +
                             sg[2] * (s.wx[i] * s.wy[j] + s.wy[i] * s.wx[j]);
          const double a = s.area * huu;
          H(oi, oj) += a;
          H(oi + 1, oj + 1) += a;
          H(oi + 2, oj + 2) += a;
        }
        // u_i θ_j: bending and shear rows.
        const double hut = sg[3] * s.wx[i] * s.wx[j] + sg[4] * s.wy[i] * s.wy[j] +
                           sg[5] * (s.wx[i] * s.wy[j] + s.wy[i] * s.wx[j]) +
                           sg[6] * s.wx[i] * s.w[j] + sg[7] * s.wy[i] * s.w[j];
        const double b = s.area * hut;
        for (int r = 0; r < 3; ++r) {
          const double va = -st.ey[j][r] * b, vb = st.ex[j][r] * b;
          // (u_i,r ; α_j), (u_i,r ; β_j): stored where the row index is larger.
          if (oi + r > oj + 3)
            H(oi + r, oj + 3) += va;
          else
            H(oj + 3, oi + r) += va;
          if (oi + r > oj + 4)
            H(oi + r, oj + 4) += vb;
          else
            H(oj + 4, oi + r) += vb;
        }
      }
      const double htt = -(sg[3] * s.wx[i] * adX[i] + sg[4] * s.wy[i] * adY[i] +
                           sg[5] * (s.wy[i] * adX[i] + s.wx[i] * adY[i]) + sg[6] * s.w[i] * adX[i] +
                           sg[7] * s.w[i] * adY[i]);
      H(oi + 3, oi + 3) += s.area * htt;
      H(oi + 4, oi + 4) += s.area * htt;
    }
  }
  if (hessian) {
    ElementMatrix& H = *hessian;
    for (int b = 0; b < kElementDofs; ++b)
      for (int a = b + 1; a < kElementDofs; ++a) H(b, a) = H(a, b);
  }
  return energy;
}

}  // namespace

template <std::size_t N>
double element_energy_gradient_hessian(const std::array<QuadratureSample, N>& samples,
                                       const ShellMaterial& m, const ElementState& st,
                                       ElementVector& gradient, ElementMatrix& hessian) {
  return gradient_and_maybe_hessian(samples, m, st, gradient, &hessian);
}

template <std::size_t N>
double element_energy_gradient(const std::array<QuadratureSample, N>& samples,
                               const ShellMaterial& m, const ElementState& st,
                               ElementVector& gradient) {
  return gradient_and_maybe_hessian(samples, m, st, gradient, nullptr);
}

template double element_energy<4>(const std::array<QuadratureSample, 4>&, const ShellMaterial&,
                                  const ElementState&);
template double element_energy<9>(const std::array<QuadratureSample, 9>&, const ShellMaterial&,
                                  const ElementState&);
template double element_energy_gradient_hessian<4>(const std::array<QuadratureSample, 4>&,
                                                   const ShellMaterial&, const ElementState&,
                                                   ElementVector&, ElementMatrix&);
template double element_energy_gradient_hessian<9>(const std::array<QuadratureSample, 9>&,
                                                   const ShellMaterial&, const ElementState&,
                                                   ElementVector&, ElementMatrix&);
template double element_energy_gradient<4>(const std::array<QuadratureSample, 4>&,
                                           const ShellMaterial&, const ElementState&,
                                           ElementVector&);
template double element_energy_gradient<9>(const std::array<QuadratureSample, 9>&,
                                           const ShellMaterial&, const ElementState&,
                                           ElementVector&);

Eigen::Matrix<double, kNodes, kNodes> mass_integrals(const ElementGeometry& g) {
  Eigen::Matrix<double, kNodes, kNodes> M = Eigen::Matrix<double, kNodes, kNodes>::Zero();
  for (const auto& s : g.mass) {
    const Eigen::Map<const Eigen::Matrix<double, kNodes, 1>> w(s.w.data());
    M.noalias() += s.area * w * w.transpose();
  }
  return M;
}

Eigen::Matrix<double, kNodes, 1> load_integrals(const ElementGeometry& g) {
  Eigen::Matrix<double, kNodes, 1> f = Eigen::Matrix<double, kNodes, 1>::Zero();
  for (const auto& s : g.mass) {
    for (int i = 0; i < kNodes; ++i) f[i] += s.area * s.w[i];
  }
  return f;
}

}  // namespace pageturn::shell
