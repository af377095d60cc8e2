// Tests for depict/shading/shading_model.h.
#include "depict/shading/shading_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "depict/geometry/primitives.h"
#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

TEST(ShadingModel, LambertianIsClampedCosine) {
  const ShadingModel s = fixtures::frontal_light();
  const Eigen::Vector3d e = Eigen::Vector3d::UnitZ();
  EXPECT_DOUBLE_EQ(s.intensity(Eigen::Vector3d::UnitZ(), e), 1.0);
  const Eigen::Vector3d n(std::sin(0.7), 0.0, std::cos(0.7));
  EXPECT_NEAR(s.intensity(n, e), std::cos(0.7), 1e-15);
  EXPECT_EQ(s.intensity(-Eigen::Vector3d::UnitZ(), e), 0.0);
}

TEST(ShadingModel, GlossyTermUsesTheHalfwayVector) {
  ShadingModel s;
  s.light = Eigen::Vector3d(1, 0, 1).normalized();
  s.glossiness = 0.4;
  s.exponent = 20.0;
  const Eigen::Vector3d e = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d h = (s.light + e).normalized();
  EXPECT_LT((s.halfway(e) - h).norm(), 1e-15);
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.2, 1.0).normalized();
  const double expect = 0.6 * n.dot(s.light) + 0.4 * std::pow(n.dot(h), 20.0);
  EXPECT_NEAR(s.intensity(n, e), expect, 1e-15);
}

TEST(ShadingModel, BrightestNormalBeatsItsNeighbours) {
  ShadingModel s;
  s.light = Eigen::Vector3d(0.6, 0.0, 0.8);
  s.glossiness = 0.7;
  s.exponent = 30.0;
  const Eigen::Vector3d e = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d best = s.brightest_normal(e);
  EXPECT_NEAR(best.norm(), 1.0, 1e-12);
  const double top = s.max_intensity(e);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
    const Eigen::Vector3d n = Eigen::AngleAxisd(0.02, axis) * best;
    EXPECT_LE(s.intensity(n, e), top + 1e-12);
  }
  // Light equal to the view: the highlight normal faces the viewer.
  EXPECT_LT((fixtures::frontal_light().brightest_normal(e) - e).norm(), 1e-12);
}

TEST(ShadingModel, ValidateRejectsOutOfRangeMaterial) {
  ShadingModel s;
  s.glossiness = 1.5;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = ShadingModel{};
  s.exponent = 0.5;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = ShadingModel{};
  s.light = Eigen::Vector3d(0, 0, 2);
  EXPECT_THROW(s.validate(), std::invalid_argument);
}

TEST(ShadingModel, VertexIntensitiesOfAFlatPatchFacingTheLight) {
  const auto mesh = geometry::grid_mesh(4, 4);
  const Eigen::VectorXd I = vertex_intensities(mesh.V, mesh.F, fixtures::top_camera(100.0), fixtures::frontal_light());
  ASSERT_EQ(I.size(), mesh.V.rows());
  for (Eigen::Index i = 0; i < I.size(); ++i) EXPECT_NEAR(I[i], 1.0, 1e-12);
}

}  // namespace
}  // namespace depict::shading
