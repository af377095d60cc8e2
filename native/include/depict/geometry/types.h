// Array types shared by every native area.
//
// Conventions: vertex positions are float64, one row per vertex (n x 3);
// triangles are int32 vertex indices, one row per face (m x 3),
// counter-clockwise seen from outside. Row-major so that NumPy arrays map
// onto them without copies.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace depict::geometry {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, int indices

}  // namespace depict::geometry
