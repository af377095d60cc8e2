// Tests for depict/shading/camera.h.
#include "depict/shading/camera.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include <Eigen/Geometry>

#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

TEST(Camera, OrthographicProjectionIsScaledCameraXY) {
  const Camera c = fixtures::top_camera(100.0);
  EXPECT_NO_THROW(c.validate());
  const Eigen::Vector2d q = c.project(Eigen::Vector3d(0.25, 0.5, -3.0));
  EXPECT_NEAR(q.x(), 25.0, 1e-12);
  EXPECT_NEAR(q.y(), 50.0, 1e-12);
  EXPECT_NEAR(c.depth(Eigen::Vector3d(0, 0, -3.0)), 13.0, 1e-12);
  EXPECT_EQ(c.view_direction(Eigen::Vector3d(5, 5, 5)), -Eigen::Vector3d::UnitZ());
}

TEST(Camera, UnprojectInvertsProjectForBothProjections) {
  for (const Camera& c : {fixtures::top_camera(80.0), fixtures::top_perspective_camera(4.0, 500.0, 0.3, 0.2)}) {
    const Eigen::Vector2d q(37.0, -12.5);
    const Eigen::Vector3d p = c.unproject(q, 2.5);
    EXPECT_NEAR(c.depth(p), 2.5, 1e-12);
    EXPECT_LT((c.project(p) - q).norm(), 1e-9);
  }
}

TEST(Camera, RaysContainEveryPointOfTheirPixel) {
  const Camera c = fixtures::top_perspective_camera(4.0, 500.0, 0.5, 0.5);
  const Eigen::Vector2d q(120.0, 80.0);
  const Ray r = c.ray(q);
  EXPECT_NEAR(r.direction.norm(), 1.0, 1e-12);
  for (double t : {0.5, 3.0, 7.0}) {
    const Eigen::Vector3d p = r.origin + t * r.direction;
    EXPECT_LT((c.project(p) - q).norm(), 1e-9);
    EXPECT_LT((c.view_direction(p) - r.direction).norm(), 1e-12);
  }
}

TEST(Camera, ImageDirectionMovesTheImageWithoutChangingDepth) {
  const Camera c = fixtures::top_perspective_camera(4.0, 500.0, 0.0, 0.0);
  const Eigen::Vector3d p(0.2, -0.1, 0.0);
  const Eigen::Vector2d d(0.6, 0.8);
  const Eigen::Vector3d moved = p + 1e-4 * c.image_direction(d);
  EXPECT_NEAR(c.depth(moved), c.depth(p), 1e-15);
  const Eigen::Vector2d dq = (c.project(moved) - c.project(p)).normalized();
  EXPECT_LT((dq - d).norm(), 1e-9);
}

TEST(Camera, ValidateRejectsBadFrames) {
  Camera c;
  c.right = Eigen::Vector3d(1, 1, 0);
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = Camera{};
  c.forward = Eigen::Vector3d::UnitZ();  // left-handed
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = Camera{};
  c.scale = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// Blender's RegionView3D matrices for a camera at (1, 2, 5) looking down -z.
TEST(Camera, FromBlenderViewAndWindowMatrices) {
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<3, 1>(0, 3) = -Eigen::Vector3d(1, 2, 5);
  const double w = 800, h = 600;
  // Perspective: frustum with P00 = 2n/(r-l), square pixels, shifted by P02.
  Eigen::Matrix4d persp = Eigen::Matrix4d::Zero();
  persp(0, 0) = 2.0;
  persp(1, 1) = 2.0 * w / h;
  persp(0, 2) = 0.1;
  persp(2, 2) = -1.0;
  persp(2, 3) = -0.2;
  persp(3, 2) = -1.0;
  const Camera c = camera_from_view_and_window(view, persp, w, h);
  EXPECT_EQ(c.projection, Projection::kPerspective);
  const Eigen::Vector3d p(1.3, 1.6, 2.0);
  // Reference: clip = P * view * p, ndc = clip / w, pixel = (ndc + 1) / 2 * size.
  const Eigen::Vector4d clip = persp * view * p.homogeneous();
  const Eigen::Vector2d expect((clip.x() / clip.w() + 1.0) / 2.0 * w, (clip.y() / clip.w() + 1.0) / 2.0 * h);
  EXPECT_LT((c.project(p) - expect).norm(), 1e-9);

  Eigen::Matrix4d ortho = Eigen::Matrix4d::Identity();
  ortho(0, 0) = 0.5;
  ortho(1, 1) = 0.5 * w / h;
  ortho(2, 2) = -0.01;
  ortho(0, 3) = -0.2;
  const Camera o = camera_from_view_and_window(view, ortho, w, h);
  EXPECT_EQ(o.projection, Projection::kOrthographic);
  const Eigen::Vector4d oc = ortho * view * p.homogeneous();
  const Eigen::Vector2d oexpect((oc.x() + 1.0) / 2.0 * w, (oc.y() + 1.0) / 2.0 * h);
  EXPECT_LT((o.project(p) - oexpect).norm(), 1e-9);

  Eigen::Matrix4d skew = persp;
  skew(1, 1) *= 2.0;
  EXPECT_THROW(camera_from_view_and_window(view, skew, w, h), std::invalid_argument);
}

}  // namespace
}  // namespace depict::shading
