// Tests for depict/texture/smw_solver.h against a dense KKT solve.
#include "depict/texture/smw_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "depict/texture/errors.h"

namespace depict::texture {
namespace {

// 1D Laplacian plus identity: SPD, sparse, n by n.
SparseMatrix spd_matrix(int n) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 3.0 + 0.01 * i);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, -1.0);
      t.emplace_back(i + 1, i, -1.0);
    }
  }
  SparseMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

Eigen::MatrixXd dense_kkt(const SparseMatrix& A, const Eigen::MatrixXd& B, const std::vector<ConstraintRow>& rows,
                          const Eigen::MatrixXd& D) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(rows.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = Eigen::MatrixXd(A);
  for (int j = 0; j < m; ++j)
    for (std::size_t i = 0; i < rows[j].index.size(); ++i) {
      K(n + j, rows[j].index[i]) += rows[j].weight[i];
      K(rows[j].index[i], n + j) += rows[j].weight[i];
    }
  Eigen::MatrixXd rhs(n + m, B.cols());
  rhs.topRows(n) = B;
  rhs.bottomRows(m) = D;
  return K.fullPivLu().solve(rhs).topRows(n);
}

ConstraintRow row3(int a, double wa, int b, double wb, int c, double wc) { return {{a, b, c}, {wa, wb, wc}}; }

TEST(SmwConstraintSolver, UnconstrainedIsPlainSolve) {
  const SparseMatrix A = spd_matrix(20);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(20, 2);
  SmwConstraintSolver s;
  s.precompute(A, B);
  EXPECT_LT((Eigen::MatrixXd(A) * s.solve() - B).norm(), 1e-12);
  EXPECT_EQ(s.factorizations(), 1);
}

// A solver on spd_matrix(n) beside the rows and values a dense KKT solve
// gets, kept in the solver's order (remove moves the last row into the hole).
struct KktCase {
  explicit KktCase(int n) : A(spd_matrix(n)), B(Eigen::MatrixXd::Random(n, 2)) { s.precompute(A, B); }
  int add(const ConstraintRow& row, const Eigen::RowVector2d& value) {
    rows.push_back(row);
    D.conservativeResize(D.rows() + 1, 2);
    D.row(D.rows() - 1) = value;
    return s.add(row, value);
  }
  void replace(const std::vector<int>& which, const std::vector<ConstraintRow>& new_rows) {
    for (std::size_t i = 0; i < which.size(); ++i) rows[which[i]] = new_rows[i];
    s.replace(which, new_rows, Eigen::MatrixXd(D(which, Eigen::all)));
  }
  void remove(int j) {
    s.remove(j);
    rows[j] = rows.back();
    rows.pop_back();
    D.row(j) = D.row(D.rows() - 1);
    D.conservativeResize(D.rows() - 1, 2);
  }
  double error() const { return (s.solve() - dense_kkt(A, B, rows, D)).cwiseAbs().maxCoeff(); }

  SparseMatrix A;
  Eigen::MatrixXd B;
  SmwConstraintSolver s;
  std::vector<ConstraintRow> rows;
  Eigen::MatrixXd D = Eigen::MatrixXd(0, 2);
};

TEST(SmwConstraintSolver, AddReplaceRemoveMatchDenseKkt) {
  KktCase k(40);
  auto check = [&] {
    EXPECT_LT(k.error(), 1e-11);
    EXPECT_LT(k.s.residual(k.s.solve()), 1e-12);
  };
  for (int j = 0; j < 5; ++j) {
    EXPECT_EQ(k.add(row3(3 + 7 * j, 0.2, 4 + 7 * j, 0.5, 5 + 7 * j, 0.3), Eigen::RowVector2d(0.1 * j, -0.3 * j)), j);
    check();
  }
  EXPECT_EQ(k.s.column_solves(), 5);
  // Replacing two rows solves exactly two columns.
  k.replace({1, 3}, {row3(10, 0.6, 11, 0.2, 12, 0.2), row3(30, 0.1, 31, 0.1, 32, 0.8)});
  check();
  EXPECT_EQ(k.s.column_solves(), 7);
  // New values cost nothing.
  k.D.row(2) << 5.0, 6.0;
  k.s.set_value(2, k.D.row(2));
  check();
  // Removal: the last row moves into the hole.
  k.remove(1);
  check();
  EXPECT_EQ(k.s.column_solves(), 7);
  EXPECT_EQ(k.s.factorizations(), 1);
}

TEST(SmwConstraintSolver, SchurFactorUpdatedFromAnyRowMatchesDenseKkt) {
  // The Schur factor is refactored only from the first changed row: every
  // position of a change (first, middle, last) and removals of the last and
  // the first row.
  KktCase k(120);
  for (int j = 0; j < 36; ++j)
    k.add(row3(3 * j, 0.2, 3 * j + 1, 0.5, 3 * j + 2, 0.3), Eigen::RowVector2d(std::sin(j), std::cos(3.0 * j)));
  EXPECT_LT(k.error(), 1e-10);
  for (int j : {35, 17, 0}) {
    k.replace({j}, {row3(3 * j, 0.6, 3 * j + 1, 0.1, 3 * j + 2, 0.3)});
    EXPECT_LT(k.error(), 1e-10);
  }
  for (int j : {35, 0}) {
    k.remove(j);
    EXPECT_LT(k.error(), 1e-10);
  }
}

TEST(SmwConstraintSolver, ColumnsPastTheMemoryBudgetAreRefusedAndStateKept) {
  KktCase k(40);
  k.s.set_column_budget(3 * 40 * 8);  // three columns of 40 doubles
  for (int j = 0; j < 3; ++j) k.add(row3(3 * j, 0.2, 3 * j + 1, 0.5, 3 * j + 2, 0.3), Eigen::RowVector2d(j, -j));
  const Eigen::MatrixXd before = k.s.solve();
  try {
    k.s.add(row3(20, 0.2, 21, 0.5, 22, 0.3), Eigen::RowVector2d(1, 1));
    FAIL() << "expected kTooManyConstraints";
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), TextureError::Kind::kTooManyConstraints);
    EXPECT_NE(std::string(e.what()).find("holds 3 constraints on 40 unknowns"), std::string::npos) << e.what();
  }
  EXPECT_EQ(k.s.num_constraints(), 3);
  EXPECT_EQ(k.s.solve(), before);
  EXPECT_LT(k.error(), 1e-11);
}

TEST(SmwConstraintSolver, DependentRowsAreRejectedAndStateKept) {
  const SparseMatrix A = spd_matrix(10);
  SmwConstraintSolver s;
  s.precompute(A, Eigen::MatrixXd::Zero(10, 2));
  s.add(row3(1, 0.5, 2, 0.25, 3, 0.25), Eigen::RowVector2d(1, 2));
  const Eigen::MatrixXd before = s.solve();
  try {
    s.add(row3(1, 0.5, 2, 0.25, 3, 0.25), Eigen::RowVector2d(1, 3));
    FAIL() << "expected kTooManyConstraints";
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), TextureError::Kind::kTooManyConstraints);
    EXPECT_NE(std::string(e.what()).find("more constraints than the patch can satisfy"), std::string::npos);
  }
  EXPECT_EQ(s.num_constraints(), 1);
  EXPECT_EQ(s.solve(), before);
  // A sum of two rows depends on them.
  s.add(row3(5, 1.0, 6, 0.0, 7, 0.0), Eigen::RowVector2d(0, 0));
  EXPECT_THROW(s.add({{1, 2, 3, 5}, {0.5, 0.25, 0.25, 1.0}}, Eigen::RowVector2d(0, 0)), TextureError);
  EXPECT_EQ(s.num_constraints(), 2);
}

TEST(SmwConstraintSolver, RefactorizeKeepsPatternAndRecomputesColumns) {
  const int n = 30;
  SparseMatrix A = spd_matrix(n);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, 2);
  SmwConstraintSolver s;
  s.precompute(A, B);
  std::vector<ConstraintRow> rows = {row3(2, 0.3, 3, 0.3, 4, 0.4), row3(20, 1.0, 21, 0.0, 22, 0.0)};
  Eigen::MatrixXd D(2, 2);
  D << 1, 2, 3, 4;
  A *= 2.0;
  s.refactorize(A, B, rows, D);
  EXPECT_EQ(s.factorizations(), 2);
  EXPECT_LT((s.solve() - dense_kkt(A, B, rows, D)).cwiseAbs().maxCoeff(), 1e-11);
}

// A = F diag(d)^-1 F with F = spd_matrix(n), and a random B (n by 2).
struct ProductSystem {
  SparseMatrix F, A;
  Eigen::VectorXd d;
  Eigen::MatrixXd B;
  explicit ProductSystem(int n)
      : F(spd_matrix(n)), d(Eigen::VectorXd::LinSpaced(n, 0.5, 2.0)), B(Eigen::MatrixXd::Random(n, 2)) {
    A = F * d.cwiseInverse().asDiagonal() * F;
  }
};

TEST(SmwConstraintSolver, ProductFormMatchesDenseKkt) {
  const ProductSystem sys(25);
  const SparseMatrix& F = sys.F;
  const SparseMatrix& A = sys.A;
  const Eigen::VectorXd& d = sys.d;
  const Eigen::MatrixXd& B = sys.B;
  SmwConstraintSolver s;
  s.precompute_product(F, d, B);
  std::vector<ConstraintRow> rows = {row3(3, 0.2, 4, 0.5, 5, 0.3), row3(15, 0.1, 16, 0.1, 17, 0.8)};
  Eigen::MatrixXd D(2, 2);
  D << 0.3, -0.2, 1.0, 0.5;
  s.add(rows[0], D.row(0));
  s.add(rows[1], D.row(1));
  EXPECT_LT((s.solve() - dense_kkt(A, B, rows, D)).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_THROW(s.precompute_product(F, -d, B), TextureError);
}

// A constraint walking along the strip of triangles (i, i+1, i+2) of the
// unknowns, with varying weights: the cached unit columns give the same
// solution as the dense KKT system at every step. A new row is solved
// directly (one solve), its unit columns once it moves on the same
// unknowns, and then only the unknown that enters a row is solved.
TEST(SmwConstraintSolver, CachedUnitColumnsMatchTheKktAlongAWalk) {
  const ProductSystem sys(60);
  for (bool product : {false, true}) {
    SCOPED_TRACE(product ? "product form" : "direct");
    SmwConstraintSolver s;
    if (product)
      s.precompute_product(sys.F, sys.d, sys.B);
    else
      s.precompute(sys.A, sys.B);
    std::vector<ConstraintRow> rows = {row3(40, 0.3, 41, 0.3, 42, 0.4), row3(2, 0.2, 3, 0.5, 4, 0.3)};
    Eigen::MatrixXd D(2, 2);
    D << 0.3, -0.2, 1.0, 0.5;
    s.add(rows[0], D.row(0));
    s.add(rows[1], D.row(1));
    EXPECT_EQ(s.factor_solves(), 2);
    EXPECT_EQ(s.column_cache().size(), 0);
    for (int step = 0; step < 30; ++step) {
      const auto before = s.factor_solves();
      const int i = 2 + step / 3;  // three steps per triangle
      const double t = 0.1 + 0.25 * (step % 3);
      rows[1] = row3(i, 1.0 - t - 0.2, i + 1, t, i + 2, 0.2);
      D.row(1) << 1.0 + 0.01 * step, 0.5 - 0.02 * step;
      s.replace({1}, {rows[1]}, D.row(1));
      EXPECT_EQ(s.factor_solves() - before, step == 0 ? 3 : step % 3 == 0 ? 1 : 0) << "step " << step;
      EXPECT_LT((s.solve() - dense_kkt(sys.A, sys.B, rows, D)).cwiseAbs().maxCoeff(), 1e-10) << "step " << step;
    }
    // W columns formed: two adds and 30 replacements, whatever the solves.
    EXPECT_EQ(s.column_solves(), 32);
    EXPECT_EQ(s.factorizations(), 1);
    // Walking back over cached triangles solves nothing.
    const auto before = s.factor_solves();
    rows[1] = row3(5, 0.2, 6, 0.3, 7, 0.5);
    s.replace({1}, {rows[1]}, D.row(1));
    EXPECT_EQ(s.factor_solves(), before);
    EXPECT_LT((s.solve() - dense_kkt(sys.A, sys.B, rows, D)).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(SmwConstraintSolver, EvictionAndRefactorizationKeepTheSolutionExact) {
  const int n = 50;
  SparseMatrix A = spd_matrix(n);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, 2);
  SmwConstraintSolver s;
  s.set_column_cache_budget(0);  // only the columns of the last call
  s.precompute(A, B);
  std::vector<ConstraintRow> rows = {row3(10, 0.3, 11, 0.3, 12, 0.4), row3(30, 0.2, 31, 0.5, 32, 0.3)};
  Eigen::MatrixXd D(2, 2);
  D << 0.3, -0.2, 1.0, 0.5;
  s.add(rows[0], D.row(0));
  s.add(rows[1], D.row(1));
  for (int step = 0; step < 12; ++step) {
    // Twice on the same unknowns: the second time from unit columns.
    rows[step % 2] = row3(5 + 3 * step, 0.5, 6 + 3 * step, 0.25, 7 + 3 * step, 0.25);
    s.replace({step % 2}, {rows[step % 2]}, D.row(step % 2));
    EXPECT_LT((s.solve() - dense_kkt(A, B, rows, D)).cwiseAbs().maxCoeff(), 1e-11) << "step " << step;
    rows[step % 2].weight = {0.25, 0.5, 0.25};
    s.replace({step % 2}, {rows[step % 2]}, D.row(step % 2));
    EXPECT_LE(s.column_cache().size(), 3);
    EXPECT_LT((s.solve() - dense_kkt(A, B, rows, D)).cwiseAbs().maxCoeff(), 1e-11) << "step " << step;
  }
  EXPECT_GT(s.column_cache().evictions(), 0);
  // New values of A: the cached columns belong to the old factor and must go.
  s.set_column_cache_budget(ColumnCache::kDefaultBudgetBytes);
  s.replace({0, 1}, rows, D);
  A *= 3.0;
  s.refactorize(A, B, rows, D);
  EXPECT_EQ(s.column_cache().size(), 0);
  const auto before = s.factor_solves();
  s.replace({0}, {rows[0]}, D.row(0));  // its unknowns were cached before the refactorization
  EXPECT_EQ(s.factor_solves() - before, 3);
  EXPECT_LT((s.solve() - dense_kkt(A, B, rows, D)).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(SmwConstraintSolver, BadInputNamesTheProblem) {
  SmwConstraintSolver s;
  s.precompute(spd_matrix(5), Eigen::MatrixXd::Zero(5, 2));
  EXPECT_THROW(s.add(row3(1, 0.5, 9, 0.5, 2, 0.0), Eigen::RowVector2d(0, 0)), TextureError);
  EXPECT_THROW(s.add({{}, {}}, Eigen::RowVector2d(0, 0)), TextureError);
  EXPECT_THROW(s.add(row3(1, 0.0, 2, 0.0, 3, 0.0), Eigen::RowVector2d(0, 0)), TextureError);
  EXPECT_THROW(s.add(row3(1, 0.5, 2, 0.5, 3, 0.0), Eigen::RowVectorXd::Zero(3)), TextureError);
  EXPECT_THROW(s.remove(0), TextureError);
  EXPECT_THROW(s.precompute(spd_matrix(5), Eigen::MatrixXd::Zero(4, 2)), TextureError);
}

}  // namespace
}  // namespace depict::texture
