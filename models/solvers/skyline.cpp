#include "models/solvers/skyline.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace pageturn::solvers {

namespace {

/// Σ a_k b_k over n contiguous entries, by Eigen's vectorised kernel (a plain
/// loop is not vectorised: the compiler may not reassociate the sum).
double dot(const double* a, const double* b, int n) {
  return Eigen::Map<const Eigen::VectorXd>(a, n).dot(Eigen::Map<const Eigen::VectorXd>(b, n));
}

}  // namespace

void SkylineLdlt::analyze(const Eigen::SparseMatrix<double>& lower, const std::vector<int>& order) {
  n_ = static_cast<int>(lower.rows());
  assert(static_cast<int>(order.size()) == n_);
  order_ = order;
  position_.assign(n_, 0);
  for (int k = 0; k < n_; ++k) position_[order_[k]] = k;
  first_.resize(n_);
  for (int k = 0; k < n_; ++k) first_[k] = k;
  for (int c = 0; c < lower.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(lower, c); it; ++it) {
      const int p = position_[it.row()], q = position_[it.col()];
      const int row = std::max(p, q), col = std::min(p, q);
      first_[row] = std::min(first_[row], col);
    }
  start_.resize(n_ + 1);
  long offset = 0;
  for (int k = 0; k < n_; ++k) {
    start_[k] = offset;
    offset += k - first_[k] + 1;
  }
  start_[n_] = offset;
  values_.assign(offset, 0.0);
  map_.assign(lower.nonZeros(), 0);
  for (int c = 0; c < lower.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(lower, c); it; ++it) {
      const int p = position_[it.row()], q = position_[it.col()];
      const int row = std::max(p, q), col = std::min(p, q);
      map_[&it.value() - lower.valuePtr()] = start_[row] + (col - first_[row]);
    }
  work_.assign(n_, 0.0);
}

bool SkylineLdlt::factorize(const Eigen::SparseMatrix<double>& lower, double mu) {
  assert(static_cast<long>(map_.size()) == lower.nonZeros());
  std::fill(values_.begin(), values_.end(), 0.0);
  const double* v = lower.valuePtr();
  for (std::size_t e = 0; e < map_.size(); ++e) values_[map_[e]] += v[e];
  if (mu != 0) {
    for (int k = 0; k < n_; ++k) {
      double& d = values_[start_[k] + (k - first_[k])];
      d = d * (1 + mu) + (d == 0 ? mu : 0);
    }
  }
  double* diag = work_.data();  // D, for the divisions of later rows
  for (int i = 0; i < n_; ++i) {
    const int fi = first_[i];
    double* row = values_.data() + start_[i] - fi;  // row[j] = entry (i, j)
    // g(i, j) = A(i, j) − Σ_k g(i, k) L(j, k), k from the later of the two
    // envelopes' starts to j − 1 (g = L D, not yet divided).
    for (int j = fi; j < i; ++j) {
      const int fj = first_[j];
      const double* rj = values_.data() + start_[j] - fj;
      const int k0 = std::max(fi, fj);
      if (k0 < j) row[j] -= dot(row + k0, rj + k0, j - k0);
    }
    double d = row[i];
    for (int j = fi; j < i; ++j) {
      const double g = row[j];
      const double l = g / diag[j];
      d -= l * g;
      row[j] = l;
    }
    row[i] = d;
    diag[i] = d;
    if (!(d > 0) || !std::isfinite(d)) return false;
  }
  return true;
}

void SkylineLdlt::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  std::vector<double> y(n_);
  for (int k = 0; k < n_; ++k) y[k] = b[order_[k]];
  for (int i = 0; i < n_; ++i) {
    const int fi = first_[i];
    const double* row = values_.data() + start_[i] - fi;
    if (fi < i) y[i] -= dot(row + fi, y.data() + fi, i - fi);
  }
  for (int i = 0; i < n_; ++i) y[i] /= work_[i];
  for (int i = n_ - 1; i >= 0; --i) {
    const int fi = first_[i];
    const double* row = values_.data() + start_[i] - fi;
    const double yi = y[i];
    for (int j = fi; j < i; ++j) y[j] -= row[j] * yi;
  }
  x.resize(n_);
  for (int k = 0; k < n_; ++k) x[order_[k]] = y[k];
}

}  // namespace pageturn::solvers
