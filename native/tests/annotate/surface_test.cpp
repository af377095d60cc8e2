#include "depict/annotate/surface.h"

#include <cstdlib>

#include <gtest/gtest.h>

#include "annotate_test_helpers.h"
#include "depict/annotate/polyline.h"

namespace depict::annotate {
namespace {

using testing::arc;
using testing::closed_manifold;
using testing::segment;
using testing::self_intersections;
using testing::signed_volume;
using testing::silhouette_iou;

const View kView{1000, 1000, 0.002};

GeneralizedCylinder from_stroke(const Points2& px) { return solve_cylinder(cylinder_from_stroke(px, kView)); }

TEST(AnnotateSurface, LayoutIsClosedOrientedAndManifold) {
  const GeneralizedCylinder gc = from_stroke(segment({200, 500}, {800, 500}, 50));
  const SurfaceOptions o;
  const PrimitiveMesh mesh = cylinder_surface(gc, o);
  const Eigen::Index S = gc.spine.rows();
  EXPECT_EQ(mesh.V.rows(), S * o.segments + 2 * o.cap_rings * o.segments + 2);
  EXPECT_TRUE(closed_manifold(mesh.V, mesh.F));
  EXPECT_GT(signed_volume(mesh.V, mesh.F), 0.0);
  // Straight spine: every body ring vertex is exactly one scale from the
  // spine (the smoothed field is symmetric there, so curves stay straight).
  for (Eigen::Index i = 0; i < S; ++i) {
    for (int k = 0; k < o.segments; ++k) {
      const Eigen::Vector3d d = mesh.V.row(i * o.segments + k) - gc.spine.row(i);
      EXPECT_NEAR(d.norm(), gc.scale(i), 1e-6 * gc.scale(i));
      EXPECT_NEAR(d.dot(gc.tangent.row(i)), 0.0, 1e-6 * gc.scale(i));
    }
  }
  // Hemispherical caps: tip one scale beyond the end, cap within 4% of the sphere
  // (the thesis's Bezier profile is close to, not exactly, a quarter circle).
  const Eigen::Vector3d tip = mesh.V.row(mesh.V.rows() - 1);
  EXPECT_NEAR((tip - gc.spine.row(S - 1).transpose()).norm(), gc.scale(S - 1), 1e-12);
  for (int j = 1; j <= o.cap_rings; ++j) {
    const Eigen::Index row = S * o.segments + o.cap_rings * o.segments + (j - 1) * o.segments;
    const double r = (mesh.V.row(row) - gc.spine.row(S - 1)).norm();
    EXPECT_NEAR(r, gc.scale(S - 1), 0.04 * gc.scale(S - 1));
  }
}

double outline_iou(const GeneralizedCylinder& gc, const SurfaceOptions& o = {}) {
  const PrimitiveMesh mesh = cylinder_surface(gc, o);
  return silhouette_iou(mesh.V, mesh.F, cylinder_outline(gc, o), 300);
}

TEST(AnnotateSurface, SilhouetteMatchesTheOutline) {
  EXPECT_GE(outline_iou(from_stroke(segment({200, 500}, {800, 500}, 50))), 0.98);
  EXPECT_GE(outline_iou(from_stroke(arc({500, 800}, 350, 3.6, 5.8, 80))), 0.98);
  // A scale that varies along the spine, and a tilted spine (tilt keeps the outline).
  CylinderSpec spec = cylinder_from_stroke(arc({500, 900}, 500, 3.9, 5.5, 80), kView);
  spec.scale_handles = {{0.0, 0.12}, {0.5, 0.05}, {1.0, 0.08}};
  spec.tilt_handles = {{0.0, 0.5}, {1.0, -0.4}};
  EXPECT_GE(outline_iou(solve_cylinder(spec)), 0.98);
}

TEST(AnnotateSurface, TiltedEndRingProjectsToItsEllipse) {
  CylinderSpec spec = cylinder_from_stroke(segment({200, 500}, {800, 500}, 50), kView);
  const double tilt = 0.8;
  spec.tilt_handles = {{0.0, tilt}, {1.0, tilt}};
  const GeneralizedCylinder gc = solve_cylinder(spec);
  const SurfaceOptions o;
  const PrimitiveMesh mesh = cylinder_surface(gc, o);
  const double r = gc.scale(0);
  for (int k = 0; k < o.segments; ++k) {
    const Eigen::Vector2d p = (mesh.V.row(k) - gc.spine.row(0)).head<2>().transpose();
    const double a = p.y() / r, b = p.x() / (r * std::sin(tilt));  // spine along +x: n = +y
    EXPECT_NEAR(a * a + b * b, 1.0, 1e-6);
  }
}

// An L-shaped spine in pixels: a horizontal arm, a quarter turn of radius
// radius_px, a vertical arm.
Points2 elbow(double radius_px) {
  const Points2 a = segment({200, 600}, {500 - radius_px, 600}, 40);
  Points2 turn(30, 2);
  for (int k = 0; k < 30; ++k) {
    const double ang = -M_PI / 2 + (M_PI / 2) * k / 29.0;  // pixel y grows downward: turn toward -y
    turn.row(k) << 500 - radius_px + radius_px * std::cos(ang), 600 - radius_px - radius_px * std::sin(ang);
  }
  const Points2 b = segment({500, 600 - radius_px}, {500, 300}, 40);
  Points2 P(a.rows() + turn.rows() + b.rows(), 2);
  P << a, turn, b;
  return P;
}

TEST(AnnotateSurface, TightCurvedSpineDoesNotSelfIntersect) {
  // Radius of curvature 25 px = 0.05, half the default scale (0.1).
  CylinderOptions co;
  co.smoothing_iterations = 0;
  co.spine_samples = 64;
  const Points2 P = elbow(25);
  const GeneralizedCylinder gc = solve_cylinder(cylinder_from_stroke(P, kView, co));
  const PrimitiveMesh mesh = cylinder_surface(gc);
  EXPECT_TRUE(closed_manifold(mesh.V, mesh.F));
  EXPECT_GT(signed_volume(mesh.V, mesh.F), 0.0);
  EXPECT_EQ(self_intersections(mesh.V, mesh.F), 0);

  // The naive definition c(u, t) = gamma + s (a1 d + a2 d_perp) (straight
  // offsets) does self-intersect here: the field is what prevents it.
  PrimitiveMesh naive = mesh;
  const int M = SurfaceOptions{}.segments;
  for (Eigen::Index i = 0; i < gc.spine.rows(); ++i) {
    for (int k = 0; k < M; ++k) {
      const double a = 2 * M_PI * k / M;
      naive.V.row(i * M + k) =
          gc.spine.row(i) + gc.scale(i) * (std::cos(a) * gc.director.row(i) + std::sin(a) * gc.binormal.row(i));
    }
  }
  EXPECT_GT(self_intersections(naive.V, naive.F), 0);
}

TEST(AnnotateSurface, FlatCapsAndOtherSectionsStayClosed) {
  CylinderSpec spec = cylinder_from_stroke(arc({500, 800}, 350, 3.6, 5.8, 80), kView);
  spec.cap_start = 0.0;
  spec.cap_end = 2.0;
  spec.sections = {{0.0, palette_cross_section(CrossSectionShape::kSquare)},
                   {1.0, palette_cross_section(CrossSectionShape::kEllipse)}};
  spec.director_handles = {{0.0, 0.0}, {1.0, 1.0}};
  const GeneralizedCylinder gc = solve_cylinder(spec);
  const PrimitiveMesh mesh = cylinder_surface(gc);
  EXPECT_TRUE(closed_manifold(mesh.V, mesh.F));
  EXPECT_GT(signed_volume(mesh.V, mesh.F), 0.0);
  EXPECT_EQ(self_intersections(mesh.V, mesh.F), 0);
  const Eigen::Index S = gc.spine.rows();
  const Eigen::Vector3d start_tip = mesh.V.row(mesh.V.rows() - 2);
  EXPECT_NEAR((start_tip - gc.spine.row(0).transpose()).norm(), 0.0, 1e-12);  // flat
  const Eigen::Vector3d end_tip = mesh.V.row(mesh.V.rows() - 1);
  EXPECT_NEAR((end_tip - gc.spine.row(S - 1).transpose()).norm(), 2.0 * gc.scale(S - 1), 1e-12);
  EXPECT_GE(outline_iou(gc), 0.98);
}

TEST(AnnotateSurface, SymmetrySheetCurvesOfTheDefaultLieInTheImagePlane) {
  const GeneralizedCylinder gc = from_stroke(arc({500, 800}, 350, 3.6, 5.8, 80));
  const PrimitiveMesh mesh = cylinder_surface(gc);
  const std::vector<Vertices> curves = symmetry_sheet_curves(gc, mesh);
  ASSERT_EQ(curves.size(), 2u);
  for (const Vertices& c : curves) EXPECT_LT(c.col(2).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(AnnotateSurface, FieldIsSymmetricAlongAStraightSpine) {
  Vertices spine(5, 3);
  for (int i = 0; i < 5; ++i) spine.row(i) << i * 0.1, 0.0, 0.0;
  const SmoothedDistanceField field(spine, 0.2);
  Eigen::Vector3d dir;
  ASSERT_TRUE(field.direction({0.0, 0.15, 0.0}, dir));  // above the first sample: extension balances it
  EXPECT_LT((dir - Eigen::Vector3d::UnitY()).norm(), 1e-9);
  const Eigen::Vector3d end = field.trace({0.2, 0, 0}, Eigen::Vector3d::UnitZ(), 0.18, SurfaceOptions{});
  EXPECT_LT((end - Eigen::Vector3d(0.2, 0, 0.18)).norm(), 1e-9);
  EXPECT_THROW(SmoothedDistanceField(spine, -1.0), AnnotateError);
}

TEST(AnnotateSurface, ThreadsDoNotChangeTheMesh) {
  // A tight bend: the rings cost very different amounts of field work, so
  // the threads take them in an order that differs from run to run.
  CylinderOptions co;
  co.smoothing_iterations = 0;
  co.spine_samples = 64;
  const GeneralizedCylinder gc = solve_cylinder(cylinder_from_stroke(elbow(25), kView, co));
  SurfaceOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const PrimitiveMesh serial = cylinder_surface(gc, one);
  for (int run = 0; run < 3; ++run) {
    const PrimitiveMesh parallel = cylinder_surface(gc, two);
    EXPECT_EQ(parallel.V, serial.V);  // bit for bit: every vertex is its own integral curve
    EXPECT_EQ(parallel.F, serial.F);
  }
  SurfaceOptions none;
  none.threads = 0;
  EXPECT_THROW(cylinder_surface(gc, none), AnnotateError);
}

TEST(AnnotateSurface, FieldCullingKeepsTheFullSum) {
  // A spine long enough for several chunks of segments; the field with the
  // culled sum must equal the sum over every segment, which the direction
  // far along a straight spine reduces to: perpendicular, exactly as the
  // symmetric configuration demands.
  Vertices spine(60, 3);
  for (int i = 0; i < 60; ++i) spine.row(i) << i * 0.01, 0.0, 0.0;
  const SmoothedDistanceField field(spine, 0.05);
  ASSERT_GT(field.num_segments(), 3 * SmoothedDistanceField::kChunk);
  Eigen::Vector3d dir;
  double coherence = 0.0;
  ASSERT_TRUE(field.direction({0.295, 0.04, 0.0}, dir, &coherence));  // above a joint in the middle
  EXPECT_LT((dir - Eigen::Vector3d::UnitY()).norm(), 1e-9);
  EXPECT_GT(coherence, 0.8);
  EXPECT_FALSE(field.direction({0.3, 5.0, 0.0}, dir));  // beyond the support: F = 0
}

TEST(AnnotateSurface, VectorKernelMatchesTheScalarOneBitForBit) {
  // A tight bend (two branches in each other's support) and queries around
  // it, on both sides of the support boundary and next to the spine.
  CylinderOptions co;
  co.smoothing_iterations = 0;
  co.spine_samples = 64;
  const GeneralizedCylinder gc = solve_cylinder(cylinder_from_stroke(elbow(25), kView, co));
  for (int exponent : {2, 4, 5, 6}) {
    const SmoothedDistanceField fast(gc.spine, 0.1, exponent);
    SmoothedDistanceField scalar(gc.spine, 0.1, exponent);
    scalar.use_scalar_kernel();
    EXPECT_FALSE(scalar.vectorized());
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    // On an AVX2 CPU the comparison below is really AVX2 against scalar.
    EXPECT_EQ(fast.vectorized(), __builtin_cpu_supports("avx2") != 0 && exponent % 2 == 0);
#endif
    std::srand(7);
    for (int q = 0; q < 2000; ++q) {
      const Eigen::Vector3d x = gc.spine.row(q % gc.spine.rows()).transpose() +
                                0.25 * Eigen::Vector3d::Random() * (q % 3 == 0 ? 0.1 : 1.0);
      Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
      double ca = -1.0, cb = -1.0;
      const bool found = fast.direction(x, a, &ca);
      ASSERT_EQ(found, scalar.direction(x, b, &cb));
      EXPECT_EQ(a, b) << "query " << q << ", exponent " << exponent;
      EXPECT_EQ(ca, cb);
    }
  }
}

TEST(AnnotateSurface, RejectsBadOptions) {
  const GeneralizedCylinder gc = from_stroke(segment({200, 500}, {800, 500}, 50));
  SurfaceOptions o;
  o.segments = 2;
  EXPECT_THROW(cylinder_surface(gc, o), AnnotateError);
  EXPECT_THROW(cylinder_surface(GeneralizedCylinder{}), AnnotateError);
}

}  // namespace
}  // namespace depict::annotate
