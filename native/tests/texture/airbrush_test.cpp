// Tests for depict/texture/airbrush.h: the alpha formula of thesis §1.4 at
// sample texels, through a non-trivial texture-to-screen map.
#include "depict/texture/airbrush.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "depict/texture/errors.h"

namespace depict::texture {
namespace {

TEST(AirbrushFalloff, ThesisFormula) {
  EXPECT_DOUBLE_EQ(airbrush_falloff(0.0), 0.75);
  EXPECT_DOUBLE_EQ(airbrush_falloff(0.5), 1.0 - 1.0 / 2.25);
  EXPECT_NEAR(airbrush_falloff(1.0 - 1e-12), 0.0, 1e-11);
  EXPECT_EQ(airbrush_falloff(1.0), 0.0);
  EXPECT_EQ(airbrush_falloff(3.0), 0.0);
}

TEST(TextureToScreen, ExactOnItsTriangle) {
  Eigen::Matrix<double, 3, 2> uv, px;
  uv << 0.1, 0.2, 0.6, 0.25, 0.3, 0.9;
  px << 100, 50, 400, 80, 150, 420;
  const TextureToScreen map = TextureToScreen::from_triangle(uv, px);
  for (int k = 0; k < 3; ++k) EXPECT_LT((map(uv.row(k).transpose()) - px.row(k).transpose()).norm(), 1e-9);
  Eigen::Matrix<double, 3, 2> flat = uv;
  flat.row(2) = 0.5 * (uv.row(0) + uv.row(1));
  EXPECT_THROW(TextureToScreen::from_triangle(flat, px), TextureError);
}

TEST(AirbrushDab, AlphaFollowsTheFormulaAtEveryTexel) {
  const int W = 64, H = 48;
  std::vector<float> pixels(W * H * 4, 1.0f);
  for (int i = 0; i < W * H; ++i) pixels[4 * i + 3] = 0.9f;
  const std::vector<float> original = pixels;
  const RgbaImage image{pixels.data(), W, H};
  // A rotated, sheared, anisotropic map: 1 uv unit ~ 300 pixels.
  Eigen::Matrix<double, 3, 2> uv, px;
  uv << 0, 0, 1, 0, 0, 1;
  px << 20, 30, 290, 110, -40, 330;
  const TextureToScreen map = TextureToScreen::from_triangle(uv, px);
  const Eigen::Vector2d centre = map(Eigen::Vector2d(0.45, 0.55)) + Eigen::Vector2d(0.3, -0.2);
  const double radius = 40.0, flow = 0.5;
  const TexelRect rect = airbrush_dab(image, map, centre, radius, flow);
  ASSERT_FALSE(rect.empty());
  int touched = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Eigen::Vector2d screen = map(Eigen::Vector2d((x + 0.5) / W, (y + 0.5) / H));
      const double s = (screen - centre).norm() / radius;
      const double expected = s < 1.0 ? 0.9 - flow * (1.0 - 1.0 / ((2.0 - s) * (2.0 - s))) : 0.9;
      const int i = 4 * (y * W + x);
      EXPECT_NEAR(pixels[i + 3], expected, 1e-6) << "texel " << x << ", " << y;
      for (int c = 0; c < 3; ++c) EXPECT_EQ(pixels[i + c], original[i + c]);
      if (s < 1.0) {
        ++touched;
        EXPECT_TRUE(x >= rect.x0 && x < rect.x1 && y >= rect.y0 && y < rect.y1);
      }
    }
  EXPECT_GT(touched, 20);
}

TEST(AirbrushDab, ClampsAndMissesCleanly) {
  const int W = 8, H = 8;
  std::vector<float> pixels(W * H * 4, 0.1f);
  const RgbaImage image{pixels.data(), W, H};
  Eigen::Matrix<double, 3, 2> uv, px;
  uv << 0, 0, 1, 0, 0, 1;
  px << 0, 0, 80, 0, 0, 80;
  const TextureToScreen map = TextureToScreen::from_triangle(uv, px);
  airbrush_dab(image, map, Eigen::Vector2d(40, 40), 100.0, 1.0);
  EXPECT_EQ(pixels[4 * (4 * W + 4) + 3], 0.0f);  // 0.1 - 0.75 clamps at 0
  airbrush_dab(image, map, Eigen::Vector2d(40, 40), 100.0, -5.0);
  EXPECT_EQ(pixels[4 * (4 * W + 4) + 3], 1.0f);  // negative flow restores, clamped at 1
  EXPECT_TRUE(airbrush_dab(image, map, Eigen::Vector2d(1000, 1000), 10.0, 1.0).empty());
  EXPECT_THROW(airbrush_dab(image, map, Eigen::Vector2d(0, 0), -1.0, 1.0), TextureError);
  EXPECT_THROW(airbrush_dab(RgbaImage{nullptr, 0, 0}, map, Eigen::Vector2d(0, 0), 1.0, 1.0), TextureError);
}

}  // namespace
}  // namespace depict::texture
