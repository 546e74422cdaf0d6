// Tests of the thin-shell element kernels (models/shell/element.hpp): derivatives
// against finite differences, rigid-body invariance, symmetry and zero-energy
// modes, and the patch test.
#include "models/shell/element.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

namespace pageturn::shell {
using namespace pageturn::shell;
namespace {

using Vec3 = Eigen::Vector3d;
using Nodes2 = std::array<Eigen::Vector2d, kNodes>;

/// Nodes of the straight-sided quadrilateral with corners c[0..3] (ccw).
Nodes2 quad(const std::array<Eigen::Vector2d, 4>& c) {
  Nodes2 X;
  for (int i = 0; i < 4; ++i) X[i] = c[i];
  for (int i = 0; i < 4; ++i) X[4 + i] = 0.5 * (c[i] + c[(i + 1) % 4]);
  return X;
}

Nodes2 rectangle(double a, double b) { return quad({{{0, 0}, {a, 0}, {a, b}, {0, b}}}); }

ElementState rest_state(const Nodes2& X) {
  ElementState st;
  for (int i = 0; i < kNodes; ++i) {
    st.x[i] = Vec3(X[i].x(), X[i].y(), 0);
    st.d[i] = Vec3::UnitZ();
    node_axes(st.d[i], st.ex[i], st.ey[i]);
  }
  return st;
}

/// Applies the chart increment q (u, α, β per node) to @p st.
ElementState apply(const ElementState& st, const ElementVector& q) {
  ElementState out = st;
  for (int i = 0; i < kNodes; ++i) {
    const int o = kDofsPerNode * i;
    out.x[i] += q.segment<3>(o);
    out.d[i] = rotate(st.d[i], q[o + 3] * st.ex[i] + q[o + 4] * st.ey[i]);
    node_axes(out.d[i], out.ex[i], out.ey[i]);
  }
  return out;
}

ShellMaterial thick_material() {
  // A thick plate (t/size = 0.05) keeps membrane, bending and shear eigenvalues
  // within a few decades, so that zero modes can be counted unambiguously.
  return {1.0, 0.3, 0.05, 5.0 / 6.0};
}

/// A moderately large random deformation of the rest state.
ElementState deformed(const Nodes2& X, std::mt19937& rng, double amp) {
  std::uniform_real_distribution<double> u(-amp, amp);
  ElementVector q;
  for (int k = 0; k < kElementDofs; ++k) q[k] = u(rng);
  return apply(rest_state(X), q);
}

TEST(FemElement, GradientAndHessianMatchFiniteDifferences) {
  std::mt19937 rng(7);
  const Nodes2 X = quad({{{0, 0}, {1.1, 0.1}, {1.3, 0.9}, {-0.1, 1.2}}});
  ElementGeometry g;
  ASSERT_TRUE(make_geometry(X, g));
  const ShellMaterial m = thick_material();
  for (int trial = 0; trial < 3; ++trial) {
    const ElementState st = deformed(X, rng, trial == 0 ? 0.0 : 0.3);
    ElementVector grad;
    ElementMatrix hess;
    element_energy_gradient_hessian(g.stiffness, m, st, grad, hess);
    auto E = [&](const ElementVector& q) { return element_energy(g.stiffness, m, apply(st, q)); };
    const double h = 1e-4;
    ElementVector fd;
    ElementMatrix fdh;
    for (int a = 0; a < kElementDofs; ++a) {
      ElementVector ea = ElementVector::Zero();
      ea[a] = h;
      fd[a] = (E(ea) - E(-ea)) / (2 * h);
      for (int b = 0; b < kElementDofs; ++b) {
        ElementVector eb = ElementVector::Zero();
        eb[b] = h;
        fdh(a, b) = (E(ea + eb) - E(ea - eb) - E(eb - ea) + E(-ea - eb)) / (4 * h * h);
      }
    }
    if (trial > 0) {
      EXPECT_GT(grad.norm(), 1e-3);  // a real check: non-zero forces
    }
    EXPECT_LT((grad - fd).norm(), 1e-6 * std::max(1.0, grad.norm())) << "trial " << trial;
    EXPECT_LT((hess - fdh).norm(), 1e-5 * hess.norm()) << "trial " << trial;
    EXPECT_LT((hess - hess.transpose()).norm(), 1e-12 * hess.norm());
    // The gradient-only kernel (the solver's residual) gives the same values.
    ElementVector grad_only;
    EXPECT_DOUBLE_EQ(element_energy_gradient(g.stiffness, m, st, grad_only),
                     E(ElementVector::Zero()));
    EXPECT_LT((grad_only - grad).norm(), 1e-14 * std::max(1.0, grad.norm()));
  }
}

TEST(FemElement, RigidMotionHasNoStrainEnergy) {
  std::mt19937 rng(11);
  const Nodes2 X = quad({{{0, 0}, {1.1, 0.1}, {1.3, 0.9}, {-0.1, 1.2}}});
  ElementGeometry g;
  ASSERT_TRUE(make_geometry(X, g));
  const ShellMaterial m = thick_material();
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 5; ++trial) {
    // Any rotation, including past 90° and to 180°: the page turn's range.
    Vec3 axis(n(rng), n(rng), n(rng));
    const double angle = trial == 4 ? M_PI : 3.0 * trial / 4.0;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    const Vec3 c(n(rng), n(rng), n(rng));
    ElementState st = rest_state(X);
    for (int i = 0; i < kNodes; ++i) {
      st.x[i] = R * st.x[i] + c;
      st.d[i] = R * st.d[i];
      node_axes(st.d[i], st.ex[i], st.ey[i]);
    }
    ElementVector grad;
    ElementMatrix hess;
    const double e = element_energy_gradient_hessian(g.stiffness, m, st, grad, hess);
    EXPECT_NEAR(e, 0.0, 1e-25) << "angle " << angle;
    EXPECT_LT(grad.norm(), 1e-12) << "angle " << angle;
    // and a deformed state is not free: the check can fail.
    EXPECT_GT(element_energy(g.stiffness, m, deformed(X, rng, 0.1)), 1e-6);
  }
}

/// Zero eigenvalues (relative to the largest) of a symmetric matrix.
int zero_modes(const Eigen::MatrixXd& K, double rel = 1e-9) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K);
  const double top = es.eigenvalues().cwiseAbs().maxCoeff();
  int zeros = 0;
  for (int k = 0; k < es.eigenvalues().size(); ++k)
    if (std::abs(es.eigenvalues()[k]) < rel * top) ++zeros;
  return zeros;
}

TEST(FemElement, FullIntegrationHasExactlySixRigidBodyModes) {
  const Nodes2 X = rectangle(1.0, 0.8);
  FullGeometry g;
  ASSERT_TRUE(make_full_geometry(X, g));
  ElementVector grad;
  ElementMatrix K;
  element_energy_gradient_hessian(g.stiffness, thick_material(), rest_state(X), grad, K);
  EXPECT_LT((K - K.transpose()).norm(), 1e-14 * K.norm());
  EXPECT_EQ(zero_modes(K), 6);
}

// With uniform 2 × 2 (reduced) integration the unsupported flat element has, besides
// the six rigid-body modes, two spurious zero-energy modes, both well known for the
// 8-node serendipity element: the in-plane (membrane) hourglass of the 8-node plane
// element, and the out-of-plane "w-hourglass" of the 8-node Mindlin plate. At rest
// the flat element's stiffness decouples into in-plane dofs (u_x, u_y) and
// out-of-plane dofs (u_z, α, β), so each block's zero modes are counted: three rigid
// modes each (translations x, y and rotation about z; translation z and rotations
// about x and y) and one spurious mode each.
TEST(FemElement, ReducedIntegrationHasTwoNamedSpuriousModes) {
  const Nodes2 X = rectangle(1.0, 0.8);
  ElementGeometry g;
  ASSERT_TRUE(make_geometry(X, g));
  ElementVector grad;
  ElementMatrix K;
  element_energy_gradient_hessian(g.stiffness, thick_material(), rest_state(X), grad, K);
  EXPECT_LT((K - K.transpose()).norm(), 1e-14 * K.norm());
  EXPECT_EQ(zero_modes(K), 8);
  std::vector<int> inp, outp;
  for (int i = 0; i < kNodes; ++i) {
    const int o = kDofsPerNode * i;
    inp.insert(inp.end(), {o, o + 1});
    outp.insert(outp.end(), {o + 2, o + 3, o + 4});
  }
  auto sub = [&](const std::vector<int>& r, const std::vector<int>& c) {
    Eigen::MatrixXd S(r.size(), c.size());
    for (std::size_t a = 0; a < r.size(); ++a)
      for (std::size_t b = 0; b < c.size(); ++b) S(a, b) = K(r[a], c[b]);
    return S;
  };
  EXPECT_LT(sub(inp, outp).norm(), 1e-14 * K.norm());  // decoupled at rest
  EXPECT_EQ(zero_modes(sub(inp, inp)), 3 + 1);         // + membrane hourglass
  EXPECT_EQ(zero_modes(sub(outp, outp)), 3 + 1);       // + Mindlin-plate w-hourglass
  // The rigid motions are among them.
  Eigen::Matrix<double, kElementDofs, 6> rigid = Eigen::Matrix<double, kElementDofs, 6>::Zero();
  for (int i = 0; i < kNodes; ++i) {
    const int o = kDofsPerNode * i;
    rigid(o, 0) = 1;
    rigid(o + 1, 1) = 1;
    rigid(o + 2, 2) = 1;
    rigid(o, 3) = -X[i].y();  // rotation about z
    rigid(o + 1, 3) = X[i].x();
    rigid(o + 2, 4) = X[i].y();  // rotation about x: u_z = y, d tilts to −y (α = 1)
    rigid(o + 3, 4) = 1;
    rigid(o + 2, 5) = -X[i].x();  // rotation about y: u_z = −x, d tilts to +x (β = 1)
    rigid(o + 4, 5) = 1;
  }
  EXPECT_LT((K * rigid).norm(), 1e-12 * K.norm());
}

/// Assembles the linear stiffness (the Hessian at rest) of a patch of elements.
struct Patch {
  std::vector<Eigen::Vector2d> nodes;
  std::vector<std::array<int, kNodes>> elements;
};

/// A 2 × 2 patch over the nodes' lattice positions (3·2 − 1 = 5 per side), with
/// the lattice coordinates mapped by @p map.
template <class Map>
Patch patch(Map map) {
  Patch p;
  std::array<std::array<int, 5>, 5> id{};
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) {
      if (i % 2 == 1 && j % 2 == 1) {
        id[j][i] = -1;
        continue;
      }
      id[j][i] = static_cast<int>(p.nodes.size());
      p.nodes.push_back(map(i / 4.0, j / 4.0));
    }
  for (int ej = 0; ej < 2; ++ej)
    for (int ei = 0; ei < 2; ++ei) {
      const int I = 2 * ei, J = 2 * ej;
      p.elements.push_back({id[J][I], id[J][I + 2], id[J + 2][I + 2], id[J + 2][I], id[J][I + 1],
                            id[J + 1][I + 2], id[J + 2][I + 1], id[J + 1][I]});
    }
  return p;
}

Eigen::MatrixXd assemble(const Patch& p, const ShellMaterial& m) {
  const int n = static_cast<int>(p.nodes.size()) * kDofsPerNode;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  for (const auto& e : p.elements) {
    Nodes2 X;
    for (int i = 0; i < kNodes; ++i) X[i] = p.nodes[e[i]];
    ElementGeometry g;
    EXPECT_TRUE(make_geometry(X, g));
    ElementVector grad;
    ElementMatrix Ke;
    element_energy_gradient_hessian(g.stiffness, m, rest_state(X), grad, Ke);
    for (int a = 0; a < kNodes; ++a)
      for (int b = 0; b < kNodes; ++b)
        K.block<5, 5>(5 * e[a], 5 * e[b]) += Ke.block<5, 5>(5 * a, 5 * b);
  }
  return K;
}

bool on_boundary(const Eigen::Vector2d&, int lattice_i, int lattice_j) {
  return lattice_i == 0 || lattice_j == 0 || lattice_i == 4 || lattice_j == 4;
}

/// Patch test: a displacement field the element must represent exactly (constant
/// strain or constant curvature) imposed on every node gives zero force on the
/// interior nodes of the patch, i.e. imposing it on the boundary alone reproduces it
/// inside.
void expect_patch_passes(
    const Patch& p,
    const std::function<Eigen::Matrix<double, 5, 1>(const Eigen::Vector2d&)>& field) {
  const Eigen::MatrixXd K = assemble(p, thick_material());
  Eigen::VectorXd q(K.rows());
  for (std::size_t k = 0; k < p.nodes.size(); ++k) q.segment<5>(5 * k) = field(p.nodes[k]);
  const Eigen::VectorXd f = K * q;
  // Interior nodes: lattice (1..3, 1..3) that exist; node index order is the lattice.
  int k = 0, checked = 0;
  double interior = 0;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) {
      if (i % 2 == 1 && j % 2 == 1) continue;
      if (!on_boundary(p.nodes[k], i, j)) {
        interior = std::max(interior, f.segment<5>(5 * k).cwiseAbs().maxCoeff());
        ++checked;
      }
      ++k;
    }
  EXPECT_GT(checked, 0);
  EXPECT_GT(f.cwiseAbs().maxCoeff(), 1e-6);  // the boundary does feel the field
  EXPECT_LT(interior, 1e-10 * f.cwiseAbs().maxCoeff());
}

TEST(FemElement, SpuriousModesDoNotSurviveAssembly) {
  // Both spurious modes are non-communicable: a free 2 × 2 patch of reduced-
  // integration elements has only the six rigid-body modes.
  const Patch p = patch([](double s, double t) { return Eigen::Vector2d(1.2 * s, 0.9 * t); });
  EXPECT_EQ(zero_modes(assemble(p, thick_material())), 6);
}

TEST(FemElement, MembranePatchTestOnADistortedMesh) {
  // Interior corner node moved off the lattice: non-parallelogram elements.
  const Patch p = patch([](double s, double t) {
    Eigen::Vector2d x(s, t);
    const Eigen::Vector2d shift(0.08, -0.06);
    if (s == 0.5 && t == 0.5) {
      x += shift;
    } else if ((s == 0.5 && (t == 0.25 || t == 0.75)) || (t == 0.5 && (s == 0.25 || s == 0.75))) {
      x += 0.5 * shift;  // keep the edges through the moved node straight
    }
    return x;
  });
  expect_patch_passes(p, [](const Eigen::Vector2d& X) {
    Eigen::Matrix<double, 5, 1> q;
    q << 1e-3 * X.x() + 4e-4 * X.y(), -2e-4 * X.x() + 7e-4 * X.y(), 0, 0, 0;
    return q;
  });
}

TEST(FemElement, BendingPatchTestOnSkewedMesh) {
  // Parallelogram elements of unequal sizes: w = ½(κx X² + 2κxy XY + κy Y²) with the
  // Kirchhoff rotations (β = −∂w/∂X, α = ∂w/∂Y: d = e_z + β x̂ − α ŷ, x̂ = e_x, ŷ = e_y
  // at rest) has constant curvature and zero shear.
  const Patch p = patch([](double s, double t) {
    const double sx = s < 0.5 ? 0.8 * s : 0.4 + 1.2 * (s - 0.5);
    const double ty = t < 0.5 ? 1.4 * t : 0.7 + 0.6 * (t - 0.5);
    return Eigen::Vector2d(sx + 0.3 * ty, ty);
  });
  const double kx = 1.0, ky = -0.4, kxy = 0.2;
  expect_patch_passes(p, [&](const Eigen::Vector2d& X) {
    const double x = X.x(), y = X.y();
    Eigen::Matrix<double, 5, 1> q;
    q << 0, 0, 0.5 * (kx * x * x + 2 * kxy * x * y + ky * y * y), kxy * x + ky * y,
        -(kx * x + kxy * y);
    return q;
  });
}

}  // namespace
}  // namespace pageturn::shell
