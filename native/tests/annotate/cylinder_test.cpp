#include "depict/annotate/cylinder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "annotate_test_helpers.h"
#include "depict/annotate/polyline.h"

namespace depict::annotate {
namespace {

using Kind = AnnotateError::Kind;
using testing::arc;
using testing::segment;

const View kView{1000, 800, 0.002};  // 2 world units wide

using testing::thrown_kind;

// A horizontal spine in pixels, 600 px long (1.2 world units).
Points2 straight_stroke() { return segment({200, 400}, {800, 400}, 120); }

TEST(AnnotateCylinder, StrokeGetsTheThesisDefaults) {
  const CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  EXPECT_EQ(spec.spine.rows(), CylinderOptions{}.spine_samples);
  ASSERT_EQ(spec.scale_handles.size(), 2u);
  ASSERT_EQ(spec.tilt_handles.size(), 2u);
  for (const ScaleHandle& h : spec.scale_handles) EXPECT_DOUBLE_EQ(h.scale, 0.05 * 2.0);  // 5% of the width
  for (const TiltHandle& h : spec.tilt_handles) EXPECT_EQ(h.angle, 0.0);
  EXPECT_EQ(spec.scale_handles[0].t, 0.0);
  EXPECT_EQ(spec.scale_handles[1].t, 1.0);
  EXPECT_TRUE(spec.sections.empty());  // circular
  EXPECT_EQ(spec.cap_start, 1.0);      // hemispherical
  EXPECT_EQ(spec.cap_end, 1.0);
  EXPECT_NEAR(polyline_length(spec.spine), 1.2, 1e-9);

  const GeneralizedCylinder gc = solve_cylinder(spec);
  EXPECT_LT(gc.spine.col(2).cwiseAbs().maxCoeff(), 1e-12);  // flat in the image plane
  EXPECT_LT(gc.director.col(2).cwiseAbs().maxCoeff(), 1e-12);  // director parallel to the image plane
  for (Eigen::Index i = 0; i < gc.spine.rows(); ++i) {
    EXPECT_NEAR(gc.director.row(i).dot(gc.tangent.row(i)), 0.0, 1e-12);
    EXPECT_NEAR(gc.binormal.row(i).dot(gc.director.row(i)), 0.0, 1e-12);
  }
  EXPECT_DOUBLE_EQ(gc.cap_start, 0.1);
}

TEST(AnnotateCylinder, BadStrokes) {
  EXPECT_EQ(thrown_kind([] { cylinder_from_stroke(segment({10, 10}, {14, 10}, 5), kView); }), Kind::kStrokeTooShort);
  Points2 dot(3, 2);
  dot << 5, 5, 5, 5, 5.1, 5;
  EXPECT_EQ(thrown_kind([&] { cylinder_from_stroke(dot, kView); }), Kind::kStrokeTooShort);
  // A loop: the spine crosses itself.
  Points2 loop = arc({500, 400}, 100, 0.0, 2.3 * M_PI, 200);
  EXPECT_EQ(thrown_kind([&] { cylinder_from_stroke(loop, kView); }), Kind::kSelfIntersectingSpine);
  Points2 nan = straight_stroke();
  nan(3, 1) = std::nan("");
  EXPECT_EQ(thrown_kind([&] { cylinder_from_stroke(nan, kView); }), Kind::kInvalidArgument);
}

// A solved cylinder edited field by field (as Python can) must not give
// NaN to the queries: each bad field is kInvalidArgument.
TEST(AnnotateCylinder, QueriesRejectAnEditedCylinderThatIsNotSolved) {
  const GeneralizedCylinder good = solve_cylinder(cylinder_from_stroke(straight_stroke(), kView));
  EXPECT_NO_THROW(validate_solved_cylinder(good));
  std::vector<GeneralizedCylinder> bad(6, good);
  bad[0].spine(4, 2) = std::nan("");
  bad[1].scale(2) = 0.0;
  bad[2].t(3) = std::nan("");
  bad[3].tangent.row(1) *= 2.0;
  bad[4].tilt.resize(3);
  bad[5].cap_end = -1.0;
  for (std::size_t k = 0; k < bad.size(); ++k) {
    SCOPED_TRACE(k);
    const GeneralizedCylinder& gc = bad[k];
    EXPECT_EQ(thrown_kind([&] { validate_solved_cylinder(gc); }), Kind::kInvalidArgument);
    EXPECT_EQ(thrown_kind([&] { cylinder_spine_length(gc); }), Kind::kInvalidArgument);
    EXPECT_EQ(thrown_kind([&] { cylinder_spine_point(gc, 0.5); }), Kind::kInvalidArgument);
    EXPECT_EQ(thrown_kind([&] { cross_section_curve(gc, 0.5, 8); }), Kind::kInvalidArgument);
    EXPECT_EQ(thrown_kind([&] { closest_point_on_sheet(gc, Eigen::Vector3d(0, 0, 1)); }), Kind::kInvalidArgument);
  }
  const CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  EXPECT_EQ(thrown_kind([&] { cylinder_scale_at(spec, std::nan("")); }), Kind::kInvalidArgument);
  EXPECT_EQ(thrown_kind([&] { cylinder_director_angle_at(spec, INFINITY); }), Kind::kInvalidArgument);
}

TEST(AnnotateCylinder, UniformTiltLiftsTheSpineLinearly) {
  CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  for (TiltHandle& h : spec.tilt_handles) h.angle = 0.5;
  const GeneralizedCylinder gc = solve_cylinder(spec);
  const Eigen::VectorXd s = gc.t * 1.2;
  EXPECT_NEAR(gc.spine.col(2).mean(), 0.0, 1e-12);
  for (Eigen::Index i = 0; i < gc.spine.rows(); ++i) {
    EXPECT_NEAR(gc.spine(i, 2), std::tan(0.5) * (s(i) - 0.6), 1e-9);
    EXPECT_NEAR(gc.tilt(i), 0.5, 1e-9);
  }
  // The silhouette-preserving tilt keeps the 2D spine.
  EXPECT_LT((gc.spine.leftCols<2>() - spec.spine).norm(), 1e-15);
}

TEST(AnnotateCylinder, TiltHandlesAreTangentConstraints) {
  CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  spec.tilt_handles = {{0.0, 0.6}, {1.0, -0.3}};
  spec.depth = 0.25;
  const GeneralizedCylinder gc = solve_cylinder(spec);
  EXPECT_NEAR(gc.tilt(0), 0.6, 1e-12);
  EXPECT_NEAR(gc.tilt(gc.tilt.size() - 1), -0.3, 1e-12);
  EXPECT_NEAR(gc.spine.col(2).mean(), 0.25, 1e-12);
  // Minimising the integral of z''^2 between two slope constraints gives a
  // parabola: z'' constant.
  const Eigen::Index n = gc.spine.rows();
  const double h = 1.2 / static_cast<double>(n - 1);
  const double z2 = (gc.spine(2, 2) - 2 * gc.spine(1, 2) + gc.spine(0, 2)) / (h * h);
  for (Eigen::Index i = 2; i + 1 < n; ++i) {
    EXPECT_NEAR((gc.spine(i + 1, 2) - 2 * gc.spine(i, 2) + gc.spine(i - 1, 2)) / (h * h), z2, 1e-6 * std::abs(z2));
  }
  EXPECT_NEAR(cylinder_tilt_at(gc, 0.0), 0.6, 1e-12);
}

TEST(AnnotateCylinder, TiltedCrossSectionProjectsToTheHandleEllipse) {
  CylinderSpec spec = cylinder_from_stroke(arc({500, 100}, 400, 2.3, 0.8, 100), kView);
  const double tilt = 0.7;
  spec.tilt_handles = {{0.0, tilt}, {1.0, 0.0}};
  const GeneralizedCylinder gc = solve_cylinder(spec);
  const double r = gc.scale(0);
  const Eigen::Vector2d c = gc.spine.row(0).head<2>().transpose();
  const Eigen::Vector2d t2 = gc.tangent.row(0).head<2>().normalized().transpose();
  const Eigen::Vector2d n2(-t2.y(), t2.x());
  const Points2 proj = cross_section_projection(gc, 0.0, 90);
  double lo = 1e9, hi = -1e9;
  for (Eigen::Index k = 0; k < proj.rows(); ++k) {
    const Eigen::Vector2d p = proj.row(k).transpose() - c;
    const double a = p.dot(n2) / r, b = p.dot(t2) / (r * std::sin(tilt));
    EXPECT_NEAR(a * a + b * b, 1.0, 1e-9);
    lo = std::min(lo, p.dot(t2));
    hi = std::max(hi, p.dot(t2));
  }
  EXPECT_NEAR(hi - lo, 2 * r * std::sin(tilt), 1e-3 * r);
  // The tilt handle inverts it: dragging the front-most point gives the angle back.
  const Vertices curve = cross_section_curve(gc, 0.0, 360);
  Eigen::Index front = 0;
  curve.col(2).maxCoeff(&front);
  EXPECT_NEAR(tilt_from_drag(gc, 0.0, curve.row(front).head<2>().transpose()), tilt, 1e-3);
}

TEST(AnnotateCylinder, ScaleHandleKeepsTheOppositeSilhouettePoint) {
  const CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);  // along +x, n = +y
  const GeneralizedCylinder gc = solve_cylinder(spec);
  const Eigen::Vector2d p0 = gc.spine.row(0).head<2>().transpose();
  const double s = gc.scale(0);
  const Eigen::Vector2d opposite = p0 - s * Eigen::Vector2d::UnitY();
  const Eigen::Vector2d mouse = p0 + Eigen::Vector2d(0.01, 2.0 * s);  // widen to 1.5 s
  const CylinderSpec edited = drag_scale_handle(spec, 0, +1, mouse, false);
  const GeneralizedCylinder eg = solve_cylinder(edited);
  EXPECT_NEAR(eg.scale(0), 1.5 * s, 1e-3 * s);
  const Eigen::Vector2d q0 = eg.spine.row(0).head<2>().transpose();
  const Eigen::Vector2d n2 = Eigen::Vector2d(-eg.tangent(0, 1), eg.tangent(0, 0)).normalized();
  EXPECT_LT((q0 - eg.scale(0) * n2 - opposite).norm(), 1e-6 * s);  // the opposite point is fixed
  EXPECT_NEAR((mouse - opposite).dot(n2), 2.0 * eg.scale(0), 1e-6 * s);  // the dragged one reaches the mouse
  // The other scale handle's sample stays put.
  EXPECT_LT((eg.spine.row(eg.spine.rows() - 1) - gc.spine.row(gc.spine.rows() - 1)).norm(), 1e-9);

  const CylinderSpec sym = drag_scale_handle(spec, 0, +1, mouse, true);
  EXPECT_LT((sym.spine - spec.spine).norm(), 1e-15);
  EXPECT_NEAR(sym.scale_handles[0].scale, 2.0 * s, 1e-12);
  EXPECT_THROW(drag_scale_handle(spec, 5, 1, mouse, true), AnnotateError);
}

TEST(AnnotateCylinder, PeelingMovesTheGrabbedPointAndKeepsFarPoints) {
  const CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  const Eigen::Vector2d grabbed = spec.spine.row(24).transpose();
  const Eigen::Vector2d target = grabbed + Eigen::Vector2d(0.0, 0.15);
  const CylinderSpec peeled = peel_spine(spec, 24.0 / 47.0, target, 1.0);
  EXPECT_LT(distance_to_polyline(peeled.spine, target), 1e-3);
  // Samples farther than the peel reach (0.15) stay on the original line.
  for (Eigen::Index i = 0; i < peeled.spine.rows(); ++i) {
    if (std::abs(peeled.spine(i, 0) - grabbed.x()) > 0.3) {
      EXPECT_NEAR(peeled.spine(i, 1), grabbed.y(), 1e-9);
    }
  }
  // A huge drag peels the whole spine: it translates.
  const CylinderSpec moved = peel_spine(spec, 0.5, grabbed + Eigen::Vector2d(0, 5), 1.0);
  EXPECT_NEAR(moved.spine.col(1).mean(), spec.spine.col(1).mean() + 5, 1e-9);
}

TEST(AnnotateCylinder, OversketchReplacesTheMiddle) {
  const CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);  // y = 0, x in [-0.6, 0.6]
  const Points2 stroke = arc({0, 0}, 0.3, M_PI, 0.0, 40);  // from (-0.3, 0) over the top to (0.3, 0)
  const CylinderSpec out = oversketch_spine(spec, stroke, 0.02);
  EXPECT_EQ(out.spine.rows(), spec.spine.rows());
  EXPECT_LT(distance_to_polyline(out.spine, {0.0, 0.3}), 5e-3);
  EXPECT_LT(distance_to_polyline(out.spine, {-0.6, 0.0}), 1e-9);
  EXPECT_LT(distance_to_polyline(out.spine, {0.6, 0.0}), 1e-9);
  // Starting on the spine and leaving it: the end part is replaced.
  const Points2 tail = segment({0.2, 0.0}, {0.4, 0.3}, 20);
  const CylinderSpec cut = oversketch_spine(spec, tail, 0.02);
  EXPECT_LT(distance_to_polyline(cut.spine, {0.4, 0.3}), 1e-9);
  EXPECT_LT(distance_to_polyline(cut.spine, {-0.6, 0.0}), 1e-9);
  EXPECT_GT(distance_to_polyline(cut.spine, {0.6, 0.0}), 0.1);
  // Away from the spine: replaces it all.
  const CylinderSpec all = oversketch_spine(spec, segment({0, 1}, {0, 2}, 10), 0.02);
  EXPECT_NEAR(polyline_length(all.spine), 1.0, 1e-9);
}

TEST(AnnotateCylinder, HandlesCanBeAddedButNotAllRemoved) {
  const CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  CylinderSpec one = remove_tilt_handle(spec, 1);
  EXPECT_EQ(one.tilt_handles.size(), 1u);
  EXPECT_EQ(thrown_kind([&] { remove_tilt_handle(one, 0); }), Kind::kLastHandle);
  EXPECT_EQ(thrown_kind([&] { remove_director_handle(spec, 0); }), Kind::kLastHandle);
  const CylinderSpec more = add_scale_handle(spec, 0.5);
  EXPECT_EQ(more.scale_handles.size(), 3u);
  EXPECT_NEAR(more.scale_handles[2].scale, 0.1, 1e-12);
  EXPECT_EQ(thrown_kind([&] { add_scale_handle(more, 0.5); }), Kind::kInvalidArgument);
}

TEST(AnnotateCylinder, SymmetrySheetOfTheDefaultIsTheImagePlane) {
  const GeneralizedCylinder gc = solve_cylinder(cylinder_from_stroke(straight_stroke(), kView));
  const SheetPoint sp = closest_point_on_sheet(gc, {0.1, 0.2, 0.3});
  EXPECT_NEAR(std::abs(sp.tangent_plane.normal.z()), 1.0, 1e-9);
  EXPECT_NEAR(sp.tangent_plane.point.z(), 0.0, 1e-9);
  EXPECT_NEAR(sp.tangent_plane.point.x(), 0.1, 1e-6);
  // Rotating the director to the view direction makes it the plane through
  // the spine perpendicular to the image (y = 0 here).
  CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  spec.director_handles = {{0.5, M_PI / 2}};
  const SheetPoint s2 = closest_point_on_sheet(solve_cylinder(spec), {0.1, 0.2, 0.3});
  EXPECT_NEAR(std::abs(s2.tangent_plane.normal.y()), 1.0, 1e-9);
  EXPECT_NEAR(s2.tangent_plane.point.y(), 0.0, 1e-9);
}

TEST(AnnotateCylinder, ValidationMessages) {
  CylinderSpec spec = cylinder_from_stroke(straight_stroke(), kView);
  spec.tilt_handles[0].angle = 2.0;
  EXPECT_EQ(thrown_kind([&] { solve_cylinder(spec); }), Kind::kInvalidArgument);
  spec = cylinder_from_stroke(straight_stroke(), kView);
  spec.scale_handles.clear();
  EXPECT_EQ(thrown_kind([&] { solve_cylinder(spec); }), Kind::kInvalidArgument);
  spec = cylinder_from_stroke(straight_stroke(), kView);
  spec.spine.row(40) << -0.3, -0.1;  // folds the spine across itself
  spec.spine.row(41) << -0.3, 0.1;
  EXPECT_EQ(thrown_kind([&] { solve_cylinder(spec); }), Kind::kSelfIntersectingSpine);
}

}  // namespace
}  // namespace depict::annotate
