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

// From-scratch solve of what a session should hold: minimize
// 1/2 delta^T Q delta with delta fixed on the boundary (0) and on glued
// vertices (read from the session), all constraints exact, through one
// sparse LU of the full KKT system. Independent of SmwConstraintSolver.
inline TextureCoords reference_solve(const DeformationSession& s) {
  const Patch& p = s.patch();
  const int n = p.num_vertices();
  const std::vector<char> boundary = p.boundary_mask();
  const std::vector<char> glued = s.glued_mask();
  std::vector<int> index(static_cast<std::size_t>(n), -1);
  int nf = 0;
  for (int v = 0; v < n; ++v)
    if (!boundary[v] && !glued[v]) index[v] = nf++;
  TextureCoords delta_fixed = TextureCoords::Zero(n, 2);
  for (int v = 0; v < n; ++v)
    if (glued[v]) delta_fixed.row(v) = s.uv().row(v) - s.rest_uv().row(v);
  const auto constraints = s.constraints();
  const int m = static_cast<int>(constraints.size());
  std::vector<Eigen::Triplet<double>> t;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nf + m, 2);
  const SparseMatrix& Q = s.energy_matrix();
  for (Eigen::Index j = 0; j < Q.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(Q, j); it; ++it) {
      const int r = index[it.row()], c = index[it.col()];
      if (r < 0) continue;
      if (c >= 0)
        t.emplace_back(r, c, it.value());
      else
        rhs.row(r) -= it.value() * delta_fixed.row(it.col());
    }
  for (int j = 0; j < m; ++j) {
    const int f = p.local_face(constraints[j].point.face);
    Eigen::RowVector2d d = constraints[j].texture_point.transpose();
    for (int k = 0; k < 3; ++k) {
      const int v = p.F(f, k);
      const double w = constraints[j].point.barycentric(k);
      d -= w * (s.rest_uv().row(v) + delta_fixed.row(v));
      if (index[v] >= 0 && w > 1e-12) {
        t.emplace_back(nf + j, index[v], w);
        t.emplace_back(index[v], nf + j, w);
      }
    }
    rhs.row(nf + j) = d;
  }
  SparseMatrix K(nf + m, nf + m);
  K.setFromTriplets(t.begin(), t.end());
  Eigen::SparseLU<SparseMatrix> lu(K);
  const Eigen::MatrixXd x = lu.solve(rhs);
  TextureCoords uv = s.rest_uv() + delta_fixed;
  for (int v = 0; v < n; ++v)
    if (index[v] >= 0) uv.row(v) += x.row(index[v]);
  return uv;
}

inline double max_abs_diff(const TextureCoords& a, const TextureCoords& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace depict::texture::testing
