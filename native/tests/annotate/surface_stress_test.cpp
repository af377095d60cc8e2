// Harder spines for the smoothed-distance-field offsets (§3.5.1): parallel
// arms closer than two scales, and tight bends lifted out of the image plane.
#include <gtest/gtest.h>

#include "annotate_test_helpers.h"
#include "depict/annotate/surface.h"

namespace depict::annotate {
namespace {

using testing::segment;

const View kView{1000, 1000, 0.002};

// A hairpin in pixels: down, a half turn of radius r_px, back up.
Points2 hairpin(double r_px, double arm_px) {
  const Points2 a = segment({500 - r_px, 500 - arm_px}, {500 - r_px, 500}, 40);
  Points2 turn(40, 2);
  for (int k = 0; k < 40; ++k) {
    const double ang = M_PI - M_PI * k / 39.0;
    turn.row(k) << 500 + r_px * std::cos(ang), 500 + r_px * std::sin(ang);
  }
  const Points2 b = segment({500 + r_px, 500}, {500 + r_px, 500 - arm_px}, 40);
  Points2 P(a.rows() + turn.rows() + b.rows(), 2);
  P << a, turn, b;
  return P;
}

void expect_clean(const GeneralizedCylinder& gc) {
  const PrimitiveMesh mesh = cylinder_surface(gc);
  EXPECT_TRUE(testing::closed_manifold(mesh.V, mesh.F));
  EXPECT_GT(testing::signed_volume(mesh.V, mesh.F), 0.0);
  EXPECT_EQ(testing::self_intersections(mesh.V, mesh.F), 0);
}

TEST(AnnotateSurfaceStress, HairpinWithOverlappingArms) {
  // Arms 0.16 apart, scale 0.1: the tubes would overlap between the arms.
  CylinderOptions co;
  co.spine_samples = 80;
  expect_clean(solve_cylinder(cylinder_from_stroke(hairpin(40, 200), kView, co)));
}

TEST(AnnotateSurfaceStress, TightBendLiftedOutOfThePlane) {
  CylinderOptions co;
  co.spine_samples = 80;
  CylinderSpec spec = cylinder_from_stroke(hairpin(30, 150), kView, co);
  spec.tilt_handles = {{0.0, 0.8}, {0.5, 0.0}, {1.0, -0.6}};
  expect_clean(solve_cylinder(spec));
}

TEST(AnnotateSurfaceStress, FlatSectionOnATightBend) {
  CylinderOptions co;
  co.spine_samples = 80;
  CylinderSpec spec = cylinder_from_stroke(hairpin(35, 150), kView, co);
  spec.sections = {{0.5, palette_cross_section(CrossSectionShape::kEllipse)}};
  spec.director_handles = {{0.0, 0.0}, {1.0, M_PI / 2}};
  spec.scale_handles = {{0.0, 0.06}, {0.5, 0.12}, {1.0, 0.05}};
  expect_clean(solve_cylinder(spec));
}

}  // namespace
}  // namespace depict::annotate
