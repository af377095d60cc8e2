// Laplacian curve editing (thesis ch.3 §3.5.1, after Sorkine, Cohen-Or,
// Lipman, Alexa, Rössl and Seidel, "Laplacian Surface Editing", 2004) for
// open 2D polylines: spine peeling and the spine following a scale handle.
//
// Energy. For every interior vertex i of the original curve P (#P by 2),
// delta_i = P_i - (P_{i-1} + P_{i+1}) / 2 is its Laplacian coordinate. The
// edited curve X minimises
//
//   E(X) = sum_i | L(X)_i - T_i(X) delta_i |^2,
//
// where L(X)_i = X_i - (X_{i-1} + X_{i+1}) / 2 and T_i(X) is the 2D
// similarity (rotation and uniform scale, [a -b; b a]) that best maps the
// original neighbourhood {P_{i-1}, P_i, P_{i+1}} onto {X_{i-1}, X_i,
// X_{i+1}} in the least-squares sense. In 2D that similarity is linear in
// X, so E is an exact quadratic (no linearisation) and invariant under
// rotation and scaling: the curve bends and keeps its details.
//
// Constraints are hard: `fixed` vertices keep their original position,
// `handles` go where solve() puts them. Everything else is free.
//
// Usage, "factor once, solve many" (a handle drag is one precompute and a
// solve per mouse event):
//
//   CurveEditData data = curve_edit_precompute(P, fixed, handles);
//   Points2 X = curve_edit_solve(data, handle_positions);
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>

#include "depict/annotate/types.h"

namespace depict::annotate {

// Owns the factorization of the free-vertex block of E. Copies share it
// (it is immutable after precompute).
struct CurveEditData {
  Points2 original;          // P
  std::vector<int> fixed;    // sorted vertex indices kept at P
  std::vector<int> handles;  // vertex indices, in the order of solve()'s positions
  std::vector<int> free;     // the remaining vertices, sorted
  // K = sum_i G_i^T G_i over all 2 #P coordinates (x of vertex v is 2v,
  // y is 2v + 1), and the factorization of its free block.
  geometry::SparseMatrix K;
  std::shared_ptr<const Eigen::SimplicialLDLT<geometry::SparseMatrix>> solver;
};

// Builds E for P and factors its free block. Throws AnnotateError:
//   kInvalidArgument  P has fewer than 3 points or a non-finite entry, an
//                     index is outside [0, #P), a vertex is listed twice
//                     (in fixed, handles or both), or fewer than 2 vertices
//                     are constrained in total (E is invariant under
//                     similarities, so two points are needed to pin the
//                     curve; with nothing free the solve is trivial and
//                     allowed).
CurveEditData curve_edit_precompute(const Points2& P, const std::vector<int>& fixed,
                                    const std::vector<int>& handles);

// The edited curve, #P by 2: fixed vertices at P, handle k at
// handle_positions.row(k), free vertices minimising E. Throws
// AnnotateError(kInvalidArgument) if handle_positions is not #handles by 2
// or has a non-finite entry.
Points2 curve_edit_solve(const CurveEditData& data, const Points2& handle_positions);

}  // namespace depict::annotate
