// Tests for depict/shading/stroke.h.
#include "depict/shading/stroke.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

TEST(Stroke, TargetIntensityReplaceBlendsByOpacity) {
  EXPECT_DOUBLE_EQ(target_intensity(BlendMode::kReplace, 0.8, 0.2, 1.0), 0.2);
  EXPECT_DOUBLE_EQ(target_intensity(BlendMode::kReplace, 0.8, 0.2, 0.0), 0.8);
  EXPECT_NEAR(target_intensity(BlendMode::kReplace, 0.8, 0.2, 0.25), 0.25 * 0.2 + 0.75 * 0.8, 1e-15);
}

TEST(Stroke, TargetIntensityMultiplyScalesAndClampsAtOne) {
  EXPECT_NEAR(target_intensity(BlendMode::kMultiply, 0.8, 0.5, 1.0), 0.4, 1e-15);
  EXPECT_NEAR(target_intensity(BlendMode::kMultiply, 0.8, 1.5, 1.0), 1.0, 1e-15);
  EXPECT_NEAR(target_intensity(BlendMode::kMultiply, 0.8, 1.5, 0.5), 0.5 * 1.0 + 0.5 * 0.8, 1e-15);
  // Painting over the same place again keeps darkening towards zero.
  double I = 0.9;
  for (int i = 0; i < 20; ++i) I = target_intensity(BlendMode::kMultiply, I, 0.7, 1.0);
  EXPECT_LT(I, 1e-2);
}

TEST(Stroke, QuadraticBumpMeetsItsConditions) {
  EXPECT_DOUBLE_EQ(quadratic_bump(0.0), 1.0);
  EXPECT_DOUBLE_EQ(quadratic_bump(1.0), 0.0);
  EXPECT_DOUBLE_EQ(quadratic_bump(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(quadratic_bump(1.5), 0.0);
  const double h = 1e-6;
  for (double t : {-1.0, 1.0}) EXPECT_NEAR((quadratic_bump(t + h) - quadratic_bump(t - h)) / (2 * h), 0.0, 1e-5);
  // C1 at the knots +-1/2.
  EXPECT_NEAR(quadratic_bump(0.5 - 1e-9), quadratic_bump(0.5 + 1e-9), 1e-8);
  const double left = (quadratic_bump(0.5) - quadratic_bump(0.5 - h)) / h;
  const double right = (quadratic_bump(0.5 + h) - quadratic_bump(0.5)) / h;
  EXPECT_NEAR(left, right, 1e-4);
}

TEST(Stroke, WeightProfileDipsAtTheStrokeBoundary) {
  const WeightProfile h = WeightProfile::from_softness(20.0, 0.5, 4.0);
  EXPECT_DOUBLE_EQ(h.d, 4.0);
  // (1 - c) / (d / (w / 2)) = f
  EXPECT_NEAR((1.0 - h.c) / (h.d / 10.0), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(h(0.0), 1.0);
  EXPECT_DOUBLE_EQ(h(5.9), 1.0);
  EXPECT_NEAR(h(10.0), 1.0 - h.c, 1e-15);
  EXPECT_NEAR(h(-10.0), 1.0 - h.c, 1e-15);
  EXPECT_DOUBLE_EQ(h(14.0), 1.0);
  EXPECT_DOUBLE_EQ(h(100.0), 1.0);
  // Hard strokes dip almost to zero, but never reach it.
  const WeightProfile hard = WeightProfile::from_softness(20.0, 0.0, 4.0);
  EXPECT_GT(hard(10.0), 0.0);
  EXPECT_LT(hard(10.0), 1e-3);
  // d is capped at w / 2, so maximal softness with the widest dip is flat.
  const WeightProfile soft = WeightProfile::from_softness(20.0, 1.0, 50.0);
  EXPECT_DOUBLE_EQ(soft.d, 10.0);
  EXPECT_DOUBLE_EQ(soft(10.0), 1.0);
}

TEST(Stroke, SmoothBaseCurveKeepsEndsAndStepAndRemovesJitter) {
  Curve2 raw(201, 2);
  for (int i = 0; i <= 200; ++i) raw.row(i) << i, (i % 2 == 0 ? 1.0 : -1.0);  // 2-pixel zigzag
  const Curve2 c = smooth_base_curve(raw, 8.0, 1.0);
  EXPECT_EQ(c.row(0), raw.row(0));
  EXPECT_LT((c.row(c.rows() - 1) - raw.row(200)).norm(), 1e-12);
  double worst = 0.0;
  for (Eigen::Index i = 1; i < c.rows(); ++i) {
    EXPECT_LE((c.row(i) - c.row(i - 1)).norm(), 1.0 + 1e-9);
    worst = std::max(worst, std::abs(c(i, 1)));
  }
  EXPECT_LE(worst, 1.0 + 1e-9);
  EXPECT_NEAR(curve_length(c), 200.0, 2.0);
}

TEST(Stroke, SmoothBaseCurveOfATapIsOnePoint) {
  const Curve2 tap = fixtures::line({10, 10}, {11, 10}, 5);
  EXPECT_EQ(smooth_base_curve(tap, 6.0).rows(), 1);
  EXPECT_THROW(smooth_base_curve(Curve2(0, 2)), std::invalid_argument);
  EXPECT_THROW(smooth_base_curve(tap, 0.0), std::invalid_argument);
}

TEST(Stroke, AttributesValidateNamesTheBadOne) {
  StrokeAttributes a;
  a.width = -1.0;
  try {
    a.validate();
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("width"), std::string::npos);
  }
  a = StrokeAttributes{};
  a.mode = BlendMode::kReplace;
  a.value = 1.2;
  EXPECT_THROW(a.validate(), std::invalid_argument);
  a.mode = BlendMode::kMultiply;
  EXPECT_NO_THROW(a.validate());
  a.softness = 2.0;
  EXPECT_THROW(a.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace depict::shading
