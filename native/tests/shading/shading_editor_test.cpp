// Tests for depict/shading/shading_editor.h: the properties of thesis ch.2
// that a whole stroke must have.
#include "depict/shading/shading_editor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include <Eigen/Geometry>

#include "depict/geometry/normals.h"
#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/shading/stroke_error.h"
#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

using geometry::Faces;
using geometry::Normals;
using geometry::Vertices;

bool same_bits(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

// Shaded intensity at each crossing point of the result, and its relative
// error against that crossing's target. Smooth shading interpolates vertex
// normals, as the viewport draws the mesh; flat shading uses the normal of
// the crossed edge (the mean of its two faces), which is what the stroke
// constrains. Crossings within `margin` pixels of either end of the curve's
// part on the mesh are skipped.
enum class Shading { kSmooth, kFlat };
std::vector<double> relative_errors_along_curve(const StrokeResult& r, const Camera& c, const ShadingModel& s,
                                                Shading mode = Shading::kSmooth, double margin = 0.0) {
  const Normals N = geometry::vertex_normals(r.V, r.F);
  const Normals FN = geometry::face_normals(r.V, r.F);
  std::vector<double> err;
  if (r.targets.crossings.empty()) return err;
  const double first = r.targets.crossings.front().arc_length, last = r.targets.crossings.back().arc_length;
  for (std::size_t k = 0; k < r.targets.crossings.size(); ++k) {
    const EdgeCrossing& x = r.targets.crossings[k];
    if (x.arc_length < first + margin || x.arc_length > last - margin) continue;
    const Eigen::Vector3d p = x.a * r.V.row(x.v0) + (1 - x.a) * r.V.row(x.v1);
    const Eigen::Vector3d n = mode == Shading::kSmooth
                                  ? Eigen::Vector3d((x.a * N.row(x.v0) + (1 - x.a) * N.row(x.v1)).normalized())
                                  : Eigen::Vector3d((FN.row(x.face_from) + FN.row(x.face_to)).normalized());
    const double I = s.intensity(n, -c.view_direction(p));
    const double target = r.targets.edges[k].target_intensity;
    err.push_back(std::abs(I - target) / target);
  }
  return err;
}

double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}


StrokeError::Kind error_kind(const std::function<void()>& f) {
  try {
    f();
  } catch (const StrokeError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "expected a StrokeError";
  return StrokeError::Kind::kSolverFailure;
}

// Fig. 2.2: a flat unit square seen from above at 400 pixels per unit
// (10-pixel cells), light and view coinciding, a vertical darkening stroke
// down the middle.
struct FlatPatch {
  geometry::MeshData mesh = geometry::grid_mesh(40, 40);
  Camera camera = fixtures::top_camera(400.0);
  ShadingModel shading = fixtures::frontal_light();
  Curve2 stroke = fixtures::line({205, -20}, {205, 420});
  StrokeAttributes attributes;
  FlatPatch() {
    attributes.width = 40.0;
    // Fig. 2.2's three areas of constant shading are the hard-stroke limit.
    attributes.softness = 0.0;
    attributes.value = 0.7;
  }
  // True for x within the crease band of a boundary of the vertical stroke
  // (the dips of h, widened by a refined edge): there a hard stroke's
  // surface bends sharply and its triangles twist to follow the crease.
  bool in_crease(const StrokeResult& r, double x) const {
    const double d = std::abs(std::abs(x * camera.scale - 205.0) - r.profile.width / 2.0);
    return d < r.profile.d + 5.0;
  }
  std::vector<bool> frozen_where(const std::function<bool(double x)>& f) const {
    std::vector<bool> frozen(mesh.V.rows());
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) frozen[v] = f(mesh.V(v, 0));
    return frozen;
  }
};

TEST(ShadingEditorFig22, DarkeningStrokeRotatesNormalsAboutTheStrokeDirection) {
  FlatPatch s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  editor.set_frozen(s.frozen_where([](double x) { return x < 0.1; }));  // one side fixed
  const StrokeResult r = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  const auto in_crease = [&](const StrokeResult& result, double x) { return s.in_crease(result, x); };
  const Normals N = geometry::face_normals(r.V, r.F);
  const double expect = std::sqrt(1.0 - 0.7 * 0.7);  // sin(acos(0.7))
  int core = 0;
  std::vector<double> off_plane;  // |n_y|
  for (Eigen::Index f = 0; f < r.F.rows(); ++f) {
    // Every normal stays in the planes perpendicular to the stroke (y),
    // away from the ends of the strip at the patch's free boundary (where
    // the unrefined boundary row meets refined faces).
    const double cy = (r.V(r.F(f, 0), 1) + r.V(r.F(f, 1), 1) + r.V(r.F(f, 2), 1)) / 3.0;
    if (cy < 0.1 || cy > 0.9) continue;
    const double cx = (r.V(r.F(f, 0), 0) + r.V(r.F(f, 1), 0) + r.V(r.F(f, 2), 0)) / 3.0;
    if (!in_crease(r, cx)) off_plane.push_back(std::abs(N(f, 1)));
    if (std::abs(cx * 400.0 - 205.0) < 3.0) {
      ++core;
      // Rotated about y towards acos(0.7); the surface next to the base
      // curve still bends (exact on the crossed edges, checked below).
      EXPECT_GT(std::abs(N(f, 0)), 0.75 * expect) << "face " << f;
      EXPECT_LT(std::abs(N(f, 0)), expect + 0.02) << "face " << f;
    }
  }
  EXPECT_GT(core, 40);
  for (const EdgeCrossing& x : r.targets.crossings) {
    const double y = x.point.y();
    if (y < 0.1 || y > 0.9) continue;
    EXPECT_NEAR(std::abs(N(x.face_from, 0)), expect, 1e-3);
    EXPECT_NEAR(std::abs(N(x.face_from, 1)), 0.0, 1e-3);
  }
  EXPECT_LT(percentile(off_plane, 0.95), 1e-2);  // within 0.6 degrees
  EXPECT_LT(max_of(off_plane), 0.05);
}

TEST(ShadingEditorFig22, IntensityAlongTheBaseCurveIsWithinTwoPercentInBothModes) {
  for (const BlendMode mode : {BlendMode::kMultiply, BlendMode::kReplace}) {
    FlatPatch s;
    s.attributes.mode = mode;
    s.attributes.value = mode == BlendMode::kMultiply ? 0.7 : 0.5;
    ShadingEditor editor(s.mesh.V, s.mesh.F);
    editor.set_frozen(s.frozen_where([](double x) { return x < 0.1; }));
    const StrokeResult r = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
    ASSERT_GT(r.targets.crossings.size(), 40u);
    for (const EdgeTarget& e : r.targets.edges) {
      EXPECT_NEAR(e.target_intensity, mode == BlendMode::kMultiply ? 0.7 : 0.5, 1e-12);
    }
    const char* name = mode == BlendMode::kMultiply ? "multiply" : "replace";
    // Away from the ends at the patch's free boundary. The constrained
    // edges' normals give exactly the target; smooth shading averages a
    // ring of faces around them, and the surface bends next to the base
    // curve, so it is within 3%.
    EXPECT_LT(max_of(relative_errors_along_curve(r, s.camera, s.shading, Shading::kFlat, 40.0)), 1e-3) << name;
    EXPECT_LT(max_of(relative_errors_along_curve(r, s.camera, s.shading, Shading::kSmooth, 40.0)), 0.03) << name;
  }
}

TEST(ShadingEditorFig22, SoftStrokesMatchTheirTargetOnTheConstrainedEdges) {
  // A soft stroke lets the surface bend inside the stroke too (the weighted
  // Laplacian spreads curvature where h = 1); the base curve still gets its
  // intensity, and smooth shading follows because refinement makes the ring
  // it averages small (without refining under the base curve: ~6%).
  FlatPatch s;
  s.attributes.softness = 0.5;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  editor.set_frozen(s.frozen_where([](double x) { return x < 0.1; }));
  const StrokeResult r = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  EXPECT_LT(max_of(relative_errors_along_curve(r, s.camera, s.shading, Shading::kFlat, 40.0)), 1e-3);
  EXPECT_LT(max_of(relative_errors_along_curve(r, s.camera, s.shading, Shading::kSmooth, 40.0)), 0.03);
}

TEST(ShadingEditorFig22, BothSidesFixedGivesTheLeastSquaresRotation) {
  FlatPatch s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  const auto frozen = s.frozen_where([](double x) { return x < 0.1 || x > 0.9; });
  editor.set_frozen(frozen);
  const StrokeResult r = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  // The target cannot be matched everywhere, but the normals still rotate
  // about the stroke direction only, and the base curve gets its intensity.
  const Normals N = geometry::face_normals(r.V, r.F);
  std::vector<double> off_plane;
  for (Eigen::Index f = 0; f < r.F.rows(); ++f) {
    const double cy = (r.V(r.F(f, 0), 1) + r.V(r.F(f, 1), 1) + r.V(r.F(f, 2), 1)) / 3.0;
    const double cx = (r.V(r.F(f, 0), 0) + r.V(r.F(f, 1), 0) + r.V(r.F(f, 2), 0)) / 3.0;
    if (cy > 0.1 && cy < 0.9 && !s.in_crease(r, cx)) off_plane.push_back(std::abs(N(f, 1)));
  }
  EXPECT_LT(percentile(off_plane, 0.95), 1e-2);
  EXPECT_LT(max_of(off_plane), 0.05);
  EXPECT_LT(max_of(relative_errors_along_curve(r, s.camera, s.shading, Shading::kFlat, 40.0)), 1e-3);
  EXPECT_LT(max_of(relative_errors_along_curve(r, s.camera, s.shading, Shading::kSmooth, 40.0)), 0.03);
  // The surface rises on one side of the stroke and falls back on the
  // other: both frozen sides stay exactly where they were.
  for (Eigen::Index v = 0; v < s.mesh.V.rows(); ++v) {
    if (frozen[v]) {
      EXPECT_TRUE(same_bits(r.V.row(v), s.mesh.V.row(v)));
    }
  }
  double lowest = 0.0, highest = 0.0;
  for (Eigen::Index v = 0; v < r.V.rows(); ++v) {
    lowest = std::min(lowest, r.V(v, 2));
    highest = std::max(highest, r.V(v, 2));
  }
  EXPECT_GT(highest - lowest, 0.01);
}

TEST(ShadingEditorFig22, SlopeFlipReversesTheRotation) {
  FlatPatch s;
  double nx[2];
  for (int flip = 0; flip < 2; ++flip) {
    s.attributes.flip_slope = flip == 1;
    ShadingEditor editor(s.mesh.V, s.mesh.F);
    editor.set_frozen(s.frozen_where([](double x) { return x < 0.1; }));
    const StrokeResult r = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
    const EdgeCrossing& x = r.targets.crossings[r.targets.crossings.size() / 2];
    const Normals N = geometry::face_normals(r.V, r.F);
    nx[flip] = N(x.face_from, 0);
    EXPECT_LT(max_of(relative_errors_along_curve(r, s.camera, s.shading, Shading::kFlat, 40.0)), 1e-3);
  }
  EXPECT_GT(std::abs(nx[0]), 0.5);
  EXPECT_LT(nx[0] * nx[1], 0.0);
}

TEST(ShadingEditor, VerticesOutsideTheRegionAndFrozenVerticesAreBitForBitUnchanged) {
  FlatPatch s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  const auto frozen = s.frozen_where([](double x) { return x > 0.45 && x < 0.5; });
  editor.set_frozen(frozen);
  StrokeOptions options;
  options.region.radius = 80.0;
  const StrokeResult r = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading, options);
  std::vector<bool> in(r.V.rows(), false);
  for (int v : r.roi) in[v] = true;
  int outside = 0, moved = 0;
  for (Eigen::Index v = 0; v < s.mesh.V.rows(); ++v) {
    if (frozen[v]) {
      EXPECT_FALSE(in[v]);
    }
    if (!in[v]) {
      ++outside;
      EXPECT_TRUE(same_bits(r.V.row(v), s.mesh.V.row(v))) << "vertex " << v;
    } else if ((r.V.row(v) - s.mesh.V.row(v)).norm() > 1e-5) {
      ++moved;
    }
  }
  EXPECT_GT(outside, 500);
  EXPECT_GT(moved, 100);
  EXPECT_EQ(editor.vertices(), r.V);
}

TEST(ShadingEditor, NoTriangleDegenerates) {
  FlatPatch s;
  s.attributes.softness = 0.0;  // a hard crease, the hardest case
  s.attributes.value = 0.4;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  editor.set_frozen(s.frozen_where([](double x) { return x < 0.1; }));
  const StrokeResult r = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  EXPECT_GT(fixtures::min_angle_degrees(r.V, r.F), 5.0);
  EXPECT_NO_THROW(geometry::validate_mesh(r.V, r.F, 1e-6));
}

TEST(ShadingEditor, RefinesUnderTheStrokeBoundaryToTheThreshold) {
  const auto mesh = geometry::grid_mesh(20, 20);  // 20-pixel cells
  ShadingEditor editor(mesh.V, mesh.F);
  StrokeAttributes a;
  a.width = 30.0;
  a.value = 0.8;
  StrokeOptions options;
  options.refinement.max_edge_pixels = 4.0;
  const Camera c = fixtures::top_camera(400.0);
  const Curve2 curve = fixtures::line({150, 110}, {250, 290});
  const StrokeResult r = editor.apply_stroke(curve, a, c, fixtures::frontal_light(), options);
  ASSERT_TRUE(r.refinement.changed());
  EXPECT_GT(r.V.rows(), mesh.V.rows());
  EXPECT_LE(r.refinement.max_edge_pixels_after, 4.0);
  EXPECT_EQ(editor.faces().rows(), r.F.rows());
  // Measured on the original base curve: new vertices moved only slightly.
  const BoundaryEdges after = boundary_edge_pixels(r.refinement.V, r.refinement.F, geometry::MeshTopology(r.refinement.V.rows(), r.refinement.F),
                                                   c, r.base_curve, a.width);
  EXPECT_LE(after.max, 4.0);
}

// A 30 x 30 grid (20-pixel cells) whose faces left of x = 0.5 have label 0
// and the others label 1, and a refined stroke across that border.
struct BorderStroke {
  geometry::MeshData mesh = geometry::grid_mesh(30, 30);
  std::vector<int> labels;
  Camera camera = fixtures::top_camera(600.0);
  StrokeAttributes attributes;
  Curve2 curve = fixtures::line({200, 290}, {400, 310});
  BorderStroke() {
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) labels.push_back(centroid_x(mesh.V, mesh.F, f) < 0.5 ? 0 : 1);
    attributes.width = 40.0;
    attributes.value = 0.8;
  }
  static double centroid_x(const Vertices& V, const Faces& F, Eigen::Index f) {
    return (V(F(f, 0), 0) + V(F(f, 1), 0) + V(F(f, 2), 0)) / 3.0;
  }
  // Faces whose label (their parent's) is not the side of x = 0.5 they lie
  // on, measured on the refined mesh before the solve moved it.
  int faces_across_the_border(const StrokeResult& r) const {
    int count = 0;
    for (Eigen::Index f = 0; f < r.F.rows(); ++f) {
      const int parent = r.refinement.changed() ? r.refinement.face_parent[f] : static_cast<int>(f);
      const double cx = centroid_x(r.refinement.changed() ? r.refinement.V : r.V, r.F, f);
      if ((cx < 0.5 ? 0 : 1) != labels[static_cast<std::size_t>(parent)]) ++count;
    }
    return count;
  }
};

TEST(ShadingEditor, RefinementKeepsLabelBordersAndLockedEdges) {
  const BorderStroke s;
  // Without labels refinement flips edges of the border (so the check below can fail).
  {
    ShadingEditor editor(s.mesh.V, s.mesh.F);
    const StrokeResult r = editor.apply_stroke(s.curve, s.attributes, s.camera, fixtures::frontal_light());
    ASSERT_TRUE(r.refinement.changed());
    EXPECT_GT(s.faces_across_the_border(r), 0);
  }
  // With them the border stays a chain of old edges.
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  StrokeOptions options;
  options.face_labels = s.labels;
  const StrokeResult r = editor.apply_stroke(s.curve, s.attributes, s.camera, fixtures::frontal_light(), options);
  ASSERT_TRUE(r.refinement.changed());
  EXPECT_EQ(s.faces_across_the_border(r), 0);

  // Locked edges: the horizontal grid edges at y = 0.5 under the stroke stay edges.
  std::vector<std::pair<int, int>> locked;
  for (int i = 0; i < 30; ++i) locked.emplace_back(i + 15 * 31, i + 1 + 15 * 31);
  StrokeOptions lock;
  lock.locked_edges.resize(static_cast<Eigen::Index>(locked.size()), 2);
  for (std::size_t k = 0; k < locked.size(); ++k) lock.locked_edges.row(static_cast<Eigen::Index>(k)) << locked[k].first, locked[k].second;
  const auto edges_kept = [&](const Faces& F) {
    int kept = 0;
    for (const auto& [a, b] : locked) {
      bool found = false;
      for (Eigen::Index f = 0; f < F.rows() && !found; ++f) {
        for (int k = 0; k < 3; ++k) {
          const int u = F(f, k), v = F(f, (k + 1) % 3);
          found = found || (u == a && v == b) || (u == b && v == a);
        }
      }
      kept += found ? 1 : 0;
    }
    return kept;
  };
  ShadingEditor unlocked(s.mesh.V, s.mesh.F);
  const StrokeResult free_r = unlocked.apply_stroke(s.curve, s.attributes, s.camera, fixtures::frontal_light());
  EXPECT_LT(edges_kept(free_r.F), static_cast<int>(locked.size()));
  ShadingEditor locked_editor(s.mesh.V, s.mesh.F);
  const StrokeResult locked_r = locked_editor.apply_stroke(s.curve, s.attributes, s.camera, fixtures::frontal_light(), lock);
  ASSERT_TRUE(locked_r.refinement.changed());
  EXPECT_EQ(edges_kept(locked_r.F), static_cast<int>(locked.size()));

  // Wrong sizes are refused before anything changes.
  StrokeOptions bad;
  bad.face_labels = {0, 1};
  EXPECT_THROW(editor.apply_stroke(s.curve, s.attributes, s.camera, fixtures::frontal_light(), bad),
               std::invalid_argument);
  bad.face_labels.clear();
  bad.locked_edges.resize(1, 2);
  bad.locked_edges << 0, 1 << 20;
  EXPECT_THROW(editor.apply_stroke(s.curve, s.attributes, s.camera, fixtures::frontal_light(), bad),
               std::invalid_argument);
  EXPECT_EQ(editor.stroke_count(), 1);
}

// A 20 x 20 grid at 20 pixels per cell after one refined stroke.
struct RefinedGrid {
  geometry::MeshData mesh = geometry::grid_mesh(20, 20);
  Camera camera = fixtures::top_camera(400.0);
  StrokeAttributes attributes = [] {
    StrokeAttributes a;
    a.width = 30.0;
    a.value = 0.8;
    return a;
  }();
  ShadingEditor editor{mesh.V, mesh.F};
  StrokeResult first = editor.apply_stroke(fixtures::line({150, 110}, {250, 290}), attributes, camera,
                                           fixtures::frontal_light());

  // Two strokes, across the refined band and along it (refining it again),
  // give the same meshes in `editor` and in `other`.
  void expect_same_strokes(ShadingEditor& other) {
    for (const Curve2& stroke : {fixtures::line({100, 220}, {300, 180}), fixtures::line({160, 100}, {260, 280})}) {
      const StrokeResult x = editor.apply_stroke(stroke, attributes, camera, fixtures::frontal_light());
      const StrokeResult y = other.apply_stroke(stroke, attributes, camera, fixtures::frontal_light());
      ASSERT_EQ(x.F, y.F);
      EXPECT_EQ(x.targets.crossings.size(), y.targets.crossings.size());
      EXPECT_EQ(x.V, y.V);
    }
  }
};

TEST(ShadingEditor, StrokesAfterARefinedStrokeMatchAFreshSessionOnItsResult) {
  // After refinement the session answers ray queries from the tree of the
  // mesh before it plus a tree over the rewritten faces; a fresh session
  // builds one tree over the refined mesh. Both must give the same strokes.
  RefinedGrid g;
  ASSERT_TRUE(g.first.refinement.changed());
  ShadingEditor fresh(g.first.V, g.first.F);
  g.expect_same_strokes(fresh);
}

TEST(ShadingEditor, SetMeshGivesTheStrokesOfAFreshSessionOnThatMesh) {
  // What the add-on does between strokes: its mesh holds the result rounded
  // to float32, in its own face order, and it hands that back to the kept
  // session instead of opening a new one.
  RefinedGrid g;
  ASSERT_TRUE(g.first.refinement.changed());
  const Vertices V = g.first.V.cast<float>().cast<double>();
  Faces F(g.first.F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) F.row(f) = g.first.F.row((7 * f + 3) % F.rows());  // 7 coprime to #F
  ASSERT_NE(F.rows() % 7, 0);
  std::vector<bool> frozen(static_cast<std::size_t>(V.rows()), false);
  for (Eigen::Index v = 0; v < V.rows(); ++v) frozen[static_cast<std::size_t>(v)] = V(v, 0) < 0.2;

  g.editor.set_mesh(V, F);
  EXPECT_EQ(g.editor.vertices(), V);
  EXPECT_EQ(g.editor.faces(), F);
  EXPECT_EQ(g.editor.stroke_count(), 0);
  EXPECT_TRUE(g.editor.frozen().empty());
  EXPECT_FALSE(g.editor.undo());
  EXPECT_THROW(g.editor.resolve_last(g.attributes), std::logic_error);
  g.editor.set_frozen(frozen);
  ShadingEditor fresh(V, F);
  fresh.set_frozen(frozen);
  g.expect_same_strokes(fresh);
  EXPECT_EQ(g.editor.vertices(), fresh.vertices());
}

TEST(ShadingEditor, SetVerticesGivesTheStrokesOfAFreshSessionOnThatMesh) {
  // The add-on's shortcut when it wrote the last stroke's faces itself: only
  // the positions, rounded to float32, go back to the kept session.
  RefinedGrid g;
  ASSERT_TRUE(g.first.refinement.changed());
  const Vertices V = g.first.V.cast<float>().cast<double>();
  g.editor.set_vertices(V);
  EXPECT_EQ(g.editor.vertices(), V);
  EXPECT_EQ(g.editor.faces(), g.first.F);
  EXPECT_EQ(g.editor.stroke_count(), 0);
  EXPECT_THROW(g.editor.resolve_last(g.attributes), std::logic_error);
  ShadingEditor fresh(V, g.first.F);
  g.expect_same_strokes(fresh);
  EXPECT_EQ(g.editor.vertices(), fresh.vertices());
}

TEST(ShadingEditor, SetVerticesRejectsBadPositionsAndKeepsItsOwn) {
  FlatPatch s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  const StrokeResult first = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  Vertices V = first.V;
  EXPECT_THROW(editor.set_vertices(V.topRows(V.rows() - 1)), std::invalid_argument);
  V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(editor.set_vertices(V), geometry::MeshError);
  EXPECT_EQ(editor.vertices(), first.V);
  EXPECT_EQ(editor.stroke_count(), 1);
}

TEST(ShadingEditor, SetMeshRejectsABadMeshAndKeepsItsOwn) {
  FlatPatch s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  const StrokeResult first = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  Faces F = first.F;
  F.row(1) = F.row(0);  // the same face twice: not manifold
  EXPECT_THROW(editor.set_mesh(first.V, F), geometry::MeshError);
  EXPECT_EQ(editor.faces(), first.F);
  EXPECT_EQ(editor.stroke_count(), 1);
  EXPECT_TRUE(editor.undo());
  EXPECT_EQ(editor.vertices(), s.mesh.V);
}

// The unit sphere seen from above at 200 pixels per unit, light = view: one
// point highlight at the image centre.
struct Sphere {
  geometry::MeshData mesh = geometry::icosphere(5);
  Camera camera = fixtures::top_camera(200.0);
  ShadingModel shading = fixtures::frontal_light();
};

TEST(ShadingEditorHighlights, DarkeningStrokeStopsBeforeAPointHighlight) {
  Sphere s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  StrokeAttributes a;
  a.width = 16.0;
  a.value = 0.8;
  const StrokeResult r = editor.apply_stroke(fixtures::line({-120, 8}, {120, 8}), a, s.camera, s.shading);
  EXPECT_TRUE(r.targets.terminated_at_highlight);
  ASSERT_FALSE(r.targets.crossings.empty());
  for (const EdgeCrossing& x : r.targets.crossings) EXPECT_LT(x.image_point.x(), -a.width / 2.0);
  // The highlight is still there.
  const Eigen::VectorXd I = vertex_intensities(r.V, r.F, s.camera, s.shading);
  EXPECT_GT(I.maxCoeff(), 0.999);
}

TEST(ShadingEditorHighlights, StrokeStartingOnAHighlightStartsPastIt) {
  Sphere s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  StrokeAttributes a;
  a.width = 16.0;
  a.value = 0.8;
  const StrokeResult r = editor.apply_stroke(fixtures::line({2, 2}, {120, 2}), a, s.camera, s.shading);
  EXPECT_TRUE(r.targets.started_past_highlight);
  EXPECT_FALSE(r.targets.terminated_at_highlight);
  ASSERT_FALSE(r.targets.crossings.empty());
  // Nothing within the highlight's core (cos > 0.9875: 31 pixels).
  for (const EdgeCrossing& x : r.targets.crossings) EXPECT_GT(x.image_point.norm(), 25.0);
  EXPECT_NEAR(r.base_curve(0, 0), r.targets.started_at + 2.0, 3.0);
  const Eigen::VectorXd I = vertex_intensities(r.V, r.F, s.camera, s.shading);
  EXPECT_GT(I.maxCoeff(), 0.999);
  // A brightening stroke there is not cut.
  a.value = 1.2;
  const StrokeResult b = editor.apply_stroke(fixtures::line({2, 2}, {120, 2}), a, s.camera, s.shading);
  EXPECT_FALSE(b.targets.started_past_highlight);
}

// The highlight tests' surface: a Gaussian bump (height 0.2, sigma 0.12)
// in the middle of a 60 x 60 grid on the unit square.
geometry::MeshData gaussian_bump() {
  auto mesh = geometry::grid_mesh(60, 60);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const double dx = mesh.V(v, 0) - 0.5, dy = mesh.V(v, 1) - 0.5;
    mesh.V(v, 2) = 0.2 * std::exp(-(dx * dx + dy * dy) / (2 * 0.12 * 0.12));
  }
  return mesh;
}

TEST(ShadingEditorHighlights, HighlightMotionMovesTheHighlightToTheStrokeEnd) {
  // A smooth bump on a plane; light slightly off the view so that only the
  // bump has a point highlight.
  const auto mesh = gaussian_bump();
  const Camera c = fixtures::top_camera(400.0);
  ShadingModel shading;
  shading.light = Eigen::Vector3d(0.2, 0.0, 1.0).normalized();
  ShadingEditor editor(mesh.V, mesh.F);
  const auto peak = [&](const Vertices& V) {
    const Eigen::VectorXd I = vertex_intensities(V, mesh.F, c, shading);
    int best = -1;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double dx = V(v, 0) - 0.5, dy = V(v, 1) - 0.5;
      if (dx * dx + dy * dy < 0.2 * 0.2 && (best < 0 || I[v] > I[best])) best = static_cast<int>(v);
    }
    return c.project(V.row(best).transpose());
  };
  const Eigen::Vector2d before = peak(mesh.V);
  const Eigen::Vector2d end = before + Eigen::Vector2d(0.0, 40.0);
  StrokeAttributes a;
  a.kind = StrokeKind::kHighlightMotion;
  a.width = 30.0;
  StrokeOptions options;
  options.refine = false;
  const StrokeResult r = editor.apply_stroke(fixtures::line(before, end), a, c, shading, options);
  EXPECT_EQ(r.targets.points.size(), 2u);
  const Eigen::Vector2d after = peak(r.V);
  EXPECT_LT((after - end).norm(), 10.0) << "highlight now at " << after.transpose();
  // Drawn anywhere else, a highlight-motion stroke is refused.
  ShadingEditor other(mesh.V, mesh.F);
  EXPECT_EQ(error_kind([&] { other.apply_stroke(fixtures::line({40, 40}, {60, 60}), a, c, shading, options); }),
            StrokeError::Kind::kNotOnHighlight);
}

TEST(ShadingEditorHighlights, PreviewsFindTheHighlightsOfTheMeshAndLightAsTheyAreNow) {
  // The editor keeps the highlights found for its previews while mesh and
  // light stay as they were; after a light change or an applied stroke its
  // previews must be those of a fresh editor on the same mesh.
  const auto mesh = gaussian_bump();
  const Camera c = fixtures::top_camera(400.0);
  ShadingModel shading;
  shading.light = Eigen::Vector3d(0.2, 0.0, 1.0).normalized();
  StrokeAttributes a;
  a.kind = StrokeKind::kHighlightMotion;
  a.width = 30.0;
  StrokeOptions options;
  options.refine = false;
  // The stroke from the bump's highlight 40 pixels up (where the highlight
  // motion test finds it under this light).
  const Eigen::Vector3d apex(0.5, 0.5, 0.2);
  const Eigen::Vector2d start = c.project(apex + Eigen::Vector3d(0.025, 0.0, 0.0));
  const Curve2 stroke = fixtures::line(start, start + Eigen::Vector2d(0.0, 40.0));
  const Curve2 next = fixtures::line(start + Eigen::Vector2d(0.0, 40.0), start + Eigen::Vector2d(0.0, 80.0));
  // The preview's positions, or "error: <kind>".
  const auto preview = [&](ShadingEditor& editor, const ShadingModel& light, const Curve2& curve) {
    try {
      const Vertices V = editor.preview_stroke(curve, a, c, light, options).V;
      const std::string bits(reinterpret_cast<const char*>(V.data()), sizeof(double) * static_cast<std::size_t>(V.size()));
      return "positions " + std::to_string(std::hash<std::string>{}(bits));
    } catch (const StrokeError& e) {
      return "error: " + std::to_string(static_cast<int>(e.kind()));
    }
  };
  const std::string not_on_highlight = "error: " + std::to_string(static_cast<int>(StrokeError::Kind::kNotOnHighlight));
  ShadingEditor editor(mesh.V, mesh.F);
  const std::string first = preview(editor, shading, stroke);
  ASSERT_EQ(first.rfind("positions ", 0), 0u) << "the stroke starts on the highlight";
  EXPECT_EQ(preview(editor, shading, stroke), first);  // the kept highlights
  ShadingModel opposite = shading;
  opposite.light = Eigen::Vector3d(-0.2, 0.0, 1.0).normalized();
  ShadingEditor fresh(mesh.V, mesh.F);
  EXPECT_EQ(preview(fresh, opposite, stroke), not_on_highlight);
  EXPECT_EQ(preview(editor, opposite, stroke), not_on_highlight);
  // Applied, the stroke moves the highlight up to its end, where the next
  // stroke starts.
  const StrokeResult r = editor.apply_stroke(stroke, a, c, shading, options);
  ShadingEditor on_result(r.V, r.F);
  const std::string after = preview(on_result, shading, next);
  EXPECT_EQ(after.rfind("positions ", 0), 0u) << after;
  EXPECT_EQ(preview(editor, shading, next), after);
}

// A case seen through the add-on: on the Gaussian bump with the
// light slightly off the view there are two point highlights on the +x
// side, one near the top (convex, about 6 pixels from the apex) and a
// brighter one on the far flank (concave, 120 pixels out), and the plane
// around is almost as bright (within the highlight tolerance of the far
// one). A highlight-motion stroke started on the one near the top must move
// that one, not the far one, to the stroke's end, with refinement (the
// add-on's default) as without.
TEST(ShadingEditorHighlights, HighlightMotionStartedNearTheTopMovesThatHighlight) {
  const auto mesh = gaussian_bump();
  const Camera c = fixtures::top_camera(400.0);
  ShadingModel shading;
  shading.light = Eigen::Vector3d(0.2, 0.0, 1.0).normalized();
  // The two highlights: the brightest vertex within 0.1 of the apex, and the brightest beyond.
  const auto brightest = [&](const Vertices& V, const Faces& F, double r0, double r1) {
    const Eigen::VectorXd I = vertex_intensities(V, F, c, shading);
    int best = -1;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double r = std::hypot(V(v, 0) - 0.5, V(v, 1) - 0.5);
      if (r >= r0 && r < r1 && (best < 0 || I[v] > I[best])) best = static_cast<int>(v);
    }
    return Eigen::Vector2d(c.project(V.row(best).transpose()));
  };
  const Eigen::Vector2d top = brightest(mesh.V, mesh.F, 0.0, 0.1), far = brightest(mesh.V, mesh.F, 0.2, 0.45);
  ASSERT_LT((top - Eigen::Vector2d(200, 200)).norm(), 10.0);
  ASSERT_GT((far - Eigen::Vector2d(200, 200)).norm(), 100.0);
  const Eigen::Vector2d end = top + Eigen::Vector2d(0.0, 40.0);
  StrokeAttributes a;
  a.kind = StrokeKind::kHighlightMotion;
  a.width = 30.0;
  for (const bool refine : {false, true}) {
    SCOPED_TRACE(refine ? "refined" : "not refined");
    StrokeOptions options;
    options.refine = refine;
    ShadingEditor editor(mesh.V, mesh.F);
    const StrokeResult r = editor.apply_stroke(fixtures::line(top, end), a, c, shading, options);
    ASSERT_EQ(r.targets.points.size(), 2u);
    // The highlight taken is the one under the stroke's start.
    const Vertices& before = r.refinement.changed() ? r.refinement.V : mesh.V;
    const Faces& F = r.F;
    const SurfacePoint& from = r.targets.points[0].where;
    Eigen::Vector3d x_old = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) x_old += from.barycentric[k] * before.row(F(from.face, k)).transpose();
    EXPECT_LT((c.project(x_old) - top).norm(), 5.0) << "moved the highlight at " << c.project(x_old).transpose();
    // ... and it is now at the end: the brightest point near the apex is within a cell of it.
    const Eigen::Vector2d after = brightest(r.V, F, 0.0, 0.15);
    EXPECT_LT((after - end).norm(), 10.0) << "highlight now at " << after.transpose();
  }
  // Started on the plane, 200 pixels from the far highlight but within the
  // bright region its tolerance floods, the stroke is on no highlight.
  ShadingEditor editor(mesh.V, mesh.F);
  StrokeOptions options;
  options.refine = false;
  EXPECT_EQ(error_kind([&] {
              editor.apply_stroke(fixtures::line({200, 30}, {200, 70}), a, c, shading, options);
            }),
            StrokeError::Kind::kNotOnHighlight);
  EXPECT_EQ(editor.vertices(), mesh.V);
}

TEST(ShadingEditor, SilhouetteStrokeCreatesBackFacingFacesAlongTheCurve) {
  Sphere s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  StrokeAttributes a;
  a.kind = StrokeKind::kSilhouette;
  a.width = 30.0;
  a.softness = 0.2;
  const Curve2 curve = fixtures::line({-70, 60}, {70, 60});
  const StrokeResult r = editor.apply_stroke(curve, a, s.camera, s.shading);
  const auto back_facing_near_curve = [&](const Vertices& V, const Faces& F) {
    const Normals N = geometry::face_normals(V, F);
    int count = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Eigen::Vector3d centroid = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
      const Eigen::Vector2d q = s.camera.project(centroid);
      if (centroid.z() > 0.0 && std::abs(q.y() - 60.0) < a.width && std::abs(q.x()) < 70.0 && N(f, 2) < 0.0) ++count;
    }
    return count;
  };
  EXPECT_EQ(back_facing_near_curve(s.mesh.V, s.mesh.F), 0);
  EXPECT_GT(back_facing_near_curve(r.V, r.F), 10);
  for (const EdgeTarget& e : r.targets.edges) EXPECT_NEAR(e.target_normal.z(), 0.0, 1e-9);
}

TEST(ShadingEditor, ThickStrokePreservesSmallDetail) {
  // Fig. 2.10: small bumps under a thick stroke (beside its base curve) keep
  // their normals relative to their surroundings. The surroundings are the
  // same stroke applied to the plane without bumps: each bump normal after
  // the stroke should be its normal before, turned as the plane turned there.
  const auto plane = geometry::grid_mesh(80, 80);
  auto bumpy = plane;
  const double sigma = 0.015, height = 0.008, bx = 0.56;
  const std::vector<double> bumps_y = {0.3, 0.5, 0.7};
  for (Eigen::Index v = 0; v < bumpy.V.rows(); ++v) {
    for (double by : bumps_y) {
      const double dx = bumpy.V(v, 0) - bx, dy = bumpy.V(v, 1) - by;
      bumpy.V(v, 2) += height * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
    }
  }
  const Camera c = fixtures::top_camera(400.0);
  StrokeAttributes a;
  a.width = 160.0;
  a.value = 0.7;
  a.softness = 0.0;
  StrokeOptions options;
  options.refine = false;  // same connectivity for both meshes
  const auto apply = [&](const geometry::MeshData& m) {
    ShadingEditor editor(m.V, m.F);
    std::vector<bool> frozen(m.V.rows());
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) frozen[v] = m.V(v, 0) < 0.1;
    editor.set_frozen(frozen);
    return editor.apply_stroke(fixtures::line({203, -20}, {203, 420}), a, c, fixtures::frontal_light(), options);
  };
  const StrokeResult smooth = apply(plane);
  StrokeResult detailed = apply(bumpy);
  if (detailed.targets.rotation_sign != smooth.targets.rotation_sign) {
    // The plane's two slopes tie; take the same one for both.
    a.flip_slope = true;
    detailed = apply(bumpy);
  }
  ASSERT_EQ(detailed.targets.rotation_sign, smooth.targets.rotation_sign);
  const Normals before = geometry::vertex_normals(bumpy.V, bumpy.F);
  const Normals turned = geometry::vertex_normals(smooth.V, smooth.F);
  const Normals after = geometry::vertex_normals(detailed.V, detailed.F);
  const auto at = [&](double x, double y) { return static_cast<int>(std::lround(x * 80) + 81 * std::lround(y * 80)); };
  double turned_most = 0.0;
  for (double by : bumps_y) {
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 1),
                                     Eigen::Vector2d(0, -1)}) {
      const int v = at(bx + sigma * d.x(), by + sigma * d.y());  // on the bump's slope
      const Eigen::Vector3d t = turned.row(v).transpose();
      turned_most = std::max(turned_most, std::acos(std::clamp(t.z(), -1.0, 1.0)));
      const Eigen::Vector3d expect = minimal_rotation(Eigen::Vector3d::UnitZ(), t) * before.row(v).transpose();
      const double slope = std::acos(std::clamp(before(v, 2), -1.0, 1.0));
      const double error = std::acos(std::clamp(expect.dot(after.row(v)), -1.0, 1.0));
      EXPECT_GT(slope, 0.15);
      EXPECT_LT(error, 0.25 * slope) << "bump at y = " << by << " side " << d.transpose();
    }
  }
  EXPECT_GT(turned_most, 0.15);  // the stroke did turn the surface there
}

TEST(ShadingEditor, BadStrokesLeaveTheMeshUntouched) {
  FlatPatch s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  const auto untouched = [&] {
    EXPECT_EQ(editor.vertices(), s.mesh.V);
    EXPECT_EQ(editor.faces(), s.mesh.F);
    EXPECT_EQ(editor.stroke_count(), 0);
  };
  EXPECT_EQ(error_kind([&] { editor.apply_stroke(fixtures::line({500, 0}, {600, 100}), s.attributes, s.camera, s.shading); }),
            StrokeError::Kind::kMissesMesh);
  untouched();
  EXPECT_EQ(error_kind([&] { editor.apply_stroke(fixtures::line({100, 100}, {100.5, 100}), s.attributes, s.camera, s.shading); }),
            StrokeError::Kind::kZeroLength);
  untouched();
  StrokeOptions no_refine;
  no_refine.refine = false;
  StrokeAttributes thin = s.attributes;
  thin.width = 4.0;
  EXPECT_EQ(error_kind([&] { editor.apply_stroke(s.stroke, thin, s.camera, s.shading, no_refine); }),
            StrokeError::Kind::kMeshTooCoarse);
  untouched();
  editor.set_frozen(std::vector<bool>(s.mesh.V.rows(), true));
  EXPECT_EQ(error_kind([&] { editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading); }),
            StrokeError::Kind::kEmptyRegion);
  untouched();
  EXPECT_THROW(editor.set_frozen(std::vector<bool>(3, false)), std::invalid_argument);

  Sphere sphere;
  ShadingEditor round(sphere.mesh.V, sphere.mesh.F);
  StrokeAttributes a;
  a.value = 0.8;
  // Over the silhouette (the sphere's outline is 200 pixels from its
  // centre): applied up to it.
  const StrokeResult r = round.apply_stroke(fixtures::line({50, 100}, {50, 260}), a, sphere.camera, sphere.shading);
  EXPECT_TRUE(r.targets.clipped_at_silhouette);
  for (const EdgeCrossing& x : r.targets.crossings) EXPECT_LT(x.image_point.norm(), 200.0);
  // Wholly off the front: misses.
  EXPECT_EQ(error_kind([&] { round.apply_stroke(fixtures::line({250, 0}, {300, 50}), a, sphere.camera, sphere.shading); }),
            StrokeError::Kind::kMissesMesh);
}

TEST(ShadingEditor, RejectsNonManifoldMeshes) {
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  Faces F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;  // edge 0-1 in three faces
  EXPECT_THROW(ShadingEditor(V, F), geometry::MeshError);
}

// The audit's case: a NaN vertex or an out-of-range index reached the
// caller as the picking tree's plain error, naming no vertex. It is the
// MeshError of validate_mesh, naming the vertex or face, from the
// constructor and from set_mesh alike.
TEST(ShadingEditor, BadVerticesAndIndicesAreMeshErrorsNamingThem) {
  FlatPatch s;
  Vertices nan = s.mesh.V;
  nan(7, 1) = std::nan("");
  Faces out = s.mesh.F;
  out(3, 2) = static_cast<int>(s.mesh.V.rows());
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  for (int use_set_mesh = 0; use_set_mesh < 2; ++use_set_mesh) {
    for (const auto& [V, F, kind, names] :
         {std::make_tuple(nan, s.mesh.F, geometry::MeshError::Kind::kNonFiniteVertex, std::string("vertex 7 ")),
          std::make_tuple(s.mesh.V, out, geometry::MeshError::Kind::kIndexOutOfRange, std::string("face 3 "))}) {
      try {
        if (use_set_mesh) {
          editor.set_mesh(V, F);
        } else {
          ShadingEditor bad(V, F);
        }
        ADD_FAILURE() << "no MeshError, expected one naming " << names;
      } catch (const geometry::MeshError& e) {
        EXPECT_EQ(e.kind(), kind) << e.what();
        EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_EQ(editor.vertices(), s.mesh.V);
}

TEST(ShadingEditor, ResolvingTheLastStrokeMatchesApplyingItAfresh) {
  FlatPatch s;
  const auto frozen = s.frozen_where([](double x) { return x < 0.1; });
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  editor.set_frozen(frozen);
  editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  StrokeAttributes lighter = s.attributes;
  lighter.opacity = 0.5;
  const StrokeResult resolved = editor.resolve_last(lighter);
  EXPECT_EQ(resolved.timings.factor, 0.0);  // right-hand sides only
  EXPECT_EQ(editor.stroke_count(), 1);

  ShadingEditor fresh(s.mesh.V, s.mesh.F);
  fresh.set_frozen(frozen);
  const StrokeResult direct = fresh.apply_stroke(s.stroke, lighter, s.camera, s.shading);
  ASSERT_EQ(resolved.V.rows(), direct.V.rows());
  EXPECT_LT((resolved.V - direct.V).cwiseAbs().maxCoeff(), 1e-9);
  // A new width changes the structure: the stroke is redone from scratch.
  StrokeAttributes wider = lighter;
  wider.width = 60.0;
  const StrokeResult redone = editor.resolve_last(wider);
  EXPECT_GT(redone.timings.factor, 0.0);
  EXPECT_EQ(editor.stroke_count(), 1);
  // Undo brings back the original mesh.
  EXPECT_TRUE(editor.undo());
  EXPECT_EQ(editor.vertices(), s.mesh.V);
  EXPECT_EQ(editor.faces(), s.mesh.F);
  EXPECT_FALSE(editor.undo());
}

TEST(ShadingEditor, PerspectiveStrokeMatchesItsTargetAndKeepsItsImage) {
  const auto mesh = geometry::grid_mesh(40, 40);
  const Camera c = fixtures::top_perspective_camera(2.0, 800.0, 0.5, 0.5);
  const ShadingModel shading = fixtures::frontal_light();
  ShadingEditor editor(mesh.V, mesh.F);
  std::vector<bool> frozen(mesh.V.rows());
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) frozen[v] = mesh.V(v, 0) < 0.1;
  editor.set_frozen(frozen);
  StrokeAttributes a;
  a.width = 40.0;
  a.value = 0.75;
  const Curve2 curve = fixtures::line(c.project(Eigen::Vector3d(0.51, 0.05, 0)), c.project(Eigen::Vector3d(0.51, 0.95, 0)));
  const StrokeResult r = editor.apply_stroke(curve, a, c, shading);
  EXPECT_LT(max_of(relative_errors_along_curve(r, c, shading, Shading::kFlat, 40.0)), 1e-3);
  EXPECT_LT(max_of(relative_errors_along_curve(r, c, shading, Shading::kSmooth, 40.0)), 0.03);
  for (const EdgeCrossing& x : r.targets.crossings) {
    const Eigen::Vector3d p = x.a * r.V.row(x.v0) + (1 - x.a) * r.V.row(x.v1);
    EXPECT_LT((c.project(p) - x.image_point).norm(), 1e-2);
  }
}

TEST(ShadingEditor, PreviewDoesNotChangeTheMesh) {
  FlatPatch s;
  ShadingEditor editor(s.mesh.V, s.mesh.F);
  editor.set_frozen(s.frozen_where([](double x) { return x < 0.1; }));
  const StrokeResult p = editor.preview_stroke(s.stroke, s.attributes, s.camera, s.shading);
  EXPECT_GT((p.V.topRows(s.mesh.V.rows()) - s.mesh.V).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(editor.vertices(), s.mesh.V);
  EXPECT_EQ(editor.faces(), s.mesh.F);
  EXPECT_EQ(editor.stroke_count(), 0);
  // Refined as the apply refines, with the same constraints.
  const StrokeResult a = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading);
  EXPECT_EQ(p.refinement.changed(), a.refinement.changed());
  EXPECT_EQ(p.F, a.F);
  ASSERT_EQ(p.targets.crossings.size(), a.targets.crossings.size());
  for (std::size_t k = 0; k < a.targets.crossings.size(); ++k) {
    EXPECT_EQ(p.targets.crossings[k].v0, a.targets.crossings[k].v0);
    EXPECT_EQ(p.targets.crossings[k].v1, a.targets.crossings[k].v1);
  }
}

TEST(ShadingEditor, PreviewShadesLikeTheAppliedStroke) {
  // The preview solves the forward coordinate with the right/up system (one
  // factorization): the crossing points keep their depth, the surface moves
  // differently in depth, and its image stays that of the exact solve.
  FlatPatch s;
  s.shading.light = Eigen::Vector3d(0.3, 0.0, 1.0).normalized();
  for (const double softness : {0.0, 0.5}) {
    s.attributes.softness = softness;
    StrokeOptions options;
    options.refine = false;  // as the preview
    ShadingEditor editor(s.mesh.V, s.mesh.F);
    const StrokeResult preview = editor.preview_stroke(s.stroke, s.attributes, s.camera, s.shading, options);
    const StrokeResult exact = editor.apply_stroke(s.stroke, s.attributes, s.camera, s.shading, options);
    ASSERT_EQ(preview.roi, exact.roi);
    EXPECT_GT((preview.V - exact.V).col(2).cwiseAbs().maxCoeff(), 1e-6) << "the depth differs";
    const Eigen::VectorXd a = vertex_intensities(preview.V, preview.F, s.camera, s.shading);
    const Eigen::VectorXd b = vertex_intensities(exact.V, exact.F, s.camera, s.shading);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 0.01) << "softness " << softness;
    EXPECT_GT((b - vertex_intensities(s.mesh.V, s.mesh.F, s.camera, s.shading)).cwiseAbs().maxCoeff(), 0.1);
  }
}

}  // namespace
}  // namespace depict::shading
