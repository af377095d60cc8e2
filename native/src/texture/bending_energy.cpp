#include "depict/texture/bending_energy.h"

#include <string>

#include "depict/geometry/laplacian.h"
#include "depict/texture/errors.h"

namespace depict::texture {

const char* to_string(DeformationEnergy energy) {
  switch (energy) {
    case DeformationEnergy::kBending:
      return "bending";
    case DeformationEnergy::kHarmonic:
      return "harmonic";
  }
  return "unknown";
}

SparseMatrix bending_energy_matrix(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                   const std::vector<int>& dropped) {
  SparseMatrix L = geometry::cotan_laplacian(V, F);
  const Eigen::VectorXd areas = geometry::mixed_voronoi_areas(V, F);
  Eigen::VectorXd inverse_area(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) inverse_area(i) = areas(i) > 0.0 ? 1.0 / areas(i) : 0.0;
  for (int v : dropped) {
    if (v < 0 || v >= V.rows())
      throw TextureError(TextureError::Kind::kInvalidArgument,
                         "bending_energy_matrix: dropped vertex " + std::to_string(v) + " is outside [0, " +
                             std::to_string(V.rows()) + ")");
    inverse_area(v) = 0.0;
  }
  // D L scales the rows of L in place, so its structure (and that of the
  // product) depends on F only, never on cancellations in the values.
  SparseMatrix DL = L;
  for (Eigen::Index j = 0; j < DL.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(DL, j); it; ++it) it.valueRef() *= inverse_area(it.row());
  SparseMatrix Lt = L.transpose();
  SparseMatrix Q = Lt * DL;
  return Q;
}

SparseMatrix harmonic_energy_matrix(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  SparseMatrix Q = -geometry::cotan_laplacian(V, F);
  return Q;
}

SparseMatrix deformation_energy_matrix(DeformationEnergy energy, const Eigen::Ref<const Vertices>& V,
                                       const Eigen::Ref<const Faces>& F, const std::vector<int>& dropped) {
  return energy == DeformationEnergy::kBending ? bending_energy_matrix(V, F, dropped)
                                                : harmonic_energy_matrix(V, F);
}

double quadratic_energy(const SparseMatrix& Q, const Eigen::Ref<const TextureCoords>& T) {
  if (Q.rows() != T.rows() || Q.cols() != T.rows())
    throw TextureError(TextureError::Kind::kInvalidArgument,
                       "quadratic_energy: Q is " + std::to_string(Q.rows()) + " x " + std::to_string(Q.cols()) +
                           " but T has " + std::to_string(T.rows()) + " rows");
  const Eigen::MatrixXd Tm = T;
  const Eigen::MatrixXd QT = Q * Tm;
  return 0.5 * (Tm.array() * QT.array()).sum();
}

Vertices lift_to_plane(const Eigen::Ref<const TextureCoords>& T) {
  Vertices V(T.rows(), 3);
  V.leftCols<2>() = T;
  V.col(2).setZero();
  return V;
}

Eigen::VectorXd signed_double_areas(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& T) {
  Eigen::VectorXd a(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= T.rows())
        throw TextureError(TextureError::Kind::kInvalidArgument,
                           "signed_double_areas: face " + std::to_string(f) + " has vertex " +
                               std::to_string(F(f, k)) + " outside [0, " + std::to_string(T.rows()) + ")");
    const Eigen::Vector2d e1 = T.row(F(f, 1)) - T.row(F(f, 0));
    const Eigen::Vector2d e2 = T.row(F(f, 2)) - T.row(F(f, 0));
    a(f) = e1.x() * e2.y() - e1.y() * e2.x();
  }
  return a;
}

int count_flipped_triangles(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& T) {
  const Eigen::VectorXd a = signed_double_areas(F, T);
  return static_cast<int>((!(a.array() > 0.0)).count());  // NaN areas count, as in flipped_triangles
}

}  // namespace depict::texture
