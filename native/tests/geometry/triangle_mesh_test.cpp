// Tests for depict/geometry/triangle_mesh.h: one test per validation error
// kind, then the connectivity accessors against hand-derived answers.
#include "depict/geometry/triangle_mesh.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "depict/geometry/primitives.h"

namespace depict::geometry {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Kind = MeshError::Kind;

// Runs validate_mesh and TriangleMesh's constructor; both must throw a
// MeshError of `kind` whose message contains `expected`.
void expect_mesh_error(const Vertices& V, const Faces& F, Kind kind, const std::string& expected) {
  for (int use_class = 0; use_class < 2; ++use_class) {
    SCOPED_TRACE(use_class ? "TriangleMesh" : "validate_mesh");
    try {
      if (use_class) {
        TriangleMesh mesh(V, F);
      } else {
        validate_mesh(V, F);
      }
      ADD_FAILURE() << "no MeshError thrown, expected: " << expected;
    } catch (const MeshError& e) {
      EXPECT_EQ(e.kind(), kind) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(expected));
      // MeshError is a std::invalid_argument, which Python maps to ValueError.
      EXPECT_NE(dynamic_cast<const std::invalid_argument*>(&e), nullptr);
    }
  }
}

// Unit square split along its (0, 2) diagonal, counter-clockwise from +z.
Vertices square_vertices() {
  Vertices V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  return V;
}
Faces square_faces() {
  Faces F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  return F;
}

TEST(ValidateMesh, AcceptsPrimitivesAndSquare) {
  EXPECT_NO_THROW(validate_mesh(square_vertices(), square_faces()));
  const MeshData grid = grid_mesh(7, 3, 2.0, 0.5);
  EXPECT_NO_THROW(validate_mesh(grid.V, grid.F));
  const MeshData sphere = icosphere(3);
  EXPECT_NO_THROW(validate_mesh(sphere.V, sphere.F));
}

TEST(ValidateMesh, EmptyVertices) {
  expect_mesh_error(Vertices(0, 3), square_faces(), Kind::kEmpty, "no vertices");
}

TEST(ValidateMesh, EmptyFaces) {
  expect_mesh_error(square_vertices(), Faces(0, 3), Kind::kEmpty, "no faces");
}

TEST(ValidateMesh, IndexTooLarge) {
  Faces F = square_faces();
  F(1, 2) = 4;
  expect_mesh_error(square_vertices(), F, Kind::kIndexOutOfRange,
                    "face 1 references vertex 4, out of range [0, 4)");
}

TEST(ValidateMesh, IndexNegative) {
  Faces F = square_faces();
  F(0, 1) = -1;
  expect_mesh_error(square_vertices(), F, Kind::kIndexOutOfRange,
                    "face 0 references vertex -1, out of range [0, 4)");
}

TEST(ValidateMesh, NanCoordinate) {
  Vertices V = square_vertices();
  V(2, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_mesh_error(V, square_faces(), Kind::kNonFiniteVertex,
                    "vertex 2 has a non-finite coordinate");
}

TEST(ValidateMesh, InfCoordinate) {
  Vertices V = square_vertices();
  V(3, 0) = -std::numeric_limits<double>::infinity();
  expect_mesh_error(V, square_faces(), Kind::kNonFiniteVertex,
                    "vertex 3 has a non-finite coordinate (-inf, 1, 0)");
}

TEST(ValidateMesh, NonFiniteLooseVertexIsStillAnError) {
  Vertices V(5, 3);
  V.topRows(4) = square_vertices();
  V.row(4) << 0, std::numeric_limits<double>::infinity(), 0;
  expect_mesh_error(V, square_faces(), Kind::kNonFiniteVertex, "vertex 4");
}

TEST(ValidateMesh, RepeatedIndex) {
  Faces F = square_faces();
  F.row(1) << 0, 2, 2;
  expect_mesh_error(square_vertices(), F, Kind::kDegenerateFace,
                    "face 1 is degenerate: vertex 2 is repeated");
}

TEST(ValidateMesh, CollinearFace) {
  Vertices V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 3, 0, 0;
  Faces F(1, 3);
  F << 0, 1, 2;
  expect_mesh_error(V, F, Kind::kDegenerateFace, "face 0 is degenerate: zero area");
}

TEST(ValidateMesh, CoincidentVerticesFace) {
  Vertices V = square_vertices();
  V.row(3) = V.row(2);  // face 1 = (0, 2, 3) collapses onto an edge
  expect_mesh_error(V, square_faces(), Kind::kDegenerateFace, "face 1 is degenerate: zero area");
}

TEST(ValidateMesh, DegeneracyToleranceIsRelative) {
  // The same shape at any scale gets the same verdict.
  Vertices V(3, 3);
  Faces F(1, 3);
  F << 0, 1, 2;
  for (const double scale : {1e-9, 1.0, 1e9}) {
    SCOPED_TRACE(scale);
    V << 0, 0, 0, scale, 0, 0, 0.5 * scale, 1e-6 * scale, 0;  // 2A / l^2 = 1e-6
    EXPECT_NO_THROW(validate_mesh(V, F));
    EXPECT_THROW(validate_mesh(V, F, 1e-5), MeshError);
    V(2, 1) = 1e-14 * scale;  // below the default 1e-12
    EXPECT_THROW(validate_mesh(V, F), MeshError);
  }
}

TEST(ValidateMesh, EdgeSharedByThreeFaces) {
  // Three fins on edge (0, 1).
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  Faces F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  expect_mesh_error(V, F, Kind::kNonManifoldEdge,
                    "non-manifold edge (0, 1) is shared by 3 faces (0, 1, 2)");
}

TEST(ValidateMesh, InconsistentOrientation) {
  Faces F = square_faces();
  F.row(1) << 0, 3, 2;  // flipped: face 0 traverses 2 -> 0, and so does face 1
  expect_mesh_error(square_vertices(), F, Kind::kNonManifoldEdge,
                    "faces 0 and 1 have inconsistent orientation: both traverse edge (0, 2) as 2 -> 0");
}

TEST(ValidateMesh, DuplicateFace) {
  Faces F(3, 3);
  F << 0, 1, 2, 0, 2, 3, 1, 2, 0;  // face 2 repeats face 0, rotated
  expect_mesh_error(square_vertices(), F, Kind::kNonManifoldEdge, "inconsistent orientation");
}

TEST(ValidateMesh, BowtieVertex) {
  // Two triangles touching only at vertex 2.
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0, 2, 0, 1, 2, 0;
  Faces F(2, 3);
  F << 0, 1, 2, 2, 4, 3;
  expect_mesh_error(V, F, Kind::kNonManifoldVertex,
                    "non-manifold vertex 2: its faces form 2 separate fans");
}

TEST(ValidateMesh, TwoClosedSurfacesSharingAVertex) {
  // Two icosahedra touching at one vertex: every edge is manifold, vertex 0 is not.
  const MeshData a = icosphere(0);
  Vertices V(2 * a.V.rows() - 1, 3);
  V.topRows(a.V.rows()) = a.V;
  Faces F(2 * a.F.rows(), 3);
  F.topRows(a.F.rows()) = a.F;
  // Second copy: reflect through vertex 0 and map its vertex 0 onto ours.
  std::vector<int> map(static_cast<std::size_t>(a.V.rows()));
  int next = static_cast<int>(a.V.rows());
  for (int v = 0; v < a.V.rows(); ++v) {
    if (v == 0) {
      map[0] = 0;
      continue;
    }
    map[static_cast<std::size_t>(v)] = next;
    V.row(next++) = 2.0 * a.V.row(0) - a.V.row(v);
  }
  for (int f = 0; f < a.F.rows(); ++f) {
    // Point reflection flips orientation: swap two corners.
    F.row(a.F.rows() + f) << map[static_cast<std::size_t>(a.F(f, 0))],
        map[static_cast<std::size_t>(a.F(f, 2))], map[static_cast<std::size_t>(a.F(f, 1))];
  }
  expect_mesh_error(V, F, Kind::kNonManifoldVertex, "non-manifold vertex 0: its faces form 2");
}

TEST(ValidateMesh, LooseVerticesAreAllowed) {
  Vertices V(6, 3);
  V.topRows(4) = square_vertices();
  V.row(4) << 5, 5, 5;
  V.row(5) << -1, 0, 0;
  EXPECT_NO_THROW(validate_mesh(V, square_faces()));
}

TEST(ValidateFaceIndices, ChecksOnlyCountsAndRange) {
  Vertices V = square_vertices();
  V(0, 0) = std::numeric_limits<double>::quiet_NaN();
  Faces F = square_faces();
  F.row(1) << 0, 0, 0;
  EXPECT_NO_THROW(validate_face_indices(V, F));
  F(1, 1) = 9;
  EXPECT_THROW(validate_face_indices(V, F), MeshError);
  EXPECT_THROW(validate_face_indices(Vertices(0, 3), F), MeshError);
}

// The first failing check's MeshError, or nullopt-like empty kind.
template <typename Call>
MeshError caught(Call call) {
  try {
    call();
  } catch (const MeshError& e) {
    return e;
  }
  ADD_FAILURE() << "no MeshError thrown";
  return MeshError(Kind::kEmpty, "");
}

TEST(ValidateTriangleSoup, ChecksIndicesFinitenessAndRepeatsButNotManifoldness) {
  // A fin (an edge in three faces) and a zero-area face pass: the
  // per-triangle functions handle them.
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 2, 0, 0;
  Faces F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  EXPECT_NO_THROW(validate_triangle_soup(V, F));
  Vertices nan = V;
  nan(3, 2) = std::numeric_limits<double>::quiet_NaN();
  MeshError e = caught([&] { validate_triangle_soup(nan, F); });
  EXPECT_EQ(e.kind(), Kind::kNonFiniteVertex);
  EXPECT_THAT(e.what(), HasSubstr("vertex 3 has a non-finite coordinate"));
  Faces repeated = F;
  repeated.row(2) << 4, 0, 4;
  e = caught([&] { validate_triangle_soup(V, repeated); });
  EXPECT_EQ(e.kind(), Kind::kDegenerateFace);
  EXPECT_THAT(e.what(), HasSubstr("face 2 is degenerate: vertex 4 is repeated"));
  Faces out = F;
  out(0, 1) = 5;
  EXPECT_EQ(caught([&] { validate_triangle_soup(V, out); }).kind(), Kind::kIndexOutOfRange);
  EXPECT_EQ(caught([&] { validate_triangle_soup(V, Faces(0, 3)); }).kind(), Kind::kEmpty);
}

TEST(ValidateFaceArray, NegativeIndicesAndRepeatsNameTheFace) {
  Faces F(3, 3);
  F << 0, 1, 2, 2, 1, std::numeric_limits<int>::max(), 4, 5, 6;
  EXPECT_NO_THROW(validate_face_array(F));
  EXPECT_NO_THROW(validate_face_array(Faces(0, 3)));
  F(2, 1) = -7;
  MeshError e = caught([&] { validate_face_array(F); });
  EXPECT_EQ(e.kind(), Kind::kIndexOutOfRange);
  EXPECT_THAT(e.what(), HasSubstr("face 2 references vertex -7, a negative index"));
  F(2, 1) = 4;
  e = caught([&] { validate_face_array(F); });
  EXPECT_EQ(e.kind(), Kind::kDegenerateFace);
  EXPECT_THAT(e.what(), HasSubstr("face 2 is degenerate: vertex 4 is repeated"));
}

// --- TriangleMesh accessors -------------------------------------------------

TEST(TriangleMesh, CountsAndEdgesOfSquare) {
  const TriangleMesh mesh(square_vertices(), square_faces());
  EXPECT_EQ(mesh.num_vertices(), 4);
  EXPECT_EQ(mesh.num_faces(), 2);
  EXPECT_EQ(mesh.num_edges(), 5);
  TriangleMesh::Edges expected(5, 2);
  expected << 0, 1, 0, 2, 0, 3, 1, 2, 2, 3;
  EXPECT_EQ(mesh.edges(), expected);
  EXPECT_EQ(mesh.vertices(), square_vertices());
  EXPECT_EQ(mesh.faces(), square_faces());
}

TEST(TriangleMesh, FaceAdjacencyOfSquare) {
  const TriangleMesh mesh(square_vertices(), square_faces());
  Faces expected(2, 3);
  expected << -1, -1, 1,  // edges (0,1) (1,2) (2,0)
      0, -1, -1;          // edges (0,2) (2,3) (3,0)
  EXPECT_EQ(mesh.face_adjacency(), expected);
}

TEST(TriangleMesh, GridBoundaryAndOneRings) {
  // 2 x 2 cells, vertex (i, j) = i + 3 j:
  //   6 7 8
  //   3 4 5
  //   0 1 2
  const MeshData grid = grid_mesh(2, 2, 2.0, 2.0);
  const TriangleMesh mesh(grid.V, grid.F);
  EXPECT_EQ(mesh.num_edges(), 16);  // disk: V - E + F = 1
  EXPECT_THAT(mesh.boundary_vertices(), ElementsAre(0, 1, 2, 3, 5, 6, 7, 8));
  EXPECT_TRUE(mesh.is_boundary_vertex(3));
  EXPECT_FALSE(mesh.is_boundary_vertex(4));
  const auto loops = mesh.boundary_loops();
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_THAT(loops[0], ElementsAre(0, 1, 2, 5, 8, 7, 6, 3));  // counter-clockwise

  // Interior vertex 4: neighbours counter-clockwise are 1 5 8 7 3 0 (the
  // diagonals run (i, j)-(i+1, j+1)), cyclic with unspecified start.
  std::vector<int> ring = mesh.vertex_one_ring(4);
  ASSERT_EQ(ring.size(), 6u);
  std::rotate(ring.begin(), std::find(ring.begin(), ring.end(), 1), ring.end());
  EXPECT_THAT(ring, ElementsAre(1, 5, 8, 7, 3, 0));

  // Boundary vertices: from one boundary neighbour to the other.
  EXPECT_THAT(mesh.vertex_one_ring(0), ElementsAre(1, 4, 3));
  EXPECT_THAT(mesh.vertex_one_ring(2), ElementsAre(5, 1));
  EXPECT_THAT(mesh.vertex_one_ring(7), ElementsAre(6, 3, 4, 8));
  EXPECT_THROW(mesh.vertex_one_ring(9), std::out_of_range);
  EXPECT_THROW(mesh.vertex_one_ring(-1), std::out_of_range);
}

TEST(TriangleMesh, AnnulusHasTwoBoundaryLoops) {
  // 3 x 3 cells, vertex (i, j) = i + 4 j, without the middle cell (faces 8, 9).
  const MeshData grid = grid_mesh(3, 3);
  Faces F(grid.F.rows() - 2, 3);
  F << grid.F.topRows(8), grid.F.bottomRows(8);
  const TriangleMesh mesh(grid.V, F);
  const auto loops = mesh.boundary_loops();
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_THAT(loops[0], ElementsAre(0, 1, 2, 3, 7, 11, 15, 14, 13, 12, 8, 4));
  // The faces run clockwise around the hole.
  EXPECT_THAT(loops[1], ElementsAre(5, 9, 10, 6));
  EXPECT_EQ(mesh.boundary_vertices().size(), 16u);
}

TEST(TriangleMesh, ClosedSphere) {
  const MeshData s = icosphere(0);
  const TriangleMesh mesh(s.V, s.F);
  EXPECT_EQ(mesh.num_edges(), 30);
  EXPECT_TRUE(mesh.boundary_loops().empty());
  EXPECT_TRUE(mesh.boundary_vertices().empty());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const std::vector<int> ring = mesh.vertex_one_ring(v);
    ASSERT_EQ(ring.size(), 5u);
    // Consecutive neighbours (cyclically) span a face of v, oriented v, a, b.
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const int a = ring[k], b = ring[(k + 1) % ring.size()];
      bool found = false;
      for (int f = 0; f < s.F.rows(); ++f) {
        for (int c = 0; c < 3; ++c) {
          found |= s.F(f, c) == v && s.F(f, (c + 1) % 3) == a && s.F(f, (c + 2) % 3) == b;
        }
      }
      EXPECT_TRUE(found) << "vertex " << v << " neighbours " << a << ", " << b;
    }
  }
  const Faces A = mesh.face_adjacency();
  for (int f = 0; f < A.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int g = A(f, k);
      ASSERT_GE(g, 0);
      EXPECT_NE(g, f);
      EXPECT_TRUE((A.row(g).array() == f).any()) << "adjacency not symmetric";
    }
  }
}

TEST(TriangleMesh, LooseVertex) {
  Vertices V(5, 3);
  V.topRows(4) = square_vertices();
  V.row(4) << 3, 3, 3;
  const TriangleMesh mesh(V, square_faces());
  EXPECT_EQ(mesh.num_vertices(), 5);
  EXPECT_TRUE(mesh.is_loose_vertex(4));
  EXPECT_FALSE(mesh.is_loose_vertex(0));
  EXPECT_FALSE(mesh.is_boundary_vertex(4));
  EXPECT_TRUE(mesh.vertex_one_ring(4).empty());
  EXPECT_THAT(mesh.boundary_vertices(), ElementsAre(0, 1, 2, 3));
}

TEST(TriangleMesh, AnyFaceOrderBuilds) {
  // OpenMesh inserts faces one at a time; intermediate states may have
  // several fans per vertex. Every order of a valid mesh must be accepted.
  std::mt19937 rng(7);
  for (const MeshData& m : {grid_mesh(6, 5), icosphere(2), uv_sphere(9, 6)}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<int> order(static_cast<std::size_t>(m.F.rows()));
      std::iota(order.begin(), order.end(), 0);
      std::shuffle(order.begin(), order.end(), rng);
      Faces F(m.F.rows(), 3);
      for (int f = 0; f < m.F.rows(); ++f) F.row(f) = m.F.row(order[static_cast<std::size_t>(f)]);
      const TriangleMesh mesh(m.V, F);
      ASSERT_EQ(mesh.num_faces(), m.F.rows());
      ASSERT_EQ(mesh.num_vertices() - mesh.num_edges() + mesh.num_faces(),
                mesh.boundary_loops().empty() ? 2 : 1);
    }
  }
}

// ---- triangulate_polygons

// One polygon through the points (x, y, 0) in order: its vertices and corners 0..k-1.
struct Polygon {
  Vertices V;
  Eigen::VectorXi corners, sizes;
};

Polygon planar_polygon(const std::vector<std::pair<double, double>>& points) {
  Polygon p{Vertices(static_cast<Eigen::Index>(points.size()), 3), Eigen::VectorXi(), Eigen::VectorXi(1)};
  for (std::size_t i = 0; i < points.size(); ++i) {
    p.V.row(static_cast<Eigen::Index>(i)) << points[i].first, points[i].second, 0.0;
  }
  p.corners = Eigen::VectorXi::LinSpaced(p.V.rows(), 0, static_cast<int>(p.V.rows()) - 1);
  p.sizes(0) = static_cast<int>(p.V.rows());
  return p;
}

// Every triangle faces +z with 2 area / longest^2 above `quality`; the areas add up to `area`.
void expect_tiling(const Polygon& p, const Faces& T, double area, double quality) {
  ASSERT_EQ(T.rows(), p.V.rows() - 2);
  double sum = 0.0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const Eigen::Vector3d a = p.V.row(p.corners(T(t, 0))), b = p.V.row(p.corners(T(t, 1))),
                          c = p.V.row(p.corners(T(t, 2)));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double longest_sq = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    EXPECT_GT(n.z(), 0.0) << "triangle " << t;
    EXPECT_GT(n.norm() / longest_sq, quality) << "triangle " << t;
    sum += n.z() / 2.0;
  }
  EXPECT_NEAR(sum, area, 1e-12 * area);
}

TEST(TriangulatePolygons, CollinearCornersGetNoZeroAreaTriangle) {
  // A 4 x 1 rectangle with three corners on each long side and one on each
  // short side (what Dissolve Faces leaves of a 4 x 2 grid): every corner
  // but the four of the rectangle is flat, and a fan from any corner
  // would make zero-area triangles.
  const Polygon p = planar_polygon({{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {4, 0.5}, {4, 1}, {3, 1},
                                    {2, 1}, {1, 1}, {0, 1}, {0, 0.5}});
  const Faces T = triangulate_polygons(p.V, p.corners, p.sizes);
  expect_tiling(p, T, 4.0, 0.1);
  validate_mesh(p.V, T);  // the corners are the vertices here
}

TEST(TriangulatePolygons, NonConvexPolygonStaysInside) {
  // An L with collinear corners along its inner edges: no triangle may
  // cross the notch, so the areas add up to the L's, all facing up.
  const Polygon p = planar_polygon({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {1, 3}, {0, 3}, {0, 2}, {0, 1}});
  expect_tiling(p, triangulate_polygons(p.V, p.corners, p.sizes), 4.0, 0.05);
}

TEST(TriangulatePolygons, SeveralPolygonsKeepTheirCornersAndOrder) {
  // A triangle, then a quad listed from corner 3 on: rows name corners, not vertices.
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0;
  Eigen::VectorXi corners(7), sizes(2);
  corners << 1, 4, 2, 0, 1, 2, 3;
  sizes << 3, 4;
  const Faces T = triangulate_polygons(V, corners, sizes);
  ASSERT_EQ(T.rows(), 3);
  EXPECT_THAT(std::vector<int>({T(0, 0), T(0, 1), T(0, 2)}), ElementsAre(0, 1, 2));
  for (int t = 1; t < 3; ++t) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(T(t, k), 3);
      EXPECT_LT(T(t, k), 7);
    }
  }
}

TEST(TriangulatePolygons, AllCollinearPolygonStillGetsItsTriangles) {
  const Polygon p = planar_polygon({{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}});
  const Faces T = triangulate_polygons(p.V, p.corners, p.sizes);
  EXPECT_EQ(T.rows(), 3);
  EXPECT_GE(T.minCoeff(), 0);
  EXPECT_LT(T.maxCoeff(), 5);
}

TEST(TriangulatePolygons, BadInputIsRefusedNamingTheElement) {
  Polygon p = planar_polygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  Eigen::VectorXi two(1);
  two << 2;
  EXPECT_THROW(triangulate_polygons(p.V, p.corners.head(2), two), std::invalid_argument);
  Eigen::VectorXi three(1);
  three << 3;
  EXPECT_THROW(triangulate_polygons(p.V, p.corners, three), std::invalid_argument);  // 4 corners given
  Eigen::VectorXi corners = p.corners;
  corners(2) = 7;
  try {
    triangulate_polygons(p.V, corners, p.sizes);
    ADD_FAILURE() << "no MeshError for vertex 7 of 4";
  } catch (const MeshError& e) {
    EXPECT_EQ(e.kind(), Kind::kIndexOutOfRange);
    EXPECT_THAT(e.what(), HasSubstr("references vertex 7"));
  }
  p.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    triangulate_polygons(p.V, p.corners, p.sizes);
    ADD_FAILURE() << "no MeshError for a NaN vertex";
  } catch (const MeshError& e) {
    EXPECT_EQ(e.kind(), Kind::kNonFiniteVertex);
    EXPECT_THAT(e.what(), HasSubstr("vertex 3 has a non-finite coordinate"));
  }
}

}  // namespace
}  // namespace depict::geometry
