#include "depict/annotate/curve_editing.h"

#include <gtest/gtest.h>

#include "annotate_test_helpers.h"

namespace depict::annotate {
namespace {

using testing::segment;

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
