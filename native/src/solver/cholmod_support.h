// Internal to the solver core: the CHOLMOD plumbing shared by
// SparseFactorization's CHOLMOD backends and SystemFactorizations' shared
// analysis (32-bit indices, real double).
#pragma once

#include <cholmod.h>

#include <string>

#include <Eigen/Core>

#include "depict/solver/sparse_factorization.h"

namespace depict::solver::cholmod_support {

// A cholmod_common (started by the constructor with errors reported as
// exceptions instead of printed, finished by the destructor) and
// cholmod_solve2's output and workspace, reused between solves. Free the
// factors made with it before it is destroyed.
class Common {
 public:
  Common();
  ~Common();
  Common(const Common&) = delete;
  Common& operator=(const Common&) = delete;

  // solve2 of `system` (CHOLMOD_A, CHOLMOD_DLt, ...) with L for B; the
  // result stays valid until the next solve. Throws fail(who, ...).
  const cholmod_dense& solve(int system, cholmod_factor* L, const cholmod_dense& B, const std::string& who);

  cholmod_common common{};

 private:
  cholmod_dense* x_ = nullptr;
  cholmod_dense* y_ = nullptr;
  cholmod_dense* e_ = nullptr;
};

// A's lower triangle as a CHOLMOD matrix sharing A's arrays (stype -1:
// the upper triangle is ignored), compressed or not.
cholmod_sparse lower_view(const SparseMatrix& A);

// B as a CHOLMOD dense matrix sharing B's array (read only).
cholmod_dense dense_view(const Eigen::Ref<const Eigen::MatrixXd>& B);

// The leading rows x cols block of X (CHOLMOD's column stride).
Eigen::MatrixXd to_matrix(const cholmod_dense& X, Eigen::Index rows, Eigen::Index cols);

// std::bad_alloc when CHOLMOD ran out of memory, else FactorizationError
// kBackendFailure "<who>: <call> failed (CHOLMOD status s)".
[[noreturn]] void fail(const std::string& who, const char* call, const cholmod_common& common);

// cholmod_factorize of A into L with one OpenMP thread (Debian's CHOLMOD
// asks for num_threads(4) in its supernodal loops, ~4x slower on two cores:
// thread_limits.h). Throws kNotPositiveDefinite naming A's column, or fail().
void factorize(const std::string& who, const cholmod_sparse& A, cholmod_factor* L, cholmod_common& common);

}  // namespace depict::solver::cholmod_support
