#pragma once
/// @file The forcing terms of inexact Newton: how exactly each linear solve of
/// a Newton iteration is done.

#include <algorithm>

namespace pageturn::solvers {

/// Eisenstat & Walker (1996), choice 2 with its safeguard: the k-th linear
/// solve to a relative residual η_k = 0.9 (r_k / r_{k−1})², but not below
/// 0.9 η_{k−1}² when that is above 0.1, clamped to [eta_min, eta_max]; the
/// first solve to eta_max. Early iterations then do not pay for digits the
/// next linearization discards, and the last ones converge quadratically.
class ForcingTerm {
 public:
  ForcingTerm(double eta_min, double eta_max)
      : eta_min_(eta_min), eta_max_(eta_max), eta_(eta_max) {}

  /// The relative tolerance for the solve of the iteration whose nonlinear
  /// residual is @p r (any norm, the same every call).
  double next(double r) {
    if (r_prev_ > 0) {
      double e = 0.9 * (r / r_prev_) * (r / r_prev_);
      if (0.9 * eta_ * eta_ > 0.1) e = std::max(e, 0.9 * eta_ * eta_);
      eta_ = std::clamp(e, eta_min_, eta_max_);
    }
    r_prev_ = r;
    return eta_;
  }

 private:
  double eta_min_, eta_max_, eta_;
  double r_prev_ = -1;
};

}  // namespace pageturn::solvers
