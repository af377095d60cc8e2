// Tests for depict/solver/sparse_factorization.h, every case run on every
// backend, against dense Eigen LDLT as ground truth.
#include "depict/solver/sparse_factorization.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "solver/factorization_errors.h"

namespace depict::solver {
namespace {

using Kind = FactorizationError::Kind;

// Random sparse SPD matrix: a sparse symmetric pattern with random
// off-diagonal values, made strictly diagonally dominant.
SparseMatrix random_spd(int n, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), p(0.0, 1.0);
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd row_sum = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j)
    for (int i = j + 1; i < n; ++i)
      if (p(rng) < density || i == j + 1) {
        const double v = u(rng);
        entries.emplace_back(i, j, v);
        entries.emplace_back(j, i, v);
        row_sum[i] += std::abs(v);
        row_sum[j] += std::abs(v);
      }
  for (int i = 0; i < n; ++i) entries.emplace_back(i, i, row_sum[i] + 0.1 + p(rng));
  SparseMatrix A(n, n);
  A.setFromTriplets(entries.begin(), entries.end());
  return A;
}

Eigen::MatrixXd random_rhs(Eigen::Index n, Eigen::Index k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd B(n, k);
  for (Eigen::Index j = 0; j < k; ++j)
    for (Eigen::Index i = 0; i < n; ++i) B(i, j) = u(rng);
  return B;
}

double relative_error(const Eigen::MatrixXd& X, const Eigen::MatrixXd& reference) {
  return (X - reference).norm() / reference.norm();
}

Eigen::MatrixXd dense_solve(const SparseMatrix& A, const Eigen::MatrixXd& B) {
  return Eigen::MatrixXd(A).ldlt().solve(B);
}

class SparseFactorizationTest : public ::testing::TestWithParam<FactorizationBackend> {};

TEST_P(SparseFactorizationTest, SolvesLikeDenseLdlt) {
  for (int n : {1, 2, 17, 120}) {
    const SparseMatrix A = random_spd(n, 0.08, static_cast<unsigned>(n));
    SparseFactorization solver(GetParam());
    EXPECT_FALSE(solver.analyzed());
    solver.compute(A);
    EXPECT_TRUE(solver.analyzed());
    EXPECT_TRUE(solver.factorized());
    EXPECT_EQ(solver.size(), n);
    EXPECT_GE(solver.factor_nonzeros(), n);
    const Eigen::MatrixXd B = random_rhs(n, 1, 1);
    const Eigen::MatrixXd X = solver.solve(B);
    EXPECT_LT(relative_error(X, dense_solve(A, B)), 1e-12) << "n = " << n;
    EXPECT_LT((A * X - B).norm() / B.norm(), 1e-12);
  }
}

TEST_P(SparseFactorizationTest, SolvesSeveralColumnsAtOnce) {
  const SparseMatrix A = random_spd(200, 0.03, 9);
  SparseFactorization solver(GetParam());
  solver.compute(A);
  for (int k : {0, 1, 2, 3, 4, 5, 8, 9}) {
    const Eigen::MatrixXd B = random_rhs(200, k, static_cast<unsigned>(k));
    const Eigen::MatrixXd X = solver.solve(B);
    ASSERT_EQ(X.rows(), 200);
    ASSERT_EQ(X.cols(), k);
    if (k == 0) continue;
    EXPECT_LT(relative_error(X, dense_solve(A, B)), 1e-12) << "k = " << k;
    // Each column as if solved alone.
    for (int c = 0; c < k; ++c) EXPECT_LT(relative_error(X.col(c), solver.solve(B.col(c))), 1e-14);
  }
  // A block of a taller matrix (outer stride != rows) as input.
  const Eigen::MatrixXd tall = random_rhs(250, 3, 4);
  const Eigen::MatrixXd X = solver.solve(tall.middleRows(20, 200));
  EXPECT_LT(relative_error(X, dense_solve(A, tall.middleRows(20, 200))), 1e-12);
}

// The 5-point Laplacian of an s by s grid plus the identity: a mesh-like
// SPD matrix whose elimination tree is bushy, so a unit vector's reach is a
// small part of it.
SparseMatrix grid_laplacian(int s) {
  std::vector<Eigen::Triplet<double>> entries;
  auto id = [s](int x, int y) { return x + s * y; };
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x) {
      entries.emplace_back(id(x, y), id(x, y), 5.0);
      if (x + 1 < s) {
        entries.emplace_back(id(x + 1, y), id(x, y), -1.0);
        entries.emplace_back(id(x, y), id(x + 1, y), -1.0);
      }
      if (y + 1 < s) {
        entries.emplace_back(id(x, y + 1), id(x, y), -1.0);
        entries.emplace_back(id(x, y), id(x, y + 1), -1.0);
      }
    }
  SparseMatrix A(s * s, s * s);
  A.setFromTriplets(entries.begin(), entries.end());
  return A;
}

// Columns of unit vectors and of three-entry rows (a point constraint).
SparseMatrix sparse_rhs(Eigen::Index n, int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<Eigen::Index> row(0, n - 1);
  std::uniform_real_distribution<double> u(0.1, 1.0);
  std::vector<Eigen::Triplet<double>> entries;
  for (int c = 0; c < k; ++c) {
    const int count = c % 2 == 0 ? 1 : 3;
    std::vector<Eigen::Index> rows;
    while (static_cast<int>(rows.size()) < count) {
      const Eigen::Index r = row(rng);
      if (std::find(rows.begin(), rows.end(), r) == rows.end()) rows.push_back(r);
    }
    for (Eigen::Index r : rows) entries.emplace_back(r, c, count == 1 ? 1.0 : u(rng));
  }
  SparseMatrix B(n, k);
  B.setFromTriplets(entries.begin(), entries.end());
  return B;
}

// Mesh Laplacians factor into long runs of columns with a shared pattern
// (the separators of nested dissection), which the Eigen backend solves as
// dense blocks: every block width, tail and column count against the dense
// solve, and again after a refactorization with new values.
TEST_P(SparseFactorizationTest, SolvesMeshLaplaciansLikeDenseLdlt) {
  SparseMatrix A = grid_laplacian(31);
  SparseFactorization solver(GetParam());
  solver.compute(A);
  for (int round = 0; round < 2; ++round) {
    const Eigen::LDLT<Eigen::MatrixXd> dense{Eigen::MatrixXd(A)};
    for (int k : {1, 2, 3, 5}) {
      const Eigen::MatrixXd B = random_rhs(A.rows(), k, static_cast<unsigned>(k + 10 * round));
      const Eigen::MatrixXd X = solver.solve(B);
      EXPECT_LT(relative_error(X, dense.solve(B)), 1e-13) << "k = " << k << ", round " << round;
      for (int c = 0; c < k; ++c) EXPECT_LT(relative_error(X.col(c), solver.solve(B.col(c))), 1e-14);
    }
    const SparseMatrix E = sparse_rhs(A.rows(), 4, static_cast<unsigned>(3 + round));
    EXPECT_LT(relative_error(solver.solve_sparse(E), dense.solve(Eigen::MatrixXd(E))), 1e-13) << "round " << round;
    // New values, same pattern: the solves must follow them.
    for (Eigen::Index j = 0; j < A.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(A, j); it; ++it) it.valueRef() *= it.row() == j ? 1.5 : 0.75;
    solver.factorize(A);
  }
}

// Passes split over two threads (forced on a grid big enough to have two
// balanced groups of subtrees) give the one-thread results up to rounding,
// for dense and sparse right-hand sides and after a refactorization.
TEST(SparseFactorization, TwoThreadSolvesMatchOneThread) {
  SparseMatrix A = grid_laplacian(70);
  SparseFactorization two(FactorizationBackend::kEigenSimplicialLdlt), one(FactorizationBackend::kEigenSimplicialLdlt);
  EXPECT_EQ(two.two_thread_entries(), SparseFactorization::kDefaultTwoThreadEntries);
  two.compute(A);
  EXPECT_FALSE(two.solves_on_two_threads());  // too small for the default
  two.set_two_thread_entries(0);
  one.set_two_thread_entries(std::numeric_limits<Eigen::Index>::max());
  for (int round = 0; round < 2; ++round) {
    two.compute(A);
    one.compute(A);
    ASSERT_TRUE(two.solves_on_two_threads());
    ASSERT_FALSE(one.solves_on_two_threads());
    for (int k : {1, 2, 3}) {
      const Eigen::MatrixXd B = random_rhs(A.rows(), k, static_cast<unsigned>(k + round));
      const Eigen::MatrixXd X = two.solve(B);
      EXPECT_LT(relative_error(X, one.solve(B)), 1e-14) << "k = " << k;
      EXPECT_LT((A * X - B).norm() / B.norm(), 1e-12);
    }
    const SparseMatrix E = sparse_rhs(A.rows(), 5, static_cast<unsigned>(7 + round));
    EXPECT_LT(relative_error(two.solve_sparse(E), one.solve_sparse(E)), 1e-14);
    for (Eigen::Index j = 0; j < A.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(A, j); it; ++it) it.valueRef() *= it.row() == j ? 1.25 : 0.5;
  }
}

TEST_P(SparseFactorizationTest, SparseRightHandSidesMatchTheDenseSolve) {
  for (const SparseMatrix& A : {grid_laplacian(30), random_spd(150, 0.02, 5)}) {
    const Eigen::Index n = A.rows();
    SparseFactorization solver(GetParam());
    solver.compute(A);
    for (int k : {0, 1, 2, 3, 4, 5, 7}) {
      const SparseMatrix B = sparse_rhs(n, k, static_cast<unsigned>(k + n));
      const Eigen::MatrixXd X = solver.solve_sparse(B);
      ASSERT_EQ(X.rows(), n);
      ASSERT_EQ(X.cols(), k);
      if (k == 0) continue;
      const Eigen::MatrixXd dense = solver.solve(Eigen::MatrixXd(B));
      EXPECT_LT(relative_error(X, dense), 1e-13) << "k = " << k;
      EXPECT_LT((A * X - Eigen::MatrixXd(B)).norm() / Eigen::MatrixXd(B).norm(), 1e-12);
      EXPECT_GE(solver.last_forward_columns(), B.nonZeros());
      EXPECT_LE(solver.last_forward_columns(), n * k);
    }
  }
  // On the grid a unit vector's forward substitution visits a small part
  // of the factor's columns: that is the point of the sparse solve.
  SparseFactorization grid(GetParam());
  grid.compute(grid_laplacian(40));
  Eigen::Index most = 0;
  for (Eigen::Index v = 0; v < 1600; v += 37) {
    SparseMatrix e(1600, 1);
    e.insert(v, 0) = 1.0;
    const Eigen::MatrixXd x = grid.solve_sparse(e);
    EXPECT_LT((x - grid.solve(Eigen::MatrixXd(e))).norm() / x.norm(), 1e-13);
    most = std::max(most, grid.last_forward_columns());
  }
  EXPECT_LT(most, 1600 / 4);
}

TEST_P(SparseFactorizationTest, SparseSolveFollowsRefactorizationAndChecksItsInput) {
  SparseMatrix A = grid_laplacian(12);
  SparseFactorization solver(GetParam());
  const SparseMatrix B = sparse_rhs(144, 3, 2);
  EXPECT_EQ(kind_of_error([&] { solver.solve_sparse(B); }), Kind::kNotFactored);
  solver.compute(A);
  EXPECT_EQ(kind_of_error([&] { solver.solve_sparse(sparse_rhs(143, 1, 2)); }), Kind::kSizeMismatch);
  // New values, same pattern: the tree and the values of the new factor.
  A.diagonal() *= 3.0;
  solver.factorize(A);
  EXPECT_LT(relative_error(solver.solve_sparse(B), dense_solve(A, Eigen::MatrixXd(B))), 1e-12);
  // An uncompressed right-hand side.
  SparseMatrix loose(144, 2);
  loose.reserve(Eigen::VectorXi::Constant(2, 4));
  loose.insert(5, 0) = 1.0;
  loose.insert(100, 1) = -2.0;
  loose.insert(7, 1) = 0.5;
  ASSERT_FALSE(loose.isCompressed());
  EXPECT_LT(relative_error(solver.solve_sparse(loose), dense_solve(A, Eigen::MatrixXd(loose))), 1e-12);
}

TEST_P(SparseFactorizationTest, ReadsOnlyTheLowerTriangle) {
  const SparseMatrix A = random_spd(60, 0.1, 3);
  const SparseMatrix lower = A.triangularView<Eigen::Lower>();
  SparseMatrix garbage_upper = A;
  for (Eigen::Index j = 0; j < garbage_upper.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(garbage_upper, j); it; ++it)
      if (it.row() < j) it.valueRef() = 1e6;
  const Eigen::MatrixXd B = random_rhs(60, 2, 5);
  const Eigen::MatrixXd reference = dense_solve(A, B);
  for (const SparseMatrix* M : {&lower, static_cast<const SparseMatrix*>(&garbage_upper)}) {
    SparseFactorization solver(GetParam());
    solver.compute(*M);
    EXPECT_LT(relative_error(solver.solve(B), reference), 1e-12);
  }
}

TEST_P(SparseFactorizationTest, RefactorizesNewValuesWithTheSamePattern) {
  const SparseMatrix A = random_spd(80, 0.05, 21);
  SparseFactorization solver(GetParam());
  solver.analyze(A);
  EXPECT_TRUE(solver.analyzed());
  EXPECT_FALSE(solver.factorized());
  EXPECT_EQ(solver.factor_nonzeros(), 0);
  const Eigen::MatrixXd B = random_rhs(80, 3, 2);
  for (double shift : {0.0, 1.0, 10.0}) {
    SparseMatrix A2 = A;
    for (Eigen::Index j = 0; j < A2.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(A2, j); it; ++it) {
        if (it.row() == j) it.valueRef() += shift;
        else it.valueRef() *= 1.0 + 0.1 * shift;
      }
    A2.diagonal().array() += A2.cwiseAbs().toDense().rowwise().sum().array();  // keep it SPD
    solver.factorize(A2);
    EXPECT_LT(relative_error(solver.solve(B), dense_solve(A2, B)), 1e-12) << "shift " << shift;
  }
  // An explicit zero is part of the pattern: a matrix storing it still matches.
  SparseMatrix with_zero = A;
  for (SparseMatrix::InnerIterator it(with_zero, 3); it; ++it)
    if (it.row() > 3) it.valueRef() = 0.0;
  solver.factorize(with_zero);
  EXPECT_LT(relative_error(solver.solve(B), dense_solve(with_zero, B)), 1e-12);
}

TEST_P(SparseFactorizationTest, RejectsAPatternMismatch) {
  const SparseMatrix A = random_spd(40, 0.05, 8);
  SparseFactorization solver(GetParam());
  solver.compute(A);

  SparseMatrix extra = A;
  extra.coeffRef(39, 0) += 0.01;  // a new lower entry (A(39, 0) is not stored)
  extra.coeffRef(0, 39) += 0.01;
  ASSERT_NE(extra.nonZeros(), A.nonZeros());
  EXPECT_EQ(kind_of_error([&] { solver.factorize(extra); }), Kind::kPatternMismatch);
  EXPECT_FALSE(solver.factorized());
  EXPECT_EQ(kind_of_error([&] { solver.solve(random_rhs(40, 1, 0)); }), Kind::kNotFactored);

  SparseMatrix missing = A;
  missing.prune([](Eigen::Index i, Eigen::Index j, double) { return !(i == 1 && j == 0); });
  EXPECT_EQ(kind_of_error([&] { solver.factorize(missing); }), Kind::kPatternMismatch);

  // The upper triangle is not part of the pattern.
  SparseMatrix upper_only_change = A;
  upper_only_change.coeffRef(0, 39) = 5.0;
  EXPECT_NO_THROW(solver.factorize(upper_only_change));

  EXPECT_EQ(kind_of_error([&] { solver.factorize(random_spd(41, 0.05, 8)); }), Kind::kSizeMismatch);
  // Still usable after the errors.
  solver.factorize(A);
  const Eigen::MatrixXd B = random_rhs(40, 1, 3);
  EXPECT_LT(relative_error(solver.solve(B), dense_solve(A, B)), 1e-12);
}

TEST_P(SparseFactorizationTest, RejectsMatricesThatAreNotPositiveDefinite) {
  // Indefinite: one negative eigenvalue.
  SparseMatrix indefinite = random_spd(30, 0.1, 4);
  indefinite.coeffRef(17, 17) = -1.0;
  SparseFactorization solver(GetParam());
  try {
    solver.compute(indefinite);
    ADD_FAILURE() << "indefinite matrix accepted";
  } catch (const FactorizationError& e) {
    EXPECT_EQ(e.kind(), Kind::kNotPositiveDefinite);
    EXPECT_NE(std::string(e.what()).find("not positive definite"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(solver.analyzed());
  EXPECT_FALSE(solver.factorized());
  // Recovers on a good matrix of the same pattern.
  SparseMatrix good = indefinite;
  good.coeffRef(17, 17) = 50.0;
  solver.factorize(good);
  const Eigen::MatrixXd B = random_rhs(30, 2, 1);
  EXPECT_LT(relative_error(solver.solve(B), dense_solve(good, B)), 1e-12);

  // Negative definite.
  const SparseMatrix negative = -random_spd(30, 0.1, 4);
  EXPECT_EQ(kind_of_error([&] { solver.compute(negative); }), Kind::kNotPositiveDefinite);

  // Semi-definite with an exactly zero pivot: a decoupled zero row.
  SparseMatrix singular = random_spd(10, 0.0, 6);  // tridiagonal
  singular.coeffRef(9, 9) = 0.0;
  singular.coeffRef(9, 8) = 0.0;
  singular.coeffRef(8, 9) = 0.0;
  EXPECT_EQ(kind_of_error([&] { solver.compute(singular); }), Kind::kNotPositiveDefinite);

}

TEST_P(SparseFactorizationTest, ReportsCallsOutOfOrderAndWrongSizes) {
  SparseFactorization solver(GetParam());
  EXPECT_EQ(solver.backend(), GetParam());
  EXPECT_EQ(kind_of_error([&] { solver.solve(Eigen::MatrixXd::Ones(3, 1)); }), Kind::kNotFactored);
  const SparseMatrix A = random_spd(5, 0.5, 1);
  EXPECT_EQ(kind_of_error([&] { solver.factorize(A); }), Kind::kNotAnalyzed);
  EXPECT_EQ(kind_of_error([&] { solver.analyze(SparseMatrix(4, 5)); }), Kind::kNotSquare);
  solver.compute(A);
  try {
    solver.solve(Eigen::MatrixXd::Ones(6, 2));
    ADD_FAILURE() << "no error";
  } catch (const FactorizationError& e) {
    EXPECT_EQ(e.kind(), Kind::kSizeMismatch);
    EXPECT_NE(std::string(e.what()).find("6 x 2"), std::string::npos) << e.what();
  }
  // A new analysis discards the old factorization.
  solver.analyze(random_spd(7, 0.5, 2));
  EXPECT_FALSE(solver.factorized());
  EXPECT_EQ(solver.size(), 7);
}

TEST_P(SparseFactorizationTest, HandlesTheEmptyMatrix) {
  SparseFactorization solver(GetParam());
  solver.compute(SparseMatrix(0, 0));
  EXPECT_TRUE(solver.factorized());
  EXPECT_EQ(solver.solve(Eigen::MatrixXd(0, 3)).cols(), 3);
}

TEST_P(SparseFactorizationTest, MovesKeepTheFactorization) {
  const SparseMatrix A = random_spd(50, 0.1, 12);
  SparseFactorization solver(GetParam());
  solver.compute(A);
  SparseFactorization moved = std::move(solver);
  const Eigen::MatrixXd B = random_rhs(50, 2, 7);
  EXPECT_LT(relative_error(moved.solve(B), dense_solve(A, B)), 1e-12);
  SparseFactorization other(GetParam());
  other = std::move(moved);
  EXPECT_LT(relative_error(other.solve(B), dense_solve(A, B)), 1e-12);
}

TEST_P(SparseFactorizationTest, UncompressedInputWorks) {
  SparseMatrix A = random_spd(30, 0.1, 15);
  SparseMatrix uncompressed = A;
  uncompressed.uncompress();
  ASSERT_FALSE(uncompressed.isCompressed());
  SparseFactorization solver(GetParam());
  solver.compute(uncompressed);
  solver.factorize(A);  // same pattern, compressed
  const Eigen::MatrixXd B = random_rhs(30, 3, 2);
  EXPECT_LT(relative_error(solver.solve(B), dense_solve(A, B)), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, SparseFactorizationTest,
                         ::testing::Values(FactorizationBackend::kEigenSimplicialLdlt,
                                           FactorizationBackend::kCholmodSupernodalLlt,
                                           FactorizationBackend::kCholmodSimplicialLdlt),
                         [](const ::testing::TestParamInfo<FactorizationBackend>& param_info) {
                           return std::string(to_string(param_info.param));
                         });

TEST(SparseFactorization, DefaultBackendIsTheDocumentedOne) {
  EXPECT_EQ(SparseFactorization().backend(), kDefaultFactorizationBackend);
}

TEST(SparseFactorization, BackendsAgreeOnALargerSystem) {
  const SparseMatrix A = random_spd(2000, 0.002, 31);
  const Eigen::MatrixXd B = random_rhs(2000, 3, 8);
  SparseFactorization eigen(FactorizationBackend::kEigenSimplicialLdlt);
  eigen.compute(A);
  const Eigen::MatrixXd reference = eigen.solve(B);
  EXPECT_LT((A * reference - B).norm() / B.norm(), 1e-12);
  for (FactorizationBackend backend :
       {FactorizationBackend::kCholmodSupernodalLlt, FactorizationBackend::kCholmodSimplicialLdlt}) {
    SparseFactorization solver(backend);
    solver.compute(A);
    EXPECT_LT(relative_error(solver.solve(B), reference), 1e-11) << to_string(backend);
  }
}

TEST(FactorizationError, EveryKindHasItsOwnName) {
  using K = FactorizationError::Kind;
  const std::vector<std::string> names = {
      to_string(K::kNotSquare),      to_string(K::kSizeMismatch),        to_string(K::kPatternMismatch),
      to_string(K::kNotAnalyzed),    to_string(K::kNotFactored),         to_string(K::kNotPositiveDefinite),
      to_string(K::kBackendFailure)};
  EXPECT_EQ(names[5], "not_positive_definite");
  std::vector<std::string> sorted = names;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_EQ(std::count(names.begin(), names.end(), "unknown"), 0);
}

}  // namespace
}  // namespace depict::solver
