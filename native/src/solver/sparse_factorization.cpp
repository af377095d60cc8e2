// SparseFactorization: the interface over its backends
// (factorization_backend.h; eigen_ldlt_backend.cpp, cholmod_backend.cpp).
#include "depict/solver/sparse_factorization.h"

#include <memory>
#include <stdexcept>

#include "factorization_backend.h"

namespace depict::solver {

using Kind = FactorizationError::Kind;
using backend_support::shape;

const char* to_string(FactorizationBackend backend) {
  switch (backend) {
    case FactorizationBackend::kEigenSimplicialLdlt:
      return "EigenSimplicialLdlt";
    case FactorizationBackend::kCholmodSupernodalLlt:
      return "CholmodSupernodalLlt";
    case FactorizationBackend::kCholmodSimplicialLdlt:
      return "CholmodSimplicialLdlt";
  }
  return "unknown";
}

const char* to_string(FactorizationError::Kind kind) {
  using K = FactorizationError::Kind;
  switch (kind) {
    case K::kNotSquare: return "not_square";
    case K::kSizeMismatch: return "size_mismatch";
    case K::kPatternMismatch: return "pattern_mismatch";
    case K::kNotAnalyzed: return "not_analyzed";
    case K::kNotFactored: return "not_factored";
    case K::kNotPositiveDefinite: return "not_positive_definite";
    case K::kBackendFailure: return "backend_failure";
  }
  return "unknown";
}

namespace {

std::unique_ptr<SparseFactorization::Backend> make_backend(FactorizationBackend backend) {
  switch (backend) {
    case FactorizationBackend::kEigenSimplicialLdlt:
      return make_eigen_ldlt_backend();
    case FactorizationBackend::kCholmodSupernodalLlt:
      return make_cholmod_backend(true);
    case FactorizationBackend::kCholmodSimplicialLdlt:
      return make_cholmod_backend(false);
  }
  throw std::invalid_argument("SparseFactorization: unknown backend");
}

}  // namespace

SparseFactorization::SparseFactorization(FactorizationBackend backend)
    : backend_(backend), impl_(make_backend(backend)) {}
SparseFactorization::~SparseFactorization() = default;
SparseFactorization::SparseFactorization(SparseFactorization&&) noexcept = default;
SparseFactorization& SparseFactorization::operator=(SparseFactorization&&) noexcept = default;

void SparseFactorization::analyze(const SparseMatrix& pattern) {
  if (pattern.rows() != pattern.cols())
    throw FactorizationError(Kind::kNotSquare,
                             "SparseFactorization::analyze: matrix is " + shape(pattern.rows(), pattern.cols()) +
                                 ", expected square");
  impl_->analyze(pattern);
}

void SparseFactorization::factorize(const SparseMatrix& A) { impl_->factorize(A); }

void SparseFactorization::compute(const SparseMatrix& A) {
  analyze(A);
  factorize(A);
}

Eigen::MatrixXd SparseFactorization::solve(const Eigen::Ref<const Eigen::MatrixXd>& B) const {
  return impl_->solve(B);
}

Eigen::MatrixXd SparseFactorization::solve_sparse(const SparseMatrix& B) const { return impl_->solve_sparse(B); }

Eigen::Index SparseFactorization::last_forward_columns() const { return impl_ ? impl_->last_forward_columns() : 0; }

void SparseFactorization::set_two_thread_entries(Eigen::Index entries) { impl_->set_two_thread_entries(entries); }
Eigen::Index SparseFactorization::two_thread_entries() const { return impl_ ? impl_->two_thread_entries() : 0; }
bool SparseFactorization::solves_on_two_threads() const { return impl_ && impl_->two_threads(); }

bool SparseFactorization::analyzed() const { return impl_ && impl_->analyzed(); }
bool SparseFactorization::factorized() const { return impl_ && impl_->factored(); }
Eigen::Index SparseFactorization::size() const { return impl_ ? impl_->size() : 0; }
Eigen::Index SparseFactorization::factor_nonzeros() const { return impl_ ? impl_->factor_nonzeros() : 0; }

}  // namespace depict::solver
