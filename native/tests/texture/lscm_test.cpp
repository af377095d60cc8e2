// Tests for depict/texture/lscm.h.
#include "depict/texture/lscm.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "depict/geometry/laplacian.h"
#include "depict/geometry/triangle_mesh.h"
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

// The audit's case: a "boundary" that is not the boundary loop came back
// as NaN coordinates. Every such list is a TextureError; the true loop,
// from any start, still parameterizes.
TEST(FreeBoundaryParameterization, RejectsABoundaryThatIsNotTheBoundaryLoop) {
  const geometry::MeshData m = testing::curved_grid(6);
  const Patch p = testing::whole_patch(m);
  std::vector<int> rotated = p.boundary;
  std::rotate(rotated.begin(), rotated.begin() + 7, rotated.end());
  EXPECT_TRUE(free_boundary_parameterization(p.V, p.F, rotated).allFinite());
  int interior = 0;
  while (std::find(p.boundary.begin(), p.boundary.end(), interior) != p.boundary.end()) ++interior;
  std::vector<int> with_interior = p.boundary;
  with_interior[3] = interior;
  std::vector<int> reversed(p.boundary.rbegin(), p.boundary.rend());
  std::vector<int> short_of_one(p.boundary.begin(), p.boundary.end() - 1);
  std::vector<int> first_three(p.boundary.begin(), p.boundary.begin() + 3);
  std::vector<int> out_of_range = p.boundary;
  out_of_range[2] = p.num_vertices();
  std::vector<int> repeated = p.boundary;
  repeated[4] = repeated[5];
  std::vector<int> everything(static_cast<std::size_t>(p.num_vertices()));
  std::iota(everything.begin(), everything.end(), 0);
  for (const auto& boundary : {with_interior, reversed, short_of_one, first_three, out_of_range, repeated, everything}) {
    try {
      const TextureCoords T = free_boundary_parameterization(p.V, p.F, boundary);
      ADD_FAILURE() << "accepted a boundary of " << boundary.size() << " vertices; finite: " << T.allFinite();
    } catch (const TextureError& e) {
      EXPECT_EQ(e.kind(), TextureError::Kind::kInvalidArgument) << e.what();
    }
  }
}

TEST(FreeBoundaryParameterization, RejectsMeshesThatAreNotValidDisks) {
  const geometry::MeshData m = testing::curved_grid(4);
  const Patch p = testing::whole_patch(m);
  Vertices nan = p.V;
  nan(3, 0) = std::nan("");
  EXPECT_THROW(free_boundary_parameterization(nan, p.F, p.boundary), geometry::MeshError);
  Vertices loose(p.V.rows() + 1, 3);
  loose << p.V, Eigen::RowVector3d(5, 5, 5);
  try {
    free_boundary_parameterization(loose, p.F, p.boundary);
    ADD_FAILURE() << "accepted a loose vertex";
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), TextureError::Kind::kNotADisk) << e.what();
  }
}

}  // namespace
}  // namespace depict::texture
