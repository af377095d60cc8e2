// Sparse Cholesky / LDL^T factorization of a symmetric positive definite
// matrix, split into the three steps every Depict solver uses:
//
//   analyze(pattern)  ordering and symbolic factorization, from the sparsity
//                     pattern alone (values ignored);
//   factorize(A)      numeric factorization; reuses the analysis, so call it
//                     again whenever only the values of A change (new mesh
//                     positions, new constraint weights);
//   solve(B)          cheap: forward and back substitution for an n by k
//                     block of right-hand sides at once;
//   solve_sparse(B)   the same for a sparse B (e.g. unit vectors): the
//                     forward substitution of each column visits only the
//                     elimination-tree ancestors of its nonzero rows
//                     (Gilbert-Peierls reach), the back substitution is
//                     dense as usual. Exact: the same arithmetic on the
//                     nonzeros, the skipped columns would only add zeros.
//
// compute(A) is analyze(A) followed by factorize(A).
//
// A is an n by n Eigen::SparseMatrix<double> (column-major, see
// geometry/types.h). Only its lower triangle, diagonal included, is read:
// the upper triangle may hold the mirrored entries, anything else, or
// nothing. Symmetry is not checked. "Pattern" means the positions of the
// stored entries of that lower triangle, explicit zeros included.
//
// Errors are reported as FactorizationError (a std::runtime_error) whose
// kind() says what went wrong and whose what() gives the details. After a
// failed factorize() the object is analyzed but not factored.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace depict::solver {

using SparseMatrix = Eigen::SparseMatrix<double>;

enum class FactorizationBackend {
  // Eigen::SimplicialLDLT with Eigen's AMD ordering. The solves are
  // Depict's own: the factor is regrouped into supernodes (runs of columns
  // sharing their pattern, stored as dense blocks with one row index per
  // row), and each pass over it serves up to four right-hand sides.
  kEigenSimplicialLdlt,
  // CHOLMOD supernodal LL^T factorization (dense BLAS kernels on
  // supernodes), then converted to a simplicial LDL^T without the zeros of
  // supernode amalgamation, which CHOLMOD's solve streams faster. Ordering
  // is CHOLMOD's default choice between AMD and METIS.
  kCholmodSupernodalLlt,
  // CHOLMOD simplicial LDL^T, same ordering as kCholmodSupernodalLlt.
  kCholmodSimplicialLdlt,
};

// The backend used when none is given, chosen on docs/performance.md.
constexpr FactorizationBackend kDefaultFactorizationBackend = FactorizationBackend::kCholmodSupernodalLlt;

const char* to_string(FactorizationBackend backend);

class FactorizationError : public std::runtime_error {
 public:
  enum class Kind {
    kNotSquare,             // A (or the pattern) is not n by n
    kSizeMismatch,          // A or B does not have the analyzed size n
    kPatternMismatch,       // factorize(A): A's pattern differs from the analyzed one
    kNotAnalyzed,           // factorize() before analyze()
    kNotFactored,           // solve() before a successful factorize()
    kNotPositiveDefinite,   // a pivot is <= 0 (or not finite)
    kBackendFailure,        // the backend failed otherwise (e.g. out of memory)
  };
  FactorizationError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// "not_square", "size_mismatch", ... (stable names for the Python side).
const char* to_string(FactorizationError::Kind kind);

class SparseFactorization {
 public:
  explicit SparseFactorization(FactorizationBackend backend = kDefaultFactorizationBackend);
  ~SparseFactorization();
  SparseFactorization(SparseFactorization&&) noexcept;
  SparseFactorization& operator=(SparseFactorization&&) noexcept;
  SparseFactorization(const SparseFactorization&) = delete;
  SparseFactorization& operator=(const SparseFactorization&) = delete;

  // Symbolic analysis of pattern's lower triangle. Discards any previous
  // analysis and factorization. Throws kNotSquare.
  void analyze(const SparseMatrix& pattern);

  // Numeric factorization of A, whose lower-triangle pattern must equal the
  // analyzed one (checked in O(nnz)). Throws kNotAnalyzed, kSizeMismatch,
  // kPatternMismatch, and kNotPositiveDefinite when A is not positive
  // definite (the message names the first failing column and pivot). A
  // positive semi-definite but singular A is rejected only if a pivot comes
  // out exactly <= 0; regularise it (or fix some unknowns) first.
  void factorize(const SparseMatrix& A);

  // analyze(A) then factorize(A).
  void compute(const SparseMatrix& A);

  // X = A^-1 B for an n by k dense B (k >= 0). Throws kNotFactored and
  // kSizeMismatch. Not thread-safe: every backend reuses workspace.
  Eigen::MatrixXd solve(const Eigen::Ref<const Eigen::MatrixXd>& B) const;

  // X = A^-1 B for an n by k SPARSE B, column by column with the forward
  // substitution restricted to the reach of the column's pattern (see the
  // top of this file). Same errors as solve(). Every backend supports it;
  // a backend whose final factor is not simplicial LDL^T (none today)
  // would solve densely.
  Eigen::MatrixXd solve_sparse(const SparseMatrix& B) const;

  // Columns of L the forward substitutions of the last solve_sparse() call
  // visited, summed over B's columns (n per column for a dense solve): a
  // work counter for tests and benchmarks.
  Eigen::Index last_forward_columns() const;

  // Two threads. With the Eigen backend, the passes over a factor of at
  // least two_thread_entries() stored entries (default
  // kDefaultTwoThreadEntries, about 1M: a 100k-vertex mesh Laplacian; 0:
  // any factor whose elimination tree splits) run on two threads: two
  // groups of elimination subtrees with about the same number of entries
  // at once, then the separators above them. Same arithmetic, partial sums
  // of the top rows added in another order: results differ by rounding
  // only. Takes effect at the next factorize(); the CHOLMOD backends
  // ignore it. solves_on_two_threads() says whether the current factor's
  // solves do.
  static constexpr Eigen::Index kDefaultTwoThreadEntries = Eigen::Index{1} << 20;
  void set_two_thread_entries(Eigen::Index entries);
  Eigen::Index two_thread_entries() const;
  bool solves_on_two_threads() const;

  FactorizationBackend backend() const { return backend_; }
  bool analyzed() const;
  bool factorized() const;
  // n, or 0 before analyze().
  Eigen::Index size() const;
  // Number of stored entries of the factor L (diagonal included, supernodal
  // padding included), 0 before factorize(). Each is one double (plus an
  // index for the simplicial backends) that a solve reads twice.
  Eigen::Index factor_nonzeros() const;

  class Backend;  // implementation detail, one per FactorizationBackend

 private:
  FactorizationBackend backend_;
  std::unique_ptr<Backend> impl_;
};

}  // namespace depict::solver
