// Shared meshes and an independent reference solver for the texture tests.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SparseLU>

#include "depict/geometry/primitives.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/texture/deformation_session.h"
#include "depict/texture/lscm.h"
#include "depict/texture/patch.h"

namespace depict::texture::testing {

// Grid of n by n cells over [-1, 1]^2, lifted to the height field
// z = height(x, y).
template <typename Height>
geometry::MeshData height_field(int n, Height height) {
  geometry::MeshData m = geometry::grid_mesh(n, n, 2.0, 2.0);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    m.V(i, 0) -= 1.0;
    m.V(i, 1) -= 1.0;
    m.V(i, 2) = height(m.V(i, 0), m.V(i, 1));
  }
  return m;
}

inline geometry::MeshData flat_grid(int n) {
  return height_field(n, [](double, double) { return 0.0; });
}

// A curved disk: a paraboloid cap with a bump.
inline geometry::MeshData curved_grid(int n) {
  return height_field(n, [](double x, double y) {
    return 0.35 * (x * x + y * y) + 0.25 * std::exp(-4.0 * ((x - 0.3) * (x - 0.3) + y * y));
  });
}

inline Patch whole_patch(const geometry::MeshData& m) {
  const geometry::TriangleMesh mesh(m.V, m.F);
  std::vector<int> faces(static_cast<std::size_t>(m.F.rows()));
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<int>(f);
  return extract_patch(mesh, faces);
}

// Surface point of a height-field mesh above (x, y).
inline SurfacePoint point_above(const geometry::MeshData& m, double x, double y) {
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) p[k] = m.V.row(m.F(f, k)).head<2>().transpose();
    Eigen::Matrix2d T;
    T << p[1] - p[0], p[2] - p[0];
    const Eigen::Vector2d ab = T.inverse() * (Eigen::Vector2d(x, y) - p[0]);
    const Eigen::Vector3d w(1.0 - ab.sum(), ab.x(), ab.y());
    if (w.minCoeff() >= -1e-12) return {static_cast<int>(f), w.cwiseMax(0.0) / w.cwiseMax(0.0).sum()};
  }
  return {-1, Eigen::Vector3d::Zero()};
}

// From-scratch solve of what a session should hold, written from the
// energy's definition (deformation_session.h) and independent of
// SmwConstraintSolver: minimize
//   bending:  1/2 sum_{i free} |(L delta)_i|^2 / A_i + sum_{i glued} b_i . (L delta)_i / A_i
//   harmonic: 1/2 delta^T (-L) delta
// with delta = 0 on the boundary, fixed on glued vertices (read from the
// session, with the frozen bending values b), and every constraint exact,
// through one sparse LU of the KKT system.
inline TextureCoords reference_solve(const DeformationSession& s) {
  const Patch& p = s.patch();
  const int n = p.num_vertices();
  const std::vector<char> boundary = p.boundary_mask();
  const std::vector<char> glued = s.glued_mask();
  std::vector<int> index(static_cast<std::size_t>(n), -1);
  int nf = 0;
  for (int v = 0; v < n; ++v)
    if (!boundary[v] && !glued[v]) index[v] = nf++;
  Eigen::MatrixXd delta_fixed = Eigen::MatrixXd::Zero(n, 2);
  Eigen::MatrixXd frozen = Eigen::MatrixXd::Zero(n, 2);
  for (int v = 0; v < n; ++v)
    if (glued[v]) {
      delta_fixed.row(v) = s.uv().row(v) - s.rest_uv().row(v);
      frozen.row(v) = s.frozen_bending().row(v) / s.areas()(v);
    }
  const SparseMatrix& L = s.laplacian();
  std::vector<Eigen::Triplet<double>> sel;
  for (int v = 0; v < n; ++v)
    if (index[v] >= 0) sel.emplace_back(index[v], v, 1.0);
  SparseMatrix P(nf, n);
  P.setFromTriplets(sel.begin(), sel.end());
  const SparseMatrix Lf = P * L;
  const SparseMatrix Lff = Lf * SparseMatrix(P.transpose());
  SparseMatrix A;
  Eigen::MatrixXd b;
  const Eigen::MatrixXd r = Lf * delta_fixed;
  if (s.options().energy == DeformationEnergy::kBending) {
    Eigen::VectorXd w(nf);
    for (int v = 0; v < n; ++v)
      if (index[v] >= 0) w(index[v]) = 1.0 / s.areas()(v);
    A = SparseMatrix(Lff.transpose()) * w.asDiagonal() * Lff;
    b = -(SparseMatrix(Lff.transpose()) * (w.asDiagonal() * r)) - Lf * frozen;
  } else {
    A = -Lff;
    b = r;
  }
  const auto constraints = s.constraints();
  const int m = static_cast<int>(constraints.size());
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nf + m, 2);
  rhs.topRows(nf) = b;
  for (int j = 0; j < m; ++j) {
    const int f = p.local_face(constraints[j].point.face);
    Eigen::RowVector2d d = constraints[j].texture_point.transpose();
    for (int k = 0; k < 3; ++k) {
      const int v = p.F(f, k);
      const double wk = constraints[j].point.barycentric(k);
      d -= wk * (s.rest_uv().row(v) + delta_fixed.row(v));
      if (index[v] >= 0 && wk > 1e-12) {
        t.emplace_back(nf + j, index[v], wk);
        t.emplace_back(index[v], nf + j, wk);
      }
    }
    rhs.row(nf + j) = d;
  }
  SparseMatrix K(nf + m, nf + m);
  K.setFromTriplets(t.begin(), t.end());
  Eigen::SparseLU<SparseMatrix> lu(K);
  const Eigen::MatrixXd x = lu.solve(rhs);
  TextureCoords uv = s.rest_uv() + TextureCoords(delta_fixed);
  for (int v = 0; v < n; ++v)
    if (index[v] >= 0) uv.row(v) += x.row(index[v]);
  return uv;
}

inline double max_abs_diff(const TextureCoords& a, const TextureCoords& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace depict::texture::testing
