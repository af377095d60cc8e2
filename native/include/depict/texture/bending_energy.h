// Quadratic energies of texture coordinates on a disk-like patch, thesis
// ch.1 §1.4: the bending energy used for every deformation, and the harmonic
// (stretching) energy it replaces, kept for comparison (Fig. 1.8).
//
// Arrays (see geometry/types.h, texture/types.h):
//   V  #V by 3 patch vertex positions; for plastic rest states the texture
//      coordinates lifted to the plane, lift_to_plane(uv)
//   F  #F by 3 patch faces, counter-clockwise seen from outside
//   T  #V by 2 texture coordinates (u, v)
// Both matrices are #V by #V, symmetric positive semi-definite, and the
// energy of T is E(T) = 1/2 (u^T Q u + v^T Q v) = 1/2 trace(T^T Q T): Q is
// the Hessian per coordinate, the thesis' matrix A before constraints.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "depict/texture/types.h"

namespace depict::texture {

enum class DeformationEnergy {
  kBending,   // thesis §1.4, the energy Depict uses
  kHarmonic,  // Laplace / soap-film energy: folds under interior constraints (Fig. 1.8)
};

const char* to_string(DeformationEnergy energy);

// Bending energy of thesis §1.4 (after Meyer et al. 2003),
//
//   E(T) = sum_{i not in dropped} 1/(8 A_i) || sum_{j in N(i)} (cot α_ij + cot β_ij)(t_i - t_j) ||^2,
//
// with A_i the mixed Voronoi area (geometry::mixed_voronoi_areas) and the
// cotangents of geometry::cotan_laplacian. In matrix form
// Q = L^T D L with D = diag(1 / A_i), zero for the vertices in `dropped`.
//
// `dropped` lists vertices whose own term is left out of the sum (their
// coordinates still enter their neighbours' terms). Pass the patch boundary:
// at a boundary vertex the sum is not a curvature but a boundary force, and
// keeping it would make even the identity map of a flat patch bend. With the
// boundary terms dropped, E(T) = 0 exactly when T is harmonic (L T = 0) at
// every interior vertex. LSCM / natural-boundary parameterizations are
// harmonic in the interior, so a freshly placed texture is already a
// minimizer for its own boundary: entering deformation mode moves nothing.
//
// The result keeps the structural pattern of L^T L for every call with the
// same F (entries that cancel are stored as explicit zeros), so a solver may
// reuse one symbolic analysis across rest states. Throws TextureError
// (kInvalidArgument) for an index of `dropped` outside [0, #V), and
// geometry::MeshError for a bad F.
SparseMatrix bending_energy_matrix(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                   const std::vector<int>& dropped);

// Harmonic (Dirichlet) energy E(T) = 1/2 sum over faces of area * |grad T|^2,
// Q = -cotan_laplacian(V, F).
SparseMatrix harmonic_energy_matrix(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F);

// bending_energy_matrix(V, F, dropped) or harmonic_energy_matrix(V, F).
SparseMatrix deformation_energy_matrix(DeformationEnergy energy, const Eigen::Ref<const Vertices>& V,
                                       const Eigen::Ref<const Faces>& F, const std::vector<int>& dropped);

// 1/2 trace(T^T Q T). Throws TextureError if the sizes disagree.
double quadratic_energy(const SparseMatrix& Q, const Eigen::Ref<const TextureCoords>& T);

// #V by 3: (u, v, 0) per row, so that geometry functions measure cotangents
// and areas of the texture-space triangles (plastic rest state).
Vertices lift_to_plane(const Eigen::Ref<const TextureCoords>& T);

// Twice the signed area of each texture triangle, (t1 - t0) x (t2 - t0):
// positive for a counter-clockwise (orientation-preserving) triangle.
Eigen::VectorXd signed_double_areas(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& T);

// Number of fold-overs: texture triangles whose signed area is not > 0 (NaN
// included), i.e. flipped or degenerate with respect to the
// counter-clockwise orientation every Depict parameterization has.
int count_flipped_triangles(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& T);

}  // namespace depict::texture
