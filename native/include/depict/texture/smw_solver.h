// Equality-constrained quadratic minimization with one factorization and
// incremental constraint updates (thesis ch.1 §1.4 "Incremental matrix
// updates" and Appendix A, Sherman-Morrison-Woodbury).
//
// For every column of a right-hand side B (n by k; k = 2 for u and v),
//
//   minimize 1/2 x^T A x - x^T b   subject to   C x = d,
//
// with A (n by n, symmetric positive definite, sparse) factored ONCE by
// precompute(), and m constraint rows c_j (sparse; a point constraint has the
// three barycentric weights of its face) that can be added, replaced and
// removed afterwards without refactoring. The Lagrange system
//
//   [A  C^T] [x     ]   [B]
//   [C  0  ] [lambda] = [D]          (the thesis' A^ext)
//
// is solved through its Schur complement, which is the thesis' SMW
// algorithm (App. A steps 1-4) applied to A^ext = A^0 - U V:
//   Y = A^-1 B          unconstrained solution             (step 1, cached)
//   W = A^-1 C^T        one column per constraint          (step 2, cached)
//   S = C W             m by m, SPD iff the rows of C are independent (step 3)
//   x = Y + W S^-1 (D - C Y)                                 (step 4)
// All k columns (u and v) share W and S: a new or moved constraint costs
// at most one solve with the factor per unknown of its row, whatever k is; a
// change of d only costs the m by m solve; removal costs nothing but
// bookkeeping. solve() itself never touches the factor: it is O(n m k + m^3).
//
// Unit columns. add() and replace() build W_j = sum_i c_ji A^-1 e_i from
// the unit columns A^-1 e_i of the row's unknowns, kept in a bounded LRU
// cache (column_cache.h) until the factor changes: a point constraint that
// moves inside its triangle costs no solve, one that enters a neighbouring
// triangle sharing an edge with cached ones solves only the vertex it does
// not share. A row with two or more unknowns missing that has just arrived
// on them (a new constraint, or a fast drag that jumped a triangle) is
// solved directly instead, one solve rather than two or three; if it stays
// on them for the next replace(), its unit columns are solved then. All
// the solves of one call go in one sparse multi-column solve: their
// right-hand sides have 1 to 3 entries, whose forward substitution only
// visits their elimination-tree ancestors (SparseFactorization::
// solve_sparse). Exact: W_j differs from A^-1 c_j by rounding only.
//
// A is given either directly (precompute), or as the product
//
//   A = F diag(d)^-1 F,   F symmetric positive definite, d > 0   (precompute_product)
//
// which is the form of the bending energy L^T M^-1 L when its rows are its
// unknowns (deformation_session.h): then A^-1 b = F^-1 (d .* (F^-1 b)), two
// solves with the factor of the Laplacian F, whose factor is about three
// times sparser than that of A and an order of magnitude faster to compute.
//
// Shape follows libigl's min_quad_with_fixed: precompute() owns the
// factorization, the cheap calls reuse it. Not thread-safe (the factor
// reuses workspace). Every method gives the strong guarantee: if it throws,
// the solver is unchanged.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "depict/solver/sparse_factorization.h"
#include "depict/texture/column_cache.h"
#include "depict/texture/types.h"

namespace depict::texture {

// A sparse constraint row: c^T x = sum_i weight[i] * x[index[i]].
struct ConstraintRow {
  std::vector<int> index;
  std::vector<double> weight;
};

class SmwConstraintSolver {
 public:
  // Smallest relative pivot of S accepted: the part of a constraint row
  // that is independent of the others, measured in the A^-1 norm, must be
  // at least this fraction of its whole (squared). Below it the rows are
  // dependent (duplicates, contradictions, more constraints than unknowns).
  static constexpr double kDependenceTolerance = 1e-11;
  // Default memory for the columns A^-1 c of the constraints (n doubles
  // each): past it add() refuses (kTooManyConstraints), naming the limit. A
  // thousand pins on a 100k-vertex patch take 0.8 GiB.
  static constexpr std::int64_t kColumnBudgetBytes = std::int64_t{2} << 30;
  void set_column_budget(std::int64_t bytes) { column_budget_bytes_ = bytes; }

  explicit SmwConstraintSolver(solver::FactorizationBackend backend = solver::kDefaultFactorizationBackend);

  // Analyzes and factors A (n by n SPD; lower triangle read, see
  // sparse_factorization.h), Y = A^-1 B for B n by k. Drops all
  // constraints. Throws TextureError (kInvalidArgument) for mismatched
  // sizes and solver::FactorizationError if A is not positive definite.
  void precompute(const SparseMatrix& A, const Eigen::Ref<const Eigen::MatrixXd>& B);

  // The same for A = F diag(d)^-1 F (F n by n SPD, d an n-vector > 0).
  void precompute_product(const SparseMatrix& F, const Eigen::Ref<const Eigen::VectorXd>& d,
                          const Eigen::Ref<const Eigen::MatrixXd>& B);

  // New values of A and B and a new constraint set (rows, values m by k),
  // e.g. after unknowns became fixed: numeric factorization only when A has
  // the analyzed pattern (else a new analysis), then Y and all m columns of
  // W in one multi-column solve. Basic guarantee only: if it throws (A not
  // positive definite, or kTooManyConstraints when the rows are dependent)
  // the solver holds the new factor and no constraints; callers that need
  // the old state call refactorize() again with the old data.
  void refactorize(const SparseMatrix& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                   const std::vector<ConstraintRow>& rows, const Eigen::Ref<const Eigen::MatrixXd>& values);
  // The same for A = F diag(d)^-1 F.
  void refactorize_product(const SparseMatrix& F, const Eigen::Ref<const Eigen::VectorXd>& d,
                           const Eigen::Ref<const Eigen::MatrixXd>& B, const std::vector<ConstraintRow>& rows,
                           const Eigen::Ref<const Eigen::MatrixXd>& values);

  // Appends constraint c^T x = d (d is 1 by k) as index m (one solve).
  // Throws TextureError: kInvalidArgument (index outside [0, n), non-finite
  // weight, d of the wrong size, or an empty row), kTooManyConstraints if it
  // depends on the existing rows.
  int add(const ConstraintRow& c, const Eigen::Ref<const Eigen::RowVectorXd>& d);

  // Replaces rows which[i] by rows[i] with values values.row(i): one solve
  // with rows.size() columns. Same errors as add(); on error nothing changes.
  void replace(const std::vector<int>& which, const std::vector<ConstraintRow>& rows,
               const Eigen::Ref<const Eigen::MatrixXd>& values);

  // New value d for row j; no solve.
  void set_value(int j, const Eigen::Ref<const Eigen::RowVectorXd>& d);

  // Removes row j; the last row takes index j (like std::swap + pop_back).
  // No solve.
  void remove(int j);

  // Removes every constraint.
  void clear();

  // x (n by k) = Y + W S^-1 (D - C Y), with one step of iterative
  // refinement on the m by m system. Never touches the sparse factor.
  Eigen::MatrixXd solve() const;

  // max over rows and columns of |c_j^T X - d_j|.
  double residual(const Eigen::Ref<const Eigen::MatrixXd>& X) const;

  int size() const { return static_cast<int>(Y_.rows()); }    // n
  int columns() const { return static_cast<int>(Y_.cols()); }  // k
  int num_constraints() const { return static_cast<int>(rows_.size()); }  // m
  const ConstraintRow& row(int j) const { return rows_.at(static_cast<std::size_t>(j)); }
  // The cached n by m block W = A^-1 C^T and the Schur complement S = C W.
  Eigen::Ref<const Eigen::MatrixXd> w() const { return W_.leftCols(num_constraints()); }
  const Eigen::MatrixXd& schur() const { return S_; }

  // Work counters, for tests and benchmarks: numeric factorizations done;
  // constraint columns W_j (re)computed, each from a solve or from cached
  // unit columns (B columns excluded); and right-hand sides actually solved
  // with A^-1 (unit columns, and the rows of refactorize(); in product form
  // each takes two solves with the factor of F).
  std::int64_t factorizations() const { return factorizations_; }
  std::int64_t column_solves() const { return column_solves_; }
  std::int64_t factor_solves() const { return factor_solves_; }

  // The unit columns A^-1 e_i (see the top of this file). A budget of 0
  // keeps only the columns of the last add() or replace().
  const ColumnCache& column_cache() const { return unit_columns_; }
  void set_column_cache_budget(std::size_t bytes) { unit_columns_.set_budget(bytes); }

  // Factors with at least this many entries solve on two threads from the
  // next factorization on (solver::SparseFactorization::set_two_thread_entries).
  void set_two_thread_entries(Eigen::Index entries) { factor_.set_two_thread_entries(entries); }
  bool solves_on_two_threads() const { return factor_.solves_on_two_threads(); }
  void clear_column_cache() { unit_columns_.reset(size()); }

 private:
  void check_row(const ConstraintRow& c, const char* what) const;
  double dot(const ConstraintRow& c, const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // A^-1 R for an n by k block R, dense or sparse.
  Eigen::MatrixXd apply_inverse(const Eigen::Ref<const Eigen::MatrixXd>& R) const;
  Eigen::MatrixXd apply_inverse(const SparseMatrix& R) const;
  // W columns A^-1 c of these (checked) rows, from the unit-column cache
  // or solved directly (see the top of this file); before[j], if given, is
  // the row that rows[j] replaces.
  Eigen::MatrixXd row_columns(const std::vector<ConstraintRow>& rows, const std::vector<const ConstraintRow*>& before);
  void factor(const SparseMatrix& M);
  void refactor_columns(const Eigen::Ref<const Eigen::MatrixXd>& B, const std::vector<ConstraintRow>& rows,
                        const Eigen::Ref<const Eigen::MatrixXd>& values);
  // The Cholesky factor of S (m by m, S = L L^T), its rows before `first`
  // taken from L (a factor of S's leading block): adding or changing the
  // last rows costs O(m^2) per row, not O(m^3). Throws kTooManyConstraints
  // if a row's pivot is not positive or below `tolerance` of its diagonal
  // (it depends on the rows before it).
  static Eigen::MatrixXd factor_schur(const Eigen::MatrixXd& S, const Eigen::MatrixXd& L, Eigen::Index first,
                                      double tolerance = kDependenceTolerance);
  Eigen::MatrixXd solve_schur(const Eigen::MatrixXd& R) const;

  solver::SparseFactorization factor_;
  bool product_ = false;
  Eigen::VectorXd d_;  // product form only
  Eigen::MatrixXd Y_;                // n by k
  Eigen::MatrixXd W_;                // n by capacity; columns [0, m) used
  Eigen::MatrixXd S_;                // m by m
  Eigen::MatrixXd D_;                // m by k
  std::vector<ConstraintRow> rows_;  // m
  Eigen::MatrixXd S_factor_;         // m by m, lower: S = L L^T
  ColumnCache unit_columns_;
  std::int64_t column_budget_bytes_ = kColumnBudgetBytes;
  std::int64_t factorizations_ = 0;
  std::int64_t column_solves_ = 0;
  std::int64_t factor_solves_ = 0;
};

}  // namespace depict::texture
