// Tests for depict/texture/placement.h.
#include "depict/texture/placement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "depict/texture/bending_energy.h"
#include "depict/texture/errors.h"
#include "texture/texture_fixtures.h"

namespace depict::texture {
namespace {

using Kind = TextureError::Kind;

TEST(TwoPointSimilarity, MapsBothPointsAndIsASimilarity) {
  const Eigen::Vector2d p1(0.2, -1.0), p2(1.5, 0.3), q1(3.0, 1.0), q2(2.0, 4.0);
  const Similarity2d s = two_point_similarity(p1, p2, q1, q2);
  EXPECT_LT((s.apply(p1) - q1).norm(), 1e-14);
  EXPECT_LT((s.apply(p2) - q2).norm(), 1e-14);
  EXPECT_NEAR(s.scale(), (q2 - q1).norm() / (p2 - p1).norm(), 1e-14);
  const Similarity2d inv = s.inverse();
  EXPECT_LT((inv.apply(q2) - p2).norm(), 1e-13);
  EXPECT_THROW(two_point_similarity(p1, p1, q1, q2), TextureError);
  EXPECT_THROW(two_point_similarity(p1, p2, q1, q1), TextureError);
}

TEST(PlaceTwoPoints, PutsBothTexturePointsOnTheirSurfacePoints) {
  const geometry::MeshData m = testing::curved_grid(16);
  const Patch p = testing::whole_patch(m);
  const TextureCoords param = free_boundary_parameterization(p.V, p.F, p.boundary);
  const SurfacePoint s1 = testing::point_above(m, -0.3, 0.1), s2 = testing::point_above(m, 0.35, 0.2);
  const Eigen::Vector2d uv1(0.3, 0.6), uv2(0.7, 0.55);
  const double aspect = 1.6;
  const TextureCoords uv = place_two_points(p, param, s1, uv1, s2, uv2, aspect);
  EXPECT_LT((interpolate_at(p, uv, s1) - uv1).norm(), 1e-12);
  EXPECT_LT((interpolate_at(p, uv, s2) - uv2).norm(), 1e-12);
  // In image space (u scaled by aspect) it is a similarity of param: same
  // ratio of edge lengths everywhere.
  TextureCoords image = uv;
  image.col(0) *= aspect;
  const double ratio = (image.row(0) - image.row(1)).norm() / (param.row(0) - param.row(1)).norm();
  for (int f = 0; f < p.num_faces(); f += 7) {
    const int a = p.F(f, 0), b = p.F(f, 2);
    EXPECT_NEAR((image.row(a) - image.row(b)).norm() / (param.row(a) - param.row(b)).norm(), ratio, 1e-9);
  }
  EXPECT_EQ(count_flipped_triangles(p.F, uv), 0);
  EXPECT_THROW(place_two_points(p, param, s1, uv1, s1, uv2, aspect), TextureError);
}

TEST(PlaceTexture, CentredUprightRightSizeAndInside) {
  const geometry::MeshData m = testing::curved_grid(30);
  const geometry::TriangleMesh mesh(m.V, m.F);
  TexturePlacementRequest r;
  r.center = testing::point_above(m, 0.0, 0.0);
  r.up = Eigen::Vector3d::UnitY();
  r.height = 0.6;
  r.aspect = 1.5;
  const TexturePlacement t = place_texture(mesh, r);
  EXPECT_TRUE(t.texture_inside);
  EXPECT_TRUE(texture_inside_patch(t.patch, t.uv));
  EXPECT_LT(t.patch.num_faces(), m.F.rows());  // not the whole mesh
  EXPECT_LT((interpolate_at(t.patch, t.uv, r.center) - Eigen::Vector2d(0.5, 0.5)).norm(), 1e-12);
  // Walking up (+y) by 0.06 on the surface raises v by about 0.06 / height.
  const Eigen::Vector2d step =
      interpolate_at(t.patch, t.uv, testing::point_above(m, 0.0, 0.06)) - Eigen::Vector2d(0.5, 0.5);
  EXPECT_NEAR(step.y(), 0.06 / r.height, 0.15 * 0.06 / r.height);
  EXPECT_NEAR(step.x(), 0.0, 0.02);
  EXPECT_EQ(count_flipped_triangles(t.patch.F, t.uv), 0);
}

TEST(PlaceTexture, GrowsUntilTheTextureFitsOrTheComponentEnds) {
  const geometry::MeshData m = testing::flat_grid(12);
  const geometry::TriangleMesh mesh(m.V, m.F);
  TexturePlacementRequest r;
  r.center = testing::point_above(m, 0.1, 0.0);
  r.height = 10.0;  // far larger than the 2 x 2 mesh
  const TexturePlacement t = place_texture(mesh, r);
  EXPECT_FALSE(t.texture_inside);
  EXPECT_EQ(t.patch.num_faces(), m.F.rows());
}

TEST(PlaceTexture, ReportsANonDiskRegion) {
  const geometry::MeshData s = geometry::icosphere(2);
  const geometry::TriangleMesh mesh(s.V, s.F);
  TexturePlacementRequest r;
  r.center = {0, Eigen::Vector3d(1, 1, 1) / 3.0};
  r.height = 8.0;  // cannot be flattened onto the closed sphere
  try {
    place_texture(mesh, r);
    FAIL();
  } catch (const TextureError& e) {
    EXPECT_EQ(e.kind(), Kind::kNotADisk);
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
  r.height = -1.0;
  EXPECT_THROW(place_texture(mesh, r), TextureError);
}

}  // namespace
}  // namespace depict::texture
