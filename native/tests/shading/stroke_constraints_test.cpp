// Tests for depict/shading/stroke_constraints.h.
#include "depict/shading/stroke_constraints.h"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "depict/geometry/bvh.h"
#include "depict/geometry/primitives.h"
#include "depict/shading/stroke_error.h"
#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

using geometry::Faces;
using geometry::Vertices;

struct Scene {
  Vertices V;
  Faces F;
  geometry::MeshTopology topology;
  geometry::TriangleBvh bvh;
  Scene(const Vertices& v, const Faces& f) : V(v), F(f), topology(v.rows(), f), bvh(v, f) {}
  StrokeTrace trace(const Camera& c, const Curve2& curve) const {
    return trace_stroke(V, F, topology.face_adjacency(), bvh, c, curve);
  }
};

StrokeError::Kind error_kind(const std::function<void()>& f) {
  try {
    f();
  } catch (const StrokeError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "expected a StrokeError";
  return StrokeError::Kind::kSolverFailure;
}

TEST(TraceStroke, CrossesEveryEdgeOfAGridColumnOnTheCurve) {
  const auto mesh = geometry::grid_mesh(10, 10);
  const Scene s(mesh.V, mesh.F);
  const Camera c = fixtures::top_camera(100.0);
  const StrokeTrace t = s.trace(c, fixtures::line({55, -5}, {55, 105}));
  // 9 interior horizontal edges and one diagonal per cell of the column.
  EXPECT_EQ(t.crossings.size(), 19u);
  EXPECT_TRUE(t.left_mesh);
  double last_arc = -1.0;
  for (const EdgeCrossing& x : t.crossings) {
    EXPECT_NEAR(x.image_point.x(), 55.0, 1e-9);
    EXPECT_GE(x.a, 0.0);
    EXPECT_LE(x.a, 1.0);
    EXPECT_GT(x.arc_length, last_arc);
    last_arc = x.arc_length;
    EXPECT_LT((x.image_tangent - Eigen::Vector2d(0, 1)).norm(), 1e-12);
    EXPECT_LT((x.point - (x.a * s.V.row(x.v0) + (1 - x.a) * s.V.row(x.v1)).transpose()).norm(), 1e-12);
  }
  // The first curve sample on the mesh (samples are 2.2 pixels apart).
  EXPECT_GE(t.first.point.y(), 0.0);
  EXPECT_LT(t.first.point.y(), 0.023);
}

TEST(TraceStroke, PerspectiveCrossingsProjectOntoTheCurve) {
  const auto mesh = geometry::grid_mesh(10, 10);
  Vertices V = mesh.V;
  for (Eigen::Index i = 0; i < V.rows(); ++i) V(i, 2) = 0.3 * V(i, 0);  // tilted plane
  const Scene s(V, mesh.F);
  const Camera c = fixtures::top_perspective_camera(3.0, 600.0, 0.5, 0.5);
  const Eigen::Vector2d a = c.project(Eigen::Vector3d(0.1, 0.37, 0.03));
  const Eigen::Vector2d b = c.project(Eigen::Vector3d(0.9, 0.52, 0.27));
  const StrokeTrace t = s.trace(c, fixtures::line(a, b));
  ASSERT_GT(t.crossings.size(), 10u);
  const Eigen::Vector2d dir = (b - a).normalized();
  for (const EdgeCrossing& x : t.crossings) {
    const Eigen::Vector2d q = c.project(x.point) - a;
    EXPECT_NEAR(q.x() * dir.y() - q.y() * dir.x(), 0.0, 1e-6);  // on the image line
  }
}

TEST(TraceStroke, ReportsMissesAndZeroLengthAndClipsAtSilhouettes) {
  const auto grid = geometry::grid_mesh(10, 10);
  const Scene flat(grid.V, grid.F);
  const Camera c = fixtures::top_camera(100.0);
  EXPECT_EQ(error_kind([&] { flat.trace(c, fixtures::line({200, 0}, {300, 0})); }), StrokeError::Kind::kMissesMesh);
  EXPECT_EQ(error_kind([&] { flat.trace(c, Curve2(Eigen::RowVector2d(50, 50))); }), StrokeError::Kind::kZeroLength);

  // From the centre of the unit sphere out over its silhouette (100 pixels
  // away): clipped there, nothing traced beyond it.
  const auto sphere = geometry::icosphere(3);
  const Scene round(sphere.V, sphere.F);
  const StrokeTrace t = round.trace(c, fixtures::line({0, 0}, {150, 0}));
  EXPECT_TRUE(t.clipped_at_silhouette);
  EXPECT_NEAR(t.clipped_at, 100.0, 5.0);
  ASSERT_FALSE(t.crossings.empty());
  for (const EdgeCrossing& x : t.crossings) EXPECT_LT(x.image_point.x(), 100.0);
  EXPECT_GT(t.crossings.back().image_point.x(), 90.0);
}

TEST(TraceStroke, ClipsAStrokeWhereItPassesUnderAnotherPart) {
  // A lower sheet at z = 0 and an upper one at z = 0.5 over its right half.
  const auto a = geometry::grid_mesh(10, 10);
  Vertices V(2 * a.V.rows(), 3);
  Faces F(2 * a.F.rows(), 3);
  V.topRows(a.V.rows()) = a.V;
  V.bottomRows(a.V.rows()) = a.V;
  V.bottomRows(a.V.rows()).col(0).array() += 0.6;
  V.bottomRows(a.V.rows()).col(2).array() += 0.5;
  F.topRows(a.F.rows()) = a.F;
  F.bottomRows(a.F.rows()) = a.F.array() + static_cast<int>(a.V.rows());
  const Scene s(V, F);
  // The lower sheet is hidden from x = 60 pixels on; the upper sheet seen
  // there is another part of the surface, so the stroke ends at 60.
  const StrokeTrace t = s.trace(fixtures::top_camera(100.0), fixtures::line({20, 45}, {90, 45}));
  EXPECT_TRUE(t.clipped_at_silhouette);
  EXPECT_NEAR(t.clipped_at, 40.0, 3.0);  // arc length from x = 20
  ASSERT_FALSE(t.crossings.empty());
  for (const EdgeCrossing& x : t.crossings) {
    EXPECT_LT(x.image_point.x(), 60.0 + 1e-9);
    EXPECT_LT(x.v0, a.V.rows());  // all on the lower sheet
  }
  EXPECT_LT(t.last.point.z(), 0.25);
}

TEST(StrokeConstraints, MinimalRotationMapsFromToTo) {
  const Eigen::Vector3d from = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Vector3d to = Eigen::Vector3d(-2, 0.5, 1).normalized();
  const Eigen::Matrix3d R = minimal_rotation(from, to);
  EXPECT_LT((R * from - to).norm(), 1e-12);
  EXPECT_LT((R * from.cross(to) - from.cross(to)).norm(), 1e-12);  // axis fixed
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT((minimal_rotation(from, from) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LT((minimal_rotation(from, -from) * from + from).norm(), 1e-12);
}

TEST(StrokeConstraints, RotationRootsOfALambertianCosine) {
  const ShadingModel s = fixtures::frontal_light();
  const Eigen::Vector3d n0 = Eigen::Vector3d::UnitZ(), b = Eigen::Vector3d::UnitX();
  const RotationRoots r = rotation_roots(s, n0, b, n0, 0.5);
  EXPECT_TRUE(r.reached_plus);
  EXPECT_TRUE(r.reached_minus);
  EXPECT_NEAR(r.plus, M_PI / 3.0, 1e-9);
  EXPECT_NEAR(r.minus, -M_PI / 3.0, 1e-9);
  // Brightening a normal that already faces the light is impossible.
  const RotationRoots up = rotation_roots(s, n0, b, n0, 1.2);
  EXPECT_FALSE(up.reached_plus);
  EXPECT_NEAR(up.plus, 0.0, 1e-12);
}

TEST(StrokeConstraints, ShadingTargetsRotateAboutTheStrokeTangent) {
  const auto mesh = geometry::grid_mesh(20, 20);
  const Scene s(mesh.V, mesh.F);
  const Camera c = fixtures::top_camera(200.0);
  const ShadingModel shading = fixtures::frontal_light();
  const StrokeTrace t = s.trace(c, fixtures::line({101, 10}, {101, 190}));
  StrokeAttributes attr;
  attr.value = 0.6;
  const StrokeTargets targets = stroke_targets(s.V, s.F, t, c, shading, attr, {});
  ASSERT_EQ(targets.edges.size(), t.crossings.size());
  EXPECT_NE(targets.rotation_sign, 0);
  for (std::size_t k = 0; k < targets.edges.size(); ++k) {
    const EdgeTarget& e = targets.edges[k];
    const EdgeCrossing& x = targets.crossings[k];
    EXPECT_NEAR(e.original_intensity, 1.0, 1e-12);
    EXPECT_NEAR(e.target_intensity, 0.6, 1e-12);
    EXPECT_NEAR(shading.intensity(e.target_normal, Eigen::Vector3d::UnitZ()), 0.6, 1e-9);
    EXPECT_LT((e.tangent - Eigen::Vector3d::UnitY()).norm(), 1e-9);
    EXPECT_NEAR(e.target_normal.dot(e.tangent), 0.0, 1e-12);
    const Eigen::Vector3d edge = (s.V.row(x.v0) - s.V.row(x.v1)).transpose();
    EXPECT_NEAR(e.target_edge.norm(), edge.norm(), 1e-12);
    EXPECT_NEAR(e.target_edge.dot(e.target_normal), 0.0, 1e-12);
  }
  // flip_slope reverses the rotation.
  attr.flip_slope = true;
  const StrokeTargets flipped = stroke_targets(s.V, s.F, t, c, shading, attr, {});
  EXPECT_EQ(flipped.rotation_sign, -targets.rotation_sign);
  EXPECT_NEAR(flipped.edges[0].target_normal.x(), -targets.edges[0].target_normal.x(), 1e-9);
}

TEST(StrokeConstraints, SilhouetteTargetsArePerpendicularToTheView) {
  const auto sphere = geometry::icosphere(4);
  const Scene s(sphere.V, sphere.F);
  const Camera c = fixtures::top_camera(200.0);
  const StrokeTrace t = s.trace(c, fixtures::line({-60, -60}, {60, -40}));
  StrokeAttributes attr;
  attr.kind = StrokeKind::kSilhouette;
  const StrokeTargets targets = stroke_targets(s.V, s.F, t, c, fixtures::frontal_light(), attr, {});
  ASSERT_FALSE(targets.edges.empty());
  for (const EdgeTarget& e : targets.edges) {
    EXPECT_NEAR(e.target_normal.dot(Eigen::Vector3d::UnitZ()), 0.0, 1e-9);
    EXPECT_NEAR(e.target_normal.dot(e.tangent), 0.0, 1e-9);
  }
}

TEST(FindHighlights, SphereHasOnePointHighlightAndAPlaneHasAnArea) {
  const Camera c = fixtures::top_camera(200.0);
  const ShadingModel shading = fixtures::frontal_light();
  const auto sphere = geometry::icosphere(4);
  const Scene round(sphere.V, sphere.F);
  const auto hs = find_highlights(round.V, round.F, round.topology, vertex_intensities(round.V, round.F, c, shading),
                                  round.bvh, c, shading);
  ASSERT_EQ(hs.size(), 1u);
  EXPECT_TRUE(hs[0].is_point);
  EXPECT_LT(hs[0].image_position.norm(), 5.0);
  EXPECT_GT(hs[0].image_radius, 10.0);

  const auto grid = geometry::grid_mesh(10, 10);
  const Scene flat(grid.V, grid.F);
  const auto hf = find_highlights(flat.V, flat.F, flat.topology, vertex_intensities(flat.V, flat.F, c, shading),
                                  flat.bvh, c, shading);
  ASSERT_EQ(hf.size(), 1u);
  EXPECT_FALSE(hf[0].is_point);
  EXPECT_EQ(hf[0].vertices.size(), static_cast<std::size_t>(flat.V.rows()));
}

}  // namespace
}  // namespace depict::shading
