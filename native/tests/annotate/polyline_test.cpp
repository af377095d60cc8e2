#include "depict/annotate/polyline.h"

#include <gtest/gtest.h>

#include "annotate_test_helpers.h"
#include "depict/annotate/curve_editing.h"
#include "depict/annotate/view.h"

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

TEST(AnnotateCurveEditing, NoHandleMotionKeepsTheCurve) {
  const Points2 P = testing::arc({0, 0}, 1.0, 0.0, M_PI, 21);
  const CurveEditData data = curve_edit_precompute(P, {0}, {20});
  Points2 h(1, 2);
  h.row(0) = P.row(20);
  EXPECT_LT((curve_edit_solve(data, h) - P).norm(), 1e-9);
}

TEST(AnnotateCurveEditing, SimilarityOfTheConstraintsIsReproduced) {
  // Moving both ends by a rotation + scale about the first end rotates and
  // scales the whole curve exactly: the energy is similarity invariant.
  const Points2 P = testing::arc({0, 0}, 1.0, 0.0, M_PI / 2, 15);
  const double a = 0.4, k = 1.3;
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  R *= k;
  const Eigen::RowVector2d o = P.row(0);
  const CurveEditData data = curve_edit_precompute(P, {0}, {14});
  Points2 h(1, 2);
  h.row(0) = (R * (P.row(14) - o).transpose()).transpose() + o;
  const Points2 X = curve_edit_solve(data, h);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::RowVector2d expected = (R * (P.row(i) - o).transpose()).transpose() + o;
    EXPECT_LT((X.row(i) - expected).norm(), 1e-9) << i;
  }
}

TEST(AnnotateCurveEditing, LocalDragBendsSmoothly) {
  const Points2 P = segment({0, 0}, {10, 0}, 21);
  const CurveEditData data = curve_edit_precompute(P, {0, 20}, {10});
  Points2 h(1, 2);
  h << 5, 2;
  const Points2 X = curve_edit_solve(data, h);
  EXPECT_TRUE(X.row(10).isApprox(h.row(0)));
  EXPECT_TRUE(X.row(0).isApprox(P.row(0)));
  for (int i = 1; i < 10; ++i) EXPECT_GT(X(i, 1), X(i - 1, 1) - 1e-12);
}

TEST(AnnotateCurveEditing, RejectsBadConstraints) {
  const Points2 P = segment({0, 0}, {1, 0}, 5);
  EXPECT_THROW(curve_edit_precompute(P, {0}, {}), AnnotateError);
  EXPECT_THROW(curve_edit_precompute(P, {0, 0}, {4}), AnnotateError);
  EXPECT_THROW(curve_edit_precompute(P, {0}, {9}), AnnotateError);
  const CurveEditData data = curve_edit_precompute(P, {0}, {4});
  EXPECT_THROW(curve_edit_solve(data, Points2(2, 2)), AnnotateError);
}

}  // namespace
}  // namespace depict::annotate
