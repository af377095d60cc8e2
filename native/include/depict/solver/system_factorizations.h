// Numeric factorizations of several symmetric positive definite systems
// that share one sparsity pattern, over one symbolic analysis of it. The
// shading stroke solver (thesis ch.2 §2.6.2, shading/stroke_solver.h) uses
// it for its (right, up) and forward systems, which store the same entries.
//
//   analyze(A)          ordering and symbolic factorization of A's pattern;
//   factorize(k, A)     numeric factorization of system k (A has the
//                       analysed pattern); calls for different k may run
//                       on different threads at the same time;
//   solve(k, B)         X = A_k^-1 B for a dense n by m block B.
//
// A is an n by n compressed Eigen::SparseMatrix<double> (column-major,
// sorted rows in each column). Only its lower triangle, diagonal included,
// is read: the upper may hold the mirrored entries or nothing. "Pattern"
// means all stored entries of A, explicit zeros included.
//
// Errors are FactorizationError (sparse_factorization.h): kNotSquare,
// kSizeMismatch, kPatternMismatch, kNotAnalyzed, kNotFactored,
// kNotPositiveDefinite, kBackendFailure.
#pragma once

#include <memory>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "depict/solver/sparse_factorization.h"

namespace depict::solver {

enum class FactorizationScheme {
  // CHOLMOD, one analysis (AMD ordering, supernodes) shared by the systems
  // and a supernodal LL^T per system, its OpenMP loops on one thread (the
  // Debian build asks for 4 threads there, which on two cores makes a 10k
  // factorization about 4x slower: docs/performance.md).
  kSharedAnalysis,
  // One SparseFactorization per system, each analysing the pattern itself
  // (Eigen's simplicial LDL^T up to 30,000 unknowns, CHOLMOD supernodal
  // above): the scheme the stroke solver used before, kept as
  // the reference the tests compare kSharedAnalysis with.
  kPerSystem,
};

class SystemFactorizations {
 public:
  // `systems` numeric factorizations over one analysis; throws
  // std::invalid_argument if systems < 1.
  explicit SystemFactorizations(int systems, FactorizationScheme scheme = FactorizationScheme::kSharedAnalysis);
  ~SystemFactorizations();
  SystemFactorizations(SystemFactorizations&&) noexcept;
  SystemFactorizations& operator=(SystemFactorizations&&) noexcept;
  SystemFactorizations(const SystemFactorizations&) = delete;
  SystemFactorizations& operator=(const SystemFactorizations&) = delete;

  // Analyses A's pattern (values ignored); drops every factorization.
  // Throws kNotSquare, and std::invalid_argument if A is not compressed.
  void analyze(const SparseMatrix& A);

  // True if analyze() succeeded on a matrix with exactly A's pattern, so
  // factorize() may be called with A without a new analysis.
  bool analyzed_for(const SparseMatrix& A) const;

  // Numeric factorization of system k in [0, systems) from A. Throws
  // std::out_of_range for a bad k, kNotAnalyzed, kPatternMismatch and
  // kNotPositiveDefinite (system k is then not factored).
  void factorize(int system, const SparseMatrix& A);

  // X = A_k^-1 B. Throws kNotFactored and kSizeMismatch. Not thread-safe
  // for the same k (the solve workspace is reused).
  Eigen::MatrixXd solve(int system, const Eigen::Ref<const Eigen::MatrixXd>& B) const;

  int systems() const;
  FactorizationScheme scheme() const;
  bool factorized(int system) const;
  // n, or 0 before analyze().
  Eigen::Index size() const;

  class Backend;  // one per FactorizationScheme

 private:
  std::unique_ptr<Backend> impl_;
};

}  // namespace depict::solver
