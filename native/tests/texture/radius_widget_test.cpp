// Tests for depict/texture/radius_widget.h.
#include "depict/texture/radius_widget.h"

#include <gtest/gtest.h>

#include <limits>

#include "depict/geometry/primitives.h"
#include "depict/texture/errors.h"

namespace depict::texture {
namespace {

TEST(FacesUnderCircle, ExactlyTheFacesWithCornersOnBothSides) {
  const geometry::MeshData m = geometry::grid_mesh(10, 10, 10.0, 10.0);
  const ScreenPoints screen = m.V.leftCols<2>();
  const Eigen::Vector2d c(5.0, 5.0);
  const double r = 2.5;
  const std::vector<int> faces = faces_under_circle(screen, m.F, c, r);
  ASSERT_FALSE(faces.empty());
  EXPECT_TRUE(std::is_sorted(faces.begin(), faces.end()));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    int in = 0;
    for (int k = 0; k < 3; ++k) in += (screen.row(m.F(f, k)).transpose() - c).norm() < r;
    const bool listed = std::binary_search(faces.begin(), faces.end(), static_cast<int>(f));
    EXPECT_EQ(listed, in == 1 || in == 2) << "face " << f;
  }
}

TEST(FacesUnderCircle, HiddenVerticesCountAsOutside) {
  const geometry::MeshData m = geometry::grid_mesh(2, 2, 2.0, 2.0);
  ScreenPoints screen = m.V.leftCols<2>();
  for (Eigen::Index v = 0; v < screen.rows(); ++v)
    if (v != 4) screen.row(v).setConstant(std::numeric_limits<double>::quiet_NaN());
  // Only the centre vertex is visible and inside: every face around it is crossed.
  EXPECT_EQ(faces_under_circle(screen, m.F, Eigen::Vector2d(1, 1), 0.5).size(), 6u);
  EXPECT_TRUE(faces_under_circle(screen, m.F, Eigen::Vector2d(1.3, 1.3), 0.1).empty());
  EXPECT_THROW(faces_under_circle(screen, m.F, Eigen::Vector2d(1, 1), 0.0), TextureError);
}

}  // namespace
}  // namespace depict::texture
