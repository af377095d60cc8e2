// Tests for depict/geometry/bvh.h: the tree must return exactly what a
// brute-force loop over all faces returns with the same triangle routines,
// and the triangle routines are checked against independent formulas.
#include "depict/geometry/bvh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

#include "depict/geometry/primitives.h"

namespace depict::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d corner(const Vertices& V, const Faces& F, int f, int k) { return V.row(F(f, k)).transpose(); }

std::optional<RayHit> brute_force_intersect(const Vertices& V, const Faces& F, const Eigen::Vector3d& o,
                                            const Eigen::Vector3d& d, double t_min = 0.0, double t_max = kInf) {
  std::optional<RayHit> best;
  for (int f = 0; f < F.rows(); ++f) {
    auto hit = intersect_triangle(corner(V, F, f, 0), corner(V, F, f, 1), corner(V, F, f, 2), o, d, t_min, t_max);
    if (hit && (!best || hit->t < best->t)) {
      hit->face = f;
      best = hit;
    }
  }
  return best;
}

std::optional<ClosestPoint> brute_force_closest(const Vertices& V, const Faces& F, const Eigen::Vector3d& p) {
  std::optional<ClosestPoint> best;
  for (int f = 0; f < F.rows(); ++f) {
    auto c = closest_point_on_triangle(p, corner(V, F, f, 0), corner(V, F, f, 1), corner(V, F, f, 2));
    if (!best || c.distance < best->distance) {
      c.face = f;
      best = c;
    }
  }
  return best;
}

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

// Triangles with random corners in [-1, 1]^3, sizes from tiny to large.
MeshData random_soup(int faces, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), scale(0.01, 0.5);
  MeshData mesh;
  mesh.V.resize(3 * faces, 3);
  mesh.F.resize(faces, 3);
  for (int f = 0; f < faces; ++f) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng));
    const double s = scale(rng);
    for (int k = 0; k < 3; ++k) {
      mesh.V.row(3 * f + k) = (c + s * Eigen::Vector3d(u(rng), u(rng), u(rng))).transpose();
      mesh.F(f, k) = 3 * f + k;
    }
  }
  return mesh;
}

void expect_same_hit(const std::optional<RayHit>& got, const std::optional<RayHit>& want) {
  ASSERT_EQ(got.has_value(), want.has_value());
  if (!want) return;
  EXPECT_EQ(got->face, want->face);
  EXPECT_EQ(got->t, want->t);
  EXPECT_EQ(got->barycentric, want->barycentric);
}

// Textbook Möller–Trumbore (edges from corner a), for cross-checking away
// from edges where rounding differences do not matter.
std::optional<Eigen::Vector3d> textbook_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            const Eigen::Vector3d& c, const Eigen::Vector3d& o,
                                            const Eigen::Vector3d& d) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return std::nullopt;
  const Eigen::Vector3d s = o - a, q = s.cross(e1);
  const double u = s.dot(p) / det, v = d.dot(q) / det, t = e2.dot(q) / det;
  if (u < 0 || v < 0 || u + v > 1 || t < 0) return std::nullopt;
  return Eigen::Vector3d(1 - u - v, u, v);
}

TEST(IntersectTriangle, MatchesTextbookMollerTrumboreAwayFromEdges) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Eigen::Vector3d o = 3.0 * random_unit(rng), d = Eigen::Vector3d(u(rng), u(rng), u(rng)) - o;
    const auto want = textbook_hit(a, b, c, o, d);
    const auto got = intersect_triangle(a, b, c, o, d, 0.0, kInf);
    if (want && want->minCoeff() < 1e-9) continue;  // too close to an edge to compare
    ASSERT_EQ(got.has_value(), want.has_value()) << "ray " << i;
    if (!got) continue;
    ++hits;
    EXPECT_LT((got->barycentric - *want).norm(), 1e-9);
    const Eigen::Vector3d p = got->barycentric[0] * a + got->barycentric[1] * b + got->barycentric[2] * c;
    EXPECT_LT((o + got->t * d - p).norm(), 1e-9);
    EXPECT_NEAR(got->barycentric.sum(), 1.0, 1e-15);
  }
  EXPECT_GT(hits, 1000);
}

TEST(IntersectTriangle, HitsBothSidesAndRespectsRange) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const Eigen::Vector3d down(0, 0, -1);
  const auto front = intersect_triangle(a, b, c, Eigen::Vector3d(0.25, 0.25, 2), down, 0.0, kInf);
  ASSERT_TRUE(front);
  EXPECT_DOUBLE_EQ(front->t, 2.0);
  EXPECT_TRUE(front->barycentric.isApprox(Eigen::Vector3d(0.5, 0.25, 0.25)));
  const auto back = intersect_triangle(a, b, c, Eigen::Vector3d(0.25, 0.25, -2), -down, 0.0, kInf);
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(back->t, 2.0);
  EXPECT_FALSE(intersect_triangle(a, b, c, Eigen::Vector3d(0.25, 0.25, 2), down, 0.0, 1.5));
  EXPECT_FALSE(intersect_triangle(a, b, c, Eigen::Vector3d(0.25, 0.25, 2), down, 2.5, kInf));
  EXPECT_FALSE(intersect_triangle(a, b, c, Eigen::Vector3d(0.25, 0.25, 2), -down, 0.0, kInf));  // behind
  // Parallel to the plane, above it and inside it.
  EXPECT_FALSE(intersect_triangle(a, b, c, Eigen::Vector3d(-1, 0.25, 0.5), Eigen::Vector3d(1, 0, 0), 0.0, kInf));
  EXPECT_FALSE(intersect_triangle(a, b, c, Eigen::Vector3d(-1, 0.25, 0.0), Eigen::Vector3d(1, 0, 0), 0.0, kInf));
  // Degenerate triangle.
  EXPECT_FALSE(intersect_triangle(a, b, 2.0 * b, Eigen::Vector3d(0.5, 0, 1), down, 0.0, kInf));
}

TEST(IntersectTriangle, CornersAndEdgesOfTheClosedTriangleHit) {
  const Eigen::Vector3d a(0.1, 0.2, 0.3), b(1.3, -0.2, 0.7), c(0.4, 1.1, -0.5);
  const Eigen::Vector3d o(0.3, 0.4, 3.0);
  const Eigen::Vector3d targets[] = {a, b, c, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a), 0.3 * a + 0.7 * c};
  for (const Eigen::Vector3d& target : targets) {
    const auto hit = intersect_triangle(a, b, c, o, target - o, 0.0, kInf);
    ASSERT_TRUE(hit) << target.transpose();
    EXPECT_NEAR(hit->t, 1.0, 1e-14);
    const Eigen::Vector3d p = hit->barycentric[0] * a + hit->barycentric[1] * b + hit->barycentric[2] * c;
    EXPECT_LT((p - target).norm(), 1e-14);
    EXPECT_GE(hit->barycentric.minCoeff(), 0.0);
  }
}

TEST(ClosestPointOnTriangle, IsNoFartherThanAnySampledPoint) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Eigen::Vector3d p = 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const ClosestPoint cp = closest_point_on_triangle(p, a, b, c);
    EXPECT_NEAR(cp.barycentric.sum(), 1.0, 1e-14);
    EXPECT_GE(cp.barycentric.minCoeff(), 0.0);
    EXPECT_LT((cp.point - (cp.barycentric[0] * a + cp.barycentric[1] * b + cp.barycentric[2] * c)).norm(), 1e-14);
    EXPECT_NEAR(cp.distance, (cp.point - p).norm(), 1e-14);
    double sampled = kInf;
    const int m = 60;
    for (int s = 0; s <= m; ++s)
      for (int t = 0; s + t <= m; ++t) {
        const double v = double(s) / m, w = double(t) / m;
        sampled = std::min(sampled, ((1 - v - w) * a + v * b + w * c - p).norm());
      }
    EXPECT_LE(cp.distance, sampled + 1e-12);
    EXPECT_GT(cp.distance, sampled - 0.05);  // the grid is fine enough to get close
  }
}

TEST(ClosestPointOnTriangle, InteriorProjectionAndDegenerateTriangles) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const ClosestPoint inside = closest_point_on_triangle(Eigen::Vector3d(0.2, 0.3, -4), a, b, c);
  EXPECT_TRUE(inside.barycentric.isApprox(Eigen::Vector3d(0.5, 0.2, 0.3)));
  EXPECT_DOUBLE_EQ(inside.distance, 4.0);
  const ClosestPoint corner_region = closest_point_on_triangle(Eigen::Vector3d(2, -1, 0), a, b, c);
  EXPECT_TRUE(corner_region.point.isApprox(b));
  // Collinear corners: the triangle is a segment.
  const ClosestPoint collinear = closest_point_on_triangle(Eigen::Vector3d(0.5, 1, 0), a, b, Eigen::Vector3d(2, 0, 0));
  EXPECT_TRUE(collinear.point.isApprox(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_DOUBLE_EQ(collinear.distance, 1.0);
  // All corners equal: a point.
  const ClosestPoint point = closest_point_on_triangle(Eigen::Vector3d(1, 2, 2), a, a, a);
  EXPECT_DOUBLE_EQ(point.distance, 3.0);
  EXPECT_NEAR(point.barycentric.sum(), 1.0, 1e-15);
}

TEST(TriangleBvh, RandomRaysOnIcosphereMatchBruteForce) {
  const MeshData mesh = icosphere(3);
  const TriangleBvh bvh(mesh.V, mesh.F);
  EXPECT_EQ(bvh.num_faces(), mesh.F.rows());
  EXPECT_GT(bvh.depth(), 4);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    // Outside origins aimed near the sphere (some miss), and inside origins.
    const Eigen::Vector3d o = i % 3 == 0 ? 0.5 * random_unit(rng) : 3.0 * random_unit(rng);
    const Eigen::Vector3d d = 1.3 * Eigen::Vector3d(u(rng), u(rng), u(rng)) - o;
    const auto want = brute_force_intersect(mesh.V, mesh.F, o, d);
    const auto got = bvh.intersect(o, d);
    expect_same_hit(got, want);
    hits += got.has_value();
  }
  EXPECT_GT(hits, 1500);
  EXPECT_LT(hits, 3000);
}

TEST(TriangleBvh, RandomRaysOnTriangleSoupMatchBruteForce) {
  std::mt19937 rng(5);
  const MeshData soup = random_soup(3000, rng);
  const TriangleBvh bvh(soup.V, soup.F);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d o(u(rng), u(rng), u(rng));
    const Eigen::Vector3d d = random_unit(rng) * (i % 2 ? 1.0 : 1e-3);
    const double t_min = i % 5 == 0 ? 0.1 : 0.0, t_max = i % 7 == 0 ? 0.5 / d.norm() : kInf;
    const auto want = brute_force_intersect(soup.V, soup.F, o, d, t_min, t_max);
    const auto got = bvh.intersect(o, d, t_min, t_max);
    expect_same_hit(got, want);
    hits += got.has_value();
  }
  EXPECT_GT(hits, 500);
}

TEST(TriangleBvh, AxisAlignedRaysMatchBruteForce) {
  // Directions with zero components make the slab test divide by zero.
  const MeshData mesh = icosphere(2);
  const TriangleBvh bvh(mesh.V, mesh.F);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.1, 1.1);
  for (int i = 0; i < 600; ++i) {
    const int axis = i % 3;
    // Zero components of either sign.
    Eigen::Vector3d o(u(rng), u(rng), u(rng)), d = Eigen::Vector3d::Constant(i % 2 ? 0.0 : -0.0);
    o[axis] = -3.0;
    d[axis] = 1.0;
    expect_same_hit(bvh.intersect(o, d), brute_force_intersect(mesh.V, mesh.F, o, d));
    d[axis] = -d[axis];
    o[axis] = 3.0;
    expect_same_hit(bvh.intersect(o, d), brute_force_intersect(mesh.V, mesh.F, o, d));
  }
}

TEST(TriangleBvh, RaysThroughGridVerticesAndEdgesNeverFallThrough) {
  // A planar grid has flat boxes, and vertical rays through its vertices
  // start exactly on box boundaries: both robustness cases at once.
  const MeshData grid = grid_mesh(16, 16, 2.0, 2.0);
  const TriangleBvh bvh(grid.V, grid.F);
  const Eigen::Vector3d down(0, 0, -1);
  for (int f = 0; f < grid.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = corner(grid.V, grid.F, f, k), q = corner(grid.V, grid.F, f, (k + 1) % 3);
      for (const Eigen::Vector3d& target : {p, Eigen::Vector3d(0.5 * (p + q)), Eigen::Vector3d(0.25 * p + 0.75 * q)}) {
        const auto hit = bvh.intersect(target + Eigen::Vector3d(0, 0, 1), down);
        ASSERT_TRUE(hit) << "target " << target.transpose();
        EXPECT_DOUBLE_EQ(hit->t, 1.0);
        const Eigen::Vector3d at = hit->barycentric[0] * corner(grid.V, grid.F, hit->face, 0) +
                                   hit->barycentric[1] * corner(grid.V, grid.F, hit->face, 1) +
                                   hit->barycentric[2] * corner(grid.V, grid.F, hit->face, 2);
        EXPECT_LT((at - target).norm(), 1e-14);
        expect_same_hit(hit, brute_force_intersect(grid.V, grid.F, target + Eigen::Vector3d(0, 0, 1), down));
      }
    }
  }
}

TEST(TriangleBvh, ObliqueRaysThroughBoxCornersHit) {
  // Boundary vertices of a flat grid lie on the faces, edges and corners of
  // the node boxes; an oblique ray through one enters and leaves the box at
  // the same point, where rounding can make the slab interval empty.
  const MeshData grid = grid_mesh(10, 10, 0.7, 1.3);
  const TriangleBvh bvh(grid.V, grid.F);
  std::mt19937 rng(29);
  int tested = 0;
  for (int v = 0; v < grid.V.rows(); ++v) {
    const Eigen::Vector3d target = grid.V.row(v).transpose();
    for (int r = 0; r < 20; ++r) {
      Eigen::Vector3d offset = random_unit(rng);
      offset.z() = std::abs(offset.z()) + 0.05;
      const Eigen::Vector3d o = target + 3.0 * offset;
      const auto hit = bvh.intersect(o, target - o);
      ASSERT_TRUE(hit) << "vertex " << v << " ray " << r;
      EXPECT_NEAR(hit->t, 1.0, 1e-12);
      ++tested;
    }
  }
  EXPECT_EQ(tested, 20 * grid.V.rows());
}

TEST(TriangleBvh, RaysThroughSharedEdgesOfIcosphereNeverFallThrough) {
  const MeshData mesh = icosphere(3);
  const TriangleBvh bvh(mesh.V, mesh.F);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> s(0.0, 1.0);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const int k = f % 3;
    const Eigen::Vector3d p = corner(mesh.V, mesh.F, f, k), q = corner(mesh.V, mesh.F, f, (k + 1) % 3);
    // An exact vertex, or a point on the edge (rounded, so on either side).
    const Eigen::Vector3d target = f % 4 == 0 ? p : Eigen::Vector3d(p + s(rng) * (q - p));
    // From outside the convex polyhedron, so the first hit is the target.
    const Eigen::Vector3d o = target + 2.0 * target.normalized() + 0.6 * random_unit(rng);
    const auto hit = bvh.intersect(o, target - o);
    ASSERT_TRUE(hit) << "face " << f;
    EXPECT_NEAR(hit->t, 1.0, 1e-12);
  }
}

TEST(TriangleBvh, MissesAndRange) {
  const MeshData mesh = icosphere(2);
  const TriangleBvh bvh(mesh.V, mesh.F);
  const Eigen::Vector3d o(0, 0, 3);
  EXPECT_FALSE(bvh.intersect(o, Eigen::Vector3d(0, 0, 1)));          // pointing away
  EXPECT_FALSE(bvh.intersect(o, Eigen::Vector3d(1, 0, 0)));          // passing by
  EXPECT_FALSE(bvh.intersect(Eigen::Vector3d(2, 0, 3), Eigen::Vector3d(0, 0, -1)));
  EXPECT_FALSE(bvh.intersect(o, Eigen::Vector3d(0, 0, -1), 0.0, 1.5));  // stops short
  EXPECT_FALSE(bvh.intersect(o, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(bvh.intersect(o, Eigen::Vector3d(0, 0, -1), 2.0, 1.0));  // empty range
  const auto near = bvh.intersect(o, Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(near);
  EXPECT_NEAR(near->t, 2.0, 0.01);
  const auto far = bvh.intersect(o, Eigen::Vector3d(0, 0, -1), near->t + 0.1);  // exits through the back
  ASSERT_TRUE(far);
  EXPECT_NEAR(far->t, 4.0, 0.01);
  // Parallel to and inside the plane of a flat grid: misses.
  const MeshData grid = grid_mesh(4, 4);
  const TriangleBvh flat(grid.V, grid.F);
  EXPECT_FALSE(flat.intersect(Eigen::Vector3d(-1, 0.3, 0), Eigen::Vector3d(1, 0, 0)));
  EXPECT_FALSE(flat.intersect(Eigen::Vector3d(-1, 0.3, 0.2), Eigen::Vector3d(1, 0, 0)));
}

TEST(TriangleBvh, IntersectManyMatchesIntersect) {
  const MeshData mesh = icosphere(2);
  const TriangleBvh bvh(mesh.V, mesh.F);
  std::mt19937 rng(17);
  Rays origins(200, 3), directions(200, 3);
  for (int r = 0; r < 200; ++r) {
    origins.row(r) = 3.0 * random_unit(rng).transpose();
    directions.row(r) = (0.8 * random_unit(rng) - origins.row(r).transpose()).transpose();
    if (r % 4 == 0) directions.row(r) = origins.row(r);  // pointing away: miss
  }
  const RayHits hits = bvh.intersect_many(origins, directions);
  ASSERT_EQ(hits.face.size(), 200);
  for (int r = 0; r < 200; ++r) {
    const auto one = bvh.intersect(origins.row(r).transpose(), directions.row(r).transpose());
    if (!one) {
      EXPECT_EQ(hits.face[r], -1);
      EXPECT_EQ(hits.t[r], kInf);
      EXPECT_TRUE(hits.barycentric.row(r).isZero(0.0));
      continue;
    }
    EXPECT_EQ(hits.face[r], one->face);
    EXPECT_EQ(hits.t[r], one->t);
    EXPECT_EQ(hits.barycentric.row(r), one->barycentric.transpose());
  }
  EXPECT_EQ((hits.face.array() == -1).count(), 50);
  EXPECT_THROW(bvh.intersect_many(origins, directions.topRows(10)), std::invalid_argument);
  EXPECT_EQ(bvh.intersect_many(Rays(0, 3), Rays(0, 3)).face.size(), 0);
}

TEST(TriangleBvh, ClosestPointMatchesBruteForce) {
  std::mt19937 rng(19);
  const MeshData sphere = icosphere(3);
  const MeshData soup = random_soup(1500, rng);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const MeshData* mesh : {&sphere, &soup}) {
    const TriangleBvh bvh(mesh->V, mesh->F);
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng));
      const auto want = brute_force_closest(mesh->V, mesh->F, p);
      const auto got = bvh.closest_point(p);
      ASSERT_TRUE(got);
      EXPECT_EQ(got->distance, want->distance);
      EXPECT_EQ(got->face, want->face);
      EXPECT_EQ(got->barycentric, want->barycentric);
    }
  }
}

TEST(TriangleBvh, ClosestPointMaxDistanceAndSurfacePoints) {
  const MeshData mesh = icosphere(3);
  const TriangleBvh bvh(mesh.V, mesh.F);
  EXPECT_FALSE(bvh.closest_point(Eigen::Vector3d(0, 0, 3), 1.5));
  const auto far = bvh.closest_point(Eigen::Vector3d(0, 0, 3), 2.5);
  ASSERT_TRUE(far);
  EXPECT_NEAR(far->distance, 2.0, 1e-12);  // (0, 0, 1) is a vertex
  EXPECT_FALSE(bvh.closest_point(Eigen::Vector3d(0, 0, 3), 0.0));
  // A vertex is its own closest point.
  for (int v = 0; v < mesh.V.rows(); v += 7) {
    const auto at = bvh.closest_point(mesh.V.row(v).transpose());
    ASSERT_TRUE(at);
    EXPECT_EQ(at->distance, 0.0);
    EXPECT_EQ(at->point, mesh.V.row(v).transpose());
  }
}

TEST(TriangleBvh, RefitFollowsMovedVertices) {
  MeshData mesh = icosphere(3);
  TriangleBvh bvh(mesh.V, mesh.F);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  // Stretch and jitter: large enough that stale boxes would miss hits.
  for (int v = 0; v < mesh.V.rows(); ++v) {
    mesh.V.row(v) = mesh.V.row(v).cwiseProduct(Eigen::RowVector3d(2.0, 1.0, 0.5)) +
                    Eigen::RowVector3d(u(rng), u(rng), u(rng)) + Eigen::RowVector3d(0.3, 0, 0);
  }
  bvh.refit(mesh.V);
  const TriangleBvh rebuilt(mesh.V, mesh.F);
  std::uniform_real_distribution<double> w(-2.0, 2.0);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o = 4.0 * random_unit(rng), d = Eigen::Vector3d(w(rng), w(rng), w(rng)) - o;
    const auto want = brute_force_intersect(mesh.V, mesh.F, o, d);
    expect_same_hit(bvh.intersect(o, d), want);
    expect_same_hit(rebuilt.intersect(o, d), want);
    hits += want.has_value();
    const Eigen::Vector3d p(w(rng), w(rng), w(rng));
    EXPECT_EQ(bvh.closest_point(p)->distance, brute_force_closest(mesh.V, mesh.F, p)->distance);
  }
  EXPECT_GT(hits, 500);
  EXPECT_THROW(bvh.refit(mesh.V.topRows(10)), std::invalid_argument);
  Vertices bad = mesh.V;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bvh.refit(bad), std::invalid_argument);
}

TEST(TriangleBvh, RejectsInvalidMeshesAndHandlesEmptyOnes) {
  const MeshData mesh = icosphere(0);
  Faces bad = mesh.F;
  bad(3, 1) = static_cast<int>(mesh.V.rows());
  EXPECT_THROW(TriangleBvh(mesh.V, bad), std::invalid_argument);
  bad(3, 1) = -1;
  EXPECT_THROW(TriangleBvh(mesh.V, bad), std::invalid_argument);
  Vertices nan = mesh.V;
  nan(2, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(TriangleBvh(nan, mesh.F), std::invalid_argument);

  const TriangleBvh empty;
  EXPECT_FALSE(empty.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(empty.closest_point(Eigen::Vector3d::Zero()));
  const TriangleBvh no_faces(mesh.V, Faces(0, 3));
  EXPECT_EQ(no_faces.num_nodes(), 0);
  EXPECT_FALSE(no_faces.intersect(Eigen::Vector3d(0, 0, 3), -Eigen::Vector3d::UnitZ()));
}

TEST(TriangleBvh, CoincidentCentroidsStillBuildAndQuery) {
  // Many copies of one triangle: no split plane separates them.
  MeshData mesh;
  mesh.V.resize(3, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  mesh.F = Faces::Zero(100, 3);
  for (int f = 0; f < 100; ++f) mesh.F.row(f) << 0, 1, 2;
  const TriangleBvh bvh(mesh.V, mesh.F);
  const auto hit = bvh.intersect(Eigen::Vector3d(0.2, 0.2, 1), Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->face, 0);  // ties go to the lowest face index
  EXPECT_EQ(bvh.closest_point(Eigen::Vector3d(0.2, 0.2, 1))->face, 0);
}

}  // namespace
}  // namespace depict::geometry
