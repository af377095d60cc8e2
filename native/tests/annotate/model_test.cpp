#include "depict/annotate/model.h"

#include <gtest/gtest.h>

#include "annotate_test_helpers.h"
#include "depict/annotate/polyline.h"

namespace depict::annotate {
namespace {

using Kind = AnnotateError::Kind;
using testing::segment;
using testing::thrown_kind;

Primitive cylinder(int id, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double scale) {
  Primitive p;
  p.id = id;
  p.kind = PrimitiveKind::kGeneralizedCylinder;
  p.cylinder.spine = resample_polyline(segment(a, b, 2), 48);
  p.cylinder.scale_handles = {{0.0, scale}, {1.0, scale}};
  p.cylinder.tilt_handles = {{0.0, 0.0}, {1.0, 0.0}};
  p.cylinder.director_handles = {{0.5, 0.0}};
  return p;
}

Primitive ellipsoid(int id, const Eigen::Vector2d& c, double major, double minor) {
  Primitive p;
  p.id = id;
  p.kind = PrimitiveKind::kEllipsoid;
  p.ellipsoid.ellipse.center = c;
  p.ellipsoid.ellipse.major = major;
  p.ellipsoid.ellipse.minor = minor;
  return p;
}

Connection connect(int a, int b, const Points2& curve, FaceSide side = FaceSide::kFront) {
  Connection c;
  c.first = a;
  c.second = b;
  c.curve = curve;
  c.first_side = c.second_side = side;
  return c;
}

Points2 point(double x, double y) {
  Points2 P(1, 2);
  P << x, y;
  return P;
}

// A character-like model: a vertical body (id 1) whose symmetry sheet is the
// plane x = 0 (director toward the viewer), an arm (id 2) to its right
// overlapping it, and a hand (id 3) at the arm's end.
Model body_arm_hand() {
  Model m;
  Primitive body = cylinder(1, {0.0, -0.5}, {0.0, 0.5}, 0.2);
  body.cylinder.director_handles = {{0.5, M_PI / 2}};
  m.primitives = {body, cylinder(2, {0.1, 0.3}, {0.7, 0.3}, 0.06), ellipsoid(3, {0.76, 0.3}, 0.09, 0.07)};
  m.annotations.connections = {connect(2, 1, segment({0.15, 0.27}, {0.15, 0.33}, 5)),
                               connect(3, 2, point(0.7, 0.3))};
  return m;
}

const Part& part_of(const ModelResult& r, int id, int mirror = -1) {
  for (const Part& p : r.parts) {
    if (p.primitive == id && p.mirror == mirror) return p;
  }
  throw std::runtime_error("no part");
}

double depth(const Part& p, const Eigen::Vector2d& xy, FaceSide side = FaceSide::kFront) {
  const SurfaceDepth d(PrimitiveMesh{p.V, p.F});
  const std::optional<double> z = d.at(xy, side);
  if (!z) throw std::runtime_error("off the part");
  return *z;
}

TEST(AnnotateModel, PartsAreClosedManifoldsWithPartIds) {
  const ModelResult r = build_model(body_arm_hand());
  ASSERT_EQ(r.parts.size(), 3u);
  Eigen::Index rows = 0;
  for (std::size_t k = 0; k < r.parts.size(); ++k) {
    const Part& p = r.parts[k];
    EXPECT_TRUE(testing::closed_manifold(p.V, p.F)) << k;
    EXPECT_GT(testing::signed_volume(p.V, p.F), 0.0);
    for (Eigen::Index i = 0; i < p.V.rows(); ++i) EXPECT_EQ(r.vertex_part(rows + i), static_cast<int>(k));
    rows += p.V.rows();
  }
  EXPECT_EQ(r.V.rows(), rows);
  EXPECT_TRUE(testing::closed_manifold(r.V, r.F));  // disjoint closed components
  EXPECT_EQ(r.parts[0].parent, -1);
  EXPECT_EQ(r.parts[1].parent, 0);
  EXPECT_EQ(r.parts[2].parent, 1);
  EXPECT_EQ(r.joints.size(), 2u);
}

TEST(AnnotateModel, ConnectionCurvePassesOverTheIntersection) {
  const ModelResult r = build_model(body_arm_hand());
  const Part &body = part_of(r, 1), &arm = part_of(r, 2);
  EXPECT_GT(arm.translation.z(), 0.0);  // pulled forward onto the body's front
  EXPECT_EQ(arm.translation.head<2>().norm(), 0.0);
  // Depth offset minimises the integral: the residual averages to zero over
  // the curve and changes sign, so the intersection curve crosses under it.
  const Points2 curve = resample_polyline(segment({0.15, 0.27}, {0.15, 0.33}, 5), 32);
  double mean = 0.0, lo = 1e9, hi = -1e9;
  for (Eigen::Index i = 0; i < curve.rows(); ++i) {
    const double g = depth(arm, curve.row(i).transpose()) - depth(body, curve.row(i).transpose());
    mean += g / static_cast<double>(curve.rows());
    lo = std::min(lo, g);
    hi = std::max(hi, g);
  }
  EXPECT_NEAR(mean, 0.0, 1e-9);
  EXPECT_LT(lo, 0.0);
  EXPECT_GT(hi, 0.0);
  // The dragged point (one-point curve) lies exactly on both surfaces, and
  // the walk placed the hand relative to the already moved arm.
  const Part& hand = part_of(r, 3);
  EXPECT_NEAR(depth(hand, {0.7, 0.3}), depth(arm, {0.7, 0.3}), 1e-9);
}

TEST(AnnotateModel, BackFaceConnection) {
  Model m = body_arm_hand();
  m.annotations.connections[0] = connect(2, 1, point(0.15, 0.3), FaceSide::kBack);
  const ModelResult r = build_model(m);
  EXPECT_NEAR(depth(part_of(r, 2), {0.15, 0.3}, FaceSide::kBack),
              depth(part_of(r, 1), {0.15, 0.3}, FaceSide::kBack), 1e-9);
  EXPECT_LT(part_of(r, 2).translation.z(), 0.0);  // behind
}

TEST(AnnotateModel, BadGraphsAndReferences) {
  Model cyc = body_arm_hand();
  cyc.annotations.connections.push_back(connect(1, 3, point(0.0, 0.3)));
  EXPECT_EQ(thrown_kind([&] { build_model(cyc); }), Kind::kCyclicConnections);
  Model self = body_arm_hand();
  self.annotations.connections.push_back(connect(2, 2, point(0.2, 0.3)));
  EXPECT_EQ(thrown_kind([&] { build_model(self); }), Kind::kCyclicConnections);
  Model missing = body_arm_hand();
  missing.annotations.connections.push_back(connect(2, 99, point(0.2, 0.3)));
  EXPECT_EQ(thrown_kind([&] { build_model(missing); }), Kind::kMissingPrimitive);
  Model missing_length = body_arm_hand();
  missing_length.annotations.same_length.push_back({{2, 42}});
  EXPECT_EQ(thrown_kind([&] { validate_model(missing_length); }), Kind::kMissingPrimitive);
  Model missing_mirror = body_arm_hand();
  missing_mirror.annotations.mirrors.push_back({7, 2});
  EXPECT_EQ(thrown_kind([&] { build_model(missing_mirror); }), Kind::kMissingPrimitive);
  Model dup = body_arm_hand();
  dup.primitives[2].id = 2;
  EXPECT_EQ(thrown_kind([&] { build_model(dup); }), Kind::kDuplicatePrimitiveId);
  Model outside = body_arm_hand();
  outside.annotations.connections[0].curve = point(3.0, 3.0);
  EXPECT_EQ(thrown_kind([&] { build_model(outside); }), Kind::kConnectionOutsideOverlap);
  try {
    build_model(missing);
  } catch (const AnnotateError& e) {
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos);
  }
}

TEST(AnnotateModel, SameLengthEqualisesThreeDLengthsAndAttachedPartsFollow) {
  Model m = body_arm_hand();
  Primitive left = cylinder(4, {-0.1, 0.3}, {-0.45, 0.1}, 0.06);
  left.cylinder.tilt_handles = {{0.0, 0.5}, {1.0, 0.2}};
  m.primitives.push_back(left);
  m.primitives.push_back(ellipsoid(5, {0.0, -0.7}, 0.25, 0.1));
  m.annotations.connections.push_back(connect(4, 1, point(-0.12, 0.29)));
  m.annotations.connections.push_back(connect(5, 1, point(0.0, -0.65)));
  const ModelResult before = build_model(m);
  m.annotations.same_length.push_back({{2, 4, 5}});
  const ModelResult after = build_model(m);
  const double L2 = part_of(after, 2).length, L4 = part_of(after, 4).length, L5 = part_of(after, 5).length;
  EXPECT_NEAR(L2, L4, 1e-6);
  EXPECT_NEAR(L2, L5, 1e-6);
  EXPECT_NEAR(L2, (part_of(before, 2).length + part_of(before, 4).length + part_of(before, 5).length) / 3, 1e-12);
  EXPECT_NEAR(polyline_length(part_of(after, 4).spine.leftCols<2>()) / part_of(after, 4).length,
              polyline_length(part_of(before, 4).spine.leftCols<2>()) / part_of(before, 4).length, 1e-12);
  double spine_length = 0.0;
  const Vertices& s4 = part_of(after, 4).spine;
  for (Eigen::Index i = 1; i < s4.rows(); ++i) spine_length += (s4.row(i) - s4.row(i - 1)).norm();
  EXPECT_NEAR(spine_length, L2, 1e-12);
  // The arm scales about its attachment origin (its start, near the body)
  // and the hand at its end moves with the end.
  const Part &arm_b = part_of(before, 2), &arm_a = part_of(after, 2);
  EXPECT_LT((arm_a.spine.row(0) - arm_b.spine.row(0)).norm(), 1e-12);
  const auto hand_offset = [](const ModelResult& r) {
    const Part &hand = part_of(r, 3), &arm = part_of(r, 2);
    return Eigen::Vector3d(0.5 * (hand.spine.row(0) + hand.spine.row(1)) - arm.spine.row(arm.spine.rows() - 1));
  };
  EXPECT_LT((hand_offset(after) - hand_offset(before)).norm(), 1e-12);
}

TEST(AnnotateModel, MirrorIsAnExactReflection) {
  Model m = body_arm_hand();
  m.annotations.mirrors.push_back({1, 2});  // the arm and its hand, across the body's sheet
  const ModelResult r = build_model(m);
  ASSERT_EQ(r.parts.size(), 5u);
  ASSERT_EQ(r.mirror_planes.size(), 1u);
  const Plane& plane = r.mirror_planes[0];
  EXPECT_NEAR(std::abs(plane.normal.x()), 1.0, 1e-9);  // the sheet is x = 0
  EXPECT_NEAR(plane.point.x(), 0.0, 1e-9);
  for (int id : {2, 3}) {
    const Part &orig = part_of(r, id), &copy = part_of(r, id, 0);
    EXPECT_LT((copy.V - reflect_across(orig.V, plane)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((copy.V.col(0) + orig.V.col(0)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((copy.V.rightCols<2>() - orig.V.rightCols<2>()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_GT(testing::signed_volume(copy.V, copy.F), 0.0);  // still outward
    EXPECT_TRUE(testing::closed_manifold(copy.V, copy.F));
  }
  EXPECT_EQ(r.parts[3].parent, 0);  // the copied arm hangs from the body
  EXPECT_EQ(r.parts[4].parent, 3);  // the copied hand from the copied arm
  EXPECT_EQ(r.joints.size(), 4u);
}

TEST(AnnotateModel, AlignmentPutsAttachmentOriginsOnTheSheet) {
  Model m = body_arm_hand();
  m.annotations.alignments.push_back({1, {2}});
  const ModelResult r = build_model(m);
  // The arm's attachment origin (its start) is translated onto the plane x = 0,
  // and the hand follows.
  const Part &arm = part_of(r, 2), &hand = part_of(r, 3);
  EXPECT_NEAR(arm.spine(0, 0), 0.0, 1e-9);
  EXPECT_LT((hand.translation.head<2>() - arm.translation.head<2>()).norm(), 1e-12);
  // With the default sheet (the image plane) the alignment is in depth.
  Model d = body_arm_hand();
  d.primitives[0].cylinder.director_handles = {{0.5, 0.0}};
  d.annotations.alignments.push_back({1, {2}});
  const ModelResult rd = build_model(d);
  EXPECT_NEAR(part_of(rd, 2).spine(0, 2), part_of(rd, 1).spine(0, 2), 1e-9);
}

TEST(AnnotateModel, AlignmentOfTwoMakesTheirOriginsMirrorImages) {
  Model m = body_arm_hand();
  m.primitives.push_back(cylinder(4, {-0.12, 0.25}, {-0.6, 0.35}, 0.06));
  m.annotations.connections.push_back(connect(4, 1, point(-0.14, 0.26)));
  m.annotations.alignments.push_back({1, {2, 4}});
  const ModelResult r = build_model(m);
  const Eigen::Vector3d a = part_of(r, 2).spine.row(0), b = part_of(r, 4).spine.row(0);
  EXPECT_NEAR(a.x(), -b.x(), 1e-9);
  EXPECT_NEAR(a.y(), b.y(), 1e-9);
  EXPECT_NEAR(a.z(), b.z(), 1e-9);
}

TEST(AnnotateModel, SameScaleAndSameTiltAverage) {
  Model m = body_arm_hand();
  m.primitives[1].cylinder.tilt_handles = {{0.0, 0.4}, {1.0, 0.4}};
  Primitive other = cylinder(4, {-0.1, 0.3}, {-0.5, 0.3}, 0.06);
  other.cylinder.tilt_handles = {{0.0, -0.2}, {1.0, -0.2}};
  m.primitives.push_back(other);
  m.annotations.connections.push_back(connect(4, 1, point(-0.12, 0.3)));
  m.annotations.same_scale.push_back({{{1, 0.5}, {2, 0.0}}});
  m.annotations.same_tilt.push_back({{{2, 0.0}, {4, 0.0}}});
  const ModelResult r = build_model(m);
  const Part &body = part_of(r, 1), &arm = part_of(r, 2), &left = part_of(r, 4);
  EXPECT_NEAR(body.scale(24), 0.13, 2e-3);  // t = 0.5 falls between samples 23 and 24
  EXPECT_NEAR(arm.scale(0), 0.13, 1e-12);
  EXPECT_NEAR(arm.tilt(0), 0.3, 1e-9);
  EXPECT_NEAR(left.tilt(0), -0.3, 1e-9);
}

TEST(AnnotateModel, BuilderReusesUnchangedPrimitives) {
  Model m = body_arm_hand();
  Primitive left = cylinder(4, {-0.1, 0.3}, {-0.45, 0.1}, 0.06);
  m.primitives.push_back(left);
  m.annotations.connections.push_back(connect(4, 1, point(-0.12, 0.29)));
  m.annotations.same_length.push_back({{2, 4}});
  ModelBuilder builder;
  const ModelResult first = builder.build(m);
  EXPECT_EQ(builder.surfaces_generated(), 4 + 2);  // four primitives, two re-scaled limbs
  EXPECT_EQ(builder.cached_primitives(), 4);
  const ModelResult again = builder.build(m);
  EXPECT_EQ(builder.surfaces_generated(), 0);
  EXPECT_LT((again.V - first.V).cwiseAbs().maxCoeff(), 1e-12);
  // Moving the body (a root) only translates the rest: one new surface.
  m.primitives[0].cylinder.spine.col(0).array() += 0.01;
  const ModelResult moved = builder.build(m);
  EXPECT_EQ(builder.surfaces_generated(), 1);
  const ModelResult fresh = build_model(m);
  EXPECT_LT((moved.V - fresh.V).cwiseAbs().maxCoeff(), 1e-12);
  // Tilting a limb changes its length: it and its same-length partner are re-scaled.
  m.primitives[3].cylinder.tilt_handles = {{0.0, 0.3}, {1.0, 0.3}};
  const ModelResult tilted = builder.build(m);
  EXPECT_EQ(builder.surfaces_generated(), 1 + 2);
  EXPECT_LT((tilted.V - build_model(m).V).cwiseAbs().maxCoeff(), 1e-12);
  // A failing build keeps the cache.
  Model bad = m;
  bad.annotations.mirrors.push_back({1, 99});
  EXPECT_THROW(builder.build(bad), AnnotateError);
  builder.build(m);
  EXPECT_EQ(builder.surfaces_generated(), 0);
}

}  // namespace
}  // namespace depict::annotate
