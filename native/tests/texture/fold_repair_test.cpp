#include "depict/texture/fold_repair.h"

#include <gtest/gtest.h>

#include "depict/texture/bending_energy.h"
#include "depict/texture/errors.h"
#include "texture_fixtures.h"

namespace depict::texture {
namespace {

using testing::curved_grid;
using testing::whole_patch;

// Harmonic energy over [u; v] for a patch, boundary vertices fixed.
SparseMatrix stacked_harmonic(const Patch& p) {
  const SparseMatrix L = harmonic_energy_matrix(p.V, p.F);
  const int n = p.num_vertices();
  const std::vector<char> fixed = p.boundary_mask();
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index j = 0; j < L.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(L, j); it; ++it)
      if (!fixed[it.row()] && !fixed[j])
        for (int c = 0; c < 2; ++c)
          t.emplace_back(static_cast<int>(it.row()) + c * n, static_cast<int>(j) + c * n, it.value());
  SparseMatrix Q(2 * n, 2 * n);
  Q.setFromTriplets(t.begin(), t.end());
  return Q;
}

TEST(TutteEmbedding, IsFoldFreeOnACurvedDisk) {
  const Patch p = whole_patch(curved_grid(16));
  const TextureCoords T = tutte_embedding(p.V, p.F, p.boundary);
  EXPECT_EQ(count_flipped_triangles(p.F, T), 0);
  for (int b : p.boundary) EXPECT_NEAR(T.row(b).norm(), 1.0, 1e-12);
}

TEST(RepairFolds, ReturnsAFoldFreeMapThatMeetsTheConstraint) {
  const Patch p = whole_patch(curved_grid(16));
  const int n = p.num_vertices();
  const TextureCoords start = p.V.leftCols<2>();
  ASSERT_EQ(count_flipped_triangles(p.F, start), 0);
  // A folded target: one interior vertex pushed across its neighbours.
  TextureCoords target = start;
  int v = 0;
  for (int u = 0; u < n; ++u)
    if (start.row(u).norm() < start.row(v).norm()) v = u;  // the centre vertex
  ASSERT_FALSE(p.boundary_mask()[v]);
  target.row(v) += Eigen::RowVector2d(0.3, 0.0);
  ASSERT_GT(count_flipped_triangles(p.F, target), 0);
  FoldRepairProblem problem;
  problem.F = p.F;
  problem.target = target;
  problem.reference_area = signed_double_areas(p.F, start);
  problem.fixed = p.boundary_mask();
  ConstraintRow row;
  row.index = {v};
  row.weight = {1.0};
  problem.rows = {row};
  problem.values = Eigen::MatrixXd(target.row(v));
  FoldRepairOptions o;
  o.max_iterations = 100;
  const FoldRepairResult r = repair_folds(problem, stacked_harmonic(p), start, o);
  EXPECT_EQ(count_flipped_triangles(p.F, r.uv), 0);
  EXPECT_GT(r.region_vertices, 0);
  EXPECT_LT(r.region_vertices, n);
  if (r.reached == 1.0) {
    EXPECT_LE((r.uv.row(v) - target.row(v)).norm(), 1e-12);
  } else {
    // Clamped: the vertex stopped on the way, fold-free.
    EXPECT_GT(r.reached, 0.0);
  }
  // Vertices far from the fold stay at the target.
  int untouched = 0;
  for (int u = 0; u < n; ++u) untouched += (r.uv.row(u) - target.row(u)).norm() == 0.0 ? 1 : 0;
  EXPECT_GT(untouched, n / 2);
}

TEST(RepairFolds, RefusesAFoldedStart) {
  const Patch p = whole_patch(curved_grid(8));
  TextureCoords start = p.V.leftCols<2>();
  start.col(0) *= -1.0;  // mirrored: every triangle flipped
  FoldRepairProblem problem;
  problem.F = p.F;
  problem.target = start;
  problem.reference_area = Eigen::VectorXd::Ones(p.num_faces());
  problem.fixed = p.boundary_mask();
  problem.values.resize(0, 2);
  try {
    repair_folds(problem, stacked_harmonic(p), start);
    FAIL() << "no error";
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), TextureError::Kind::kFoldedTexture);
  }
}

}  // namespace
}  // namespace depict::texture
