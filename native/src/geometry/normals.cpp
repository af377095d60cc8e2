#include "depict/geometry/normals.h"

#include <Eigen/Geometry>

#include "depict/geometry/triangle_mesh.h"

namespace depict::geometry {
namespace {

Eigen::RowVector3d twice_area_normal(const Eigen::Ref<const Vertices>& V,
                                     const Eigen::Ref<const Faces>& F, Eigen::Index f) {
  const Eigen::RowVector3d p0 = V.row(F(f, 0));
  return (V.row(F(f, 1)) - p0).cross(V.row(F(f, 2)) - p0);
}

// Unit vector, or zero when the norm is zero (no direction to keep).
Eigen::RowVector3d normalized_or_zero(const Eigen::RowVector3d& n) {
  const double length = n.norm();
  return length > 0.0 ? Eigen::RowVector3d(n / length) : Eigen::RowVector3d::Zero();
}

}  // namespace

Normals face_normals(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  validate_triangle_soup(V, F);
  Normals N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) N.row(f) = normalized_or_zero(twice_area_normal(V, F, f));
  return N;
}

Normals vertex_normals(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F) {
  validate_triangle_soup(V, F);
  // The cross product's length is twice the area: summing it weights each
  // face by its area, and the common factor 2 cancels in normalisation.
  Normals sum = Normals::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d n = twice_area_normal(V, F, f);
    for (int k = 0; k < 3; ++k) sum.row(F(f, k)) += n;
  }
  for (Eigen::Index v = 0; v < V.rows(); ++v) sum.row(v) = normalized_or_zero(sum.row(v));
  return sum;
}

}  // namespace depict::geometry
