#include "depict/annotate/polyline.h"

#include <gtest/gtest.h>

#include "annotate_test_helpers.h"

namespace depict::annotate {
namespace {

using testing::segment;

TEST(AnnotatePolyline, LengthAndParameters) {
  Points2 P(3, 2);
  P << 0, 0, 3, 0, 3, 4;
  EXPECT_DOUBLE_EQ(polyline_length(P), 7.0);
  const Eigen::VectorXd t = arc_length_parameters(P);
  EXPECT_DOUBLE_EQ(t(0), 0.0);
  EXPECT_DOUBLE_EQ(t(1), 3.0 / 7.0);
  EXPECT_DOUBLE_EQ(t(2), 1.0);
  EXPECT_TRUE(polyline_point(P, 5.0 / 7.0).isApprox(Eigen::Vector2d(3, 2)));
  EXPECT_TRUE(polyline_tangent(P, 0.9).isApprox(Eigen::Vector2d(0, 1)));
}

TEST(AnnotatePolyline, ResampleIsUniformAndKeepsEnds) {
  Points2 P(3, 2);
  P << 0, 0, 1, 0, 1, 5;
  const Points2 R = resample_polyline(P, 13);
  ASSERT_EQ(R.rows(), 13);
  EXPECT_TRUE(R.row(0).isApprox(P.row(0)));
  EXPECT_TRUE(R.row(12).isApprox(P.row(2)));
  for (Eigen::Index i = 1; i < R.rows(); ++i) EXPECT_NEAR((R.row(i) - R.row(i - 1)).norm(), 0.5, 1e-12);
}

TEST(AnnotatePolyline, SmoothingKeepsEndsAndStraightLines) {
  const Points2 P = segment({0, 0}, {1, 1}, 9);
  const Points2 S = smooth_polyline(P, 5);
  EXPECT_TRUE(S.isApprox(P));
  Points2 Z(5, 2);
  Z << 0, 0, 1, 1, 2, -1, 3, 1, 4, 0;
  const Points2 SZ = smooth_polyline(Z, 3);
  EXPECT_TRUE(SZ.row(0).isApprox(Z.row(0)));
  EXPECT_TRUE(SZ.row(4).isApprox(Z.row(4)));
  EXPECT_LT(SZ.col(1).cwiseAbs().maxCoeff(), 0.5);
}

TEST(AnnotatePolyline, RemoveClosePoints) {
  Points2 P(5, 2);
  P << 0, 0, 0, 0, 0.1, 0, 1, 0, 1.05, 0;
  const Points2 R = remove_close_points(P, 0.2);
  ASSERT_EQ(R.rows(), 2);
  EXPECT_TRUE(R.row(1).isApprox(Eigen::RowVector2d(1.05, 0)));
}

TEST(AnnotatePolyline, ClosestPoint) {
  Points2 P(3, 2);
  P << 0, 0, 2, 0, 2, 2;
  const PolylinePoint c = closest_point_on_polyline(P, {1.0, -1.0});
  EXPECT_NEAR(c.distance, 1.0, 1e-12);
  EXPECT_NEAR(c.t, 0.25, 1e-12);
  EXPECT_EQ(c.segment, 0);
  EXPECT_NEAR(distance_to_polyline(P, {3.0, 1.0}), 1.0, 1e-12);
}

TEST(AnnotatePolyline, SelfIntersection) {
  Points2 loop(5, 2);
  loop << 0, 0, 2, 0, 2, 2, 1, 2, 1, -1;
  EXPECT_TRUE(polyline_self_intersects(loop));
  Points2 fold(3, 2);
  fold << 0, 0, 2, 0, 1, 0;
  EXPECT_TRUE(polyline_self_intersects(fold));
  Points2 zig(4, 2);
  zig << 0, 0, 1, 1, 2, 0, 3, 1;
  EXPECT_FALSE(polyline_self_intersects(zig));
}

TEST(AnnotatePolyline, TooShortAndNonFinite) {
  Points2 one(1, 2);
  one << 1, 1;
  try {
    resample_polyline(one, 4);
    FAIL();
  } catch (const AnnotateError& e) {
    EXPECT_EQ(e.kind(), AnnotateError::Kind::kStrokeTooShort);
  }
  Points2 bad(2, 2);
  bad << 0, 0, std::nan(""), 1;
  EXPECT_THROW(polyline_self_intersects(bad), AnnotateError);
}

}  // namespace
}  // namespace depict::annotate
