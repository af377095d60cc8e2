#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

#include "factorization_backend.h"
#include "sparse_substitution.h"
#include "supernodal_factor.h"

namespace depict::solver {
namespace {

using Kind = FactorizationError::Kind;
using backend_support::pivot_message;
using substitution::LowerColumns;
using substitution::scatter_column;
using substitution::SupernodalFactor;

// Eigen::SimplicialLDLT, solved through its supernodal form.

// f(std::integral_constant<int, W>{}) for a block of w right-hand sides,
// 1 <= w <= SupernodalFactor::kMaxColumns (= 4): W is a template argument
// of the supernodal passes.
template <typename F>
decltype(auto) with_width(Eigen::Index w, F&& f) {
  static_assert(SupernodalFactor::kMaxColumns == 4, "one case per block width");
  switch (w) {
    case 1: return f(std::integral_constant<int, 1>{});
    case 2: return f(std::integral_constant<int, 2>{});
    case 3: return f(std::integral_constant<int, 3>{});
    default: return f(std::integral_constant<int, 4>{});
  }
}

class EigenLdltBackend final : public SparseFactorization::Backend {
 protected:
  void do_analyze(const SparseMatrix& pattern) override { ldlt_.analyzePattern(pattern); }

  void do_factorize(const SparseMatrix& A) override {
    ldlt_.factorize(A);
    // vectorD() returns a copy; keep it for the solves.
    diagonal_ = ldlt_.vectorD();
    const Eigen::VectorXd& d = diagonal_;
    const auto& Pinv = ldlt_.permutationPinv().indices();
    // Eigen stops at the first exactly zero pivot (NumericalIssue), leaving
    // the later ones unset; a negative pivot means A is indefinite, which
    // Eigen does not flag. Both show as the first pivot that is not > 0.
    for (Eigen::Index k = 0; k < d.size(); ++k)
      if (!(d[k] > 0.0) || !std::isfinite(d[k]))
        throw FactorizationError(Kind::kNotPositiveDefinite, pivot_message("EigenSimplicialLdlt", Pinv[k], d[k]));
    if (ldlt_.info() != Eigen::Success)
      throw FactorizationError(Kind::kBackendFailure, "EigenSimplicialLdlt: factorization failed");
    supernodes_.build(A.rows(), lower(), diagonal_.data(), static_cast<std::size_t>(two_thread_entries_));
  }

  Eigen::MatrixXd do_solve(const Eigen::Ref<const Eigen::MatrixXd>& B) override {
    const auto& P = ldlt_.permutationP().indices();
    return solve_blocks(B.rows(), B.cols(), false, [&](Eigen::Index c0, Eigen::Index w) {
      // Permuted columns: row P[i] holds row i of B.
      for (Eigen::Index c = 0; c < w; ++c)
        for (Eigen::Index i = 0; i < B.rows(); ++i) work_[static_cast<std::size_t>(c * B.rows() + P[i])] = B(i, c0 + c);
    });
  }

  Eigen::MatrixXd do_solve_sparse(const SparseMatrix& B) override {
    const auto& P = ldlt_.permutationP().indices();
    const Eigen::Index n = B.rows();
    return solve_blocks(n, B.cols(), true, [&](Eigen::Index c0, Eigen::Index w) {
      std::fill(work_.begin(), work_.end(), 0.0);
      nonzero_rows_.clear();
      for (Eigen::Index c = 0; c < w; ++c) {
        scatter_column(B, c0 + c, [&](Eigen::Index i) { return P[i]; }, rows_, work_.data() + c * n);
        nonzero_rows_.insert(nonzero_rows_.end(), rows_.begin(), rows_.end());
      }
      const Eigen::Index visited = with_width(
          w, [&](auto width) { return supernodes_.forward_reach<decltype(width)::value>(work_.data(), nonzero_rows_); });
      forward_columns_ += visited * w;
    });
  }

  Eigen::Index do_factor_nonzeros() const override {
    return ldlt_.matrixL().nestedExpression().nonZeros() + diagonal_.size();
  }
  bool do_two_threads() const override { return supernodes_.split(); }

 private:
  LowerColumns lower() const {
    const SparseMatrix& L = ldlt_.matrixL().nestedExpression();
    return {L.outerIndexPtr(), L.outerIndexPtr() + 1, L.innerIndexPtr(), L.valuePtr()};
  }

  // X (n by k) in blocks of up to SupernodalFactor::kMaxColumns columns: fill(c0, w) writes columns
  // [c0, c0 + w) into work_ (permuted, column after column; after the forward
  // substitution if forward_done), then the rest of the substitution runs
  // and the block is unpermuted into X.
  template <typename Fill>
  Eigen::MatrixXd solve_blocks(Eigen::Index n, Eigen::Index k, bool forward_done, Fill&& fill) {
    const auto& P = ldlt_.permutationP().indices();
    Eigen::MatrixXd X(n, k);
    for (Eigen::Index c0 = 0; c0 < k; c0 += SupernodalFactor::kMaxColumns) {
      const Eigen::Index w = std::min<Eigen::Index>(SupernodalFactor::kMaxColumns, k - c0);
      work_.resize(static_cast<std::size_t>(n * w));
      fill(c0, w);
      with_width(w, [&](auto width) { supernodes_.solve<decltype(width)::value>(work_.data(), forward_done); });
      for (Eigen::Index c = 0; c < w; ++c)
        for (Eigen::Index i = 0; i < n; ++i) X(i, c0 + c) = work_[static_cast<std::size_t>(c * n + P[i])];
    }
    return X;
  }

  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
  Eigen::VectorXd diagonal_;  // D of L D L^T
  std::vector<double> work_;
  SupernodalFactor supernodes_;
  std::vector<int> rows_, nonzero_rows_;  // of one column of B, of a block of them
};

}  // namespace

std::unique_ptr<SparseFactorization::Backend> make_eigen_ldlt_backend() { return std::make_unique<EigenLdltBackend>(); }

}  // namespace depict::solver
