// Tests for depict/texture/lscm.h.
#include "depict/texture/lscm.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "depict/geometry/laplacian.h"
#include "depict/texture/bending_energy.h"
#include "depict/texture/errors.h"
#include "texture/texture_fixtures.h"

namespace depict::texture {
namespace {

TEST(Lscm, ReproducesAFlatPatchUpToASimilarity) {
  const geometry::MeshData m = testing::flat_grid(8);
  const Patch p = testing::whole_patch(m);
  const TextureCoords T = free_boundary_parameterization(p.V, p.F, p.boundary);
  // Compare edge lengths: a flat patch is mapped isometrically (area-normalized).
  for (int f = 0; f < p.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = p.F(f, k), b = p.F(f, (k + 1) % 3);
      EXPECT_NEAR((T.row(a) - T.row(b)).norm(), (p.V.row(a) - p.V.row(b)).norm(), 1e-9);
    }
}

TEST(Lscm, NoFlipsAreaMatchesAndInteriorIsHarmonic) {
  const geometry::MeshData m = testing::curved_grid(20);
  const Patch p = testing::whole_patch(m);
  const TextureCoords T = free_boundary_parameterization(p.V, p.F, p.boundary);
  EXPECT_EQ(count_flipped_triangles(p.F, T), 0);
  double surface = 0.0;
  for (int f = 0; f < p.num_faces(); ++f)
    surface += 0.5 * (p.V.row(p.F(f, 1)) - p.V.row(p.F(f, 0)))
                         .cross(p.V.row(p.F(f, 2)) - p.V.row(p.F(f, 0)))
                         .norm();
  EXPECT_NEAR(0.5 * signed_double_areas(p.F, T).sum(), surface, 1e-9 * surface);
  EXPECT_LT(T.colwise().mean().norm(), 0.1);
  // Harmonic in the interior: the bending energy (boundary terms dropped) is ~0,
  // so deformation mode starts from this map without moving it.
  const SparseMatrix L = geometry::cotan_laplacian(p.V, p.F);
  const Eigen::MatrixXd LT = L * Eigen::MatrixXd(T);
  const std::vector<char> boundary = p.boundary_mask();
  for (int v = 0; v < p.num_vertices(); ++v)
    if (!boundary[v]) {
      EXPECT_LT(LT.row(v).norm(), 1e-9);
    }
}

TEST(Lscm, PinsAreHonouredAndChecked) {
  const geometry::MeshData m = testing::curved_grid(6);
  const Patch p = testing::whole_patch(m);
  const int a = p.boundary[0], b = p.boundary[5];
  const TextureCoords T = lscm(p.V, p.F, p.boundary, a, b);
  EXPECT_EQ(T.row(a), Eigen::RowVector2d(0, 0));
  EXPECT_NEAR(T(b, 0), (p.V.row(a) - p.V.row(b)).norm(), 1e-15);
  EXPECT_EQ(T(b, 1), 0.0);
  EXPECT_THROW(lscm(p.V, p.F, p.boundary, a, a), TextureError);
  int interior = 0;
  while (std::find(p.boundary.begin(), p.boundary.end(), interior) != p.boundary.end()) ++interior;
  EXPECT_THROW(lscm(p.V, p.F, p.boundary, a, interior), TextureError);
}

}  // namespace
}  // namespace depict::texture
