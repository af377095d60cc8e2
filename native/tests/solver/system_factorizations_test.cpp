// Tests for depict/solver/system_factorizations.h.
#include "depict/solver/system_factorizations.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "depict/geometry/laplacian.h"
#include "depict/geometry/primitives.h"
#include "solver/factorization_errors.h"

namespace depict::solver {
namespace {

using Kind = FactorizationError::Kind;

// Two systems shaped like a shading stroke's (shading/stroke_solver.h): a
// bilaplacian plus identity, and the same plus a heavy penalty on a few
// vertex pairs, which the first stores as explicit zeros so both have one
// pattern.
struct Systems {
  SparseMatrix plain, penalised;
};

Systems stroke_like_systems(int n) {
  const auto grid = geometry::grid_mesh(n, n);
  const SparseMatrix B = geometry::bilaplacian(grid.V, grid.F);
  const Eigen::Index N = B.rows();
  std::vector<Eigen::Triplet<double>> pairs;
  for (int r = 0; r < n; ++r) {
    const int v = r * (n + 1) + n / 2;  // a column of vertices, like a stroke's crossed edges
    pairs.emplace_back(r, v, 0.3);
    pairs.emplace_back(r, v + 1, 0.7);
  }
  SparseMatrix M(n, N);
  M.setFromTriplets(pairs.begin(), pairs.end());
  const SparseMatrix MtM = SparseMatrix(M.transpose()) * M;
  SparseMatrix I(N, N);
  I.setIdentity();
  Systems s;
  s.plain = B + I + 0.0 * MtM;
  s.penalised = B + I + 1e7 * MtM;
  s.plain.makeCompressed();
  s.penalised.makeCompressed();
  return s;
}

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

TEST(SystemFactorizations, SharedAnalysisSolvesBothSystemsAsSeparateFactorizationsDo) {
  const Systems s = stroke_like_systems(30);
  ASSERT_EQ(s.plain.nonZeros(), s.penalised.nonZeros());
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(s.plain.rows(), 3);
  SystemFactorizations shared(2);
  EXPECT_EQ(shared.scheme(), FactorizationScheme::kSharedAnalysis);
  shared.analyze(s.penalised);
  EXPECT_TRUE(shared.analyzed_for(s.plain));
  // Both factorizations at once, as the stroke solver runs them.
  std::thread second([&] { shared.factorize(1, s.plain); });
  shared.factorize(0, s.penalised);
  second.join();
  ASSERT_TRUE(shared.factorized(0));
  ASSERT_TRUE(shared.factorized(1));
  int k = 0;
  for (const SparseMatrix* A : {&s.penalised, &s.plain}) {
    SparseFactorization reference(FactorizationBackend::kEigenSimplicialLdlt);
    reference.compute(*A);
    const Eigen::MatrixXd X = shared.solve(k++, B);
    EXPECT_LT(relative_difference(X, reference.solve(B)), 1e-9);
    EXPECT_LT(relative_difference(*A * X, B), 1e-9);  // and it solves the system
  }
  // The two solutions differ: the penalty is really in system 0 only.
  EXPECT_GT(relative_difference(shared.solve(0, B), shared.solve(1, B)), 1e-3);
}

TEST(SystemFactorizations, PerSystemSchemeMatchesTheSharedOne) {
  const Systems s = stroke_like_systems(20);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(s.plain.rows(), 2);
  SystemFactorizations shared(2), separate(2, FactorizationScheme::kPerSystem);
  for (SystemFactorizations* f : {&shared, &separate}) {
    f->analyze(s.plain);
    f->factorize(0, s.penalised);
    f->factorize(1, s.plain);
  }
  for (int k = 0; k < 2; ++k) EXPECT_LT(relative_difference(shared.solve(k, B), separate.solve(k, B)), 1e-9);
}

TEST(SystemFactorizations, ReanalysesOnlyForANewPatternAndReportsMisuse) {
  const Systems s = stroke_like_systems(10);
  const Systems other = stroke_like_systems(11);
  for (FactorizationScheme scheme : {FactorizationScheme::kSharedAnalysis, FactorizationScheme::kPerSystem}) {
    SystemFactorizations f(2, scheme);
    EXPECT_EQ(f.size(), 0);
    EXPECT_FALSE(f.analyzed_for(s.plain));
    EXPECT_EQ(kind_of_error([&] { f.factorize(0, s.plain); }), Kind::kNotAnalyzed);
    EXPECT_EQ(kind_of_error([&] { f.analyze(SparseMatrix(3, 4)); }), Kind::kNotSquare);
    SparseMatrix uncompressed = s.plain;
    uncompressed.uncompress();
    EXPECT_THROW(f.analyze(uncompressed), std::invalid_argument);
    f.analyze(s.plain);
    EXPECT_EQ(f.size(), s.plain.rows());
    EXPECT_FALSE(f.analyzed_for(other.plain));
    EXPECT_EQ(kind_of_error([&] { f.factorize(0, other.plain); }), Kind::kPatternMismatch);
    EXPECT_EQ(kind_of_error([&] { (void)f.solve(0, Eigen::MatrixXd::Ones(s.plain.rows(), 1)); }), Kind::kNotFactored);
    EXPECT_THROW(f.factorize(2, s.plain), std::out_of_range);
    f.factorize(0, s.plain);
    EXPECT_TRUE(f.factorized(0));
    EXPECT_FALSE(f.factorized(1));
    EXPECT_EQ(kind_of_error([&] { (void)f.solve(0, Eigen::MatrixXd::Ones(3, 1)); }), Kind::kSizeMismatch);
    // Same pattern, indefinite values.
    const SparseMatrix indefinite = -1.0 * s.plain;
    EXPECT_EQ(kind_of_error([&] { f.factorize(1, indefinite); }), Kind::kNotPositiveDefinite);
    EXPECT_FALSE(f.factorized(1));
    EXPECT_TRUE(f.factorized(0));
    // A new analysis drops the factorizations.
    f.analyze(other.plain);
    EXPECT_FALSE(f.factorized(0));
  }
  EXPECT_THROW(SystemFactorizations(0), std::invalid_argument);
}

}  // namespace
}  // namespace depict::solver
