// Face and vertex normals.
//
//   V  #V by 3 vertex positions (float64)
//   F  #F by 3 vertex indices (int32), counter-clockwise seen from outside
//
// Both throw MeshError if V or F is empty, an index is out of range, a
// coordinate is NaN or inf or a face repeats a vertex
// (validate_triangle_soup, triangle_mesh.h); neither needs a manifold mesh.
#pragma once

#include "depict/geometry/types.h"

namespace depict::geometry {

// One unit vector per row; same layout as Vertices.
using Normals = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// #F by 3 unit normals, (p1 - p0) x (p2 - p0) normalised, so they point to
// the side from which the face is counter-clockwise. A face with zero area
// (or a cross product that underflows) gets the zero vector.
Normals face_normals(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F);

// #V by 3 area-weighted vertex normals: the sum over the faces of vertex v
// of area(f) * n_f (i.e. half the unnormalised cross product), normalised.
// Loose vertices, and vertices whose weighted sum is zero, get the zero
// vector.
Normals vertex_normals(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F);

}  // namespace depict::geometry
