#include "models/springs/dihedral_kernels.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "models/solvers/dual.hpp"

namespace pageturn::springs {

using solvers::Dual;
using solvers::value_of;

namespace {

using std::atan2;
using std::sqrt;

/// A 3-vector of any scalar (double or Dual) for the templated closed forms.
template <class T>
struct V3 {
  T x, y, z;
};
template <class T>
V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
V3<T> scale(const T& s, const V3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
V3<T> add(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
T dot(const V3<T>& a, const V3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <class T>
V3<T> load(const T* x, int i) {
  return {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
}
template <class T>
void store(T* g, int i, const V3<T>& v) {
  g[3 * i] = v.x;
  g[3 * i + 1] = v.y;
  g[3 * i + 2] = v.z;
}

/// ∇A of triangle x[0..8] into g; returns false for a (numerically) zero area.
template <class T>
bool area_gradient(const T* x, T* g, T* area) {
  const V3<T> a = load(x, 0), b = load(x, 1), c = load(x, 2);
  const V3<T> n = cross(b - a, c - a);
  const T len2 = dot(n, n);
  const double scale2 = value_of(dot(b - a, b - a)) * value_of(dot(c - a, c - a));
  if (!(value_of(len2) > 1e-28 * scale2) || !(scale2 > 0)) return false;
  const T len = sqrt(len2);
  *area = T(0.5) * len;
  const V3<T> nh = scale(T(1.0) / len, n);
  store(g, 0, scale(T(0.5), cross(nh, c - b)));
  store(g, 1, scale(T(0.5), cross(nh, a - c)));
  store(g, 2, scale(T(0.5), cross(nh, b - a)));
  return true;
}

/// θ and ∇θ of hinge x[0..11] = (a, b, c, d); false when a triangle is degenerate.
template <class T>
bool angle_gradient(const T* x, T* g, T* theta) {
  const V3<T> a = load(x, 0), b = load(x, 1), c = load(x, 2), d = load(x, 3);
  const V3<T> e = b - a;
  const V3<T> n1 = cross(e, c - a);
  const V3<T> n2 = cross(d - a, e);
  const T e2 = dot(e, e);
  const T n1s = dot(n1, n1), n2s = dot(n2, n2);
  const double e2v = value_of(e2);
  if (!(e2v > 0)) return false;
  // Degenerate when a triangle's height is below 1e-12 of the edge.
  if (!(value_of(n1s) > 1e-24 * e2v * e2v) || !(value_of(n2s) > 1e-24 * e2v * e2v)) return false;
  const T el = sqrt(e2);
  const V3<T> eh = scale(T(1.0) / el, e);
  *theta = atan2(dot(cross(n1, n2), eh), dot(n1, n2));
  const V3<T> m1 = scale(T(1.0) / n1s, n1), m2 = scale(T(1.0) / n2s, n2);
  store(g, 2, scale(-el, m1));
  store(g, 3, scale(-el, m2));
  store(g, 0, add(scale(-dot(c - b, eh), m1), scale(-dot(d - b, eh), m2)));
  store(g, 1, add(scale(dot(c - a, eh), m1), scale(dot(d - a, eh), m2)));
  return true;
}

/// [w]×, the matrix of w × ·.
Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

/// Block (i, j) of a symmetric Hessian of 3-vectors, and its mirror (j, i);
/// a diagonal block is symmetrized (its rounding).
template <int N>
void set_symmetric_block(Eigen::Matrix<double, N, N>& h, int i, int j, const Eigen::Matrix3d& blk) {
  if (i == j) {
    h.template block<3, 3>(3 * i, 3 * i) = 0.5 * (blk + blk.transpose());
    return;
  }
  h.template block<3, 3>(3 * i, 3 * j) = blk;
  h.template block<3, 3>(3 * j, 3 * i) = blk.transpose();
}

template <int N>
void pack(const Eigen::Vector3d* v, Dual<N>* x) {
  for (int i = 0; i < N / 3; ++i)
    for (int k = 0; k < 3; ++k) x[3 * i + k] = Dual<N>::variable(v[i](k), 3 * i + k);
}

}  // namespace

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

void area_energy(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 double rest_area, double k, double* energy, Vec9* grad, Mat9* hess) {
  const double area = triangle_area(a, b, c);
  const double ratio = 1.0 - area / rest_area;
  if (energy) *energy = k * rest_area * ratio * ratio;
  if (!grad && !hess) return;
  const double de = -2.0 * k * ratio;      // ∂E/∂A
  const double d2e = 2.0 * k / rest_area;  // ∂²E/∂A²
  const Eigen::Vector3d v[3] = {a, b, c};
  double x[9], g[9], ar = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x[3 * i + j] = v[i](j);
  if (!area_gradient(x, g, &ar)) {
    if (grad) grad->setZero();
    if (hess) hess->setZero();
    return;
  }
  const Vec9 ga = Eigen::Map<const Vec9>(g);
  if (grad) *grad = de * ga;
  if (!hess) return;
  // ∇²A in closed form. With the edge opposite vertex i, e_i = x_{i+2} − x_{i+1}
  // (indices mod 3), n = (b − a) × (c − a) = 2A n̂ and ∂n/∂x_i = [e_i]×:
  //   ∇_i A = ½ n̂ × e_i,
  //   ∂²A/∂x_i∂x_j = −[e_i]× (I − n̂n̂ᵀ) [e_j]× / (4A) + ½ s_ij [n̂]×,
  // s_ij = +1 for j = i + 2, −1 for j = i + 1, 0 for j = i (∂e_i/∂x_j = s_ij I).
  // Closed rather than the forward-mode derivative of ∇A (area_hessian_forward_mode,
  // kept as the tests' reference): the same to rounding in under half the time.
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const Eigen::Vector3d nh = n.normalized();
  const Eigen::Vector3d e[3] = {c - b, a - c, b - a};
  const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - nh * nh.transpose();
  const Eigen::Matrix3d half_n = 0.5 * skew(nh);
  Eigen::Matrix3d ex[3], pex[3];
  for (int i = 0; i < 3; ++i) {
    ex[i] = skew(e[i]);
    pex[i] = proj * ex[i];
  }
  const double inv4a = 1.0 / (4.0 * ar);
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      Eigen::Matrix3d h = -inv4a * ex[i] * pex[j];
      if (j == (i + 2) % 3) h += half_n;
      if (j == (i + 1) % 3) h -= half_n;
      set_symmetric_block(*hess, i, j,
                          de * h + d2e * ga.segment<3>(3 * i) * ga.segment<3>(3 * j).transpose());
    }
}

void area_hessian_forward_mode(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c, double rest_area, double k, Mat9* hess) {
  const double area = triangle_area(a, b, c);
  const double de = -2.0 * k * (1.0 - area / rest_area);
  const double d2e = 2.0 * k / rest_area;
  const Eigen::Vector3d v[3] = {a, b, c};
  Dual<9> x[9], g[9], ar;
  pack<9>(v, x);
  if (!area_gradient(x, g, &ar)) {
    hess->setZero();
    return;
  }
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) (*hess)(i, j) = d2e * g[i].v * g[j].v + de * g[i].d[j];
  *hess = 0.5 * (*hess + hess->transpose()).eval();
}

double dihedral_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d) {
  const Eigen::Vector3d e = b - a;
  const Eigen::Vector3d n1 = e.cross(c - a);
  const Eigen::Vector3d n2 = (d - a).cross(e);
  return std::atan2(n1.cross(n2).dot(e.normalized()), n1.dot(n2));
}

Vec12 dihedral_angle_gradient(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  const Eigen::Vector3d v[4] = {a, b, c, d};
  double x[12], g[12], th = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) x[3 * i + j] = v[i](j);
  Vec12 out = Vec12::Zero();
  if (angle_gradient(x, g, &th))
    for (int i = 0; i < 12; ++i) out(i) = g[i];
  return out;
}

void hinge_energy(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& d, double rest_angle, double weight, double* energy,
                  Vec12* grad, Mat12* hess) {
  const Eigen::Vector3d v[4] = {a, b, c, d};
  double x[12], g[12], th = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) x[3 * i + j] = v[i](j);
  if (!angle_gradient(x, g, &th)) {
    if (energy) *energy = 0;
    if (grad) grad->setZero();
    if (hess) hess->setZero();
    return;
  }
  const double dt = th - rest_angle;
  if (energy) *energy = weight * dt * dt;
  const Vec12 gt = Eigen::Map<const Vec12>(g);
  if (grad) *grad = 2.0 * weight * dt * gt;
  if (!hess) return;
  // ∇²θ in closed form: the derivative of the gradient above (Bridson et al.
  // 2003), block (i, j) = ∂(∇_i θ)/∂x_j. Write ∇_i θ = α_i m1 + β_i m2 with
  // m_k = N_k/|N_k|², (α, β) = (−(c − b)·ê, −(d − b)·ê) for a,
  // ((c − a)·ê, (d − a)·ê) for b, (−|e|, 0) for c, (0, −|e|) for d. Then
  //   ∂(∇_i θ)/∂x_j = m1 ∇_jα_iᵀ + α_i ∂m1/∂x_j + m2 ∇_jβ_iᵀ + β_i ∂m2/∂x_j,
  //   ∂m_k/∂x_j = (I − 2 N̂_k N̂_kᵀ)/|N_k|² ∂N_k/∂x_j,
  // with ∂N1/∂(a, b, c, d) = ([c − b]×, [a − c]×, [e]×, 0) for
  // N1 = e × (c − a), ∂N2/∂(a, b, c, d) = ([b − d]×, [d − a]×, 0, −[e]×) for
  // N2 = (d − a) × e, and, with P = I − êêᵀ, ∂ê/∂b = −∂ê/∂a = P/|e|,
  // ∂|e|/∂b = −∂|e|/∂a = ê. Closed rather than the forward-mode derivative of ∇θ
  // (hinge_hessian_forward_mode, kept as the tests' reference): the same to
  // rounding in under half the time per hinge, which spring-dihedral's exact
  // assembly feels (tools/spring_step_costs).
  const Eigen::Vector3d e = b - a;
  const double el = e.norm();
  const Eigen::Vector3d eh = e / el;
  const Eigen::Vector3d n1 = e.cross(c - a), n2 = (d - a).cross(e);
  const double s1 = n1.squaredNorm(), s2 = n2.squaredNorm();
  const Eigen::Vector3d m1 = n1 / s1, m2 = n2 / s2;
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d q1 = (id - (2.0 / s1) * n1 * n1.transpose()) / s1;
  const Eigen::Matrix3d q2 = (id - (2.0 / s2) * n2 * n2.transpose()) / s2;
  // ∂m1/∂x_j and ∂m2/∂x_j (j = a, b, c, d; zero where N_k does not depend on x_j).
  Eigen::Matrix3d dm1[4], dm2[4];
  dm1[0] = q1 * skew(c - b);
  dm1[1] = q1 * skew(a - c);
  dm1[2] = q1 * skew(e);
  dm1[3].setZero();
  dm2[0] = q2 * skew(b - d);
  dm2[1] = q2 * skew(d - a);
  dm2[2].setZero();
  dm2[3] = -q2 * skew(e);
  const Eigen::Matrix3d pe = (id - eh * eh.transpose()) / el;
  const double alpha[4] = {-(c - b).dot(eh), (c - a).dot(eh), -el, 0.0};
  const double beta[4] = {-(d - b).dot(eh), (d - a).dot(eh), 0.0, -el};
  // ∇_j α_i and ∇_j β_i, [i][j].
  Eigen::Vector3d da[4][4], db[4][4];
  for (auto& row : da)
    for (auto& z : row) z.setZero();
  for (auto& row : db)
    for (auto& z : row) z.setZero();
  da[0][0] = pe * (c - b);
  da[0][1] = eh - pe * (c - b);
  da[0][2] = -eh;
  db[0][0] = pe * (d - b);
  db[0][1] = eh - pe * (d - b);
  db[0][3] = -eh;
  da[1][0] = -eh - pe * (c - a);
  da[1][1] = pe * (c - a);
  da[1][2] = eh;
  db[1][0] = -eh - pe * (d - a);
  db[1][1] = pe * (d - a);
  db[1][3] = eh;
  da[2][0] = eh;
  da[2][1] = -eh;
  db[3][0] = eh;
  db[3][1] = -eh;
  const double c2 = 2.0 * weight;
  for (int i = 0; i < 4; ++i)
    for (int j = i; j < 4; ++j) {
      const Eigen::Matrix3d h = m1 * da[i][j].transpose() + alpha[i] * dm1[j] +
                                m2 * db[i][j].transpose() + beta[i] * dm2[j];
      set_symmetric_block(*hess, i, j,
                          c2 * (gt.segment<3>(3 * i) * gt.segment<3>(3 * j).transpose() + dt * h));
    }
}

void hinge_hessian_forward_mode(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c, const Eigen::Vector3d& d,
                                double rest_angle, double weight, Mat12* hess) {
  const Eigen::Vector3d v[4] = {a, b, c, d};
  Dual<12> x[12], g[12], th;
  pack<12>(v, x);
  if (!angle_gradient(x, g, &th)) {
    hess->setZero();
    return;
  }
  const double dt = th.v - rest_angle;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) (*hess)(i, j) = 2.0 * weight * (g[i].v * g[j].v + dt * g[i].d[j]);
  *hess = 0.5 * (*hess + hess->transpose()).eval();
}

}  // namespace pageturn::springs
