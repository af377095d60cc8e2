// Tests for depict/shading/stroke_solver.h.
#include "depict/shading/stroke_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "depict/geometry/bvh.h"
#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/shading/stroke_error.h"
#include "shading/shading_fixtures.h"

namespace depict::shading {
namespace {

using geometry::Faces;
using geometry::Vertices;

// A stroke's constraint structure and targets on (V, F), as the editor
// builds them.
struct Problem {
  StrokeTargets targets;
  ConstraintStructure structure;
  ConstraintTargets rhs;
  std::vector<int> seeds;
};

Problem make_problem(const Vertices& V, const Faces& F, const Camera& c, const Curve2& curve, double value) {
  const geometry::TriangleMesh mesh(V, F);
  const geometry::TriangleBvh bvh(V, F);
  const StrokeTrace t = trace_stroke(V, F, mesh.face_adjacency(), bvh, c, curve);
  StrokeAttributes attr;
  attr.value = value;
  Problem p;
  p.targets = stroke_targets(V, F, t, c, fixtures::frontal_light(), attr, {});
  p.structure.edges = p.targets.crossings;
  for (const EdgeCrossing& x : p.structure.edges) {
    p.structure.view_directions.push_back(c.view_direction(x.point));
    p.seeds.push_back(x.v0);
    p.seeds.push_back(x.v1);
  }
  for (const EdgeTarget& e : p.targets.edges) p.rhs.edges.push_back(e.target_edge);
  return p;
}

bool same_bits(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

TEST(RegionOfInterest, RespectsRadiusFrozenAndSeeds) {
  const auto mesh = geometry::grid_mesh(20, 20);
  const Camera c = fixtures::top_camera(200.0);
  const Curve2 curve = fixtures::line({101, 20}, {101, 180});
  std::vector<bool> frozen(mesh.V.rows(), false);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) frozen[v] = mesh.V(v, 1) > 0.8;
  RegionOptions opt;
  opt.radius = 30.0;
  const std::vector<int> roi = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh),
                                                  c, curve, {220}, frozen, opt);
  ASSERT_FALSE(roi.empty());
  EXPECT_TRUE(std::is_sorted(roi.begin(), roi.end()));
  for (int v : roi) {
    EXPECT_FALSE(frozen[v]);
    const Eigen::Vector2d q = c.project(mesh.V.row(v).transpose());
    const double dy = std::max({20.0 - q.y(), q.y() - 180.0, 0.0});
    EXPECT_LE(std::hypot(q.x() - 101.0, dy), 30.0 + 1e-9);
  }
  EXPECT_TRUE(std::binary_search(roi.begin(), roi.end(), 220));
  // A frozen seed stays out, and nothing is reachable from it.
  EXPECT_TRUE(region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh), c, curve, {420}, frozen, opt).empty());
}

TEST(RegionOfInterest, DropsTheBackOfASphere) {
  const auto sphere = geometry::icosphere(3);
  const Camera c = fixtures::top_camera(200.0);
  int seed = 0;
  for (Eigen::Index v = 0; v < sphere.V.rows(); ++v) {
    if (sphere.V(v, 2) > sphere.V(seed, 2)) seed = static_cast<int>(v);
  }
  const std::vector<int> roi =
      region_of_interest(sphere.V, sphere.F, fixtures::topology(sphere),
                         c, fixtures::line({-10, 0}, {10, 0}), {seed}, {}, {});
  ASSERT_FALSE(roi.empty());
  for (int v : roi) EXPECT_GT(sphere.V(v, 2), 0.0);
  EXPECT_LT(roi.size(), static_cast<std::size_t>(sphere.V.rows()) / 2);
}

TEST(RegionOfInterest, KeepsSmallBackFacingComponents) {
  // Pushing one vertex sideways folds a few of its triangles over: a small
  // back-facing component (a "nostril") inside a large front-facing ROI.
  auto mesh = geometry::grid_mesh(30, 30);
  const int v = 15 + 15 * 31;
  mesh.V(v, 0) += 1.5 / 30.0;
  mesh.V(v, 2) += 0.02;
  const Camera c = fixtures::top_camera(300.0);
  const Curve2 curve = fixtures::line({100, 150}, {200, 150});
  const std::vector<int> keep = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh), c, curve, {100}, {}, {});
  EXPECT_TRUE(std::binary_search(keep.begin(), keep.end(), v));
  RegionOptions strict;
  strict.back_facing_area_fraction = 0.0;
  const std::vector<int> drop = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh),
                                                   c, curve, {100}, {}, strict);
  EXPECT_FALSE(std::binary_search(drop.begin(), drop.end(), v));
  EXPECT_LT(drop.size(), keep.size());
}

TEST(StrokeSolver, MeetsTheConstraintsAndLeavesTheRestBitForBit) {
  const auto mesh = geometry::grid_mesh(30, 30);
  const Camera c = fixtures::top_camera(300.0);
  const Curve2 curve = fixtures::line({151, 30}, {151, 270});
  const Problem p = make_problem(mesh.V, mesh.F, c, curve, 0.6);
  RegionOptions opt;
  opt.radius = 80.0;
  const std::vector<int> roi = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh), c, curve, p.seeds, {}, opt);
  StrokeSolver solver;
  solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                    c, roi, Eigen::VectorXd::Ones(mesh.V.rows()), p.structure);
  ASSERT_TRUE(solver.ready());
  const Vertices V = solver.solve(p.rhs);
  double edge = 1.0 / 30.0;
  for (std::size_t k = 0; k < p.structure.edges.size(); ++k) {
    const EdgeCrossing& x = p.structure.edges[k];
    const Eigen::Vector3d e = (V.row(x.v0) - V.row(x.v1)).transpose();
    EXPECT_LT((e - p.rhs.edges[k]).norm(), 1e-3 * edge);
    const Eigen::Vector3d mid = (x.a * V.row(x.v0) + (1 - x.a) * V.row(x.v1)).transpose();
    EXPECT_LT((c.project(mid) - x.image_point).norm(), 1e-3);
  }
  std::vector<bool> in(mesh.V.rows(), false);
  for (int v : roi) in[v] = true;
  int moved = 0;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    if (!in[v]) {
      EXPECT_TRUE(same_bits(V.row(v), mesh.V.row(v))) << "vertex " << v;
    } else if ((V.row(v) - mesh.V.row(v)).norm() > 1e-6) {
      ++moved;
    }
  }
  EXPECT_GT(moved, 50);
}

TEST(StrokeSolver, ReusesTheSymbolicAnalysisForTheSameStructure) {
  const auto mesh = geometry::grid_mesh(24, 24);
  const Camera c = fixtures::top_camera(240.0);
  const Curve2 curve = fixtures::line({121, 30}, {121, 210});
  const Problem p = make_problem(mesh.V, mesh.F, c, curve, 0.6);
  RegionOptions opt;
  opt.radius = 60.0;
  const std::vector<int> roi = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh), c, curve, p.seeds, {}, opt);
  StrokeSolver solver;
  solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                    c, roi, Eigen::VectorXd::Ones(mesh.V.rows()), p.structure);
  EXPECT_FALSE(solver.reused_analysis());
  const Vertices a = solver.solve(p.rhs);
  Eigen::VectorXd g = Eigen::VectorXd::Constant(mesh.V.rows(), 0.5);
  solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh), c, roi, g, p.structure);
  EXPECT_TRUE(solver.reused_analysis());
  EXPECT_EQ(solver.timings().analyze, 0.0);
  const Vertices b = solver.solve(p.rhs);
  EXPECT_GT((a - b).norm(), 1e-6);  // new weights, same pattern: refactored, not re-analysed
  std::vector<int> smaller(roi.begin() + 1, roi.end());
  solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh), c, smaller, g, p.structure);
  EXPECT_FALSE(solver.reused_analysis());
}

TEST(StrokeSolver, PerspectiveKeepsCrossingPointsOnTheirViewRays) {
  const auto mesh = geometry::grid_mesh(24, 24);
  const Camera c = fixtures::top_perspective_camera(2.0, 500.0, 0.5, 0.5);
  const Eigen::Vector2d a = c.project(Eigen::Vector3d(0.52, 0.1, 0.0));
  const Eigen::Vector2d b = c.project(Eigen::Vector3d(0.52, 0.9, 0.0));
  const Curve2 curve = fixtures::line(a, b);
  const Problem p = make_problem(mesh.V, mesh.F, c, curve, 0.6);
  RegionOptions opt;
  opt.radius = 50.0;  // fixed surroundings force the strip to bend
  const std::vector<int> roi = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh), c, curve, p.seeds, {}, opt);
  StrokeSolver solver;
  solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                    c, roi, Eigen::VectorXd::Ones(mesh.V.rows()), p.structure);
  const Vertices V = solver.solve(p.rhs);
  for (const EdgeCrossing& x : p.structure.edges) {
    const Eigen::Vector3d mid = (x.a * V.row(x.v0) + (1 - x.a) * V.row(x.v1)).transpose();
    EXPECT_LT((c.project(mid) - x.image_point).norm(), 1e-3);
  }
  EXPECT_GT((V - mesh.V).rowwise().norm().maxCoeff(), 1e-2);  // the strip did bend
}

TEST(StrokeSolver, PerspectiveFromAFarCameraMatchesOrthographic) {
  const auto mesh = geometry::grid_mesh(20, 20);
  const Camera ortho = fixtures::top_camera(200.0);
  const Camera far = fixtures::top_perspective_camera(1e4, 200.0 * 1e4, 0.0, 0.0);
  const Curve2 curve = fixtures::line({101, 20}, {101, 180});
  Vertices result[2];
  int i = 0;
  for (const Camera* c : {&ortho, &far}) {
    const Problem p = make_problem(mesh.V, mesh.F, *c, curve, 0.6);
    const std::vector<int> roi = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh),
                                                    *c, curve, p.seeds, {}, {});
    StrokeSolver solver;
    solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                      *c, roi, Eigen::VectorXd::Ones(mesh.V.rows()), p.structure);
    result[i++] = solver.solve(p.rhs);
  }
  EXPECT_LT((result[0] - result[1]).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(StrokeSolver, SharedAnalysisGivesTheMeshOfSeparateFactorizations) {
  // Orthographic exact and preview, and perspective: the default scheme
  // (one analysis, CHOLMOD supernodal) against the solver core's
  // factorizations, one per system.
  auto mesh = geometry::grid_mesh(30, 30);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) mesh.V(v, 2) = 0.03 * std::sin(7.0 * mesh.V(v, 0) + mesh.V(v, 1));
  const Camera ortho = fixtures::top_camera(300.0);
  const Camera perspective = fixtures::top_perspective_camera(2.0, 600.0, 0.5, 0.5);
  for (const Camera* c : {&ortho, &perspective}) {
    const Curve2 curve = fixtures::line(c->project(Eigen::Vector3d(0.51, 0.15, 0.0)),
                                        c->project(Eigen::Vector3d(0.53, 0.85, 0.0)));
    const Problem p = make_problem(mesh.V, mesh.F, *c, curve, 0.6);
    RegionOptions opt;
    opt.radius = 60.0;
    const std::vector<int> roi = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh),
                                                    *c, curve, p.seeds, {}, opt);
    Eigen::VectorXd g = Eigen::VectorXd::Ones(mesh.V.rows());
    for (int v : roi) g[v] = 0.2 + 0.8 * std::abs(mesh.V(v, 0) - 0.52);
    for (SolveMode mode : {SolveMode::kExact, SolveMode::kPreview}) {
      StrokeSolver shared(mode), separate(mode, solver::FactorizationScheme::kPerSystem);
      shared.precompute(mesh.V, mesh.F, fixtures::topology(mesh), *c, roi, g, p.structure);
      separate.precompute(mesh.V, mesh.F, fixtures::topology(mesh), *c, roi, g, p.structure);
      const Vertices a = shared.solve(p.rhs), b = separate.solve(p.rhs);
      EXPECT_GT((b - mesh.V).cwiseAbs().maxCoeff(), 1e-3);  // the stroke moved the mesh
      EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

TEST(StrokeSolver, ReportsEmptyRegionsAndMisuse) {
  const auto mesh = geometry::grid_mesh(10, 10);
  const Camera c = fixtures::top_camera(100.0);
  const Problem p = make_problem(mesh.V, mesh.F, c, fixtures::line({51, 10}, {51, 90}), 0.6);
  StrokeSolver solver;
  EXPECT_THROW(solver.solve(p.rhs), std::logic_error);
  try {
    solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                      c, {}, Eigen::VectorXd::Ones(mesh.V.rows()), p.structure);
    FAIL() << "expected StrokeError";
  } catch (const StrokeError& e) {
    EXPECT_EQ(e.kind(), StrokeError::Kind::kEmptyRegion);
  }
  // An ROI that no constraint touches.
  EXPECT_THROW(solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                                 c, {0}, Eigen::VectorXd::Ones(mesh.V.rows()), p.structure),
               StrokeError);
  const std::vector<int> roi = region_of_interest(mesh.V, mesh.F, fixtures::topology(mesh),
                                                  c, fixtures::line({51, 10}, {51, 90}), p.seeds, {}, {});
  solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                    c, roi, Eigen::VectorXd::Ones(mesh.V.rows()), p.structure);
  EXPECT_THROW(solver.solve(ConstraintTargets{}), std::invalid_argument);
  EXPECT_THROW(solver.precompute(mesh.V, mesh.F, fixtures::topology(mesh),
                                 c, roi, Eigen::VectorXd::Ones(3), p.structure),
               std::invalid_argument);
}

}  // namespace
}  // namespace depict::shading
