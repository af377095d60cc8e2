#include "cholmod_support.h"

#include <new>

#include "depict/solver/thread_limits.h"

namespace depict::solver::cholmod_support {

Common::Common() {
  cholmod_start(&common);
  common.print = 0;
}

Common::~Common() {
  cholmod_free_dense(&x_, &common);
  cholmod_free_dense(&y_, &common);
  cholmod_free_dense(&e_, &common);
  cholmod_finish(&common);
}

const cholmod_dense& Common::solve(int system, cholmod_factor* L, const cholmod_dense& B, const std::string& who) {
  // B is input only.
  if (!cholmod_solve2(system, L, const_cast<cholmod_dense*>(&B), nullptr, &x_, nullptr, &y_, &e_, &common)) {
    fail(who, "cholmod_solve2", common);
  }
  return *x_;
}

cholmod_sparse lower_view(const SparseMatrix& A) {
  cholmod_sparse v{};
  v.nrow = static_cast<std::size_t>(A.rows());
  v.ncol = static_cast<std::size_t>(A.cols());
  v.nzmax = static_cast<std::size_t>(A.data().allocatedSize());
  // CHOLMOD does not write through these: analyze and factorize take A
  // as input only.
  v.p = const_cast<int*>(A.outerIndexPtr());
  v.i = const_cast<int*>(A.innerIndexPtr());
  v.nz = const_cast<int*>(A.innerNonZeroPtr());
  v.x = const_cast<double*>(A.valuePtr());
  v.stype = -1;
  v.itype = CHOLMOD_INT;
  v.xtype = CHOLMOD_REAL;
  v.dtype = CHOLMOD_DOUBLE;
  v.sorted = 1;
  v.packed = A.isCompressed() ? 1 : 0;
  return v;
}

cholmod_dense dense_view(const Eigen::Ref<const Eigen::MatrixXd>& B) {
  cholmod_dense b{};
  b.nrow = static_cast<std::size_t>(B.rows());
  b.ncol = static_cast<std::size_t>(B.cols());
  b.d = static_cast<std::size_t>(B.outerStride());
  b.nzmax = b.d * b.ncol;
  b.x = const_cast<double*>(B.data());
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  return b;
}

Eigen::MatrixXd to_matrix(const cholmod_dense& X, Eigen::Index rows, Eigen::Index cols) {
  Eigen::MatrixXd M(rows, cols);
  const auto* x = static_cast<const double*>(X.x);
  for (Eigen::Index c = 0; c < cols; ++c)
    M.col(c) = Eigen::Map<const Eigen::VectorXd>(x + static_cast<std::size_t>(c) * X.d, rows);
  return M;
}

void fail(const std::string& who, const char* call, const cholmod_common& common) {
  if (common.status == CHOLMOD_OUT_OF_MEMORY) throw std::bad_alloc();
  throw FactorizationError(FactorizationError::Kind::kBackendFailure,
                           who + ": " + call + " failed (CHOLMOD status " + std::to_string(common.status) + ")");
}

void factorize(const std::string& who, const cholmod_sparse& A, cholmod_factor* L, cholmod_common& common) {
  int ok = 0;
  {
    const ScopedOpenMpThreads one_openmp_thread(1);
    ok = cholmod_factorize(const_cast<cholmod_sparse*>(&A), L, &common);  // A is input only
  }
  if (common.status == CHOLMOD_NOT_POSDEF || (ok && L->minor < L->n)) {
    const int column = static_cast<const int*>(L->Perm)[L->minor];
    throw FactorizationError(FactorizationError::Kind::kNotPositiveDefinite,
                             who + ": matrix is not positive definite (factorization failed at column " +
                                 std::to_string(column) + " of A)");
  }
  if (!ok || common.status < CHOLMOD_OK) fail(who, "cholmod_factorize", common);
}

}  // namespace depict::solver::cholmod_support
