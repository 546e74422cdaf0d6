#include "models/dihedral_kernels.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "models/dual.hpp"

namespace pageturn {

namespace {

/// A 3-vector of any scalar (double or Dual) for the templated closed forms.
using std::atan2;
using std::sqrt;

template <class T>
struct V3 {
  T x, y, z;
};
template <class T> V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T> V3<T> scale(const T& s, const V3<T>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T> V3<T> add(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T> T dot(const V3<T>& a, const V3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <class T> V3<T> load(const T* x, int i) { return {x[3 * i], x[3 * i + 1], x[3 * i + 2]}; }
template <class T> void store(T* g, int i, const V3<T>& v) {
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
  const double de = -2.0 * k * ratio;       // ∂E/∂A
  const double d2e = 2.0 * k / rest_area;   // ∂²E/∂A²
  const Eigen::Vector3d v[3] = {a, b, c};
  if (!hess) {
    double x[9], g[9], ar = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) x[3 * i + j] = v[i](j);
    if (!area_gradient(x, g, &ar)) {
      grad->setZero();
      return;
    }
    for (int i = 0; i < 9; ++i) (*grad)(i) = de * g[i];
    return;
  }
  Dual<9> x[9], g[9], ar;
  pack<9>(v, x);
  if (!area_gradient(x, g, &ar)) {
    if (grad) grad->setZero();
    hess->setZero();
    return;
  }
  Vec9 ga;
  for (int i = 0; i < 9; ++i) ga(i) = g[i].v;
  if (grad) *grad = de * ga;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) (*hess)(i, j) = d2e * ga(i) * ga(j) + de * g[i].d[j];
  // Symmetrize the rounding.
  *hess = 0.5 * (*hess + hess->transpose()).eval();
}

double dihedral_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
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
  if (!hess) {
    double x[12], g[12], th = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j) x[3 * i + j] = v[i](j);
    if (!angle_gradient(x, g, &th)) {
      if (energy) *energy = 0;
      if (grad) grad->setZero();
      return;
    }
    const double dt = th - rest_angle;
    if (energy) *energy = weight * dt * dt;
    if (grad)
      for (int i = 0; i < 12; ++i) (*grad)(i) = 2.0 * weight * dt * g[i];
    return;
  }
  Dual<12> x[12], g[12], th;
  pack<12>(v, x);
  if (!angle_gradient(x, g, &th)) {
    if (energy) *energy = 0;
    if (grad) grad->setZero();
    hess->setZero();
    return;
  }
  const double dt = th.v - rest_angle;
  if (energy) *energy = weight * dt * dt;
  Vec12 gt;
  for (int i = 0; i < 12; ++i) gt(i) = g[i].v;
  if (grad) *grad = 2.0 * weight * dt * gt;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) (*hess)(i, j) = 2.0 * weight * (gt(i) * gt(j) + dt * g[i].d[j]);
  *hess = 0.5 * (*hess + hess->transpose()).eval();
}

}  // namespace pageturn
