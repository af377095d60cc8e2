// Internal to the solver core: the base of SparseFactorization's backends
// (the analyzed pattern, its mismatch check and the step reached; each
// backend implements the numeric parts) and the backends' factories.
#pragma once

#include <algorithm>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "depict/solver/sparse_factorization.h"

namespace depict::solver {

namespace backend_support {

inline std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

inline std::string pivot_message(const char* backend, Eigen::Index column, double pivot) {
  std::ostringstream s;
  s.precision(17);
  s << backend << ": matrix is not positive definite (pivot " << pivot << " at column " << column
    << " of A)";
  return s.str();
}

// Calls f(row, column) for each stored entry of A's lower triangle, in
// storage order.
template <typename Visit>
void for_each_lower(const SparseMatrix& A, Visit&& visit) {
  for (Eigen::Index j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (it.row() >= j) visit(it.row(), j);
}

}  // namespace backend_support

// State shared by every backend: the analyzed pattern (for the mismatch
// check) and the step reached. Subclasses implement the numeric parts.
class SparseFactorization::Backend {
 public:
  virtual ~Backend() = default;

  void analyze(const SparseMatrix& pattern) {
    n_ = -1;
    factored_ = false;
    column_start_.assign(static_cast<std::size_t>(pattern.cols()) + 1, 0);
    rows_.clear();
    rows_.reserve(static_cast<std::size_t>(pattern.nonZeros()));
    backend_support::for_each_lower(pattern, [&](Eigen::Index i, Eigen::Index j) {
      rows_.push_back(static_cast<int>(i));
      column_start_[static_cast<std::size_t>(j) + 1] = static_cast<int>(rows_.size());
    });
    for (std::size_t j = 1; j < column_start_.size(); ++j)
      column_start_[j] = std::max(column_start_[j], column_start_[j - 1]);
    if (pattern.rows() > 0) do_analyze(pattern);
    n_ = pattern.rows();
  }

  void factorize(const SparseMatrix& A) {
    factored_ = false;
    check_pattern(A);
    if (n_ > 0) do_factorize(A);
    factored_ = true;
  }

  Eigen::MatrixXd solve(const Eigen::Ref<const Eigen::MatrixXd>& B) {
    check_solve(B.rows(), B.cols());
    if (n_ == 0 || B.cols() == 0) return Eigen::MatrixXd::Zero(B.rows(), B.cols());
    return do_solve(B);
  }

  Eigen::MatrixXd solve_sparse(const SparseMatrix& B) {
    check_solve(B.rows(), B.cols());
    forward_columns_ = 0;
    if (n_ == 0 || B.cols() == 0) return Eigen::MatrixXd::Zero(B.rows(), B.cols());
    return do_solve_sparse(B);
  }
  Eigen::Index last_forward_columns() const { return forward_columns_; }

  bool analyzed() const { return n_ >= 0; }
  bool factored() const { return factored_; }
  void set_two_thread_entries(Eigen::Index entries) { two_thread_entries_ = std::max<Eigen::Index>(entries, 0); }
  Eigen::Index two_thread_entries() const { return two_thread_entries_; }
  bool two_threads() const { return factored_ && n_ > 0 && do_two_threads(); }
  Eigen::Index size() const { return std::max<Eigen::Index>(n_, 0); }
  Eigen::Index factor_nonzeros() const { return factored_ && n_ > 0 ? do_factor_nonzeros() : 0; }

 protected:
  virtual void do_analyze(const SparseMatrix& pattern) = 0;
  virtual void do_factorize(const SparseMatrix& A) = 0;
  virtual Eigen::MatrixXd do_solve(const Eigen::Ref<const Eigen::MatrixXd>& B) = 0;
  virtual Eigen::MatrixXd do_solve_sparse(const SparseMatrix& B) = 0;
  virtual Eigen::Index do_factor_nonzeros() const = 0;
  virtual bool do_two_threads() const { return false; }

  Eigen::Index forward_columns_ = 0;  // of the last solve_sparse
  Eigen::Index two_thread_entries_ = SparseFactorization::kDefaultTwoThreadEntries;

 private:
  void check_solve(Eigen::Index rows, Eigen::Index cols) const {
    if (!factored_) throw FactorizationError(FactorizationError::Kind::kNotFactored, "SparseFactorization::solve: not factored (call factorize or compute first)");
    if (rows != n_)
      throw FactorizationError(FactorizationError::Kind::kSizeMismatch, "SparseFactorization::solve: B is " + backend_support::shape(rows, cols) +
                                                        ", expected " + std::to_string(n_) + " rows");
  }

  void check_pattern(const SparseMatrix& A) const {
    if (n_ < 0)
      throw FactorizationError(FactorizationError::Kind::kNotAnalyzed, "SparseFactorization::factorize: not analyzed (call analyze or compute first)");
    if (A.rows() != n_ || A.cols() != n_)
      throw FactorizationError(FactorizationError::Kind::kSizeMismatch, "SparseFactorization::factorize: A is " + backend_support::shape(A.rows(), A.cols()) +
                                                        ", the analyzed pattern is " + backend_support::shape(n_, n_));
    std::size_t k = 0;
    bool same = true;
    Eigen::Index bad_row = -1, bad_col = -1;
    backend_support::for_each_lower(A, [&](Eigen::Index i, Eigen::Index j) {
      if (!same) return;
      if (k >= rows_.size() || rows_[k] != i || static_cast<int>(k) >= column_start_[static_cast<std::size_t>(j) + 1] ||
          static_cast<int>(k) < column_start_[static_cast<std::size_t>(j)]) {
        same = false;
        bad_row = i;
        bad_col = j;
      }
      ++k;
    });
    if (same && k != rows_.size()) same = false;
    if (!same) {
      std::string where = bad_row >= 0 ? " (first difference at entry (" + std::to_string(bad_row) + ", " +
                                             std::to_string(bad_col) + "))"
                                       : "";
      throw FactorizationError(FactorizationError::Kind::kPatternMismatch,
                               "SparseFactorization::factorize: the lower-triangle pattern of A (" +
                                   std::to_string(k) + " entries) differs from the analyzed one (" +
                                   std::to_string(rows_.size()) + " entries)" + where +
                                   "; call analyze or compute for a new pattern");
    }
  }

  Eigen::Index n_ = -1;  // -1 until analyzed
  bool factored_ = false;
  std::vector<int> column_start_;  // lower-triangle pattern, CSC
  std::vector<int> rows_;
};

// Eigen::SimplicialLDLT solved through its supernodal form (eigen_ldlt_backend.cpp).
std::unique_ptr<SparseFactorization::Backend> make_eigen_ldlt_backend();
// CHOLMOD, supernodal (converted to simplicial L D L^T) or simplicial (cholmod_backend.cpp).
std::unique_ptr<SparseFactorization::Backend> make_cholmod_backend(bool supernodal);

}  // namespace depict::solver
