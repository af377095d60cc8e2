// Tests for depict/texture/bending_energy.h.
#include "depict/texture/bending_energy.h"

#include <gtest/gtest.h>

#include "depict/geometry/laplacian.h"
#include "texture/texture_fixtures.h"

namespace depict::texture {
namespace {

TEST(BendingEnergy, MatchesTheThesisSumTermByTerm) {
  const geometry::MeshData m = testing::curved_grid(8);
  const Patch p = testing::whole_patch(m);
  const SparseMatrix Q = bending_energy_matrix(p.V, p.F, p.boundary);
  const TextureCoords T = TextureCoords::Random(p.num_vertices(), 2);
  // E = sum_i 1/(8 A_i) |sum_j (cot a + cot b)(t_i - t_j)|^2 over interior i;
  // (cot a + cot b) = 2 L(i, j) for geometry::cotan_laplacian.
  const SparseMatrix L = geometry::cotan_laplacian(p.V, p.F);
  const Eigen::VectorXd A = geometry::mixed_voronoi_areas(p.V, p.F);
  const std::vector<char> boundary = p.boundary_mask();
  double E = 0.0;
  for (int i = 0; i < p.num_vertices(); ++i) {
    if (boundary[i]) continue;
    Eigen::RowVector2d sum = Eigen::RowVector2d::Zero();
    for (int j = 0; j < p.num_vertices(); ++j)
      if (j != i) sum += 2.0 * L.coeff(i, j) * (T.row(i) - T.row(j));
    E += sum.squaredNorm() / (8.0 * A(i));
  }
  EXPECT_NEAR(quadratic_energy(Q, T), E, 1e-10 * E);
}

TEST(BendingEnergy, SymmetricPsdAndZeroOnHarmonicMaps) {
  const geometry::MeshData m = testing::flat_grid(6);
  const Patch p = testing::whole_patch(m);
  const SparseMatrix Q = bending_energy_matrix(p.V, p.F, p.boundary);
  EXPECT_LT((Q - SparseMatrix(Q.transpose())).norm(), 1e-12 * Q.norm());
  // Any affine map of a flat patch is harmonic: zero energy.
  TextureCoords T(p.num_vertices(), 2);
  T.col(0) = 2.0 * p.V.col(0) + 0.5 * p.V.col(1);
  T.col(1) = -p.V.col(0) + 3.0 * p.V.col(1);
  const TextureCoords R = TextureCoords::Random(p.num_vertices(), 2);
  const double random = quadratic_energy(Q, R);
  EXPECT_GT(random, 0.0);
  EXPECT_LT(quadratic_energy(Q, T), 1e-14 * random);
  // With the boundary terms kept, the same map bends.
  const SparseMatrix Qall = bending_energy_matrix(p.V, p.F, {});
  EXPECT_GT(quadratic_energy(Qall, T), 1e-3 * random);
}

TEST(BendingEnergy, PatternDependsOnFacesOnly) {
  const geometry::MeshData m = testing::curved_grid(5);
  const Patch p = testing::whole_patch(m);
  const SparseMatrix Q1 = bending_energy_matrix(p.V, p.F, p.boundary);
  const SparseMatrix Q2 = bending_energy_matrix(lift_to_plane(TextureCoords(p.V.leftCols<2>())), p.F, p.boundary);
  ASSERT_EQ(Q1.nonZeros(), Q2.nonZeros());
  for (Eigen::Index k = 0; k < Q1.nonZeros(); ++k) EXPECT_EQ(Q1.innerIndexPtr()[k], Q2.innerIndexPtr()[k]);
}

TEST(HarmonicEnergy, IsTheDirichletEnergy) {
  const geometry::MeshData m = testing::flat_grid(4);
  const Patch p = testing::whole_patch(m);
  const SparseMatrix Q = harmonic_energy_matrix(p.V, p.F);
  TextureCoords T(p.num_vertices(), 2);
  T.col(0) = p.V.col(0);
  T.col(1) = p.V.col(1);
  // |grad u|^2 = |grad v|^2 = 1 over area 4: E = 1/2 (4 + 4).
  EXPECT_NEAR(quadratic_energy(Q, T), 4.0, 1e-12);
}

TEST(FlippedTriangles, CountsNonPositiveSignedAreas) {
  const Faces F = (Faces(2, 3) << 0, 1, 2, 0, 2, 3).finished();
  TextureCoords T(4, 2);
  T << 0, 0, 1, 0, 1, 1, 0, 1;
  EXPECT_EQ(count_flipped_triangles(F, T), 0);
  T.row(2) << -1, -1;  // folds both
  EXPECT_EQ(count_flipped_triangles(F, T), 2);
  EXPECT_THROW(bending_energy_matrix(lift_to_plane(T), F, {7}), std::invalid_argument);
}

}  // namespace
}  // namespace depict::texture
