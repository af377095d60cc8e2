// Discrete Laplace-Beltrami operator, Meyer mixed Voronoi areas and the
// bending-energy matrix of thesis ch.1 §1.4.
//
// All three functions take plain arrays (see types.h):
//   V  #V by 3 vertex positions (float64)
//   F  #F by 3 vertex indices, counter-clockwise seen from outside (int32)
// They do not require a manifold mesh: every triangle contributes on its
// own. They do require 0 <= F(f, k) < #V, finite coordinates and faces of
// three distinct vertices, and throw MeshError naming the vertex or face
// otherwise (and for an empty V or F): validate_triangle_soup()
// (triangle_mesh.h), O(#V + #F). Call validate_mesh() first to get the
// full set of checks. Loose vertices (referenced by no face) are
// allowed: their rows and columns of L are zero and their area is 0.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "depict/geometry/types.h"

namespace depict::geometry {

// Relative floor on twice the triangle area in cotangent computations; the
// same value as kDegenerateFaceTolerance (triangle_mesh.h).
inline constexpr double kCotangentGuard = 1e-12;

// Cotangent Laplacian L (#V by #V, symmetric):
//
//   L(i, j) = (cot a_ij + cot b_ij) / 2   for an edge ij, i != j
//   L(i, i) = -sum_{j != i} L(i, j)        (zero row and column sums)
//
// where a_ij, b_ij are the angles opposite edge ij in its two triangles.
// A boundary edge has one opposite angle and gets the single cotangent,
// L(i, j) = cot a_ij / 2 (thesis §2.6). Non-adjacent pairs are structural zeros.
//
// Sign convention (same as libigl's cotmatrix): L is NEGATIVE semi-definite,
// i.e. -L is positive semi-definite: -x^T L x = integral of |grad x|^2 over
// the piecewise-linear interpolant of x. (L x)_i = sum_{j != i} L(i, j)
// (x_j - x_i) is the Laplacian integrated over vertex i's region; divide by
// the mixed area A_i for the pointwise value (Meyer et al. 2003).
// L x vanishes at interior vertices of a planar mesh when x is linear.
//
// Each cotangent is dot / |cross| of the two sides at the corner, with
// |cross| (twice the triangle area) floored at kCotangentGuard times the
// squared longest side. A degenerate triangle thus yields finite (if huge,
// up to 1/kCotangentGuard) weights instead of inf or NaN; an angle with a
// zero-length side gets cot 0, and a triangle whose three corners coincide
// contributes nothing. Triangles accepted by validate_mesh() with its
// default tolerance are never affected by the floor.
SparseMatrix cotan_laplacian(const Eigen::Ref<const Vertices>& V,
                             const Eigen::Ref<const Faces>& F);

// Mixed Voronoi area of every vertex, Meyer, Desbrun, Schröder and Barr,
// "Discrete Differential-Geometry Operators for Triangulated 2-Manifolds"
// (2003), their A_mixed. Returns a #V vector. Per triangle:
//   - not obtuse: each vertex gets its Voronoi region,
//       A_P = (|PR|^2 cot Q + |PQ|^2 cot R) / 8;
//   - obtuse: the obtuse vertex gets area/2, the other two area/4 each.
// A right angle counts as not obtuse (both rules agree there). A triangle
// that the cotangent guard flags as degenerate (see cotan_laplacian) gives
// area/3 to each corner. Every triangle is split exactly, so the entries
// sum to the total surface area (up to rounding). Loose vertices get 0.
// Finite for any finite input.
Eigen::VectorXd mixed_voronoi_areas(const Eigen::Ref<const Vertices>& V,
                                    const Eigen::Ref<const Faces>& F);

// Bending-energy matrix B = L^T M^+ L (#V by #V, symmetric positive
// semi-definite), with L = cotan_laplacian(V, F) and M = diag of
// mixed_voronoi_areas(V, F).
//
// Relation to the bending energy of thesis ch.1 §1.4 (after Meyer et al.),
//   E(t) = sum_i 1/(8 A_i) || sum_{j in N(i)} (cot α_ij + cot β_ij)(t_i - t_j) ||^2,
// for texture coordinates T (#V by 2, rows t_i = [u_i, v_i]):
// since sum_j (cot α_ij + cot β_ij)(t_i - t_j) = -2 (L T)_i,
//   E(T) = sum_i (1 / (2 A_i)) ||(L T)_i||^2 = 1/2 trace(T^T B T),
// so B is exactly the Hessian of E per coordinate (the thesis' matrix A
// before constraints), and E = 1/2 u^T B u + 1/2 v^T B v.
//
// M^+ is the pseudo-inverse: a vertex with zero area (a loose vertex) gets
// inverse mass 0 instead of inf. Its row of L is zero, so its term of the
// sum is 0 for any mass; B keeps finite entries, and the loose vertex's
// row and column of B are zero (a solver must fix or drop it).
SparseMatrix bilaplacian(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F);

}  // namespace depict::geometry
