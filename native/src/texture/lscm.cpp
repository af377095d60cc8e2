#include "depict/texture/lscm.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "depict/geometry/laplacian.h"
#include "depict/geometry/triangle_mesh.h"
#include "depict/solver/sparse_factorization.h"
#include "depict/texture/bending_energy.h"
#include "depict/texture/errors.h"
#include "depict/texture/fold_repair.h"
#include "depict/texture/patch.h"

namespace depict::texture {

using Kind = TextureError::Kind;

namespace {

// The input contract of lscm(), checked in O(#V + #F log #F): (V, F) a
// manifold disk (MeshError for a bad mesh) whose every vertex is on a face,
// and `boundary` its whole boundary loop in the faces' direction.
void check_disk_and_loop(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                         const std::vector<int>& boundary, const std::string& what) {
  geometry::validate_mesh(V, F, 0.0);
  const PatchTopology t = patch_topology(F);
  if (!t.is_disk() || t.vertices != V.rows())
    throw TextureError(Kind::kNotADisk, what + ": the mesh is not a disk of " + std::to_string(V.rows()) +
                                            " vertices: " + std::to_string(t.vertices) + " vertices on faces, " +
                                            std::to_string(t.components) + " component(s), " +
                                            std::to_string(t.boundary_loops) + " boundary loop(s)");
  const int n = static_cast<int>(V.rows());
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (int b : boundary) {
    if (b < 0 || b >= n)
      throw TextureError(Kind::kInvalidArgument, what + ": boundary vertex " + std::to_string(b) + " is outside [0, " +
                                                     std::to_string(n) + ")");
    if (seen[static_cast<std::size_t>(b)])
      throw TextureError(Kind::kInvalidArgument, what + ": boundary vertex " + std::to_string(b) + " is repeated");
    seen[static_cast<std::size_t>(b)] = 1;
  }
  std::vector<std::pair<int, int>> halfedges;
  halfedges.reserve(static_cast<std::size_t>(3 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) halfedges.emplace_back(F(f, k), F(f, (k + 1) % 3));
  std::sort(halfedges.begin(), halfedges.end());
  const auto has = [&](int from, int to) {
    return std::binary_search(halfedges.begin(), halfedges.end(), std::make_pair(from, to));
  };
  std::size_t boundary_edges = 0;
  for (const auto& [from, to] : halfedges)
    if (!has(to, from)) ++boundary_edges;
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const int i = boundary[k], j = boundary[(k + 1) % boundary.size()];
    if (!has(i, j) || has(j, i))
      throw TextureError(Kind::kInvalidArgument, what + ": boundary vertices " + std::to_string(i) + " -> " +
                                                     std::to_string(j) +
                                                     " are not a boundary edge in the faces' direction");
  }
  // A disk has one loop: a cycle of its boundary edges without repeats that
  // is shorter than the loop is impossible, so the counts settle it.
  if (boundary.size() != boundary_edges)
    throw TextureError(Kind::kInvalidArgument, what + ": the boundary has " + std::to_string(boundary.size()) +
                                                   " vertices, the mesh's boundary loop " +
                                                   std::to_string(boundary_edges));
}

// Q = blockdiag(-L, -L) - K over x = [u; v], with 1/2 x^T K x = Area(u, v):
// E_C = 1/2 x^T Q x.
SparseMatrix conformal_energy_matrix(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                     const std::vector<int>& boundary) {
  const int n = static_cast<int>(V.rows());
  const SparseMatrix L = geometry::cotan_laplacian(V, F);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(2 * L.nonZeros() + 4 * boundary.size()));
  for (Eigen::Index j = 0; j < L.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(L, j); it; ++it) {
      const int r = static_cast<int>(it.row()), c = static_cast<int>(it.col());
      triplets.emplace_back(r, c, -it.value());
      triplets.emplace_back(r + n, c + n, -it.value());
    }
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const int i = boundary[k], j = boundary[(k + 1) % boundary.size()];
    // u_i v_j - u_j v_i, symmetrised.
    triplets.emplace_back(i, j + n, -0.5);
    triplets.emplace_back(j + n, i, -0.5);
    triplets.emplace_back(j, i + n, 0.5);
    triplets.emplace_back(i + n, j, 0.5);
  }
  SparseMatrix Q(2 * n, 2 * n);
  Q.setFromTriplets(triplets.begin(), triplets.end());

  return Q;
}

TextureCoords lscm_checked(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                           const std::vector<int>& boundary, int pin_a, int pin_b) {
  const int n = static_cast<int>(V.rows());
  const bool a_on = std::find(boundary.begin(), boundary.end(), pin_a) != boundary.end();
  const bool b_on = std::find(boundary.begin(), boundary.end(), pin_b) != boundary.end();
  if (pin_a == pin_b || !a_on || !b_on)
    throw TextureError(Kind::kInvalidArgument, "lscm: pins " + std::to_string(pin_a) + " and " +
                                                   std::to_string(pin_b) +
                                                   " must be two distinct vertices of the boundary loop");

  const SparseMatrix Q = conformal_energy_matrix(V, F, boundary);

  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n);
  std::vector<char> pinned(static_cast<std::size_t>(2 * n), 0);
  const double d = (V.row(pin_b) - V.row(pin_a)).norm();
  x(pin_b) = d;
  for (int p : {pin_a, pin_b}) pinned[p] = pinned[p + n] = 1;

  std::vector<int> index(static_cast<std::size_t>(2 * n), -1);
  int nfree = 0;
  for (int i = 0; i < 2 * n; ++i)
    if (!pinned[i]) index[i] = nfree++;
  std::vector<Eigen::Triplet<double>> free_triplets;
  free_triplets.reserve(static_cast<std::size_t>(Q.nonZeros()));
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nfree);
  for (Eigen::Index j = 0; j < Q.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(Q, j); it; ++it) {
      const int r = static_cast<int>(it.row()), c = static_cast<int>(it.col());
      if (pinned[r]) continue;
      if (pinned[c])
        rhs(index[r]) -= it.value() * x(c);
      else
        free_triplets.emplace_back(index[r], index[c], it.value());
    }
  SparseMatrix Qff(nfree, nfree);
  Qff.setFromTriplets(free_triplets.begin(), free_triplets.end());
  solver::SparseFactorization factor;
  factor.compute(Qff);
  const Eigen::VectorXd xf = factor.solve(rhs);
  for (int i = 0; i < 2 * n; ++i)
    if (!pinned[i]) x(i) = xf(index[i]);

  TextureCoords T(n, 2);
  T.col(0) = x.head(n);
  T.col(1) = x.tail(n);
  return T;
}

// The fold-free map nearest to the LSCM map T (fold_repair.h): conformal
// energy plus the barrier, from fold_free_start, the pins kept.
TextureCoords repair_conformal_folds(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                     const std::vector<int>& boundary, const TextureCoords& T, int pin_a,
                                     int pin_b) {
  const int n = static_cast<int>(V.rows());
  const FoldFreeStart start = fold_free_start(V, F, boundary, T, pin_a, pin_b);
  FoldRepairProblem p;
  p.F = F;
  p.target = T;
  p.fixed.assign(static_cast<std::size_t>(n), 0);
  p.fixed[pin_a] = p.fixed[pin_b] = 1;
  p.values.resize(0, 2);
  // Reference area: the largest LSCM triangle around each face (the local
  // scale of the map, which a flipped triangle's own area is not), or the
  // surface area scaled to the map where no neighbour is positive.
  const Eigen::VectorXd a2 = signed_double_areas(F, T);
  double surface = 0.0;
  Eigen::VectorXd a3(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d e1 = V.row(F(f, 1)) - V.row(F(f, 0)), e2 = V.row(F(f, 2)) - V.row(F(f, 0));
    a3(f) = e1.cross(e2).norm();
    surface += a3(f);
  }
  const double ratio = a2.cwiseMax(0.0).sum() / surface;
  Eigen::VectorXd vertex_max = Eigen::VectorXd::Zero(n);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) vertex_max(F(f, k)) = std::max(vertex_max(F(f, k)), a2(f));
  p.reference_area.resize(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    double r = std::max({vertex_max(F(f, 0)), vertex_max(F(f, 1)), vertex_max(F(f, 2))});
    p.reference_area(f) = r > 0.0 ? r : a3(f) * ratio;
  }
  FoldRepairOptions o;
  o.max_iterations = 200;
  o.initial_rings = start.rings;
  return repair_folds(p, conformal_energy_matrix(V, F, boundary), start.uv, o).uv;
}

}  // namespace

TextureCoords lscm(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                   const std::vector<int>& boundary, int pin_a, int pin_b) {
  check_disk_and_loop(V, F, boundary, "lscm");
  return lscm_checked(V, F, boundary, pin_a, pin_b);
}

TextureCoords free_boundary_parameterization(const Eigen::Ref<const Vertices>& V,
                                             const Eigen::Ref<const Faces>& F,
                                             const std::vector<int>& boundary, bool repair_folds) {
  if (boundary.size() < 3)
    throw TextureError(Kind::kInvalidArgument, "free_boundary_parameterization: the boundary loop has " +
                                                   std::to_string(boundary.size()) + " vertices (need >= 3)");
  check_disk_and_loop(V, F, boundary, "free_boundary_parameterization");
  auto farthest_from = [&](int from) {
    int best = boundary.front();
    double best_d = -1.0;
    for (int b : boundary) {
      const double d = (V.row(b) - V.row(from)).squaredNorm();
      if (d > best_d) {
        best_d = d;
        best = b;
      }
    }
    return best;
  };
  const int pin_a = farthest_from(boundary.front());
  const int pin_b = farthest_from(pin_a);
  TextureCoords T;
  try {
    T = lscm_checked(V, F, boundary, pin_a, pin_b);
  } catch (const solver::FactorizationError& e) {
    throw TextureError(Kind::kInvalidArgument,
                       std::string("free_boundary_parameterization: the patch is too degenerate to parameterize (") +
                           e.what() + ")");
  }
  if (repair_folds && T.allFinite() && !flipped_triangles(F, T).empty()) T = repair_conformal_folds(V, F, boundary, T, pin_a, pin_b);

  const Eigen::VectorXd a2 = signed_double_areas(F, T);
  double surface = 0.0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d e1 = V.row(F(f, 1)) - V.row(F(f, 0));
    const Eigen::Vector3d e2 = V.row(F(f, 2)) - V.row(F(f, 0));
    surface += 0.5 * e1.cross(e2).norm();
    centroid += a2(f) * (T.row(F(f, 0)) + T.row(F(f, 1)) + T.row(F(f, 2))).transpose() / 3.0;
  }
  const double param = 0.5 * a2.sum();
  centroid /= a2.sum();
  const double scale = std::sqrt(surface / param);
  T.rowwise() -= centroid.transpose();
  T *= scale;
  // Faces that pass validate_mesh(V, F, 0) can still be too flat for the
  // solve to mean anything; report that instead of returning NaN.
  if (!T.allFinite() || !(param > 0.0))
    throw TextureError(Kind::kInvalidArgument,
                       "free_boundary_parameterization: the patch is too degenerate to parameterize "
                       "(non-finite or zero parameter area)");
  return T;
}

}  // namespace depict::texture
