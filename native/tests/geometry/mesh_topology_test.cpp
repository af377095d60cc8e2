// Tests for depict/geometry/mesh_topology.h: exact connectivity of small
// meshes derived by hand, then agreement with TriangleMesh's OpenMesh
// answers on generated meshes with and without boundary.
#include "depict/geometry/mesh_topology.h"

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Kind = MeshError::Kind;

std::vector<int> to_vector(IndexRange r) { return {r.begin(), r.end()}; }

Faces faces(std::initializer_list<std::array<int, 3>> rows) {
  Faces F(static_cast<Eigen::Index>(rows.size()), 3);
  Eigen::Index f = 0;
  for (const auto& r : rows) F.row(f++) << r[0], r[1], r[2];
  return F;
}

Kind kind_of_error(int n, const Faces& F) {
  try {
    MeshTopology(n, F).boundary_loops();
  } catch (const MeshError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no MeshError";
  return Kind::kEmpty;
}

TEST(MeshTopology, Tetrahedron) {
  const Faces F = faces({{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}});
  const MeshTopology t(4, F);
  EXPECT_EQ(t.num_vertices(), 4);
  EXPECT_EQ(t.num_faces(), 4);
  ASSERT_EQ(t.num_edges(), 6);
  MeshTopology::Edges E(6, 2);
  E << 0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3;
  EXPECT_EQ(t.edges(), E);
  const Faces adjacency = faces({{1, 3, 2}, {2, 3, 0}, {0, 3, 1}, {1, 2, 0}});
  EXPECT_EQ(t.face_adjacency(), adjacency);
  const Faces face_edges = faces({{0, 3, 1}, {2, 4, 0}, {1, 5, 2}, {4, 5, 3}});
  EXPECT_EQ(t.face_edges(), face_edges);
  EXPECT_THAT(to_vector(t.neighbours(0)), ElementsAre(1, 2, 3));
  EXPECT_THAT(to_vector(t.neighbours(2)), ElementsAre(0, 1, 3));
  EXPECT_THAT(to_vector(t.neighbour_edges(2)), ElementsAre(1, 3, 5));
  EXPECT_THAT(to_vector(t.vertex_faces(0)), ElementsAre(0, 1, 2));
  EXPECT_THAT(to_vector(t.vertex_faces(3)), ElementsAre(1, 2, 3));
  for (int e = 0; e < 6; ++e) {
    EXPECT_EQ(t.edge(E(e, 0), E(e, 1)), e);
    EXPECT_EQ(t.edge(E(e, 1), E(e, 0)), e);
    EXPECT_FALSE(t.is_boundary_edge(e));
  }
  EXPECT_EQ(t.edge(1, 1), -1);
  EXPECT_EQ(t.edge(-1, 0), -1);
  EXPECT_EQ(t.edge(0, 4), -1);
  EXPECT_TRUE(t.boundary_loops().empty());
}

TEST(MeshTopology, OpenStrip) {
  // 3 5 4 on top of 0 1 2 (y = 1 over y = 0), faces counter-clockwise from +z:
  //   3 - 4 - 5
  //   | / | / |
  //   0 - 1 - 2
  const Faces F = faces({{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}});
  const MeshTopology t(6, F);
  ASSERT_EQ(t.num_edges(), 9);  // disk: V - E + F = 1
  MeshTopology::Edges E(9, 2);
  E << 0, 1, 0, 3, 0, 4, 1, 2, 1, 4, 1, 5, 2, 5, 3, 4, 4, 5;
  EXPECT_EQ(t.edges(), E);
  EXPECT_EQ(t.face_adjacency(), faces({{-1, 3, 1}, {0, -1, -1}, {-1, -1, 3}, {2, -1, 0}}));
  EXPECT_THAT(to_vector(t.neighbours(1)), ElementsAre(0, 2, 4, 5));
  EXPECT_THAT(to_vector(t.neighbours(3)), ElementsAre(0, 4));
  std::vector<bool> boundary;
  for (int e = 0; e < 9; ++e) boundary.push_back(t.is_boundary_edge(e));
  EXPECT_THAT(boundary, ElementsAre(true, true, false, true, false, false, true, true, true));
  const auto loops = t.boundary_loops();
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_THAT(loops[0], ElementsAre(0, 1, 2, 5, 4, 3));  // counter-clockwise, as the faces run
  EXPECT_EQ(t.edge(0, 5), -1);
  EXPECT_EQ(t.edge(5, 2), 6);
}

TEST(MeshTopology, AnnulusLoopsRunAsTheFaces) {
  // 3 x 3 cells, vertex (i, j) = i + 4 j, without the middle cell.
  const MeshData grid = grid_mesh(3, 3);
  Faces F(grid.F.rows() - 2, 3);
  F << grid.F.topRows(8), grid.F.bottomRows(8);
  const MeshTopology t(16, F);
  const auto loops = t.boundary_loops();
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_THAT(loops[0], ElementsAre(0, 1, 2, 3, 7, 11, 15, 14, 13, 12, 8, 4));
  EXPECT_THAT(loops[1], ElementsAre(5, 9, 10, 6));  // clockwise around the hole
  EXPECT_EQ(t.num_edges(), 16 + F.rows());          // V - E + F = 0
}

TEST(MeshTopology, LooseVertexHasNoNeighbours) {
  const MeshTopology t(4, faces({{0, 1, 2}}));
  EXPECT_TRUE(t.neighbours(3).empty());
  EXPECT_TRUE(t.vertex_faces(3).empty());
  EXPECT_EQ(t.edge(3, 0), -1);
  EXPECT_THAT(t.boundary_loops(), ElementsAre(ElementsAre(0, 1, 2)));
  const MeshTopology empty;
  EXPECT_EQ(empty.num_vertices(), 0);
  EXPECT_EQ(empty.num_edges(), 0);
  EXPECT_TRUE(empty.boundary_loops().empty());
}

TEST(MeshTopology, RejectsWhatItCannotRepresent) {
  EXPECT_EQ(kind_of_error(3, faces({{0, 1, 3}})), Kind::kIndexOutOfRange);
  EXPECT_EQ(kind_of_error(3, faces({{0, -1, 2}})), Kind::kIndexOutOfRange);
  EXPECT_EQ(kind_of_error(3, faces({{0, 1, 1}})), Kind::kDegenerateFace);
  // Edge (0, 1) in three faces, and twice the same way.
  EXPECT_EQ(kind_of_error(5, faces({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}})), Kind::kNonManifoldEdge);
  EXPECT_EQ(kind_of_error(4, faces({{0, 1, 2}, {0, 1, 3}})), Kind::kNonManifoldEdge);
  // Two triangles meeting at vertex 0: built, but its boundary is not loops.
  EXPECT_EQ(kind_of_error(5, faces({{0, 1, 2}, {0, 3, 4}})), Kind::kNonManifoldVertex);
  try {
    MeshTopology(4, faces({{0, 1, 2}, {0, 1, 3}}));
    ADD_FAILURE() << "no MeshError";
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), HasSubstr("faces 0 and 1 have inconsistent orientation: both traverse edge (0, 1)"));
  }
}

// Every answer against TriangleMesh's (OpenMesh) on one mesh.
void expect_agreement(const MeshData& mesh) {
  const TriangleMesh reference(mesh.V, mesh.F);
  const MeshTopology t(mesh.V.rows(), mesh.F);
  ASSERT_EQ(t.num_edges(), reference.num_edges());
  EXPECT_EQ(t.edges(), reference.edges());
  EXPECT_EQ(t.face_adjacency(), reference.face_adjacency());
  EXPECT_EQ(t.boundary_loops(), reference.boundary_loops());
  for (int v = 0; v < t.num_vertices(); ++v) {
    std::vector<int> ring = reference.vertex_one_ring(v);
    std::sort(ring.begin(), ring.end());
    ASSERT_EQ(to_vector(t.neighbours(v)), ring) << "vertex " << v;
    std::vector<int> star;
    for (int f = 0; f < t.num_faces(); ++f) {
      if ((mesh.F.row(f).array() == v).any()) star.push_back(f);
    }
    ASSERT_EQ(to_vector(t.vertex_faces(v)), star) << "vertex " << v;
  }
  for (int f = 0; f < t.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int e = t.face_edges()(f, k);
      EXPECT_EQ(e, t.edge(mesh.F(f, k), mesh.F(f, (k + 1) % 3)));
      EXPECT_EQ(t.is_boundary_edge(e), t.face_adjacency()(f, k) < 0);
    }
  }
}

TEST(MeshTopology, AgreesWithTriangleMeshOnASphere) { expect_agreement(uv_sphere(24, 12)); }

TEST(MeshTopology, AgreesWithTriangleMeshOnAShuffledGridWithHoles) {
  // A 12 x 9 grid without every fifth cell, vertices renumbered and faces
  // shuffled and rotated, so that no answer follows from the grid's order.
  const MeshData grid = grid_mesh(12, 9);
  std::mt19937 rng(7);
  std::vector<int> order(static_cast<std::size_t>(grid.V.rows()));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index f = 0; f < grid.F.rows(); f += 2) {
    if ((f / 2) % 5 != 3) kept.insert(kept.end(), {f, f + 1});
  }
  std::shuffle(kept.begin(), kept.end(), rng);
  MeshData mesh;
  mesh.V.resize(grid.V.rows(), 3);
  for (Eigen::Index v = 0; v < grid.V.rows(); ++v) mesh.V.row(order[static_cast<std::size_t>(v)]) = grid.V.row(v);
  mesh.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const int r = static_cast<int>(i % 3);
    for (int k = 0; k < 3; ++k) {
      mesh.F(static_cast<Eigen::Index>(i), k) = order[static_cast<std::size_t>(grid.F(kept[i], (k + r) % 3))];
    }
  }
  expect_agreement(mesh);
  EXPECT_GT(MeshTopology(mesh.V.rows(), mesh.F).boundary_loops().size(), 10u);
}

TEST(TriangleMesh, TopologyIsTheMeshs) {
  const MeshData s = icosphere(1);
  const TriangleMesh mesh(s.V, s.F);
  const MeshTopology& t = mesh.topology();
  EXPECT_EQ(&t, &mesh.topology());  // built once
  EXPECT_EQ(t.face_adjacency(), mesh.face_adjacency());
  EXPECT_EQ(t.num_vertices(), mesh.num_vertices());
}

}  // namespace
}  // namespace depict::geometry
