// Tests for depict/geometry/laplacian.h against hand-computed values and
// exact identities (linear precision, zero row sums, area partition).
#include "depict/geometry/laplacian.h"

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

Eigen::MatrixXd dense(const SparseMatrix& A) { return Eigen::MatrixXd(A); }

double surface_area(const Vertices& V, const Faces& F) {
  double total = 0.0;
  for (int f = 0; f < F.rows(); ++f) {
    total += 0.5 * (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).norm();
  }
  return total;
}

// Planar grid with interior vertices moved at random inside the plane, so
// that triangles are irregular (some obtuse) but the mesh stays valid.
MeshData jittered_grid(int nx, int ny, unsigned seed) {
  MeshData m = grid_mesh(nx, ny, 2.0, 1.5);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int j = 1; j < ny; ++j) {
    for (int i = 1; i < nx; ++i) {
      m.V(i + j * (nx + 1), 0) += jitter(rng) * 2.0 / nx;
      m.V(i + j * (nx + 1), 1) += jitter(rng) * 1.5 / ny;
    }
  }
  return m;
}

// Two triangles sharing interior edge (0, 1); all cotangents by hand:
//   face (0, 1, 2), p2 = (1, 2): cot at 0 = 1/2, at 1 = 1/2, at 2 = 3/4
//   face (1, 0, 3), p3 = (1/2, -1): cot at 0 = 1/2, at 1 = 3/2, at 3 = 1/8
struct Kite {
  Vertices V;
  Faces F;
  Kite() : V(4, 3), F(2, 3) {
    V << 0, 0, 0, 2, 0, 0, 1, 2, 0, 0.5, -1, 0;
    F << 0, 1, 2, 1, 0, 3;
  }
};

TEST(CotanLaplacian, TwoTrianglesByHand) {
  const Kite k;
  const Eigen::MatrixXd L = dense(cotan_laplacian(k.V, k.F));
  Eigen::Matrix4d expected;
  const double l01 = (0.75 + 0.125) / 2;  // interior edge: both cotangents
  const double l02 = 0.5 / 2, l12 = 0.5 / 2;  // boundary edges: one each
  const double l03 = 1.5 / 2, l13 = 0.5 / 2;
  expected << 0, l01, l02, l03,  //
      l01, 0, l12, l13,          //
      l02, l12, 0, 0,            //
      l03, l13, 0, 0;
  expected.diagonal() = -expected.rowwise().sum();
  EXPECT_NEAR((L - expected).cwiseAbs().maxCoeff(), 0.0, 1e-15) << L;
  EXPECT_DOUBLE_EQ(L(0, 0), -1.4375);
  EXPECT_DOUBLE_EQ(L(3, 3), -1.0);
}

TEST(CotanLaplacian, SymmetricZeroRowSumsNegativeSemidefinite) {
  for (const MeshData& m : {icosphere(2), uv_sphere(12, 7), jittered_grid(6, 5, 1)}) {
    const SparseMatrix L = cotan_laplacian(m.V, m.F);
    ASSERT_EQ(L.rows(), m.V.rows());
    ASSERT_EQ(L.cols(), m.V.rows());
    EXPECT_EQ((L - SparseMatrix(L.transpose())).norm(), 0.0);  // exactly symmetric
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(L.rows());
    EXPECT_LT((L * ones).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_TRUE((dense(L).diagonal().array() < 0).all());
    // -L is positive semi-definite: eigenvalues of L are <= 0.
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(dense(L));
    EXPECT_LT(eig.eigenvalues().maxCoeff(), 1e-10);
    EXPECT_LT(eig.eigenvalues().minCoeff(), -1e-3);
  }
}

TEST(CotanLaplacian, DirichletEnergyOfLinearFunction) {
  // -x^T L x = integral of |grad x|^2 = |grad|^2 * area for linear x.
  const MeshData m = jittered_grid(5, 4, 3);
  const Eigen::VectorXd x = 3.0 * m.V.col(0) - 2.0 * m.V.col(1);
  const double energy = -x.dot(cotan_laplacian(m.V, m.F) * x);
  EXPECT_NEAR(energy, 13.0 * 2.0 * 1.5, 1e-12);
}

TEST(CotanLaplacian, LinearFunctionsVanishAtInteriorVertices) {
  const MeshData m = jittered_grid(7, 5, 2);
  const SparseMatrix L = cotan_laplacian(m.V, m.F);
  const Eigen::VectorXd x = 3.0 * m.V.col(0) - 2.0 * m.V.col(1) + Eigen::VectorXd::Constant(m.V.rows(), 1.0);
  const Eigen::VectorXd Lx = L * x;
  const TriangleMesh mesh(m.V, m.F);
  double boundary_max = 0.0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (mesh.is_boundary_vertex(v)) {
      boundary_max = std::max(boundary_max, std::abs(Lx(v)));
    } else {
      EXPECT_NEAR(Lx(v), 0.0, 1e-12) << "interior vertex " << v;
    }
  }
  EXPECT_GT(boundary_max, 0.1);  // boundary rows are not harmonic: the test can fail
}

TEST(CotanLaplacian, MeanCurvatureOfUnitSphere) {
  // Meyer et al.: (L x)_i / A_i approximates the Laplace-Beltrami of the
  // position, -2 H n = -2 x on the unit sphere.
  const MeshData m = icosphere(4);
  const Vertices LV = cotan_laplacian(m.V, m.F) * m.V;
  const Eigen::VectorXd A = mixed_voronoi_areas(m.V, m.F);
  for (int v = 0; v < m.V.rows(); ++v) {
    const Eigen::RowVector3d pointwise = LV.row(v) / A(v);
    EXPECT_LT((pointwise + 2.0 * m.V.row(v)).norm(), 2e-2) << "vertex " << v;
  }
}

TEST(CotanLaplacian, ChecksIndices) {
  Kite k;
  k.F(1, 2) = 4;
  EXPECT_THROW(cotan_laplacian(k.V, k.F), MeshError);
  EXPECT_THROW(mixed_voronoi_areas(k.V, k.F), MeshError);
  EXPECT_THROW(bilaplacian(k.V, k.F), MeshError);
  EXPECT_THROW(cotan_laplacian(Vertices(0, 3), Faces(0, 3)), MeshError);
}

TEST(CotanLaplacian, DegenerateTrianglesStayFinite) {
  Vertices V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, 1e-300, 0, 0.5, 0, 0;
  Vertices point = V;
  point.row(3) = point.row(1) = point.row(0);
  for (const Eigen::RowVector3i& face : {Eigen::RowVector3i(0, 1, 2),    // sliver cap
                                        Eigen::RowVector3i(0, 1, 3)}) { // collinear
    Faces F(1, 3);
    F.row(0) = face;
    SCOPED_TRACE(::testing::Message() << face);
    EXPECT_TRUE(dense(cotan_laplacian(V, F)).allFinite());
    const Eigen::VectorXd A = mixed_voronoi_areas(V, F);
    EXPECT_TRUE(A.allFinite());
    EXPECT_NEAR(A.sum(), surface_area(V, F), 1e-300);
    EXPECT_TRUE(dense(bilaplacian(V, F)).allFinite());
  }
  // Three distinct vertices at one point contribute nothing.
  const Faces F = (Faces(1, 3) << 0, 1, 3).finished();
  EXPECT_EQ(dense(cotan_laplacian(point, F)).norm(), 0.0);
  EXPECT_EQ(mixed_voronoi_areas(point, F).norm(), 0.0);
}

// The audit's cases: a NaN vertex came back as NaN entries, and a face
// naming one vertex twice was accepted. Both are MeshErrors naming the
// vertex or the face, from all three functions.
TEST(CotanLaplacian, NonFiniteVertexIsAMeshErrorNamingIt) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), kInf, -kInf}) {
    Kite k;
    k.V(2, 1) = bad;
    for (const auto& call : {+[](const Kite& m) { (void)cotan_laplacian(m.V, m.F); },
                             +[](const Kite& m) { (void)mixed_voronoi_areas(m.V, m.F); },
                             +[](const Kite& m) { (void)bilaplacian(m.V, m.F); }}) {
      try {
        call(k);
        ADD_FAILURE() << "no MeshError for a coordinate " << bad;
      } catch (const MeshError& e) {
        EXPECT_EQ(e.kind(), MeshError::Kind::kNonFiniteVertex);
        EXPECT_NE(std::string(e.what()).find("vertex 2 "), std::string::npos) << e.what();
      }
    }
  }
}

TEST(CotanLaplacian, FaceWithARepeatedVertexIsAMeshErrorNamingIt) {
  Kite k;
  k.F.row(1) << 1, 3, 1;
  for (const auto& call : {+[](const Kite& m) { (void)cotan_laplacian(m.V, m.F); },
                           +[](const Kite& m) { (void)mixed_voronoi_areas(m.V, m.F); },
                           +[](const Kite& m) { (void)bilaplacian(m.V, m.F); }}) {
    try {
      call(k);
      ADD_FAILURE() << "no MeshError for face (1, 3, 1)";
    } catch (const MeshError& e) {
      EXPECT_EQ(e.kind(), MeshError::Kind::kDegenerateFace);
      EXPECT_NE(std::string(e.what()).find("face 1 "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("vertex 1 is repeated"), std::string::npos) << e.what();
    }
  }
}

TEST(MixedVoronoiAreas, AcuteTriangleByHand) {
  // p0 = (0,0), p1 = (2,0), p2 = (1,2); circumcentre (1, 3/4). Vertex 0's
  // Voronoi region is the quad (0,0) (1,0) (1,3/4) (1/2,1): area 11/16.
  Vertices V(3, 3);
  V << 0, 0, 0, 2, 0, 0, 1, 2, 0;
  Faces F(1, 3);
  F << 0, 1, 2;
  const Eigen::VectorXd A = mixed_voronoi_areas(V, F);
  EXPECT_NEAR(A(0), 11.0 / 16.0, 1e-15);
  EXPECT_NEAR(A(1), 11.0 / 16.0, 1e-15);
  EXPECT_NEAR(A(2), 10.0 / 16.0, 1e-15);
}

TEST(MixedVoronoiAreas, ObtuseTriangleByHand) {
  // Obtuse at p2 = (1, 1): area 2, so 1 to p2 and 1/2 to each other corner.
  // (The circumcentre lies outside, so Voronoi regions would not apply.)
  Vertices V(3, 3);
  V << 0, 0, 0, 4, 0, 0, 1, 1, 0;
  Faces F(1, 3);
  F << 0, 1, 2;
  const Eigen::VectorXd A = mixed_voronoi_areas(V, F);
  EXPECT_DOUBLE_EQ(A(2), 1.0);
  EXPECT_DOUBLE_EQ(A(0), 0.5);
  EXPECT_DOUBLE_EQ(A(1), 0.5);
}

TEST(MixedVoronoiAreas, RightTriangleBothRulesAgree) {
  Vertices V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Faces F(1, 3);
  F << 0, 1, 2;
  const Eigen::VectorXd A = mixed_voronoi_areas(V, F);
  EXPECT_NEAR(A(0), 0.25, 1e-16);
  EXPECT_NEAR(A(1), 0.125, 1e-16);
  EXPECT_NEAR(A(2), 0.125, 1e-16);
}

TEST(MixedVoronoiAreas, NearDegenerateObtuseTriangle) {
  Vertices V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0.3, 1e-10, 0;  // angle at p2 close to 180 degrees
  Faces F(1, 3);
  F << 0, 1, 2;
  const Eigen::VectorXd A = mixed_voronoi_areas(V, F);
  EXPECT_DOUBLE_EQ(A(2), 0.25e-10);
  EXPECT_DOUBLE_EQ(A(0), 0.125e-10);
  EXPECT_DOUBLE_EQ(A(1), 0.125e-10);
}

TEST(MixedVoronoiAreas, SumToSurfaceArea) {
  for (const MeshData& m : {icosphere(3), uv_sphere(16, 9), jittered_grid(9, 7, 4)}) {
    const Eigen::VectorXd A = mixed_voronoi_areas(m.V, m.F);
    EXPECT_TRUE((A.array() > 0).all());
    EXPECT_NEAR(A.sum(), surface_area(m.V, m.F), 1e-12 * A.sum());
  }
  const MeshData grid = grid_mesh(4, 3, 2.0, 3.0);
  EXPECT_NEAR(mixed_voronoi_areas(grid.V, grid.F).sum(), 6.0, 1e-14);
}

TEST(MixedVoronoiAreas, JitteredGridHasObtuseTriangles) {
  // Guard for the test above: make sure both branches were exercised.
  const MeshData m = jittered_grid(9, 7, 4);
  int obtuse = 0;
  for (int f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d p = m.V.row(m.F(f, k));
      obtuse += (m.V.row(m.F(f, (k + 1) % 3)) - p).dot(m.V.row(m.F(f, (k + 2) % 3)) - p) < 0;
    }
  }
  EXPECT_GT(obtuse, 5);
  EXPECT_LT(obtuse, m.F.rows());
}

TEST(Bilaplacian, LooseVertexKeepsEverythingFinite) {
  Kite k;
  Vertices V(5, 3);
  V << k.V, Eigen::RowVector3d(9, 9, 9);
  const Eigen::VectorXd A = mixed_voronoi_areas(V, k.F);
  EXPECT_EQ(A(4), 0.0);
  const Eigen::MatrixXd L = dense(cotan_laplacian(V, k.F));
  EXPECT_EQ(L.row(4).cwiseAbs().sum(), 0.0);
  const Eigen::MatrixXd B = dense(bilaplacian(V, k.F));
  EXPECT_TRUE(B.allFinite());
  EXPECT_EQ(B.row(4).cwiseAbs().sum(), 0.0);
  EXPECT_EQ(B.col(4).cwiseAbs().sum(), 0.0);
  EXPECT_NEAR((B.topLeftCorner(4, 4) - dense(bilaplacian(k.V, k.F))).norm(), 0.0, 1e-14);
}

TEST(Bilaplacian, EqualsLTransposeMInverseL) {
  const Kite k;
  const Eigen::MatrixXd L = dense(cotan_laplacian(k.V, k.F));
  const Eigen::VectorXd A = mixed_voronoi_areas(k.V, k.F);
  const Eigen::MatrixXd expected = L.transpose() * A.cwiseInverse().asDiagonal() * L;
  EXPECT_LT((dense(bilaplacian(k.V, k.F)) - expected).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Bilaplacian, SymmetricPositiveSemidefiniteWithConstantKernel) {
  const MeshData m = uv_sphere(10, 6);
  const SparseMatrix B = bilaplacian(m.V, m.F);
  EXPECT_EQ((B - SparseMatrix(B.transpose())).norm(), 0.0);
  EXPECT_LT((B * Eigen::VectorXd::Ones(B.rows())).cwiseAbs().maxCoeff(), 1e-10);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(dense(B));
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9 * eig.eigenvalues().maxCoeff());
}

// The thesis energy (ch.1 §1.4), written out with cotangents computed
// from angles (acos, tan) independently of the library's dot/cross form:
//   E = sum_i 1/(8 A_i) || sum_j (cot α_ij + cot β_ij)(t_i - t_j) ||^2.
double thesis_bending_energy(const Vertices& V, const Faces& F, const Eigen::MatrixXd& T,
                             const Eigen::VectorXd& area) {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(T.rows(), T.cols());
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int o = F(f, k), i = F(f, (k + 1) % 3), j = F(f, (k + 2) % 3);
      const Eigen::RowVector3d u = (V.row(i) - V.row(o)).normalized();
      const Eigen::RowVector3d w = (V.row(j) - V.row(o)).normalized();
      const double c = 1.0 / std::tan(std::acos(u.dot(w)));  // angle at o, opposite edge ij
      s.row(i) += c * (T.row(i) - T.row(j));
      s.row(j) += c * (T.row(j) - T.row(i));
    }
  }
  double energy = 0.0;
  for (int i = 0; i < T.rows(); ++i) energy += s.row(i).squaredNorm() / (8.0 * area(i));
  return energy;
}

TEST(Bilaplacian, IsTheHessianOfTheThesisBendingEnergy) {
  const MeshData m = jittered_grid(6, 5, 5);
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd T(m.V.rows(), 2);
  for (int i = 0; i < T.size(); ++i) T(i) = normal(rng);
  const SparseMatrix B = bilaplacian(m.V, m.F);
  const double quadratic = 0.5 * (T.transpose() * B * T).trace();
  const double energy = thesis_bending_energy(m.V, m.F, T, mixed_voronoi_areas(m.V, m.F));
  EXPECT_GT(energy, 1.0);
  EXPECT_NEAR(quadratic, energy, 1e-10 * energy);
}

}  // namespace
}  // namespace depict::geometry
