// Tests for depict/geometry/primitives.h: counts, validity, orientation.
#include "depict/geometry/primitives.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "depict/geometry/normals.h"
#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Signed volume enclosed by a closed mesh; > 0 when faces point outward.
double signed_volume(const MeshData& m) {
  double volume = 0.0;
  for (int f = 0; f < m.F.rows(); ++f) {
    volume += m.V.row(m.F(f, 0)).dot(m.V.row(m.F(f, 1)).cross(m.V.row(m.F(f, 2)))) / 6.0;
  }
  return volume;
}

TEST(GridMesh, CountsPositionsAndOrientation) {
  const MeshData m = grid_mesh(4, 3, 2.0, 1.5);
  ASSERT_EQ(m.V.rows(), 5 * 4);
  ASSERT_EQ(m.F.rows(), 2 * 4 * 3);
  EXPECT_NO_THROW(validate_mesh(m.V, m.F));
  EXPECT_EQ(m.V.row(0), Eigen::RowVector3d(0, 0, 0));
  EXPECT_EQ(m.V.row(4), Eigen::RowVector3d(2.0, 0, 0));
  EXPECT_EQ(m.V.row(19), Eigen::RowVector3d(2.0, 1.5, 0));
  EXPECT_DOUBLE_EQ(m.V(2 + 1 * 5, 0), 1.0);  // vertex (i, j) = i + j (nx + 1)
  EXPECT_DOUBLE_EQ(m.V(2 + 1 * 5, 1), 0.5);
  EXPECT_TRUE((m.V.col(2).array() == 0.0).all());
  const Normals FN = face_normals(m.V, m.F);
  EXPECT_TRUE((FN.col(2).array() == 1.0).all());
  const TriangleMesh mesh(m.V, m.F);
  EXPECT_EQ(mesh.boundary_loops().size(), 1u);
  EXPECT_EQ(mesh.num_vertices() - mesh.num_edges() + mesh.num_faces(), 1);
}

TEST(GridMesh, SingleCell) {
  const MeshData m = grid_mesh(1, 1);
  Faces expected(2, 3);
  expected << 0, 1, 3, 0, 3, 2;
  EXPECT_EQ(m.F, expected);
}

TEST(GridMesh, RejectsBadArguments) {
  EXPECT_THROW(grid_mesh(0, 3), std::invalid_argument);
  EXPECT_THROW(grid_mesh(3, -1), std::invalid_argument);
  EXPECT_THROW(grid_mesh(3, 3, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(grid_mesh(3, 3, 1.0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(grid_mesh(100000, 100000), std::invalid_argument);
}

TEST(Icosphere, CountsAndUnitRadius) {
  for (int s = 0; s <= 4; ++s) {
    SCOPED_TRACE(s);
    const MeshData m = icosphere(s);
    const int power = 1 << (2 * s);
    ASSERT_EQ(m.V.rows(), 10 * power + 2);
    ASSERT_EQ(m.F.rows(), 20 * power);
    EXPECT_LT((m.V.rowwise().norm().array() - 1.0).abs().maxCoeff(), 1e-15);
    const TriangleMesh mesh(m.V, m.F);  // validates
    EXPECT_TRUE(mesh.boundary_loops().empty());
    EXPECT_EQ(mesh.num_vertices() - mesh.num_edges() + mesh.num_faces(), 2);
    EXPECT_GT(signed_volume(m), 0.0);
  }
  EXPECT_NEAR(signed_volume(icosphere(5)), 4.0 * kPi / 3.0, 1e-2);
}

TEST(Icosphere, IcosahedronIsRegular) {
  const MeshData m = icosphere(0);
  const TriangleMesh mesh(m.V, m.F);
  const TriangleMesh::Edges E = mesh.edges();
  const double first = (m.V.row(E(0, 0)) - m.V.row(E(0, 1))).norm();
  for (int e = 0; e < E.rows(); ++e) {
    EXPECT_NEAR((m.V.row(E(e, 0)) - m.V.row(E(e, 1))).norm(), first, 1e-15);
  }
  // Edge of the icosahedron inscribed in the unit sphere.
  EXPECT_NEAR(first, 4.0 / std::sqrt(10.0 + 2.0 * std::sqrt(5.0)), 1e-15);
}

TEST(Icosphere, RejectsBadArguments) {
  EXPECT_THROW(icosphere(-1), std::invalid_argument);
  EXPECT_THROW(icosphere(11), std::invalid_argument);
}

TEST(UvSphere, CountsPolesAndValidity) {
  const MeshData m = uv_sphere(8, 5);
  ASSERT_EQ(m.V.rows(), 8 * 4 + 2);
  ASSERT_EQ(m.F.rows(), 2 * 8 * 4);
  EXPECT_EQ(m.V.row(0), Eigen::RowVector3d(0, 0, 1));
  EXPECT_EQ(m.V.row(m.V.rows() - 1), Eigen::RowVector3d(0, 0, -1));
  EXPECT_LT((m.V.rowwise().norm().array() - 1.0).abs().maxCoeff(), 1e-15);
  const TriangleMesh mesh(m.V, m.F);
  EXPECT_TRUE(mesh.boundary_loops().empty());
  EXPECT_EQ(mesh.num_vertices() - mesh.num_edges() + mesh.num_faces(), 2);
  EXPECT_EQ(mesh.vertex_one_ring(0).size(), 8u);
  EXPECT_GT(signed_volume(m), 0.0);
  const MeshData minimal = uv_sphere(3, 2);
  EXPECT_NO_THROW(validate_mesh(minimal.V, minimal.F));
  EXPECT_GT(signed_volume(minimal), 0.0);
}

TEST(UvSphere, RejectsBadArguments) {
  EXPECT_THROW(uv_sphere(2, 5), std::invalid_argument);
  EXPECT_THROW(uv_sphere(5, 1), std::invalid_argument);
}

}  // namespace
}  // namespace depict::geometry
