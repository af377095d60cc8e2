// Tests for depict/shading/refinement.h.
#include "depict/shading/refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <Eigen/Geometry>

#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"
#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

// A 20-pixel stroke across the middle of a 30 x 30 grid seen at 10 pixels
// per cell: its boundary lies well inside the mesh.
struct GridStroke {
  geometry::MeshData mesh = geometry::grid_mesh(30, 30);
  Camera camera = fixtures::top_camera(300.0);
  Curve2 curve = smooth_base_curve(fixtures::line({90, 150}, {210, 160}));
  double width = 20.0;
};

TEST(Refinement, ShortensEdgesUnderTheStrokeBoundaryToTheThreshold) {
  const GridStroke s;
  RefinementOptions opt;
  opt.max_edge_pixels = 3.0;
  const Refinement r = refine_under_stroke(s.mesh.V, s.mesh.F, fixtures::topology(s.mesh),
                                           s.camera, s.curve, s.width, opt);
  EXPECT_TRUE(r.changed());
  EXPECT_GT(r.rounds, 1);
  EXPECT_GT(r.max_edge_pixels_before, 10.0);
  EXPECT_LE(r.max_edge_pixels_after, 3.0);
  const BoundaryEdges after = boundary_edge_pixels(r.V, r.F, geometry::MeshTopology(r.V.rows(), r.F),
                                                   s.camera, s.curve, s.width);
  EXPECT_GT(after.count, 50);
  EXPECT_LE(after.max, 3.0);
  // Refinement is local: far fewer vertices than refining everywhere.
  EXPECT_LT(r.V.rows(), 4 * s.mesh.V.rows());
}

TEST(Refinement, KeepsOldVerticesAndProducesAValidMeshOfBoundedAngles) {
  const GridStroke s;
  const Refinement r = refine_under_stroke(s.mesh.V, s.mesh.F, fixtures::topology(s.mesh), s.camera, s.curve, s.width);
  ASSERT_TRUE(r.changed());
  EXPECT_EQ(std::memcmp(r.V.data(), s.mesh.V.data(), sizeof(double) * s.mesh.V.size()), 0);
  EXPECT_NO_THROW(geometry::validate_mesh(r.V, r.F));
  EXPECT_GT(fixtures::min_angle_degrees(r.V, r.F), 5.0);
  // Same surface area (a plane refined in its plane).
  double area = 0.0;
  for (Eigen::Index f = 0; f < r.F.rows(); ++f) {
    const Eigen::Vector3d a = r.V.row(r.F(f, 0)), b = r.V.row(r.F(f, 1)), c = r.V.row(r.F(f, 2));
    area += 0.5 * (b - a).cross(c - a).z();
  }
  EXPECT_NEAR(area, 1.0, 1e-12);
}

TEST(Refinement, ReportsWeightsThatReproducePositionsAndCorners) {
  const GridStroke s;
  const Refinement r = refine_under_stroke(s.mesh.V, s.mesh.F, fixtures::topology(s.mesh), s.camera, s.curve, s.width);
  ASSERT_EQ(r.prolongation.rows(), r.V.rows());
  ASSERT_EQ(r.prolongation.cols(), s.mesh.V.rows());
  const Eigen::VectorXd sums = r.prolongation * Eigen::VectorXd::Ones(s.mesh.V.rows());
  EXPECT_LT((sums.array() - 1.0).abs().maxCoeff(), 1e-12);
  // On a plane the Phong lift does nothing, so weights give the positions.
  const geometry::Vertices P = r.prolongation * s.mesh.V;
  EXPECT_LT((P - r.V).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(r.face_parent.size(), r.F.rows());
  ASSERT_EQ(r.corner_barycentric.rows(), 3 * r.F.rows());
  for (Eigen::Index f = 0; f < r.F.rows(); ++f) {
    const int p = r.face_parent[f];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d b = r.corner_barycentric.row(3 * f + k).transpose();
      EXPECT_NEAR(b.sum(), 1.0, 1e-12);
      const Eigen::Vector3d x = b[0] * s.mesh.V.row(s.mesh.F(p, 0)) + b[1] * s.mesh.V.row(s.mesh.F(p, 1)) +
                                b[2] * s.mesh.V.row(s.mesh.F(p, 2));
      EXPECT_LT((x - r.V.row(r.F(f, k)).transpose()).norm(), 1e-12);
    }
  }
}

TEST(Refinement, LiftsNewVerticesOntoCurvedSurfaces) {
  const auto sphere = geometry::icosphere(2);
  const Camera c = fixtures::top_camera(200.0);
  const Curve2 curve = smooth_base_curve(fixtures::line({-60, -10}, {60, 10}));
  const Refinement r = refine_under_stroke(sphere.V, sphere.F, fixtures::topology(sphere), c, curve, 30.0);
  ASSERT_TRUE(r.changed());
  RefinementOptions flat;
  flat.phong_lift = 0.0;
  const Refinement f = refine_under_stroke(sphere.V, sphere.F, fixtures::topology(sphere), c, curve, 30.0, flat);
  // New vertices of the lifted refinement lie closer to the unit sphere.
  double lifted = 0.0, centroid = 0.0;
  for (Eigen::Index v = sphere.V.rows(); v < r.V.rows(); ++v) lifted += std::abs(r.V.row(v).norm() - 1.0);
  for (Eigen::Index v = sphere.V.rows(); v < f.V.rows(); ++v) centroid += std::abs(f.V.row(v).norm() - 1.0);
  EXPECT_LT(lifted / double(r.V.rows() - sphere.V.rows()), 0.7 * centroid / double(f.V.rows() - sphere.V.rows()));
}

TEST(Refinement, LeavesFineMeshesAndOtherFacesAlone) {
  const GridStroke s;
  RefinementOptions coarse;
  coarse.max_edge_pixels = 20.0;
  coarse.base_curve_edge_pixels = 20.0;
  const Refinement none = refine_under_stroke(s.mesh.V, s.mesh.F, fixtures::topology(s.mesh),
                                              s.camera, s.curve, s.width, coarse);
  EXPECT_FALSE(none.changed());
  EXPECT_EQ(none.rounds, 0);
  EXPECT_EQ(none.F, s.mesh.F);
  // Nothing allowed: nothing refined.
  const std::vector<bool> allowed(s.mesh.V.rows(), false);
  EXPECT_FALSE(refine_under_stroke(s.mesh.V, s.mesh.F, fixtures::topology(s.mesh),
                                   s.camera, s.curve, s.width, {}, allowed).changed());
}

TEST(Refinement, NeverFlipsLockedEdgesOrEdgesBetweenLabels) {
  const GridStroke s;
  std::vector<int> labels(s.mesh.F.rows(), 0);
  for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f) {
    const double cx = (s.mesh.V(s.mesh.F(f, 0), 0) + s.mesh.V(s.mesh.F(f, 1), 0) + s.mesh.V(s.mesh.F(f, 2), 0)) / 3;
    labels[f] = cx < 0.5 ? 0 : 1;
  }
  const Refinement r = refine_under_stroke(s.mesh.V, s.mesh.F, fixtures::topology(s.mesh),
                                           s.camera, s.curve, s.width, {}, {}, labels);
  ASSERT_TRUE(r.changed());
  // Every output face lies on one side of x = 0.5, like its parent's label.
  for (Eigen::Index f = 0; f < r.F.rows(); ++f) {
    const double cx = (r.V(r.F(f, 0), 0) + r.V(r.F(f, 1), 0) + r.V(r.F(f, 2), 0)) / 3;
    EXPECT_EQ(cx < 0.5 ? 0 : 1, labels[r.face_parent[f]]) << "face " << f;
  }
}

}  // namespace
}  // namespace depict::shading
