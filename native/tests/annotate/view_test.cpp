#include "depict/annotate/view.h"

#include <gtest/gtest.h>

namespace depict::annotate {
namespace {

TEST(AnnotateView, PixelsToWorldAndBack) {
  const View view{800, 600, 0.01};
  Points2 px(2, 2);
  px << 0, 0, 400, 300;
  const Points2 w = image_to_world(view, px);
  EXPECT_TRUE(w.row(0).isApprox(Eigen::RowVector2d(-4.0, 3.0)));
  EXPECT_TRUE(w.row(1).isZero());
  EXPECT_TRUE(world_to_image(view, w).isApprox(px));
  EXPECT_DOUBLE_EQ(view_width(view), 8.0);
  EXPECT_THROW(view_width(View{0, 1, 1}), AnnotateError);
}

TEST(AnnotateTypes, ReflectionAcrossAPlane) {
  const Plane plane{{1.0, 0.0, 0.0}, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()};
  const Eigen::Vector3d p(3.0, -1.0, 2.0);
  const Eigen::Vector3d r = reflect_across(p, plane);
  EXPECT_LT((reflect_across(r, plane) - p).norm(), 1e-15);
  EXPECT_NEAR((r - plane.point).dot(plane.normal), -(p - plane.point).dot(plane.normal), 1e-15);
  EXPECT_NEAR(r.z(), 2.0, 0.0);
  Vertices X(2, 3);
  X << 1.0, 0.0, 5.0, 3.0, -1.0, 2.0;  // the first lies on the plane
  const Vertices R = reflect_across(X, plane);
  EXPECT_LT((R.row(0) - X.row(0)).norm(), 1e-15);
  EXPECT_LT((R.row(1).transpose() - r).norm(), 1e-15);
}

// kMaxMagnitude: a view, plane or point past 1e12 is refused, never an inf result.
TEST(AnnotateTypes, HugeMagnitudesAreRefused) {
  EXPECT_THROW(view_width(View{1e300, 1.0, 1e300}), AnnotateError);
  EXPECT_THROW(view_width(View{1.0, 1.0, 2.0 * kMaxMagnitude}), AnnotateError);
  EXPECT_DOUBLE_EQ(view_width(View{kMaxMagnitude, 1.0, 1.0}), kMaxMagnitude);
  const Plane plane{{0.0, 0.0, 0.0}, Eigen::Vector3d::UnitX()};
  EXPECT_THROW(reflect_across(Eigen::Vector3d(1e300, 0.0, 0.0), plane), AnnotateError);
  EXPECT_THROW(reflect_across(Eigen::Vector3d(0.0, 0.0, 0.0), Plane{{1e300, 0.0, 0.0}, plane.normal}),
               AnnotateError);
  EXPECT_TRUE(reflect_across(Eigen::Vector3d(kMaxMagnitude, 0.0, 0.0), plane).isApprox(
      Eigen::Vector3d(-kMaxMagnitude, 0.0, 0.0)));
}

}  // namespace
}  // namespace depict::annotate
