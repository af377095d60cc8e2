#include "depict/geometry/laplacian.h"

#include <algorithm>
#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

// Per-triangle quantities shared by the Laplacian and the mixed areas.
struct Corners {
  std::array<int, 3> v;            // vertex indices
  std::array<double, 3> dot;       // (p_{k+1} - p_k) . (p_{k+2} - p_k)
  std::array<double, 3> side_sq;   // |p_{k+1} - p_{k+2}|^2, the side opposite corner k
  double twice_area;               // |cross| of any two sides
  double guarded_twice_area;       // twice_area floored by kCotangentGuard
  bool degenerate;                 // the floor is active, or all corners coincide
};

Corners corners(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                Eigen::Index f) {
  Corners c;
  std::array<Eigen::RowVector3d, 3> p;
  for (int k = 0; k < 3; ++k) {
    c.v[static_cast<std::size_t>(k)] = F(f, k);
    p[static_cast<std::size_t>(k)] = V.row(F(f, k));
  }
  double longest_sq = 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    const Eigen::RowVector3d u = p[(k + 1) % 3] - p[k];
    const Eigen::RowVector3d w = p[(k + 2) % 3] - p[k];
    c.dot[k] = u.dot(w);
    c.side_sq[k] = (p[(k + 1) % 3] - p[(k + 2) % 3]).squaredNorm();
    longest_sq = std::max(longest_sq, c.side_sq[k]);
  }
  c.twice_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
  c.guarded_twice_area = std::max(c.twice_area, kCotangentGuard * longest_sq);
  c.degenerate = c.twice_area == 0.0 || c.guarded_twice_area > c.twice_area;
  return c;
}

// cot of corner k = dot / |cross| (robust: no acos, no tan). A zero-length
// side gives dot = 0, hence cot 0; guarded_twice_area > 0 unless all three
// corners coincide, which callers skip.
double cot(const Corners& c, std::size_t k) { return c.dot[k] / c.guarded_twice_area; }

}  // namespace

SparseMatrix cotan_laplacian(const Eigen::Ref<const Vertices>& V,
                             const Eigen::Ref<const Faces>& F) {
  validate_triangle_soup(V, F);
  // The diagonal is summed apart: one triplet per vertex instead of four per
  // triangle edge halves the triplets setFromTriplets sorts.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(6 * F.rows() + V.rows()));
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(V.rows());
  std::vector<char> on_a_face(static_cast<std::size_t>(V.rows()), 0);  // a stored diagonal, even if 0
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Corners c = corners(V, F, f);
    if (c.guarded_twice_area == 0.0) continue;  // all corners coincide
    for (std::size_t k = 0; k < 3; ++k) {
      // The angle at corner k is opposite edge (i, j); each triangle adds
      // half its cotangent, so an interior edge sums (cot a + cot b) / 2 and
      // a boundary edge keeps the single cot a / 2 (thesis §2.6, after [Sor08]).
      const double w = 0.5 * cot(c, k);
      const int i = c.v[(k + 1) % 3], j = c.v[(k + 2) % 3];
      triplets.emplace_back(i, j, w);
      triplets.emplace_back(j, i, w);
      diagonal(i) -= w;
      diagonal(j) -= w;
      on_a_face[static_cast<std::size_t>(i)] = 1;
    }
  }
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (on_a_face[static_cast<std::size_t>(v)]) {
      triplets.emplace_back(static_cast<int>(v), static_cast<int>(v), diagonal(v));
    }
  }
  SparseMatrix L(V.rows(), V.rows());
  L.setFromTriplets(triplets.begin(), triplets.end());
  return L;
}

Eigen::VectorXd mixed_voronoi_areas(const Eigen::Ref<const Vertices>& V,
                                    const Eigen::Ref<const Faces>& F) {
  validate_triangle_soup(V, F);
  Eigen::VectorXd A = Eigen::VectorXd::Zero(V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Corners c = corners(V, F, f);
    const double area = 0.5 * c.twice_area;
    if (c.degenerate) {
      // Flagged degenerate by the guard: no meaningful circumcentre.
      for (std::size_t k = 0; k < 3; ++k) A(c.v[k]) += area / 3.0;
      continue;
    }
    std::size_t obtuse = 3;
    for (std::size_t k = 0; k < 3; ++k) {
      if (c.dot[k] < 0.0) obtuse = k;
    }
    if (obtuse == 3) {
      // Meyer et al. 2003, Voronoi region of corner P in triangle
      // PQR is (|PR|^2 cot Q + |PQ|^2 cot R) / 8.
      for (std::size_t k = 0; k < 3; ++k) {
        const std::size_t q = (k + 1) % 3, r = (k + 2) % 3;
        // |PR| is the side opposite Q, |PQ| the side opposite R.
        A(c.v[k]) += (c.side_sq[q] * cot(c, q) + c.side_sq[r] * cot(c, r)) / 8.0;
      }
    } else {
      // Meyer et al. 2003, A_mixed: the circumcentre is outside; split
      // area/2 to the obtuse corner and area/4 to the other two.
      for (std::size_t k = 0; k < 3; ++k) A(c.v[k]) += (k == obtuse ? 0.5 : 0.25) * area;
    }
  }
  return A;
}

SparseMatrix bilaplacian(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  const SparseMatrix L = cotan_laplacian(V, F);
  const Eigen::VectorXd A = mixed_voronoi_areas(V, F);
  // Pseudo-inverse of the lumped mass: zero area (loose vertex) -> 0.
  const Eigen::VectorXd inverse_mass = A.unaryExpr([](double a) { return a > 0.0 ? 1.0 / a : 0.0; });
  const SparseMatrix B = L.transpose() * inverse_mass.asDiagonal() * L;
  // Sparse products may round the two triangles differently; make B
  // exactly symmetric so that Cholesky solvers may read either half.
  SparseMatrix Bt = B.transpose();
  return 0.5 * (B + Bt);
}

}  // namespace depict::geometry
