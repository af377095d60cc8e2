// Tests for depict/geometry/normals.h.
#include "depict/geometry/normals.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

TEST(Normals, PlanarGridPointsUp) {
  const MeshData m = grid_mesh(4, 3, 2.0, 1.0);
  const Normals FN = face_normals(m.V, m.F);
  const Normals VN = vertex_normals(m.V, m.F);
  ASSERT_EQ(FN.rows(), m.F.rows());
  ASSERT_EQ(VN.rows(), m.V.rows());
  for (int f = 0; f < FN.rows(); ++f) EXPECT_EQ(FN.row(f), Eigen::RowVector3d(0, 0, 1));
  for (int v = 0; v < VN.rows(); ++v) EXPECT_EQ(VN.row(v), Eigen::RowVector3d(0, 0, 1));
}

TEST(Normals, IcosphereVertexNormalsAreThePositions) {
  const MeshData m = icosphere(3);
  const Normals VN = vertex_normals(m.V, m.F);
  for (int v = 0; v < VN.rows(); ++v) {
    EXPECT_NEAR(VN.row(v).norm(), 1.0, 1e-14);
    EXPECT_GT(VN.row(v).dot(m.V.row(v)), 0.9999) << "vertex " << v;
  }
  // The icosahedron is vertex-transitive: there normals are exact.
  const MeshData ico = icosphere(0);
  EXPECT_LT((vertex_normals(ico.V, ico.F) - ico.V).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Normals, FaceNormalsAreUnitAndOutward) {
  const MeshData m = uv_sphere(12, 8);
  const Normals FN = face_normals(m.V, m.F);
  for (int f = 0; f < FN.rows(); ++f) {
    const Eigen::RowVector3d centroid =
        (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3.0;
    EXPECT_NEAR(FN.row(f).norm(), 1.0, 1e-14);
    EXPECT_GT(FN.row(f).dot(centroid.normalized()), 0.95) << "face " << f;
  }
}

TEST(Normals, VertexNormalIsAreaWeighted) {
  // Vertex 0 is in face (0, 1, 2) of area 1, normal +z, and face (1, 0, 3)
  // of area 1/2, normal +y: n_0 = (0, 1/2, 1) / |.| = (0, 1, 2) / sqrt(5).
  Vertices V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 1;
  Faces F(2, 3);
  F << 0, 1, 2, 1, 0, 3;
  const Normals FN = face_normals(V, F);
  EXPECT_LT((FN.row(0) - Eigen::RowVector3d(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((FN.row(1) - Eigen::RowVector3d(0, 1, 0)).norm(), 1e-15);
  const Normals VN = vertex_normals(V, F);
  const Eigen::RowVector3d expected = Eigen::RowVector3d(0, 1, 2) / std::sqrt(5.0);
  EXPECT_LT((VN.row(0) - expected).norm(), 1e-15);
  EXPECT_LT((VN.row(1) - expected).norm(), 1e-15);
  EXPECT_LT((VN.row(2) - Eigen::RowVector3d(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((VN.row(3) - Eigen::RowVector3d(0, 1, 0)).norm(), 1e-15);
}

TEST(Normals, LooseVertexAndDegenerateFaceGetZero) {
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 7, 7, 7;
  Faces F(2, 3);
  F << 0, 1, 2, 0, 1, 3;  // face 1 is collinear
  const Normals FN = face_normals(V, F);
  EXPECT_EQ(FN.row(1), Eigen::RowVector3d::Zero());
  const Normals VN = vertex_normals(V, F);
  EXPECT_EQ(VN.row(4), Eigen::RowVector3d::Zero());  // loose
  EXPECT_EQ(VN.row(3), Eigen::RowVector3d::Zero());  // only in the degenerate face
  EXPECT_EQ(VN.row(0), Eigen::RowVector3d(0, 0, 1));
  EXPECT_TRUE(FN.allFinite() && VN.allFinite());
}

TEST(Normals, ChecksIndices) {
  Vertices V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Faces F(1, 3);
  F << 0, 1, 3;
  EXPECT_THROW(face_normals(V, F), MeshError);
  EXPECT_THROW(vertex_normals(V, F), MeshError);
}

}  // namespace
}  // namespace depict::geometry
