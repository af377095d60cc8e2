// Array and value types shared by the texture placement core (thesis ch.1).
//
// Conventions, on top of geometry/types.h:
//   - texture coordinates are (u, v) in float64, one row per vertex
//     (#V by 2, row-major). u runs to the right of the image and v up, as in
//     Blender's UV maps: the image covers the unit square [0, 1]^2 and (0, 0)
//     is its bottom-left corner.
//   - a surface point is a face of the MESH (not of a patch) plus barycentric
//     weights (w0, w1, w2) of its corners F(face, 0..2), w0 + w1 + w2 = 1;
//     the same convention as geometry::RayHit, so a pick can be passed on as is.
//   - screen positions are region pixels (x right, y up, as Blender's
//     region coordinates), float64, one row per vertex (#V by 2).
#pragma once

#include <Eigen/Core>

#include "depict/geometry/types.h"

namespace depict::texture {

using geometry::Faces;
using geometry::SparseMatrix;
using geometry::Vertices;

using TextureCoords = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using ScreenPoints = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

struct SurfacePoint {
  int face = -1;                                          // row of the mesh's F
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // weights of F(face, 0..2)
};

}  // namespace depict::texture
