// Internal to the solver core: forward substitution with a sparse right-hand
// side, shared by the backends that end with a simplicial L D L^T.
#pragma once

#include <algorithm>
#include <vector>

#include <Eigen/Core>

#include "depict/solver/sparse_factorization.h"

namespace depict::solver::substitution {

// Sparse right-hand sides (Gilbert-Peierls). Column j of a Cholesky factor L
// holds rows that are all ancestors of j in the elimination tree, whose
// parent(j) is the smallest row below the diagonal of column j. So
// L y = b with b nonzero only in rows R leaves y zero outside the reach of
// R (R and all its ancestors), and the forward substitution need only visit
// those columns, in increasing order (a parent comes after its children).

// The strictly lower part of a factor in compressed columns: column j is
// rows[p], values[p] for p in [begin[j], end[j]).
struct LowerColumns {
  const int* begin;
  const int* end;
  const int* rows;
  const double* values;
};

class EliminationReach {
 public:
  void set_tree(Eigen::Index n, const LowerColumns& L) {
    parent_.assign(static_cast<std::size_t>(n), -1);
    for (Eigen::Index j = 0; j < n; ++j)
      for (int p = L.begin[j]; p < L.end[j]; ++p)
        if (parent_[j] < 0 || L.rows[p] < parent_[j]) parent_[j] = L.rows[p];
    mark_.assign(static_cast<std::size_t>(n), 0);
  }

  // y = L^-1 y for one column y (permuted rows) that is zero outside
  // `nonzero_rows`; returns the number of columns of L visited.
  Eigen::Index forward(const LowerColumns& L, const std::vector<int>& nonzero_rows, double* y) {
    reach_.clear();
    for (int r : nonzero_rows)
      for (int j = r; j >= 0 && !mark_[j]; j = parent_[j]) {
        mark_[j] = 1;
        reach_.push_back(j);
      }
    std::sort(reach_.begin(), reach_.end());
    for (int j : reach_) {
      mark_[j] = 0;
      const double yj = y[j];
      for (int p = L.begin[j]; p < L.end[j]; ++p) y[L.rows[p]] -= L.values[p] * yj;
    }
    return static_cast<Eigen::Index>(reach_.size());
  }

  // The reach of the last forward(), ascending.
  const std::vector<int>& reach() const { return reach_; }

 private:
  std::vector<int> parent_;
  std::vector<char> mark_;  // all zero between calls
  std::vector<int> reach_;
};

// Column c of a sparse B as permuted rows (row i of B -> permuted[i]) and
// their values scattered into y.
template <typename Permuted>
void scatter_column(const SparseMatrix& B, Eigen::Index c, Permuted&& permuted, std::vector<int>& rows, double* y) {
  rows.clear();
  for (SparseMatrix::InnerIterator it(B, c); it; ++it) {
    const int r = permuted(it.row());
    y[r] += it.value();
    rows.push_back(r);
  }
}

}  // namespace depict::solver::substitution
