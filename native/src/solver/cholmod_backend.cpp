#include <cholmod.h>

#include <cmath>
#include <memory>
#include <vector>

#include "cholmod_support.h"
#include "factorization_backend.h"
#include "sparse_substitution.h"

namespace depict::solver {
namespace {

using Kind = FactorizationError::Kind;
using backend_support::pivot_message;
using substitution::EliminationReach;
using substitution::LowerColumns;
using substitution::scatter_column;

// CHOLMOD (32-bit indices, real double), called through its C API so that
// status, factor size and solve workspace are under our control.

class CholmodBackend final : public SparseFactorization::Backend {
 public:
  explicit CholmodBackend(bool supernodal) : supernodal_(supernodal) {
    cholmod_.common.supernodal = supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
    cholmod_.common.final_ll = 0;
    if (supernodal) {
      // Factorize supernodally (dense kernels), then convert to a simplicial
      // LDL^T without the zeros of relaxed supernode amalgamation: on the
      // bending systems this keeps the supernodal factorization time and
      // solves 1.2x (1 column) to 1.7x (3 columns) faster than the
      // supernodal form (docs/performance.md).
      cholmod_.common.final_asis = 0;
      cholmod_.common.final_super = 0;
      cholmod_.common.final_resymbol = 1;
      cholmod_.common.final_pack = 1;
    }
  }
  ~CholmodBackend() override {
    free_factor();
    if (symbolic_) cholmod_free_factor(&symbolic_, &cholmod_.common);
  }
  CholmodBackend(const CholmodBackend&) = delete;
  CholmodBackend& operator=(const CholmodBackend&) = delete;

 protected:
  void do_analyze(const SparseMatrix& pattern) override {
    free_factor();
    if (symbolic_) cholmod_free_factor(&symbolic_, &cholmod_.common);
    cholmod_sparse view = cholmod_support::lower_view(pattern);
    factor_ = cholmod_analyze(&view, &cholmod_.common);
    if (!factor_) fail("cholmod_analyze");
    if (supernodal_) {
      // The converted factor is simplicial, and factorizing a simplicial
      // factor again would take the slow simplicial path: keep the
      // symbolic supernodal analysis and start every factorize from a copy.
      symbolic_ = factor_;
      factor_ = nullptr;
    }
  }

  void do_factorize(const SparseMatrix& A) override {
    if (supernodal_) {
      free_factor();
      factor_ = cholmod_copy_factor(symbolic_, &cholmod_.common);
      if (!factor_) fail("cholmod_copy_factor");
    }
    cholmod_support::factorize(name(), cholmod_support::lower_view(A), factor_, cholmod_.common);
    if (!factor_->is_super && !factor_->is_ll) {
      // Simplicial LDL^T: D(j, j) is the first entry of column j. CHOLMOD's
      // simplicial LDL^T only flags zero pivots; negative ones mean A is
      // indefinite.
      const auto* p = static_cast<const int*>(factor_->p);
      const auto* x = static_cast<const double*>(factor_->x);
      const auto* perm = static_cast<const int*>(factor_->Perm);
      for (std::size_t j = 0; j < factor_->n; ++j) {
        const double d = x[p[j]];
        if (!(d > 0.0) || !std::isfinite(d))
          throw FactorizationError(Kind::kNotPositiveDefinite, pivot_message(name(), perm[j], d));
      }
      set_tree();
    }
  }

  Eigen::MatrixXd do_solve(const Eigen::Ref<const Eigen::MatrixXd>& B) override {
    cholmod_dense b = cholmod_support::dense_view(B);
    return cholmod_support::to_matrix(cholmod_.solve(CHOLMOD_A, factor_, b, name()), B.rows(), B.cols());
  }

  Eigen::MatrixXd do_solve_sparse(const SparseMatrix& B) override {
    // Both CHOLMOD backends end with a simplicial LDL^T (final_ll = 0,
    // final_super = 0); any other factor solves densely.
    if (factor_->is_super || factor_->is_ll) {
      forward_columns_ = B.rows() * B.cols();
      return do_solve(Eigen::MatrixXd(B));
    }
    // L D L^T = P A P^T, Perm[k] = the row of A that is row k of P A.
    const Eigen::Index n = B.rows(), k = B.cols();
    Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(n, k);
    for (Eigen::Index c = 0; c < k; ++c) {
      scatter_column(B, c, [&](Eigen::Index i) { return permuted_row_[static_cast<std::size_t>(i)]; }, rows_,
                     Y.col(c).data());
      forward_columns_ += tree_.forward(lower(), rows_, Y.col(c).data());
    }
    // D L^T x = y, then undo the permutation.
    cholmod_dense y = cholmod_support::dense_view(Y);
    const cholmod_dense& solution = cholmod_.solve(CHOLMOD_DLt, factor_, y, name());
    const auto* x = static_cast<const double*>(solution.x);
    const auto* perm = static_cast<const int*>(factor_->Perm);
    Eigen::MatrixXd X(n, k);
    for (Eigen::Index c = 0; c < k; ++c)
      for (Eigen::Index i = 0; i < n; ++i) X(perm[i], c) = x[static_cast<std::size_t>(c) * solution.d + static_cast<std::size_t>(i)];
    return X;
  }

  Eigen::Index do_factor_nonzeros() const override {
    if (factor_->is_super) return static_cast<Eigen::Index>(factor_->xsize);
    const auto* nz = static_cast<const int*>(factor_->nz);
    Eigen::Index total = 0;
    for (std::size_t j = 0; j < factor_->n; ++j) total += nz[j];
    return total;
  }

 private:
  const char* name() const { return supernodal_ ? "CholmodSupernodalLlt" : "CholmodSimplicialLdlt"; }

  // Simplicial LDL^T: column j holds D(j, j) first, then its entries of L.
  LowerColumns lower() const {
    return {column_begin_.data(), column_end_.data(), static_cast<const int*>(factor_->i),
            static_cast<const double*>(factor_->x)};
  }

  void set_tree() {
    const auto n = static_cast<std::size_t>(factor_->n);
    const auto* p = static_cast<const int*>(factor_->p);
    const auto* nz = static_cast<const int*>(factor_->nz);
    const auto* perm = static_cast<const int*>(factor_->Perm);
    column_begin_.resize(n);
    column_end_.resize(n);
    permuted_row_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      column_begin_[j] = p[j] + 1;
      column_end_[j] = p[j] + nz[j];
      permuted_row_[static_cast<std::size_t>(perm[j])] = static_cast<int>(j);
    }
    tree_.set_tree(static_cast<Eigen::Index>(n), lower());
  }

  [[noreturn]] void fail(const char* call) const { cholmod_support::fail(name(), call, cholmod_.common); }

  void free_factor() {
    if (factor_) cholmod_free_factor(&factor_, &cholmod_.common);
  }

  bool supernodal_;
  mutable cholmod_support::Common cholmod_;
  cholmod_factor* factor_ = nullptr;
  cholmod_factor* symbolic_ = nullptr;  // supernodal analysis, kept for refactorization
  // Sparse right-hand sides (simplicial LDL^T factor only).
  std::vector<int> column_begin_, column_end_, permuted_row_;
  EliminationReach tree_;
  std::vector<int> rows_;
};

}  // namespace

std::unique_ptr<SparseFactorization::Backend> make_cholmod_backend(bool supernodal) {
  return std::make_unique<CholmodBackend>(supernodal);
}

}  // namespace depict::solver
