#include "depict/annotate/ellipsoid.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "annotate_test_helpers.h"

namespace depict::annotate {
namespace {

using Kind = AnnotateError::Kind;
using testing::thrown_kind;

Ellipse2 sample_ellipse() {
  Ellipse2 e;
  e.center = {0.3, -0.2};
  e.major = 0.5;
  e.minor = 0.2;
  e.angle = 0.4;
  return e;
}

TEST(AnnotateEllipsoid, FitRecoversAnExactEllipse) {
  const Ellipse2 e = sample_ellipse();
  const Ellipse2 f = fit_ellipse(ellipse_points(e, 50));
  EXPECT_NEAR(f.center.x(), e.center.x(), 1e-9);
  EXPECT_NEAR(f.center.y(), e.center.y(), 1e-9);
  EXPECT_NEAR(f.major, e.major, 1e-9);
  EXPECT_NEAR(f.minor, e.minor, 1e-9);
  EXPECT_NEAR(f.angle, e.angle, 1e-9);
}

TEST(AnnotateEllipsoid, FitIsRobustToNoiseAndPartialStrokes) {
  const Ellipse2 e = sample_ellipse();
  Points2 P = ellipse_points(e, 200).topRows(170);  // an open stroke, 85% of the way round
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.003);
  for (Eigen::Index i = 0; i < P.rows(); ++i) P.row(i) += Eigen::RowVector2d(noise(rng), noise(rng));
  const Ellipse2 f = fit_ellipse(P);
  EXPECT_NEAR(f.major, e.major, 0.02);
  EXPECT_NEAR(f.minor, e.minor, 0.02);
  EXPECT_NEAR(f.angle, e.angle, 0.05);
}

TEST(AnnotateEllipsoid, DegenerateStrokesAreRejected) {
  Points2 line(20, 2);
  for (int i = 0; i < 20; ++i) line.row(i) << i * 0.1, 2 * i * 0.1;
  EXPECT_EQ(thrown_kind([&] { fit_ellipse(line); }), Kind::kDegenerateEllipse);
  EXPECT_EQ(thrown_kind([&] { fit_ellipse(ellipse_points(sample_ellipse(), 4)); }), Kind::kDegenerateEllipse);
  Points2 same(10, 2);
  same.setConstant(1.0);
  EXPECT_EQ(thrown_kind([&] { fit_ellipse(same); }), Kind::kDegenerateEllipse);
  // A barely bent arc: the best ellipse is enormous.
  Points2 flat(30, 2);
  for (int i = 0; i < 30; ++i) flat.row(i) << i * 0.01, 1e-4 * (i * 0.01) * (i * 0.01);
  EXPECT_EQ(thrown_kind([&] { fit_ellipse(flat); }), Kind::kDegenerateEllipse);
  const View view;
  EXPECT_EQ(thrown_kind([&] { ellipsoid_from_stroke(Points2::Zero(3, 2), view); }), Kind::kStrokeTooShort);
}

TEST(AnnotateEllipsoid, EditedEllipsesEllipsoidsAndPlanesAreRejected) {
  Ellipse2 e = sample_ellipse();
  e.minor = std::nan("");
  EXPECT_EQ(thrown_kind([&] { ellipse_points(e, 8); }), Kind::kInvalidArgument);
  EllipsoidSpec spec;
  spec.ellipse = sample_ellipse();
  const Ellipsoid good = solve_ellipsoid(spec);
  EXPECT_NO_THROW(validate_solved_ellipsoid(good));
  std::vector<Ellipsoid> bad(3, good);
  bad[0].radii(0) = -1.0;
  bad[1].center(2) = INFINITY;
  bad[2].axes.col(1) *= 3.0;
  for (const Ellipsoid& el : bad) {
    EXPECT_EQ(thrown_kind([&] { ellipsoid_length(el); }), Kind::kInvalidArgument);
    EXPECT_EQ(thrown_kind([&] { ellipsoid_symmetry_plane(el); }), Kind::kInvalidArgument);
    EXPECT_EQ(thrown_kind([&] { ellipsoid_cross_section(el, 8); }), Kind::kInvalidArgument);
  }
  const Plane tilted{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2)};
  EXPECT_EQ(thrown_kind([&] { reflect_across(Eigen::Vector3d(1, 2, 3), tilted); }), Kind::kInvalidArgument);
  const Plane unit{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()};
  EXPECT_EQ(reflect_across(Eigen::Vector3d(1, 2, 3), unit), Eigen::Vector3d(1, 2, -3));
  EXPECT_EQ(thrown_kind([&] { reflect_across(Eigen::Vector3d(std::nan(""), 2, 3), unit); }), Kind::kInvalidArgument);
}

TEST(AnnotateEllipsoid, SilhouetteProjectsOntoTheEllipse) {
  for (double tilt : {0.0, 0.6, -1.1}) {
    EllipsoidSpec spec;
    spec.ellipse = sample_ellipse();
    spec.tilt = tilt;
    const Ellipsoid el = solve_ellipsoid(spec);
    EXPECT_NEAR(el.radii(1), el.radii(2), 0.0);  // two shorter axes equal
    EXPECT_GE(el.radii(0), el.radii(1));
    SurfaceOptions o;
    o.segments = 64;
    o.ellipsoid_rings = 48;
    const PrimitiveMesh mesh = ellipsoid_surface(el, o);
    EXPECT_TRUE(testing::closed_manifold(mesh.V, mesh.F));
    EXPECT_GT(testing::signed_volume(mesh.V, mesh.F), 0.0);
    EXPECT_GE(testing::silhouette_iou(mesh.V, mesh.F, ellipse_points(spec.ellipse, 256), 300), 0.98) << tilt;
    // The symmetry plane's normal is the tilted long axis.
    const Plane sym = ellipsoid_symmetry_plane(el);
    EXPECT_NEAR(sym.normal.z(), std::sin(tilt), 1e-12);
  }
}

TEST(AnnotateEllipsoid, TiltedCrossSectionProjection) {
  EllipsoidSpec spec;
  spec.ellipse = sample_ellipse();
  spec.tilt = 0.5;
  const Ellipsoid el = solve_ellipsoid(spec);
  const Vertices c = ellipsoid_cross_section(el, 64);
  const Eigen::Vector2d u(std::cos(0.4), std::sin(0.4)), v(-u.y(), u.x());
  for (Eigen::Index k = 0; k < c.rows(); ++k) {
    const Eigen::Vector2d p = c.row(k).head<2>().transpose() - spec.ellipse.center;
    const double a = p.dot(v) / 0.2, b = p.dot(u) / (0.2 * std::sin(0.5));
    EXPECT_NEAR(a * a + b * b, 1.0, 1e-9);
  }
  EXPECT_NEAR(major_for_long_radius(spec, el.radii(0)), spec.ellipse.major, 1e-12);
  EXPECT_NEAR(ellipsoid_length(el), 2 * el.radii(0), 0.0);
}

TEST(AnnotateEllipsoid, ValidationRejectsBadSpecs) {
  EllipsoidSpec spec;
  spec.ellipse = sample_ellipse();
  spec.ellipse.minor = 0.6;  // longer than the major axis
  EXPECT_THROW(solve_ellipsoid(spec), AnnotateError);
  spec.ellipse = sample_ellipse();
  spec.tilt = M_PI / 2;
  EXPECT_THROW(solve_ellipsoid(spec), AnnotateError);
}

}  // namespace
}  // namespace depict::annotate
