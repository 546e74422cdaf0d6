#include "models/springs/system.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "models/core/error.hpp"
#include "models/springs/dihedral_kernels.hpp"

namespace pageturn::springs {

namespace {

using Eigen::Vector3d;

Vector3d at(const Eigen::VectorXd& x, int v) { return x.segment<3>(3 * v); }

SpringScalar law_of(const SpringElement& s, double l, double membrane_scale) {
  const double k = s.membrane ? s.k * membrane_scale : s.k;
  switch (s.law) {
    case SpringLaw::hooke: return hooke(l, s.rest, k);
    case SpringLaw::tension_only: return tension_only(l, s.rest, k);
    case SpringLaw::arc_bend: return arc_bend(l, s.rest, k, bend_quartic());
  }
  return {};
}

}  // namespace

SpringSystem::SpringSystem(SpringParts parts, std::vector<char> fixed)
    : parts_(std::move(parts)), fixed_(std::move(fixed)) {
  const int n = parts_.vertex_count;
  assert(static_cast<int>(fixed_.size()) == n);
  assert(static_cast<int>(parts_.mass.size()) == n);
  if (parts_.absolute_damping.empty()) parts_.absolute_damping.assign(n, 0.0);
  free_index_.assign(n, -1);
  for (int v = 0; v < n; ++v) {
    if (!fixed_[v]) {
      free_index_[v] = static_cast<int>(free_vertices_.size());
      free_vertices_.push_back(v);
    }
  }
  mass_dofs_.resize(3 * n);
  for (int v = 0; v < n; ++v) mass_dofs_.segment<3>(3 * v).setConstant(parts_.mass[v]);
  build_pattern();
}

void SpringSystem::set_dead_load(std::vector<double> load) {
  if (!load.empty() && static_cast<int>(load.size()) != parts_.vertex_count)
    fail_input("a dead load needs one entry per vertex (" + std::to_string(parts_.vertex_count) +
               "), got " + std::to_string(load.size()));
  for (double f : load)
    if (!std::isfinite(f)) fail_input("a dead load must be finite");
  parts_.dead_load = std::move(load);
}

void SpringSystem::build_pattern() {
  std::unordered_map<long long, int> ids;
  std::vector<std::pair<int, int>> pairs;
  const long long nf = static_cast<long long>(free_vertices_.size());
  auto id = [&](int va, int vb) -> int {
    const int fp = free_index_[va], fq = free_index_[vb];
    if (fp < 0 || fq < 0) return -1;
    const long long key = fp * nf + fq;
    auto [it, inserted] = ids.emplace(key, static_cast<int>(pairs.size()));
    if (inserted) pairs.emplace_back(fp, fq);
    return it->second;
  };
  auto add_element = [&](std::vector<int>& slots, std::initializer_list<int> vs) {
    for (int p : vs)
      for (int q : vs) slots.push_back(id(p, q));
  };
  for (const auto& s : parts_.springs) add_element(spring_slots_, {s.a, s.b});
  for (const auto& t : parts_.areas) add_element(area_slots_, {t.a, t.b, t.c});
  for (const auto& h : parts_.hinges) add_element(hinge_slots_, {h.a, h.b, h.c, h.d});
  for (const auto& d : parts_.damping_pairs) add_element(pair_slots_, {d.a, d.b});
  for (int v : free_vertices_) diag_slots_.push_back(id(v, v));

  const int dofs = free_dofs();
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(pairs.size() * 9);
  for (auto [fp, fq] : pairs)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) trip.emplace_back(3 * fp + r, 3 * fq + c, 1.0);
  a_.resize(dofs, dofs);
  a_.setFromTriplets(trip.begin(), trip.end());
  a_.makeCompressed();
  blocks_.resize(pairs.size());
  const auto* outer = a_.outerIndexPtr();
  const auto* inner = a_.innerIndexPtr();
  for (std::size_t b = 0; b < pairs.size(); ++b) {
    const auto [fp, fq] = pairs[b];
    for (int c = 0; c < 3; ++c) {
      const int col = 3 * fq + c;
      const auto* first = inner + outer[col];
      const auto* last = inner + outer[col + 1];
      const auto* pos = std::lower_bound(first, last, 3 * fp);
      assert(pos != last && *pos == 3 * fp);
      blocks_[b].col[c] = static_cast<int>(pos - inner);
    }
  }
}

double SpringSystem::energy(const Eigen::VectorXd& x) const {
  double e = 0;
  for (const auto& s : parts_.springs)
    e += law_of(s, (at(x, s.b) - at(x, s.a)).norm(), membrane_scale_).energy;
  for (const auto& t : parts_.areas) {
    double et = 0;
    area_energy(at(x, t.a), at(x, t.b), at(x, t.c), t.rest_area, t.k * membrane_scale_, &et,
                nullptr, nullptr);
    e += et;
  }
  for (const auto& h : parts_.hinges) {
    double eh = 0;
    hinge_energy(at(x, h.a), at(x, h.b), at(x, h.c), at(x, h.d), h.rest_angle, h.weight, &eh,
                 nullptr, nullptr);
    e += eh;
  }
  for (int v = 0; v < parts_.vertex_count; ++v) {
    const double z = x(3 * v + 2);
    e += downward_load(v) * gravity_scale_ * z;
    if (parts_.support && !fixed_[v] && z < 0) e += 0.5 * parts_.support_stiffness * z * z;
  }
  return e;
}

double SpringSystem::gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  g.setZero(x.size());
  double e = 0;
  for (const auto& s : parts_.springs) {
    const Vector3d xa = at(x, s.a), xb = at(x, s.b);
    const SpringScalar sc = law_of(s, (xb - xa).norm(), membrane_scale_);
    if (sc.d1 == 0.0 && sc.energy == 0.0) continue;
    Vector3d gb;
    spring_derivatives(xa, xb, s.rest, sc, &gb, nullptr);
    e += sc.energy;
    g.segment<3>(3 * s.b) += gb;
    g.segment<3>(3 * s.a) -= gb;
  }
  for (const auto& t : parts_.areas) {
    double et = 0;
    Vec9 gt;
    area_energy(at(x, t.a), at(x, t.b), at(x, t.c), t.rest_area, t.k * membrane_scale_, &et, &gt,
                nullptr);
    e += et;
    g.segment<3>(3 * t.a) += gt.segment<3>(0);
    g.segment<3>(3 * t.b) += gt.segment<3>(3);
    g.segment<3>(3 * t.c) += gt.segment<3>(6);
  }
  for (const auto& h : parts_.hinges) {
    double eh = 0;
    Vec12 gh;
    hinge_energy(at(x, h.a), at(x, h.b), at(x, h.c), at(x, h.d), h.rest_angle, h.weight, &eh, &gh,
                 nullptr);
    e += eh;
    g.segment<3>(3 * h.a) += gh.segment<3>(0);
    g.segment<3>(3 * h.b) += gh.segment<3>(3);
    g.segment<3>(3 * h.c) += gh.segment<3>(6);
    g.segment<3>(3 * h.d) += gh.segment<3>(9);
  }
  for (int v = 0; v < parts_.vertex_count; ++v) {
    const double z = x(3 * v + 2);
    const double load = downward_load(v) * gravity_scale_;
    e += load * z;
    g(3 * v + 2) += load;
    if (parts_.support && !fixed_[v] && z < 0) {
      e += 0.5 * parts_.support_stiffness * z * z;
      g(3 * v + 2) += parts_.support_stiffness * z;
    }
  }
  return e;
}

void SpringSystem::damping_force(const Eigen::VectorXd& v, Eigen::VectorXd& f) const {
  f.setZero(v.size());
  for (int i = 0; i < parts_.vertex_count; ++i)
    f.segment<3>(3 * i) -= parts_.absolute_damping[i] * v.segment<3>(3 * i);
  for (const auto& d : parts_.damping_pairs) {
    const Vector3d fa = relative_damping_force(at(v, d.a), at(v, d.b), d.c);
    f.segment<3>(3 * d.a) += fa;
    f.segment<3>(3 * d.b) -= fa;
  }
}

void SpringSystem::assemble(const Eigen::VectorXd& x, double m_coef, double c_coef, double k_coef,
                            Linearization lin) {
  const bool project = lin != Linearization::exact;
  double* val = a_.valuePtr();
  std::fill(val, val + a_.nonZeros(), 0.0);
  auto scatter = [&](const int* slots, int nv, const auto& h, double coef) {
    for (int p = 0; p < nv; ++p)
      for (int q = 0; q < nv; ++q) {
        const int b = slots[p * nv + q];
        if (b < 0) continue;
        for (int c = 0; c < 3; ++c) {
          double* col = val + blocks_[b].col[c];
          for (int r = 0; r < 3; ++r) col[r] += coef * h(3 * p + r, 3 * q + c);
        }
      }
  };
  if (k_coef != 0.0) {
    Eigen::Matrix<double, 6, 6> hs;
    for (std::size_t i = 0; i < parts_.springs.size(); ++i) {
      const auto& s = parts_.springs[i];
      const Vector3d xa = at(x, s.a), xb = at(x, s.b);
      const double l = (xb - xa).norm();
      SpringScalar sc = law_of(s, l, membrane_scale_);
      if (project) {
        // psd: ψ'' and ψ'/l clamped at 0 (below). smooth_psd: smooth as well
        // as positive semi-definite, so that the matrix of an
        // implicit step does not jump when a one-sided spring switches (which
        // would make every step refactorize): a tension-only spring keeps its
        // Hooke stiffness in compression, a bend spring its quartic's slope
        // without the onset spike (kernels.hpp) and, in extension, the
        // slope at the onset (s = 1): on a nearly flat sheet the bend springs
        // sit at l ≈ l0 and switch on and off from step to step, so that with
        // 0 in extension each factor would be stale one step later. Transverse
        // terms ≥ 0. The forces stay exact, so the equilibrium is unchanged;
        // only the step's linearization is stiffer (more implicit damping).
        if (lin == Linearization::smooth_psd) {
          if (s.law == SpringLaw::tension_only) {
            sc.d2 = s.membrane ? s.k * membrane_scale_ : s.k;
          } else if (s.law == SpringLaw::arc_bend) {
            sc.d2 = -s.k * bend_quartic().slope(std::min(l / s.rest, 1.0)) / s.rest;
          }
        }
        sc.d2 = std::max(sc.d2, 0.0);
        sc.d1 = std::max(sc.d1, 0.0);
      }
      if (sc.d1 == 0.0 && sc.d2 == 0.0) continue;
      Eigen::Matrix3d k;
      spring_derivatives(xa, xb, s.rest, sc, nullptr, &k);
      hs << k, -k, -k, k;
      scatter(&spring_slots_[4 * i], 2, hs, k_coef);
    }
    Mat9 ht;
    for (std::size_t i = 0; i < parts_.areas.size(); ++i) {
      const auto& t = parts_.areas[i];
      if (project) {
        if (t.k <= 0) continue;
        Vec9 ga;
        area_energy(at(x, t.a), at(x, t.b), at(x, t.c), t.rest_area, 1.0, nullptr, &ga, nullptr);
        // ∇E = 2K (A/A0 − 1) ∇A with K = 1 gives ∇A up to that factor: rebuild ∇A.
        const double ratio = triangle_area(at(x, t.a), at(x, t.b), at(x, t.c)) / t.rest_area - 1;
        if (std::abs(ratio) < 1e-12) continue;
        const Vec9 grad_a = ga / (2 * ratio);
        ht = (2 * t.k * membrane_scale_ / t.rest_area) * grad_a * grad_a.transpose();
      } else {
        area_energy(at(x, t.a), at(x, t.b), at(x, t.c), t.rest_area, t.k * membrane_scale_, nullptr,
                    nullptr, &ht);
      }
      scatter(&area_slots_[9 * i], 3, ht, k_coef);
    }
    Mat12 hh;
    for (std::size_t i = 0; i < parts_.hinges.size(); ++i) {
      const auto& h = parts_.hinges[i];
      if (project) {
        const Vec12 gt = dihedral_angle_gradient(at(x, h.a), at(x, h.b), at(x, h.c), at(x, h.d));
        hh = (2 * h.weight) * gt * gt.transpose();
      } else {
        hinge_energy(at(x, h.a), at(x, h.b), at(x, h.c), at(x, h.d), h.rest_angle, h.weight,
                     nullptr, nullptr, &hh);
      }
      scatter(&hinge_slots_[16 * i], 4, hh, k_coef);
    }
  }
  if (c_coef != 0.0) {
    Eigen::Matrix<double, 6, 6> hd;
    const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
    for (std::size_t i = 0; i < parts_.damping_pairs.size(); ++i) {
      const double c = parts_.damping_pairs[i].c;
      hd << c * id, -c * id, -c * id, c * id;
      scatter(&pair_slots_[4 * i], 2, hd, c_coef);
    }
  }
  for (std::size_t f = 0; f < free_vertices_.size(); ++f) {
    const int v = free_vertices_[f];
    const auto& blk = blocks_[diag_slots_[f]];
    double diag[3] = {m_coef * parts_.mass[v] + c_coef * parts_.absolute_damping[v],
                      m_coef * parts_.mass[v] + c_coef * parts_.absolute_damping[v],
                      m_coef * parts_.mass[v] + c_coef * parts_.absolute_damping[v]};
    // The support's stiffness where the penalty acts (z < 0), or within the
    // contact band above it (set_contact_band).
    if (k_coef != 0.0 && parts_.support && x(3 * v + 2) < contact_band_)
      diag[2] += k_coef * parts_.support_stiffness;
    for (int c = 0; c < 3; ++c) val[blk.col[c] + c] += diag[c];
  }
  if (!pinned_z_.empty()) {
    std::vector<char> pinned_dof(a_.rows(), 0);
    bool any = false;
    for (std::size_t f = 0; f < free_vertices_.size(); ++f)
      if (pinned_z_[free_vertices_[f]]) {
        pinned_dof[3 * f + 2] = 1;
        any = true;
      }
    if (any) {
      const auto* outer = a_.outerIndexPtr();
      const auto* inner = a_.innerIndexPtr();
      for (Eigen::Index col = 0; col < a_.outerSize(); ++col)
        for (auto k = outer[col]; k < outer[col + 1]; ++k)
          if (pinned_dof[col] || pinned_dof[inner[k]])
            val[k] = inner[k] == col ? std::max(parts_.support_stiffness, 1.0) : 0.0;
    }
  }
}

void SpringSystem::add_mass_shift(double m_coef) {
  double* val = a_.valuePtr();
  for (std::size_t f = 0; f < free_vertices_.size(); ++f) {
    const int v = free_vertices_[f];
    const auto& blk = blocks_[diag_slots_[f]];
    const int dofs = pinned_z(v) ? 2 : 3;
    for (int c = 0; c < dofs; ++c) val[blk.col[c] + c] += m_coef * parts_.mass[v];
  }
}

double SpringSystem::max_strain(const Eigen::VectorXd& x) const {
  double m = 0;
  for (const auto& s : parts_.springs) {
    if (s.law == SpringLaw::arc_bend || (!s.limited && s.law != SpringLaw::tension_only)) continue;
    m = std::max(m, ((at(x, s.b) - at(x, s.a)).norm() - s.rest) / s.rest);
  }
  for (const auto& t : parts_.areas)
    m = std::max(m, std::abs(triangle_area(at(x, t.a), at(x, t.b), at(x, t.c)) / t.rest_area - 1));
  return m;
}

bool SpringSystem::flat_has_no_bending_stiffness(const Eigen::VectorXd& x) const {
  if (!parts_.hinges.empty()) return false;
  // Under load: a tension beyond rounding (1e-9 of the force at 100% strain).
  for (const auto& s : parts_.springs)
    if (std::abs(law_of(s, (at(x, s.b) - at(x, s.a)).norm(), 1.0).d1) > 1e-9 * s.k * s.rest)
      return false;
  return true;
}

bool SpringSystem::energy_is_smooth() const {
  for (const auto& s : parts_.springs)
    if (s.law != SpringLaw::hooke) return false;
  return true;
}

double SpringSystem::relative_residual(const Eigen::VectorXd& g) const {
  double r = 0;
  for (int v : free_vertices_) {
    const double w = parts_.mass[v] * parts_.gravity;
    r = std::max(r, g.segment<3>(3 * v).lpNorm<Eigen::Infinity>() / w);
  }
  return r;
}

double SpringSystem::frequency_bound_squared(const Eigen::VectorXd& x) {
  assemble(x, 0.0, 0.0, 1.0);
  Eigen::VectorXd rowsum = Eigen::VectorXd::Zero(free_dofs());
  for (int k = 0; k < a_.outerSize(); ++k)
    for (Matrix::InnerIterator it(a_, k); it; ++it) rowsum(it.row()) += std::abs(it.value());
  double lam = 0;
  for (int f = 0; f < static_cast<int>(free_vertices_.size()); ++f)
    for (int c = 0; c < 3; ++c)
      lam = std::max(lam, rowsum(3 * f + c) / parts_.mass[free_vertices_[f]]);
  // Damping acts like a stiffness c/dt for explicit Euler; the caller handles it.
  return lam;
}

int SpringSystem::limit_strain(Eigen::VectorXd& x) const {
  int corrected = 0;
  const double tau = parts_.strain_limit;
  for (const auto& s : parts_.springs) {
    if (!s.limited) continue;
    const bool fa = fixed_[s.a] != 0, fb = fixed_[s.b] != 0;
    if (fa && fb) continue;
    Vector3d d = at(x, s.b) - at(x, s.a);
    const double l = d.norm();
    const double lmax = (1.0 + tau) * s.rest;
    if (!(l > lmax)) continue;
    const Vector3d corr = (l - lmax) / l * d;  // total shortening, along a→b
    if (fa) {
      x.segment<3>(3 * s.b) -= corr;
    } else if (fb) {
      x.segment<3>(3 * s.a) += corr;
    } else {
      x.segment<3>(3 * s.a) += 0.5 * corr;
      x.segment<3>(3 * s.b) -= 0.5 * corr;
    }
    ++corrected;
  }
  return corrected;
}

void SpringSystem::gather(const Eigen::VectorXd& full, Eigen::VectorXd& reduced) const {
  reduced.resize(free_dofs());
  for (std::size_t f = 0; f < free_vertices_.size(); ++f)
    reduced.segment<3>(3 * f) = full.segment<3>(3 * free_vertices_[f]);
}

void SpringSystem::scatter_add(const Eigen::VectorXd& reduced, Eigen::VectorXd& full,
                               double scale) const {
  for (std::size_t f = 0; f < free_vertices_.size(); ++f)
    full.segment<3>(3 * free_vertices_[f]) += scale * reduced.segment<3>(3 * f);
}

}  // namespace pageturn::springs
