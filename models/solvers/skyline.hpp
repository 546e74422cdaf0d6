#pragma once
/// @file A profile (skyline, variable-band) LDLᵀ factorisation for the shell's
/// tangent: the linear solver of models/shell/shell_solver.cpp.
///
/// Why not Eigen's SimplicialLDLT: its up-looking factorisation sends every update
/// through an index, several instructions per multiply-add, and dominates the
/// shell's solve (bench_fem). The shell's mesh is a structured rectangle whose
/// nodes, numbered row by row along the shorter side, give a band of two node
/// rows; in profile storage every row of L is contiguous from its first non-zero
/// to the diagonal, and the factorisation is dense dot products of row segments
/// (Jennings' profile method; George & Liu, Computer Solution of Large Sparse
/// Positive Definite Systems, 1981, ch. 4), which the compiler vectorises.
/// The symbolic part (ordering, envelope, the map from the tangent's entries) is
/// done once per pattern; each factorisation is numeric only.
///
/// The caller (the Newton solver) needs a positive definite factor: factorize()
/// reports whether every pivot is positive.

#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace pageturn::solvers {

class SkylineLdlt {
 public:
  /// Symbolic analysis of the lower-triangular pattern @p lower (column-major,
  /// compressed) under the symmetric permutation @p order (order[k] = the
  /// original index of the k-th unknown).
  void analyze(const Eigen::SparseMatrix<double>& lower, const std::vector<int>& order);

  /// Numeric factorisation of the values of @p lower (same pattern as analyze())
  /// with the diagonal d_k replaced by d_k (1 + mu) + (d_k == 0 ? mu : 0).
  /// @return true when every pivot is positive and finite.
  bool factorize(const Eigen::SparseMatrix<double>& lower, double mu);

  /// Solves (L D Lᵀ) x = b in the original numbering.
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  int size() const { return n_; }
  /// Entries of the envelope (the factor's storage).
  long envelope() const { return static_cast<long>(values_.size()); }

 private:
  int n_ = 0;
  std::vector<int> order_, position_;  // k → original, original → k
  std::vector<int> first_;             // first column of row k's envelope
  std::vector<long> start_;            // offset of row k's entry at column first_[k]
  std::vector<long> map_;              // K value index → envelope offset
  std::vector<double> values_;         // rows of L (strictly lower) and, at the diagonal, D
  mutable std::vector<double> work_;
};

}  // namespace pageturn::solvers
